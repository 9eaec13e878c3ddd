"""SAT before/after: each step of the SAT engine side by side, from the thesis's loop to today's.

Issue 13's dense classroom maps, where the SAT engine spends its time in many unsatisfiable
bounds, and one MovingAI instance where building the formulas dominates. Each configuration
runs in turn in the same process: the restarting loop (one formula per bound, thesis
Algorithm 2), the incremental loop (one solver, growing graph) with CaDiCaL, then with Glucose,
then with the pairwise and cut-cell lower bounds and the two-bound climb (:mod:`ozonav.solvers.sat_bounds`; the
default). The table gives each one's CPU seconds (less sensitive to a shared machine's load than
wall time; wall seconds are in the JSON) and SAT calls, and the ratio of the first incremental
configuration to the default. Writes ``bench/results/sat_loops.json``.

    python -m bench sat-loops
    python -m bench sat-loops --time-limit 60
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

from bench.classroom import PROTOTYPE, ROOT, SHARED
from bench.solvers import DATA

RESULTS = Path(__file__).with_name("results") / "sat_loops.json"
#: (label, map file, robust); the MovingAI one is skipped when the shared data is absent.
CASES = [("6x3_4a", PROTOTYPE / "6x3_4a.ozomap", 0),
         ("6x3_6a", PROTOTYPE / "6x3_6a.ozomap", 0),
         ("6x3_6a_complicated", PROTOTYPE / "6x3_6a_complicated.ozomap", 0),
         ("evacuation 1-robust", ROOT / "maps" / "10x5_6a_evacuation.ozomap", 1)]
#: (label, keyword arguments of sat()), in the order they were built; the last is the default.
CONFIGS = [("restarting", dict(incremental=False, solver_name="cadical195")),
           ("incr. CaDiCaL", dict(pair_bounds=False, solver_name="cadical195")),
           ("incr. Glucose", dict(pair_bounds=False, solver_name="glucose4")),
           ("+ bounds", dict())]


def instance_of(file: Path):
    from ozonav.formats import load_instance
    if file.is_file():
        return load_instance(file)
    return load_instance(SHARED / file.name)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench sat-loops", description=__doc__.splitlines()[0])
    parser.add_argument("--time-limit", type=float, default=20.0, metavar="S")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    from ozonav.formats import load_instance
    from ozonav.solvers.sat import sat
    cases = [(label, instance_of(file), robust) for label, file, robust in CASES]
    if (DATA / "random-32-32-10.map").is_file():
        cases.append(("random-32-32-10 k10", load_instance(DATA / "random-32-32-10.map",
                                                          scen=DATA / "random-32-32-10-even-10.scen",
                                                          agents=10), 0))
    header = "".join(f"{label:>16}" for label, _ in CONFIGS)
    print(f"{'instance':<22}{'SoC':>5}{header}{'ratio':>7}   (CPU s / SAT calls)")
    rows = []
    for label, instance, robust in cases:
        row = {"instance": label, "robust": robust}
        for name, options in CONFIGS:
            began, cpu = time.perf_counter(), time.process_time()
            result = sat(instance, objective="soc", robust=robust, time_limit=args.time_limit, **options)
            row[name] = {"status": result.status.value, "soc": result.sum_of_costs,
                         "cpu_s": round(time.process_time() - cpu, 3),
                         "seconds": round(time.perf_counter() - began, 3),
                         "calls": result.stats["sat_calls"],
                         "per_bound_s": [b["seconds"] for b in result.stats["bounds"]]}
        runs = [row[name] for name, _ in CONFIGS]
        socs = {r["soc"] for r in runs if r["status"] == "solved"}
        first, default = row[CONFIGS[1][0]], row[CONFIGS[-1][0]]
        solved = first["status"] == default["status"] == "solved"
        row["ratio"] = round(first["cpu_s"] / max(default["cpu_s"], 1e-3), 2) if solved else None
        row["wrong"] = len(socs) > 1
        rows.append(row)
        cells = "".join(f"{r['cpu_s']:>10.2f} /{r['calls']:>4}" if r["status"] == "solved"
                        else f"{r['status']:>16}" for r in runs)
        print(f"{label:<22}{str(socs.pop() if len(socs) == 1 else '-'):>5}{cells}"
              f"{'' if row['ratio'] is None else row['ratio']:>7}"
              + ("  WRONG: the configurations disagree" if row["wrong"] else ""), flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    from ozonav.files import write_text
    write_text(args.out, json.dumps({"machine": platform.platform(), "time_limit_s": args.time_limit,
                                     "rows": rows}, indent=1) + "\n")
    print(f"  written to {args.out}")
    return 1 if any(r["wrong"] for r in rows) else 0


if __name__ == "__main__":
    raise SystemExit(main())
