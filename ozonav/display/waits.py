"""Guiding lines for waits on a turn and the flashing U-turn code (display versions 2-4).

Where neither the thesis nor the prototype notes say: on a wait on a turn the head runs straight to
the middle and waits there; the drawn line bends where a stop's line would end. U-turn code colours
change every ``code_color_s`` from the scheduled arrival, whatever the frame phase.
"""

from __future__ import annotations

import math

from ..maneuvers import is_uturn_wait, is_wait_on_turn, visits
from .config import DisplayConfig
from .geometry import Circle, Polyline
from .schedule import INF, Item, cell_center
from .version4 import Version4


#: Version 4's ``guide_along_next_move``: how far the guiding line runs along the next move's line
#: from the tile middle. Measured on the virtual robot (16 calibrated robots): 14-18 mm are met
#: within 20 degrees of square by every robot, 10 mm not (the robot is still turning); 15 mm
#: parks the robot about where version 3's guide does, 15 mm along its next move.
GUIDE_STUB_MM = 15.0


def _guide_corner(config: DisplayConfig) -> float:
    """How far before the tile middle the guiding line of a wait on a turn bends: where any stop's
    line ends (``stop_offset_mm``); from there it runs ``guide_mm`` at 45 degrees."""
    return config.stop_offset_mm


def _wait_items(path, config: DisplayConfig, version: int, v4: Version4) -> list[Item]:
    """Guiding lines for waits on a turn and the flashing U-turn code (versions 2-4)."""
    step, items = config.step_time_s, []
    for visit in visits(path):
        arrive, leave = visit.arrive * step, (visit.leave * step if visit.leave is not None else INF)
        center = cell_center(visit.cell, config)
        if is_wait_on_turn(visit):
            # As the prototype drew it (thesis Figure 4.13): the entry line runs straight in from
            # the tile edge to where a stop's line ends, then guide_mm diagonally (45 degrees)
            # towards the next move, ending about on the next move's line; shown from when the head
            # reaches the bend until the agent leaves, so that the robot parks turned towards its
            # next move, near its next line.
            d, r = _guide_corner(config), config.guide_mm / math.sqrt(2)
            (cx, cy), (gx, gy) = visit.came, visit.goes
            bend = (center[0] - cx * d, center[1] - cy * d)
            back = (bend[0] - cx, bend[1] - cy)             # 1 mm of overlap closes the corner
            if v4.guide_along_next_move:
                # Version 4: straight on to the middle, a right-angle corner there (a plain turn,
                # which the firmware takes by pivoting) and GUIDE_STUB_MM along the next move's
                # line: the robot meets the line end square and parks on its next line, facing
                # its next move.
                end = (center[0] + gx * GUIDE_STUB_MM, center[1] + gy * GUIDE_STUB_MM)
                points = (back, center, end)
            else:
                end = (bend[0] + (cx + gx) * r, bend[1] + (cy + gy) * r)
                points = (back, bend, end)
            half_tile = config.tile_mm / 2
            on = (visit.arrive - 0.5) * step + (half_tile - d) / half_tile * step / 2
            color = config.slow_color if version >= 3 else config.line_color
            items.append(Item(Polyline(points, color, config.line_mm), on, leave, "plan"))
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
