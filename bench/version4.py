"""Version 4 against version 3 on the twelve thesis plans, and the ablation of its switches.

Run with ``python -m bench version4 [--runs 32] [--seed 0] [--jobs 2] [--json FILE]`` (also part of
``make bench``). Every configuration runs the same plans with the same seeds as
:func:`ozonav.sim.experiments.thesis_experiment` (plan ``p``: seed ``seed + p``) on the calibrated
robot. It prints

- version 3 against the recommended version 4 (``Version4()``), per plan with the failure classes;
- the ablation: version 3 with each switch alone, the recommended set, every switch on, and the
  recommended set without each of its switches: successes per plan and in all.

``docs/DISPLAY-RULES.md`` (version 4) quotes these tables. Nothing is asserted: a benchmark
informs, the tests check behaviour.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, fields, replace

from ozonav.display.version4 import Version4

#: The switch values that turn each improvement on (``Version4.off()`` has them all off).
ON = {"blue_at_curve_speed": True, "double_bar_before_turn": True, "slow_before_stop": True, "code_delay_s": 0.4}


def configurations() -> list[tuple[str, int, Version4 | None]]:
    """(label, version, switches) of the ablation, version 3 first, the recommended set second; a
    configuration equal to an earlier one (or to version 3) is left out."""
    off, best = Version4.off(), Version4()
    rows: list[tuple[str, int, Version4 | None]] = [("v3", 3, None), ("v4", 4, best)]
    rows += [(f"v3 + {name}", 4, replace(off, **{name: value})) for name, value in ON.items()]
    rows.append(("all on", 4, Version4(**ON)))
    rows += [(f"v4 - {f.name}", 4, replace(best, **{f.name: getattr(off, f.name)}))
             for f in fields(Version4) if getattr(best, f.name) != getattr(off, f.name)]
    seen, unique = {off}, rows[:1]          # a configuration equal to one before it runs once
    for label, version, v4 in rows[1:]:
        if v4 not in seen:
            seen.add(v4)
            unique.append((label, version, v4))
    return unique


def _run(job):
    from ozonav.sim import simulate
    from ozonav.sim.experiments import experiment_plans
    version, v4, runs, seed = job
    rows = []
    for p, (name, instance, plan) in enumerate(experiment_plans()):
        extra = {"v4": v4} if version == 4 else {}
        rows.append((name, simulate(instance, plan, version=version, runs=runs, seed=seed + p, **extra)))
    return rows


def main(argv: list[str] | None = None) -> int:
    from ozonav.sim.experiments import compare_versions

    parser = argparse.ArgumentParser(prog="python -m bench version4")
    parser.add_argument("--runs", type=int, default=32)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--jobs", type=int, default=1, help="processes (the machine is shared: keep it small)")
    parser.add_argument("--only", choices=("table", "all"), default="all", help="table: only v3 against v4")
    parser.add_argument("--json", default=None, help="also write the results to this file")
    args = parser.parse_args(argv)

    configs = configurations()[:2] if args.only == "table" else configurations()
    start = time.perf_counter()
    jobs = [(version, v4, args.runs, args.seed) for _, version, v4 in configs]
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            tables = list(pool.map(_run, jobs))
    else:
        tables = [_run(job) for job in jobs]
    elapsed = time.perf_counter() - start
    print(f"Version 3 against version 4 ({Version4()}): calibrated robot, {args.runs} runs per plan, "
          f"seed {args.seed} (plan p: seed + p), {elapsed:.0f} s for {len(configs)} configurations")
    print(compare_versions({3: tables[0], 4: tables[1]}))
    names = [name for name, _ in tables[0]]
    width = max(len(label) for label, _, _ in configs)
    short = [n.replace("_robust", "_r")[:12] for n in names]
    print(f"\nAblation: successes of {args.runs} runs per plan")
    print(f"{'':{width}s}  " + " ".join(f"{s:>12s}" for s in short) + "    all")
    for (label, _, _), rows in zip(configs, tables):
        ok = [e.successes for _, e in rows]
        print(f"{label:{width}s}  " + " ".join(f"{n:12d}" for n in ok) + f"  {sum(ok):3d}/{args.runs * len(ok)}")
    if args.json:
        data = [{"label": label, "version": version, "v4": asdict(v4) if v4 else None,
                 "plans": {name: {"successes": e.successes, "runs": e.runs, "classes": e.classes} for name, e in rows}}
                for (label, version, v4), rows in zip(configs, tables)]
        with open(args.json, "w") as f:
            json.dump({"runs": args.runs, "seed": args.seed, "configurations": data}, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
