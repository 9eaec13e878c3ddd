"""``ozonav report MAP PLAN [--json]``: the maneuver counts of thesis Table 5.2.

Plus oscillations, following moves, makespan and sum of costs, one row per agent and a total.
"""

from __future__ import annotations

import argparse

from ._common import load_instance, map_arguments, print_json

_COLUMNS = ("turns", "color_codes", "waits_on_turn", "oscillations", "following", "makespan", "sum_of_costs")
_HEADERS = ("turns", "CC", "WoT", "osc", "follow", "makespan", "SoC")

#: The sub-commands this module adds.
NAMES = ("report",)


def add_parser(sub) -> None:
    p = sub.add_parser("report", help="count the maneuvers of a plan (thesis Table 5.2)")
    map_arguments(p)
    p.add_argument("plan")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the maneuver report of ``args.plan`` (JSON with ``--json``, else a small table)."""
    from ..maneuvers import maneuver_report
    from ..plan import read_plan
    from ..validate import plan_fits

    instance = load_instance(args, needs_agents=True)
    plan = plan_fits(instance, read_plan(args.plan), source=args.plan, drawable=True)  # as the display
    report = maneuver_report(plan)
    if args.json:
        print_json(report.to_json())
    else:
        print(format_report(report))
    return 0


def format_report(report) -> str:
    """The report as a fixed-width table: one row per agent and a total row.

    >>> from ozonav.maneuvers import maneuver_report
    >>> print(format_report(maneuver_report([[(0, 0), (1, 0), (1, 1)]])))
    agent  turns  CC  WoT  osc  follow  makespan  SoC
    1          1   0    0    0       0         2    2
    total      1   0    0    0       0         2    2
    """
    rows = [("agent",) + _HEADERS]
    rows += [(str(i + 1),) + tuple(str(getattr(a, k)) for k in _COLUMNS) for i, a in enumerate(report.agents)]
    rows.append(("total",) + tuple(str(getattr(report.total, k)) for k in _COLUMNS))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = []
    for row in rows:
        cells = [row[0].ljust(widths[0])] + [c.rjust(w) for c, w in zip(row[1:], widths[1:])]
        lines.append("  ".join(cells).rstrip())
    return "\n".join(lines)
