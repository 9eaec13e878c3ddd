"""Time limits on big maps: how far past ``--time-limit`` each engine answers (issue 25).

The goal: every engine (``lacam`` as ``ozonav solve`` runs it: its first plan) answers within
``T + 10 % + 0.5 s`` on maps up to 1000 x 1000 (the documented bound), and one agent on 512 x 512 is solved in under 0.5 s by default. Open maps,
seeded random starts and goals; each engine in this process, one after the other, set-up cache
cleared before each run (a fresh command; the modules are imported once before the first). Prints wall seconds, the overshoot past ``T`` and
whether the goal holds; writes ``bench/results/limits.json``.

    python -m bench limits
    python -m bench limits --sides 512 --limits 2
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import random
import time
from pathlib import Path

RESULTS = Path(__file__).with_name("results") / "limits.json"
ENGINES = ("cbs_fast", "cbs", "sat", "eecbs", "lacam", "portfolio")
ONE_AGENT_GOAL_S = 0.5


def open_instance(side: int, agents: int, seed: int = 0):
    """``agents`` random starts and goals on an open ``side`` x ``side`` map (seeded)."""
    from ozonav.grid import Grid, Instance
    rng = random.Random(seed)
    cells = rng.sample(range(side * side), 2 * agents)
    as_cell = [(c % side, c // side) for c in cells]
    return Instance(Grid(side, side), as_cell[:agents], as_cell[agents:], name=f"open-{side} k{agents}")


def run(engine: str, instance, limit: float | None) -> dict:
    from ozonav.solvers import prepared, solve
    prepared.clear()
    began, cpu = time.perf_counter(), time.process_time()
    result = solve(instance, solver=engine, time_limit=limit)
    wall = time.perf_counter() - began
    row = {"instance": instance.name, "engine": engine, "limit_s": limit, "status": result.status.value,
           "winner": result.stats.get("winner"), "seconds": round(wall, 3),
           "cpu_s": round(time.process_time() - cpu, 3)}
    if limit is not None:
        row["over_s"] = round(wall - limit, 3)
        row["within"] = wall <= limit * 1.1 + 0.5
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench limits", description=__doc__.splitlines()[0])
    parser.add_argument("--sides", default="512,1000")
    parser.add_argument("--agents", default="2,50", help="agent counts run at the limit")
    parser.add_argument("--limits", default="1,5", help="time limits (seconds)")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    sides = [int(s) for s in args.sides.split(",")]
    print(f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for engine in ENGINES:  # imports first: their cost is `bench startup`'s, not the solve's
        run(engine, open_instance(8, 2), None)
    rows = []
    for side in sides:  # one agent, default limit (none): the set-up must be proportionate
        row = run("portfolio", open_instance(side, 1), None)
        rows.append(row)
        print(f"  {row['instance']:<14} {'portfolio':<10} no limit  {row['status']:<8} {row['seconds']:>7.3f} s"
              f" (CPU {row['cpu_s']:.3f} s)"
              + (f"  (goal < {ONE_AGENT_GOAL_S} s)" if side == 512 else ""), flush=True)
    for side in sides:
        for k in (int(a) for a in args.agents.split(",")):
            for limit in (float(t) for t in args.limits.split(",")):
                for engine in ENGINES:
                    row = run(engine, open_instance(side, k), limit)
                    rows.append(row)
                    flag = "" if row["within"] else "  OVER T + 10 % + 0.5 s"
                    print(f"  {row['instance']:<14} {engine:<10} T={limit:<5g} {row['status']:<8} "
                          f"{row['seconds']:>7.3f} s  over {row['over_s']:>6.3f}{flag}", flush=True)
    timed = [r for r in rows if "within" in r]
    one = [r for r in rows if r["limit_s"] is None and r["instance"].startswith("open-512 ")]
    print(f"  within T + 10 % + 0.5 s: {sum(r['within'] for r in timed)}/{len(timed)}; worst overshoot "
          f"{max((r['over_s'] for r in timed), default=0):.3f} s; one agent on 512x512: "
          + ", ".join(f"{r['seconds']:.3f} s" for r in one))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    from ozonav.files import write_text
    write_text(args.out, json.dumps({"machine": platform.platform(), "load": os.getloadavg(), "rows": rows},
                                    indent=1) + "\n")
    print(f"  written to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
