"""Measuring the calibration picture by its pixels (PNG renders and the live canvas alike)."""

from __future__ import annotations

BLACK = (0, 0, 0)


def dark_runs(image, y: int, x0: int = 0, x1: int | None = None) -> list[tuple[int, int]]:
    """The runs of black pixels on row ``y`` between ``x0`` and ``x1``, as (first, one past last)."""
    x1 = image.width if x1 is None else x1
    runs, start = [], None
    for x in range(x0, x1):
        dark = image.getpixel((x, y))[:3] == BLACK
        if dark and start is None:
            start = x
        if not dark and start is not None:
            runs.append((start, x))
            start = None
    if start is not None:
        runs.append((start, x1))
    return runs


def centre(run: tuple[int, int]) -> float:
    return (run[0] + run[1]) / 2


def measure_calibration(image, k: float, origin=(0, 0)) -> dict:
    """The calibration picture drawn at ``k`` px/mm with its top-left corner at ``origin`` (px):
    the square's side and the card's width (mm, centre to centre of their lines), and the ruler's
    ticks (widths in px, spacing in mm, length first to last in mm)."""
    ox, oy = origin
    row = lambda mm: int(oy + mm * k)  # noqa: E731
    col = lambda mm: int(ox + mm * k)  # noqa: E731
    square = dark_runs(image, row(85), col(0), col(115))
    card = dark_runs(image, row(40), col(115), col(215))
    ticks = dark_runs(image, row(128), col(0), col(170))
    centres = [centre(t) for t in ticks]
    return {
        "square_mm": (centre(square[-1]) - centre(square[0])) / k if len(square) == 2 else None,
        "card_mm": (centre(card[-1]) - centre(card[0])) / k if len(card) == 2 else None,
        "ticks": len(ticks),
        "tick_px": [b - a for a, b in ticks],
        "spacing_mm": [(b - a) / k for a, b in zip(centres, centres[1:])],
        "ruler_mm": (centres[-1] - centres[0]) / k if centres else None,
    }
