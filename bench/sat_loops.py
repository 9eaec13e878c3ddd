"""SAT before/after: the incremental loop (one solver, growing graph) against the restarting one.

Issue 13's dense classroom maps, where the SAT engine spends its time in many unsatisfiable
bounds, and one MovingAI instance where building the formulas dominates. Both loops run side by
side in the same process; the table gives each one's seconds and SAT calls and the ratio
restarting / incremental (above 1: the incremental loop is faster). Writes
``bench/results/sat_loops.json``.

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
    print(f"{'instance':<22}{'SoC':>5}{'restart s':>11}{'calls':>6}{'incr. s':>9}{'calls':>6}{'ratio':>7}")
    rows = []
    for label, instance, robust in cases:
        row = {"instance": label, "robust": robust}
        for name, incremental in (("restarting", False), ("incremental", True)):
            began = time.perf_counter()
            result = sat(instance, objective="soc", robust=robust, time_limit=args.time_limit,
                         incremental=incremental)
            row[name] = {"status": result.status.value, "soc": result.sum_of_costs,
                         "seconds": round(time.perf_counter() - began, 3),
                         "calls": result.stats["sat_calls"],
                         "per_bound_s": [b["seconds"] for b in result.stats["bounds"]]}
        a, b = row["restarting"], row["incremental"]
        solved = a["status"] == b["status"] == "solved"
        row["ratio"] = round(a["seconds"] / b["seconds"], 2) if solved else None
        wrong = solved and a["soc"] != b["soc"]
        rows.append(row)
        print(f"{label:<22}{str(b['soc'] or a['soc'] or '-'):>5}{a['seconds']:>11.2f}{a['calls']:>6}"
              f"{b['seconds']:>9.2f}{b['calls']:>6}{'' if row['ratio'] is None else row['ratio']:>7}"
              + ("  WRONG: the loops disagree" if wrong else ""), flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    from ozonav.files import write_text
    write_text(args.out, json.dumps({"machine": platform.platform(), "time_limit_s": args.time_limit,
                                     "rows": rows}, indent=1) + "\n")
    print(f"  written to {args.out}")
    return 1 if any(r["ratio"] and r["restarting"]["soc"] != r["incremental"]["soc"] for r in rows) else 0


if __name__ == "__main__":
    raise SystemExit(main())
