"""``ozonav solve MAP``: run a solver, print the result, optionally write the plan.

Exit codes: 0 solved, 1 unsolvable or stopped at the limit, 2 unusable input (a bad option
combination included). With ``--json`` stdout is one object: ``status``, ``solver``,
``objective``, ``sum_of_costs``, ``makespan``, ``fuel``, ``runtime_s``, ``paths`` (plan-file
shape, ``null`` without a plan), ``stats``, ``reason`` and ``oscillations``.
"""

from __future__ import annotations

import argparse

from ._common import check_out, load_instance, map_arguments, print_json, real_number, whole_number


def add_parser(sub) -> None:
    p = sub.add_parser("solve", help="find an optimal plan")
    map_arguments(p)
    p.add_argument("--solver", default="portfolio",
                   help="portfolio (default: races the optimal engines, the first proof wins), "
                        "or one engine: cbs_fast (improved CBS), cbs (textbook CBS) or sat")
    p.add_argument("--objective", choices=("soc", "makespan"), default="soc")
    p.add_argument("--robust", type=whole_number, default=0, metavar="K")
    p.add_argument("--time-limit", type=real_number, default=60.0, metavar="S")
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
    from .. import arguments
    from ..oscillations import count_oscillations
    from ..plan import write_plan
    from ..solvers.by_name import solve
    from ..validate import check_plan
    arguments.seconds(args.time_limit, "--time-limit", optional=False)  # exit 2 before loading anything
    if args.out:
        check_out(args, "plan")
    instance = load_instance(args, needs_agents=True)
    # Only the switches given: an engine without them refuses them (exit 2), never ignores them.
    improvements = {key: value for key, value, given in (
        ("heuristic", None if args.heuristic == "none" else args.heuristic, args.heuristic is not None),
        ("prioritize_conflicts", False, args.no_prioritize), ("bypass", False, args.no_bypass),
        ("symmetry", False, args.no_symmetry)) if given}
    result = solve(instance, solver=args.solver, objective=args.objective, robust=args.robust,
                   time_limit=args.time_limit, no_oscillations=args.no_oscillations,
                   improvements=improvements)                  # a bad option raises: exit 2
    if result.plan is not None:
        # The robots execute this plan: never hand out one that breaks a rule (raises, exit 2).
        check_plan(instance, result.plan, robust=args.robust)
        if args.out:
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
        agents = f"{instance.num_agents} agent" + ("s" if instance.num_agents != 1 else "")
        print(f"status: {result.status.value} ({name}, {agents}{robust})"
              + (f": {result.reason}" if result.reason and not result.solved else ""))
        if result.plan is not None:
            print(f"sum of costs: {result.sum_of_costs}, makespan: {result.makespan}, "
                  f"fuel: {result.fuel}, oscillations: {oscillations}")
        print(f"runtime: {result.runtime_s:.3f} s")
        if args.out:
            print(f"plan written to {args.out}" if result.plan is not None else "no plan written")
    return 0 if result.solved else 1
