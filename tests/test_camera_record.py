"""Recordings of camera runs (ozonav.camera.record): crash-safe pose files and run-record rows."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

pytest.importorskip("cv2")

from ozonav import maps  # noqa: E402
from ozonav.camera.detect import Pose  # noqa: E402
from ozonav.camera.record import Recorder, paths, read_poses, read_recording, run_record  # noqa: E402
from ozonav.errors import CameraError  # noqa: E402
from ozonav.records import read_records, write_records  # noqa: E402
from ozonav.sim.failures import Failure  # noqa: E402

WRITER = textwrap.dedent("""
    import sys, time
    from ozonav import maps
    from ozonav.camera.detect import Pose
    from ozonav.camera.record import Recorder
    inst, plan = maps.experiment("swap")
    rec = Recorder(sys.argv[1], inst, plan, version=3, map_name="swap", plan_name="swap", start_unix_s=1.5e9)
    k = 0
    while True:
        rec.add([Pose(r, k / 10, 10.0 * r, 20.0, 90.0, 0.9) for r in range(1, 7)])
        k += 1
        if k == 5:
            print("ready", flush=True)
        time.sleep(0.01)
""")


def test_a_killed_recorder_leaves_a_readable_recording(tmp_path):
    name = tmp_path / "run-1"
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(name)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
    finally:
        proc.kill()                     # as a kernel restart does: no close, no clean-up
        proc.wait(timeout=30)
    rec = read_recording(name)
    assert rec.map == "swap" and rec.version == 3 and rec.start_unix_s == 1.5e9
    inst, plan = maps.experiment("swap")
    assert rec.instance == inst and rec.plan == plan
    n = len(rec.poses)
    assert n >= 30 and rec.poses[0] == Pose(1, 0.0, 10.0, 20.0, 90.0, 0.9)
    # A line cut off in the middle of writing is not read; the complete ones are.
    with open(paths(name)[1], "a", encoding="utf-8") as f:
        f.write("9.9,3,12.")
    assert len(read_poses(paths(name)[1])) == n


def test_bad_pose_lines_name_the_line(tmp_path):
    path = tmp_path / "p.poses.csv"
    path.write_text("t_s,robot,x_mm,y_mm,heading_deg,confidence\n0.1,1,2,3,4,0.5\n0.2,0,2,3,4,0.5\n")
    with pytest.raises(CameraError, match=r"p\.poses\.csv:3: expected 6 numbers"):
        read_poses(path)
    path.write_text("time,robot\n")
    with pytest.raises(CameraError, match="not a pose file"):
        read_poses(path)


def test_run_record_rows_point_at_the_pose_file(tmp_path):
    inst, plan = maps.experiment("swap")
    (tmp_path / "runs").mkdir()
    for k in (1, 2):
        with Recorder(tmp_path / "runs" / f"swap-{k}", inst, plan, version=3, map_name="swap", plan_name="swap") as r:
            r.add([Pose(1, 0.0, 1.0, 2.0, 3.0, 1.0)])
    ok = run_record(read_recording(tmp_path / "runs" / "swap-1"), None, run=1, records_dir=tmp_path)
    fail = run_record(read_recording(tmp_path / "runs" / "swap-2"), Failure("MI", 2, (3, 1), 7.123, "missed"), run=2,
                      records_dir=tmp_path)
    write_records(tmp_path / "records.csv", [ok, fail])
    back = read_records(tmp_path / "records.csv")
    assert [(r.outcome, r.kind, r.robot, r.tile, r.time_s, r.source) for r in back] == [
        ("ok", "", None, None, None, "camera"), ("fail", "MI", 3, (3, 1), 7.12, "camera")]
    assert back[0].trajectory == "runs/swap-1.poses.csv"
    assert len(read_poses(tmp_path / back[1].trajectory)) == 1
