"""Checkers of notebooks 03 (MAPF), 04 (CBS), 05 (SAT) and 10 (your own solver)."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np

from .. import plan as metrics
from ..grid import Grid, Instance
from ..search import distance_table
from ..types import Plan
from ._common import SEED, _call, _verdict, random_instance, random_plan
from ._guard import CONFLICTS

def check_metrics(plan: Plan, *, soc: int, makespan: int, fuel: int) -> bool:
    """Sum of costs, makespan and fuel of ``plan`` worked out by hand."""
    expected = (metrics.sum_of_costs(plan), metrics.makespan(plan), metrics.fuel(plan))
    # Which answers are wrong and which way, not the right values: the exercise is to work them out.
    wrong = [f"{name} is not {g} (too {'high' if g > e else 'low'})" for name, e, g in
             zip(("the sum of costs", "the makespan", "the fuel"), expected, (soc, makespan, fuel)) if e != g]
    if not wrong:
        return _verdict(True, f"sum of costs {expected[0]}, makespan {expected[1]}, fuel {expected[2]}.")
    return _verdict(False, "; ".join(wrong) + ".",
                    "an agent's cost is the time it reaches its goal for good (waits at the end are free); "
                    "fuel counts moves only.")


def check_conflict_finder(find: Callable[[Plan], Iterable[tuple[int, int, int]]], *, trials: int = 150) -> bool:
    """``find(plan)``: every vertex and swap conflict as ``(t, i, j)`` with agents ``i < j``.

    A swap is reported at the time the two agents arrive (they left at ``t - 1``), as
    :func:`ozonav.validate.plan_findings` does; random plans are compared with it.
    """
    from itertools import combinations
    from ..validate import plan_findings
    rng = np.random.default_rng(SEED + 3)
    grid = Grid(3, 3, blocked={(1, 1)})
    for _ in range(trials):
        agents = int(rng.integers(2, 5))
        plan = random_plan(rng, grid, agents, int(rng.integers(2, 7)))
        plan = [p[: int(rng.integers(1, len(p) + 1))] for p in plan]   # paths of different lengths
        if len({p[-1] for p in plan}) < agents:       # an instance needs distinct goals
            continue
        instance = Instance(grid, [p[0] for p in plan], [p[-1] for p in plan])
        expected = {(f.time, i, j) for f in plan_findings(instance, plan)
                    if f.kind in ("vertex", "swap") for i, j in combinations(sorted(f.agents), 2)}
        ok, got = _call(find, plan, seconds=5, cause=f"on plan {plan}: " "a loop that never reaches its end (an index never increased, or no bound).", forbid=CONFLICTS)
        if not ok:
            return _verdict(False, got, "call it like find(plan), plan a list of paths.")
        try:
            got = {(int(t), *sorted((int(i), int(j)))) for t, i, j in got}
        except (TypeError, ValueError):
            return _verdict(False, f"find returned {got!r}, not a list of (t, i, j).")
        if got != expected:
            extra, lost = sorted(got - expected), sorted(expected - got)
            return _verdict(False, f"plan {plan}: " + (f"{extra} are not conflicts; " if extra else "")
                            + (f"you missed {lost}" if lost else "").rstrip("; ") + ".",
                            "vertex: two agents on one cell at the same t (an agent stays at its last cell "
                            "after its path ends); swap: i goes a -> b while j goes b -> a between t - 1 and t.")
    return _verdict(True, f"your conflicts agree with ozonav.validate on {trials} random plans.")


# --- 04-05 and 10: solvers ------------------------------------------------------------------------

def check_solver(solver: Callable[[Instance], object], *, objective: str = "soc", optimal: bool = True,
                 complete: bool = True, trials: int = 6, size: tuple[int, int] = (4, 4), agents: int = 3) -> bool:
    """``solver(instance)`` returns a valid plan (or a Result) of optimal ``objective`` on small maps.

    With ``optimal=False`` a valid plan is enough; with ``complete=False`` the solver may also give
    up (return None) on a solvable map, as long as it solves at least one (prioritized planning).

    Only maps where the agents' shortest paths collide are used. The optimum comes from the SAT
    solver; an instance it proves unsolvable must get ``None``.
    """
    from ..search import astar
    from ..solvers.cbs import first_conflict
    from ..solvers.sat import sat
    from ..validate import plan_findings
    if objective not in ("soc", "makespan"):
        raise ValueError(f"objective must be 'soc' or 'makespan', not {objective!r}")
    measure = metrics.sum_of_costs if objective == "soc" else metrics.makespan
    rng = np.random.default_rng(SEED + 5)
    trial = gave_up = 0
    while trial < trials:
        instance = random_instance(rng, *size, agents)
        # Only maps where the agents' own shortest paths collide: a solver must coordinate them.
        if first_conflict([astar(instance.grid, s, g) for s, g in zip(instance.starts, instance.goals)]) is None:
            continue
        trial += 1
        reference = sat(instance, objective=objective, time_limit=20)
        if reference.status.value == "limit":
            continue
        where = f"random map {trial} ({instance.grid.size}, {agents} agents, starts {list(instance.starts)}, goals {list(instance.goals)})"
        ok, got = _call(solver, instance, cause=f"on {where}" + (
            ", which has no plan: a complete solver such as CBS never ends on an unsolvable map; check first "
            "that every goal is reachable, or give the search a limit." if reference.plan is None else
            ": the search never ends (children without their parent's constraints, or no closed set)."))
        if not ok:
            return _verdict(False, got, "solver(instance) takes an Instance and returns a plan, a list of paths.")
        plan = getattr(got, "plan", got)
        if reference.plan is None:
            if plan is not None:
                return _verdict(False, f"{where} has no plan ({reference.reason}), but your solver returned one.")
            continue
        if plan is None:
            if not complete:
                gave_up += 1
                continue
            return _verdict(False, f"your solver found no plan for {where}; one exists.",
                            "a solver that plans agents one by one can block itself: let agents give way.")
        findings = plan_findings(instance, plan)
        if findings:
            return _verdict(False, f"on {where} your plan is invalid: {findings[0]}",
                            "check every vertex and swap conflict between every pair of agents.")
        if optimal and measure(plan) != measure(reference.plan):
            name = "sum of costs" if objective == "soc" else "makespan"
            return _verdict(False, f"on {where} your plan is valid but its {name} is {measure(plan)}; "
                            f"{measure(reference.plan)} is optimal.",
                            "expand nodes in order of cost, and stop only when the cheapest node has no conflict.")
    if gave_up == trials:
        return _verdict(False, f"your solver found no plan on any of the {trials} random maps.",
                        "return a list of paths, one per agent, each from its start to its goal.")
    if not optimal:
        solved = f"{trials - gave_up} of {trials}" if gave_up else f"all {trials}"
        return _verdict(True, f"valid plans on {solved} random maps" + (f" (it gave up on {gave_up}: not complete)." if gave_up else "."))
    return _verdict(True, f"valid and optimal ({objective}) on {trials} random maps.")


# --- 04 CBS ----------------------------------------------------------------------------------------

def check_split(conflict, answer: Iterable) -> bool:
    """The constraints of the two children of a CBS conflict (one per agent, classic CBS).

    ``answer`` lists the new constraints, e.g. ``[VertexConstraint(0, (1, 0), 2), VertexConstraint(1, (1, 0), 2)]``.
    A wrong answer is told what is wrong: the number of constraints, their kind, an agent index,
    a time, a cell or the direction of a move.
    """
    from ..search import EdgeConstraint, VertexConstraint
    from ..solvers.cbs import split
    expected = [c for _, constraints in split(conflict) for c in constraints]
    kind = "EdgeConstraint(agent, from_cell, to_cell, t)" if conflict.kind == "swap" else "VertexConstraint(agent, cell, t)"
    hint = (f"each child forbids one of the two agents what it did in the conflict: {kind}, "
            "agents counted from 0 in code.")
    try:
        got = list(answer)
    except TypeError:
        return _verdict(False, f"give a list of constraints, not {answer!r}.", hint)
    if set(got) == set(expected) and len(got) == len(expected):
        return _verdict(True, f"{conflict} splits into: " + "; ".join(map(str, expected)) + ".")
    return _verdict(False, _split_mistake(conflict, got, expected, VertexConstraint, EdgeConstraint), hint)


def _split_mistake(conflict, got: list, expected: list, vertex_type, edge_type) -> str:
    """What is wrong with a split answer, in words."""
    shown = [str(c) if isinstance(c, (vertex_type, edge_type)) else repr(c) for c in got]
    if len(got) != len(expected):
        return (f"a conflict has two children, one new constraint for each agent: give {len(expected)}, "
                f"you gave {len(got)} ({shown}).")
    want = edge_type if conflict.kind == "swap" else vertex_type
    wrong_type = [c for c in got if not isinstance(c, want)]
    if wrong_type:
        why = ("the agents never stood on one cell: forbid each its move along the edge" if conflict.kind == "swap"
               else "they met on a cell: forbid each agent that cell at that time")
        return f"{shown} uses {type(wrong_type[0]).__name__}; a {conflict.kind} conflict needs {want.__name__}s: {why}."
    agents = sorted(c.agent for c in got)
    pair = sorted((conflict.a1, conflict.a2))
    if agents != pair:
        if agents == [a + 1 for a in pair]:
            return (f"agent index: the conflict is between agents {pair[0] + 1} and {pair[1] + 1}, which are "
                    f"{pair[0]} and {pair[1]} in code; you used {agents[0]} and {agents[1]}.")
        return (f"agent index: constrain agents {pair[0]} and {pair[1]} (one each), not {agents} "
                "(each child replans one of the two agents of the conflict).")
    for c in got:
        e = next(x for x in expected if x.agent == c.agent)
        if c == e:
            continue
        if c.t != e.t:
            when = ("an edge constraint carries the time the move starts" if conflict.kind == "swap"
                    else "the agents meet then")
            return f"time: agent {c.agent} should be constrained at t={e.t} ({when}), not t={c.t}."
        if conflict.kind == "swap":
            if (c.from_cell, c.to_cell) == (e.to_cell, e.from_cell):
                return (f"direction: agent {c.agent} moves {e.from_cell} -> {e.to_cell}; forbid that move, "
                        f"not {c.from_cell} -> {c.to_cell} (which it never makes).")
            return f"cells: agent {c.agent} moves {e.from_cell} -> {e.to_cell} in the conflict, not {c.from_cell} -> {c.to_cell}."
        return f"cell: the agents meet at {e.cell}, not {c.cell}."
    return f"{shown} is not the split of {conflict}."


# --- 05 SAT ----------------------------------------------------------------------------------------

def check_makespan_lower_bound(instance: Instance, answer: int) -> bool:
    """The bound the makespan loop of the SAT solver starts from (thesis Algorithm 2)."""
    expected = max((distance_table(instance.grid, g)[s] for s, g in zip(instance.starts, instance.goals)), default=0)
    if answer == expected:
        return _verdict(True, f"no plan is faster than the longest shortest path: {expected} steps.")
    return _verdict(False, f"{answer} is not the lower bound.",
                    "each agent needs at least its own shortest distance; all agents must have arrived.")


def check_time_expanded_size(grid: Grid, horizon: int, *, nodes: int, arcs: int) -> bool:
    """Nodes (cell, t) for t = 0..horizon and arcs (cell, t) -> (cell', t + 1) of a wait or a move."""
    v, e = len(grid.cells), len(grid.edges())
    expected = (v * (horizon + 1), horizon * (v + 2 * e))
    if (nodes, arcs) == expected:
        return _verdict(True, f"{expected[0]} nodes and {expected[1]} arcs up to t={horizon}.")
    hint = ("one copy of every free cell per time step 0..T." if nodes != expected[0] else
            f"{arcs} is the number of one step, t to t + 1; count all {horizon} steps." if arcs == v + 2 * e else
            "between two layers: one wait arc per cell, and each edge gives two arcs (both directions).")
    return _verdict(False, f"{nodes} nodes and {arcs} arcs is not right for {v} cells, {e} edges, T={horizon}.", hint)


__all__ = ['check_metrics', 'check_conflict_finder', 'check_solver', 'check_split', 'check_makespan_lower_bound', 'check_time_expanded_size']
