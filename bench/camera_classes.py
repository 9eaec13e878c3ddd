"""Classification benchmark: failure classes told from virtual-camera tracks against the simulator's.

``python -m bench camera-classes [--per-class N] [--fps F] [--agreement RUNS] [--cache DIR]``.

1. Agreement on exact trajectories: the twelve thesis plans (version 3, the calibrated robot,
   plan ``p`` seed ``p``, runs 0..RUNS-1), the simulator's class and robot against
   :func:`ozonav.sim.observed.observed_failure` on its recorded poses at 10 Hz.
2. Injected failures seen by the camera: for each class, seeds 0, 1, ... (at most
   ``--max-seeds``) until ``N`` runs, one fault of :mod:`ozonav.sim.inject` forced on one robot of
   the calibrated robots at one moment (SC ``lift``, MI ``miss``, CC ``code``, WoT ``guide_end``,
   EC ``curve_exit``; :func:`injected` says where and which run a seed gives, or none), on a
   thesis plan where it can act; "success" is the calibrated robot without a fault. The class is
   the simulator's (ground truth, with the fault, in ``--cache``'s
   ``truths.json``). Each run is seen by the virtual webcam (960x540, tilted 5-20 degrees, ``F``
   frames per second, the screen rendered at 2 px/mm to save time), tracked, and classified from
   the tracked poses. The tracks are kept in ``--cache`` (seeded, so a kept one is the one the
   run would give again; delete the directory after changing the simulator or the tracker).
   Printed: per class the runs, seeds and the class-and-robot agreement, the confusion (the
   simulator's class against the tracked one), the total with a 95 % Wilson interval, and
   whether any success was classed as a failure. Nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ozonav.files import write_text

RESULTS = Path(__file__).with_name("results") / "camera_classes.json"
#: The fault injected for each class (None: none, the calibrated robot as it is).
INJECT = {"SC": "lift", "MI": "miss", "CC": "code", "WoT": "guide_end", "EC": "curve_exit", "success": None}


def _entries(instance, plan, result) -> list[dict[int, float]]:
    """Per robot of a recorded run: visit index -> when the robot came onto its tile."""
    from types import SimpleNamespace

    from ozonav.display.config import DisplayConfig
    from ozonav.maneuvers import visits
    from ozonav.sim.failures import Route
    c = DisplayConfig()
    routes = [Route(visits(p), c.tile_mm, c.step_time_s, c.tail_s) for p in plan]
    at = SimpleNamespace(x=0.0, y=0.0)
    for t, row in zip(result.times, result.poses):
        for route, (x, y, _) in zip(routes, row):
            at.x, at.y = x, y
            route.update(at, float(t))
    return [{i: t for t, i in route.history} for route in routes]


def _chances(fault: str, instance, plan, dry) -> list[tuple[int, float]]:
    """Where ``fault`` can act in a run without it, ``dry``: (robot, from when), before the run
    failed (if it did). ``code``: the robot coming onto a tile where it turns back after a wait;
    ``guide_end``: its line end on a tile where it waits on a turn; ``curve_exit``: coming onto
    a turn's tile; ``miss``: the intersection it noticed last before a turn followed by another
    turn (a missed blue bar there fails; before a lone curve it mostly does not)."""
    from ozonav.maneuvers import is_turn, is_uturn_wait, is_wait_on_turn, visits
    end = dry.failure.time if dry.failure is not None else float("inf")
    out = []
    for a, (path, came) in enumerate(zip(plan, _entries(instance, plan, dry))):
        vs = visits(path)
        for i, t in sorted(came.items()):
            nxt = [came[j] for j in came if j > i]
            leave = min(nxt) if nxt else float("inf")
            if fault == "code" and is_uturn_wait(vs[i]):
                out.append((a, t))
            elif fault == "guide_end" and is_wait_on_turn(vs[i]):
                ends = [e.t for e in dry.events[a] if e.kind == "line end" and t <= e.t < leave]
                out += [(a, ends[0] - 0.05)] if ends else []
            elif fault == "curve_exit" and is_turn(vs[i]):
                out.append((a, t))
            elif fault == "miss" and is_turn(vs[i]) and i + 1 < len(vs) and is_turn(vs[i + 1]):
                seen = [e.t for e in dry.events[a] if e.kind == "junction" and e.t < t]
                out += [(a, seen[-1] - 0.05)] if seen else []
    return [(a, round(t, 2)) for a, t in out if t < end]


def injected(fault: str | None, seed: int, plans):
    """The injected run of ``seed``: ``(plan name, instance, plan, Fault or None, result, tries)``,
    or None when no chance of the fault on any plan gives its class with this seed.

    The thesis plans are taken in an order drawn by the seed; in each, the chances of ``fault`` (found
    from a run of the calibrated robot without it, same seed) in an order drawn by the seed, and
    the first injected run the simulator classes as the fault's class is the one (``tries``: the
    injected runs it took). ``lift``: the first meeting of two robots driving towards each other,
    found with every robot armed (a run the simulator ends with that collision), then only one of
    the two, drawn by the seed, armed. None: no fault, the first plan in that order the
    calibrated robot runs without a failure."""
    from ozonav.sim.inject import FAULTS, Fault
    from ozonav.sim.run import run_once
    rng = np.random.default_rng([seed, 21])
    tries = 0
    for k in rng.permutation(len(plans)):
        name, inst, plan = plans[k]
        if fault is None:
            r = run_once(inst, plan, seed=seed, version=3, record=True)
            tries += 1
            if r.failure is None:
                return name, inst, plan, None, r, tries
            continue
        if fault == "lift":
            every = tuple(Fault("lift", a) for a in range(inst.num_agents))
            dry = run_once(inst, plan, seed=seed, version=3, faults=every)
            hit = [c for c in dry.contacts if c.lifted]
            ok = dry.failure is not None and dry.failure.kind == "SC" and hit
            chances = [(hit[0].robots[int(rng.integers(2))], 0.0)] if ok else []
        else:
            chances = _chances(fault, inst, plan, run_once(inst, plan, seed=seed, version=3, record=True))
        for i in rng.permutation(len(chances)):
            f = Fault(fault, *chances[i])
            r = run_once(inst, plan, seed=seed, version=3, record=True, faults=(f,))
            tries += 1
            g = r.failure
            pair = next((c.robots for c in r.contacts if c.severe), ()) if g is not None and g.kind == "SC" else ()
            if g is not None and g.kind == FAULTS[fault] and (g.robot == f.robot or f.robot in pair):
                return name, inst, plan, f, r, tries
    return None


def wilson(hits: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The 95 % Wilson score interval of a share ``hits / n``.

    >>> [round(v, 3) for v in wilson(57, 60)]
    [0.863, 0.983]
    """
    if n == 0:
        return (0.0, 1.0)
    p = hits / n
    mid = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * ((p * (1 - p) + z * z / (4 * n)) / n) ** 0.5 / (1 + z * z / n)
    return (mid - half, mid + half)


