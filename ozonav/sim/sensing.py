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

import copy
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
    cell_mm
        Size of the spatial hash cells.
    """

    def __init__(self, items: Sequence[Item], *, min_line_mm: float = 3.5, bucket_s: float = 0.5,
                 cell_mm: float = 10.0):
        self.bucket_s = bucket_s
        self.cell_mm = cell_mm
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
                joins = shape.discs() if hasattr(shape, "discs") else shape.points[1:-1]
                for q in joins:                   # round joins (and round caps)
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

    @classmethod
    def from_timeline(cls, timeline: Timeline, **kwargs) -> "SceneIndex":
        """The index of a display timeline (every layer: the robot sees the whole screen)."""
        return cls(timeline.items, **kwargs)

    def retimed(self, items: Sequence[Item]) -> "SceneIndex":
        """This index with new times for the same items (same shapes, same order; a robot's clock
        paused, :meth:`ozonav.display.retime.LiveScene.pause`): no shape is indexed again."""
        if len(items) != len(self._t_on):
            raise ValueError(f"retimed needs the same {len(self._t_on)} items, not {len(items)}")
        new = copy.copy(self)
        new._t_on = np.fromiter((it.t_on for it in items), float, len(items))
        new._t_off = np.fromiter((it.t_off for it in items), float, len(items))
        new._buckets = {}
        return new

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
        """The draw-order number of the topmost item covering each point (-1: background).

        Each shape is first tested against each point with its bounding box; only the (point,
        shape) pairs that pass get the exact test, so the cost grows with what is near the robots.
        """
        seg, disc, edge = self._bucket(t)
        top = np.full(len(points), -1, np.int64)
        px, py = points[:, 0], points[:, 1]
        if seg is not None:
            i, j = _near(px, py, seg)
            if i.size:
                ux, uy = px[i] - seg["x"][j], py[i] - seg["y"][j]
                u = ux * seg["cx"][j] + uy * seg["cy"][j]
                v = uy * seg["cx"][j] - ux * seg["cy"][j]
                ok = ((u >= -_EPS) & (u <= seg["len"][j] + _EPS) & (np.abs(v) <= seg["half"][j])
                      & (seg["on"][j] <= t) & (t < seg["off"][j]))
                np.maximum.at(top, i[ok], seg["order"][j[ok]])
        if disc is not None:
            i, j = _near(px, py, disc)
            if i.size:
                ok = ((np.hypot(px[i] - disc["x"][j], py[i] - disc["y"][j]) <= disc["r"][j])
                      & (disc["on"][j] <= t) & (t < disc["off"][j]))
                np.maximum.at(top, i[ok], disc["order"][j[ok]])
        if edge is not None:
            i, j = _near(px, py, edge)
            if i.size:
                # Even-odd rule, as Polygon.covers: count the edges a ray to the right crosses.
                y = py[i]
                y1, y2 = edge["y1"][j], edge["y2"][j]
                with np.errstate(divide="ignore", invalid="ignore"):
                    x = edge["x1"][j] + (y - y1) * edge["slope"][j]
                crossing = ((y1 > y) != (y2 > y)) & (x > px[i]) & (edge["on"][j] <= t) & (t < edge["off"][j])
                n = len(self._t_on) + 1
                keys, counts = np.unique(i[crossing] * n + edge["order"][j[crossing]], return_counts=True)
                inside = keys[counts % 2 == 1]
                np.maximum.at(top, inside // n, inside % n)
        return top

    # -- internals ----------------------------------------------------------------------------

    def _bucket(self, t: float):
        """Per shape kind, the precomputed arrays of the items whose window meets ``t``'s bucket."""
        key = math.floor(t / self.bucket_s)
        if key not in self._buckets:
            b0, b1 = key * self.bucket_s, (key + 1) * self.bucket_s
            meets = (self._t_on < b1) & (self._t_off > b0)
            tables = []
            for table, build in ((self._seg, self._segments), (self._disc, self._discs), (self._edge, self._edges)):
                rows = table[meets[table[:, -1].astype(np.int64)]] if len(table) else table
                tables.append(build(rows) if len(rows) else None)
            self._buckets[key] = tuple(tables)
        return self._buckets[key]

    def _common(self, order: np.ndarray, box: np.ndarray) -> dict:
        order = order.astype(np.int64)
        return {"order": order, "on": self._t_on[order], "off": self._t_off[order], "box": box,
                "cells": _Cells(box, self.cell_mm)}

    def _segments(self, s: np.ndarray) -> dict:
        dx, dy = s[:, 2] - s[:, 0], s[:, 3] - s[:, 1]
        length = np.hypot(dx, dy)
        r = s[:, 4] + _EPS
        box = np.stack([np.minimum(s[:, 0], s[:, 2]) - r, np.maximum(s[:, 0], s[:, 2]) + r,
                        np.minimum(s[:, 1], s[:, 3]) - r, np.maximum(s[:, 1], s[:, 3]) + r])
        return {"x": s[:, 0], "y": s[:, 1], "cx": dx / length, "cy": dy / length, "len": length,
                "half": r, **self._common(s[:, 5], box)}

    def _discs(self, d: np.ndarray) -> dict:
        r = d[:, 2] + _EPS
        box = np.stack([d[:, 0] - r, d[:, 0] + r, d[:, 1] - r, d[:, 1] + r])
        return {"x": d[:, 0], "y": d[:, 1], "r": r, **self._common(d[:, 3], box)}

    def _edges(self, e: np.ndarray) -> dict:
        order = e[:, 4].astype(np.int64)
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = (e[:, 2] - e[:, 0]) / (e[:, 3] - e[:, 1])
        return {"x1": e[:, 0], "y1": e[:, 1], "y2": e[:, 3], "slope": slope,
                **self._common(e[:, 4], self._poly_box[order].T)}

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


