"""The display scene: the one source of truth for what is on the screen at each moment.

:func:`timeline` turns (instance, plan, configuration, version) into drawing :class:`Item` s in
millimetres, each visible during ``[t_on, t_off)`` seconds since Start: the map layer always, the
preview arrows before Start (t < 0), the plan lines from 0. :func:`scene_at` lists the shapes
visible at ``t`` in draw order; the PNG renderer, the live player and the simulated robots only
draw or sense those shapes (the simulator through :func:`color_at`).

The versions follow thesis chapter 4:

0. the whole plan as full paths from Start (crossings become intersections);
1. an animated segment per robot: the *head* at the robot's scheduled position (step ``t`` due at
   ``t * step_time_s``, constant speed between tile middles, a wait holds it), the *tail* the part
   of the path the head passed during the last ``tail_s``; sharp turns;
2. curved turns; on a stop the line ends ``stop_offset_mm`` before the tile middle (kiss problem);
   a guiding line when a robot waits on a turn; the flashing U-turn Color Code before a robot
   leaves the way it came;
3. (final) the tail colored by age: blue (slow) for the first third of ``tail_s``, black (normal),
   red (fast) for the last third, curves always blue; artificial intersections (bars across the
   path) where the robot reads the color, the last one before a turn always blue.

Animated paths are cut into pieces of at most ``piece_mm`` whose windows are computed from the
schedule, so a renderer only compares times: a piece appears when the head enters it (so the line
leads the scheduled position by less than a piece) and goes ``tail_s`` later. The head moves through each half tile (tile middle
to edge or edge to middle) in half a step: on a curve, which is shorter, it is slower, which is
why curves are blue.

Design choices the thesis leaves open:

- Blocked tiles are filled light gray (the sensor model reads white) and walled by 2 mm wall lines
  like any missing edge: a robot that strays meets a wall, never a wide black area to follow.
- Preview arrows are light gray too, so that a robot switched on before Start does not follow one.
- On a stop the head still reaches the tile middle on schedule, but the last ``stop_offset_mm`` of
  the line is only drawn when the agent leaves (its pieces count as passed at the departure).
- A wait on a turn parks the head in the middle of the arc; the guiding line runs ``guide_mm``
  from there in the direction of the next move, from arrival to departure, so that the robot
  stands pointing along its next move when the line reappears. (A guide along the arc's tangent
  left the simulated robot parked at 45 degrees, beside the next move, and it lost the line.)
- Bars sit at a third of a tile apart, a quarter of that shifted forwards (12.5, 29.2, 45.8 mm
  from the entry edge of a 50 mm tile), only on straight halves the agent drives through and not
  in the part of a stop that is drawn late; none in a turn tile.
- The U-turn code shows during the second half of the wait but at most ``code_s`` (4 loops)
  before the departure, so that a robot that has turned does not read it twice on a long wait;
  its colors change every ``code_color_s`` from its start, whatever the frame phase, so each
  color covers exactly 3 frames of a 60 Hz screen.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(2, 0)])
>>> tl = timeline(inst, [[(0, 0), (1, 0), (2, 0)]], DisplayConfig(), version=3)
>>> tl.size_mm, round(tl.duration, 2)
((150.0, 50.0), 4.14)
>>> color_at(scene_at(tl, 1.62), (70.0, 25.0)), color_at(scene_at(tl, -1), (70.0, 25.0))
((0, 0, 255), (255, 255, 255))
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .. import arguments, limits
from ..errors import ArgumentTypeError, ConfigError
from ..grid import Instance
from ..maneuvers import Visit, is_perpendicular, is_uturn_wait, is_wait_on_turn, visits
from ..plan import makespan
from ..types import Cell, Plan
from ..validate import plan_fits
from .config import RGB, WHITE, DisplayConfig
from .geometry import (Arc, Circle, Point, Polygon, Polyline, Primitive, Segment, Shape, length, locate,
                       quarter_turn, rectangle, split)

INF = math.inf
LAYERS = ("map", "preview", "plan")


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


@dataclass(frozen=True)
class Timeline:
    """Every item of one display run, in draw order, and the run's size and length."""

    items: tuple[Item, ...]
    size_mm: tuple[float, float]
    duration: float
    version: int
    config: DisplayConfig = field(repr=False)
    tracks: tuple[Track, ...] = field(default=(), repr=False)

    def head(self, agent: int, t: float) -> Point:
        """Where ``agent`` (0-based) is scheduled at time ``t`` (tile middles at whole steps)."""
        return self.tracks[agent].position(t)


def scene_at(timeline: Timeline, t: float) -> list[Shape]:
    """The shapes visible at time ``t``, in draw order (t < 0: the preview)."""
    return [item.shape for item in timeline.items if item.t_on <= t < item.t_off]


