"""``ozonav simulate MAP PLAN``: virtual Ozobots on a plan's display, the outcomes counted (Table 5.3).

Prints one line per failure class (or one JSON object with ``--json``) and a progress bar on
stderr when it is a terminal. Exit code 0 when every run succeeded, 1 when some failed or the
runs did not end within ``--time-limit`` (default 600 s for the whole command; ``inf``: none).
"""

from __future__ import annotations

import argparse
import sys

from ..errors import PlanError
from ._app import OutOfTime, time_limit
from ._common import command_time_limit, load_instance, map_arguments, print_json, real_number, whole_number

#: The default ``--time-limit`` of ``ozonav simulate``, in seconds.
TIME_LIMIT_S = 600.0

#: The sub-commands this module adds.
NAMES = ("simulate",)


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="drive virtual Ozobots on the display")
    map_arguments(p)
    p.add_argument("plan")
    p.add_argument("--version", type=whole_number, choices=(0, 1, 2, 3, 4), default=3)
    p.add_argument("--runs", type=whole_number, default=1)
    p.add_argument("--seed", type=whole_number, default=0)
    p.add_argument("--noise", default="default", metavar="LEVEL")
    p.add_argument("--time-limit", type=real_number, default=TIME_LIMIT_S, metavar="S",
                   help=f"seconds for the whole command, loading included (default {TIME_LIMIT_S:g}; inf: no limit)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """The ``simulate`` command: ``MAP PLAN --version --runs --seed --noise --time-limit --json``."""
    limit = command_time_limit(args.time_limit)
    try:
        with time_limit(limit):
            return _simulate(args)
    except OutOfTime:
        print(f"ozonav: time limit {limit:g} s reached before the {args.runs:,} runs ended: no table "
              f"(give fewer runs or a longer --time-limit)", file=sys.stderr)
        return 1


def _simulate(args: argparse.Namespace) -> int:
    from .. import limits
    from ..plan import plan_from_json, read_plan_json
    instance = load_instance(args, needs_agents=True)
    robots = instance.num_agents

    def work(cells: int, paths: int) -> None:        # refused before the plan's cells are parsed
        if 1 <= args.runs <= limits.MAX_RUNS and paths:
            limits.check_sim_work(args.runs, robots, -(-cells // max(paths, robots)), at_least=True)

    data = read_plan_json(args.plan, before_parse=work)
    paths = data.get("paths") if isinstance(data, dict) else None
    if 1 <= args.runs <= limits.MAX_RUNS and isinstance(paths, list) and all(isinstance(p, list) for p in paths):
        # refused before the plan's cells are checked and the simulator is loaded
        limits.check_sim_work(args.runs, robots, max((len(p) for p in paths), default=0))
    plan = plan_from_json(data, source=args.plan)
    from ..sim.experiments import format_experiment
    from ..sim.run import simulate
    from .progress import progress_bar
    try:
        experiment = simulate(instance, plan, version=args.version, runs=args.runs, seed=args.seed,
                              noise=args.noise, progress=progress_bar("simulating", args.runs))
    except PlanError as error:  # the plan does not fit the map: say which file
        raise error.at(args.plan) from None
    if args.json:
        print_json(experiment.to_json())
    else:
        print(format_experiment(experiment, instance.name or str(args.plan)))
    return 0 if experiment.failures == 0 else 1