class _Cells:
    """A spatial hash of bounding boxes: which shapes may cover a point (cells of ``size`` mm).

    Built once per time bucket; a query is a handful of numpy calls whatever the number of shapes.
    """

    def __init__(self, box: np.ndarray, size: float):
        self.size = size
        ix0, ix1 = np.floor(box[0] / size).astype(np.int64), np.floor(box[1] / size).astype(np.int64)
        iy0, iy1 = np.floor(box[2] / size).astype(np.int64), np.floor(box[3] / size).astype(np.int64)
        keys, shapes = [], []
        for k, (a0, a1, b0, b1) in enumerate(zip(ix0.tolist(), ix1.tolist(), iy0.tolist(), iy1.tolist())):
            for a in range(a0, a1 + 1):
                for b in range(b0, b1 + 1):
                    keys.append(_key(a, b))
                    shapes.append(k)
        keys, shapes = np.asarray(keys, np.int64), np.asarray(shapes, np.int64)
        order = np.argsort(keys, kind="stable")
        self.keys, self.shapes = keys[order], shapes[order]

    def pairs(self, px: np.ndarray, py: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(point, shape) index pairs whose cell holds the point."""
        q = _key(np.floor(px / self.size).astype(np.int64), np.floor(py / self.size).astype(np.int64))
        lo = np.searchsorted(self.keys, q, "left")
        counts = np.searchsorted(self.keys, q, "right") - lo
        total = int(counts.sum())
        i = np.repeat(np.arange(len(q)), counts)
        starts = np.cumsum(counts) - counts
        pos = np.arange(total) - np.repeat(starts, counts) + np.repeat(lo, counts)
        return i, self.shapes[pos]


def _key(a, b):
    # Cells within +-2**20 of the origin (5 km at 5 mm): a unique int64 per cell.
    return (a + (1 << 20)) * (1 << 21) + (b + (1 << 20))


def _near(px: np.ndarray, py: np.ndarray, table: dict) -> tuple[np.ndarray, np.ndarray]:
    """The (point, shape) index pairs where the point lies in the shape's bounding box."""
    i, j = table["cells"].pairs(px, py)
    box = table["box"]
    x, y = px[i], py[i]
    ok = (x >= box[0][j]) & (x <= box[1][j]) & (y >= box[2][j]) & (y <= box[3][j])
    return i[ok], j[ok]


__all__ = ["COLORS", "WHITE", "Surface", "Reading", "SceneIndex"]
