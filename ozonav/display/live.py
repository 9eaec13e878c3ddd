"""The live robot display: the scene timeline animated in the browser at physical scale.

:class:`RobotDisplay` is the one-cell launcher of the lessons: the map preview with the arrows
the robots are placed on, Start / Pause / Restart, a time slider for scrubbing while paused, and a
Full screen button that shows the canvas alone on white at physical scale. In full screen the
buttons are hidden: Space starts or pauses, R restarts, Esc leaves (said at the screen's bottom edge
while not running, where the map leaves room).

Why an anywidget and not ipycanvas: the issue measured three designs in JupyterLab 4 with headless
Chromium on two cores. A Python loop drawing each frame with ipycanvas ``hold_canvas`` reached
46-52 fps with p95 frame gaps of 34-50 ms; one precomputed ipycanvas batch with ``canvas.sleep``
54-57 fps, but its sleep-based clock drifts; an anywidget player that receives the data once and
animates it with ``requestAnimationFrame`` 53-56 fps with a p95 gap of 19 ms. Only the last keeps
the plan on the wall clock while the kernel is busy, and full screen needs a JavaScript click
handler anyway (``requestFullscreen`` only works from a user gesture). So the live canvas is this
anywidget; ipycanvas stays where Python must draw interactively (the map editor).

How it keeps the rules of :mod:`ozonav.display`:

- The geometry is :func:`ozonav.display.scene.timeline`'s, sent **once** as typed arrays (one
  entry per item, in draw order; coordinates in mm). The player (``live.js``) only rasterises the
  items and, on each animation frame, draws those whose window ``[t_on, t_off)`` holds the time.
- The clock is the wall clock since Start (``performance.now()`` in the browser): every frame
  shows the scene at the current time, so a late frame is dropped and never delays the plan.
- One millimetre is ``config.screen.px_per_mm`` device pixels; the canvas backing store is in
  device pixels and its CSS size divides by the browser's ``devicePixelRatio``. Shapes are
  rasterised to whole pixels (a pixel is painted when its centre is inside, as ``covers`` and
  the PNG renderer decide), so lines have no anti-aliased fringe the robots could misread. Run
  the robots in full screen: there the canvas starts at the screen's corner, so canvas pixels
  are screen pixels; inside a notebook page the browser may place it between device pixels.
- The player measures itself and reports it in :attr:`RobotDisplay.stats` about once a second
  while running, on pause and on :meth:`RobotDisplay.request_stats`: ``fps``, ``p50_gap_ms``,
  ``p95_gap_ms``, ``max_gap_ms`` (between animation frames), ``p95_late_ms`` (callback after its
  frame began), ``p95_draw_ms``, ``clock_error_ms`` (scene time minus the system wall clock since
  Start), and ``codes``: per color of the flashing U-turn code, how long it stayed on screen from
  the frame it appeared to the frame it was replaced (``count``, ``mean_ms``, ``min_ms``,
  ``max_ms``, ``within_17ms`` of 50 ms). ``bench/display.py`` prints these figures.

Requires a Jupyter front end with the anywidget extension (installed with OzoNav).
"""

from __future__ import annotations

import math
import weakref
from pathlib import Path as FilePath

import anywidget
import traitlets

from ..errors import OzonavError
from ..maneuvers import is_oscillation, visits
from .config import DisplayConfig, Screen
from .fit import (CSS_PX_PER_MM, NOT_CALIBRATED, Measured, Scale, choose_scale, fit_advice, read_site,
                  save_calibration, site_file)
from .raster import calibration_timeline
from .scene import Timeline
from .tracking import fiducial_message
from .wire import KINDS, encode_timeline, is_code
from .scene import timeline as make_timeline

#: The displays of this kernel: a calibration saved in one rescales the others on the same site
#: file at once (the player also tells views of other kernels in the same browser, live.js).
_DISPLAYS: weakref.WeakSet = weakref.WeakSet()

#: Player states: the preview (arrows, t < 0), running on the wall clock, paused at ``time``.
STATES = ("preview", "running", "paused")


