"""``ozonav solve``: run a solver on an instance, print the result, optionally write the plan.

Exit codes: 0 solved, 1 unsolvable or stopped at the limit, 2 unusable input (a bad option
combination included). With ``--json`` stdout is one object: ``status``, ``solver``,
``objective``, ``sum_of_costs``, ``makespan``, ``fuel``, ``runtime_s``, ``paths`` (plan-file
shape, ``null`` without a plan), ``stats``, ``reason`` and ``oscillations``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Callable

from ..grid import Instance
from ..oscillations import count_oscillations, remove_oscillations
from ..plan import write_plan
from ..validate import check_plan
from .result import Result

SOLVERS = ("cbs", "cbs-plain", "sat")
#: A larger k is almost surely a typo, and each conflict would add k constraints per branch.
MAX_ROBUST = 100


def _usage_error(message: str) -> int:
    print(f"ozonav: error: {message}", file=sys.stderr)
    return 2


def solve(instance: Instance, *, solver: str = "cbs", objective: str = "soc", robust: int = 0,
          time_limit: float | None = None, no_oscillations: bool = False,
          improvements: dict | None = None) -> Result:
    """Run one of :data:`SOLVERS` and, with ``no_oscillations``, clean its plan.

    ``"cbs"`` is the fastest optimal CBS available (the improved one when installed, else plain
    CBS); ``"cbs-plain"`` is the textbook version; ``"sat"`` the SAT solver (both objectives).
    With ``no_oscillations`` CBS and SAT prefer fewer moves among optimal plans and any
    oscillation left is replaced by waits (``stats["oscillations_removed"]``).

    >>> from ozonav.grid import Grid, Instance
    >>> solve(Instance(Grid(3, 1), [(0, 0)], [(2, 0)]), solver="cbs-plain").sum_of_costs
    2
    """
    if solver not in SOLVERS:
        raise ValueError(f"unknown solver {solver!r}: use one of {', '.join(SOLVERS)}")
    if objective != "soc" and solver != "sat":
        raise ValueError(f"--objective {objective} needs --solver sat (CBS minimises the sum of costs)")
    if solver == "sat":
        from .sat import sat  # python-sat loads only when asked for
        result = sat(instance, objective=objective, robust=robust, time_limit=time_limit,
                     prefer_fewer_moves=no_oscillations)
    else:
        fn = _cbs(solver)
        extra = (improvements or {}) if fn.__name__ == "cbs_fast" else {}  # cbs_fast keyword flags
        result = fn(instance, robust=robust, time_limit=time_limit, prefer_fewer_moves=no_oscillations,
                    **extra)
    if no_oscillations and result.plan is not None:
        plan, removed = remove_oscillations(instance, result.plan, robust=robust)
        result = dataclasses.replace(result, plan=plan,
                                     stats={**result.stats, "oscillations_removed": removed})
    return result


def _cbs(solver: str) -> Callable[..., Result]:
    if solver == "cbs":
        try:
            from .cbs_fast import cbs_fast
            return cbs_fast
        except ImportError:  # the improved CBS is optional: fall back to the textbook one
            pass
    from .cbs import cbs
    return cbs


def run_solve(args: argparse.Namespace, instance: Instance, print_json: Callable[[object], None]) -> int:
    """The ``solve`` command behind :func:`ozonav.cli.main`."""
    if args.solver not in SOLVERS:
        return _usage_error(f"unknown solver {args.solver!r}: use one of {', '.join(SOLVERS)}")
    if args.objective != "soc" and args.solver != "sat":
        return _usage_error(f"--objective {args.objective} needs --solver sat "
                            f"(CBS minimises the sum of costs)")
    if not 0 <= args.robust <= MAX_ROBUST:
        return _usage_error(f"--robust must be from 0 to {MAX_ROBUST}, not {args.robust} "
                            f"(k empty steps behind each robot; the thesis uses 1)")
    if args.time_limit is not None and not args.time_limit >= 0:  # NaN too: it would never stop
        return _usage_error(f"--time-limit must be 0 or more seconds, not {args.time_limit:g}")
    heuristic = getattr(args, "heuristic", "wdg")
    improvements = {"heuristic": None if heuristic == "none" else heuristic,
                    "prioritize_conflicts": not getattr(args, "no_prioritize", False),
                    "bypass": not getattr(args, "no_bypass", False),
                    "symmetry": not getattr(args, "no_symmetry", False)}
    result = solve(instance, solver=args.solver, objective=args.objective, robust=args.robust,
                   time_limit=args.time_limit, no_oscillations=args.no_oscillations,
                   improvements=improvements)
    if result.plan is not None:
        # The robots execute this plan: never hand out one that breaks a rule (raises, exit 2).
        check_plan(instance, result.plan, robust=args.robust)
        if args.out:
            write_plan(result.plan, args.out)
    oscillations = None if result.plan is None else count_oscillations(result.plan)
    if args.json:
        print_json({**result.to_json(), "solver": args.solver, "engine": result.solver,
                    "robust": args.robust, "oscillations": oscillations})
    else:
        robust = f", {args.robust}-robust" if args.robust else ""
        agents = f"{instance.num_agents} agent" + ("s" if instance.num_agents != 1 else "")
        print(f"status: {result.status.value} ({args.solver}, {agents}{robust})"
              + (f": {result.reason}" if result.reason and not result.solved else ""))
        if result.plan is not None:
            print(f"sum of costs: {result.sum_of_costs}, makespan: {result.makespan}, "
                  f"fuel: {result.fuel}, oscillations: {oscillations}")
        print(f"runtime: {result.runtime_s:.3f} s")
        if args.out:
            print(f"plan written to {args.out}" if result.plan is not None else "no plan written")
    return 0 if result.solved else 1


__all__ = ["SOLVERS", "solve", "run_solve"]
