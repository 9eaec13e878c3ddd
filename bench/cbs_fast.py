"""Improved-CBS benchmark: the solvers side by side, the agent-count frontier, and an ablation.

Reads ``../shared/benchmarks/movingai`` (skipped with a message when it is absent).

* ``side-by-side``: the rows ``bench solvers`` wrote to ``bench/results/solvers.json`` as one
  line per instance with a column group per solver (``make bench`` runs that first);
* ``frontier``: improved CBS on the first 10, 20, 30, ... agents of random-32-32-10 and
  empty-16-16 until two agent counts in a row fail within the limit; the frontier is the largest
  count solved;
* ``--ablation``: the 18 instances with one improvement switched off at a time.

Results go to ``bench/results/cbs_fast.json``. The benchmark measures; no test asserts a timing.

    python -m bench frontier                      # side-by-side table, then the frontier sweep
    python -m bench frontier --maps empty-16-16 --time-limit 10
    python -m bench frontier --ablation --time-limit 10
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

from bench.solvers import DATA, RESULTS as SOLVER_RESULTS, optima
from ozonav.files import write_text

RESULTS = Path(__file__).with_name("results") / "cbs_fast.json"
FRONTIER_MAPS = ("random-32-32-10", "empty-16-16")
#: One improvement off at a time (keyword arguments of cbs_fast).
ABLATION = {
    "all on": {},
    "no prioritize": {"prioritize_conflicts": False, "heuristic": None},
    "no bypass": {"bypass": False},
    "h=dg": {"heuristic": "dg"},
    "h=cg": {"heuristic": "cg"},
    "h=none": {"heuristic": None},
    "no symmetry": {"symmetry": False},
    "no corridor": {"symmetry": ("target",)},
    "no target": {"symmetry": ("corridor",)},
}


def _instance(map_name: str, k: int):
    from ozonav.formats import load_instance
    return load_instance(DATA / f"{map_name}.map", scen=DATA / f"{map_name}-even-10.scen", agents=k)


def _solve(map_name: str, k: int, time_limit: float, **flags) -> dict:
    from ozonav.solvers.cbs_fast import cbs_fast
    from ozonav.validate import is_valid
    instance = _instance(map_name, k)
    r = cbs_fast(instance, time_limit=time_limit, **flags)
    return {"map": map_name, "agents": k, "status": r.status.value, "runtime_s": round(r.runtime_s, 4),
            "nodes": r.stats.get("nodes_expanded"), "sum_of_costs": r.sum_of_costs,
            "valid": None if r.plan is None else is_valid(instance, r.plan)}


def side_by_side(path: Path = SOLVER_RESULTS) -> str | None:
    """One line per instance, a (status, seconds, nodes, SoC) group per solver, from solvers.json."""
    if not path.is_file():
        return None
    rows = json.loads(path.read_text(encoding="utf-8"))["rows"]
    solvers = list(dict.fromkeys(r["solver"] for r in rows))
    by = {(r["instance"], r["solver"]): r for r in rows}
    instances = list(dict.fromkeys(r["instance"] for r in rows))
    optimum = {r["instance"]: r["optimum"] for r in rows}
    head = f"{'instance':<21}{'opt':>5}" + "".join(f" | {s:<10}{'s':>7}{'nodes':>8}{'SoC':>5}" for s in solvers)
    lines = [head, "-" * len(head)]
    for inst in instances:
        line = f"{inst:<21}{optimum[inst]:>5}"
        for s in solvers:
            r = by.get((inst, s))
            if r is None:
                line += f" | {'-':<10}{'':>7}{'':>8}{'':>5}"
                continue
            soc = "-" if r["sum_of_costs"] is None else str(r["sum_of_costs"])
            mark = "" if r["matches"] in (None, True) else "!"
            nodes = "-" if r["nodes"] is None else str(r["nodes"])
            line += f" | {r['status']:<10}{r['runtime_s']:>7.2f}{nodes:>8}{soc + mark:>5}"
        lines.append(line)
    solved = {s: sum(by[(i, s)]["status"] == "solved" for i in instances if (i, s) in by) for s in solvers}
    lines.append("solved: " + ", ".join(f"{s} {n}/{len(instances)}" for s, n in solved.items()))
    return "\n".join(lines)


def frontier(map_name: str, time_limit: float, *, step: int = 10, log=print) -> tuple[int, list[dict]]:
    """Agents 10, 20, ... until two failures in a row: (largest count solved, rows)."""
    available = _instance(map_name, None).num_agents
    best, fails, rows = 0, 0, []
    for k in range(step, available + 1, step):
        row = _solve(map_name, k, time_limit)
        rows.append(row)
        log(f"  {map_name:<17} k={k:<4}{row['status']:<11}{row['runtime_s']:>8.2f} s {str(row['nodes']):>7} nodes"
            f"  SoC {row['sum_of_costs']}")
        if row["status"] == "solved" and row["valid"]:
            best, fails = k, 0
        else:
            fails += 1
            if fails == 2:
                break
    return best, rows


def ablation(time_limit: float, log=print) -> dict[str, dict]:
    """Solved counts and total nodes on the benchmark set with one improvement off at a time."""
    out = {}
    instances = optima(DATA / "README.md")
    for name, flags in ABLATION.items():
        rows = [_solve(m, k, time_limit, **flags) | {"optimum": soc} for m, k, soc in instances]
        wrong = [r for r in rows if r["sum_of_costs"] not in (None, r["optimum"])]
        solved = sum(r["status"] == "solved" for r in rows)
        total = sum(r["runtime_s"] for r in rows)
        log(f"  {name:<15} solved {solved:>2}/{len(rows)}  total {total:7.1f} s"
            + (f"  WRONG on {len(wrong)}" if wrong else ""))
        out[name] = {"flags": {k: list(v) if isinstance(v, tuple) else v for k, v in flags.items()},
                     "solved": solved, "total_runtime_s": round(total, 2), "wrong": len(wrong), "rows": rows}
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench frontier", description=__doc__.splitlines()[0])
    parser.add_argument("--time-limit", type=float, default=30.0, metavar="S")
    parser.add_argument("--maps", default=",".join(FRONTIER_MAPS), help="comma-separated maps for the sweep")
    parser.add_argument("--ablation", action="store_true", help="also run the 18 instances per switched-off flag")
    parser.add_argument("--no-frontier", action="store_true")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if not (DATA / "README.md").is_file():
        print(f"  skipped: no benchmark data at {DATA}")
        return 0
    table = side_by_side()
    if table:
        print(table)
    report = {"time_limit_s": args.time_limit, "machine": platform.platform(),
              "python": platform.python_version(), "load_average": os.getloadavg(),
              "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    if not args.no_frontier:
        report["frontier"] = {}
        for map_name in [m for m in args.maps.split(",") if m]:
            best, rows = frontier(map_name, args.time_limit, log=lambda s: print(s, flush=True))
            print(f"  frontier {map_name}: {best} agents within {args.time_limit:g} s", flush=True)
            report["frontier"][map_name] = {"largest_solved": best, "rows": rows}
    if args.ablation:
        report["ablation"] = ablation(args.time_limit, log=lambda s: print(s, flush=True))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_text(args.out, json.dumps(report, indent=1) + "\n")
    print(f"  written to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