class RobotDisplay(anywidget.AnyWidget):
    """The live display of a plan (see the module docstring); display it as a cell's result.

    ``state`` is ``'preview'`` (the arrows, t < 0), ``'running'`` (the wall clock since Start) or
    ``'paused'`` (at ``time`` seconds). The buttons in the browser and the methods here change it;
    the clock lives in the browser, so after :meth:`pause` the paused ``time`` arrives from there.
    Show a display in one place only: each view runs its own clock.

    >>> from ozonav.grid import Grid, Instance
    >>> view = RobotDisplay(Instance(Grid(3, 1), [(0, 0)], [(2, 0)]), [[(0, 0), (1, 0), (2, 0)]])
    >>> view.start(); view.state, view.time
    ('running', 0.0)
    >>> view.pause(); view.seek(1.0); view.state, view.time
    ('paused', 1.0)
    """

    _esm = FilePath(__file__).with_name("live.js")
    _css = FilePath(__file__).with_name("live.css")

    scene = traitlets.Dict().tag(sync=True)
    state = traitlets.Unicode("preview").tag(sync=True)
    time = traitlets.Float(0.0).tag(sync=True)
    #: Replay the plan after a 1 s pause at its end (demonstrations, the benchmark); the clock
    #: keeps counting wall-clock seconds since Start.
    loop = traitlets.Bool(False).tag(sync=True)
    #: The player's own figures, updated by the browser about once a second while running.
    stats = traitlets.Dict().tag(sync=True)
    #: The browser's screen: ``{"screen": [width, height] (CSS px), "dpr": devicePixelRatio}``.
    measured = traitlets.Dict().tag(sync=True)
    #: The scale the player draws at (see :mod:`ozonav.display.fit`): ``px_per_mm`` (device px),
    #: ``source``, ``calibrated``, ``note``, and ``fit`` (does the map fit the screen, and advice).
    scale = traitlets.Dict().tag(sync=True)
    #: Warnings about the plan that the player shows above the map (e.g. a turn-back without a wait).
    warnings = traitlets.List(traitlets.Unicode()).tag(sync=True)
    #: What the view shows, said above it (the calibration view names its shapes).
    notes = traitlets.List(traitlets.Unicode()).tag(sync=True)
    #: What the last in-widget calibration did (the saved site file, or why it could not save).
    calibration_status = traitlets.Unicode("").tag(sync=True)
    #: The screen's fiducials for a camera (``tracking=True``, see :func:`fiducial_message`);
    #: empty when tracking is off, and the display is then exactly as without a camera.
    fiducials = traitlets.Dict().tag(sync=True)
    #: One line beside the clock (the closed loop's: who is held or lost, and why); "" shows nothing.
    loop_status = traitlets.Unicode("").tag(sync=True)
    #: Outlines over the canvas for the instructor (``{"box_mm": [x0, y0, x1, y1], "text", "kind"}``,
    #: kind ``"lost"`` or ``"held"``): page elements above the canvas, never canvas pixels.
    marks = traitlets.List(traitlets.Dict()).tag(sync=True)

    def __init__(self, instance=None, plan=None, *, config: DisplayConfig | None = None, version: int = 3,
                 timeline: Timeline | None = None, site: str | FilePath | None = None, tracking: bool = False,
                 **kwargs):
        if tracking and instance is None:
            raise TypeError("tracking needs the instance: its map's size places the screen's fiducials")
        if timeline is None:
            if instance is None:
                raise TypeError("RobotDisplay needs an instance and a plan, or a timeline=")
            timeline = make_timeline(instance, plan, config, version)
        elif config is not None and config != timeline.config:
            raise ValueError("a timeline carries its configuration: pass either timeline= or config=")
        #: The scene this display animates (the same object the PNG renders and the simulator use).
        self.timeline = timeline
        #: The map and plan shown (None for a view made from a timeline alone, such as the calibration view).
        self.instance, self.plan = instance, plan
        #: The site file the scale is read from and the calibration is saved to.
        self.site_path = FilePath(site) if site is not None else site_file()
        self._rebuild = None
        #: Patches sent (:meth:`update`) and the player's answers (switch time used, ms to apply).
        self.patches: list[dict] = []
        self._last_patch, self._rev = None, 0
        # The screen the configuration describes, if it was set (the default is no measurement).
        self._configured = timeline.config.screen if timeline.config.screen != Screen() else None
        if tracking:
            kwargs["fiducials"] = fiducial_message(timeline.config, instance)
        super().__init__(scene=encode_timeline(timeline), warnings=plan_warnings(plan) if plan else [], **kwargs)
        self._update_scale()
        self.on_msg(self._on_message)
        _DISPLAYS.add(self)

    @property
    def config(self) -> DisplayConfig:
        return self.timeline.config

    def __repr__(self) -> str:
        """What a saved notebook keeps of a display (``ozonav.widgets.lab`` saves no widget)."""
        w, h = self.timeline.size_mm
        return f"RobotDisplay: a {w:.0f}x{h:.0f} mm live display (run the cell to show it)"

    @traitlets.observe("measured")
    def _measured_changed(self, change) -> None:
        self._update_scale()

    def _measurement(self) -> Measured | None:
        return Measured.from_json(self.measured) if self.measured else None

    def _update_scale(self) -> None:
        """Choose the scale for the measured screen (site file, configured screen, guess) and say
        whether the map fits it; a calibration view is redrawn for the new scale."""
        try:
            measured = self._measurement()
        except OzonavError as e:          # an absurd screen report: the guess, and why
            self.scale = Scale(CSS_PX_PER_MM, "guess", False, f"{NOT_CALIBRATED} ({e})").to_json()
            return
        try:
            site = read_site(self.site_path)
            site_error = ""
        except OzonavError as e:          # a broken site file: say so, and do not use it
            site, site_error = None, f" (site file not used: {e})"
        scale = choose_scale(measured, site=site, configured=self._configured, site_path=self.site_path)
        data = scale.to_json()
        data["note"] += site_error
        if measured is not None:
            data["fit"] = fit_advice(self.timeline.size_mm, None if self._rebuild else self.config.tile_mm,
                                     scale.screen_mm(measured)).to_json()
        if self._rebuild is not None and abs(scale.px_per_mm - self.config.screen.px_per_mm) > 1e-9:
            self.timeline = self._rebuild(scale.px_per_mm)
            self.scene = encode_timeline(self.timeline)
        self.scale = data

    def update(self, timeline: Timeline, t: float) -> dict:
        """Show ``timeline`` from ``t`` seconds on, while running too: what was shown before ``t``
        stays (:func:`~ozonav.display.splice.splice`); only the items that differ are sent, and the
        player keeps its clock. Returns the patch's record (items sent, bytes); the player's answer
        (``t_applied``, ``apply_ms``, ``late_ms``) is added to it when it arrives."""
        from .splice import encode_patch
        msg, buffers, merged = encode_patch(self.timeline, timeline, t)
        self._rev += 1       # a view that missed a patch (shown later, reloaded) asks for the scene: _resync
        record = {"rev": self._rev, "t": float(t), "items_sent": len(buffers[msg["fields"].index("kind")]),
                  "bytes": sum(len(b) for b in buffers) + len(repr(msg)), "items": len(merged.items)}
        msg.update(rev=self._rev, base=self._rev - 1)
        self.patches.append(record)
        self._last_patch = (self.timeline, timeline, record)
        self.timeline = merged
        self.send(msg, buffers)
        return record

    def _patched(self, content) -> None:
        """The player's answer to a patch: it switched at ``t_applied`` (later than asked if late)."""
        record = next((r for r in reversed(self.patches) if r["rev"] == content.get("rev")), None)
        if record is None:
            return
        record.update({k: content.get(k) for k in ("t_applied", "apply_ms", "late_ms")})
        t, last = content.get("t_applied"), self._last_patch
        if last is not None and last[2] is record and isinstance(t, (int, float)) and t != record["t"]:
            from .splice import splice
            self.timeline = splice(last[0], last[1], float(t))   # what the player shows

    def _resync(self, rev) -> None:
        """Send a view that has patch ``rev`` the whole scene it should show now (it missed a patch)."""
        if rev == self._rev:
            return
        data = encode_timeline(self.timeline)
        names = [k for k, v in data.items() if isinstance(v, bytes)]
        self.send({**{k: v for k, v in data.items() if k not in names}, "kind": "scene", "rev": self._rev,
                   "fields": names}, [data[k] for k in names])

    def _on_message(self, _widget, content, _buffers) -> None:
        if not isinstance(content, dict):
            return
        if content.get("kind") in ("patched", "resync"):
            self._patched(content) if content["kind"] == "patched" else self._resync(content.get("rev"))
            return
        if content.get("kind") == "remeasure":     # e.g. on entering full screen: a new site file?
            self._update_scale()
            return
        if content.get("kind") != "calibrate":
            return
        try:
            measured = self._measurement()
            if measured is None:
                raise OzonavError("the browser has not reported its screen yet")
            path = save_calibration(content.get("px_per_mm"), measured, self.site_path)
            self.calibration_status = f"saved {path}"
        except OzonavError as e:
            self.calibration_status = f"not saved: {e}"
            self._update_scale()
            return
        for view in list(_DISPLAYS):         # this one, and every other one still shown
            if view is self or (view.comm is not None and view.site_path == self.site_path):
                view._update_scale()

    def calibrate(self, px_per_mm: float) -> None:
        """Save ``px_per_mm`` (device px per mm) for the measured screen, as the Save button does."""
        self._on_message(self, {"kind": "calibrate", "px_per_mm": px_per_mm}, [])

    @traitlets.validate("state")
    def _valid_state(self, proposal):
        if proposal["value"] not in STATES:
            raise traitlets.TraitError(f"state must be one of {', '.join(STATES)}, not {proposal['value']!r}")
        return proposal["value"]

    @property
    def duration(self) -> float:
        """Seconds from Start until the last robot has arrived."""
        return float(self.timeline.duration)

    def start(self) -> None:
        """Start the plan at t = 0 from the preview, or resume it from a pause."""
        if self.state == "running":
            return
        with self.hold_sync():
            if self.state == "preview":
                self.time = 0.0
            self.state = "running"

    def pause(self) -> None:
        """Freeze the plan where it is; the browser reports the time into :attr:`time`."""
        if self.state == "running":
            self.state = "paused"

    def restart(self) -> None:
        """Back to the preview: robots are placed on the arrows again, Start runs from t = 0."""
        with self.hold_sync():
            self.time = 0.0
            self.state = "preview"

    def seek(self, t: float) -> None:
        """Show the scene at ``t`` seconds (paused); not while running (the clock is the wall's)."""
        if self.state == "running":
            raise RuntimeError("pause the display before seeking: a running plan follows the wall clock")
        t = float(t)
        if not (math.isfinite(t) and 0 <= t <= self.duration):
            raise ValueError(f"time {t} s lies outside the plan (0 to {self.duration:.2f} s)")
        with self.hold_sync():
            self.time = t
            self.state = "paused"

    def request_stats(self) -> None:
        """Ask the browser for fresh :attr:`stats` now (they arrive asynchronously)."""
        self.send({"kind": "stats"})


