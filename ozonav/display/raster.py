"""Static renders of scene items: PNG files with Pillow and matplotlib figures for notebooks.

Both draw only the shapes of :func:`~ozonav.display.scene.scene_at` (or a list of shapes) and
compute no geometry of their own beyond scaling millimetres to pixels. PNGs are drawn without
antialiasing, each pixel the color of the topmost shape covering its centre (the test of
:func:`~ozonav.display.scene.color_at`), so that every pixel of a line has the line's saturated
color, as a robot must see it.

>>> from ozonav.display.geometry import Circle
>>> img = render_image([Circle((5, 5), 3, (255, 0, 0))], size_mm=(10, 10), px_per_mm=4)
>>> img.size, img.getpixel((20, 20)), img.getpixel((2, 2))
((40, 40), (255, 0, 0), (255, 255, 255))
"""

from __future__ import annotations

import math

from ..errors import OzonavError
from ..files import atomic_file
from ..limits import check_image
from .config import BLACK, DisplayConfig
from .geometry import Circle, Polygon, Polyline, Shape
from .scene import INF, Item, Timeline, scene_at


def _shapes_and_size(source, t: float, size_mm):
    if isinstance(source, Timeline):
        return scene_at(source, t), (size_mm or source.size_mm)
    shapes = list(source)
    if size_mm is None:
        raise TypeError("size_mm is needed when drawing a list of shapes")
    return shapes, size_mm


def render_image(source: Timeline | list[Shape], t: float = 0.0, config: DisplayConfig | None = None, *,
                 px_per_mm: float | None = None, size_mm: tuple[float, float] | None = None):
    """A Pillow image of the scene at ``t`` (a timeline) or of a list of shapes.

    ``px_per_mm`` defaults to the configuration's screen, so the image is at physical scale on it.
    """
    import numpy as np
    from PIL import Image

    shapes, size = _shapes_and_size(source, t, size_mm)
    if px_per_mm is None:
        config = config or (source.config if isinstance(source, Timeline) else DisplayConfig())
        px_per_mm = config.screen.px_per_mm
    k = px_per_mm
    width, height = check_image(size, k)   # refused before the pixels are allocated if over the budget
    pixels = np.full((height, width, 3), 255, dtype=np.uint8)
    for shape in shapes:
        # A pixel takes the color of the topmost shape covering its centre: the very test
        # color_at makes, so a PNG pixel and the simulator's sensor never disagree.
        x0, y0, x1, y1 = shape.bounds()
        i0, i1 = max(0, math.floor(x0 * k - 0.5)), min(width, math.ceil(x1 * k + 0.5))
        j0, j1 = max(0, math.floor(y0 * k - 0.5)), min(height, math.ceil(y1 * k + 0.5))
        if i0 >= i1 or j0 >= j1:
            continue
        xs = (np.arange(i0, i1) + 0.5) / k
        ys = (np.arange(j0, j1) + 0.5) / k
        hit = shape.mask(xs[None, :], ys[:, None])
        pixels[j0:j1, i0:i1][hit] = shape.color
    return Image.fromarray(pixels, "RGB")


def render_png(source: Timeline | list[Shape], t: float, config: DisplayConfig | None, path, *,
               px_per_mm: float | None = None, size_mm: tuple[float, float] | None = None):
    """Write the scene at ``t`` as a PNG file; returns the Pillow image."""
    image = render_image(source, t, config, px_per_mm=px_per_mm, size_mm=size_mm)
    with atomic_file(path, OzonavError, "PNG") as f:   # a failed save leaves the old file
        image.save(f, format="PNG")
    return image


def figure(source: Timeline | list[Shape], t: float = 0.0, *, ax=None, size_mm=None, title: str | None = None):
    """Draw the scene at ``t`` on a matplotlib Axes in millimetres (y downwards); returns the Axes."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle as MplCircle, Polygon as MplPolygon

    shapes, size = _shapes_and_size(source, t, size_mm)
    if ax is None:
        _, ax = plt.subplots(figsize=(min(10, max(3, size[0] / 50)), min(8, max(2, size[1] / 50))))
    ax.add_patch(MplPolygon([(0, 0), (size[0], 0), (size[0], size[1]), (0, size[1])],
                            facecolor="white", edgecolor="none"))
    for z, shape in enumerate(shapes):
        color = tuple(c / 255 for c in shape.color)
        if isinstance(shape, Polygon):
            ax.add_patch(MplPolygon(shape.points, facecolor=color, edgecolor="none", zorder=z))
        elif isinstance(shape, Circle):
            ax.add_patch(MplCircle(shape.center, shape.radius, facecolor=color, edgecolor="none", zorder=z))
        else:
            rects, joins = shape.outlines()
            for rect in rects:
                ax.add_patch(MplPolygon(rect, facecolor=color, edgecolor="none", zorder=z))
            for join in joins:
                ax.add_patch(MplCircle(join, shape.width / 2, facecolor=color, edgecolor="none", zorder=z))
    ax.set_xlim(0, size[0])
    ax.set_ylim(size[1], 0)
    ax.set_aspect("equal")
    ax.set_xlabel("mm")
    if title:
        ax.set_title(title)
    return ax


def calibration_timeline(config: DisplayConfig | None = None) -> Timeline:
    """A calibration view: a 100 mm square and a 150 mm ruler (ticks every 1, 5 and 10 mm).

    Shown at the screen's ``px_per_mm``, an instructor checks both with a real ruler before the
    robots go on the screen.

    >>> tl = calibration_timeline()
    >>> tl.size_mm, len(tl.items)
    ((170.0, 150.0), 154)
    """
    config = config or DisplayConfig()
    # Lines at least a pixel wide on this screen, so that no tick falls between pixel centres.
    thin = max(0.25, 1.05 / config.screen.px_per_mm)
    line = max(0.5, thin)
    x0, y0, side = 10.0, 10.0, 100.0
    corners = ((x0, y0), (x0 + side, y0), (x0 + side, y0 + side), (x0, y0 + side))
    shapes: list[Shape] = [Polyline(corners + (corners[0], corners[1]), BLACK, line)]
    ruler_y = y0 + side + 20.0
    shapes.append(Polyline(((x0, ruler_y), (x0 + 150.0, ruler_y)), BLACK, line))
    for mm in range(151):
        tick = 8.0 if mm % 10 == 0 else 5.0 if mm % 5 == 0 else 3.0
        x = x0 + mm
        shapes.append(Polyline(((x, ruler_y), (x, ruler_y - tick)), BLACK, thin if mm % 10 else line))
    # The U-turn code circle at its size: the spot a robot must stop on.
    shapes.append(Circle((x0 + side / 2, y0 + side / 2), config.code_radius_mm, (255, 0, 0)))
    items = tuple(Item(s, -INF, INF, "map") for s in shapes)
    return Timeline(items, (170.0, 150.0), 0.0, 3, config)


__all__ = ["render_image", "render_png", "figure", "calibration_timeline"]
