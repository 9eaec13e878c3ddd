"""SAT formula sizes: variables, clauses and answers per bound, makespan and sum of costs.

For the SAT notebook: how the formula grows with the bound, how many bounds each objective
needs, and where the time goes (encoding and solving together, per bound). Runs the SAT solver
on the MovingAI sample (``../shared/benchmarks/movingai``, skipped with a message when absent),
prints one line per bound and writes ``bench/results/sat.json``.

    python -m bench.sat                       # the small instances, both objectives
    python -m bench.sat --robust 1 --time-limit 10
"""

from __future__ import annotations

import argparse
import json
import platform
from pathlib import Path

from bench.solvers import DATA, SMALL, optima
from ozonav.files import write_text

RESULTS = Path(__file__).with_name("results") / "sat.json"


def bound_rows(map_name: str, k: int, objective: str, robust: int, time_limit: float) -> list[dict]:
    """One row per bound the SAT loop tried on the first ``k`` agents of a map's scenario."""
    from ozonav.formats import load_instance
    from ozonav.solvers.sat import sat
    instance = load_instance(DATA / f"{map_name}.map", scen=DATA / f"{map_name}-even-10.scen", agents=k)
    result = sat(instance, objective=objective, robust=robust, time_limit=time_limit)
    return [{"instance": f"{map_name} k{k}", "objective": objective, "robust": robust,
             "status": result.status.value, **bound} for bound in result.stats["bounds"]]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.sat", description=__doc__.splitlines()[0])
    parser.add_argument("--robust", type=int, default=0, metavar="K")
    parser.add_argument("--time-limit", type=float, default=30.0, metavar="S")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if not (DATA / "README.md").is_file():
        print(f"  skipped: no benchmark data at {DATA}")
        return 0
    rows = []
    print(f"{'instance':<18}{'objective':<10}{'bound':>6}{'makespan':>9}{'delta':>6}"
          f"{'variables':>10}{'clauses':>10}{'sat':>7}{'s':>8}")
    for map_name, k, _ in optima(DATA / "README.md"):
        if (map_name, k) not in SMALL:
            continue
        for objective in ("makespan", "soc"):
            for row in bound_rows(map_name, k, objective, args.robust, args.time_limit):
                rows.append(row)
                delta = "-" if row["delta"] is None else row["delta"]
                print(f"{row['instance']:<18}{objective:<10}{row['bound']:>6}{row['makespan']:>9}"
                      f"{delta:>6}{row['variables']:>10}{row['clauses']:>10}{str(row['sat']):>7}"
                      f"{row['seconds']:>8.2f}", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_text(args.out, json.dumps({"robust": args.robust, "time_limit_s": args.time_limit,
                                    "machine": platform.platform(), "rows": rows}, indent=1) + "\n")
    print(f"  written to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
