"""Pairwise lower bounds for the sum-of-costs SAT search: start near the optimum, cap each agent.

MDD-SAT starts at the sum of the agents' shortest distances, which on a dense classroom map is far
below the optimum (``6x3_6a``: 57 against 90); every bound in between is one unsatisfiable SAT
call. Two agents alone, without the others, already need some *extra* steps ``w_ij`` over their
shortest distances (their own optimum, by a two-agent :func:`~ozonav.solvers.cbs_fast.cbs_fast`).
Any conflict-free plan of all the agents contains one of those two, so the delays
``d_i = cost_i - shortest_i`` of every plan obey ``d_i + d_j >= w_ij`` for every pair; hence, as in
the WDG heuristic of CBS (Li et al. 2019):

* the sum of costs is at least ``sum(shortest) + C``, where ``C`` is the minimum weighted vertex
  cover of the pair graph (:func:`~ozonav.solvers.heuristics.min_vertex_cover`): the SAT search
  starts there;
* under the bound ``sum(shortest) + delta`` agent ``i`` can be late at most
  ``delta - C_i`` steps, ``C_i`` the cover of the pairs without ``i``
  (:attr:`PairBounds.without`): its time-expanded graph ends ``C_i`` steps earlier
  (:class:`~ozonav.solvers.sat_teg.Teg`'s ``reserve``), a smaller formula for every bound.

A second bound looks at *cut cells*: a cell ``v`` on every path from an agent's start to its goal
(the one door of the thesis's evacuation room). Every agent of that set ``S_v`` first reaches
``v`` no earlier than ``r = dist(start, v)``, and no two can be there within ``robust + 1``
steps of each other; their delays add up to at least those of the schedule that lets them
through in order of ``r``, each as early as allowed (with equal spacing that order is optimal:
swapping two out of order keeps the sum). The cut bound of ``S_v`` plus the pair cover of the
pairs outside ``S_v`` is a lower bound too; the best of all of them is used.

Both are sound (they only cut plans no bound admits), so the SAT answers stay optimal; they cut
the unsatisfiable calls, where the time goes. A pair CBS that runs out of its node budget gives
``w_ij = 0`` (still sound); one that proves the pair unsolvable proves the instance unsolvable.
The pairs are computed only on small instances (:data:`PAIR_WORK`): there the gap is large and
the pairs are cheap; on a big open map the shortest distances are already close.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
>>> bounds = PairBounds.of(inst, robust=0, shortest=[2, 2])
>>> bounds.weights, bounds.extra, bounds.without
({(0, 1): 2}, 2, (0, 0))
>>> door = Instance(Grid(3, 3, blocked={(1, 0), (1, 2)}), [(0, 0), (0, 2)], [(2, 0), (2, 2)])
>>> _cuts(door, 0, None)                 # (cut cell, [(agent, its first possible time there)])
[((0, 1), [(0, 1), (1, 1)]), ((1, 1), [(0, 2), (1, 2)]), ((2, 1), [(0, 3), (1, 3)])]
>>> _schedule_delay([2, 2, 3], robust=1)  # through at 2, 4 and 6: 0 + 2 + 3 steps late
5
"""

from __future__ import annotations

import time
from itertools import combinations
from typing import NamedTuple

from ..grid import Instance
from .heuristics import min_vertex_cover
from .result import Status

#: Pairs are weighed only when ``pairs x width x height`` is at most this (the classroom maps: at
#: most 15 x 50; random-32-32-10 with 10 agents, 45 x 1024, gains nothing and would pay 0.2 s).
PAIR_WORK = 5_000
#: Cut cells are looked for only when ``(width x height)^2 x agents`` is at most this.
CUT_WORK = 2_000_000
#: Node budget of one pair's CBS (deterministic: a budget of nodes, not of seconds).
PAIR_NODE_LIMIT = 500


