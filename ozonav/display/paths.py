"""Animated paths of display versions 1-4 (and 0's full paths), cut into timed pieces.

Each agent's *track* is the line its head follows: per tile an entry half (edge to middle) and an
exit half (middle to edge), straight, or a quarter circle on a turn (versions 2 and 3). Plan step
``t`` is due at ``t * step_time_s``; the head crosses each half in half a step (so on a curve,
which is shorter, it is slower: why curves are blue). Paths are cut into pieces of at most
``piece_mm`` whose windows come from the schedule, so a renderer only compares times: a piece
appears when the head enters it and goes ``tail_s`` later. Version 3 colours a piece by its age
(blue, black, red by thirds of ``tail_s``) and adds the bars (artificial intersections).

Every rule is the thesis prototype's; ``docs/DISPLAY-RULES.md`` lists each with its thesis
section and constant. Where neither the thesis nor the prototype notes say:

- On a stop the head still reaches the tile middle on schedule, but the last ``stop_offset_mm`` of
  the line is only drawn when the agent leaves (its pieces count as passed at the departure).
- On a wait on a turn the head runs straight to the middle and waits there; the drawn line bends
  where a stop's line would end. The next line starts from the middle when the agent leaves.
- Bars sit a third of a tile apart, a quarter of that shifted forwards (12.5, 29.2, 45.8 mm from
  the entry edge of a 50 mm tile).
- U-turn code colours change every ``code_color_s`` from the scheduled arrival, whatever the
  frame phase.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..maneuvers import Visit, is_perpendicular, is_turn, is_uturn_wait, is_wait_on_turn, visits
from ..types import Cell, Plan
from .config import DisplayConfig
from .geometry import Arc, Circle, Point, Polyline, Primitive, Segment, Shape, length, locate, quarter_turn, split

INF = math.inf


@dataclass(frozen=True)
class Version4:
    """Our improvements over ESO-OzoNav 3 (display version 4), each switchable.

    Each answers a failure class of thesis Table 5.3 (``docs/DISPLAY-RULES.md``, version 4). With
    every switch off (``Version4.off()``) version 4 draws exactly version 3.

    double_bar_before_turn
        A second blue bar half way between the last two bars before a turn. Missed intersections
        (MI) fail a run when the robot misses the one bar that slows it before a curve; with two,
        a robot that misses one still reads blue at the other, only 8 mm earlier.
    slow_before_stop
        Treat every stop (a wait, the goal, a U-turn, a wait on a turn) like a turn: its last bar
        and the line after it are blue. Every robot then arrives at the slow speed and coasts the
        same short way, so it stops on the U-turn code (CC) and parks on its guiding line (WoT).
    code_delay_s
        Start the U-turn code this long after the scheduled arrival (it still shows ``code_s``, or
        until the agent leaves). A robot rides behind its segment's head, so a late one would
        otherwise find the code half over (CC: read only in part, or read and turned too late).
    """

    double_bar_before_turn: bool = False   # measured: it costs EC on the roundabout (DISPLAY-RULES.md)
    slow_before_stop: bool = True
    code_delay_s: float = 0.4

    def __post_init__(self) -> None:
        from ..errors import ConfigError
        for name in ("double_bar_before_turn", "slow_before_stop"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"{name} must be true or false, not {getattr(self, name)!r}")
        delay = self.code_delay_s
        if isinstance(delay, bool) or not isinstance(delay, (int, float)) or not 0 <= delay < 10:
            raise ConfigError(f"code_delay_s must be a number of seconds from 0 to 10, not {delay!r}")

    @classmethod
    def off(cls) -> "Version4":
        """Every improvement switched off: version 4 is then version 3."""
        return cls(double_bar_before_turn=False, slow_before_stop=False, code_delay_s=0.0)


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



def full_path_items(plan: Plan, config: DisplayConfig) -> list[Item]:
    """Version 0: each path as one line through the tile middles, shown from Start on."""
    items = []
    for path in plan:
        cells = [v.cell for v in visits(path)]
        if len(cells) > 1:
            points = tuple(cell_center(c, config) for c in cells)
            items.append(Item(Polyline(points, config.line_color, config.line_mm), 0.0, INF, "plan"))
    return items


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
    clock: float | None = None
    until: float | None = None
    slow: bool = False


@dataclass(frozen=True)
class _Bar:
    at: Point
    tangent: Point
    s: float
    passed: float
    blue: bool = False


def _halves_of(visit: Visit, config: DisplayConfig, curved: bool):
    """The entry and exit halves (tracks) of a visit's tile, and whether the tile is a curve."""
    h = config.tile_mm / 2
    m = cell_center(visit.cell, config)
    entry = exit_ = None
    if curved and is_turn(visit):
        prims = quarter_turn(m, visit.came, visit.goes, h, config.curve_radius_mm)
        entry, exit_ = split(prims, length(prims) / 2)
        return entry, exit_, True
    if visit.came is not None:
        entry = (Segment((m[0] - visit.came[0] * h, m[1] - visit.came[1] * h), m),)
    if visit.goes is not None:
        exit_ = (Segment(m, (m[0] + visit.goes[0] * h, m[1] + visit.goes[1] * h)),)
    return entry, exit_, False


