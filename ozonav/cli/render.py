"""``ozonav render MAP [PLAN] --out FILE.png [--version V] [--time T] [--config CFG]``.

Draws the scene at ``T`` seconds since Start at the screen's physical scale. Without a plan only
the map layer is drawn (no solver runs behind the user's back); with a plan, ``--time`` below 0
shows the preview with the orientation arrows.
"""

from __future__ import annotations

import argparse
import math

from ..errors import ConfigError, OzonavError, PlanError
from ._common import check_out, load_instance, map_arguments

MAX_PIXELS = 100_000_000  # a 300 MB image; a 1920x1080 screen is 2 million pixels


def add_parser(sub) -> None:
    p = sub.add_parser("render", help="draw the display at time T to a PNG")
    map_arguments(p)
    p.add_argument("plan", nargs="?", help="plan JSON file (absent: the map alone; with a plan, "
                                           "--time below 0 is the preview with arrows)")
    p.add_argument("--version", type=int, choices=(0, 1, 2, 3), default=3)
    p.add_argument("--time", type=float, default=0.0, metavar="T", help="seconds since Start")
    p.add_argument("--out", required=True, metavar="FILE.png")
    p.add_argument("--config", metavar="CFG", help="site configuration file")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Write the PNG of ``args``; prints where it went and the scene's size."""
    from ..display.config import DisplayConfig, load_config
    from ..display.raster import render_png
    from ..display.scene import timeline
    from ..plan import read_plan

    check_out(args)
    instance = load_instance(args, needs_agents=bool(args.plan))
    config = load_config(args.config) if args.config else DisplayConfig()
    plan = None
    if args.plan:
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
