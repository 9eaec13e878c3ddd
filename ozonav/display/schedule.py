"""The timed track of each agent: halves of tiles with head times, and the shown items' type.

Each agent's *track* is the line its head follows: per tile an entry half (edge to middle) and an
exit half (middle to edge), straight, or a quarter circle on a turn (versions 2 and 3). Plan step
``t`` is due at ``t * step_time_s``; the head crosses each half in half a step (so on a curve,
which is shorter, it is slower: why curves are blue). :mod:`ozonav.display.paths` cuts the track
into pieces; an :class:`Item` is a shape with the time window when it is shown.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..maneuvers import Visit, is_perpendicular, is_turn, is_wait_on_turn, visits
from ..types import Cell
from .config import DisplayConfig
from .geometry import Point, Primitive, Segment, Shape, length, locate, quarter_turn, split

INF = math.inf


@dataclass(frozen=True)
class Item:
    """A shape and the time window ``[t_on, t_off)`` (seconds since Start) when it is shown."""

    shape: Shape
    t_on: float = -INF
    t_off: float = INF
    layer: str = "map"

    def visible(self, t: float) -> bool:
        return self.t_on <= t < self.t_off


@dataclass(frozen=True)
class Half:
    """Half a tile of one agent's track: its head moves along ``prims`` from ``t0`` to ``t1``."""

    prims: tuple[Primitive, ...]
    t0: float
    t1: float

    def point(self, t: float) -> Point:
        f = 0.0 if self.t1 <= self.t0 else min(max((t - self.t0) / (self.t1 - self.t0), 0.0), 1.0)
        prim, s = locate(self.prims, f * length(self.prims))
        return prim.point(s)


@dataclass(frozen=True)
class Track:
    """Where one agent's head is scheduled: the halves in time order, and its start point."""

    start: Point
    halves: tuple[Half, ...] = ()

    def position(self, t: float) -> Point:
        """The scheduled position at time ``t`` (the start before Start, the goal after the end)."""
        point = self.start
        for half in self.halves:
            if t < half.t0:
                return point
            point = half.point(t)
        return point


def cell_center(cell: Cell, config: DisplayConfig) -> Point:
    """The middle of a tile in mm."""
    return ((cell[0] + 0.5) * config.tile_mm, (cell[1] + 0.5) * config.tile_mm)


@dataclass(frozen=True)
class _Piece:
    """A stretch of one half tile: from arc length ``s`` of the agent's track, when the head
    passes its start, on a curve or not. Version 3 may give it the colour clock of a bar ahead
    (``clock``, ``until``) or keep it blue (``slow``)."""

    a: Point
    b: Point
    s: float
    passed: float
    curved: bool
    round_caps: bool
    s_per_mm: float = 0.0          # how fast the head passes it (0: it appears all at once)
    stop: bool = False             # on the entry half of a tile where the agent stops
    wot: bool = False              # on the entry half of a wait on a turn
    clock: float | None = None
    until: float | None = None
    slow: bool = False


def _halves_of(visit: Visit, config: DisplayConfig, curved: bool):
    """The entry and exit halves (tracks) of a visit's tile, and whether the tile is a curve."""
    h = config.tile_mm / 2
    m = cell_center(visit.cell, config)
    entry = exit_ = None
    if curved and is_perpendicular(visit.came, visit.goes):
        prims = quarter_turn(m, visit.came, visit.goes, h, config.curve_radius_mm)
        entry, exit_ = split(prims, length(prims) / 2)
        return entry, exit_, True
    if visit.came is not None:
        entry = (Segment((m[0] - visit.came[0] * h, m[1] - visit.came[1] * h), m),)
    if visit.goes is not None:
        exit_ = (Segment(m, (m[0] + visit.goes[0] * h, m[1] + visit.goes[1] * h)),)
    return entry, exit_, False


def track(path, config: DisplayConfig, *, curved: bool, wot_arc: bool = False):
    """An agent's schedule: halves with head times, plus per half the visit it belongs to.

    Returns the :class:`Track` (the scheduled position: straight to the middle of a wait on a
    turn, waiting there) and a list of ``(half, visit, is_entry, is_curve)`` to draw. With
    ``wot_arc`` (version 3) a wait on a turn is drawn as the prototype drew it
    (``ozobot_agent.py`` 33-37, ``path_position.py`` 69-113): the guiding line while the agent
    arrives (:mod:`ozonav.display.waits`), then the quarter arc from the entry edge, its head
    starting half a step before the departure; without it the straight entry line, and the next
    line from the middle at the departure.
    """
    step = config.step_time_s
    vs = visits(path)
    halves, parts = [], []
    for visit in vs:
        turn = curved and (is_turn(visit) or (wot_arc and is_wait_on_turn(visit)))
        entry, exit_, is_curve = _halves_of(visit, config, turn)
        straight = _halves_of(visit, config, False) if is_curve and visit.waits else (entry, exit_, is_curve)
        if entry is not None:  # arrives at the middle at arrive * step, half a step after the edge
            half = Half(straight[0], (visit.arrive - 0.5) * step, visit.arrive * step)
            halves.append(half)
            shown = half if not visit.waits or not is_curve else Half(entry, (visit.leave - 0.5) * step,
                                                                      visit.leave * step)
            parts.append((shown, visit, True, is_curve))
        if exit_ is not None:
            halves.append(Half(straight[1], visit.leave * step, (visit.leave + 0.5) * step))
            parts.append((Half(exit_, visit.leave * step, (visit.leave + 0.5) * step), visit, False, is_curve))
    return Track(cell_center(vs[0].cell, config), tuple(halves)), parts


def _aged(shape, passed: float, always_slow: bool, config: DisplayConfig, version: int,
          clock: float | None = None, until: float | None = None) -> list[Item]:
    """Items of one piece: one black window (versions 1-2), or blue / black / red by age (3).

    The piece shows from ``passed`` to ``until`` (default ``passed + tail_s``); its colour
    changes at thirds of ``tail_s`` after ``clock`` (default ``passed``).
    """
    tail = config.tail_s
    until = passed + tail if until is None else until
    if version < 3:
        return [Item(shape(config.line_color), passed, until, "plan")]
    if always_slow:
        return [Item(shape(config.slow_color), passed, until, "plan")]
    clock = passed if clock is None else clock
    b1, b2 = clock + tail / 3, clock + 2 * tail / 3
    windows = ((config.slow_color, passed, b1), (config.normal_color, b1, b2), (config.fast_color, b2, until))
    return [Item(shape(color), max(on, passed), min(off, until), "plan")
            for color, on, off in windows if min(off, until) > max(on, passed)]


def _point(prims, s: float) -> Point:
    prim, sp = locate(prims, s)
    return prim.point(sp)


__all__ = ["Item", "Half", "Track", "INF", "cell_center", "track"]
