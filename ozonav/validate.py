"""Plan validation: every broken MAPF rule as a precise :class:`Finding`.

Three faces of one check: :func:`plan_findings` lists every finding, :func:`is_valid` answers
yes or no, :func:`check_plan` raises :class:`~ozonav.errors.InvalidPlanError` with the first
finding in its message and all of them in ``.findings``.

Rules (an agent stays at its last cell after its path ends, so a parked agent still collides):

- ``wrong_agent_count``: the plan has a different number of paths than the instance has agents;
- ``empty_path``: an agent has no cells at all;
- ``wrong_start`` / ``wrong_goal``: the first / last cell is not the agent's start / goal;
- ``bad_move``: a step that is not along an edge: off the grid, into a blocked cell, through a
  wall, or a jump to a cell that is not a neighbour;
- ``vertex``: two or more agents in one cell at one time;
- ``swap``: two agents exchange cells over one step;
- ``robust`` (only with ``robust=k > 0``): an agent enters a cell that another agent occupied
  during the last ``k`` steps (k = 1 forbids following).

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 1), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
>>> for finding in plan_findings(inst, [[(0, 0), (1, 0), (2, 0)], [(2, 0), (1, 0), (0, 0)]]):
...     print(finding)
vertex conflict: agents 1 and 2 at (1, 0) at t=1
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

from . import arguments
from .errors import InvalidPlanError, PlanError, PlanShapeError
from .grid import Instance, are_neighbours
from .limits import MAX_FINDINGS
from .types import Cell, Plan

#: The finding kinds, in the order findings of one time step are listed.
KINDS = ("wrong_agent_count", "empty_path", "wrong_start", "bad_move", "vertex", "swap",
         "robust", "wrong_goal")
RANK = {kind: i for i, kind in enumerate(KINDS)}


@dataclass(frozen=True)
class Finding:
    """One broken rule: its kind, the agents (code indices, from 0), cells and time involved.

    ``time`` is the time step of the violation (for a move or a swap, the time it arrives); it is
    ``None`` for findings about the plan as a whole.

    >>> f = Finding("vertex", (0, 1), ((3, 1),), 4, "vertex conflict: agents 1 and 2 at (3, 1) at t=4")
    >>> str(f)
    'vertex conflict: agents 1 and 2 at (3, 1) at t=4'
    >>> f.to_json()["agents"]
    [1, 2]
    """

    kind: str
    agents: tuple[int, ...]
    cells: tuple[Cell, ...]
    time: int | None
    message: str

    def __str__(self) -> str:
        return self.message

    def to_json(self) -> dict:
        """A JSON object; agents are numbered from 1 as in files and messages."""
        return {"kind": self.kind, "agents": [a + 1 for a in self.agents],
                "cells": [list(c) for c in self.cells], "time": self.time, "message": self.message}


def _names(agents) -> str:
    numbers = [str(a + 1) for a in agents]
    return numbers[0] if len(numbers) == 1 else ", ".join(numbers[:-1]) + " and " + numbers[-1]


def plan_fits(instance: Instance, plan: Plan, *, source: object = None, drawable: bool = False) -> list[list[Cell]]:
    """The plan as lists of ``(x, y)`` tuples if it is a plan for ``instance``'s agents, else PlanError.

    The one "plan fits the instance" check (validation, the display, ``ozonav check``): a list
    of one path per agent, each a list of ``[x, y]`` cells of whole numbers. With ``drawable``
    each path must also be non-empty, start at its agent's start and move along edges, which the
    display and the robots need (a conflict or a wrong goal can still be drawn).

    >>> from ozonav.grid import Grid, Instance
    >>> plan_fits(Instance(Grid(2, 1), [(0, 0)], [(1, 0)]), [[(0, 0)], [(1, 0)]], source="p.json")
    Traceback (most recent call last):
    ozonav.errors.PlanError: p.json: the plan has 2 paths, the instance has 1 agents
    """
    arguments.instance(instance)
    paths = arguments.plan(plan, PlanShapeError, source=source, empty_ok=not drawable)
    if len(paths) != instance.num_agents:
        raise PlanError(f"the plan has {len(paths)} paths, the instance has {instance.num_agents} agents",
                        path=source)
    if drawable:
        for agent, path in enumerate(paths):
            problem = next((f for t in range(len(path)) for f in _own_findings(instance, agent, path, t)
                            if f.kind != "wrong_goal"), None)
            if problem is not None:
                raise PlanError(str(problem), path=source)
    return paths


def _bad_move(instance: Instance, a: Cell, b: Cell) -> str | None:
    """Why a step from ``a`` to ``b`` is not along an edge, or None if it is."""
    grid = instance.grid
    if a == b or grid.has_edge(a, b):
        return None
    if not grid.in_bounds(b):
        return f"off the {grid.size} grid"
    if b in grid.blocked:
        return "into a blocked cell"
    if are_neighbours(a, b) and grid.is_free(a):
        return "through a wall"
    if are_neighbours(a, b):
        return "out of a cell that is not free"
    return f"a jump of {abs(a[0] - b[0]) + abs(a[1] - b[1])} cells"


def _own_findings(instance: Instance, agent: int, path: list[Cell], t: int) -> list[Finding]:
    """What one agent's non-empty path alone gets wrong at time ``t``: its start, its move, its goal."""
    findings = []
    start, goal = instance.starts[agent], instance.goals[agent]
    if t == 0 and path[0] != start:
        findings.append(Finding("wrong_start", (agent,), (path[0], start), 0,
                                f"wrong start: agent {agent + 1} starts at {path[0]}, its start is {start}"))
    if t and path[t] != path[t - 1]:
        why = _bad_move(instance, path[t - 1], path[t])
        if why:
            findings.append(Finding("bad_move", (agent,), (path[t - 1], path[t]), t,
                                    f"bad move: agent {agent + 1} moves {path[t - 1]} -> {path[t]} at t={t}: {why}"))
    if t == len(path) - 1 and path[-1] != goal:
        findings.append(Finding("wrong_goal", (agent,), (path[-1], goal), t,
                                f"wrong goal: agent {agent + 1} ends at {path[-1]} at t={t}, its goal is {goal}"))
    return findings


