"""The screen's fiducials: ArUco markers the display shows around the map so a camera finds it.

Eight markers lie outside the map, a gap away from its edge (walls included): four in a column on
its left and four on its right when the screen is wide enough for that (every thesis map but the
snake), else four in a row above it and four below. Each group holds two corners and two spares,
so that with any two covered (a hand, a robot parked on the edge) at least six remain and the
homography camera pixels -> display millimetres is still well determined. Coordinates are the
display scene's (mm, ``x`` right, ``y`` down, ``(0, 0)`` the map's top-left corner), so the
left column has negative ``x``. A fiducial is upright: its corners are top-left, top-right,
bottom-right, bottom-left, as ``cv2.aruco`` reports them.

>>> from ozonav.grid import Grid, Instance
>>> from ozonav.display.config import DisplayConfig
>>> layout = fiducial_layout(DisplayConfig(), Instance(Grid(4, 3), starts=[], goals=[]))
>>> len(layout), layout[0].id, layout[0].centre_mm, layout[0].size_mm, layout[0].place
(8, 49, (-17.0, 9.0), 18.0, 'left top')
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..display.config import DisplayConfig
from ..grid import Instance
from .markers import MARKER_CELLS, MAX_ROBOTS, marker_image

#: Fiducial ids, from the top of the 4x4_50 dictionary down (robots wear 1..MAX_ROBOTS).
FIDUCIAL_IDS: tuple[int, ...] = tuple(range(49, 41, -1))
FIDUCIAL_MM = 18.0
#: From the map's edge to a fiducial's black border: its quiet zone and 4 mm clear of the wall.
GAP_MM = 8.0

assert min(FIDUCIAL_IDS) > MAX_ROBOTS


@dataclass(frozen=True)
class Fiducial:
    """Marker ``id`` shown upright, centred on ``centre_mm``, ``size_mm`` across (black border included)."""

    id: int
    centre_mm: tuple[float, float]
    size_mm: float
    place: str = ""           # where it is, for messages ("left top", ...)

    def corners(self) -> np.ndarray:
        """The four corners (mm) in ``cv2.aruco``'s order: top-left, top-right, bottom-right, bottom-left."""
        (x, y), h = self.centre_mm, self.size_mm / 2
        return np.array([(x - h, y - h), (x + h, y - h), (x + h, y + h), (x - h, y + h)], dtype=np.float64)


def fiducial_layout(config: DisplayConfig, instance: Instance, *, size_mm: float = FIDUCIAL_MM,
                    gap_mm: float = GAP_MM) -> tuple[Fiducial, ...]:
    """The fiducials around ``instance``'s map drawn with ``config`` (see the module doc)."""
    w, h = instance.grid.width * config.tile_mm, instance.grid.height * config.tile_mm
    d = gap_mm + size_mm / 2
    ring = 2 * (d + size_mm / 2 + size_mm / MARKER_CELLS)
    if w + ring <= config.screen.width_mm or h + ring > config.screen.height_mm:
        ys = (size_mm / 2, h / 3, 2 * h / 3, h - size_mm / 2)
        names = ("top", "upper middle", "lower middle", "bottom")
        spots = [(-d, y, f"left {n}") for y, n in zip(ys, names)] + [(w + d, y, f"right {n}") for y, n in zip(ys, names)]
    else:
        xs = (size_mm / 2, w / 3, 2 * w / 3, w - size_mm / 2)
        names = ("left", "left middle", "right middle", "right")
        spots = [(x, -d, f"top {n}") for x, n in zip(xs, names)] + [(x, h + d, f"bottom {n}") for x, n in zip(xs, names)]
    return tuple(Fiducial(i, (float(x), float(y)), float(size_mm), place) for i, (x, y, place) in zip(FIDUCIAL_IDS, spots))


def extent_mm(layout: tuple[Fiducial, ...], quiet_mm: float | None = None) -> tuple[float, float, float, float]:
    """``(x0, y0, x1, y1)``: what the display must show for the fiducials, each with its white
    quiet zone of one cell (``quiet_mm``) around it."""
    c = np.concatenate([f.corners() for f in layout])
    q = quiet_mm if quiet_mm is not None else max(f.size_mm for f in layout) / MARKER_CELLS
    return float(c[:, 0].min() - q), float(c[:, 1].min() - q), float(c[:, 0].max() + q), float(c[:, 1].max() + q)


def draw_fiducials(canvas: np.ndarray, layout: tuple[Fiducial, ...], origin_mm: tuple[float, float],
                   px_per_mm: float) -> np.ndarray:
    """Paint ``layout`` into ``canvas`` (an RGB or gray image whose pixel (0, 0) is at ``origin_mm``
    and which has ``px_per_mm``), each marker on a white quiet zone; returns the canvas."""
    import cv2
    for f in layout:
        cells = MARKER_CELLS + 2
        side = f.size_mm * cells / MARKER_CELLS
        x0 = round((f.centre_mm[0] - side / 2 - origin_mm[0]) * px_per_mm)
        y0 = round((f.centre_mm[1] - side / 2 - origin_mm[1]) * px_per_mm)
        n = round(side * px_per_mm)
        cell = max(1, n // cells)
        img = np.full((cells * cell, cells * cell), 255, np.uint8)
        img[cell:-cell, cell:-cell] = marker_image(f.id, cell)
        img = cv2.resize(img, (n, n), interpolation=cv2.INTER_NEAREST)
        if canvas.ndim == 3:
            img = np.repeat(img[:, :, None], canvas.shape[2], axis=2)
        ys, xs = slice(max(0, y0), min(canvas.shape[0], y0 + n)), slice(max(0, x0), min(canvas.shape[1], x0 + n))
        canvas[ys, xs] = img[ys.start - y0:ys.stop - y0, xs.start - x0:xs.stop - x0]
    return canvas


__all__ = ["Fiducial", "FIDUCIAL_IDS", "fiducial_layout", "extent_mm", "draw_fiducials"]
