"""What a robot's sensors see: the display scene, indexed for many point queries per time step.

The display timeline (:func:`ozonav.display.scene.timeline`) is the one source of truth; this
module adds no geometry of its own. It is a *sensing cache*: the timeline's shapes are copied
into numpy arrays (segments of polylines, join discs, filled discs, polygon edges) with their
time windows and draw order, bucketed by time, so that the colors under every sensor of every
robot are found in a few vectorised operations per step. The answer must equal
:func:`ozonav.display.scene.color_at` on :func:`~ozonav.display.scene.scene_at` (tested point
by point), only faster.

A :class:`Surface` is anything with ``colors(points, t)``: an array of color indices in the
robot's firmware order :data:`COLORS` (black 0 ... white 7). Tests build small surfaces from shapes
without a plan: :meth:`SceneIndex.from_shapes`.

>>> from ozonav.display.geometry import Polyline
>>> surface = SceneIndex.from_shapes([Polyline(((0, 0), (20, 0)), (0, 0, 255), 5)])
>>> [COLORS[c] for c in surface.colors(np.array([[10.0, 1.0], [10.0, 4.0]]), 0.0)]
['blue', 'white']
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..display.geometry import Circle, Polygon, Polyline
from ..display.scene import ROBOT_COLORS, Item, Timeline, classify_color

#: The eight colors a robot reads, in firmware order (index = color number).
COLORS: tuple[str, ...] = ROBOT_COLORS
WHITE = COLORS.index("white")
_EPS = 1e-9


class Surface(Protocol):
    """Where robots drive: the color index under each point at time ``t``."""

    def colors(self, points: np.ndarray, t: float) -> np.ndarray:
        """Color indices (``int8``, see :data:`COLORS`) of ``points`` (shape ``(n, 2)``, mm)."""
        ...


@dataclass(frozen=True)
class Reading:
    """What one call to :meth:`SceneIndex.sense` returns for every point.

    ``color`` is the color index of the topmost shape (white where there is none); ``line``
    says whether that shape is a line the robot's line sensors detect: a colored (non-white)
    shape at least ``min_line_mm`` wide. Thin marks such as 2 mm walls are read by the color
    sensor but are too thin for the line sensors (thesis 2.2.2: thin lines may go undetected).
    """

    color: np.ndarray
    line: np.ndarray


class SceneIndex:
    """A time-bucketed, vectorised copy of a display timeline for fast color queries.

    Parameters
    ----------
    items
        Timeline items in draw order.
    min_line_mm
        The narrowest shape the line sensors detect.
    bucket_s
        Length of the time buckets (items are listed in every bucket their window meets).
    """

    def __init__(self, items: Sequence[Item], *, min_line_mm: float = 3.5, bucket_s: float = 0.5):
        self.bucket_s = bucket_s
        self.min_line_mm = min_line_mm
        seg, disc, edge = [], [], []   # rows of floats; the item's order number is the last column
        t_on, t_off, color, detectable = [], [], [], []
        for order, item in enumerate(items):
            shape = item.shape
            t_on.append(item.t_on)
            t_off.append(item.t_off)
            color.append(COLORS.index(classify_color(shape.color)))
            if isinstance(shape, Polyline):
                half = shape.width / 2
                detectable.append(shape.width >= min_line_mm)
                for a, b in zip(shape.points, shape.points[1:]):
                    if math.hypot(b[0] - a[0], b[1] - a[1]) > 0:
                        seg.append((a[0], a[1], b[0], b[1], half, order))
                for q in shape.points[1:-1]:       # round joins
                    disc.append((q[0], q[1], half, order))
            elif isinstance(shape, Circle):
                detectable.append(2 * shape.radius >= min_line_mm)
                disc.append((shape.center[0], shape.center[1], shape.radius, order))
            elif isinstance(shape, Polygon):
                pts = shape.points
                xs, ys = [p[0] for p in pts], [p[1] for p in pts]
                detectable.append(min(max(xs) - min(xs), max(ys) - min(ys)) >= min_line_mm)
                for (x1, y1), (x2, y2) in zip(pts, pts[1:] + pts[:1]):
                    edge.append((x1, y1, x2, y2, order))
            else:
                raise TypeError(f"cannot sense a {type(shape).__name__}")
        self._t_on = np.asarray(t_on, float)
        self._t_off = np.asarray(t_off, float)
        self._color = np.asarray(color, np.int8)
        self._line = np.asarray(detectable, bool) & (self._color != WHITE)
        self._seg = np.asarray(seg, float).reshape(-1, 6)
        self._disc = np.asarray(disc, float).reshape(-1, 4)
        self._edge = np.asarray(edge, float).reshape(-1, 5)
        self._poly_box = self._polygon_boxes()
        self._buckets: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        finite = np.concatenate([self._t_on[np.isfinite(self._t_on)], self._t_off[np.isfinite(self._t_off)]])
        self._t_lo = float(finite.min()) if finite.size else 0.0
        self._t_hi = float(finite.max()) if finite.size else 0.0

    @classmethod
    def from_timeline(cls, timeline: Timeline, **kwargs) -> "SceneIndex":
        """The index of a display timeline (every layer: the robot sees the whole screen)."""
        return cls(timeline.items, **kwargs)

    @classmethod
    def from_shapes(cls, shapes: Iterable, **kwargs) -> "SceneIndex":
        """A still surface made of shapes (always visible), for tests and exercises."""
        return cls([Item(s) for s in shapes], **kwargs)

    # -- queries ------------------------------------------------------------------------------

    def colors(self, points: np.ndarray, t: float) -> np.ndarray:
        return self.sense(points, t).color

    def sense(self, points: np.ndarray, t: float) -> Reading:
        """Color and line detection under every point at time ``t``."""
        points = np.asarray(points, float).reshape(-1, 2)
        top = self.topmost(points, t)
        color = np.full(len(points), WHITE, np.int8)
        line = np.zeros(len(points), bool)
        hit = top >= 0
        color[hit] = self._color[top[hit]]
        line[hit] = self._line[top[hit]]
        return Reading(color, line)

    def topmost(self, points: np.ndarray, t: float) -> np.ndarray:
        """The draw-order number of the topmost item covering each point (-1: background)."""
        seg_rows, disc_rows, edge_rows = self._bucket(t)
        top = np.full(len(points), -1, np.int64)
        px, py = points[:, 0:1], points[:, 1:2]
        lo, hi = points.min(axis=0), points.max(axis=0)
        if seg_rows.size:
            s = self._seg[seg_rows]
            s = s[self._alive(s[:, 5], t) & _box_meets(np.minimum(s[:, 0], s[:, 2]) - s[:, 4],
                                                      np.maximum(s[:, 0], s[:, 2]) + s[:, 4],
                                                      np.minimum(s[:, 1], s[:, 3]) - s[:, 4],
                                                      np.maximum(s[:, 1], s[:, 3]) + s[:, 4], lo, hi)]
            if len(s):
                dx, dy = s[:, 2] - s[:, 0], s[:, 3] - s[:, 1]
                length = np.hypot(dx, dy)
                u = ((px - s[:, 0]) * dx + (py - s[:, 1]) * dy) / length
                v = ((py - s[:, 1]) * dx - (px - s[:, 0]) * dy) / length
                covered = (u >= -_EPS) & (u <= length + _EPS) & (np.abs(v) <= s[:, 4] + _EPS)
                _raise_top(top, covered, s[:, 5])
        if disc_rows.size:
            d = self._disc[disc_rows]
            d = d[self._alive(d[:, 3], t) & _box_meets(d[:, 0] - d[:, 2], d[:, 0] + d[:, 2],
                                                      d[:, 1] - d[:, 2], d[:, 1] + d[:, 2], lo, hi)]
            if len(d):
                covered = np.hypot(px - d[:, 0], py - d[:, 1]) <= d[:, 2] + _EPS
                _raise_top(top, covered, d[:, 3])
        if edge_rows.size:
            e = self._edge[edge_rows]
            e = e[self._alive(e[:, 4], t)]
            if len(e):
                boxes = self._poly_box[e[:, 4].astype(np.int64)]
                e = e[_box_meets(boxes[:, 0], boxes[:, 1], boxes[:, 2], boxes[:, 3], lo, hi)]
            if len(e):
                # Even-odd rule, as Polygon.covers: count crossings of a ray to the right per polygon.
                x1, y1, x2, y2 = e[:, 0], e[:, 1], e[:, 2], e[:, 3]
                spans = (y1 > py) != (y2 > py)
                with np.errstate(divide="ignore", invalid="ignore"):
                    x = x1 + (py - y1) * (x2 - x1) / (y2 - y1)
                crossing = spans & (x > px)
                orders, inverse = np.unique(e[:, 4], return_inverse=True)
                counts = np.zeros((len(points), len(orders)), np.int64)
                np.add.at(counts, (slice(None), inverse), crossing.astype(np.int64))
                _raise_top(top, counts % 2 == 1, orders)
        return top

    # -- internals ----------------------------------------------------------------------------

    def _alive(self, orders: np.ndarray, t: float) -> np.ndarray:
        o = orders.astype(np.int64)
        return (self._t_on[o] <= t) & (t < self._t_off[o])

    def _bucket(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rows of the segment, disc and edge tables whose item may be visible at ``t``."""
        key = math.floor(t / self.bucket_s)
        if key not in self._buckets:
            b0, b1 = key * self.bucket_s, (key + 1) * self.bucket_s
            meets = (self._t_on < b1) & (self._t_off > b0)
            self._buckets[key] = tuple(np.flatnonzero(meets[table[:, -1].astype(np.int64)])
                                       for table in (self._seg, self._disc, self._edge))
        return self._buckets[key]

    def _polygon_boxes(self) -> np.ndarray:
        """Per item, the bounding box (x0, x1, y0, y1) of its polygon edges (unused for others)."""
        n = len(self._t_on)
        x0, y0 = np.full(n, np.inf), np.full(n, np.inf)
        x1, y1 = np.full(n, -np.inf), np.full(n, -np.inf)
        if len(self._edge):
            order = self._edge[:, 4].astype(np.int64)
            np.minimum.at(x0, order, self._edge[:, 0])
            np.maximum.at(x1, order, self._edge[:, 0])
            np.minimum.at(y0, order, self._edge[:, 1])
            np.maximum.at(y1, order, self._edge[:, 1])
        return np.stack([x0, x1, y0, y1], axis=1)


def _box_meets(x0, x1, y0, y1, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Which boxes overlap the bounding box ``lo``..``hi`` of the query points."""
    return (x1 >= lo[0]) & (x0 <= hi[0]) & (y1 >= lo[1]) & (y0 <= hi[1])


def _raise_top(top: np.ndarray, covered: np.ndarray, orders: np.ndarray) -> None:
    """Keep, per point, the highest draw order among the covering shapes."""
    if not covered.any():
        return
    best = np.where(covered, orders.astype(np.int64)[None, :], -1).max(axis=1)
    np.maximum(top, best, out=top)


__all__ = ["COLORS", "WHITE", "Surface", "Reading", "SceneIndex"]
