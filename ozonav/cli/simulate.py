"""``ozonav simulate MAP PLAN``: virtual Ozobots on a plan's display, the outcomes counted (Table 5.3).

Prints one line per failure class (or one JSON object with ``--json``) and a progress bar on
stderr. Exit code 0 when every run succeeded, 1 when some failed.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import PlanError
from ._common import load_instance, map_arguments, print_json, whole_number


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="drive virtual Ozobots on the display")
    map_arguments(p)
    p.add_argument("plan")
    p.add_argument("--version", type=whole_number, choices=(0, 1, 2, 3), default=3)
    p.add_argument("--runs", type=whole_number, default=1)
    p.add_argument("--seed", type=whole_number, default=0)
    p.add_argument("--noise", default="default", metavar="LEVEL")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """The ``simulate`` command: ``MAP PLAN --version --runs --seed --noise --json``."""
    from ..plan import read_plan
    from ..sim.run import simulate
    instance = load_instance(args, needs_agents=True)
    plan = read_plan(args.plan)
    try:
        experiment = simulate(instance, plan, version=args.version, runs=args.runs, seed=args.seed,
                              noise=args.noise, progress=progress_bar("simulating"))
    except PlanError as error:  # the plan does not fit the map: say which file
        raise error.at(args.plan) from None
    if args.json:
        print_json(experiment.to_json())
    else:
        print(format_experiment(experiment, instance.name or str(args.plan)))
    return 0 if experiment.failures == 0 else 1


def progress_bar(label: str, *, stream=None, width: int = 30):
    """A ``progress(done, total)`` callback drawing ``label [#####.....] done/total`` on stderr."""
    stream = sys.stderr if stream is None else stream

    def show(done: int, total: int) -> None:
        filled = round(width * done / total) if total else width
        stream.write(f"\r{label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
        if done >= total:
            stream.write("\n")
        stream.flush()

    return show


def format_table(rows: list) -> str:
    """Thesis Table 5.3: a header, one row per plan (``(name, Experiment)``), then one line per failed run.

    >>> from ozonav.sim.run import Experiment
    >>> print(format_table([("empty", Experiment(3, "none", 0, ()))]))
    plan   runs  success  fail  SC  MI  CC  WoT  EC  wrong_way  orientation  lost_line
    empty     0        0     0   0   0   0    0   0          0            0          0
    """
    from ..sim.run import FAILURE_CLASSES
    head = ["plan", "runs", "success", "fail", *FAILURE_CLASSES]
    body = [[name, e.runs, e.successes, e.failures, *(e.classes[c] for c in FAILURE_CLASSES)] for name, e in rows]
    widths = [max(len(str(r[k])) for r in [head, *body]) for k in range(len(head))]

    def line(cells) -> str:
        return "  ".join(str(v).ljust(w) if k == 0 else str(v).rjust(w) for k, (v, w) in enumerate(zip(cells, widths)))

    lines = [line(head), *map(line, body)]
    for name, e in rows:
        for r in e.results:
            if r.failure is not None:
                f = r.failure
                lines.append(f"{name} run {r.run}: {f.kind}, robot {f.robot + 1} at {f.cell}, t = {f.time:.2f} s: {f.why}")
    return "\n".join(lines)


def format_experiment(experiment, name: str = "plan") -> str:
    """:func:`format_table` of one plan."""
    return format_table([(name, experiment)])
