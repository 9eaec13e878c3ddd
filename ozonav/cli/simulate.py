"""``ozonav simulate MAP PLAN``: virtual Ozobots on a plan's display, the outcomes counted (Table 5.3).

Prints one line per failure class (or one JSON object with ``--json``) and a progress bar on
stderr when it is a terminal. Exit code 0 when every run succeeded, 1 when some failed.
"""

from __future__ import annotations

import argparse

from ..errors import PlanError
from ._common import load_instance, map_arguments, print_json, whole_number


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="drive virtual Ozobots on the display")
    map_arguments(p)
    p.add_argument("plan")
    p.add_argument("--version", type=whole_number, choices=(0, 1, 2, 3, 4), default=3)
    p.add_argument("--runs", type=whole_number, default=1)
    p.add_argument("--seed", type=whole_number, default=0)
    p.add_argument("--noise", default="default", metavar="LEVEL")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """The ``simulate`` command: ``MAP PLAN --version --runs --seed --noise --json``."""
    from .. import limits
    from ..plan import plan_from_json, read_plan_json
    instance = load_instance(args, needs_agents=True)
    data = read_plan_json(args.plan)
    paths = data.get("paths") if isinstance(data, dict) else None
    if 1 <= args.runs <= limits.MAX_RUNS and isinstance(paths, list) and all(isinstance(p, list) for p in paths):
        # refused before the plan's cells are read and the simulator is loaded
        limits.check_sim_work(args.runs, instance.num_agents, max((len(p) for p in paths), default=0))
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
