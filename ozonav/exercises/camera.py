"""Checker of notebook 08c: from a camera pixel to screen millimetres through a homography.

The camera's tracker (:class:`ozonav.camera.detect.Tracker`) finds the screen's fiducials in each
frame and fits the homography ``H`` that takes a camera pixel ``(u, v)`` to the display's
millimetres. The student writes the last step, applying ``H`` to one pixel.

>>> check_to_mm(lambda H, u, v: (u, v))
not yet: pixel (710.0, 162.4) is at (407.2, 67.7) mm on the screen; you returned (710.0, 162.4).
  hint: multiply H by the column (u, v, 1): that gives (x', y', w); the point is (x'/w, y'/w).
Verdict(False)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ._common import SEED, _call, _verdict


def homography(pixels: np.ndarray, mm: np.ndarray) -> np.ndarray:
    """The 3x3 ``H`` (``H[2, 2] = 1``) taking the four ``pixels`` to the four ``mm`` points (exactly).

    >>> H = homography(np.array([[0, 0], [2, 0], [2, 2], [0, 2]]), np.array([[0, 0], [1, 0], [1, 1], [0, 1]]))
    >>> np.round(H, 3).tolist()
    [[0.5, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 1.0]]
    """
    rows, rhs = [], []
    for (u, v), (x, y) in zip(pixels, mm):      # x (h31 u + h32 v + 1) = h11 u + h12 v + h13, and for y
        rows.append([u, v, 1, 0, 0, 0, -x * u, -x * v])
        rows.append([0, 0, 0, u, v, 1, -y * u, -y * v])
        rhs += [x, y]
    h = np.linalg.solve(np.asarray(rows, float), np.asarray(rhs, float))
    return np.append(h, 1.0).reshape(3, 3)


def _cases(count: int):
    """Tilted views of a 450 x 250 mm screen: its corners seen at jittered pixels of a 960x540 frame."""
    rng = np.random.default_rng(SEED + 83)
    screen = np.array([[0, 0], [450, 0], [450, 250], [0, 250]], float)
    frame = np.array([[120, 60], [840, 60], [840, 480], [120, 480]], float)
    for _ in range(count):
        pixels = frame + rng.uniform(-70, 70, size=(4, 2))
        H = homography(pixels, screen)
        u, v = rng.uniform([150, 90], [810, 450])
        p = H @ [u, v, 1.0]
        yield H, float(u), float(v), (p[0] / p[2], p[1] / p[2])


def check_to_mm(fn: Callable[[np.ndarray, float, float], object], *, trials: int = 20):
    """``fn(H, u, v)``: the screen point ``(x, y)`` in mm of camera pixel ``(u, v)``."""
    for H, u, v, want in _cases(trials):
        ok, got = _call(fn, H.copy(), u, v)
        if not ok:
            return _verdict(False, got, "call it like fn(H, u, v) and return (x, y).")
        try:
            x, y = (float(c) for c in got)
        except (TypeError, ValueError):
            return _verdict(False, f"{got!r} is not a point (x, y).")
        if np.hypot(x - want[0], y - want[1]) <= 1e-6 * (1 + np.hypot(*want)):
            continue
        said = f"pixel ({u:.1f}, {v:.1f}) is at ({want[0]:.1f}, {want[1]:.1f}) mm on the screen; you returned " \
               f"({x:.1f}, {y:.1f})."
        p = H @ [u, v, 1.0]
        if np.allclose((x, y), p[:2]):
            return _verdict(False, said, f"you forgot the division by w (here w = {p[2]:.3f}): the point is "
                            "(x'/w, y'/w).")
        back = np.linalg.inv(H) @ [u, v, 1.0]
        if np.allclose((x, y), back[:2] / back[2]):
            return _verdict(False, said, "that is the inverse (screen mm -> camera pixel): H itself goes from "
                            "the camera to the screen.")
        return _verdict(False, said, "multiply H by the column (u, v, 1): that gives (x', y', w); the point is "
                        "(x'/w, y'/w).")
    return _verdict(True, f"your points equal the homography's on {trials} tilted camera views.")


__all__ = ["check_to_mm", "homography"]