def track(path, config: DisplayConfig, *, curved: bool):
    """An agent's schedule: halves with head times, plus per half the visit it belongs to.

    Returns the :class:`Track` and a list of ``(half, visit, is_entry, is_curve)``.
    """
    step = config.step_time_s
    vs = visits(path)
    halves, parts = [], []
    for visit in vs:
        entry, exit_, is_curve = _halves_of(visit, config, curved)
        if entry is not None:  # arrives at the middle at arrive * step, half a step after the edge
            half = Half(entry, (visit.arrive - 0.5) * step, visit.arrive * step)
            halves.append(half)
            parts.append((half, visit, True, is_curve))
        if exit_ is not None:
            half = Half(exit_, visit.leave * step, (visit.leave + 0.5) * step)
            halves.append(half)
            parts.append((half, visit, False, is_curve))
    return Track(cell_center(vs[0].cell, config), tuple(halves)), parts


def animated_items(plan: Plan, config: DisplayConfig, version: int, v4: Version4 | None = None) -> list[Item]:
    """Versions 1-4: pieces of the path shown while the head passed them less than ``tail_s`` ago
    (version 4: version 3 with the improvements ``v4``, default all on)."""
    v4 = (v4 or Version4()) if version == 4 else Version4.off()
    pieces, bars, extras = [], [], []
    for path in plan:
        _, parts = track(path, config, curved=version >= 2)
        agent_pieces: list[_Piece] = []
        agent_bars: list[_Bar] = []
        offset = 0.0
        for half, visit, is_entry, is_curve in parts:
            p, b = _cut(half, visit, is_entry, is_curve, config, version, offset)
            agent_pieces += p
            agent_bars += b
            offset += length(half.prims)
        if version >= 3:
            agent_pieces, agent_bars = _bar_colors(agent_pieces, agent_bars, config, v4)
        pieces += agent_pieces
        bars += agent_bars
        if version >= 2:
            extras += _wait_items(path, config, version, v4)
    items = []
    for piece in pieces:
        shape = lambda color, piece=piece: Polyline((piece.a, piece.b), color, config.line_mm, piece.round_caps)  # noqa: E731
        items += _aged(shape, piece.passed, piece.curved or piece.slow, config, version, piece.clock, piece.until)
    for bar in bars:
        n = (-bar.tangent[1] * config.bar_length_mm / 2, bar.tangent[0] * config.bar_length_mm / 2)
        ends = ((bar.at[0] + n[0], bar.at[1] + n[1]), (bar.at[0] - n[0], bar.at[1] - n[1]))
        shape = lambda color, ends=ends: Polyline(ends, color, config.bar_width_mm)  # noqa: E731
        items += _aged(shape, bar.passed, bar.blue, config, version)
    return items + extras


