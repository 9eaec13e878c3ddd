"""The fast low level of the improved CBS: constraint tables and space-time A* on the compact grid.

Everything here works on vertex indices ``y * W + x`` (ints) instead of ``(x, y)`` tuples, on
neighbour lists stored once as tuples, and on distance tables computed once per goal and shared by
every node of the constraint tree. A path is a tuple of ints, ``path[t]``; the agent stays at its
last cell afterwards.

Constraints are small named tuples, one agent's constraints a tuple of them:

:class:`NotAt` ``(cell, t)``
    not at ``cell`` at time ``t`` (a barrier of rectangle reasoning is a set of these);
:class:`NotMove` ``(u, v, t)``
    not moving ``u -> v`` between ``t`` and ``t + 1``;
:class:`NotDuring` ``(cell, lo, hi)``
    not at ``cell`` at any time ``lo <= t <= hi`` (corridor reasoning);
:class:`NotFrom` ``(cell, t)``
    not at ``cell`` at any time ``>= t`` (another agent sits on its goal there from ``t`` on);
:class:`ArriveAfter` ``(t)``
    arrive at the goal for good after ``t`` (the left branch of target reasoning);
:class:`ArriveBy` ``(t)``
    arrive at the goal for good by ``t`` (its right branch).

Each also carries its ``kind`` as a last field, so that two constraints of different kinds with
the same numbers (``NotAt(5, 3)``, ``NotFrom(5, 3)``) stay different as dictionary keys.

>>> from ozonav.grid import Grid
>>> g = Compact(Grid(3, 1))
>>> low_level(g, 0, 2, constraints=(NotAt(1, 1),))
(0, 0, 1, 2)
"""

from __future__ import annotations

import heapq
from typing import NamedTuple

from ..grid import Grid  # noqa: F401 - the doctests' maps
from .avoidance import dive
from .compact import INF, Compact, shortest_path  # noqa: F401 - the low level's grid, re-exported


class NotAt(NamedTuple):
    cell: int
    t: int
    kind: str = "not_at"


class NotMove(NamedTuple):
    u: int
    v: int
    t: int
    kind: str = "not_move"


class NotDuring(NamedTuple):
    cell: int
    lo: int
    hi: int
    kind: str = "not_during"


class NotFrom(NamedTuple):
    cell: int
    t: int
    kind: str = "not_from"


class ArriveAfter(NamedTuple):
    t: int
    kind: str = "arrive_after"


class ArriveBy(NamedTuple):
    t: int
    kind: str = "arrive_by"

class Table:
    """One agent's constraints, indexed for the search: forbidden (cell, t), moves, arrival window.

    ``min_arrival`` is the earliest time the agent may arrive at its goal for good (after the last
    vertex constraint on the goal and after any ``gt``), ``max_arrival`` the latest (``le``),
    ``last`` the last constrained time: after it every time step is alike.
    """

    __slots__ = ("vertex", "edge", "after", "min_arrival", "max_arrival", "last")

    def __init__(self, constraints: tuple, goal: int):
        vertex: set[tuple[int, int]] = set()
        edge: set[tuple[int, int, int]] = set()
        after: dict[int, int] = {}
        min_arrival, max_arrival, last = 0, INF, -1
        for c in constraints:
            kind = c.kind
            if kind == "not_at":
                vertex.add((c.cell, c.t))
                last = max(last, c.t)
                if c.cell == goal:
                    min_arrival = max(min_arrival, c.t + 1)
            elif kind == "not_move":
                edge.add((c.u, c.v, c.t))
                last = max(last, c.t)
            elif kind == "not_during":
                for t in range(c.lo, c.hi + 1):
                    vertex.add((c.cell, t))
                last = max(last, c.hi)
                if c.cell == goal:
                    min_arrival = max(min_arrival, c.hi + 1)
            elif kind == "not_from":
                after[c.cell] = min(after.get(c.cell, INF), c.t)
                last = max(last, c.t)
                if c.cell == goal:
                    min_arrival = INF  # it could never stay on its goal
            elif kind == "arrive_after":
                min_arrival = max(min_arrival, c.t + 1)
                last = max(last, c.t)
            elif kind == "arrive_by":
                max_arrival = min(max_arrival, c.t)
                last = max(last, c.t)
            else:
                raise ValueError(f"unknown constraint {c!r}")
        self.vertex, self.edge, self.after = vertex, edge, after
        self.min_arrival, self.max_arrival, self.last = min_arrival, max_arrival, last


