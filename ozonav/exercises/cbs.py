"""Checkers of notebook 04: the CBS high level written by the student, on top of the library's low level.

>>> from ozonav.solvers.cbs import first_conflict
>>> check_first_conflict(first_conflict)
not yet: your function calls the library's ozonav.solvers.cbs.first_conflict, the function this exercise asks you to write: calling it is not an answer.
  hint: write it yourself from the building blocks the notebook names; the library's own comes after the exercise.
Verdict(False)
>>> check_cbs(lambda instance: None)
not yet: my_cbs returned None: not done yet.
  hint: start from the root (every agent's space-time A* path with no constraints) and a heap of nodes.
Verdict(False)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..grid import Grid, Instance
from ..plan import position, sum_of_costs
from ..types import Plan
from ._common import SEED, _call, _verdict, random_instance, random_plan
from ._guard import CONFLICTS, SOLVERS

#: What usually keeps a student's CBS from ending on a solvable map.
ENDLESS_CBS = ("the constraint tree never closes: usually children that drop their parent's constraints "
               "(each child needs all of them plus its new one), one child per conflict instead of two, or "
               "a node popped but never expanded.")


def _real(plan: Plan, c) -> str:
    """Why ``c`` is not a conflict of ``plan`` (``''`` if it is one)."""
    try:
        kind, a, b, cell, t = c.kind, int(c.a1), int(c.a2), tuple(c.cell), int(c.t1)
    except (AttributeError, TypeError, ValueError):
        return f"{c!r} is not a Conflict(kind, a1, a2, cell, t1, t2, to_cell)"
    if not (0 <= a < len(plan) and 0 <= b < len(plan)) or a == b:
        return f"{c}: agents {a} and {b} are not two agents of the plan (indices count from 0)"
    if kind == "vertex":
        if position(plan[a], t) == position(plan[b], t) == cell:
            return ""
        return (f"{c}: at t={t} agent {a + 1} is at {position(plan[a], t)} and agent {b + 1} at "
                f"{position(plan[b], t)}")
    if kind == "swap":
        to = tuple(c.to_cell) if c.to_cell is not None else None
        if (position(plan[a], t), position(plan[a], t + 1), position(plan[b], t), position(plan[b], t + 1)) \
                == (cell, to, to, cell) and cell != to:
            return ""
        if t >= 1 and (position(plan[a], t - 1), position(plan[a], t)) == (cell, to) \
                and (position(plan[b], t - 1), position(plan[b], t)) == (to, cell):
            return (f"{c}: t1 of a swap is the time the agents leave (t={t - 1}); they arrive at t={t} "
                    f"(ozonav.validate reports the swap 'between t={t - 1} and t={t}')")
        return f"{c}: agent {a + 1} does not move {cell} -> {to} between t={t} and t={t + 1} while agent {b + 1} moves back"
    return f"{c}: kind must be 'vertex' or 'swap', not {kind!r}"


def _arrival(c) -> int:
    """When a conflict happens, as ozonav.validate times it: a swap when the agents arrive."""
    return c.t1 + 1 if c.kind == "swap" else c.t1


def check_first_conflict(find: Callable[[Plan], object], *, trials: int = 200) -> bool:
    """``find(plan)``: the earliest vertex or swap conflict of ``plan`` as a ``Conflict``, or ``None``.

    Any conflict of the earliest time is right (the library picks the lowest agents first). A
    swap is timed by its arrival, as :mod:`ozonav.validate` times it.
    """
    from ..solvers.cbs import first_conflict
    rng = np.random.default_rng(SEED + 12)
    grid = Grid(3, 3, blocked={(1, 1)})
    for _ in range(trials):
        plan = random_plan(rng, grid, int(rng.integers(2, 5)), int(rng.integers(2, 7)))
        plan = [p[: int(rng.integers(1, len(p) + 1))] for p in plan]
        expected = first_conflict(plan)
        ok, got = _call(find, [list(p) for p in plan], seconds=5, cause=f"on plan {plan}: a loop over t "
                        "that never reaches its end (t is never increased, or it runs to no bound).", forbid=CONFLICTS)
        if not ok:
            return _verdict(False, got, "call it like find(plan), plan a list of paths.")
        if got is None and expected is None:
            continue
        if got is None:
            return _verdict(False, f"plan {plan}: you found no conflict, but there is {expected}.",
                            "an agent stays at its last cell after its path ends: compare positions up to the "
                            "longest path, and check swaps (i goes a -> b while j goes b -> a).")
        if expected is None:
            return _verdict(False, f"plan {plan} has no conflict, but you returned {got}.",
                            "two agents conflict only on the same cell at the same time, or on one edge in "
                            "opposite directions in the same step.")
        why = _real(plan, got)
        if why:
            return _verdict(False, f"plan {plan}: {why}.", "Conflict('vertex', i, j, cell, t, t) or "
                            "Conflict('swap', i, j, from_cell, t, t, to_cell) with i moving from_cell -> to_cell.")
        if _arrival(got) != _arrival(expected):
            return _verdict(False, f"plan {plan}: you returned {got}, but {expected} happens earlier.",
                            "look at t = 0, 1, 2, ... in order and return the first conflict you meet.")
    return _verdict(True, f"your conflicts are real and earliest on {trials} random plans.")


def check_cbs(solver: Callable[[Instance], Plan | None], *, trials: int = 8) -> bool:
    """``solver(instance)``: a valid plan of least sum of costs, on seeded random solvable instances.

    Compared with the library's :func:`~ozonav.solvers.cbs.cbs` (itself tested against SAT and
    exhaustive search); each wrong answer names the instance and what is wrong with the plan.
    """
    from ..search import astar
    from ..solvers.cbs import cbs, first_conflict
    from ..validate import plan_findings
    rng = np.random.default_rng(SEED + 13)
    done = 0
    while done < trials:
        instance = random_instance(rng, 4, 3, int(rng.integers(2, 4)), blocked=0.15, walls=0.0)
        shortest = [astar(instance.grid, s, g) for s, g in zip(instance.starts, instance.goals)]
        if first_conflict(shortest) is None:
            continue                        # the agents' own shortest paths already work
        reference = cbs(instance, node_limit=2000)
        if not reference.solved:
            continue                        # your CBS would search forever on an unsolvable map
        done += 1
        where = (f"random map {done} ({instance.grid.size}, blocked {sorted(instance.grid.blocked)}, "
                 f"starts {list(instance.starts)}, goals {list(instance.goals)})")
        ok, got = _call(solver, instance, cause=ENDLESS_CBS, forbid=SOLVERS)
        if not ok:
            hint = ("pop, test for conflicts, split the first one into two children, push both."
                    if "did not finish" in got else "my_cbs(instance) takes an Instance and returns a plan.")
            return _verdict(False, f"on {where}: {got}", hint)
        plan = getattr(got, "plan", got)
        if plan is None:
            if done == 1:
                return _verdict(False, "my_cbs returned None: not done yet.",
                                "start from the root (every agent's space-time A* path with no constraints) "
                                "and a heap of nodes.")
            return _verdict(False, f"my_cbs returned None on {where}; a plan of sum of costs "
                            f"{reference.sum_of_costs} exists.", "each conflict gives two children, one per agent of it; "
                            "a child whose agent has no path is dropped, the others stay in the heap until one is "
                            "conflict-free.")
        findings = plan_findings(instance, plan)
        if findings:
            return _verdict(False, f"on {where} your plan is invalid: {findings[0]}",
                            "return a node only when its plan has no conflict at all; each child keeps all its "
                            "parent's constraints plus the new one.")
        if sum_of_costs(plan) != reference.sum_of_costs:
            return _verdict(False, f"on {where} your plan is valid but costs {sum_of_costs(plan)}; "
                            f"{reference.sum_of_costs} is optimal.",
                            "pop the node of least cost from the heap (heapq with (cost, counter, node)), and "
                            "stop only when the popped node is conflict-free.")
    return _verdict(True, f"valid and of least sum of costs on {trials} random maps, like ozonav's cbs.")


__all__ = ["check_first_conflict", "check_cbs"]
