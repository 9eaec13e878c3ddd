"""The robot's sensors: reading the line sensor array, the color sensor and the front from the scene.

:meth:`SensorsMixin.sense` reads one robot's sensors; :func:`sense_all` reads every robot's with
one scene query (the fast path of a run). Both hand the reading to
:meth:`SensorsMixin.take_reading`, which applies the color sensor's noise.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .sensing import COLORS, SceneIndex, Surface, WHITE

if TYPE_CHECKING:
    from .robot import Robot


class SensorsMixin:
    """Sensing for :class:`~ozonav.sim.robot.Robot` (uses its pose, ``spec``, ``noise`` and ``rng``)."""

    def sense(self, surface: Surface | SceneIndex, t: float) -> None:
        """Read every sensor at time ``t`` (use :func:`sense_all` for many robots at once)."""
        points = self.spec.sensor_points(self.x, self.y, self.heading)
        if self.sensor_shift != (0.0, 0.0):
            (a, b), c, s = self.sensor_shift, math.cos(self.heading), math.sin(self.heading)
            points = points + np.array([a * c + b * s, a * s - b * c])
        if isinstance(surface, SceneIndex):
            reading = surface.sense(points, t)
            mid = len(self.spec.sensor_offsets_mm) // 2
            self.take_reading(reading.line[:-1], int(reading.color[-1]), front=int(reading.color[mid]))
        else:
            colors = surface.colors(points, t)
            mid = len(self.spec.sensor_offsets_mm) // 2
            self.take_reading(colors[:-1] != WHITE, int(colors[-1]), front=int(colors[mid]))

    def take_reading(self, line: np.ndarray, color: int, on: list[int] | None = None,
                     front: int | None = None) -> None:
        """Take what the sensors read: the line array, the color index (``on``: the indices of
        ``line`` that are set, when the caller has them; ``front``: the color under the middle of
        the array, where flashing codes are read; default ``color``)."""
        if self.noise.color_error and self.rng.random() < self.noise.color_error:
            color = int(self.rng.integers(len(COLORS)))
        self.front = color if front is None else front
        self.line, self.color = np.asarray(line, bool), color
        self._on = np.flatnonzero(self.line).tolist() if on is None else on


def sense_all(robots: list[Robot], surface: Surface | SceneIndex, t: float) -> None:
    """Read the sensors of every robot with one scene query (the fast path of a run)."""
    if not robots:
        return
    spec = robots[0].spec
    if any(r.spec is not spec for r in robots):
        for r in robots:
            r.sense(surface, t)
        return
    pose = np.array([(r.x, r.y, r.heading) for r in robots])
    c, s = np.cos(pose[:, 2:3]), np.sin(pose[:, 2:3])
    ahead = np.append(np.full(len(spec.sensor_offsets_mm), spec.sensor_ahead_mm), spec.color_ahead_mm)
    side = np.append(np.asarray(spec.sensor_offsets_mm), 0.0)
    # Same layout as RobotSpec.sensor_points: ahead along the heading, side to the left (s, -c).
    x = pose[:, 0:1] + ahead * c + side * s
    y = pose[:, 1:2] + ahead * s - side * c
    shift = np.array([r.sensor_shift for r in robots])
    if shift.any():
        x = x + shift[:, 0:1] * c + shift[:, 1:2] * s
        y = y + shift[:, 0:1] * s - shift[:, 1:2] * c
    points = np.stack([x.ravel(), y.ravel()], axis=1)
    n = len(ahead)
    if isinstance(surface, SceneIndex):
        reading = surface.sense(points, t)
        line, color = reading.line.reshape(-1, n), reading.color.reshape(-1, n)
    else:
        color = np.asarray(surface.colors(points, t)).reshape(-1, n)
        line = color != WHITE
    sensors = line[:, :-1]
    colors = color[:, -1].tolist()
    middle = len(spec.sensor_offsets_mm) // 2
    fronts = color[:, middle].tolist()
    for k, (robot, row) in enumerate(zip(robots, sensors.tolist())):
        robot.take_reading(sensors[k], colors[k], [i for i, seen in enumerate(row) if seen], fronts[k])


__all__ = ["SensorsMixin", "sense_all"]
