"""``ozonav simulate``: run virtual Ozobots on a plan's display and count the outcomes (Table 5.3).

``run_simulate`` is called by :mod:`ozonav.cli` with the parsed arguments; it prints one line
per failure class (or one JSON object with ``--json``) and a progress bar on stderr. Exit code
0 when every run succeeded, 1 when some failed.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import ConfigError, PlanError
from ..grid import Instance
from ..plan import read_plan
from .run import FAILURE_CLASSES, Experiment, simulate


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


def format_table(rows: list[tuple[str, Experiment]]) -> str:
    """Thesis Table 5.3: a header, one row per plan, then one line per failed run.

    >>> from ozonav.sim.run import Experiment
    >>> print(format_table([("empty", Experiment(3, "none", 0, ()))]))
    plan   runs  success  fail  SC  MI  CC  WoT  EC  wrong_way  orientation  lost_line
    empty     0        0     0   0   0   0    0   0          0            0          0
    """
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


def format_experiment(experiment: Experiment, name: str = "plan") -> str:
    """:func:`format_table` of one plan."""
    return format_table([(name, experiment)])


def run_simulate(args: argparse.Namespace, instance: Instance, print_json) -> int:
    """The ``simulate`` command: ``MAP PLAN --version --runs --seed --noise --json``."""
    plan = read_plan(args.plan)
    if args.seed < 0:  # numpy seeds are whole numbers >= 0
        raise ConfigError(f"--seed must be 0 or more, not {args.seed}")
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


__all__ = ["run_simulate", "format_table", "format_experiment", "progress_bar"]