def _bar_colors(pieces: list[_Piece], bars: list[_Bar], config: DisplayConfig, v4: Version4):
    """Version 3, one agent: the last bar before a turn and the line after it stay blue; the
    ``bar_zone_mm`` of line behind every bar shows the bar's colour (where the robot's colour
    sensor is when its line sensors meet the bar) and stays as long as the bar. Version 4 may add a
    second blue bar before a turn and treat stops like turns (:class:`Version4`)."""
    pieces, bars = list(pieces), list(bars)
    extra: list[_Bar] = []
    k = 0                  # bars[:k] lie behind the current piece
    since = -INF           # where the last turn or stop began: bars before it belong to it
    for i, piece in enumerate(pieces):
        while k < len(bars) and bars[k].s <= piece.s + 1e-9:
            k += 1
        slows = piece.curved or (v4.slow_before_stop and piece.stop)
        if not slows:
            continue
        if not piece.curved:
            pieces[i] = replace(piece, slow=True)            # the line into the stop, too
        if k and bars[k - 1].s > since:
            last = bars[k - 1] = replace(bars[k - 1], blue=True)
            for j in range(i - 1, -1, -1):
                if pieces[j].s < last.s - 1e-9:
                    break
                pieces[j] = replace(pieces[j], slow=True)
            if piece.curved and v4.double_bar_before_turn and k >= 2 and bars[k - 2].s > since:
                extra.append(_between(bars[k - 2], last))
        since = piece.s
    bars = sorted(bars + extra, key=lambda b: b.s)
    zone = config.bar_zone_mm
    pieces = _split_at(pieces, sorted(b.s - zone for b in bars))
    for i, piece in enumerate(pieces):
        if piece.curved:
            continue
        middle = piece.s + math.dist(piece.a, piece.b) / 2
        ahead = [b for b in bars if b.s - zone <= middle < b.s]
        if ahead:
            bar = ahead[0]
            until = max(bar.passed, piece.passed) + config.tail_s
            pieces[i] = replace(piece, clock=bar.passed, until=until, slow=piece.slow or bar.blue)
    return pieces, bars


def _between(a: _Bar, b: _Bar) -> _Bar:
    """A blue bar half way between two bars of one straight stretch."""
    mid = ((a.at[0] + b.at[0]) / 2, (a.at[1] + b.at[1]) / 2)
    return _Bar(mid, b.tangent, (a.s + b.s) / 2, (a.passed + b.passed) / 2, blue=True)


def _split_at(pieces: list[_Piece], cuts: list[float]) -> list[_Piece]:
    """The straight pieces cut where ``cuts`` (arc lengths) fall inside them."""
    out = []
    for piece in pieces:
        n = math.dist(piece.a, piece.b)
        inside = [c for c in cuts if piece.s + 1e-6 < c < piece.s + n - 1e-6] if not piece.curved else []
        start, s0, a = piece.passed, piece.s, piece.a
        for c in inside:
            f = (c - piece.s) / n
            p = (piece.a[0] + f * (piece.b[0] - piece.a[0]), piece.a[1] + f * (piece.b[1] - piece.a[1]))
            out.append(replace(piece, a=a, b=p, s=s0, passed=start, round_caps=False))
            start, s0, a = piece.passed + (c - piece.s) * piece.s_per_mm, c, p
        out.append(replace(piece, a=a, s=s0, passed=start) if inside else piece)
    return out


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


def _bar_positions(visit: Visit, is_entry: bool, config: DisplayConfig) -> list[float]:
    """Arc lengths within a straight half where bars go: three per tile, shifted forwards."""
    tile, h = config.tile_mm, config.tile_mm / 2
    us = [tile * (k + 0.75) / 3 for k in range(3)]
    return [u for u in us if u < h] if is_entry else [u - h for u in us if u > h]


