"""``ozonav render MAP [PLAN] --out FILE.png [--version V] [--time T] [--config CFG]``.

Draws the scene at ``T`` seconds since Start at the screen's physical scale. Without a plan only
the map layer is drawn (no solver runs behind the user's back); with a plan, ``--time`` below 0
shows the preview with the orientation arrows.
"""

from __future__ import annotations

import argparse
import math

from ..errors import ConfigError, LimitError, PlanError
from ._common import check_out, load_instance, map_arguments, real_number, whole_number

#: The sub-commands this module adds.
NAMES = ("render",)


def add_parser(sub) -> None:
    p = sub.add_parser("render", help="draw the display at time T to a PNG")
    map_arguments(p)
    p.add_argument("plan", nargs="?", help="plan JSON file (absent: the map alone; with a plan, "
                                           "--time below 0 is the preview with arrows)")
    p.add_argument("--version", type=whole_number, choices=(0, 1, 2, 3, 4), default=3)
    p.add_argument("--time", type=real_number, default=0.0, metavar="T", help="seconds since Start")
    p.add_argument("--out", required=True, metavar="FILE.png")
    p.add_argument("--config", metavar="CFG", help="site configuration file")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Write the PNG of ``args``; prints where it went and the scene's size."""
    from ..display.config import DisplayConfig, load_config
    from ..display.raster import render_png
    from ..display.scene import timeline
    from ..limits import check_image, check_memory, check_timeline, image_bytes, timeline_estimate
    from ..plan import read_plan

    check_out(args, "PNG")
    t = args.time
    if math.isnan(t):
        raise ConfigError("--time must be a number of seconds, not nan")
    instance = load_instance(args, needs_agents=bool(args.plan))
    config = load_config(args.config) if args.config else DisplayConfig()
    size_mm = (instance.grid.width * config.tile_mm, instance.grid.height * config.tile_mm)
    try:
        check_image(size_mm, config.screen.px_per_mm)      # before the timeline is built
    except LimitError as error:
        raise error.at(args.config or args.map) from None
    plan = read_plan(args.plan) if args.plan else None
    # The PNG and the timeline are in memory together: the budget bounds their sum.
    w_px, h_px = (max(1, math.ceil(v * config.screen.px_per_mm - 1e-9)) for v in size_mm)
    check_timeline(instance, plan, config, args.version)          # alone first: its own message
    try:
        check_memory(image_bytes(w_px, h_px) + timeline_estimate(instance, plan, config, args.version),
                     f"the PNG ({w_px:,}x{h_px:,} px) and its timeline together",
                     "a smaller map or screen density (--config)")
    except LimitError as error:
        raise error.at(args.config or args.map) from None
    try:
        tl = timeline(instance, plan, config, args.version)
    except PlanError as error:  # the plan does not fit the map: say which file
        raise error.at(args.plan) from None
    image = render_png(tl, t, config, args.out)
    w, h = tl.size_mm
    note = "" if config.screen.fits(tl.size_mm) else " (larger than the configured screen)"
    print(f"{args.out}: {image.size[0]}x{image.size[1]} px, {w:g}x{h:g} mm{note}, "
          f"version {args.version}, t={t:g} s" + ("" if plan else ", map only (no plan)"))
    return 0
