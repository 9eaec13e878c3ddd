"""``ozonav simulate``: run virtual Ozobots on a plan's display and count the outcomes (Table 5.3).

``run_simulate`` is called by :mod:`ozonav.cli` with the parsed arguments; it prints one line
per failure class (or one JSON object with ``--json``) and a progress bar on stderr. Exit code
0 when every run succeeded, 1 when some failed.
"""

from __future__ import annotations

import argparse

from ..errors import ConfigError, PlanError
from ..grid import Instance
from ..plan import read_plan
from .experiments import format_experiment
from .progress import progress_bar
from .run import simulate


def run_simulate(args: argparse.Namespace, instance: Instance, print_json) -> int:
    """The ``simulate`` command: ``MAP PLAN --version --runs --seed --noise --json``."""
    plan = read_plan(args.plan)
    if args.seed < 0:  # numpy seeds are whole numbers >= 0
        raise ConfigError(f"--seed must be 0 or more, not {args.seed}")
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


__all__ = ["run_simulate"]
