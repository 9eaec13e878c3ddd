"""Guiding lines for waits on a turn and the flashing U-turn code (display versions 2-4).

Version 3's guide is the prototype's (:func:`guide_shapes`, ``ozobot_agent.py`` 104-116), redrawn
while the arrival is the agent's current plan step and then ageing like any line; version 4's
``guide_along_next_move`` replaces it. U-turn code colours change every ``code_color_s`` from the
scheduled arrival, whatever the frame phase.
"""

from __future__ import annotations

import math

from ..maneuvers import is_uturn_wait, is_wait_on_turn, visits
from .config import DisplayConfig
from .geometry import Circle, Polyline
from .schedule import INF, Item, _aged, cell_center
from .version4 import Version4


#: Version 4's ``guide_along_next_move``: how far the guiding line runs along the next move's line
#: from the tile middle. Measured on the virtual robot (16 calibrated robots): 14-18 mm are met
#: within 20 degrees of square by every robot, 10 mm not (the robot is still turning); 15 mm
#: parks the robot about where version 3's guide does, 15 mm along its next move.
GUIDE_STUB_MM = 15.0


def _guide_corner(config: DisplayConfig, v4: Version4) -> float:
    """How far before the tile middle the entry line of a wait on a turn ends: version 3's guide
    bends ``guide_bend_mm`` (a third of the tile) before it; version 4's ``guide_along_next_move``
    runs on from where a stop's line ends."""
    return config.stop_offset_mm if v4.guide_along_next_move else config.guide_bend_mm


def line_end_mm(config: DisplayConfig) -> float:
    """How far the prototype lengthens both ends of a straight axis-parallel line: floor(w / 2 - 1)
    pixels for a line w pixels wide (``graphics/drawables.py`` 26-39), 8 px = 2.2 mm on its screen."""
    px = config.screen.px_per_mm
    return max(0, math.floor(round(config.line_mm * px) / 2 - 1)) / px


def guide_shapes(visit, config: DisplayConfig, color) -> tuple[Polyline, Polyline]:
    """Version 3's guiding line of a wait on a turn, as the prototype drew it (``ozobot_agent.py``
    104-116): from the entry edge straight in to ``guide_bend_mm`` before the middle (both ends
    lengthened by :func:`line_end_mm`, as every straight line of the prototype), then a stroke to
    ``guide_end_mm`` before the middle and ``guide_side_mm`` towards the next move: 15.5 mm at
    74 degrees from the entry direction on the default tile, ending 12.5 mm short of the next
    move's line."""
    (cx, cy), (gx, gy) = visit.came, visit.goes
    mx, my = cell_center(visit.cell, config)
    h, e = config.tile_mm / 2, line_end_mm(config)
    bend = (mx - cx * config.guide_bend_mm, my - cy * config.guide_bend_mm)
    end = (mx - cx * config.guide_end_mm + gx * config.guide_side_mm,
           my - cy * config.guide_end_mm + gy * config.guide_side_mm)
    entry = Polyline(((mx - cx * (h + e), my - cy * (h + e)), (bend[0] + cx * e, bend[1] + cy * e)), color,
                     config.line_mm)
    return entry, Polyline((bend, end), color, config.line_mm)


def _wait_items(path, config: DisplayConfig, version: int, v4: Version4) -> list[Item]:
    """Guiding lines for waits on a turn and the flashing U-turn code (versions 2-4)."""
    step, items = config.step_time_s, []
    for visit in visits(path):
        arrive, leave = visit.arrive * step, (visit.leave * step if visit.leave is not None else INF)
        center = cell_center(visit.cell, config)
        if is_wait_on_turn(visit) and v4.guide_along_next_move:
            # Version 4: from where a stop's line ends straight on to the middle, a right-angle
            # corner there (a plain turn, which the firmware takes by pivoting) and GUIDE_STUB_MM
            # along the next move's line: the robot meets the line end square and parks on its
            # next line, facing its next move; shown from when the head reaches the stop's line
            # end until the agent leaves.
            d = _guide_corner(config, v4)
            (cx, cy), (gx, gy) = visit.came, visit.goes
            back = (center[0] - cx * (d + 1), center[1] - cy * (d + 1))   # 1 mm of overlap closes the corner
            end = (center[0] + gx * GUIDE_STUB_MM, center[1] + gy * GUIDE_STUB_MM)
            half_tile = config.tile_mm / 2
            on = (visit.arrive - 0.5) * step + (half_tile - d) / half_tile * step / 2
            color = config.slow_color if version >= 3 else config.line_color
            items.append(Item(Polyline((back, center, end), color, config.line_mm), on, leave, "plan"))
        elif is_wait_on_turn(visit):
            # Version 3 (and 2, black): the prototype redraws the whole guide every frame while the
            # arrival is the agent's current plan step (the head within half a step of the
            # middle), then it ages like any line: blue, black, red by thirds of tail_s, and is
            # gone tail_s after that step (ozobot_agent.py 42-45, path_drawable.py 16-33).
            on, clock = (visit.arrive - 0.5) * step, (visit.arrive + 0.5) * step
            for shape in guide_shapes(visit, config, config.line_color):
                def colored(color, shape=shape):
                    return Polyline(shape.points, color, shape.width)
                items += _aged(colored, on, False, config, version, clock, clock + config.tail_s)
        if is_uturn_wait(visit):
            # From the scheduled arrival, once, for code_s (the prototype's 1.2 s), or until the
            # agent leaves: a robot that arrives early reads only part of it, a late one may read
            # it twice (thesis 5.2). Colours change every code_color_s from the code's start.
            d, colors = config.code_color_s, config.code_colors
            start = min(arrive + v4.code_delay_s, leave)
            end = min(start + config.code_s, leave)
            k = 0
            while start + k * d < end - 1e-9:
                on, off = start + k * d, min(start + (k + 1) * d, end)
                items.append(Item(Circle(center, config.code_radius_mm, colors[k % len(colors)]), on, off, "plan"))
                k += 1
    return items


__all__: list[str] = []
