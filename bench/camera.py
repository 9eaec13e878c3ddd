"""Camera benchmark: the tracker on virtual-camera frames of simulated six-robot runs.

``python -m bench camera [--runs N] [--fps F] [--seed S]``. Each run is a thesis six-robot plan
(roundabout, evacuation, swap in turn) simulated on display version 3 (seed ``S + run``), seen by
a virtual webcam at 960x540 with the default cheap-webcam flaws (:class:`CameraSpec`), tilted
5 to 20 degrees (the last run of every three at 20) towards a random side. Frames are taken at
``F`` per second over the whole run, dropped frames left out. Against the simulator's poses (the
ground truth at each frame's mid-exposure) it prints:

- detection: robot-frames with a pose / robot-frames delivered; position and heading errors;
- speed: frames (= poses per robot) per second of ``Tracker.update`` alone, of JPEG decoding and
  tracking (the browser path sends JPEG), and of the baseline ``cv2.aruco`` ``detectMarkers`` on
  the same gray frames; the ratio tracker / baseline;
- latency: frame time to pose available, replaying the delivery times (camera latency, jitter)
  of a 30 fps stream through one tracker that takes the newest arrived frame whenever it is free,
  at the measured cost of JPEG decoding and tracking (the browser's own encoding and sending are
  not in it).

Figures go to stdout and ``bench/results/camera.json``; nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from ozonav.files import write_text

RESULTS = Path(__file__).with_name("results") / "camera.json"
PLANS = ("roundabout", "evacuation", "swap")


def _p(values, q) -> float:
    return float(np.percentile(values, q)) if len(values) else math.nan


def main(argv: list[str] | None = None) -> int:
    import cv2

    from ozonav import maps
    from ozonav.camera.detect import Tracker
    from ozonav.camera.virtual import CameraSpec, simulated_camera

    parser = argparse.ArgumentParser(prog="python -m bench camera")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--fps", type=float, default=4.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    cv2.setNumThreads(1)
    robot_frames = found = 0
    pos_err, head_err, track_s, decode_track_s, base_s = [], [], [], [], []
    per_run = []
    for run in range(args.runs):
        name = PLANS[run % len(PLANS)]
        tilt = 20.0 if run % 3 == 2 else 5.0 + 15.0 * ((args.seed + run) * 0.37 % 1)
        inst, plan = maps.experiment(name)
        seed = args.seed + run
        cam, result = simulated_camera(inst, plan, seed=seed, spec=CameraSpec(tilt_deg=tilt))
        tracker = Tracker(cam.layout, robots=inst.num_agents)
        frames = list(cam.stream(args.fps))
        detector = cv2.aruco.ArucoDetector(tracker.detector.getDictionary(), tracker.detector.getDetectorParameters())
        run_found = run_total = 0
        run_err = []
        for f in frames:
            gray = cv2.cvtColor(f.image, cv2.COLOR_BGR2GRAY)
            a = time.perf_counter()
            detector.detectMarkers(gray)
            b = time.perf_counter()
            obs = tracker.update(f.image, f.t_s)
            c = time.perf_counter()
            data = cv2.imencode(".jpg", f.image, [cv2.IMWRITE_JPEG_QUALITY, 80])[1]
            d = time.perf_counter()
            tracker.update(cv2.imdecode(data, cv2.IMREAD_COLOR), f.t_s)
            e = time.perf_counter()
            base_s.append(b - a)
            track_s.append(c - b)
            decode_track_s.append(e - d)
            truth = cam.truth(f.t_s)
            run_total += inst.num_agents
            for p in obs.poses:
                x, y, h = truth[p.robot - 1]
                run_err.append(math.hypot(p.x_mm - x, p.y_mm - y))
                head_err.append(abs((p.heading_deg - math.degrees(h) + 180) % 360 - 180))
            run_found += len(obs.poses)
        robot_frames += run_total
        found += run_found
        pos_err += run_err
        per_run.append({"plan": name, "seed": seed, "tilt_deg": round(tilt, 1), "outcome": result.outcome,
                        "frames": len(frames), "detected": run_found / max(run_total, 1),
                        "position_p95_mm": round(_p(run_err, 95), 2)})
        print(f"  run {run + 1}: {name} seed {seed} tilt {tilt:.1f} deg, {len(frames)} frames: detected "
              f"{run_found}/{run_total}, position p95 {_p(run_err, 95):.2f} mm", flush=True)
    # Latency: a 30 fps stream's delivery times replayed through one tracker that takes the newest
    # frame that has arrived whenever it is free (older waiting frames are skipped, as a live loop
    # must), each at a cost drawn from the measured JPEG decode + tracking times.
    inst, plan = maps.experiment(PLANS[0])
    cam, _ = simulated_camera(inst, plan, seed=args.seed, spec=CameraSpec(tilt_deg=20.0))
    deliveries = cam.deliveries(30.0, 0.0, 60.0)
    rng = np.random.default_rng(args.seed)
    free, latency, k = 0.0, [], 0
    while k < len(deliveries):
        free = max(free, deliveries[k][1])
        while k + 1 < len(deliveries) and deliveries[k + 1][1] <= free:
            k += 1
        free += float(rng.choice(decode_track_s))
        latency.append(free - deliveries[k][0])
        k += 1
    out = {
        "runs": per_run, "robot_frames": robot_frames, "detection_rate": found / max(robot_frames, 1),
        "position_mm": {"p50": _p(pos_err, 50), "p95": _p(pos_err, 95), "max": max(pos_err, default=math.nan)},
        "heading_deg": {"p50": _p(head_err, 50), "p95": _p(head_err, 95), "max": max(head_err, default=math.nan)},
        "poses_per_s_per_robot": {"tracker": 1 / np.median(track_s), "jpeg_decode_and_tracker": 1 / np.median(decode_track_s),
                                  "baseline_detectMarkers": 1 / np.median(base_s)},
        "tracker_over_baseline_time": float(np.median(track_s) / np.median(base_s)),
        "latency_s": {"camera_p95": _p([d - t for t, d in deliveries], 95),
                      "to_pose_p50": _p(latency, 50), "to_pose_p95": _p(latency, 95),
                      "poses_per_s_per_robot": len(latency) / 60.0},
    }
    print(f"  detection {found}/{robot_frames} robot-frames = {100 * out['detection_rate']:.2f} % (goal >= 99 %)")
    print(f"  position error p50 {out['position_mm']['p50']:.2f} mm, p95 {out['position_mm']['p95']:.2f} mm "
          f"(goal <= 3), max {out['position_mm']['max']:.2f} mm")
    print(f"  heading error p50 {out['heading_deg']['p50']:.2f} deg, p95 {out['heading_deg']['p95']:.2f} deg "
          f"(goal <= 5), max {out['heading_deg']['max']:.2f} deg")
    s = out["poses_per_s_per_robot"]
    print(f"  poses/s per robot (one core, median frame): tracker {s['tracker']:.0f}, JPEG decode + tracker "
          f"{s['jpeg_decode_and_tracker']:.0f} (goal >= 15), baseline detectMarkers {s['baseline_detectMarkers']:.0f}; "
          f"tracker time / baseline {out['tracker_over_baseline_time']:.2f}")
    lat = out["latency_s"]
    print(f"  latency at 30 fps: camera delivery p95 {1000 * lat['camera_p95']:.0f} ms; frame time to pose p50 "
          f"{1000 * lat['to_pose_p50']:.0f} ms, p95 {1000 * lat['to_pose_p95']:.0f} ms (goal <= 150), "
          f"{lat['poses_per_s_per_robot']:.1f} poses/s per robot")
    RESULTS.parent.mkdir(exist_ok=True)
    write_text(RESULTS, json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
