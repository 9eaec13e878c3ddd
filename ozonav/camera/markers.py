"""ArUco markers: robot caps (printed, one per robot) and the pictures every other module draws.

A robot wears a square paper cap of :data:`CAP_MM` on its top: an ArUco marker of
:data:`MARKER_MM` (OpenCV's ``cv2.aruco``, dictionary 4x4_50: 4x4 bits and a black border, six
cells across) inside a white quiet zone of one cell. Robot ``n`` (counted from 1) wears marker id
``n``; the marker's top edge points to the robot's front, and the sheet prints an arrow and the
robot's number beside each cap (outside the cut line, so that no ink touches the quiet zone).

>>> marker_image(3, 2).shape, int(marker_image(3, 2)[0, 0])
((12, 12), 0)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import arguments
from ..errors import CameraError
from ..files import atomic_file

#: The dictionary of every marker (caps and the screen's fiducials).
DICTIONARY = "4x4_50"
#: Cells across a marker of :data:`DICTIONARY` (4 bits and a one-cell black border each side).
MARKER_CELLS = 6
#: A cap's printed side and its marker's side (mm): the Evo's top is about 30 mm across.
CAP_MM = 30.0
MARKER_MM = CAP_MM * MARKER_CELLS / (MARKER_CELLS + 2)
#: How high the cap sits above the screen (mm): the Evo's height (its top, where the cap lies).
CAP_HEIGHT_MM = 30.0
#: Marker ids robots may wear: 1 .. MAX_ROBOTS (the highest ids are the screen's fiducials).
MAX_ROBOTS = 30


def dictionary(name: str = DICTIONARY):
    """The ``cv2.aruco`` dictionary called ``name`` (``4x4_50``, ``5x5_100``, ...)."""
    import cv2
    key = "DICT_" + str(name).upper()
    if not hasattr(cv2.aruco, key):
        known = sorted(k[5:].lower() for k in dir(cv2.aruco) if k.startswith("DICT_") and "ARUCO" not in k)
        raise CameraError(f"unknown marker dictionary {name!r}; known: {', '.join(known)}")
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, key))


def marker_image(marker_id: int, cell_px: int, name: str = DICTIONARY) -> np.ndarray:
    """Marker ``marker_id`` as a gray image, ``cell_px`` pixels per cell, black border included."""
    import cv2
    size = MARKER_CELLS * cell_px
    return cv2.aruco.generateImageMarker(dictionary(name), marker_id, size, borderBits=1)


def cap_image(robot: int, px_per_mm: float, name: str = DICTIONARY) -> np.ndarray:
    """Robot ``robot``'s cap (gray, white quiet zone included), its front at the top."""
    cells = MARKER_CELLS + 2
    cell_px = max(1, round(CAP_MM * px_per_mm / cells))
    out = np.full((cells * cell_px, cells * cell_px), 255, np.uint8)
    out[cell_px:-cell_px, cell_px:-cell_px] = marker_image(robot, cell_px, name)
    return out


def cap_sheet(robots: int, *, path, dpi: int = 300, page_mm: tuple[float, float] = (210.0, 297.0)) -> Path:
    """Write a printable sheet of ``robots`` caps at physical size (A4 by default); returns the path.

    ``path`` ending in ``.pdf`` gives a PDF, ``.png`` a PNG, both at ``dpi`` (print at 100 %, no
    "fit to page"). Each cap is a square of :data:`CAP_MM` with a thin gray cut line, the robot's
    number and an arrow to its front beside it.
    """
    from PIL import Image, ImageDraw, ImageFont

    robots = arguments.whole(robots, "robots", 1, MAX_ROBOTS)
    dpi = arguments.whole(dpi, "dpi", 100, 1200)
    path = Path(path)
    kind = path.suffix.lower().lstrip(".")
    if kind not in ("pdf", "png"):
        raise CameraError("a cap sheet is written as .pdf or .png", path=path)
    k = dpi / 25.4
    width, height = round(page_mm[0] * k), round(page_mm[1] * k)
    page = Image.new("L", (width, height), 255)
    draw = ImageDraw.Draw(page)
    font = ImageFont.load_default(size=max(10, round(4 * k)))
    pitch_x, pitch_y, margin = CAP_MM + 20, CAP_MM + 16, 15.0
    per_row = int((page_mm[0] - 2 * margin + 20) // pitch_x)
    rows = int((page_mm[1] - 2 * margin - 12) // pitch_y)
    if robots > per_row * rows:
        raise CameraError(f"{robots} caps do not fit on one {page_mm[0]:g} x {page_mm[1]:g} mm page "
                          f"(at most {per_row * rows})")
    draw.text((margin * k, margin * k / 2), f"OzoNav robot caps: print at 100 % ({dpi} dpi); each square is "
              f"{CAP_MM:g} mm across, the arrow points to the robot's front", fill=0, font=font)
    for i in range(robots):
        x0 = (margin + (i % per_row) * pitch_x) * k
        y0 = (margin + 8 + (i // per_row) * pitch_y) * k
        cap = Image.fromarray(cap_image(i + 1, k)).resize((round(CAP_MM * k),) * 2, Image.NEAREST)
        page.paste(cap, (round(x0), round(y0)))
        side = CAP_MM * k
        draw.rectangle((x0 - 1, y0 - 1, x0 + side, y0 + side), outline=160, width=max(1, round(k / 4)))
        tx = x0 + side + 2 * k
        draw.text((tx, y0), f"{i + 1}", fill=0, font=ImageFont.load_default(size=round(7 * k)))
        ax, top = tx + 3 * k, y0 + 12 * k
        draw.line((ax, top + 12 * k, ax, top), fill=0, width=max(1, round(k / 2)))
        draw.polygon(((ax - 2 * k, top + 3 * k), (ax + 2 * k, top + 3 * k), (ax, top)), fill=0)
    with atomic_file(path, CameraError, "cap sheet") as f:
        page.save(f, format=kind.upper(), resolution=dpi, dpi=(dpi, dpi))
    return path


__all__ = ["DICTIONARY", "CAP_MM", "MARKER_MM", "CAP_HEIGHT_MM", "MAX_ROBOTS", "MARKER_CELLS", "dictionary",
           "marker_image", "cap_image", "cap_sheet"]
