"""Robot caps and the screen's fiducials (ozonav.camera.markers, ozonav.camera.fiducials)."""

from __future__ import annotations

import itertools
import subprocess
import sys

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

from ozonav.camera.fiducials import FIDUCIAL_IDS, fiducial_layout  # noqa: E402
from ozonav.camera.markers import CAP_MM, cap_sheet, dictionary  # noqa: E402
from ozonav.display.config import DisplayConfig  # noqa: E402
from ozonav.errors import CameraError, OzonavError  # noqa: E402
from ozonav.grid import Grid, Instance  # noqa: E402


def _detect(gray):
    corners, ids, _ = cv2.aruco.ArucoDetector(dictionary()).detectMarkers(gray)
    return corners, ([] if ids is None else ids.ravel().tolist())


def test_cap_sheet_png_holds_each_robots_marker_at_physical_size(tmp_path):
    path = cap_sheet(4, path=tmp_path / "caps.png", dpi=200)
    from PIL import Image
    image = Image.open(path)
    assert round(image.info["dpi"][0]) == 200
    corners, ids = _detect(np.asarray(image.convert("L")))
    assert sorted(ids) == [1, 2, 3, 4]
    # The marker is 6 of the cap's 8 cells: 22.5 mm, i.e. 177 px at 200 dpi.
    side_px = np.linalg.norm(corners[0][0][0] - corners[0][0][1])
    assert side_px == pytest.approx(CAP_MM * 6 / 8 * 200 / 25.4, abs=2)


def test_cap_sheet_pdf_and_bad_requests(tmp_path):
    assert cap_sheet(2, path=tmp_path / "caps.pdf").read_bytes().startswith(b"%PDF")
    with pytest.raises(CameraError, match=r"\.pdf or \.png"):
        cap_sheet(2, path=tmp_path / "caps.txt")
    with pytest.raises(OzonavError, match="robots must be a whole number from 1 to 30"):
        cap_sheet(31, path=tmp_path / "caps.png")
    assert not (tmp_path / "caps.png").exists()


def test_caps_command_line(tmp_path):
    run = lambda *a: subprocess.run([sys.executable, "-m", "ozonav.camera", "caps", *a],  # noqa: E731
                                    capture_output=True, text=True, timeout=120)
    ok = run("--robots", "3", "--out", str(tmp_path / "c.png"))
    assert ok.returncode == 0 and "3 caps" in ok.stdout and (tmp_path / "c.png").exists()
    bad = run("--robots", "0", "--out", str(tmp_path / "d.png"))
    assert bad.returncode == 2 and "robots must be" in bad.stderr and "Traceback" not in bad.stderr


def test_fiducials_lie_outside_the_map_and_any_two_covered_leave_a_homography():
    inst = Instance(Grid(5, 3), starts=[], goals=[])
    layout = fiducial_layout(DisplayConfig(), inst)
    assert [f.id for f in layout] == list(FIDUCIAL_IDS) and len(set(FIDUCIAL_IDS)) == 8
    w, h = 5 * 50.0, 3 * 50.0
    for f in layout:
        c = f.corners()
        inside = (c[:, 0] > 0) & (c[:, 0] < w) & (c[:, 1] > 0) & (c[:, 1] < h)
        assert not inside.any()
    centres = np.array([f.centre_mm for f in layout])
    for covered in itertools.combinations(range(8), 2):
        left = np.delete(centres, covered, axis=0)
        # At least three centres not on one line among the rest (with corners: 4+ points in general position).
        assert np.linalg.matrix_rank(np.c_[left, np.ones(len(left))]) == 3
