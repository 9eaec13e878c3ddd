"""Which scale the live display uses on the screen it is on, and whether the map fits there.

The browser reports its screen (:class:`Measured`: size in CSS pixels and devicePixelRatio); it
cannot report millimetres. The physical scale (device pixels per millimetre) comes, in order, from

1. the site file (:func:`site_file`), written by the in-widget calibration or by hand, when it
   describes a screen of this resolution;
2. the configuration's screen, when it was set (not the default) and has this resolution;
3. otherwise a guess: the CSS inch (96 CSS pixels per 25.4 mm), which real screens miss by up to
   a third. The display then says "not calibrated: robots will not follow at this scale".

:func:`fit_advice` says whether a map fits the screen at that scale, and if not, what would.

>>> m = Measured(1920, 1080, 1.0)
>>> s = choose_scale(m)
>>> s.source, round(s.px_per_mm, 3), s.calibrated
('guess', 3.78, False)
>>> fit_advice((500.0, 100.0), 50.0, s.screen_mm(m)).fits
True
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path as FilePath

from ..errors import ConfigError, OzonavError
from ..files import read_json, write_text
from .config import DisplayConfig, Screen, config_from_json

#: The CSS inch: 96 CSS pixels per 25.4 mm, what a browser claims when it knows nothing better.
CSS_PX_PER_MM = 96 / 25.4
#: Two screens are the same when their device-pixel sizes differ by less than this fraction.
SAME_SCREEN = 0.02
NOT_CALIBRATED = "not calibrated: robots will not follow at this scale"
#: Device pixels per mm a real screen has, with a wide margin: a wall projection (about 0.5) to a
#: phone (about 20). A site file or a calibration outside is a typo, never a scale to draw at.
SCREEN_PX_PER_MM = (0.1, 100.0)
#: The largest screen side (CSS pixels) and devicePixelRatio a browser may report.
MAX_SCREEN_CSS_PX = 100_000
MAX_DPR = 20.0


def implausible_scale(px_per_mm: float) -> str:
    """Why ``px_per_mm`` (device px per mm) cannot be a screen's, or ``""`` if it can.

    >>> implausible_scale(3.6), implausible_scale(1e-9)
    ('', '1e-09 px/mm is not a screen (a screen has 0.1 to 100 px per mm)')
    """
    low, high = SCREEN_PX_PER_MM
    if isinstance(px_per_mm, (int, float)) and not isinstance(px_per_mm, bool) and low <= px_per_mm <= high:
        return ""
    shown = f"{px_per_mm:.3g}" if isinstance(px_per_mm, (int, float)) else repr(px_per_mm)
    return f"{shown} px/mm is not a screen (a screen has {low:g} to {high:g} px per mm)"


@dataclass(frozen=True)
class Measured:
    """The screen as the browser reports it: ``screen.width/height`` (CSS px), devicePixelRatio."""

    width_css: float
    height_css: float
    device_pixel_ratio: float = 1.0

    @property
    def device_px(self) -> tuple[int, int]:
        return (round(self.width_css * self.device_pixel_ratio), round(self.height_css * self.device_pixel_ratio))

    def same_as(self, screen: Screen) -> bool:
        """Whether ``screen`` has this screen's resolution (in device pixels)."""
        w, h = self.device_px
        return (abs(screen.width_px - w) <= SAME_SCREEN * w and abs(screen.height_px - h) <= SAME_SCREEN * h)

    @classmethod
    def from_json(cls, data: dict) -> "Measured":
        try:
            m = cls(float(data["screen"][0]), float(data["screen"][1]), float(data.get("dpr", 1.0)))
        except (KeyError, TypeError, ValueError, IndexError):
            raise ConfigError(f"the browser sent a screen the display cannot read: {data!r}") from None
        if not all(math.isfinite(v) and v > 0 for v in (m.width_css, m.height_css, m.device_pixel_ratio)):
            raise ConfigError(f"the browser sent a screen the display cannot read: {data!r}")
        if max(m.width_css, m.height_css) > MAX_SCREEN_CSS_PX or m.device_pixel_ratio > MAX_DPR:
            raise ConfigError(f"the browser reported a screen no screen is ({m.width_css:.3g}x{m.height_css:.3g} "
                              f"CSS px, devicePixelRatio {m.device_pixel_ratio:.3g})")
        return m


@dataclass(frozen=True)
class Scale:
    """Device pixels per mm, where the number came from, and what the display says about it."""

    px_per_mm: float
    source: str           # "site file", "configured", "guess"
    calibrated: bool
    note: str

    def screen_mm(self, measured: Measured) -> tuple[float, float]:
        """The screen's size in mm at this scale."""
        w, h = measured.device_px
        return (w / self.px_per_mm, h / self.px_per_mm)

    def to_json(self) -> dict:
        return {"px_per_mm": self.px_per_mm, "source": self.source, "calibrated": self.calibrated,
                "note": self.note}


def site_file() -> FilePath:
    """Where the site file is: ``$OZONAV_SITE``, else ``ozonav/site.json`` in the user's config folder."""
    if os.environ.get("OZONAV_SITE"):
        return FilePath(os.environ["OZONAV_SITE"]).expanduser()
    base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    return FilePath(base) / "ozonav" / "site.json"


def read_site(path: FilePath | None = None) -> DisplayConfig | None:
    """The site configuration, or None when there is no site file (a broken one raises)."""
    path = site_file() if path is None else FilePath(path)
    if not path.exists():
        return None
    return config_from_json(read_json(path, ConfigError, "site configuration"), source=path)


def _describe(screen: Screen) -> str:
    return f"{screen.width_px}x{screen.height_px} px, {screen.width_mm:.0f}x{screen.height_mm:.0f} mm"


