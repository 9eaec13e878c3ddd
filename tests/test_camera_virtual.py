"""The virtual camera (ozonav.camera.virtual) feeding the tracker, and its Y4M writer."""

from __future__ import annotations

import math

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

from ozonav import maps  # noqa: E402
from ozonav.camera.detect import Tracker  # noqa: E402
from ozonav.camera.virtual import CameraSpec, VirtualCamera, simulated_camera, write_y4m  # noqa: E402
from ozonav.errors import CameraError  # noqa: E402


@pytest.fixture(scope="module")
def roundabout():
    inst, plan = maps.experiment("roundabout")
    return simulated_camera(inst, plan, seed=3, spec=CameraSpec(tilt_deg=20))


def test_the_tracker_finds_six_robots_on_a_tilted_noisy_frame_within_a_few_mm(roundabout):
    cam, _ = roundabout
    tracker = Tracker(cam.layout, robots=6)
    for t in (2.0, 6.0):
        obs = tracker.update(cam.frame(t), t)
        assert obs.screen_found and obs.messages == ()
        truth = cam.truth(t)
        assert sorted(p.robot for p in obs.poses) == [1, 2, 3, 4, 5, 6]
        for p in obs.poses:
            x, y, heading = truth[p.robot - 1]
            assert math.hypot(p.x_mm - x, p.y_mm - y) < 3.0, (t, p, truth[p.robot - 1])
            assert abs((p.heading_deg - math.degrees(heading) + 180) % 360 - 180) < 5.0, p


def test_without_the_parallax_correction_the_caps_are_off(roundabout):
    # The caps sit 30 mm up: a tracker told they lie on the screen is off by more than 3 mm
    # somewhere (so the correction the first test relies on is needed, not decoration).
    cam, _ = roundabout
    obs = Tracker(cam.layout, robots=6, cap_height_mm=0.0).update(cam.frame(2.0), 2.0)
    truth = cam.truth(2.0)
    assert max(math.hypot(p.x_mm - truth[p.robot - 1][0], p.y_mm - truth[p.robot - 1][1]) for p in obs.poses) > 3.0


def test_same_seed_same_frames_and_a_capless_robot_is_missing(roundabout):
    cam, result = roundabout
    a, b = (VirtualCamera(cam.timeline, cam.layout, result.times, result.poses, seed=1, caps=(1, 2, 0, 4, 5, 6))
            for _ in range(2))
    image = a.frame(1.0)
    assert np.array_equal(image, b.frame(1.0))
    obs = Tracker(a.layout, robots=6).update(image, 1.0)
    assert obs.messages == ("robot 3's cap is missing: is the robot on the screen and its cap face up?",)
    frames = a.deliveries(30, 0.0, 10.0)
    assert 270 <= len(frames) < 301 and all(arrives >= t for t, arrives in frames)
    assert [arrives for _, arrives in frames] == sorted(arrives for _, arrives in frames)


def test_write_y4m(tmp_path):
    frames = [np.full((4, 6, 3), v, np.uint8) for v in (0, 255)]
    assert write_y4m(frames, tmp_path / "v.y4m", fps=30) == 2
    data = (tmp_path / "v.y4m").read_bytes()
    header, rest = data.split(b"\n", 1)
    assert header == b"YUV4MPEG2 W6 H4 F30000:1000 Ip A1:1 C420"
    frame_bytes = 6 * 4 * 3 // 2
    assert rest.count(b"FRAME\n") == 2 and len(rest) == 2 * (6 + frame_bytes)
    assert rest[6:6 + 24] == bytes([16]) * 24 or rest[6] < 20      # black luma
    with pytest.raises(CameraError, match="even width and height"):
        write_y4m([np.zeros((5, 6, 3), np.uint8)], tmp_path / "odd.y4m")
    with pytest.raises(CameraError, match="frame 2 is 8x4"):
        write_y4m([np.zeros((4, 6, 3), np.uint8), np.zeros((4, 8, 3), np.uint8)], tmp_path / "mixed.y4m")
    assert not (tmp_path / "mixed.y4m").exists()