class PairBounds(NamedTuple):
    """The pair weights ``{(i, j): w_ij}`` of an instance and their vertex cover ``extra``."""

    weights: dict[tuple[int, int], int]
    extra: int
    #: Per agent, the lower bound (pairs and cuts) on the delays of the other agents.
    without: tuple[int, ...]
    unsolvable: str | None = None

    @classmethod
    def of(cls, instance: Instance, *, robust: int, shortest: list[int],
           deadline: float | None = None) -> PairBounds:
        """Weigh every pair (see the module doc); none when the instance is too large."""
        from .cbs_fast import cbs_fast
        n = instance.num_agents
        weights: dict[tuple[int, int], int] = {}
        if n < 2 or not classroom_sized(instance):
            return cls(weights, 0, (0,) * n)
        for i, j in combinations(range(n), 2):
            left = None if deadline is None else deadline - time.perf_counter()
            if left is not None and left <= 0:
                break  # the SAT loop reads the clock next and stops at its limit
            pair = Instance(instance.grid, [instance.starts[i], instance.starts[j]],
                            [instance.goals[i], instance.goals[j]])
            result = cbs_fast(pair, robust=robust, node_limit=PAIR_NODE_LIMIT, time_limit=left)
            if result.status is Status.UNSOLVABLE:
                return cls({}, 0, (0,) * n, f"agents {i + 1} and {j + 1} alone have no plan: {result.reason}")
            if result.status is Status.SOLVED and result.sum_of_costs > shortest[i] + shortest[j]:
                weights[(i, j)] = result.sum_of_costs - shortest[i] - shortest[j]
        cuts = _cuts(instance, robust, deadline)

        def bound(agents: frozenset[int]) -> int:
            pairs = {p: w for p, w in weights.items() if p[0] in agents and p[1] in agents}
            best = min_vertex_cover(pairs)
            for _, releases in cuts:
                inside = [r for i, r in releases if i in agents]
                outside = {p: w for p, w in pairs.items() if not any(i == a for i, _ in releases
                                                                       for a in p)}
                best = max(best, _schedule_delay(inside, robust) + min_vertex_cover(outside))
            return best

        everyone = frozenset(range(n))
        return cls(weights, bound(everyone), tuple(bound(everyone - {i}) for i in range(n)))



def classroom_sized(instance: Instance) -> bool:
    """Whether the pairs are weighed: ``pairs x width x height`` at most :data:`PAIR_WORK`."""
    n, grid = instance.num_agents, instance.grid  # the area, not grid.cells: slow on a huge map
    return n * (n - 1) // 2 * grid.width * grid.height <= PAIR_WORK


def _cuts(instance: Instance, robust: int, deadline: float | None) -> list[tuple]:
    """Per cut cell, ``(agent, dist(start, cell))`` of the agents that must pass it (two or more)."""
    from ..search import distance_table
    grid, cuts = instance.grid, []
    if (grid.width * grid.height) ** 2 * instance.num_agents > CUT_WORK:
        return cuts
    from_start = [distance_table(grid, s) for s in instance.starts]
    to_goal = [distance_table(grid, g) for g in instance.goals]
    for v in sorted(grid.cells):
        if deadline is not None and time.perf_counter() > deadline:
            break
        releases = []
        for i, (s, g) in enumerate(zip(instance.starts, instance.goals)):
            if v != g and from_start[i].get(v, -1) + to_goal[i].get(v, -1) == to_goal[i].get(s, -2) \
                    and (v == s or not _reaches(grid, s, g, v)):
                releases.append((i, from_start[i][v]))
        if len(releases) > 1:
            cuts.append((v, releases))
    return cuts


def _reaches(grid, source, target, banned) -> bool:
    """Whether ``target`` can be reached from ``source`` without passing ``banned``."""
    from ..search import breadth_first
    return any(target in layer for layer in breadth_first(source, grid.neighbours, {banned}))


def _schedule_delay(releases: list[int], robust: int) -> int:
    """Least total wait for agents released at ``releases`` through one cell, ``robust + 1`` apart."""
    total, last = 0, None
    for r in sorted(releases):
        t = r if last is None else max(r, last + robust + 1)
        total, last = total + t - r, t
    return total


__all__ = ["PairBounds", "classroom_sized", "PAIR_WORK", "PAIR_NODE_LIMIT"]
