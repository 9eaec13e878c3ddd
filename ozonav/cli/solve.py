"""``ozonav solve MAP``: run a solver, print the result, optionally write the plan.

Exit codes: 0 solved, 1 unsolvable or stopped at the limit, 2 unusable input (a bad option
combination included). With ``--json`` stdout is one object: ``status``, ``solver``,
``objective``, ``sum_of_costs``, ``makespan``, ``fuel``, ``runtime_s``, ``paths`` (plan-file
shape, ``null`` without a plan), ``stats``, ``reason`` and ``oscillations``.
"""

from __future__ import annotations

import argparse

from ._app import OutOfTime, elapsed, time_limit
from ._common import check_out, command_time_limit, load_instance, map_arguments, print_json, real_number, whole_number

#: The whole command may run this much past --time-limit before it is stopped where it is
#: (the engines stop themselves at the limit; this is for what has no clock of its own).
GRACE_SHARE, GRACE_S = 0.05, 0.2

#: The sub-commands this module adds.
NAMES = ("solve",)


def add_parser(sub) -> None:
    p = sub.add_parser("solve", help="find an optimal plan")
    map_arguments(p)
    p.add_argument("--solver", default="portfolio",
                   help="portfolio (default: races the optimal engines, the first proof wins), "
                        "or one engine: cbs_fast (improved CBS), cbs (textbook CBS), sat, "
                        "eecbs (within 1.2 x optimal) or lacam (LaCAM: its first plan, for many agents)")
    p.add_argument("--objective", choices=("soc", "makespan"), default="soc")
    p.add_argument("--robust", type=whole_number, default=0, metavar="K")
    p.add_argument("--time-limit", type=real_number, default=60.0, metavar="S",
                   help="seconds for the whole command, loading included (default 60; inf: no limit)")
    p.add_argument("--anytime", action="store_true",
                   help="lacam: keep improving the plan (LaCAM*) until it is proven optimal or --time-limit "
                        "is over (the whole limit where no proof comes)")
    p.add_argument("--no-oscillations", action="store_true", help="remove oscillations, prefer fewer moves")
    # Improvements of cbs_fast (ozonav.solvers.cbs_fast), alone or in the portfolio, to switch off for experiments.
    p.add_argument("--heuristic", choices=("wdg", "dg", "cg", "none"), help="cbs_fast: high-level heuristic (default wdg)")
    p.add_argument("--no-prioritize", action="store_true", help="cbs_fast: no cardinal-first conflict choice")
    p.add_argument("--no-bypass", action="store_true", help="cbs_fast: no bypass")
    p.add_argument("--no-symmetry", action="store_true", help="cbs_fast: no target/corridor/rectangle reasoning")
    p.add_argument("--out", metavar="PLAN.json", help="write the plan file")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import dataclasses

    from ..oscillations import count_oscillations
    from ..plan import write_plan
    from ..solvers.by_name import solve
    from ..solvers.result import Result, Status
    from ..validate import check_plan
    limit = command_time_limit(args.time_limit)
    if args.out:
        check_out(args, "plan")
    # Only the switches given: an engine without them refuses them (exit 2), never ignores them.
    improvements = {key: value for key, value, given in (
        ("heuristic", None if args.heuristic == "none" else args.heuristic, args.heuristic is not None),
        ("prioritize_conflicts", False, args.no_prioritize), ("bypass", False, args.no_bypass),
        ("symmetry", False, args.no_symmetry)) if given}
    instance = None
    # The limit covers the whole command: loading and checking too, the engines get what is left.
    try:
        with time_limit(limit, grace=0 if limit is None else GRACE_SHARE * limit + GRACE_S) as left:
            instance = load_instance(args, needs_agents=True)
            given = left()
            result = solve(instance, solver=args.solver, objective=args.objective, robust=args.robust,
                           time_limit=given, no_oscillations=args.no_oscillations,
                           improvements=improvements, anytime=args.anytime)  # a bad option raises: exit 2
            if given is not None and f"time limit {given} s" in result.reason:   # the user's limit, not what was left
                result = dataclasses.replace(result, reason=result.reason.replace(
                    f"time limit {given} s", f"time limit {limit:g} s"))
            if result.plan is not None:
                # The robots execute this plan: never hand out one that breaks a rule (raises, exit 2).
                check_plan(instance, result.plan, robust=args.robust)
    except OutOfTime:
        what = "solving" if instance is not None else "loading the map"
        result = Result(Status.LIMIT, None, solver=args.solver, objective=args.objective, runtime_s=elapsed(),
                        reason=f"time limit {limit:g} s reached while {what}")
    if result.plan is not None and args.out:
        write_plan(result.plan, args.out)
    oscillations = None if result.plan is None else count_oscillations(result.plan)
    # The engine whose plan this is: the portfolio names its winner.
    winner = result.stats.get("winner") if result.solver == "portfolio" else None
    engine = winner or result.solver
    name = f"portfolio: {winner}" if winner else args.solver
    if args.json:
        print_json({**result.to_json(), "solver": args.solver, "engine": engine,
                    "robust": args.robust, "oscillations": oscillations})
    else:
        robust = f", {args.robust}-robust" if args.robust else ""
        agents = "" if instance is None else \
            f", {instance.num_agents} agent" + ("s" if instance.num_agents != 1 else "")
        print(f"status: {result.status.value} ({name}{agents}{robust})"
              + (f": {result.reason}" if result.reason and not result.solved else ""))
        if result.plan is not None:
            print(f"sum of costs: {result.sum_of_costs}, makespan: {result.makespan}, "
                  f"fuel: {result.fuel}, oscillations: {oscillations}")
        print(f"runtime: {result.runtime_s:.3f} s")
        if args.out:
            print(f"plan written to {args.out}" if result.plan is not None else "no plan written")
    return 0 if result.solved else 1