class Findings(list):
    """The findings of :func:`plan_findings`: a list, and ``truncated`` when more were left out."""

    truncated: bool = False


def plan_findings(instance: Instance, plan: Plan, *, robust: int = 0, source: object = None,
                  limit: int | None = None) -> Findings:
    """The rules the plan breaks, ordered by time, then kind (as in :data:`KINDS`), then agents.

    At most ``limit`` findings (``None``: :data:`~ozonav.limits.MAX_FINDINGS`), the first in that
    order; ``.truncated`` says that more were left out. The cost grows with the plan's cells and
    the findings listed, never with the pairs of agents that meet (3,000 agents on one cell are
    one finding per time step, found in one pass).

    A plan with the wrong number of paths gets only the ``wrong_agent_count`` finding: its paths
    cannot be matched to the agents. Empty paths are reported and left out of the other checks.

    Raises
    ------
    PlanShapeError
        if the plan is not a list of paths of cells of whole numbers (``source`` names the file);
    ArgumentTypeError, ArgumentValueError
        if ``instance`` is not an Instance or ``robust`` not a whole number from 0 to 100.
    """
    robust = arguments.robust(robust)
    limit = MAX_FINDINGS if limit is None else arguments.whole(limit, "limit", 1)
    findings = Findings()
    try:
        paths = plan_fits(instance, plan, source=source)
    except PlanShapeError:
        raise
    except PlanError as error:                         # not a plan for these agents
        findings.append(Finding("wrong_agent_count", (), (), None, error.message))
        return findings
    findings += [Finding("empty_path", (a,), (), None, f"agent {a + 1}: the path is empty")
                 for a, path in enumerate(paths) if not path][:limit + 1]
    # Agents by path length, longest first: the ones still moving at time t are a prefix.
    order = sorted((a for a, path in enumerate(paths) if path), key=lambda a: -len(paths[a]))
    horizon = len(paths[order[0]]) if order else 0
    parked: dict[Cell, list[int]] = {}                 # agents whose path has ended, by their last cell
    crowded: set[Cell] = set()                         # cells of two or more parked agents
    history: list[dict[Cell, list[int]]] = []          # the moving agents' cells of the last `robust` steps
    moving = len(order)
    for t in range(horizon):
        if len(findings) > limit:
            break
        while moving and len(paths[order[moving - 1]]) <= t:
            moving -= 1
            agent = order[moving]
            cell = paths[agent][-1]
            parked.setdefault(cell, []).append(agent)
            if len(parked[cell]) > 1:
                crowded.add(cell)
        active = sorted(order[:moving])
        room = limit + 1 - len(findings)
        found = _findings_at(instance, paths, t, active, parked, crowded, history, robust, room)
        findings += sorted(found, key=lambda f: (RANK[f.kind], f.agents, f.cells))
        if robust:
            history = history[-(robust - 1):] if robust > 1 else []
            history.append(_by_cell((a, paths[a][t]) for a in active))
    if len(findings) > limit:
        del findings[limit:]
        findings.truncated = True
    return findings


