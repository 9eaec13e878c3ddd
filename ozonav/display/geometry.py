"""Shapes of the display scene and the track primitives they are cut from, all in millimetres.

Coordinates are screen-like: ``x`` to the right, ``y`` downwards, ``(0, 0)`` the top-left corner
of the map, so tile ``(x, y)`` spans ``[x * tile, (x + 1) * tile]`` horizontally. Every shape can
answer "does it cover this point" exactly (:meth:`covers`), which is what the simulator's sensors
and the pixel tests ask; renderers only rasterise the same outlines.

>>> Polyline(((0, 0), (10, 0)), (0, 0, 0), 2).covers((5, 0.9)), Circle((0, 0), 1, (0, 0, 0)).covers((1, 1))
(True, False)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import RGB

Point = tuple[float, float]
_EPS = 1e-9


@dataclass(frozen=True)
class Polyline:
    """A line of ``width`` mm through ``points``: round joins at inner points; butt ends, or round
    ends with ``round_caps`` (pieces of a curve, so that they meet without gaps)."""

    points: tuple[Point, ...]
    color: RGB
    width: float
    round_caps: bool = False

    def covers(self, p: Point) -> bool:
        half = self.width / 2 + _EPS
        for a, b in zip(self.points, self.points[1:]):
            dx, dy = b[0] - a[0], b[1] - a[1]
            length = math.hypot(dx, dy)
            if length == 0:
                continue
            u = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length
            v = ((p[1] - a[1]) * dx - (p[0] - a[0]) * dy) / length
            if -_EPS <= u <= length + _EPS and abs(v) <= half:
                return True
        return any(math.hypot(p[0] - q[0], p[1] - q[1]) <= half for q in self.discs())

    def mask(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """:meth:`covers` for arrays of points (the same test, vectorised for renderers)."""
        half = self.width / 2 + _EPS
        hit = np.zeros(np.broadcast(x, y).shape, dtype=bool)
        for a, b in zip(self.points, self.points[1:]):
            dx, dy = b[0] - a[0], b[1] - a[1]
            length = math.hypot(dx, dy)
            if length == 0:
                continue
            u = ((x - a[0]) * dx + (y - a[1]) * dy) / length
            v = ((y - a[1]) * dx - (x - a[0]) * dy) / length
            hit |= (u >= -_EPS) & (u <= length + _EPS) & (np.abs(v) <= half)
        for q in self.discs():
            hit |= np.hypot(x - q[0], y - q[1]) <= half
        return hit

    def bounds(self) -> tuple[float, float, float, float]:
        """``(x0, y0, x1, y1)`` enclosing the line."""
        r = self.width / 2
        xs, ys = [p[0] for p in self.points], [p[1] for p in self.points]
        return min(xs) - r, min(ys) - r, max(xs) + r, max(ys) + r

    def discs(self) -> tuple[Point, ...]:
        """Centres of the round joins (and caps): discs of radius ``width / 2``."""
        return self.points if self.round_caps else self.points[1:-1]

    def outlines(self) -> tuple[tuple[Point, ...], tuple[Point, ...]]:
        """The rectangles of the segments and :meth:`discs`."""
        rects = []
        for a, b in zip(self.points, self.points[1:]):
            dx, dy = b[0] - a[0], b[1] - a[1]
            length = math.hypot(dx, dy)
            if length == 0:
                continue
            nx, ny = -dy / length * self.width / 2, dx / length * self.width / 2
            rects.append(((a[0] + nx, a[1] + ny), (b[0] + nx, b[1] + ny), (b[0] - nx, b[1] - ny),
                          (a[0] - nx, a[1] - ny)))
        return tuple(rects), self.discs()


@dataclass(frozen=True)
class Circle:
    """A filled disc."""

    center: Point
    radius: float
    color: RGB

    def covers(self, p: Point) -> bool:
        return math.hypot(p[0] - self.center[0], p[1] - self.center[1]) <= self.radius + _EPS

    def mask(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.hypot(x - self.center[0], y - self.center[1]) <= self.radius + _EPS

    def bounds(self) -> tuple[float, float, float, float]:
        (cx, cy), r = self.center, self.radius
        return cx - r, cy - r, cx + r, cy + r


@dataclass(frozen=True)
class Polygon:
    """A filled simple polygon (even-odd rule)."""

    points: tuple[Point, ...]
    color: RGB

    def covers(self, p: Point) -> bool:
        inside = False
        pts = self.points
        for (x1, y1), (x2, y2) in zip(pts, pts[1:] + pts[:1]):
            if (y1 > p[1]) != (y2 > p[1]):
                x = x1 + (p[1] - y1) * (x2 - x1) / (y2 - y1)
                if x > p[0]:
                    inside = not inside
        return inside

    def mask(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x, y = np.broadcast_arrays(x, y)
        inside = np.zeros(x.shape, dtype=bool)
        pts = self.points
        for (x1, y1), (x2, y2) in zip(pts, pts[1:] + pts[:1]):
            if y1 == y2:
                continue
            crosses = (y1 > y) != (y2 > y)
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            inside ^= crosses & (xc > x)
        return inside

    def bounds(self) -> tuple[float, float, float, float]:
        xs, ys = [p[0] for p in self.points], [p[1] for p in self.points]
        return min(xs), min(ys), max(xs), max(ys)


Shape = Polyline | Circle | Polygon


def rectangle(x0: float, y0: float, x1: float, y1: float, color: RGB) -> Polygon:
    return Polygon(((x0, y0), (x1, y0), (x1, y1), (x0, y1)), color)


# Track primitives: the line a head follows, parametrised by arc length s from its start.

@dataclass(frozen=True)
class Segment:
    """A straight piece of track from ``a`` to ``b``."""

    a: Point
    b: Point

    @property
    def length(self) -> float:
        return math.hypot(self.b[0] - self.a[0], self.b[1] - self.a[1])

    def point(self, s: float) -> Point:
        f = s / self.length if self.length else 0.0
        return (self.a[0] + f * (self.b[0] - self.a[0]), self.a[1] + f * (self.b[1] - self.a[1]))

    def tangent(self, s: float) -> Point:
        n = self.length or 1.0
        return ((self.b[0] - self.a[0]) / n, (self.b[1] - self.a[1]) / n)

    def sub(self, s0: float, s1: float) -> "Segment":
        return Segment(self.point(s0), self.point(s1))


@dataclass(frozen=True)
class Arc:
    """A circular piece of track: from angle ``start`` (radians, y down) sweeping ``sweep``."""

    center: Point
    radius: float
    start: float
    sweep: float

    @property
    def length(self) -> float:
        return abs(self.sweep) * self.radius

    def _angle(self, s: float) -> float:
        return self.start + math.copysign(s / self.radius, self.sweep)

    def point(self, s: float) -> Point:
        a = self._angle(s)
        return (self.center[0] + self.radius * math.cos(a), self.center[1] + self.radius * math.sin(a))

    def tangent(self, s: float) -> Point:
        a = self._angle(s)
        sign = 1.0 if self.sweep > 0 else -1.0
        return (-math.sin(a) * sign, math.cos(a) * sign)

    def sub(self, s0: float, s1: float) -> "Arc":
        return Arc(self.center, self.radius, self._angle(s0), math.copysign((s1 - s0) / self.radius, self.sweep))


Primitive = Segment | Arc


def quarter_turn(middle: Point, came: tuple[int, int], goes: tuple[int, int], half: float,
                 radius: float) -> tuple[Primitive, ...]:
    """The curved track through a tile entered moving ``came`` and left moving ``goes`` (90 degrees).

    Straight from the entry edge, a quarter circle of ``radius``, straight to the exit edge.

    >>> prims = quarter_turn((25, 25), (1, 0), (0, 1), 25, 25)
    >>> [type(p).__name__ for p in prims], round(prims[0].length, 3)
    (['Arc'], 39.27)
    >>> [tuple(round(v, 6) + 0 for v in prims[0].point(s)) for s in (0, prims[0].length)]
    [(0.0, 25.0), (25.0, 50.0)]
    """
    mx, my = middle
    p1 = (mx - came[0] * radius, my - came[1] * radius)
    p2 = (mx + goes[0] * radius, my + goes[1] * radius)
    center = (mx + radius * (goes[0] - came[0]), my + radius * (goes[1] - came[1]))
    start = math.atan2(-goes[1], -goes[0])
    # Sweep sign: the arc runs from -goes to came around the center.
    cross = (-goes[0]) * came[1] - (-goes[1]) * came[0]
    prims: list[Primitive] = []
    entry = (mx - came[0] * half, my - came[1] * half)
    exit_ = (mx + goes[0] * half, my + goes[1] * half)
    if half - radius > _EPS:
        prims.append(Segment(entry, p1))
    prims.append(Arc(center, radius, start, math.copysign(math.pi / 2, cross)))
    if half - radius > _EPS:
        prims.append(Segment(p2, exit_))
    return tuple(prims)


def split(prims: tuple[Primitive, ...], s: float) -> tuple[tuple[Primitive, ...], tuple[Primitive, ...]]:
    """The track before and after arc length ``s``."""
    before, after, offset = [], [], 0.0
    for p in prims:
        lo, hi = offset, offset + p.length
        if hi <= s + _EPS:
            before.append(p)
        elif lo >= s - _EPS:
            after.append(p)
        else:
            before.append(p.sub(0, s - lo))
            after.append(p.sub(s - lo, p.length))
        offset = hi
    return tuple(before), tuple(after)


def length(prims: tuple[Primitive, ...]) -> float:
    return sum(p.length for p in prims)


def locate(prims: tuple[Primitive, ...], s: float) -> tuple[Primitive, float]:
    """The primitive holding arc length ``s`` and the arc length within it."""
    for p in prims:
        if s <= p.length + _EPS:
            return p, min(max(s, 0.0), p.length)
        s -= p.length
    return prims[-1], prims[-1].length


__all__ = ["Point", "Polyline", "Circle", "Polygon", "Shape", "rectangle", "Segment", "Arc", "Primitive",
           "quarter_turn", "split", "length", "locate"]
