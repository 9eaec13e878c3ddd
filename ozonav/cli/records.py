"""``ozonav worksheet`` and ``ozonav records``: the run records of a lab class (:mod:`ozonav.records`).

    ozonav worksheet swap swap_robust --runs 5 --out class.csv   # class.csv + printable class.md
    ozonav records class.csv                                     # check it, one row per plan
"""

from __future__ import annotations

import argparse

from ._common import whole_number

#: The sub-commands this module adds.
NAMES = ("worksheet", "records")


def add_parser(sub) -> None:
    p = sub.add_parser("worksheet", help="write a blank run-record worksheet for a lab class (CSV + Markdown)")
    p.add_argument("plans", nargs="+", help="bundled plan names (e.g. swap swap_robust)")
    p.add_argument("--runs", type=whole_number, default=5, help="runs per plan and version (default 5)")
    p.add_argument("--versions", default="3", help="comma-separated display versions (default 3)")
    p.add_argument("--source", default="hand", help="the source column: hand or camera (default hand)")
    p.add_argument("--out", required=True, help="the CSV to write; the printable table goes beside it (.md)")
    p.set_defaults(run=run_worksheet, memory_budget=None)
    p = sub.add_parser("records", help="check a run-record file and count it per plan, like thesis Table 5.3")
    p.add_argument("file")
    p.add_argument("--unfilled", action="store_true", help="skip worksheet rows not yet filled in")
    p.set_defaults(run=run_records, memory_budget=None)


def run_worksheet(args: argparse.Namespace) -> int:
    from ..records import RecordError
    from ..worksheet import write_worksheet
    try:
        versions = [int(v) for v in args.versions.split(",") if v.strip()]
    except ValueError:
        raise RecordError(f"--versions must list display versions 0..4, not {args.versions!r}") from None
    printable = write_worksheet(args.out, args.plans, runs=args.runs, versions=versions, source=args.source)
    print(args.out)
    print(printable)
    return 0


def run_records(args: argparse.Namespace) -> int:
    from ..records import read_records
    from ..sim.comparison import format_results
    records = read_records(args.file, unfilled=args.unfilled)
    print(f"{args.file}: {len(records)} runs")
    print(format_results(records))
    return 0
