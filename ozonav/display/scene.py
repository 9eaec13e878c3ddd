"""The display scene: the one source of truth for what is on the screen at each moment.

:func:`timeline` turns (instance, plan, configuration, version) into drawing :class:`Item` s in
millimetres, each visible during ``[t_on, t_off)`` seconds since Start: the map layer always, the
preview arrows before Start (t < 0), the plan lines from 0. :func:`scene_at` lists the shapes
visible at ``t`` in draw order; the PNG renderer, the live player and the simulated robots only
draw or sense those shapes (the simulator through :func:`color_at`).

The versions follow thesis chapter 4 as its prototype ran them (``docs/DISPLAY-RULES.md``: each
rule, its thesis section, the prototype's behaviour and our constant); the paths themselves are
built in :mod:`ozonav.display.paths`:

0. the whole plan as full paths from Start (crossings become intersections);
1. an animated segment per robot: the *head* at the robot's scheduled position (step ``t`` due at
   ``t * step_time_s``, constant speed between tile middles, a wait holds it), the *tail* the part
   of the path the head passed during the last ``tail_s``; sharp turns;
2. curved turns; on a stop the line ends ``stop_offset_mm`` before the tile middle (kiss problem);
   a guiding line when a robot waits on a turn (in from the edge, a short stroke towards the next
   move), then the next line as the quarter arc from the entry edge; the flashing U-turn Color
   Code when a robot waits and then leaves the way it came, from its scheduled arrival, once, for
   ``code_s``;
3. (final) the tail coloured by age: blue (slow) for the first third of ``tail_s``, black
   (normal), red (fast) for the last third, curves always blue; artificial intersections (bars
   across the path, with ``bar_zone_mm`` of line behind each in its colour) on tiles driven
   straight through, where the robot reads the colour (not the first after a wait on a turn);
   the last bar before a turn or a wait on a turn and the line after it blue.

Before Start a small black triangle at the edge of each start tile shows the first move (thesis
Figure 4.7). Blocked tiles are filled light gray (the sensor model reads white) and walled like
any missing edge: a robot that strays meets a wall, never a wide black area to follow.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(2, 0)])
>>> tl = timeline(inst, [[(0, 0), (1, 0), (2, 0)]], DisplayConfig(), version=3)
>>> tl.size_mm, round(tl.duration, 2)
((150.0, 50.0), 4.03)
>>> color_at(scene_at(tl, 1.62), (70.0, 25.0)), color_at(scene_at(tl, -1), (70.0, 25.0))
((0, 0, 255), (255, 255, 255))
"""


from __future__ import annotations

from dataclasses import dataclass, field

from .. import arguments, limits
from ..errors import ArgumentTypeError, ConfigError
from ..grid import Instance
from ..maneuvers import visits
from ..plan import makespan
from ..types import Plan
from ..validate import plan_fits
from .config import RGB, WHITE, DisplayConfig
from .geometry import Circle, Point, Polygon, Polyline, Shape, rectangle
from .paths import INF, Half, Item, Track, Version4, animated_items, cell_center, full_path_items, track

LAYERS = ("map", "preview", "plan")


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




def timeline(instance: Instance, plan: Plan | None, config: DisplayConfig | None = None, version: int = 3,
             v4: Version4 | None = None) -> Timeline:
    """Every drawing item of a display run of ``plan`` on ``instance`` (``plan`` None: the map only).

    ``version`` 0-3 are the thesis's; 4 is version 3 with our improvements ``v4`` (a
    :class:`~ozonav.display.paths.Version4`, default: all of them on).

    Raises
    ------
    PlanError
        If the plan does not fit the instance (:func:`~ozonav.validate.plan_fits` with
        ``drawable``: agent count, start cells, moves through walls).
    LimitError
        If the timeline's estimated size exceeds the memory budget (:mod:`ozonav.limits`).
    """
    config = DisplayConfig() if config is None else config
    if version not in (0, 1, 2, 3, 4):
        raise ConfigError(f"display version must be 0, 1, 2, 3 or 4, not {version!r}")
    if v4 is not None and (version != 4 or not isinstance(v4, Version4)):
        raise ConfigError(f"v4 options (a Version4) only apply to version 4, not {v4!r} with version {version}")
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
            items += full_path_items(plan, config)
        tracks = tuple(track(path, config, curved=version >= 2)[0] for path in plan)
        if version >= 1:
            items += animated_items(plan, config, version, v4)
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


#: The preview marker (thesis Figure 4.7): a triangle at the edge the first move leaves by, in tile
#: units: its base this far in from the edge, its tip, its half width (the course's, larger than
#: the prototype's 1.6 mm one, which ``DisplayConfig.preview_mm`` draws: ``graphics/drawables.py`` 81-99).
PREVIEW_TRIANGLE = (0.14, 0.02, 0.1)
#: A robot that never moves gets a dot in the tile middle instead (light: it stands on it).
PREVIEW_DOT = (190, 190, 190)


def _preview_items(plan: Plan, config: DisplayConfig) -> list[Item]:
    """Before Start, a triangle on each start tile's edge in the direction of the agent's first move."""
    tile, items = config.tile_mm, []
    base, tip, half_width = (f * tile for f in PREVIEW_TRIANGLE)
    for path in plan:
        first = visits(path)[0]
        cx, cy = cell_center(first.cell, config)
        if first.goes is None:  # never moves: a dot says "place a robot here, any way round"
            items.append(Item(Circle((cx, cy), 0.08 * tile, PREVIEW_DOT), -INF, 0.0, "preview"))
            continue
        (ux, uy), h = first.goes, tile / 2
        vx, vy = -uy, ux
        # (along, across) from the tile middle, in mm.
        outline = ((h - base, -half_width), (h - tip, 0.0), (h - base, half_width))
        if config.preview_mm is not None:   # the prototype's: centred on the edge, half outside the tile
            s = config.preview_mm / 2
            outline = ((h - s, -s), (h + s, 0.0), (h - s, s))
        points = tuple((cx + a * ux + c * vx, cy + a * uy + c * vy) for a, c in outline)
        items.append(Item(Polygon(points, config.arrow_color), -INF, 0.0, "preview"))
    return items


__all__ = ["Item", "Timeline", "Track", "Half", "Version4", "timeline", "scene_at", "color_at", "classify_color",
           "cell_center", "map_items", "ROBOT_COLORS", "LAYERS", "Polyline", "Circle", "Polygon", "Shape"]
