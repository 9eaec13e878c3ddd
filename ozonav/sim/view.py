"""Watch simulated robots on the display: an ipycanvas view, frames for a widget, a matplotlib animation, a GIF.

The display under the robots is drawn by the display package (:func:`ozonav.display.raster.figure`
and :func:`~ozonav.display.raster.render_image`) from the same timeline the robots sensed; this
module only adds the robots: a disc per robot with a notch at its front, numbered as the agents.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(2, 0)])
>>> frames = robot_frames(inst, [[(0, 0), (1, 0), (2, 0)]], fps=5, noise="none")
>>> frames[0]["robots"][0]["x"], len(frames) > 10
(25.0, True)
"""

from __future__ import annotations

import math

import numpy as np

from ..display.config import DisplayConfig
from ..display.scene import Timeline, timeline
from ..grid import Instance
from ..types import Plan
from .run import RunResult, run_once
from .sensing import SceneIndex

#: Robot body colors by agent (light, so the lines under them stay visible in a figure).
ROBOT_COLORS = ("#f4a261", "#2a9d8f", "#e9c46a", "#8ab17d", "#b56576", "#6d597a", "#e76f51", "#457b9d")


def recorded_run(instance: Instance, plan: Plan, *, version: int = 3, config: DisplayConfig | None = None,
                 **kwargs) -> tuple[Timeline, RunResult]:
    """One run with every pose recorded, and the timeline it ran on (``kwargs`` go to ``run_once``)."""
    config = DisplayConfig() if config is None else config
    tl = timeline(instance, plan, config, version)
    result = run_once(instance, plan, version=version, config=config, record=True,
                      scene=(tl, SceneIndex.from_timeline(tl)), **kwargs)
    return tl, result


def _poses_at(result: RunResult, t: float) -> np.ndarray:
    """Robot poses at time ``t`` (the recorded step just before it; the placement before any)."""
    k = int(np.searchsorted(result.times, t, side="right")) - 1
    if k < 0:
        return np.array([[x, y, h] for (x, y, h) in _placed(result)])
    return result.poses[k]


def _placed(result: RunResult):
    first = result.poses[0] if result.poses is not None and len(result.poses) else np.array(result.final)
    return [tuple(p) for p in first]


def robot_frames(instance: Instance, plan: Plan, *, version: int = 3, fps: float = 20.0,
                 config: DisplayConfig | None = None, **kwargs) -> list[dict]:
    """The run as JSON-ready frames for a canvas widget (ipycanvas, anywidget): one per ``1/fps`` s.

    Each frame is ``{"t": seconds, "robots": [{"x", "y", "heading", "radius"}, ...]}`` in mm; the
    widget draws the display timeline at ``t`` (it already has it) and these discs on top.
    """
    tl, result = recorded_run(instance, plan, version=version, config=config, **kwargs)
    radius = _radius(kwargs)
    frames = []
    for k in range(int(result.duration * fps) + 1):
        t = k / fps
        frames.append({"t": round(t, 3), "robots": [
            {"x": round(float(x), 2), "y": round(float(y), 2), "heading": round(float(h), 4), "radius": radius}
            for x, y, h in _poses_at(result, t)]})
    return frames


def _radius(kwargs: dict) -> float:
    from .robot import RobotSpec
    spec = kwargs.get("spec") or RobotSpec()
    return spec.radius_mm


def draw_robots(ax, poses, *, radius: float = 17.0, labels: bool = True) -> list:
    """Draw robots (rows ``x, y, heading``) on a matplotlib Axes in mm; returns the artists."""
    from matplotlib.patches import Circle, Polygon

    artists = []
    for agent, (x, y, h) in enumerate(poses):
        color = ROBOT_COLORS[agent % len(ROBOT_COLORS)]
        body = Circle((x, y), radius, facecolor=color, edgecolor="black", linewidth=0.8, alpha=0.55, zorder=10_000)
        c, s = math.cos(h), math.sin(h)
        nose = Polygon([(x + radius * c, y + radius * s),
                        (x + 0.45 * radius * c - 0.35 * radius * s, y + 0.45 * radius * s + 0.35 * radius * c),
                        (x + 0.45 * radius * c + 0.35 * radius * s, y + 0.45 * radius * s - 0.35 * radius * c)],
                       facecolor="black", zorder=10_001)
        ax.add_patch(body)
        ax.add_patch(nose)
        artists += [body, nose]
        if labels:
            artists.append(ax.text(x, y, str(agent + 1), ha="center", va="center", fontsize=8, zorder=10_002))
    return artists