def _by_cell(pairs) -> dict[Cell, list[int]]:
    by_cell: dict[Cell, list[int]] = {}
    for agent, cell in pairs:
        by_cell.setdefault(cell, []).append(agent)
    return by_cell


def _findings_at(instance, paths, t, active, parked, crowded, history, robust, room) -> list[Finding]:
    """The findings of time ``t`` (``active``: the agents whose path lasts past ``t``, ascending),
    each kind cut off after ``room`` (later kinds are not looked for once ``room`` are found)."""
    found = [f for agent in active for f in _own_findings(instance, agent, paths[agent], t)]
    here = _by_cell((a, paths[a][t]) for a in active)
    groups = {cell: sorted(agents + parked.get(cell, [])) for cell, agents in here.items()}
    groups.update((cell, sorted(parked[cell])) for cell in crowded if cell not in here)
    for cell, agents in groups.items():
        if len(agents) > 1:
            found.append(Finding("vertex", tuple(agents), (cell,), t,
                                 f"vertex conflict: agents {_names(agents)} at {cell} at t={t}"))
    if t == 0 or len(found) >= room:
        return found
    movers = [a for a in active if paths[a][t] != paths[a][t - 1]]
    moves = _by_cell((a, (paths[a][t - 1], paths[a][t])) for a in movers)     # (from, to) -> agents
    swaps = 0
    for agent in movers:
        a_cell, b_cell = paths[agent][t - 1], paths[agent][t]
        back = moves.get((b_cell, a_cell), ())
        for other in back[bisect.bisect_right(back, agent):]:
            if swaps >= room:
                return found
            swaps += 1
            found.append(Finding("swap", (agent, other), (a_cell, b_cell), t,
                                 f"swap conflict: agents {agent + 1} and {other + 1} swap {a_cell} <-> {b_cell} "
                                 f"between t={t - 1} and t={t}"))
    if not robust or len(found) >= room:
        return found
    window: dict[Cell, list[tuple[int, int]]] = {}    # cell -> (agent, last time there), not there now
    entered = 0
    for agent in movers:
        cell, came_from = paths[agent][t], paths[agent][t - 1]
        if cell not in window:
            last: dict[int, int] = {}
            for s, by_cell in zip(range(t - len(history), t), history):
                for other in by_cell.get(cell, ()):
                    last[other] = s
            now = set(groups.get(cell, ()))
            window[cell] = sorted((o, s) for o, s in last.items() if o not in now)
        partners = set(moves.get((cell, came_from), ()))
        for other, s in window[cell]:
            if other == agent or other in partners:
                continue                              # itself, or already a swap conflict
            if entered >= room:
                return found
            entered += 1
            found.append(Finding("robust", (agent, other), (cell,), t,
                                 f"{robust}-robustness: agent {agent + 1} enters {cell} at t={t}, "
                                 f"agent {other + 1} was there at t={s}"))
    return found


def is_valid(instance: Instance, plan: Plan, *, robust: int = 0) -> bool:
    """Whether the plan breaks no rule.

    >>> from ozonav.grid import Grid, Instance
    >>> is_valid(Instance(Grid(2, 1), [(0, 0)], [(1, 0)]), [[(0, 0), (1, 0)]])
    True
    """
    return not plan_findings(instance, plan, robust=robust, limit=1)


def check_plan(instance: Instance, plan: Plan, *, robust: int = 0, source: object = None) -> None:
    """Raise :class:`~ozonav.errors.InvalidPlanError` if the plan breaks a rule.

    >>> from ozonav.grid import Grid, Instance
    >>> check_plan(Instance(Grid(2, 1), [(0, 0)], [(1, 0)]), [[(0, 0)]])
    Traceback (most recent call last):
    ...
    ozonav.errors.InvalidPlanError: wrong goal: agent 1 ends at (0, 0) at t=0, its goal is (1, 0)
    """
    findings = plan_findings(instance, plan, robust=robust, source=source)
    if findings:
        more = (" (and more)" if findings.truncated else
                f" (and {len(findings) - 1} more)" if len(findings) > 1 else "")
        raise InvalidPlanError(f"{findings[0]}{more}", findings, path=source)


__all__ = ["Finding", "Findings", "KINDS", "plan_fits", "plan_findings", "is_valid", "check_plan"]
