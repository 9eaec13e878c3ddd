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
  ``delta - C_i`` steps, ``C_i`` the cover of the pairs without ``i``: :class:`PairBounds` turns
  that into one extra assumption per agent (``not late(i, shortest_i + cap)``), which the solver
  propagates before any search.

Both are sound (they only cut plans no bound admits), so the SAT answers stay optimal; they cut
the unsatisfiable calls, where the time goes. A pair CBS that runs out of its node budget gives
``w_ij = 0`` (still sound); one that proves the pair unsolvable proves the instance unsolvable.
The pairs are computed only on small instances (:data:`PAIR_WORK`): there the gap is large and
the pairs are cheap; on a big open map the shortest distances are already close.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
>>> bounds = PairBounds.of(inst, robust=0, shortest=[2, 2])
>>> bounds.weights, bounds.extra, bounds.caps(3)
({(0, 1): 2}, 2, [3, 3])
"""

from __future__ import annotations

import time
from itertools import combinations
from typing import NamedTuple

from ..grid import Instance
from .heuristics import min_vertex_cover
from .result import Status

#: Pairs are weighed only when ``pairs x free cells`` is at most this (a classroom map: 15 x 18).
PAIR_WORK = 200_000
#: Node budget of one pair's CBS (deterministic: a budget of nodes, not of seconds).
PAIR_NODE_LIMIT = 500


class PairBounds(NamedTuple):
    """The pair weights ``{(i, j): w_ij}`` of an instance and their vertex cover ``extra``."""

    weights: dict[tuple[int, int], int]
    extra: int
    #: Per agent, the vertex cover of the pairs without it.
    without: tuple[int, ...]
    unsolvable: str | None = None

    @classmethod
    def of(cls, instance: Instance, *, robust: int, shortest: list[int],
           deadline: float | None = None) -> PairBounds:
        """Weigh every pair (see the module doc); none when the instance is too large."""
        from .cbs_fast import cbs_fast
        n = instance.num_agents
        weights: dict[tuple[int, int], int] = {}
        if n < 2 or n * (n - 1) // 2 * len(instance.grid.cells) > PAIR_WORK:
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
        without = tuple(min_vertex_cover({p: w for p, w in weights.items() if i not in p})
                        for i in range(n))
        return cls(weights, min_vertex_cover(weights), without)

    def caps(self, delta: int) -> list[int]:
        """The most steps each agent may be late when all of them together may be ``delta``."""
        return [delta - cover for cover in self.without]


__all__ = ["PairBounds", "PAIR_WORK", "PAIR_NODE_LIMIT"]
