"""A run seen by the virtual camera, recorded, read back and classified (ozonav.camera.classify)."""

from __future__ import annotations

from dataclasses import replace

import pytest

pytest.importorskip("cv2")

from ozonav import maps  # noqa: E402
from ozonav.camera.classify import classify, track  # noqa: E402
from ozonav.camera.record import Recorder, read_recording, run_record  # noqa: E402
from ozonav.camera.virtual import CameraSpec, simulated_camera  # noqa: E402
from ozonav.sim.noise import CALIBRATED  # noqa: E402


def test_a_severe_collision_seen_by_the_camera_is_recorded_as_sc(tmp_path):
    inst, plan = maps.experiment("ordering")
    cam, result = simulated_camera(inst, plan, seed=16, noise=replace(CALIBRATED, lift_p=1.0),
                                   spec=CameraSpec(tilt_deg=12), px_per_mm=2.0)
    assert (result.failure.kind, result.failure.robot) == ("SC", 1)
    with Recorder(tmp_path / "ordering-1", inst, plan, version=3, map_name="ordering", plan_name="ordering",
                  layout=cam.layout) as rec:
        rec.add(track(cam, inst.num_agents, fps=2.0))
    recording = read_recording(tmp_path / "ordering-1")
    failure = classify(recording)
    assert (failure.kind, failure.robot) == ("SC", 1)
    row = run_record(recording, failure, run=1, records_dir=tmp_path)
    assert (row.outcome, row.kind, row.robot, row.trajectory) == ("fail", "SC", 2, "ordering-1.poses.csv")
