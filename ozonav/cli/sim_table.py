"""``python -m ozonav.sim``: thesis Table 5.3 and the virtual Ozobots side by side, from one command.

    python -m ozonav.sim [--runs 32] [--seed 0] [--version 3] [--noise default] [--maps snake,swap]
                         [--details] [--json]
    python -m ozonav.sim --fit [--runs 16] [--final-runs 32]     # refit the noise to Table 5.3
    python -m ozonav.sim --versions 3,4 [--runs 32]               # success rates of two versions

The table lists per plan the thesis's successes, failures and classes, then the simulation's for
the version and seed. ``--fit`` runs the coordinate descent of :mod:`ozonav.sim.calibration` on
the six classic plans and prints the fitted parameters, then the fitted and the held-out
(1-robust) tables with ``--final-runs`` runs. ``--versions`` runs every plan on each version with
the same seeds and prints the success rates side by side.
"""

from __future__ import annotations

import json
import sys

from ._app import run_main
from ._common import Parser, whole_number


def build_parser() -> Parser:
    from ..sim.experiments import EXPERIMENT_MAPS
    parser = Parser(prog="python -m ozonav.sim",
                    description="Thesis Table 5.3: the six experiment maps, classic and 1-robust plans, "
                                "thesis and simulation side by side.")
    parser.add_argument("--runs", type=whole_number, default=None, help="runs per plan (32; 16 with --fit)")
    parser.add_argument("--seed", type=whole_number, default=0)
    parser.add_argument("--noise", default="default", help="none, default (calibrated) or high")
    parser.add_argument("--version", type=whole_number, choices=(0, 1, 2, 3, 4), default=3)
    parser.add_argument("--maps", default=",".join(EXPERIMENT_MAPS), help="comma-separated bundled map names")
    parser.add_argument("--details", action="store_true", help="one line per failed run")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--fit", action="store_true", help="fit the noise to the classic plans, predict the rest")
    parser.add_argument("--final-runs", type=whole_number, default=32, help="runs per plan of the tables after --fit")
    parser.add_argument("--versions", default=None, help="comma-separated versions to compare, e.g. 3,4")
    parser.add_argument("--params", default=None, help="with --fit: comma-separated parameters to search "
                                                       "(default: all of sim.calibration.SEARCH)")
    return parser


def main(argv: list[str] | None = None) -> int:
    return run_main("ozonav.sim", lambda: _run(build_parser().parse_args(argv)))


def _run(args) -> int:
    if args.seed < 0:
        build_parser().error(f"--seed must be 0 or more, not {args.seed}")
    if args.fit:
        return _fit(args)
    return _versions(args) if args.versions else _table(args)


def _bars():
    from .progress import progress_bar
    bars = {}

    def progress(name: str, done: int, total: int) -> None:
        bars.setdefault(name, progress_bar(f"{name:>18}", total))(done, total)

    return progress


def _table(args) -> int:
    from ..sim.calibration import compare
    from ..sim.experiments import format_table, thesis_experiment
    runs = 32 if args.runs is None else args.runs
    rows = thesis_experiment(runs=runs, seed=args.seed, noise=args.noise, version=args.version,
                             names=tuple(n for n in args.maps.split(",") if n), progress=_bars())
    if args.json:
        json.dump({name: e.to_json() for name, e in rows}, sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")
        return 0
    print(f"Thesis Table 5.3 and the simulation: version {args.version}, noise {args.noise}, {runs} runs, "
          f"seed {args.seed} (plan p: seed + p)")
    print(compare(dict(rows)))
    if args.details:
        print()
        print(format_table(rows))
    return 0


def _versions(args) -> int:
    from ..sim.experiments import compare_versions, thesis_experiment
    try:
        versions = [int(v) for v in args.versions.split(",") if v]
    except ValueError:
        versions = []
    if not versions or any(v not in range(5) for v in versions):
        build_parser().error(f"--versions must list display versions 0..4, not {args.versions!r}")
    runs = 32 if args.runs is None else args.runs
    names = tuple(n for n in args.maps.split(",") if n)
    tables = {v: thesis_experiment(runs=runs, seed=args.seed, noise=args.noise, version=v, names=names,
                                   progress=_bars()) for v in versions}
    print(f"Success of the same plans and seeds per display version: noise {args.noise}, {runs} runs, "
          f"seed {args.seed} (plan p: seed + p)")
    print(compare_versions(tables))
    return 0


def _fit(args) -> int:
    from ..sim.calibration import FITTED, SEARCH, compare, fit, table
    from ..sim.noise import noise_level
    start = noise_level(args.noise)
    runs = 16 if args.runs is None else args.runs
    maps = [n for n in args.maps.split(",") if n]
    fitted = tuple(n for n in FITTED if n in maps)
    held_out = tuple(n + "_robust" for n in fitted)
    params = SEARCH if args.params is None else {k: SEARCH.get(k) for k in args.params.split(",") if k}
    if not fitted or any(v is None for v in params.values()):
        build_parser().error(f"--maps must name experiment maps and --params parameters of {', '.join(SEARCH)}")

    def report(step) -> None:
        print(f"  {step.param} = {step.value:g}: loss {step.loss:.1f}", flush=True)

    print(f"coordinate descent from noise {args.noise!r} on {', '.join(fitted)}, {runs} runs per plan, "
          f"seed {args.seed}", flush=True)
    result = fit(start, params, names=fitted, runs=runs, seed=args.seed, progress=report)
    print(f"fitted: {result.noise}")
    print(f"loss on the fitted plans ({runs} runs): {result.loss:.1f}")
    for label, names in (("fitted (classic plans)", fitted), ("held out (1-robust plans)", held_out)):
        rows = table(result.noise, names, runs=args.final_runs, seed=args.seed, version=args.version,
                     progress=_bars())
        print(f"\n{label}, {args.final_runs} runs, seed {args.seed}:")
        print(compare(rows))
    return 0