def earliest_arrival(g: Compact, start: int, target: int, table: Table, *, cut: tuple[int, int] | None = None,
                     limit: int = INF) -> int:
    """The first time an agent obeying ``table`` can stand on ``target`` (``INF``: never).

    Space-time A* (distances to ``target`` as *h*; states after the table's last constrained
    time merge with their cell, where "from" cells are walls). Only vertex, edge and "from"
    constraints count (arrival windows concern the goal), so the value is a lower bound on any
    path of the agent's. ``cut = (u, v)`` forbids moving along that edge either way. The search
    stops at ``limit`` and returns it (still a lower bound) when the target is not reached before.

    >>> g = Compact(Grid(3, 1))
    >>> earliest_arrival(g, 0, 2, Table((NotAt(1, 1), NotAt(1, 2)), 2))
    4
    >>> earliest_arrival(g, 0, 2, Table((), 2), cut=(1, 2))
    1073741824
    >>> earliest_arrival(g, 0, 2, Table((NotAt(1, 1), NotAt(1, 2)), 2), limit=3)
    3
    """
    if start == target:
        return 0
    h = g.dist_to(target)
    if h[start] >= INF:
        return INF
    vertex, edge, after, moves = table.vertex, table.edge, table.after, g.moves
    banned = {cut, cut[::-1]} if cut is not None else ()
    cap = table.last + 1
    n = g.n
    heap = [(h[start], 0, start)]
    seen = {start}
    pop, push = heapq.heappop, heapq.heappush
    while heap:
        f, t, u = pop(heap)
        if f >= limit:
            return limit
        nt = t + 1
        for v in moves[u]:
            hv = h[v]
            if hv >= INF or (v, nt) in vertex or nt >= after.get(v, INF) or (
                    u != v and ((u, v, t) in edge or (u, v) in banned)):
                continue
            if v == target:
                return nt
            key = (nt if nt < cap else cap) * n + v
            if key in seen:
                continue
            seen.add(key)
            push(heap, (nt + hv, nt, v))
    return INF