def snapshot(instance: Instance, plan: Plan, t: float, *, version: int = 3, ax=None,
             config: DisplayConfig | None = None, result: tuple[Timeline, RunResult] | None = None, **kwargs):
    """A matplotlib Axes with the display at ``t`` and the simulated robots on it."""
    from ..display.raster import figure

    tl, run = result if result is not None else recorded_run(instance, plan, version=version, config=config,
                                                             **kwargs)
    ax = figure(tl, t, ax=ax, title=f"ESO-OzoNav {version}, t = {t:.2f} s")
    draw_robots(ax, _poses_at(run, t), radius=_radius(kwargs))
    return ax


def animation(instance: Instance, plan: Plan, *, version: int = 3, fps: float = 10.0,
              config: DisplayConfig | None = None, until: float | None = None, **kwargs):
    """A matplotlib ``FuncAnimation`` of one run (``.to_jshtml()`` in a notebook, or :func:`save_gif`).

    Every frame redraws the display from the timeline at its time, then the robots.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    from ..display.raster import figure

    tl, run = recorded_run(instance, plan, version=version, config=config, **kwargs)
    end = run.duration if until is None else min(until, run.duration)
    times = np.arange(0.0, end + 1e-9, 1.0 / fps)
    fig, ax = plt.subplots(figsize=(min(10, max(3, tl.size_mm[0] / 50)), min(8, max(2, tl.size_mm[1] / 50))))
    radius = _radius(kwargs)

    def draw(k: int):
        ax.clear()
        figure(tl, float(times[k]), ax=ax, title=f"ESO-OzoNav {version}, t = {times[k]:.1f} s")
        return draw_robots(ax, _poses_at(run, float(times[k])), radius=radius)

    anim = FuncAnimation(fig, draw, frames=len(times), interval=1000 / fps, blit=False)
    plt.close(fig)
    return anim


class CanvasView:
    """An ipycanvas view of one run: the display rendered by the display package, robots on top.

    ``view.canvas`` is the widget (show it in a notebook cell); ``view.draw(t)`` shows time ``t``;
    ``view.play()`` plays the run in (roughly) real time, ``speed`` times faster.
    """

    def __init__(self, instance: Instance, plan: Plan, *, version: int = 3, px_per_mm: float = 2.0,
                 config: DisplayConfig | None = None, **kwargs):
        from ipycanvas import Canvas

        self.timeline, self.result = recorded_run(instance, plan, version=version, config=config, **kwargs)
        self.k = px_per_mm
        self.radius = _radius(kwargs)
        w, h = self.timeline.size_mm
        self.canvas = Canvas(width=max(1, math.ceil(w * self.k)), height=max(1, math.ceil(h * self.k)))
        self.draw(0.0)

    def draw(self, t: float) -> None:
        from ipycanvas import hold_canvas

        from ..display.raster import render_image

        image = np.asarray(render_image(self.timeline, t, px_per_mm=self.k))
        with hold_canvas():
            self.canvas.put_image_data(image, 0, 0)
            for agent, (x, y, h) in enumerate(_poses_at(self.result, t)):
                cx, cy, r = x * self.k, y * self.k, self.radius * self.k
                self.canvas.global_alpha = 0.55
                self.canvas.fill_style = ROBOT_COLORS[agent % len(ROBOT_COLORS)]
                self.canvas.fill_circle(cx, cy, r)
                self.canvas.global_alpha = 1.0
                self.canvas.stroke_style = "black"
                self.canvas.stroke_circle(cx, cy, r)
                self.canvas.stroke_line(cx, cy, cx + r * math.cos(h), cy + r * math.sin(h))
                self.canvas.fill_style = "black"
                self.canvas.fill_text(str(agent + 1), cx - 3, cy + 4)

    def play(self, *, fps: float = 10.0, speed: float = 1.0) -> None:
        import time

        start = time.monotonic()
        end = self.result.duration
        while True:
            t = (time.monotonic() - start) * speed
            if t > end:
                break
            self.draw(t)
            time.sleep(1.0 / fps)          # the next frame time comes from the clock: no drift
        self.draw(end)


def save_gif(instance: Instance, plan: Plan, path, *, version: int = 3, fps: float = 10.0, **kwargs) -> None:
    """Write an animated GIF of one run (for slides), with Pillow."""
    from matplotlib.animation import PillowWriter

    from ..files import atomic_path
    with atomic_path(path, what="GIF") as tmp:   # a failed save leaves the old file
        animation(instance, plan, version=version, fps=fps, **kwargs).save(tmp, writer=PillowWriter(fps=fps))


__all__ = ["recorded_run", "robot_frames", "draw_robots", "snapshot", "animation", "save_gif", "CanvasView",
           "ROBOT_COLORS"]