def _key(f):
    return None if f is None else (f.kind, f.robot)


def main(argv: list[str] | None = None) -> int:
    import cv2

    from ozonav.camera.classify import track
    from ozonav.camera.record import trajectories
    from ozonav.camera.virtual import CameraSpec, simulated_camera
    from ozonav.sim.experiments import experiment_plans
    from ozonav.sim.inject import Fault
    from ozonav.sim.observed import observed_failure
    from ozonav.sim.run import RunOptions, run_once

    parser = argparse.ArgumentParser(prog="python -m bench camera-classes")
    parser.add_argument("--per-class", type=int, default=4, help="runs per class")
    parser.add_argument("--max-seeds", type=int, default=40, help="seeds tried per class at most")
    parser.add_argument("--fps", type=float, default=4.0)
    parser.add_argument("--agreement", type=int, default=3, help="runs per thesis plan for part 1")
    parser.add_argument("--cache", default="/tmp/ozonav-camera-classes", help="directory of the kept tracks")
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
    cache = Path(args.cache)
    cache.mkdir(parents=True, exist_ok=True)
    by_name = {name: (inst, plan) for name, inst, plan in plans}
    truths = json.loads((cache / "truths.json").read_text()) if (cache / "truths.json").exists() else {}
    per_class = {kind: {"runs": 0, "same": 0, "seeds": [], "tries": 0, "seeds_tried": 0} for kind in INJECT}
    confusion: dict[str, dict[str, int]] = {}
    hits = tried = false_failures = successes = 0
    # Round robin over the classes, one seed at a time: every class grows alike, and the results
    # file is rewritten after each run (a run stopped early leaves a balanced sample). A class
    # takes seeds 0, 1, ... and keeps those whose injected run the simulator gives that class
    # (chosen before any camera sees them; the classifier plays no part).
    for seed in range(args.max_seeds):
        for kind, fault in INJECT.items():
            key = f"{kind}-{seed}"
            if per_class[kind]["runs"] >= args.per_class:
                continue
            if key not in truths:
                got = injected(fault, seed, plans)
                if got is None:
                    truths[key] = {"plan": None}
                else:
                    name, inst, plan, f, r, tries = got
                    g = r.failure
                    truths[key] = {"plan": name, "fault": f and [f.kind, f.robot, f.at], "tries": tries,
                                   "truth": g and [g.kind, g.robot, str(g)]}
                write_text(cache / "truths.json", json.dumps(truths) + "\n")
            per_class[kind]["seeds_tried"] += 1
            if truths[key]["plan"] is None:
                continue
            row, t = per_class[kind], truths[key]
            name, truth = t["plan"], t["truth"]
            inst, plan = by_name[name]
            faults = (Fault(*t["fault"]),) if t["fault"] else ()
            tilt = 5.0 + 15.0 * (seed * 0.37 % 1)
            stored = cache / f"{key}-{name}-{args.fps:g}.npz"
            if stored.exists():
                data = np.load(stored)
                times, poses = data["times"], data["poses"]
            else:
                cam, r = simulated_camera(inst, plan, seed=seed, spec=CameraSpec(tilt_deg=tilt), px_per_mm=2.0,
                                          run_options=RunOptions(faults=faults))
                if _key(r.failure) != (None if truth is None else tuple(truth[:2])):
                    raise RuntimeError(f"{key}: the camera's run is not the injected one ({r.failure} | {truth})")
                times, poses = trajectories(track(cam, inst.num_agents, args.fps), inst.num_agents)
                np.savez(stored, times=times, poses=poses)
            o = observed_failure(inst, plan, times, poses, version=3)
            ok = _key(o) == (None if truth is None else tuple(truth[:2]))
            tried += 1
            hits += ok
            row["runs"] += 1
            row["same"] += ok
            row["seeds"].append(seed)
            row["tries"] += t["tries"]
            seen = "success" if o is None else o.kind if ok or o.robot == truth[1] else o.kind + " (other robot)"
            cell = confusion.setdefault(truth[0] if truth else "success", {})
            cell[seen] = cell.get(seen, 0) + 1
            if truth is None:
                successes += 1
                false_failures += o is not None
            out["camera"].append({"class": kind, "plan": name, "seed": seed, "fault": t["fault"], "tries": t["tries"],
                                  "tilt_deg": round(tilt, 1), "truth": truth and truth[2], "tracked": str(o),
                                  "same": ok})
            out.update(hits=hits, runs=tried, per_class=per_class, confusion=confusion, false_failures=false_failures,
                       successes=successes)
            RESULTS.parent.mkdir(exist_ok=True)
            write_text(RESULTS, json.dumps(out, indent=1) + "\n")
            print(f"  {kind:7s} {name} seed {seed} ({t['fault']}): {'same' if ok else 'DIFFERENT'}: "
                  f"sim {truth and truth[2]} | camera {o}", flush=True)
    lo, hi = wilson(hits, tried)
    for kind, row in per_class.items():
        print(f"  {kind:7s}: {row['same']}/{row['runs']} same (seeds {', '.join(map(str, row['seeds']))} of "
              f"{row['seeds_tried']} tried; simulated runs with the fault: {row['tries']})")
    print("  confusion (simulator's class -> tracked):")
    for truth, seen in confusion.items():
        print(f"    {truth:7s} -> " + ", ".join(f"{k} {v}" for k, v in sorted(seen.items(), key=lambda kv: -kv[1])))
    print(f"  camera-tracked: same class and robot in {hits}/{tried} runs ({100 * hits / max(tried, 1):.1f} %, 95 % "
          f"interval {100 * lo:.1f}-{100 * hi:.1f} %; goal >= 95 %); successes classed as failures: "
          f"{false_failures}/{successes} (goal 0)")
    out.update(interval=[lo, hi])
    write_text(RESULTS, json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
