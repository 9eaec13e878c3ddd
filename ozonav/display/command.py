"""The ``ozonav render`` and ``ozonav report`` commands (called from :mod:`ozonav.cli`).

``render MAP [PLAN] --version V --time T --out FILE.png [--config CFG]`` draws the scene at ``T``
seconds since Start at the screen's physical scale. Without a plan only the map layer is drawn
(no solver runs behind the user's back); with a plan, ``--time`` below 0 shows the preview with
the orientation arrows. ``report MAP PLAN [--json]`` prints the maneuver counts of thesis
Table 5.2 plus oscillations, following moves, makespan and sum of costs.
"""

from __future__ import annotations

import argparse
import math

from ..errors import ConfigError, OzonavError, PlanError
from ..grid import Instance
from ..maneuvers import maneuver_report
from ..plan import read_plan

_COLUMNS = ("turns", "color_codes", "waits_on_turn", "oscillations", "following", "makespan", "sum_of_costs")
_HEADERS = ("turns", "CC", "WoT", "osc", "follow", "makespan", "SoC")
MAX_PIXELS = 100_000_000  # a 300 MB image; a 1920x1080 screen is 2 million pixels


def run_render(args: argparse.Namespace, instance: Instance) -> int:
    """Write the PNG of ``args``; prints where it went and the scene's size."""
    from .config import DisplayConfig, load_config
    from .raster import render_png
    from .scene import timeline

    config = load_config(args.config) if getattr(args, "config", None) else DisplayConfig()
    plan = None
    if getattr(args, "plan", None):
        plan = read_plan(args.plan)
        try:
            tl = timeline(instance, plan, config, args.version)
        except PlanError as error:  # the plan does not fit the map: say which file
            raise error.at(args.plan) from None
    else:
        tl = timeline(instance, None, config, args.version)
    t = 0.0 if args.time is None else args.time
    if math.isnan(t):
        raise ConfigError("--time must be a number of seconds, not nan")
    w_px, h_px = (math.ceil(v * config.screen.px_per_mm) for v in tl.size_mm)
    if w_px * h_px > MAX_PIXELS:  # would exhaust memory: say so instead of a MemoryError
        raise ConfigError(f"the PNG would be {w_px}x{h_px} px, more than {MAX_PIXELS:,} pixels: "
                          "use a smaller tile_mm or screen density (--config)", path=args.config or args.map)
    try:
        image = render_png(tl, t, config, args.out)
    except OSError as error:
        raise OzonavError(f"cannot write the PNG: {error.strerror or error}", path=args.out) from None
    w, h = tl.size_mm
    note = "" if config.screen.fits(tl.size_mm) else " (larger than the configured screen)"
    print(f"{args.out}: {image.size[0]}x{image.size[1]} px, {w:g}x{h:g} mm{note}, "
          f"version {args.version}, t={t:g} s" + ("" if plan else ", map only (no plan)"))
    return 0


def run_report(args: argparse.Namespace, instance: Instance, print_json) -> int:
    """Print the maneuver report of ``args.plan`` (JSON with ``--json``, else a small table)."""
    from .scene import timeline

    plan = read_plan(args.plan)
    try:
        timeline(instance, plan, None, 0)  # the same plan-fits-map check as render
    except PlanError as error:
        raise error.at(args.plan) from None
    report = maneuver_report(plan)
    if getattr(args, "json", False):
        print_json(report.to_json())
        return 0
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


__all__ = ["run_render", "run_report", "format_report"]