def color_at(shapes: list[Shape], point: Point) -> RGB:
    """The color of the topmost shape covering ``point``, else the white background."""
    for shape in reversed(shapes):
        if shape.covers(point):
            return shape.color
    return WHITE


#: The robot's eight surface colors in firmware order (ozobot-facts).
ROBOT_COLORS = ("black", "red", "green", "yellow", "blue", "magenta", "cyan", "white")
_HUES = {0: "red", 60: "yellow", 120: "green", 180: "cyan", 240: "blue", 300: "magenta", 360: "red"}


def classify_color(rgb: RGB, *, dark: float = 0.6, gray: float = 0.35) -> str:
    """A simple model of the robot's color sensor: one of its eight colors.

    The brightest channel decides how much light comes back: below ``dark`` (of full) the robot
    reads black (a dark blue is read as black). Otherwise a color with little saturation
    ((max - min) / max below ``gray``) is white, and a saturated one is the nearest of the six
    hue corners. The thresholds are a model, not measured: they make the light tints, the light
    gray arrows and blocked tiles white and every saturated display color itself.

    >>> [classify_color(c) for c in [(235, 255, 235), (0, 0, 120), (0, 255, 255), (200, 200, 200)]]
    ['white', 'black', 'cyan', 'white']
    """
    hi, lo = max(rgb) / 255, min(rgb) / 255
    if hi < dark:
        return "black"
    if (hi - lo) / hi < gray:
        return "white"
    r, g, b = (c / 255 for c in rgb)
    if hi == r:
        hue = (60 * (g - b) / (hi - lo)) % 360
    elif hi == g:
        hue = 60 * (b - r) / (hi - lo) + 120
    else:
        hue = 60 * (r - g) / (hi - lo) + 240
    return _HUES[min(_HUES, key=lambda h: abs(h - hue))]


def cell_center(cell: Cell, config: DisplayConfig) -> Point:
    """The middle of a tile in mm."""
    return ((cell[0] + 0.5) * config.tile_mm, (cell[1] + 0.5) * config.tile_mm)


def timeline(instance: Instance, plan: Plan | None, config: DisplayConfig | None = None, version: int = 3,
             ) -> Timeline:
    """Every drawing item of a display run of ``plan`` on ``instance`` (``plan`` None: the map only).

    Raises
    ------
    PlanError
        If the plan does not fit the instance (:func:`~ozonav.validate.plan_fits` with
        ``drawable``: agent count, start cells, moves through walls).
    LimitError
        If the timeline's estimated size exceeds the memory budget (:mod:`ozonav.limits`).
    """
    config = DisplayConfig() if config is None else config
    if version not in (0, 1, 2, 3):
        raise ConfigError(f"display version must be 0, 1, 2 or 3, not {version!r}")
    if not isinstance(config, DisplayConfig):
        raise ArgumentTypeError(f"config must be a DisplayConfig or None, not {type(config).__name__}")
    arguments.instance(instance)
    if plan is not None:
        plan = plan_fits(instance, plan, drawable=True)
    limits.check_timeline(instance, plan, config, version)
    grid = instance.grid
    items = list(map_items(instance, config))
    tracks: tuple[Track, ...] = ()
    if plan is not None:
        items += _preview_items(plan, config)
        if version == 0:
            items += _full_path_items(plan, config)
        tracks = tuple(_track(path, config, curved=version >= 2)[0] for path in plan)
        if version >= 1:
            items += _animated_items(plan, config, version)
    # The run is over when the last agent has arrived and the last item has changed.
    ends = [i.t_off for i in items if i.t_off < INF] + [i.t_on for i in items if -INF < i.t_on < INF]
    if plan is not None:
        ends.append(makespan(plan) * config.step_time_s)
    size = (grid.width * config.tile_mm, grid.height * config.tile_mm)
    return Timeline(tuple(items), size, max(ends, default=0.0), version, config, tracks)


