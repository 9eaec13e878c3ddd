"""Display configuration in millimetres, the screen it is shown on, presets and site files.

Everything the robots see is sized in millimetres (they move at a physical speed and read a
physical line width), so the configuration is in millimetres and seconds, and only the renderer
turns millimetres into pixels with :attr:`Screen.px_per_mm`. The defaults are the thesis's
numbers: 50 mm tiles (thesis 4.1.2), 5 mm lines, 2 mm walls, 1.62 s per tile step, a 1.2 s tail
(the prototype's); the profile ``prototype`` (:data:`PROTOTYPE_PROFILE`) is the prototype's own
screen: 52 mm tiles, grey tile borders, its small preview triangle.

A *site configuration* is a JSON file holding the fields that differ from the defaults, e.g.::

    {"screen": "laptop-14", "tile_mm": 52, "step_time_s": 1.7}
    {"profile": "prototype", "screen": "monitor-24"}
    {"screen": {"width_px": 3840, "height_px": 2160, "width_mm": 1210, "height_mm": 680}}

Unknown keys and bad values raise :class:`~ozonav.errors.ConfigError` naming the file and key.

>>> robot_speeds(DisplayConfig())["black"]
30.86
>>> round(preset("monitor-24").screen.px_per_mm, 3)
3.646
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields

from ..errors import ConfigError

RGB = tuple[int, int, int]

#: The saturated colors the robot reads reliably (ozobot-facts: "Colors on a screen").
BLACK: RGB = (0, 0, 0)
WHITE: RGB = (255, 255, 255)
RED: RGB = (255, 0, 0)
GREEN: RGB = (0, 255, 0)
BLUE: RGB = (0, 0, 255)
YELLOW: RGB = (255, 255, 0)
CYAN: RGB = (0, 255, 255)
MAGENTA: RGB = (255, 0, 255)

#: The tile the prototype's sizes were chosen for (thesis 4.2: 50 mm tiles).
PROTOTYPE_TILE_MM = 50.0

#: Sizes that follow the tile unless set: field -> its size (mm) on the 50 mm tile of the thesis
#: text. Where the prototype (``ozobot-mapf-simulator`` at a715803) sized a thing by the tile the
#: value is its fraction of the tile; where it sized it in pixels, the value is its size in mm on
#: the prototype's screen (3.646 px/mm). On a 40 mm tile the curve radius is 20 mm, and so on.
#: ``bar_width_mm`` follows ``line_mm`` instead (a bar as wide as the line it crosses).
TILE_RELATIVE: dict[str, float] = {
    # the 25 mm indicator (simulator.ini) is 91 px, lengthened by 8 px at each end (drawables.py 26-39)
    "bar_length_mm": 29.4,
    "code_radius_mm": 6.5,
    "curve_radius_mm": 25.0,
    # a stop's head is held a quarter tile before the middle (path_position.py 58-67); its mark, a
    # 16 px stroke 18 px wide, reaches 8-9 px (2.2 mm) further: the drawn line ends 10.6-10.8 mm
    # before the middle of a 52 mm tile (measured headless), 10.3 mm on 50 mm
    "stop_offset_mm": 10.3,
    # wait on a turn (ozobot_agent.py 104-116): entry edge to tile/3 before the middle, then a stroke
    # to tile/4 before the middle and tile/3.5 towards the next move
    "guide_bend_mm": 50 / 3,
    "guide_end_mm": 12.5,
    "guide_side_mm": 50 / 3.5,
    # the line 15 px behind a bar, lengthened by 8 px (ozobot_agent.py 73, 81; drawables.py 26-39)
    "bar_zone_mm": 6.3,
    # the moving ends of a line are drawn to this: the prototype's head mark leads the head by
    # 2.2-2.5 mm at 60 frames per second (0.5 mm per frame); a piece shows when the mark covers
    # its middle, so the line's ends are within half a piece of the prototype's (heads.py)
    "piece_mm": 1.0,
}

#: Thesis Algorithm 5 speeds (mm/s) for red, black, blue and no line; only their ratios to black
#: are used, so a site with a different step time gets proportionally scaled speeds.
THESIS_SPEEDS: dict[str, float] = {"red": 37.0, "black": 30.0, "blue": 23.0, "white": 21.0}
#: One color of a flashing Color Code as the Ozobot's firmware expects it: 20 colors per second
#: (the simulated firmware reads colors lasting 0.4 to 2.5 times this; the prototype showed 42 ms).
OZOBOT_CODE_COLOR_S: float = 0.05


def _check_color(name: str, value: object) -> RGB:
    if (isinstance(value, tuple) and len(value) == 3
            and all(isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= 255 for v in value)):
        return value
    raise ConfigError(f"{name} must be a color [r, g, b] with whole numbers 0..255 or '#rrggbb', not {value!r}")


def _check_positive(name: str, value: object, *, whole: bool = False) -> None:
    ok = (isinstance(value, int) if whole else isinstance(value, (int, float))) and not isinstance(value, bool)
    try:
        ok = ok and math.isfinite(value)
    except OverflowError:  # a whole number too large for a float
        ok = False
    if not ok or value <= 0:
        kind = "a positive whole number" if whole else "a positive number"
        raise ConfigError(f"{name} must be {kind}, not {value!r}")


@dataclass(frozen=True)
class Screen:
    """A screen: its resolution in device pixels and its visible size in millimetres.

    ``device_pixel_ratio`` is what the browser reports: a canvas sized in CSS pixels has
    ``px_per_mm / device_pixel_ratio`` CSS pixels per millimetre.

    >>> s = Screen(1920, 1080, 310, 174)
    >>> round(s.px_per_mm, 2), round(Screen(3840, 2160, 310, 174, 2.0).css_px_per_mm, 2)
    (6.2, 6.2)
    >>> Screen.from_density(4.0, 1920, 1080).width_mm
    480.0
    """

    width_px: int = 1920
    height_px: int = 1080
    width_mm: float = 527.0
    height_mm: float = 296.0
    device_pixel_ratio: float = 1.0

    def __post_init__(self) -> None:
        for name in ("width_px", "height_px"):
            _check_positive(name, getattr(self, name), whole=True)
        for name in ("width_mm", "height_mm", "device_pixel_ratio"):
            _check_positive(name, getattr(self, name))

    @classmethod
    def from_density(cls, px_per_mm: float, width_px: int = 1920, height_px: int = 1080,
                     *, device_pixel_ratio: float = 1.0) -> "Screen":
        """A screen given by its pixel density instead of its physical size."""
        _check_positive("px_per_mm", px_per_mm)
        return cls(width_px, height_px, width_px / px_per_mm, height_px / px_per_mm, device_pixel_ratio)

    @property
    def px_per_mm(self) -> float:
        """Device pixels per millimetre: the mean of both densities, as the thesis prototype did."""
        return (self.width_px / self.width_mm + self.height_px / self.height_mm) / 2

    @property
    def css_px_per_mm(self) -> float:
        """CSS pixels per millimetre, for a browser canvas."""
        return self.px_per_mm / self.device_pixel_ratio

    def fits(self, size_mm: tuple[float, float]) -> bool:
        """Whether a drawing of ``size_mm`` (width, height) fits on the screen at physical scale."""
        return size_mm[0] <= self.width_mm + 1e-9 and size_mm[1] <= self.height_mm + 1e-9


@dataclass(frozen=True)
class DisplayConfig:
    """How plans are drawn for the robots: sizes in mm, times in s, colors as (r, g, b).

    The timing fields define the schedule every renderer and the simulator share: plan step
    ``t`` is due at ``t * step_time_s``; a path piece stays visible ``tail_s`` after the head
    passed it.

    Sizes left unset follow the tile (:data:`TILE_RELATIVE`): on the prototype's 50 mm tile they
    are its numbers, on another tile they scale with it.

    >>> c = DisplayConfig(tile_mm=52)
    >>> c.tile_mm, c.line_mm, c.curve_radius_mm, c.screen.width_px
    (52, 5.0, 26.0, 1920)
    >>> DisplayConfig(tile_mm=40, curve_radius_mm=25)
    Traceback (most recent call last):
    ozonav.errors.ConfigError: curve_radius_mm=25 must be at most half a tile (20 mm) for tile_mm=40: leave curve_radius_mm unset to follow the tile (20 mm), or make the tile larger
    >>> DisplayConfig(tile_mm=-1)
    Traceback (most recent call last):
    ozonav.errors.ConfigError: tile_mm must be a positive number, not -1
    """

    tile_mm: float = 50.0
    line_mm: float = 5.0
    wall_mm: float = 2.0
    # None: follows the tile (see TILE_RELATIVE); a number sets the size in mm.
    bar_length_mm: float | None = None
    bar_width_mm: float | None = None   # None: as wide as the following line (the robot sees a crossing)
    code_radius_mm: float | None = None
    curve_radius_mm: float | None = None   # quarter arc of a turn; at most half a tile
    stop_offset_mm: float | None = None    # a line ends this far before the middle of a stop tile
    guide_bend_mm: float | None = None     # wait on a turn: the guide bends this far before the middle,
    guide_end_mm: float | None = None      # and ends this far before it,
    guide_side_mm: float | None = None     # this far towards the next move
    bar_zone_mm: float | None = None       # line behind a bar that shows the bar's colour
    piece_mm: float | None = None          # animated paths are cut into pieces at most this long
    tile_borders: bool = False
    border_mm: float = 0.5
    start_tint: RGB = (235, 255, 235)
    goal_tint: RGB = (255, 235, 235)
    border_color: RGB = (225, 225, 225)
    blocked_color: RGB = (205, 205, 205)   # light: the robot reads white, the walls around it stop it
    arrow_color: RGB = BLACK               # the preview triangle at the tile edge (prototype)
    preview_mm: float | None = None        # None: the course's larger triangle; a size: the prototype's
    line_color: RGB = BLACK
    wall_color: RGB = BLACK
    slow_color: RGB = BLUE
    normal_color: RGB = BLACK
    fast_color: RGB = RED
    code_colors: tuple[RGB, ...] = (RED, YELLOW, CYAN, YELLOW)
    code_color_s: float = 0.042         # the prototype's 42 ms per color (thesis: 20 per second)
    code_s: float = 1.2                 # the U-turn code shows once, from the arrival, this long
    step_time_s: float = 1.62
    tail_s: float = 1.2
    screen: Screen = field(default_factory=Screen)
    _derived: frozenset = field(default=frozenset(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _check_positive("tile_mm", self.tile_mm)
        _check_positive("line_mm", self.line_mm)
        derived = set()
        for name, at_prototype in TILE_RELATIVE.items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, self.tile_mm * at_prototype / PROTOTYPE_TILE_MM)
                derived.add(name)
        if self.bar_width_mm is None:
            object.__setattr__(self, "bar_width_mm", self.line_mm)
            derived.add("bar_width_mm")
        object.__setattr__(self, "_derived", frozenset(derived))
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "_derived" or (f.name == "preview_mm" and value is None):
                continue
            if f.name == "screen":
                if not isinstance(value, Screen):
                    raise ConfigError(f"screen must be a Screen, not {value!r}")
            elif f.name == "tile_borders":
                if not isinstance(value, bool):
                    raise ConfigError(f"tile_borders must be true or false, not {value!r}")
            elif f.name == "code_colors":
                colors = tuple(_check_color(f.name, c) for c in value) if isinstance(value, (list, tuple)) else ()
                if len(colors) < 2 or any(a == b for a, b in zip(colors, colors[1:] + colors[:1])):
                    raise ConfigError("code_colors must list at least two colors, none repeated next to "
                                      f"itself in the loop, not {value!r}")
                object.__setattr__(self, f.name, colors)
            elif f.name.endswith(("_color", "_tint")):
                object.__setattr__(self, f.name, _check_color(f.name, value))
            else:
                _check_positive(f.name, value)
        if self.tile_mm < 2 * self.line_mm:
            # Below this a tile holds no line with room beside it.
            raise ConfigError(f"tile_mm={self.tile_mm:g} is less than twice line_mm={self.line_mm:g}: "
                              f"use tile_mm >= {2 * self.line_mm:g} or a thinner line_mm")
        if self.piece_mm < 0.1:
            raise ConfigError(f"piece_mm={self.piece_mm:g} is below 0.1 mm: use piece_mm >= 0.1 "
                              "(or leave it unset to follow the tile)")
        if not self.guide_end_mm < self.guide_bend_mm < self.tile_mm / 2:
            raise ConfigError(f"guide_end_mm={self.guide_end_mm:g} < guide_bend_mm={self.guide_bend_mm:g} < half a "
                              f"tile ({self.tile_mm / 2:g} mm) must hold: leave them unset to follow the tile")
        half = self.tile_mm / 2
        for name, ok, bound in (("curve_radius_mm", self.curve_radius_mm <= half, "at most"),
                                ("stop_offset_mm", self.stop_offset_mm < half, "less than"),
                                ("code_radius_mm", self.code_radius_mm < half, "less than"),
                                ("bar_length_mm", self.bar_length_mm <= self.tile_mm, "at most a tile,")):
            if not ok:
                limit = f"{self.tile_mm:g} mm" if name == "bar_length_mm" else f"half a tile ({half:g} mm)"
                raise ConfigError(f"{name}={getattr(self, name):g} must be {bound.rstrip(',')} {limit} "
                                  f"for tile_mm={self.tile_mm:g}: leave {name} unset to follow the tile "
                                  f"({TILE_RELATIVE[name] * self.tile_mm / PROTOTYPE_TILE_MM:g} mm), "
                                  "or make the tile larger")

    @property
    def head_speed_mm_s(self) -> float:
        """Speed of the head (the robot's scheduled position) on a straight line: one tile per step.
        The robot's speeds follow from it: :func:`robot_speeds`."""
        return self.tile_mm / self.step_time_s

    def replace(self, **changes) -> "DisplayConfig":
        """A copy with ``changes``; the sizes that followed the tile keep following it.

        >>> DisplayConfig().replace(tile_mm=40).curve_radius_mm
        20.0
        """
        values = {f.name: getattr(self, f.name) for f in fields(self) if f.init and f.name not in self._derived}
        return DisplayConfig(**{**values, **changes})

    @property
    def derived(self) -> frozenset[str]:
        """The size fields that were not given and follow ``tile_mm`` (or ``line_mm``)."""
        return self._derived

    def to_json(self, *, derived: bool = True) -> dict:
        """The site-file object of this configuration: every field, or with ``derived=False``
        without the sizes that follow the tile (so the file keeps them following it)."""
        data = asdict(self)
        data.pop("_derived")
        if not derived:
            for name in self._derived:
                data.pop(name)
        for key, value in data.items():
            if key.endswith(("_color", "_tint")):
                data[key] = list(value)
        data["code_colors"] = [list(c) for c in self.code_colors]
        return data


def robot_speeds(config: DisplayConfig) -> dict[str, float]:
    """The robot program's speeds (mm/s) for red, black, blue and white (no line).

    Black moves exactly as fast as the head on a straight line (one tile per step); the other
    colors keep the thesis ratios 37 : 30 : 23 : 21 (Algorithm 5). With the prototype's 50 mm in
    1.62 s that gives black 30.9 mm/s instead of the rounded 30.

    >>> robot_speeds(DisplayConfig(step_time_s=50 / 30))
    {'red': 37.0, 'black': 30.0, 'blue': 23.0, 'white': 21.0}
    """
    black = config.head_speed_mm_s
    return {name: round(black * v / THESIS_SPEEDS["black"], 2) for name, v in THESIS_SPEEDS.items()}


PRESETS: dict[str, Screen] = {
    "monitor-24": Screen(1920, 1080, 527.0, 296.0),
    "laptop-14": Screen(1920, 1080, 310.0, 174.0),
}


#: The prototype's own screen profile (``resources/config/simulator.ini`` at a715803, the
#: configuration of its last commits, from which the thesis's 1620 ms step and 1200 ms tail come):
#: 52 mm tiles, grey (150, 150, 150) tile borders of 0.5 mm (1 px on its 3.646 px/mm monitor), and
#: the preview as its small triangle, the wall width in pixels (``graphics/drawables.py`` 81-99,
#: ``simulator/agents/agent.py`` 88-94): 7 px, 1.6 mm, half outside the tile.
#: Its bars, their colour zone and the U-turn code were sized in mm or pixels, not by the tile,
#: so they keep their sizes on its 52 mm tile.
PROTOTYPE_PROFILE: dict = {"tile_mm": 52.0, "tile_borders": True, "border_mm": 0.5,
                           "border_color": (150, 150, 150), "preview_mm": 1.6,
                           "bar_length_mm": TILE_RELATIVE["bar_length_mm"], "bar_zone_mm": TILE_RELATIVE["bar_zone_mm"],
                           "code_radius_mm": TILE_RELATIVE["code_radius_mm"]}

#: Named display profiles: the thesis text's (the defaults) and the prototype's.
PROFILES: dict[str, dict] = {"thesis": {}, "prototype": PROTOTYPE_PROFILE}


def preset(name: str, profile: str = "thesis") -> DisplayConfig:
    """The configuration of ``profile`` (``thesis``: the defaults; ``prototype``:
    :data:`PROTOTYPE_PROFILE`) on a named screen (``monitor-24``, ``laptop-14``).

    >>> preset("monitor-24", "prototype").tile_mm
    52.0
    """
    if name not in PRESETS:
        raise ConfigError(f"unknown screen preset {name!r}; known: {', '.join(PRESETS)}")
    if profile not in PROFILES:
        raise ConfigError(f"unknown display profile {profile!r}; known: {', '.join(PROFILES)}")
    return DisplayConfig(screen=PRESETS[name], **PROFILES[profile])


# The site-file reader and writer live in sitefile.py; imported here so that both are
# reached as before (config.load_config, ...).
from .sitefile import config_from_json, load_config, save_config  # noqa: E402

__all__ = ["DisplayConfig", "Screen", "PRESETS", "PROFILES", "PROTOTYPE_PROFILE", "TILE_RELATIVE", "PROTOTYPE_TILE_MM", "preset", "robot_speeds", "config_from_json",
           "load_config", "save_config", "THESIS_SPEEDS", "OZOBOT_CODE_COLOR_S", "RGB",
           "BLACK", "WHITE", "RED", "GREEN", "BLUE", "YELLOW", "CYAN", "MAGENTA"]
