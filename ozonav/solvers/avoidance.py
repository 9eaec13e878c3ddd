"""The conflict-avoidance table of the improved CBS's low level, and the dive that uses it alone.

Among equally short paths the low level (:func:`ozonav.solvers.lowlevel.low_level`) takes the one
with the fewest conflicts against the other agents' paths (Sharon et al. 2015, sec. 4.3): the
table here says where they are (cells by time, where they park, which moves would swap with
theirs). :func:`dive` is that search's answer for an agent nothing constrains, found without a heap
when it exists.
"""

from __future__ import annotations

from collections import Counter
from itertools import chain, repeat
from operator import add, mul

from .compact import INF


def occupancy(paths, skip: int, n: int, memo: dict | None = None) -> tuple[dict[int, int], dict[int, int], set[int]]:
    """The conflict-avoidance table of every path but ``paths[skip]`` (``n`` cells per time).

    Returns ``(at, parked, swaps)``: how many agents are at ``cell`` at time ``t`` while moving
    (keyed ``t * n + cell``), from which time an agent stays at ``cell`` (its goal) for good, and
    the moves ``u -> v`` from ``t`` to ``t + 1`` that would swap with another agent's move
    ``v -> u`` (keyed ``(t * n + u) * n + v``, the low level's edge key). Swaps are conflicts as
    much as shared cells: a tie-break blind to them picked paths that collide head-on (CBSH2-RTC's
    table has them too; empty-8-8 k16: 40 -> 19 expanded nodes).

    ``memo`` (a dict the caller keeps) remembers each path's keys by its ``id``: a search shares
    one path tuple between many nodes, so its keys are computed once, not at every replan.

    >>> occupancy([(0, 1, 2), (3, 3)], 1, 4)
    ({0: 1, 5: 1}, {2: 2}, {25, 4})
    """
    at_keys, swap_keys = [], []
    parked: dict[int, int] = {}
    for i, p in enumerate(paths):
        if i == skip or p is None:
            continue
        last = len(p) - 1
        keys = None if memo is None else memo.get(id(p))
        if keys is None or keys[0] is not p:
            keys = (p, *path_keys(p, n))  # the entry keeps p alive, so its id stays its own
            if memo is not None:
                memo[id(p)] = keys
        at_keys.append(keys[1])
        swap_keys.append(keys[2])
        parked[p[last]] = min(parked.get(p[last], INF), last)
    return dict(Counter(chain.from_iterable(at_keys))), parked, set(chain.from_iterable(swap_keys))


def path_keys(p: tuple, n: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """One path's keys in :func:`occupancy`: ``t * n + p[t]`` while it moves (its last cell is
    parked), and ``(t * n + p[t + 1]) * n + p[t]``, the move that would swap with its step at ``t``
    (for a wait a key that no move looks up). Computed in C (``map``), not in a Python loop.

    >>> path_keys((0, 1, 2), 4)
    ((0, 5), (4, 25))
    """
    last, nn = len(p) - 1, n * n
    return (tuple(map(add, range(0, last * n, n), p[:last])),
            tuple(map(add, range(0, last * nn, nn), map(add, map(mul, p[1:], repeat(n)), p))))


def dive(h: list[int], start: int, goal: int, moves, n: int, at: dict, parked: dict, swaps) -> tuple[int, ...] | None:
    """The path :func:`~ozonav.solvers.lowlevel.low_level` finds when nothing constrains the agent and a shortest path
    without any conflict exists along its first choices, found without a heap (``None``: else).

    Without vertex, edge or "from" constraints (and an arrival window the shortest paths meet) the
    A* pops, after each state, its child of the same f and no new conflict with the smallest cell
    number, if there is one: such a child is deeper than every other open state of that f and
    conflict count. Following the same choice step by step gives the same path; the first step
    with no such child is where the A* would widen, and then the caller runs it.
    """
    path = [start]
    u, t = start, 0
    while u != goal:
        d = h[u] - 1
        nt = t + 1
        tkey, ebase = nt * n, (t * n + u) * n
        best = None
        for v in moves[u]:
            if h[v] == d and (best is None or v < best) and tkey + v not in at \
                    and not (v in parked and nt >= parked[v]) and ebase + v not in swaps:
                best = v
        if best is None:
            return None
        path.append(best)
        u, t = best, nt
    return tuple(path)


__all__ = ["occupancy", "path_keys", "dive"]