def choose_scale(measured: Measured | None = None, *, site: DisplayConfig | None = None,
                 configured: Screen | None = None, site_path: object = None) -> Scale:
    """The scale for this screen: the site file's, the configured screen's, or the guess.

    Without a measurement (no browser yet) the site file or configured screen is taken as it is.

    >>> laptop = Screen(2560, 1600, 286, 179, 2.0)
    >>> choose_scale(Measured(1280, 800, 2.0), configured=laptop).source
    'configured'
    >>> s = choose_scale(Measured(1920, 1080, 1.0), configured=laptop)
    >>> s.source, s.note.startswith(NOT_CALIBRATED)
    ('guess', True)
    """
    skipped = []
    for screen, source in ((site.screen if site else None, "site file"), (configured, "configured")):
        if screen is None:
            continue
        why = implausible_scale(screen.px_per_mm)
        if why:                           # e.g. a site file of 1e-300 mm: never draw at that scale
            skipped.append(f"the {source}'s scale is not used: {why}")
            continue
        if measured is None or measured.same_as(screen):
            where = f" {site_path}" if source == "site file" and site_path else ""
            return Scale(screen.px_per_mm, source, True,
                         f"calibrated ({source}{where}): {screen.px_per_mm:.2f} px/mm")
        w, h = measured.device_px
        skipped.append(f"the {source} describes a {screen.width_px}x{screen.height_px} px screen, this one is "
                       f"{w}x{h}")
    dpr = measured.device_pixel_ratio if measured else 1.0
    px_per_mm = CSS_PX_PER_MM * dpr
    guess = f"{NOT_CALIBRATED} (a guess, 96 CSS px per inch: {px_per_mm:.2f} px/mm"
    if measured:
        w, h = measured.device_px
        guess += f"; would make this {w}x{h} px screen {w / px_per_mm:.0f}x{h / px_per_mm:.0f} mm"
    guess += "). Calibrate: press Calibrate (C in full screen) and match a credit card or a ruler."
    if skipped:
        guess += " (" + "; ".join(skipped) + ")"
    return Scale(px_per_mm, "guess", False, guess)


@dataclass(frozen=True)
class Fit:
    """Whether a map fits a screen at physical scale, and the one-line advice when it does not."""

    fits: bool
    message: str

    def to_json(self) -> dict:
        return {"fits": self.fits, "message": self.message}


def fit_advice(size_mm: tuple[float, float], tile_mm: float | None, screen_mm: tuple[float, float]) -> Fit:
    """Does a ``size_mm`` drawing fit ``screen_mm``? If not: tiles per row and column that fit,
    the largest tile that would fit this map, or the drawing's size when it is not a tile map.

    >>> print(fit_advice((500, 100), 50, (286, 179)).message)
    does not fit at physical scale: this 10x2-tile map is 500x100 mm, the screen 286x179 mm. It fits 5x3 tiles of 50 mm; this map fits with tiles of at most 28 mm, or a map of at most 5x3 tiles.
    """
    w, h = size_mm
    sw, sh = screen_mm
    if w <= sw + 1e-6 and h <= sh + 1e-6:
        return Fit(True, f"fits at physical scale: {w:.0f}x{h:.0f} mm on a {sw:.0f}x{sh:.0f} mm screen")
    head = "does not fit at physical scale: "
    if not tile_mm:
        return Fit(False, head + f"this view is {w:.0f}x{h:.0f} mm, the screen {sw:.0f}x{sh:.0f} mm.")
    cols, rows = round(w / tile_mm), round(h / tile_mm)
    per_row, per_col = int(sw // tile_mm), int(sh // tile_mm)
    largest = math.floor(min(sw / max(cols, 1), sh / max(rows, 1)))
    return Fit(False, head + f"this {cols}x{rows}-tile map is {w:.0f}x{h:.0f} mm, the screen {sw:.0f}x{sh:.0f} mm. "
               f"It fits {per_row}x{per_col} tiles of {tile_mm:g} mm; this map fits with tiles of at most "
               f"{largest} mm, or a map of at most {per_row}x{per_col} tiles.")


def save_calibration(px_per_mm: float, measured: Measured, path: FilePath | None = None) -> FilePath:
    """Write this screen at ``px_per_mm`` into the site file, keeping the file's other settings."""
    path = site_file() if path is None else FilePath(path)
    if not (isinstance(px_per_mm, (int, float)) and math.isfinite(px_per_mm) and px_per_mm > 0):
        raise ConfigError(f"a calibration must be a positive number of px per mm, not {px_per_mm!r}")
    if implausible_scale(px_per_mm):
        raise ConfigError(f"a calibration of {implausible_scale(px_per_mm)}: not saved")
    data = read_json(path, ConfigError, "site configuration") if path.exists() else {}
    if not isinstance(data, dict):
        raise ConfigError("expected a JSON object of configuration fields", path=path)
    w, h = measured.device_px
    data["screen"] = {"width_px": w, "height_px": h, "width_mm": round(w / px_per_mm, 2),
                      "height_mm": round(h / px_per_mm, 2), "device_pixel_ratio": measured.device_pixel_ratio}
    config_from_json(data, source=path)           # never write a file that would not read back
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OzonavError(f"cannot make the folder for the site file: {e.strerror or e}", path=path) from None
    write_text(path, json.dumps(data, indent=2) + "\n", ConfigError, "site configuration")
    return path


__all__ = ["Measured", "Scale", "Fit", "choose_scale", "fit_advice", "site_file", "read_site",
           "save_calibration", "CSS_PX_PER_MM", "NOT_CALIBRATED", "SCREEN_PX_PER_MM", "implausible_scale"]
