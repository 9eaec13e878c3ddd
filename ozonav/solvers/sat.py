"""Optimal MAPF by SAT: ask a SAT solver for ever larger bounds (thesis Algorithm 2).

The makespan loop is Algorithm 2 of the thesis: start from the longest shortest path (no plan can
be faster) and encode "is there a plan of makespan ``T``?" for ``T = lower bound, +1, +2, ...``;
the first satisfiable ``T`` is the optimal makespan. The sum-of-costs loop is MDD-SAT (Surynek et
al. 2016): start from the sum of shortest distances and allow ``delta = 0, 1, 2, ...`` extra steps
over all agents; the first satisfiable ``delta`` gives the optimal sum of costs. The clauses are in
:mod:`ozonav.solvers.sat_encode`.

Algorithm 2 alone never stops on an unsolvable instance. This loop stops:

* at once when a cheap structural argument shows that no plan exists (``unsolvable``: a goal
  cannot be reached, or agents would have to pass each other in a corridor);
* when, after a few unsatisfiable bounds, the joint state space is small enough to search
  exhaustively and the search proves that no plan exists (``unsolvable``,
  :func:`ozonav.solvers.joint.prove_unsolvable`);
* when the bound passes a *sound* upper bound (``unsolvable``): a solvable instance has a plan
  whose makespan is below the number of joint search states (a shortest plan in the joint state
  graph visits no state twice; :func:`~ozonav.solvers.joint.joint_state_bound`), so its least
  makespan is below that number and its least sum of costs at most ``agents x`` that;
* at ``max_makespan`` or ``time_limit`` (``limit``). On large maps the sound bound is
  astronomically large, so there an unsolvable instance ends at a limit, not with a proof.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
>>> r = sat(inst, objective="soc")
>>> r.status.value, r.sum_of_costs, r.makespan
('solved', 6, 4)
>>> sat(inst).makespan          # one agent detours below the other
4
"""

from __future__ import annotations

import time
from itertools import count

from pysat.card import ITotalizer
from pysat.solvers import Solver

from ..grid import Instance
from .joint import PROOF_MAX_STATES, joint_state_bound, prove_unsolvable, structural_reason
from .result import Result, Status
from .sat_encode import Formula, decode, distances, encode

#: CaDiCaL 1.9.5 as shipped in python-sat; any name of ``pysat.solvers.SolverNames`` works.
SAT_SOLVER = "cadical195"

#: After this many unsatisfiable bounds, try to prove the instance unsolvable by joint search ...
PROOF_AFTER_BOUNDS = 8
#: ... if its joint state space has at most :data:`~ozonav.solvers.joint.PROOF_MAX_STATES` states.


