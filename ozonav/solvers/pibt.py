"""PIBT: Priority Inheritance with Backtracking, a rule-based MAPF solver for hundreds of agents.

PIBT (Okumura et al., AIJ 2022) plans one time step at a time. Every agent has a priority that
grows by one each step it is away from its goal (and drops back to its fractional tie-breaker on
the goal). In order of priority, each agent picks the free neighbour (or its own cell) closest to
its goal. If an agent that has not moved yet stands there, the picker lends it its priority: the
lower agent must move out of the way first, recursively (*inheritance*). If it cannot, the picker
tries its next cell (*backtracking*). No step ever has a vertex or swap conflict.

Fast and scalable, but neither optimal nor complete for one-shot MAPF: each step is greedy, an
agent may leave its goal to let another pass, and on a crowded or narrow map the agents can
circle forever without all standing on their goals at once. :func:`pibt` then stops at
``max_steps`` with status ``limit`` (never ``unsolvable``: PIBT cannot prove anything).

>>> from ozonav.grid import Grid, Instance
>>> r = pibt(Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)]), seed=0)
>>> r.status.value, r.makespan        # valid, not optimal: the optimal makespan is 4
('solved', 6)
"""

from __future__ import annotations

import time

import numpy as np

from ..grid import Instance
from ..plan import trimmed
from ..search import distance_table
from ..types import Cell, Plan
from .result import Result, Status


def pibt_step(instance: Instance, here: list[Cell], priorities: list[float], dist: list[dict[Cell, int]],
              rng: np.random.Generator) -> list[Cell]:
    """Where every agent goes next from ``here`` (one PIBT step, Okumura et al. 2022, Alg. 1).

    ``priorities[i]`` orders the agents (highest first); ``dist[i]`` is agent ``i``'s distance
    table to its goal. The returned cells have no vertex and no swap conflict with ``here``.
    """
    grid = instance.grid
    occupied_now = {cell: i for i, cell in enumerate(here)}
    occupied_next: dict[Cell, int] = {}
    nxt: list[Cell | None] = [None] * len(here)

    def choose(i: int) -> bool:
        """PIBT(a_i): move agent i (and whoever it pushes); False if i must stay."""
        candidates = [here[i], *grid.neighbours(here[i])]
        rng.shuffle(candidates)  # random tie-break among equally close cells (seeded)
        candidates.sort(key=lambda c: dist[i][c])
        for v in candidates:
            if v in occupied_next:
                continue
            j = occupied_now.get(v)
            if j is not None and nxt[j] == here[i]:
                continue  # j already moves into i's cell: going to v would be a swap
            nxt[i] = v
            occupied_next[v] = i
            if j is not None and j != i and nxt[j] is None and not choose(j):
                continue  # j could not leave v (it stays there now): try i's next cell
            return True
        nxt[i] = here[i]
        occupied_next[here[i]] = i
        return False

    for i in sorted(range(len(here)), key=lambda a: -priorities[a]):
        if nxt[i] is None:
            choose(i)
    return nxt  # type: ignore[return-value]


def pibt(instance: Instance, *, seed: int = 0, max_steps: int | None = None) -> Result:
    """A valid plan by PIBT, or status ``limit`` when not every agent is on its goal by ``max_steps``.

    Parameters
    ----------
    seed
        Seeds the tie-breakers (initial priorities, equally close cells): same seed, same plan.
    max_steps
        The most time steps to simulate (default: ``4 * cells``, enough on open maps).

    >>> from ozonav.grid import Grid, Instance
    >>> r = pibt(Instance(Grid(3, 1), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)]), max_steps=50)
    >>> r.status.value, r.reason
    ('limit', 'not every agent on its goal after 50 steps (PIBT is not complete)')
    """
    began = time.perf_counter()
    rng = np.random.default_rng(seed)
    n = instance.num_agents
    limit = 4 * len(instance.grid.cells) if max_steps is None else max_steps
    dist = [distance_table(instance.grid, g) for g in instance.goals]
    for i, (s, g) in enumerate(zip(instance.starts, instance.goals)):
        if s not in dist[i]:
            return Result(Status.UNSOLVABLE, None, "pibt", "soc", time.perf_counter() - began, {},
                          reason=f"agent {i + 1} cannot reach its goal {g} from {s}")
    # Priority: steps spent away from the goal plus a unique tie-breaker in [0, 1).
    priorities = list(rng.permutation(n) / max(n, 1))
    here = list(instance.starts)
    history: list[list[Cell]] = [[c] for c in here]
    steps = 0
    while any(c != g for c, g in zip(here, instance.goals)):
        if steps >= limit:
            return Result(Status.LIMIT, None, "pibt", "soc", time.perf_counter() - began, {"steps": steps},
                          reason=f"not every agent on its goal after {limit} steps (PIBT is not complete)")
        for i in range(n):
            priorities[i] = priorities[i] % 1 if here[i] == instance.goals[i] else priorities[i] + 1
        here = pibt_step(instance, here, priorities, dist, rng)
        for path, c in zip(history, here):
            path.append(c)
        steps += 1
    plan: Plan = [trimmed(p) for p in history]
    return Result(Status.SOLVED, plan, "pibt", "soc", time.perf_counter() - began, {"steps": steps})


__all__ = ["pibt", "pibt_step"]
