"""See the room: a camera above the screen tracks every robot's marker cap in display millimetres.

- :mod:`ozonav.camera.markers`: the ArUco caps robots wear and their printable sheet.
- :mod:`ozonav.camera.fiducials`: the markers the display shows around the map (the homography).
- :mod:`ozonav.camera.detect`: :class:`Tracker`, camera frames in, one :class:`Pose` per robot out.
- :mod:`ozonav.camera.capture`: frames from the browser (JPEG bytes) or a local camera.
- :mod:`ozonav.camera.virtual`: a simulated camera over simulated runs (and ``write_y4m``).
- :mod:`ozonav.camera.record`: a run's poses recorded crash-safe, and its run-record row.
- :mod:`ozonav.camera.classify`: the thesis failure classes of a tracked run
  (:mod:`ozonav.sim.observed`, the classifier for poses the simulator shares).

Needs ``cv2`` (``opencv-python-headless``); nothing outside this package imports it, so the
command line and the solvers start without it.
"""

from .fiducials import Fiducial, fiducial_layout
from .markers import cap_sheet

__all__ = ["Fiducial", "fiducial_layout", "cap_sheet"]
