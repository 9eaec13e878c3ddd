"""Oscillations: an agent steps into a cell and straight back (A -> B -> A), and their removal.

Sum of costs does not charge an agent for moving instead of waiting, so optimal plans may contain
such back-and-forth steps (thesis, Section 4.3.3). An Ozobot cannot make the U-turn in one time
step, so the thesis removed them by hand. :func:`remove_oscillations` does it automatically: it
turns ``A -> B -> A`` into ``A -> A -> A`` (two waits) wherever the plan stays valid.

Some oscillations are *needed*: the agent has to get out of the way into B exactly then (the
corridor of thesis Figure 4.11). :func:`wait_before_turning_back` makes those robot-friendly at
one step more: ``A -> B -> B -> A``, a wait on B before turning back, where the display flashes the
U-turn Color Code.

>>> plan = [[(0, 0), (1, 0), (0, 0), (0, 1)]]
>>> find_oscillations(plan)
[agent 1 at t=1]
>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(2, 2), [(0, 0)], [(0, 1)])
>>> remove_oscillations(inst, plan)
([[(0, 0), (0, 0), (0, 0), (0, 1)]], 1)
"""

from __future__ import annotations

from typing import NamedTuple

from .errors import PlanError
from .grid import Instance
from .plan import position
from .types import Plan
from .validate import is_valid


class Oscillation(NamedTuple):
    """An oscillation: ``agent`` (a code index, from 0: ``plan[agent]``) is at B at time ``t``.

    Like a :class:`~ozonav.validate.Finding` it prints agents numbered from 1, as the messages,
    files and screens do, so a printed list reads beside ``agent 1``, ``agent 2`` ...; it
    unpacks and compares as the pair ``(agent, t)``.

    >>> found = Oscillation(1, 3)
    >>> found, found == (1, 3), found.agent
    (agent 2 at t=3, True, 1)
    """

    agent: int
    t: int

    def __repr__(self) -> str:
        return f"agent {self.agent + 1} at t={self.t}"


def find_oscillations(plan: Plan) -> list[Oscillation]:
    """Every oscillation: the agent is at B at time ``t``, at A before and after.

    >>> find_oscillations([[(5, 5)], [(0, 0), (1, 0), (0, 0), (1, 0), (0, 0)]])
    [agent 2 at t=1, agent 2 at t=2, agent 2 at t=3]
    """
    return [Oscillation(agent, t) for agent, path in enumerate(plan)
            for t in range(1, len(path) - 1) if path[t - 1] == path[t + 1] != path[t]]


def count_oscillations(plan: Plan) -> int:
    """How many times an agent enters a cell and returns at the next step.

    >>> count_oscillations([[(0, 0), (1, 0), (0, 0)], [(2, 0), (2, 1), (2, 2)]])
    1
    """
    return len(find_oscillations(plan))


def _may_wait(plan: Plan, agent: int, t: int, robust: int) -> bool:
    """Whether ``agent`` may stay at ``plan[agent][t - 1]`` at time ``t`` instead of stepping out.

    The agent now waits from ``t - 1`` to ``t + 1``, so it makes no move that could swap; it only
    occupies its cell at ``t`` too. That cell must then be free of every other agent at ``t`` and,
    for k-robust plans, during ``[t - k, t + k]`` (nobody may enter it within k steps).
    """
    cell = plan[agent][t - 1]
    return all(position(other, s) != cell
               for j, other in enumerate(plan) if j != agent
               for s in range(max(0, t - robust), t + robust + 1))


def remove_oscillations(instance: Instance, plan: Plan, *, robust: int = 0) -> tuple[Plan, int]:
    """The plan with oscillations replaced by waits where it stays valid, and how many went.

    Parameters
    ----------
    plan
        A valid plan (classic, or ``robust``-robust) of ``instance``.
    robust
        Keep the plan ``k``-robust: a wait is only put where no other agent comes within ``k``
        steps.

    The result is valid whenever ``plan`` was. Each replacement keeps every path's length and no
    agent's cost grows (an oscillation off the goal at the very end even lowers it). Passes
    repeat until no oscillation can be removed, in a fixed order (latest time first, then agent).
    """
    paths = [list(p) for p in plan]
    if len(paths) != instance.num_agents:
        raise PlanError(f"the plan has {len(paths)} paths, the instance has {instance.num_agents} agents")
    removed = 0
    changed = True
    while changed:
        changed = False
        # Latest first, and rescan after each change: in A -> B -> A -> B (an agent dithering
        # next to its goal) the last one goes first so the agent ends up waiting on its goal, and
        # a wait that another agent's oscillation blocked gets a second chance once that one went.
        for agent, t in sorted(find_oscillations(paths), key=lambda found: (-found[1], found[0])):
            if _may_wait(paths, agent, t, robust):
                paths[agent][t] = paths[agent][t - 1]
                removed += 1
                changed = True
                break
    return paths, removed


def wait_before_turning_back(instance: Instance, plan: Plan, *, robust: int = 0) -> tuple[Plan, int]:
    """The plan with each oscillation made a wait on B before turning back, and how many changed.

    First :func:`remove_oscillations` (free where possible); then, earliest first, each oscillation
    left (agent at B at ``t``, at A before and after) becomes ``A -> B -> B -> A``: the agent waits
    one step on B and the rest of its path comes one step later. That costs the agent one step
    and is kept only where the whole plan stays valid (``robust``-robust); other oscillations stay.

    >>> from ozonav.grid import Grid, Instance
    >>> corridor = Instance(Grid(5, 2, blocked={(0, 0), (1, 0), (3, 0), (4, 0)}), [(0, 1), (4, 1)], [(4, 1), (0, 1)])
    >>> plan = [[(0, 1), (1, 1), (2, 1), (2, 0), (2, 1), (3, 1), (4, 1)],
    ...         [(4, 1), (3, 1), (3, 1), (2, 1), (1, 1), (0, 1)]]
    >>> friendly, changed = wait_before_turning_back(corridor, plan)
    >>> changed, friendly[0]
    (1, [(0, 1), (1, 1), (2, 1), (2, 0), (2, 0), (2, 1), (3, 1), (4, 1)])
    """
    paths, _ = remove_oscillations(instance, plan, robust=robust)
    changed, tried = 0, set()
    while True:
        left = [found for found in find_oscillations(paths) if found not in tried]
        if not left:
            return paths, changed
        agent, t = min(left, key=lambda found: (found[1], found[0]))
        candidate = [list(p) for p in paths]
        candidate[agent] = paths[agent][:t + 1] + paths[agent][t:]
        if is_valid(instance, candidate, robust=robust):
            paths, changed = candidate, changed + 1
            tried = {(a, s + (a == agent and s > t)) for a, s in tried}
        else:
            tried.add((agent, t))


__all__ = ["Oscillation", "find_oscillations", "count_oscillations", "remove_oscillations", "wait_before_turning_back"]