def map_items(instance: Instance, config: DisplayConfig) -> list[Item]:
    """The map layer: tints, blocked tiles, optional tile borders, walls (always visible)."""
    grid, tile = instance.grid, config.tile_mm
    shapes: list[Shape] = []
    starts, goals = set(instance.starts), set(instance.goals)
    for cell in sorted(starts | goals, key=grid.index):
        x0, y0 = cell[0] * tile, cell[1] * tile
        both = cell in starts and cell in goals
        shapes.append(rectangle(x0, y0, x0 + tile, y0 + tile, config.start_tint if cell in starts else config.goal_tint))
        if both:  # checker pattern: goal-tinted squares on the start tint
            n = 4
            q = tile / n
            shapes += [rectangle(x0 + i * q, y0 + j * q, x0 + (i + 1) * q, y0 + (j + 1) * q, config.goal_tint)
                       for j in range(n) for i in range(n) if (i + j) % 2]
    for cell in sorted(grid.blocked, key=grid.index):
        shapes.append(rectangle(cell[0] * tile, cell[1] * tile, (cell[0] + 1) * tile, (cell[1] + 1) * tile,
                                config.blocked_color))
    width_mm, height_mm = grid.width * tile, grid.height * tile
    if config.tile_borders:
        shapes += [Polyline(((x * tile, 0.0), (x * tile, height_mm)), config.border_color, config.border_mm)
                   for x in range(1, grid.width)]
        shapes += [Polyline(((0.0, y * tile), (width_mm, y * tile)), config.border_color, config.border_mm)
                   for y in range(1, grid.height)]
    w, half = config.wall_mm, config.wall_mm / 2
    # Inner walls: between neighbouring tiles without an edge, unless both are blocked. They
    # overhang half a wall at each end so that corners close.
    for y in range(grid.height):
        for x in range(grid.width):
            for nx, ny in ((x + 1, y), (x, y + 1)):
                if not grid.in_bounds((nx, ny)) or grid.has_edge((x, y), (nx, ny)):
                    continue
                if (x, y) in grid.blocked and (nx, ny) in grid.blocked:
                    continue
                if nx > x:
                    a, b = (nx * tile, max(y * tile - half, 0.0)), (nx * tile, min((y + 1) * tile + half, height_mm))
                else:
                    a, b = (max(x * tile - half, 0.0), ny * tile), (min((x + 1) * tile + half, width_mm), ny * tile)
                shapes.append(Polyline((a, b), config.wall_color, w))
    # The perimeter lies inside the map so that tile coordinates stay exact.
    shapes += [Polyline(((0.0, half), (width_mm, half)), config.wall_color, w),
               Polyline(((0.0, height_mm - half), (width_mm, height_mm - half)), config.wall_color, w),
               Polyline(((half, 0.0), (half, height_mm)), config.wall_color, w),
               Polyline(((width_mm - half, 0.0), (width_mm - half, height_mm)), config.wall_color, w)]
    return [Item(s, -INF, INF, "map") for s in shapes]


def _preview_items(plan: Plan, config: DisplayConfig) -> list[Item]:
    """Before Start, an arrow on each start tile in the direction of the agent's first move."""
    tile, items = config.tile_mm, []
    for path in plan:
        first = visits(path)[0]
        cx, cy = cell_center(first.cell, config)
        if first.goes is None:  # never moves: a dot says "place a robot here, any way round"
            items.append(Item(Circle((cx, cy), 0.08 * tile, config.arrow_color), -INF, 0.0, "preview"))
            continue
        ux, uy = first.goes
        vx, vy = -uy, ux
        # (along, across) outline in tile units: shaft, then head.
        outline = ((-0.25, -0.06), (0.05, -0.06), (0.05, -0.16), (0.25, 0.0), (0.05, 0.16), (0.05, 0.06),
                   (-0.25, 0.06))
        points = tuple((cx + (a * ux + c * vx) * tile, cy + (a * uy + c * vy) * tile) for a, c in outline)
        items.append(Item(Polygon(points, config.arrow_color), -INF, 0.0, "preview"))
    return items


def _full_path_items(plan: Plan, config: DisplayConfig) -> list[Item]:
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
    """A stretch of one half tile: on a curve or not, when the head passes its start."""

    a: Point
    b: Point
    passed: float
    curved: bool
    round_caps: bool


@dataclass(frozen=True)
class _Bar:
    at: Point
    tangent: Point
    passed: float
    blue: bool = False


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


def _track(path, config: DisplayConfig, *, curved: bool):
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


def _animated_items(plan: Plan, config: DisplayConfig, version: int) -> list[Item]:
    """Versions 1-3: pieces of the path shown while the head passed them less than ``tail_s`` ago."""
    pieces, bars, extras = [], [], []
    for path in plan:
        _, parts = _track(path, config, curved=version >= 2)
        agent_bars: list[_Bar] = []
        for half, visit, is_entry, is_curve in parts:
            if is_entry and is_curve and agent_bars:
                agent_bars[-1] = _Bar(agent_bars[-1].at, agent_bars[-1].tangent, agent_bars[-1].passed, True)
            p, b = _cut(half, visit, is_entry, is_curve, config, version)
            pieces += p
            agent_bars += b
        bars += agent_bars
        if version >= 2:
            extras += _wait_items(path, config, version)
    items = []
    for piece in pieces:
        shape = lambda color, piece=piece: Polyline((piece.a, piece.b), color, config.line_mm, piece.round_caps)  # noqa: E731
        items += _aged(shape, piece.passed, piece.curved, config, version)
    for bar in bars:
        n = (-bar.tangent[1] * config.bar_length_mm / 2, bar.tangent[0] * config.bar_length_mm / 2)
        ends = ((bar.at[0] + n[0], bar.at[1] + n[1]), (bar.at[0] - n[0], bar.at[1] - n[1]))
        shape = lambda color, ends=ends: Polyline(ends, color, config.bar_width_mm)  # noqa: E731
        items += _aged(shape, bar.passed, bar.blue, config, version)
    return items + extras


