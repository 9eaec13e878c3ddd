"""Classification benchmark: failure classes told from virtual-camera tracks against the simulator's.

``python -m bench camera-classes [--per-class N] [--fps F] [--agreement RUNS]``.

1. Agreement on exact trajectories: the twelve thesis plans (version 3, the calibrated robot,
   plan ``p`` seed ``p``, runs 0..RUNS-1), the simulator's class and robot against
   :func:`ozonav.sim.observed.observed_failure` on its recorded poses at 10 Hz.
2. Injected failures seen by the camera: for each class a robot with that failure made likely
   (SC: ``lift_p`` 1; MI: ``miss_p`` 0.3; CC: ``code_window_s`` 0; WoT: ``guide_end_p`` 1;
   EC: ``curve_exit_p`` 0.5; others as calibrated) is run on the thesis plans, seeds 0, 1, ...,
   until ``N`` runs fail with that class (the ground truth), plus ``N`` successes of the ideal robot.
   Each run is seen by the virtual webcam (960x540, tilted 5-20 degrees, ``F`` frames per second,
   the screen rendered at 2 px/mm to save time),
   tracked, and classified from the tracked poses. Printed: class-and-robot agreement, and whether
   any success was classed as a failure. Nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from ozonav.files import write_text

RESULTS = Path(__file__).with_name("results") / "camera_classes.json"
INJECT = {"SC": {"lift_p": 1.0}, "MI": {"miss_p": 0.3}, "CC": {"code_window_s": 0.0}, "WoT": {"guide_end_p": 1.0},
          "EC": {"curve_exit_p": 0.5}}


def _key(f):
    return None if f is None else (f.kind, f.robot)


def main(argv: list[str] | None = None) -> int:
    import cv2

    from ozonav.camera.classify import track
    from ozonav.camera.record import trajectories
    from ozonav.camera.virtual import CameraSpec, simulated_camera
    from ozonav.sim.experiments import experiment_plans
    from ozonav.sim.noise import CALIBRATED
    from ozonav.sim.observed import observed_failure
    from ozonav.sim.run import run_once

    parser = argparse.ArgumentParser(prog="python -m bench camera-classes")
    parser.add_argument("--per-class", type=int, default=4)
    parser.add_argument("--fps", type=float, default=4.0)
    parser.add_argument("--agreement", type=int, default=3, help="runs per thesis plan for part 1")
    args = parser.parse_args(argv)
    cv2.setNumThreads(1)
    plans = experiment_plans()
    same = total = 0
    differ = []
    for p, (name, inst, plan) in enumerate(plans):
        for k in range(args.agreement):
            r = run_once(inst, plan, seed=p, run=k, record=True, version=3)
            pick = np.r_[np.arange(0, len(r.times) - 1, 5), len(r.times) - 1]
            o = observed_failure(inst, plan, r.times[pick], r.poses[pick], version=3)
            total += 1
            if _key(o) == _key(r.failure):
                same += 1
            else:
                differ.append(f"{name} seed {p} run {k}: sim {r.failure} | trajectories {o}")
    print(f"  exact trajectories, 12 thesis plans x {args.agreement} runs: same class and robot in {same}/{total}")
    for line in differ:
        print("    " + line)
    out = {"agreement": {"same": same, "runs": total, "differences": differ}, "camera": []}
    hits = tried = false_failures = successes = 0
    for kind, knob in [*INJECT.items(), ("success", None)]:
        noise = "none" if knob is None else replace(CALIBRATED, **knob)
        got = 0
        for seed in range(40):
            if got >= args.per_class:
                break
            name, inst, plan = plans[seed % len(plans)]
            tilt = 5.0 + 15.0 * (seed * 0.37 % 1)
            cam, r = simulated_camera(inst, plan, seed=seed, noise=noise, spec=CameraSpec(tilt_deg=tilt), px_per_mm=2.0)
            truth = r.failure.kind if r.failure else "success"
            if truth != kind:
                continue
            got += 1
            times, poses = trajectories(track(cam, inst.num_agents, args.fps), inst.num_agents)
            o = observed_failure(inst, plan, times, poses, version=3)
            ok = _key(o) == _key(r.failure)
            tried += 1
            hits += ok
            if kind == "success":
                successes += 1
                false_failures += o is not None
            out["camera"].append({"class": kind, "plan": name, "seed": seed, "tilt_deg": round(tilt, 1),
                                  "truth": str(r.failure), "tracked": str(o), "same": ok})
            print(f"  {kind:7s} {name} seed {seed}: {'same' if ok else 'DIFFERENT'}: sim {r.failure} | camera {o}",
                  flush=True)
    print(f"  camera-tracked: same class and robot in {hits}/{tried} runs ({100 * hits / max(tried, 1):.0f} %, goal >= 95 %); "
          f"successes classed as failures: {false_failures}/{successes} (goal 0)")
    out.update(hits=hits, runs=tried, false_failures=false_failures, successes=successes)
    RESULTS.parent.mkdir(exist_ok=True)
    write_text(RESULTS, json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
