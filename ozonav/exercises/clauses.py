"""Checker of notebook 05's clause exercise: the collision clauses (vertex and swap) of the SAT encoding.

The student gets a formula encoded with ``conflicts=False`` (each agent alone on the map) and
returns the clauses that forbid collisions. The checker compares the *plans* the two formulas
allow: it enumerates the library's models (projected on the ``at`` variables, which fix a plan),
asks the solver for a plan that the student's clauses allow and the library's do not, and for each
valid plan whether the student's clauses still allow it.
"""

from __future__ import annotations

from collections.abc import Callable

from pysat.solvers import Solver

from ..grid import Grid, Instance
from ..solvers.sat_encode import Formula, decode, encode
from ..validate import plan_findings
from ._common import Verdict, _call, _verdict
from ._guard import CLAUSES

SIGNATURE = "collision_clauses(formula)"
#: Small instances (a map, starts, goals, makespan bound) where collisions matter, swaps included.
CASES = (
    (Grid(2, 2), [(0, 0), (1, 0)], [(1, 0), (0, 0)], 3),
    (Grid(3, 2), [(0, 0), (2, 0)], [(2, 0), (0, 0)], 4),
    (Grid(3, 2, blocked={(1, 1)}), [(0, 0), (2, 0), (0, 1)], [(2, 0), (0, 1), (2, 1)], 4),
    (Grid(4, 1), [(0, 0), (3, 0)], [(1, 0), (2, 0)], 3),
)


def plans(formula: Formula, extra: list[list[int]] = (), *, limit: int = 10_000) -> list:
    """Every plan the formula allows (models projected on the ``at`` variables), up to ``limit``."""
    at_vars = [v for key, v in formula.pool.obj2id.items() if key[0] == "at"]
    found = []
    with Solver(name="cadical195", bootstrap_with=formula.clauses + list(extra)) as solver:
        while len(found) < limit and solver.solve():
            model = solver.get_model()
            true = {lit for lit in model if lit > 0}
            found.append(decode(formula, model))
            solver.add_clause([-v for v in at_vars if v in true])   # this plan is counted: block it
    return found


def _literals(plan_, formula: Formula) -> list[int]:
    """The ``at`` literals of a plan, padded to the formula's makespan."""
    lits = []
    for i, path in enumerate(plan_):
        for t in range(formula.makespan + 1):
            lits.append(formula.pool.obj2id[("at", i, path[min(t, len(path) - 1)], t)])
    return lits


def check_collision_clauses(clauses_of: Callable[[Formula], list], *, cases=CASES) -> Verdict:
    """``clauses_of(formula)``: the clauses (4) and (5) (vertex and swap conflicts) for a formula
    encoded with ``conflicts=False``; checked by solving and by counting plans against the library."""
    for grid, starts, goals, bound in cases:
        instance = Instance(grid, starts, goals)
        where = f"on a {grid.size} map (blocked {sorted(grid.blocked)}), starts {starts}, goals {goals}, makespan {bound}"
        free = encode(instance, makespan=bound, conflicts=False)
        ok, got = _call(clauses_of, free, forbid=CLAUSES, cause=f"{where}: " "a loop that never reaches its end (an index never increased, or no bound).")
        if not ok:
            return _verdict(False, got, f"call it like {SIGNATURE}; return a list of clauses (lists of ints).")
        try:
            student = [[int(lit) for lit in clause] for clause in got]
        except TypeError:
            return _verdict(False, f"you returned {got!r}, not a list of clauses (each a list of ints).")
        if any(lit == 0 or abs(lit) > free.pool.top for clause in student for lit in clause):
            return _verdict(False, "a literal is 0 or names no variable of the formula.",
                            "take the variables from formula.pool.obj2id, or new ones from formula.pool.id(...).")
        valid = plans(encode(instance, makespan=bound))
        blockers = [[-lit for lit in _literals(p, free)] for p in valid]
        bad = plans(free, student + blockers, limit=1)
        if bad:
            count = len(plans(free, student, limit=len(valid) + 100))
            more = f"{count}" if count <= len(valid) + 99 else f"more than {len(valid) + 99}"
            return _verdict(False, f"{where}: with your clauses the formula allows {more} plans, but only "
                            f"{len(valid)} are valid. One it allows: {bad[0]} ({plan_findings(instance, bad[0])[0]}).",
                            "for every cell and time, no two agents there; for every edge and time, not one "
                            "agent each way (a swap uses two move variables).")
        with Solver(name="cadical195", bootstrap_with=free.clauses + student) as solver:
            lost = [p for p in valid if not solver.solve(assumptions=_literals(p, free))]
        if lost:
            return _verdict(False, f"{where}: your clauses allow {len(valid) - len(lost)} of the {len(valid)} "
                            f"valid plans; they forbid e.g. {lost[0]}, which is valid.",
                            "a clause is an OR of literals: forbid 'both true' with [-a, -b], and only for "
                            "two different agents at the same time.")
    return _verdict(True, f"your clauses allow exactly the valid plans on {len(cases)} maps "
                    "(same plans, same count as the library).")


__all__ = ["check_collision_clauses", "plans", "CASES"]
