"""Where the prototype's moving head draws: when each point of a track is first and last covered.

The thesis prototype does not draw a line from tail to head; every frame it draws a *mark* at the
head and keeps each mark ``tail_s`` (``simulator/agents/ozobot_agent.py`` 16-27, 92-102,
``path_drawable.py`` 4-33). On a straight line the mark is a zero-length line lengthened by
:func:`~ozonav.display.waits.line_end_mm` (2.2 mm on its screen) at both ends
(``graphics/drawables.py`` 16-40): the line leads the head by 2.2-2.5 mm and ends square, and its
tail end is as far behind where the head was ``tail_s`` ago. On a curve the mark is a 3 degree
sliver of the arc ending radially at the head (``simulator/path_position.py`` 115-158): no lead,
3 degrees behind. The newest mark is drawn on top, so a point shows the age of the last mark that
covered it.

Around a stop (versions 2-4) the head is held (``path_position.py`` 58-67): it stops a quarter tile
before the middle and is redrawn there until the end of the arrival step (for good at the goal);
during the wait steps nothing is drawn (``ozobot_agent.py`` 29-31); half a step before the
departure from a straight stop or a U-turn the head stands in the middle (a departure step's entry
direction is "none": ``path_position.py`` 46-56), a dot, and the stretch between the stop's line
end and the middle is never drawn. Version 1 (``animated_agent.py``) draws from tail to head with
the same lengthening and no stop rule: a waiting head is a dot in the middle.

:func:`head_draws` lists, per agent, the intervals in which its head draws (arc length along the
agent's track against time, with the mark's reach ahead and behind); :func:`covered` answers, for
a point of the track, when a mark first and last covered it. A piece of the path (at most
``piece_mm``, 1 mm) shows from the first to ``tail_s`` after the last.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..maneuvers import is_wait_on_turn
from .config import DisplayConfig
from .geometry import length
from .schedule import INF
from .version4 import Version4
from .waits import line_end_mm

#: The sliver a curve's head draws each frame, behind the head (``path_position.py`` 130-131, 152-153).
SLIVER_DEG = 3.0


@dataclass(frozen=True)
class Draw:
    """From ``t0`` to ``t1`` the head moves from arc length ``x0`` to ``x1`` (equal: it stands),
    and its mark covers the track from ``back`` mm behind it to ``lead`` mm ahead."""

    t0: float
    t1: float
    x0: float
    x1: float
    lead: float
    back: float


def covered(draws: list[Draw], x: float) -> list[tuple[float, float]]:
    """When marks covered arc length ``x``: ``(first, last)`` of each time they did, in order
    (intervals that meet are one)."""
    spans = []
    for d in draws:
        lo, hi = max(d.x0, x - d.lead), min(d.x1, x + d.back)
        if lo > hi + 1e-9:
            continue
        if d.x1 - d.x0 < 1e-12:
            spans.append((d.t0, d.t1))
        else:
            rate = (d.t1 - d.t0) / (d.x1 - d.x0)
            spans.append((d.t0 + (lo - d.x0) * rate, d.t0 + (hi - d.x0) * rate))
    merged: list[tuple[float, float]] = []
    for first, last in sorted(spans):
        if merged and first <= merged[-1][1] + 1e-9:
            merged[-1] = (merged[-1][0], max(merged[-1][1], last))
        else:
            merged.append((first, last))
    return merged


def head_draws(parts, config: DisplayConfig, version: int, v4: Version4, ahead: dict[int, float]) -> list[Draw]:
    """The intervals in which one agent's head draws, from its track's ``parts``
    (:func:`~ozonav.display.schedule.track`). ``ahead`` maps a part's index to how far its
    curve's mark reaches ahead (the first curve after a wait on a turn, ``paths.AHEAD_DEG``)."""
    step, lead = config.step_time_s, line_end_mm(config)
    sliver = math.radians(SLIVER_DEG) * config.curve_radius_mm
    draws: list[Draw] = []
    offset = 0.0
    for k, (half, visit, is_entry, is_curve) in enumerate(parts):
        total = length(half.prims)
        front, back = (ahead.get(k, 0.0), sliver) if is_curve else (lead, lead)
        x0, x1, t0, t1 = offset, offset + total, half.t0, half.t1
        offset = x1
        if version == 1:
            # A waiting head is a dot in the middle; at the goal for good.
            if is_entry and (visit.waits or visit.is_last):
                until = INF if visit.is_last else visit.leave * step
                draws.append(Draw(visit.arrive * step, until, x1, x1, lead, lead))
            elif visit.is_first and visit.waits:
                draws.append(Draw(0.0, visit.leave * step, x0, x0, lead, lead))
        elif is_entry and not is_curve and (visit.waits or visit.is_last):
            # Held a quarter tile before the middle (the line ends stop_offset_mm before it), redrawn
            # there until the end of the arrival step, at the goal for good.
            bound = max(x0, x1 - (config.stop_offset_mm + lead))
            t_bound = t0 + (bound - x0) / total * (t1 - t0)
            hold = INF if visit.is_last else (visit.arrive + 0.5) * step
            draws += [Draw(t0, t_bound, x0, bound, front, back), Draw(t_bound, hold, bound, bound, front, back)]
            continue
        elif not is_entry and visit.waits and not is_wait_on_turn(visit) and not v4.stop_line_at_departure:
            # The departure from a straight stop or a U-turn: first the head in the middle.
            draws.append(Draw(max(0.0, (visit.leave - 0.5) * step), t0, x0, x0, lead, lead))
        draws.append(Draw(t0, t1, x0, x1, front, back))
    return draws


def arc_overlap(config: DisplayConfig, arc_mm: float) -> float:
    """How far a straight piece standing for ``arc_mm`` of a curve is lengthened at each end so
    that square-ended neighbours meet without a wedge on the outside (0.05 mm for 1 mm pieces)."""
    return config.line_mm / 2 * math.tan(arc_mm / config.curve_radius_mm / 2)


__all__ = ["Draw", "SLIVER_DEG", "covered", "head_draws", "arc_overlap"]