def sat(instance: Instance, *, objective: str = "makespan", robust: int = 0,
        time_limit: float | None = None, max_makespan: int | None = None,
        stats_out: dict | None = None, prefer_fewer_moves: bool = False,
        solver_name: str = SAT_SOLVER) -> Result:
    """An optimal plan by SAT: makespan-optimal or sum-of-costs-optimal.

    Parameters
    ----------
    objective
        ``"makespan"`` (thesis Algorithm 2) or ``"soc"`` (MDD-SAT).
    robust
        ``k``: no agent enters a cell another agent occupied in the last ``k`` steps.
    time_limit
        Seconds; checked before each bound and, during a SAT call, every few thousand
        conflicts. Encoding one bound is not interrupted, so a large map may overrun the limit
        by the time one formula takes to build (a few seconds for 30 agents on 32x32).
    max_makespan
        Give up (status ``limit``) rather than encode a time-expanded graph longer than this.
    stats_out
        A dict filled with the statistics while the search runs (the result holds a copy), so a
        notebook can look at the bounds tried even if the search is interrupted.
    prefer_fewer_moves
        Among the optimal plans return one with the fewest moves (fuel), so that robots do not
        oscillate: the optimal formula is asked again for fewer moves until it says no.
        ``stats["fuel_optimal"]`` tells whether that finished within the time limit.

    ``result.stats["bounds"]`` lists one dict per bound tried: ``bound`` (the makespan or sum of
    costs asked for), ``makespan``, ``delta``, ``variables``, ``clauses``, ``sat`` (True, False, or
    None when stopped by the time limit) and ``seconds``.
    """
    if objective not in ("makespan", "soc"):
        raise ValueError(f"objective must be 'makespan' or 'soc', not {objective!r}")
    if robust < 0:
        raise ValueError(f"robust must be >= 0, not {robust}")
    started = time.perf_counter()
    deadline = None if time_limit is None else started + time_limit
    stats = {} if stats_out is None else stats_out
    stats.update(solver=solver_name, bounds=[], sat_calls=0)

    def result(status: Status, plan=None, reason: str = "") -> Result:
        return Result(status, plan, solver="sat", objective=objective,
                      runtime_s=time.perf_counter() - started, stats=stats, reason=reason)

    reason = structural_reason(instance)
    if reason:
        return result(Status.UNSOLVABLE, reason=reason)
    shortest = [to_goal[s] for (_, to_goal), s in zip(distances(instance), instance.starts)]
    # The sound upper bounds of the module docstring.
    states = joint_state_bound(instance, robust=robust)
    most_makespan = max(states - 1, 0)
    lower = max(shortest, default=0) if objective == "makespan" else sum(shortest)
    upper = most_makespan if objective == "makespan" else instance.num_agents * most_makespan
    stats.update(lower_bound=lower)
    for bound in count(lower):
        if bound > upper:
            return result(Status.UNSOLVABLE, reason=(
                f"no plan with {objective} <= {upper}, and every solvable instance has one "
                f"(at most {states} joint states)"))
        makespan = bound if objective == "makespan" else max(shortest, default=0) + bound - lower
        if max_makespan is not None and makespan > max_makespan:
            tried = "" if objective == "makespan" else f" and sum of costs < {bound}"
            return result(Status.LIMIT,
                          reason=f"no plan with makespan <= max_makespan={max_makespan}{tried}")
        if deadline is not None and time.perf_counter() > deadline:
            return result(Status.LIMIT,
                          reason=f"time limit {time_limit} s reached before {objective} {bound}")
        tic = time.perf_counter()
        formula = (encode(instance, makespan=bound, robust=robust) if objective == "makespan"
                   else encode(instance, delta=bound - lower, robust=robust))
        with Solver(name=solver_name, bootstrap_with=formula.clauses) as solver:
            answer = _solve(solver, deadline)
            model = solver.get_model() if answer else None
            if answer and prefer_fewer_moves:
                model, stats["fuel_optimal"] = _fewest_moves(solver, formula, model, deadline)
        stats["sat_calls"] += 1
        stats["bounds"].append({
            "bound": bound, "makespan": formula.makespan, "delta": formula.delta,
            "variables": formula.variables, "clauses": len(formula.clauses), "sat": answer,
            "seconds": round(time.perf_counter() - tic, 6)})
        if answer is None:
            return result(Status.LIMIT,
                          reason=f"time limit {time_limit} s reached at {objective} {bound}")
        if answer:
            return result(Status.SOLVED, decode(formula, model))
        if stats["sat_calls"] == PROOF_AFTER_BOUNDS and states <= PROOF_MAX_STATES:
            # Growing bounds will not end soon; a small joint space can be searched instead.
            remaining = None if deadline is None else max(deadline - time.perf_counter(), 0.0)
            reason = prove_unsolvable(instance, robust=robust, max_states=PROOF_MAX_STATES,
                                      time_limit=remaining)
            if reason:
                return result(Status.UNSOLVABLE, reason=reason)
    raise AssertionError("unreachable: the loop returns")  # count() never ends


def _fewest_moves(solver: Solver, formula: Formula, model: list[int],
                  deadline: float | None) -> tuple[list[int], bool]:
    """A model of the same formula with the fewest moves, and whether it is proved fewest.

    An incremental totalizer counts the move variables; assuming "fewer than the best so far"
    keeps every clause learned, and the first "no" proves the best model has the fewest moves.
    """
    moves = formula.moves
    fuel = sum(model[var - 1] > 0 for var in moves)  # pysat models list literal v at index v - 1
    if fuel == 0:
        return model, True
    with ITotalizer(lits=moves, ubound=fuel, top_id=formula.variables) as counter:
        solver.append_formula(counter.cnf.clauses)
        while fuel > 0:
            answer = _solve(solver, deadline, assumptions=[-counter.rhs[fuel - 1]])  # <= fuel - 1
            if not answer:
                return model, answer is False
            model = solver.get_model()
            fuel = sum(model[var - 1] > 0 for var in moves)
    return model, True


def _solve(solver: Solver, deadline: float | None, assumptions: list[int] = ()) -> bool | None:
    """``solver.solve()``, but given up (``None``) after the deadline.

    CaDiCaL in python-sat cannot be interrupted from another thread, so the call is cut into
    conflict budgets (growing, so a long search pays little overhead) and the clock is read
    between them; the solver keeps what it learned from one budget to the next.
    """
    if deadline is None:
        return solver.solve(assumptions=assumptions)
    budget = 1_000
    while time.perf_counter() < deadline:
        solver.conf_budget(budget)
        answer = solver.solve_limited(assumptions=assumptions)
        if answer is not None:
            return answer
        budget = min(2 * budget, 64_000)
    return None


__all__ = ["sat", "SAT_SOLVER"]