def _cut(half: Half, visit: Visit, is_entry: bool, is_curve: bool, config: DisplayConfig, version: int,
         offset: float = 0.0):
    """Pieces and bars of one half tile (``offset``: the track's arc length where it starts)."""
    total = length(half.prims)
    speed_t = (half.t1 - half.t0) / total
    # On a stop (the agent waits here, or stays for good) the last stop_offset of the line only
    # appears when the agent leaves: the robot, which coasts on, stops in the middle (kiss problem).
    # On a wait on a turn the guiding line (_wait_items) takes over where the straight entry ends.
    sharp_corner = not is_curve and is_perpendicular(visit.came, visit.goes)
    stop = (version >= 2 and is_entry and not is_curve and (visit.waits or visit.is_last))
    hidden, reveal = INF, INF
    if stop and is_wait_on_turn(visit):
        hidden = total - _guide_corner(config)
    elif stop:
        hidden = total - config.stop_offset_mm
        reveal = visit.leave * config.step_time_s if visit.leave is not None else INF
    # Bars only on tiles driven straight through: none on start, goal, wait or turn tiles.
    through = visit.came is not None and visit.came == visit.goes and not visit.waits
    bar_at = _bar_positions(visit, is_entry, config) if version >= 3 and through else []
    marks = {0.0, total}
    run = 0.0
    for prim in half.prims:
        run += prim.length
        marks.add(min(run, total))
    if hidden < INF:
        marks.add(hidden)
    marks.update(bar_at)
    marks = sorted(marks)
    pieces = []
    for s0, s1 in zip(marks, marks[1:]):
        if s1 - s0 < 1e-9:
            continue
        n = max(1, math.ceil((s1 - s0) / config.piece_mm - 1e-9))
        for k in range(n):
            a, b = s0 + (s1 - s0) * k / n, s0 + (s1 - s0) * (k + 1) / n
            passed = reveal if a >= hidden - 1e-9 else half.t0 + a * speed_t
            if passed == INF:
                continue
            prim_a, sa = locate(half.prims, (a + b) / 2)
            on_arc = isinstance(prim_a, Arc)
            # A sharp corner (version 1) gets a round cap at the tile middle so that it closes.
            at_corner = sharp_corner and (b >= total - 1e-9 if is_entry else a <= 1e-9)
            pieces.append(_Piece(_point(half.prims, a), _point(half.prims, b), offset + a, passed, on_arc,
                                 on_arc or at_corner, 0.0 if a >= hidden - 1e-9 else speed_t, stop))
    bars = []
    for s in bar_at:
        prim, sp = locate(half.prims, s)
        bars.append(_Bar(prim.point(sp), prim.tangent(sp), offset + s, half.t0 + s * speed_t))
    return pieces, bars


def _guide_corner(config: DisplayConfig) -> float:
    """How far before the tile middle the guiding line of a wait on a turn bends: where any stop's
    line ends (``stop_offset_mm``); from there it runs ``guide_mm`` at 45 degrees."""
    return config.stop_offset_mm


def _point(prims, s: float) -> Point:
    prim, sp = locate(prims, s)
    return prim.point(sp)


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
            end = (bend[0] + (cx + gx) * r, bend[1] + (cy + gy) * r)
            back = (bend[0] - cx, bend[1] - cy)             # 1 mm of overlap closes the corner
            half_tile = config.tile_mm / 2
            on = (visit.arrive - 0.5) * step + (half_tile - d) / half_tile * step / 2
            color = config.slow_color if version >= 3 else config.line_color
            items.append(Item(Polyline((back, bend, end), color, config.line_mm), on, leave, "plan"))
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


__all__ = ["Version4", "Item", "Half", "Track", "INF", "cell_center", "track", "full_path_items", "animated_items"]
