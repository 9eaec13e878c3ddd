"""The default solver against its own best engine: the portfolio and each engine alone, by CPU.

Issue 25's goal: on a loaded machine the portfolio is never more than 20 % slower than the best
single engine, judged by the work done (CPU seconds: this process's and its race processes'),
not by the wall clock a busy machine stretches. Runs the 18 MovingAI instances of
``bench solvers`` (where improved CBS is the favourite and a race follows whenever the quick
phase does not settle the instance): the portfolio, improved CBS alone and SAT alone, ``--runs``
times interleaved, the least CPU of each. Column ``x best``: the portfolio's CPU over the best
engine's, that floored at 0.1 s (below it start-up and noise decide, as in ``bench classroom``).
Every sum of costs is checked against the known optimum. Writes ``bench/results/portfolio.json``.

    python -m bench portfolio                      # 18 instances, 3 runs each (a few minutes)
    python -m bench portfolio --only room-32-32-4-k30 --runs 5
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

from bench.classroom import FLOOR_S, GOAL_RATIO, _cpu_with_children
from bench.solvers import DATA, optima

RESULTS = Path(__file__).with_name("results") / "portfolio.json"
ENGINES = ("portfolio", "cbs_fast", "sat")


def run(engine: str, instance, limit: float) -> dict:
    """One run from a cleared set-up cache: status, sum of costs, CPU (with children) and wall."""
    from ozonav.solvers import prepared
    from ozonav.solvers.portfolio import EngineOptions, portfolio, run_engine
    prepared.clear()
    cpu, wall = _cpu_with_children(), time.perf_counter()
    result = portfolio(instance, time_limit=limit) if engine == "portfolio" else \
        run_engine(engine, instance, EngineOptions(), limit)
    return {"status": result.status.value, "soc": result.sum_of_costs, "cpu_s": round(_cpu_with_children() - cpu, 4),
            "wall_s": round(time.perf_counter() - wall, 4), "phase": result.stats.get("phase"),
            "winner": result.stats.get("winner"), "continued": result.stats.get("continued")}


def _shown(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench portfolio", description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="interleaved runs of each (default 3)")
    parser.add_argument("--time-limit", type=float, default=20.0, metavar="S", help="each run (default 20)")
    parser.add_argument("--only", default="", help="comma-separated MAP-kK names, e.g. empty-8-8-k20")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if not (DATA / "README.md").is_file():
        print(f"  skipped: no MovingAI set at {DATA}")
        return 0
    from ozonav.formats import load_instance
    only = {n for n in args.only.split(",") if n}
    print(f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; least CPU s of {args.runs} runs, "
          f"limit {args.time_limit:g} s")
    print(f"{'instance':<22}{'portfolio':>10}{'phase':>7}{'cbs_fast':>10}{'sat':>9}{'x best':>8}")
    rows, wrong = [], []
    for name, k, optimum in optima(DATA / "README.md"):
        if only and f"{name}-k{k}" not in only:
            continue
        instance = load_instance(DATA / f"{name}.map", scen=DATA / f"{name}-even-10.scen", agents=k)
        runs = {e: [] for e in ENGINES}
        for _ in range(args.runs):
            for engine in ENGINES:
                runs[engine].append(run(engine, instance, args.time_limit))
        row = {"instance": f"{name} k{k}", "optimum": optimum, "runs": runs}
        for engine in ENGINES:
            solved = [r for r in runs[engine] if r["status"] == "solved"]
            wrong += [f"{name} k{k} {engine}" for r in solved if r["soc"] != optimum]
            row[engine] = min((r["cpu_s"] for r in solved), default=None)
        best = min((row[e] for e in ENGINES[1:] if row[e] is not None), default=None)
        row["x_best"] = None if best is None or row["portfolio"] is None else \
            round(row["portfolio"] / max(best, FLOOR_S), 2)
        phases = sorted({r["phase"] for r in runs["portfolio"]})
        rows.append(row)
        print(f"{row['instance']:<22}{_shown(row['portfolio']):>10}{'/'.join(phases):>7}{_shown(row['cbs_fast']):>10}"
              f"{_shown(row['sat']):>9}{_shown(row['x_best']):>8}", flush=True)
    ratios = [(r["x_best"], r["instance"]) for r in rows if r["x_best"] is not None]
    if ratios:
        worst = max(ratios)
        over = [n for x, n in ratios if x > GOAL_RATIO]
        print(f"  portfolio / best engine alone, CPU (floor {FLOOR_S:g} s): worst {worst[0]:.2f} ({worst[1]}), "
              f"{len(over)} over {GOAL_RATIO:g}" + (f": {', '.join(over)}" if over else ""))
    for w in wrong:
        print(f"  WRONG sum of costs: {w}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    from ozonav.files import write_text
    write_text(args.out, json.dumps({"machine": platform.platform(), "load": os.getloadavg(), "runs": args.runs,
                                     "time_limit_s": args.time_limit, "rows": rows}, indent=1) + "\n")
    print(f"  written to {args.out}")
    return 1 if wrong else 0


if __name__ == "__main__":
    raise SystemExit(main())