def _aged(shape, passed: float, always_slow: bool, config: DisplayConfig, version: int) -> list[Item]:
    """Items of one piece: one black window (versions 1-2), or blue / black / red by age (3)."""
    tail = config.tail_s
    if version < 3:
        return [Item(shape(config.line_color), passed, passed + tail, "plan")]
    if always_slow:
        return [Item(shape(config.slow_color), passed, passed + tail, "plan")]
    b1, b2, b3 = passed + tail / 3, passed + 2 * tail / 3, passed + tail
    return [Item(shape(config.slow_color), passed, b1, "plan"), Item(shape(config.normal_color), b1, b2, "plan"),
            Item(shape(config.fast_color), b2, b3, "plan")]


def _bar_positions(visit: Visit, is_entry: bool, config: DisplayConfig) -> list[float]:
    """Arc lengths within a straight half where bars go: three per tile, shifted forwards."""
    tile, h = config.tile_mm, config.tile_mm / 2
    us = [tile * (k + 0.75) / 3 for k in range(3)]
    return [u for u in us if u < h] if is_entry else [u - h for u in us if u > h]


def _cut(half: Half, visit: Visit, is_entry: bool, is_curve: bool, config: DisplayConfig, version: int):
    """Pieces and bars of one half tile."""
    total = length(half.prims)
    speed_t = (half.t1 - half.t0) / total
    # On a stop (the agent waits here, or stays for good) the last stop_offset of the line only
    # appears when the agent leaves: the robot, which coasts on, stops in the middle (kiss problem).
    sharp_corner = not is_curve and is_perpendicular(visit.came, visit.goes)
    stop = (version >= 2 and is_entry and not is_curve and (visit.waits or visit.is_last))
    hidden = total - config.stop_offset_mm if stop else INF
    reveal = visit.leave * config.step_time_s if visit.leave is not None else INF
    bar_at = [s for s in _bar_positions(visit, is_entry, config) if s < hidden] if version >= 3 and not is_curve else []
    marks = {0.0, total}
    offset = 0.0
    for prim in half.prims:
        offset += prim.length
        marks.add(min(offset, total))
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
            pieces.append(_Piece(_point(half.prims, a), _point(half.prims, b), passed, on_arc, on_arc or at_corner))
    bars = []
    for s in bar_at:
        prim, sp = locate(half.prims, s)
        bars.append(_Bar(prim.point(sp), prim.tangent(sp), half.t0 + s * speed_t))
    return pieces, bars


def _point(prims, s: float) -> Point:
    prim, sp = locate(prims, s)
    return prim.point(sp)


def _wait_items(path, config: DisplayConfig, version: int) -> list[Item]:
    """Guiding lines for waits on a turn and the flashing U-turn code (versions 2 and 3)."""
    step, items = config.step_time_s, []
    for visit in visits(path):
        arrive, leave = visit.arrive * step, (visit.leave * step if visit.leave is not None else INF)
        if is_wait_on_turn(visit):
            # Park the robot turned towards its next move (thesis Figure 4.13): from where the head
            # waits (the middle of the arc) a short straight line in the direction of the next
            # move; the robot follows it, coasts on and stands pointing along its next move.
            entry, _, _ = _halves_of(visit, config, True)
            prim, s = locate(entry, length(entry))
            px, py = prim.point(s)
            gx, gy = visit.goes
            end = (px + gx * config.guide_mm, py + gy * config.guide_mm)
            color = config.slow_color if version >= 3 else config.line_color
            items.append(Item(Polyline(((px, py), end), color, config.line_mm), arrive, leave, "plan"))
        if is_uturn_wait(visit):
            # The second half of the wait, so that the robot has stopped on the circle first (as
            # the prototype), but at most code_s before it leaves: a robot that has read the code
            # and turned round must not find it still flashing and read it again.
            start = max((arrive + leave) / 2, leave - config.code_s)
            d, colors = config.code_color_s, config.code_colors
            center = cell_center(visit.cell, config)
            k = 0
            while start + k * d < leave - 1e-9:
                on, off = start + k * d, min(start + (k + 1) * d, leave)
                items.append(Item(Circle(center, config.code_radius_mm, colors[k % len(colors)]), on, off, "plan"))
                k += 1
    return items


__all__ = ["Item", "Timeline", "Track", "Half", "timeline", "scene_at", "color_at", "classify_color",
           "cell_center", "map_items", "ROBOT_COLORS", "LAYERS", "Polyline", "Circle", "Polygon", "Shape"]
