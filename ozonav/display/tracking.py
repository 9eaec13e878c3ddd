"""What the live display shows for a camera when tracking is on: the screen's fiducials.

The markers themselves (ids, places, sizes, the ArUco pictures) are :mod:`ozonav.camera`'s; this
module only packs them for the player (``live.js`` paints them in whole device pixels, outside
the map, on the static layer). With tracking off the display sends nothing of this.
"""

from __future__ import annotations

import numpy as np

from .config import DisplayConfig


def fiducial_message(config: DisplayConfig, instance) -> dict:
    """The screen's fiducials as the player draws them (:func:`ozonav.camera.fiducials.fiducial_layout`).

    ``fiducials``: per marker its ``id``, ``centre_mm``, ``size_mm`` and ``cells``, the marker's
    cells row by row (1 black, 0 white, its black border included); the player paints each on a
    white quiet zone of one cell, in whole device pixels. ``extent_mm``: ``[x0, y0, x1, y1]`` of
    the fiducials with their quiet zones (the map's own box is ``[0, 0, width, height]``).
    """
    from ..camera.fiducials import extent_mm, fiducial_layout     # imported here: the camera builds on the display
    from ..camera.markers import marker_image

    layout = fiducial_layout(config, instance)
    return {"fiducials": [{"id": f.id, "centre_mm": [float(v) for v in f.centre_mm], "size_mm": float(f.size_mm),
                           "cells": (np.asarray(marker_image(f.id, 1)) < 128).astype(int).tolist()}
                          for f in layout],
            "extent_mm": [float(v) for v in extent_mm(layout)]}


__all__ = ["fiducial_message"]