def low_level(g: Compact, start: int, goal: int, *, constraints: tuple = (), table: Table | None = None,
              avoid=None, horizon: int = 0, stats: dict | None = None, clock=None) -> tuple[int, ...] | None:
    """A least-cost path obeying ``constraints``; among those, fewest conflicts with ``avoid``.

    Space-time A* ordered by ``(f, conflicts, -t)``: the conflict count of the path so far against
    the conflict-avoidance table ``avoid`` (see :func:`~ozonav.solvers.avoidance.occupancy`)
    breaks ties between equally short paths, which is what keeps the number of CBS nodes small
    (Sharon et al. 2015, sec. 4.3).
    States later than every constraint (and ``horizon``) are merged with their cell, so the search
    space is finite and an impossible agent is reported as ``None``. ``clock`` (a
    :class:`~ozonav.solvers.deadlines.Clock`) is checked every 1024 expansions.

    >>> g = Compact(Grid(2, 2))
    >>> low_level(g, 0, 3), low_level(g, 0, 3, avoid=({1 * 4 + 1: 1}, {}, set()))
    ((0, 1, 3), (0, 2, 3))
    >>> low_level(g, 0, 3, constraints=(ArriveBy(1),)) is None
    True
    """
    h = g.dist_to(goal)
    if h[start] >= INF:
        return None
    ct = table if table is not None else Table(constraints, goal)
    vertex, edge, after = ct.vertex, ct.edge, ct.after
    min_arrival, max_arrival = ct.min_arrival, ct.max_arrival
    if max_arrival < min_arrival or h[start] > max_arrival or (start, 0) in vertex or after.get(start, INF) <= 0:
        return None
    # After the last "from" time its cells are walls: distances around them are a better
    # (still admissible) h, and a cell that cannot reach the goal without them is a dead end.
    # g is the time, fixed by the state, so a heuristic that is admissible is enough for A*.
    wall_from, h_wall = INF, h
    if after:
        wall_from = max(after.values())
        h_wall = g.dist_to(goal, avoid=frozenset(after))
    at, parked, swaps = avoid if avoid is not None else ({}, {}, set())
    n, moves = g.n, g.moves
    if not vertex and not edge and not after and min_arrival <= h[start]:  # e.g. every root path
        path = dive(h, start, goal, moves, n, at, parked, swaps)
        if path is not None:
            if stats is not None:
                stats["low_expanded"] = stats.get("low_expanded", 0) + len(path)
            return path
    cap = max(ct.last, min_arrival, horizon) + 1
    n2 = 2 * n
    # Ints instead of tuples in the inner loop: (cell, t) -> t * n + cell, a move -> its key * n
    # + target; best values pack (t, conflicts) as t * SHIFT + conflicts (-1: closed).
    vkeys = {t * n + c for c, t in vertex}
    ekeys = {(t * n + u) * n + v for u, v, t in edge}
    SHIFT = 1 << 20
    # A state is (cellx, t); cellx = goal + n is the goal *reached by waiting on it* at or before
    # min_arrival: such a path arrived earlier than allowed, so that state is not an arrival (it
    # must leave again), while the goal entered by a move at the same time is (Li et al. 2021 keep
    # the same wait-at-goal flag). Heap entries (f, conflicts, -t, cellx, t); best[(cellx, capped
    # t)] = (t, conflicts) of the entry that may expand it, so stale entries are skipped and
    # parents stay consistent.
    open_heap = [(h[start], 0, 0, start, 0)]
    best = {start: 0}
    parent: dict[int, int] = {}
    expanded = 0
    phantom = goal + n
    pop, push = heapq.heappop, heapq.heappush
    while open_heap:
        f, conf, _, cellx, t = pop(open_heap)
        key = (t if t < cap else cap) * n2 + cellx
        if best.get(key) != t * SHIFT + conf:
            continue
        best[key] = -1  # closed
        expanded += 1
        if clock is not None and not expanded & 1023:
            clock.check()
        if cellx == goal and t >= min_arrival:
            path = [cellx]
            state = t * n2 + cellx
            while state in parent:
                state = parent[state]
                path.append(state % n2 % n)
            if stats is not None:
                stats["low_expanded"] = stats.get("low_expanded", 0) + expanded
            return tuple(reversed(path))
        cell = cellx if cellx < n else goal
        nt = t + 1
        capped = (nt if nt < cap else cap) * n2
        hh = h if nt < wall_from else h_wall
        tkey = nt * n
        ebase = (t * n + cell) * n
        here = t * n2 + cellx
        for nxt in moves[cell]:
            hn = hh[nxt]
            if hn >= INF or nt + hn > max_arrival or tkey + nxt in vkeys:
                continue
            if nxt != cell and ebase + nxt in ekeys:
                continue
            if after and nt >= after.get(nxt, INF):
                continue
            nxtx = nxt
            if nxt == goal and cell == goal and (cellx == phantom or nt <= min_arrival):
                nxtx = phantom
            nkey = capped + nxtx
            old = best.get(nkey)
            if old is not None and old < 0:
                continue
            nconf = conf + at.get(tkey + nxt, 0)
            if parked and nxt in parked and nt >= parked[nxt]:
                nconf += 1
            if nxt != cell and ebase + nxt in swaps:
                nconf += 1
            packed = nt * SHIFT + nconf
            if old is not None and old <= packed:
                continue
            best[nkey] = packed
            parent[nt * n2 + nxtx] = here
            f = nt + hn
            # Nothing arrives before min_arrival: a tighter bound that lets the search dive
            # (deepest first among equal f) instead of widening over every early state.
            push(open_heap, (f if f > min_arrival else min_arrival, nconf, -nt, nxtx, nt))
    if stats is not None:
        stats["low_expanded"] = stats.get("low_expanded", 0) + expanded
    return None


__all__ = ["Compact", "Table", "INF", "low_level", "shortest_path", "earliest_arrival", "NotAt", "NotMove", "NotDuring", "NotFrom",
           "ArriveAfter", "ArriveBy"]
