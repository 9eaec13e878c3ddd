"""Prioritized planning: agents one after another, each avoiding the ones planned before it.

Prioritized planning (Erdmann and Lozano-Pérez 1987; Silver 2005) fixes an order of the agents.
The first plans its shortest path alone; every later agent plans a shortest path by space-time A*
that avoids the cells and the moves of all earlier agents, which stand on their goals forever
once they have arrived. It is fast and every plan it returns is valid, but it is neither
complete nor optimal: an early agent never gives way, so a later one may find no path at all,
although a plan exists (:func:`fails_in_every_order` finds such instances).

A failure is therefore not a proof that no plan exists: the result then has status ``limit`` and
a reason that names the agent that found no path.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
>>> r = prioritized(inst)
>>> r.status.value, r.sum_of_costs, r.plan[1]
('solved', 6, [(2, 0), (2, 1), (1, 1), (0, 1), (0, 0)])
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from itertools import permutations

from ..grid import Instance
from ..plan import position
from ..search import EdgeConstraint, VertexConstraint, distance_table, space_time_astar
from ..types import Path
from .result import Result, Status


def avoidance_constraints(agent: int, planned: Sequence[Path], horizon: int) -> list:
    """The constraints that keep ``agent`` clear of the ``planned`` paths up to ``horizon``.

    A vertex constraint for every cell an earlier agent occupies at ``t = 0 .. horizon`` (it stays
    on its goal after its path ends) and an edge constraint against every swap with one of its moves.

    >>> [str(c) for c in avoidance_constraints(1, [[(0, 0), (1, 0)]], 1)]
    ['agent 2 not at (0, 0) at t=0', 'agent 2 not at (1, 0) at t=1', 'agent 2 not (1, 0)->(0, 0) at t=0']
    """
    constraints: list = []
    for path in planned:
        constraints += [VertexConstraint(agent, position(path, t), t) for t in range(horizon + 1)]
        constraints += [EdgeConstraint(agent, path[t + 1], path[t], t) for t in range(len(path) - 1)
                        if path[t + 1] != path[t]]
    return constraints


def prioritized(instance: Instance, *, order: Sequence[int] | None = None) -> Result:
    """A valid plan by prioritized planning in ``order`` (default: the instance's agent order).

    Agent ``order[k]`` avoids agents ``order[0..k-1]``. Its latest allowed arrival is the longest
    earlier path plus the number of free cells: after the earlier agents have parked the map is
    static, so if this agent has any path among them it has one that arrives by then. Within this
    order the search is therefore exact; the only incompleteness is the order itself.

    The plan lists the paths in instance order. ``stats["order"]`` is the order used (agents from
    0), and on failure ``stats["failed_agent"]`` the agent that found no path.
    """
    began = time.perf_counter()
    k = instance.num_agents
    order = list(range(k)) if order is None else [int(a) for a in order]
    if sorted(order) != list(range(k)):
        raise ValueError(f"order must list each of the {k} agents once (from 0), not {order}")
    grid = instance.grid
    paths: dict[int, Path] = {}
    stats: dict = {"order": order}
    for agent in order:
        planned = [paths[a] for a in paths]
        horizon = max((len(p) - 1 for p in planned), default=0) + len(grid.cells)
        goal = instance.goals[agent]
        path = space_time_astar(grid, instance.starts[agent], goal, agent=agent, max_time=horizon,
                                constraints=avoidance_constraints(agent, planned, horizon),
                                heuristic=distance_table(grid, goal))
        if path is None:
            stats["failed_agent"] = agent
            before = ", ".join(str(a + 1) for a in paths) or "none"
            return Result(Status.LIMIT, None, "prioritized", "soc", time.perf_counter() - began, stats,
                          reason=f"agent {agent + 1} finds no path around the agents planned before it "
                                 f"({before}); prioritized planning is incomplete, so a plan may still exist")
        paths[agent] = path
    return Result(Status.SOLVED, [paths[a] for a in range(k)], "prioritized", "soc",
                  time.perf_counter() - began, stats)


def fails_in_every_order(instance: Instance) -> bool:
    """Whether prioritized planning finds no plan in any of the ``k!`` agent orders.

    >>> from ozonav.grid import Grid, Instance
    >>> fails_in_every_order(Instance(Grid(3, 2), [(0, 0), (2, 0)], [(2, 0), (0, 0)]))
    False
    """
    return not any(prioritized(instance, order=o).solved for o in permutations(range(instance.num_agents)))


__all__ = ["prioritized", "avoidance_constraints", "fails_in_every_order"]
