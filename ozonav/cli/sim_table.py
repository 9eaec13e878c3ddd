"""``python -m ozonav.sim``: thesis Table 5.3 with virtual Ozobots, reproducible from one command.

    python -m ozonav.sim --runs 32 --seed 0 --noise default [--json] [--maps snake,swap]
"""

from __future__ import annotations

import json
import sys

from ._app import run_main
from ._common import Parser, whole_number
from .simulate import format_table, progress_bar


def build_parser() -> Parser:
    from ..sim.run import EXPERIMENT_MAPS
    parser = Parser(prog="python -m ozonav.sim",
                    description="Thesis Table 5.3: the six experiment maps, classic and 1-robust plans.")
    parser.add_argument("--runs", type=whole_number, default=32)
    parser.add_argument("--seed", type=whole_number, default=0)
    parser.add_argument("--noise", default="default", help="none, default or high")
    parser.add_argument("--version", type=whole_number, choices=(0, 1, 2, 3), default=3)
    parser.add_argument("--maps", default=",".join(EXPERIMENT_MAPS), help="comma-separated bundled map names")
    parser.add_argument("--json", action="store_true")
    return parser


def main(argv: list[str] | None = None) -> int:
    return run_main("ozonav.sim", lambda: _table(build_parser().parse_args(argv)))


def _table(args) -> int:
    from ..sim.run import thesis_experiment
    bars = {}

    def progress(name: str, done: int, total: int) -> None:
        bars.setdefault(name, progress_bar(f"{name:>18}"))(done, total)

    rows = thesis_experiment(runs=args.runs, seed=args.seed, noise=args.noise, version=args.version,
                             names=tuple(n for n in args.maps.split(",") if n), progress=progress)
    if args.json:
        json.dump({name: e.to_json() for name, e in rows}, sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")
    else:
        print(format_table(rows))
    return 0