def show(instance, plan, *, config: DisplayConfig | None = None, version: int = 3,
         site: str | FilePath | None = None, tracking: bool = False) -> RobotDisplay:
    """The live display of ``plan`` on ``instance``, for the last line of a notebook cell.

    >>> from ozonav.grid import Grid, Instance
    >>> view = show(Instance(Grid(2, 1), [(0, 0)], [(1, 0)]), [[(0, 0), (1, 0)]])
    >>> view.state, round(view.duration, 2)
    ('preview', 2.41)
    """
    return RobotDisplay(instance, plan, config=config, version=version, site=site, tracking=tracking)


#: The calibration view's caption: the picture itself has no text (nothing a robot could misread).
CALIBRATION_NOTE = ("Measure with a ruler or a card: the square is 100 mm, the box a credit card (85.60 mm "
                    "wide), the ruler 150 mm with a tick every mm. The red dot is the U-turn code circle "
                    "at its size (where a robot stops to read the code).")


def calibration(config: DisplayConfig | None = None, *, site: str | FilePath | None = None) -> RobotDisplay:
    """The calibration view at physical scale: a 100 mm square and a ruler to check with a real one.

    Use its Full screen button on the robots' screen; if the square is not 100 mm, fix the
    screen's size (or ``px_per_mm``) in the site configuration.

    >>> calibration().timeline.size_mm
    (220.0, 150.0)
    """
    config = config or DisplayConfig()
    view = RobotDisplay(timeline=calibration_timeline(config), site=site, notes=[CALIBRATION_NOTE])

    def rebuild(px_per_mm: float) -> Timeline:     # thin lines snapped to this screen's pixels
        screen = Screen.from_density(px_per_mm, config.screen.width_px, config.screen.height_px)
        return calibration_timeline(config.replace(screen=screen))

    view._rebuild = rebuild
    view._update_scale()
    return view


def plan_warnings(plan) -> list[str]:
    """What the live display warns about a plan: each turn-back without a wait (an oscillation,
    which no robot can drive: it needs a wait and the U-turn code first).

    >>> plan_warnings([[(0, 0), (1, 0), (0, 0)], [(2, 0), (2, 1)]])
    ['agent 1 turns back at (1, 0) at step 1 without a wait: the robot will lose its line there (it needs a wait before turning back)']
    """
    found = []
    for agent, path in enumerate(plan):
        for v in visits(path):
            if is_oscillation(v):
                found.append(f"agent {agent + 1} turns back at {v.cell} at step {v.arrive} without a wait: "
                             "the robot will lose its line there (it needs a wait before turning back)")
    return found


__all__ = ["RobotDisplay", "show", "calibration", "plan_warnings", "encode_timeline", "is_code", "KINDS", "STATES"]
