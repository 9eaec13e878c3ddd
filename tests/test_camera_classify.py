"""A run seen by the virtual camera, recorded, read back and classified (ozonav.camera.classify)."""

from __future__ import annotations

import pytest

pytest.importorskip("cv2")

from ozonav import maps  # noqa: E402
from ozonav.camera.classify import classify, track  # noqa: E402
from ozonav.camera.record import Recorder, read_recording, run_record  # noqa: E402
from ozonav.camera.virtual import CameraSpec, simulated_camera  # noqa: E402
from ozonav.sim.inject import Fault  # noqa: E402
from ozonav.sim.run import RunOptions  # noqa: E402


def test_a_severe_collision_seen_by_the_camera_is_recorded_as_sc(tmp_path):
    inst, plan = maps.experiment("ordering")
    # Robot 3's first meeting with a robot driving towards it lifts a wheel (ozonav.sim.inject).
    cam, result = simulated_camera(inst, plan, seed=0, run_options=RunOptions(faults=(Fault("lift", 2),)),
                                   spec=CameraSpec(tilt_deg=12), px_per_mm=2.0)
    assert (result.failure.kind, result.failure.robot) == ("SC", 0)
    with Recorder(tmp_path / "ordering-1", inst, plan, version=3, map_name="ordering", plan_name="ordering",
                  layout=cam.layout) as rec:
        rec.add(track(cam, inst.num_agents, fps=2.0))
    recording = read_recording(tmp_path / "ordering-1")
    failure = classify(recording)
    assert (failure.kind, failure.robot) == ("SC", 0)
    row = run_record(recording, failure, run=1, records_dir=tmp_path)
    assert (row.outcome, row.kind, row.robot, row.trajectory) == ("fail", "SC", 1, "ordering-1.poses.csv")
