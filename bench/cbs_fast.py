"""Improved-CBS benchmark: ours against CBSH2-RTC on the 18 MovingAI instances, and the frontier.

Reads ``../shared/benchmarks/movingai`` (skipped with a message when it is absent). For every
instance it runs :func:`ozonav.solvers.cbs_fast.cbs_fast` in this process and, when a CBSH2-RTC
binary is given (``--peer PATH``, default ``$CBSH2RTC`` or ``/work/peer/cbsh2rtc`` if it is
there), the peer as a subprocess right after it, so both see the same load; without a binary the
peer columns are the reference figures of the benchmark README. The table compares CPU seconds
of whole solves: CBSH2-RTC reports ``clock()`` times, its search ("runtime") and, apart, its
set-up ("preprocessing runtime": one heuristic table per agent), and the two are added, as ours
is the CPU time of the in-process solve, distance tables included (``cpu_s``; the wall clock
``Result.runtime_s`` is kept too, and decides the time limit). The ratios to its search alone
are printed as well (the definition of this table before issue 25's third round). On a shared machine the wall clock of our longer runs grows with the other jobs
while the peer's CPU figure does not. Printed per instance: seconds,
high-level nodes expanded, the time ratio ours / peer and the node ratio; then the goals of issue
13 (nodes within 2x, geometric-mean time ratio on the instances where the peer needs >= 1 ms, the
worst ratio). A dense 16x16 map (30 % obstacles, 17 agents, seeded) is added as a 19th row.

* ``--frontier``: the largest k (10, 20, ...) solved within ``--frontier-limit`` (60 s) on the
  four maps, both solvers (the peer's reference frontier without a binary); long, so off by default;
* ``--ablation``: the 18 instances with one improvement switched off at a time.

Results go to ``bench/results/cbs_fast.json``. The benchmark measures; no test asserts a timing.

    python -m bench frontier                          # the 19-row table (a few minutes)
    python -m bench frontier --frontier --maps empty-16-16
    python -m bench frontier --ablation --time-limit 10
"""

from __future__ import annotations

import argparse
import csv
import functools
import json
import os
import platform
import random
import re
import subprocess
import tempfile
import statistics
import time
from pathlib import Path

from bench.solvers import DATA, climb, optima
from ozonav.files import write_text

RESULTS = Path(__file__).with_name("results") / "cbs_fast.json"
FRONTIER_MAPS = ("random-32-32-10", "empty-16-16", "maze-32-32-2", "room-32-32-4")
DEFAULT_PEER = Path("/work/peer/cbsh2rtc")
#: The dense map of issue 13: 16x16, 30 % obstacles, 17 agents (seed below).
DENSE = {"side": 16, "density": 0.3, "agents": 17, "seed": 1}
#: One improvement off at a time (keyword arguments of cbs_fast).
ABLATION = {
    "all on": {},
    "no prioritize": {"prioritize_conflicts": False, "heuristic": None},
    "no bypass": {"bypass": False},
    "h=dg": {"heuristic": "dg"},
    "h=cg": {"heuristic": "cg"},
    "h=none": {"heuristic": None},
    "no symmetry": {"symmetry": False},
    "no rectangle": {"symmetry": ("target", "corridor")},
    "no corridor": {"symmetry": ("target", "rectangle")},
    "no target": {"symmetry": ("corridor", "rectangle")},
}


def _instance(map_name: str, k: int | None):
    from ozonav.formats import load_instance
    return load_instance(DATA / f"{map_name}.map", scen=DATA / f"{map_name}-even-10.scen", agents=k)


def dense_instance(side: int = 16, density: float = 0.3, agents: int = 17, seed: int = 1):
    """A random grid with ``density`` blocked cells; starts and goals in its largest part (seeded)."""
    from ozonav.grid import Grid, Instance
    from ozonav.search import breadth_first
    rng = random.Random(seed)
    cells = [(x, y) for y in range(side) for x in range(side)]
    blocked = set(rng.sample(cells, round(density * len(cells))))
    grid = Grid(side, side, blocked=blocked)
    part = max((sorted(c for layer in breadth_first(f, grid.neighbours) for c in layer) for f in grid.cells), key=len)
    return Instance(grid, rng.sample(part, agents), rng.sample(part, agents),
                    name=f"random-{side}-{side}-{round(density * 100)} s{seed}")


def reference(readme: Path) -> dict[tuple[str, int], tuple[float, int]]:
    """``{(map, k): (seconds, nodes)}`` from the CBSH2-RTC table of the benchmark README.

    >>> f = Path(tempfile.mkdtemp()) / "README.md"
    >>> _ = f.write_text("Reference figures of CBSH2-RTC\\n| empty-8-8 k4 | 0.00005 | 0 | | room-32-32-4 k30 | 1.2 | 1103 |\\n")
    >>> reference(f)
    {('empty-8-8', 4): (5e-05, 0), ('room-32-32-4', 30): (1.2, 1103)}
    """
    text = readme.read_text(encoding="utf-8")
    part = text[text.find("Reference figures of CBSH2-RTC"):]
    found = re.findall(r"\|\s*([\w-]+) k(\d+)\s*\|\s*([0-9.]+)\s*\|\s*(\d+)\s*\|", part)
    return {(m, int(k)): (float(s), int(n)) for m, k, s, n in found}


def run_ours(instance, time_limit: float, **flags) -> dict:
    from ozonav.solvers import prepared
    from ozonav.solvers.cbs_fast import cbs_fast
    from ozonav.validate import is_valid
    prepared.clear()  # every run builds its own set-up, as the peer's process does
    began = time.process_time()
    r = cbs_fast(instance, time_limit=time_limit, **flags)
    cpu = time.process_time() - began
    return {"status": r.status.value, "runtime_s": r.runtime_s, "cpu_s": cpu, "nodes": r.stats.get("nodes_expanded"),
            "sum_of_costs": r.sum_of_costs, "valid": None if r.plan is None else is_valid(instance, r.plan),
            "rectangle_splits": r.stats.get("rectangle_splits")}


def run_peer(peer: Path, instance, time_limit: float, *, map_path: Path | None = None,
             scen_path: Path | None = None) -> dict:
    """One CBSH2-RTC run (a fresh stats file); our own instances are written as .map/.scen first."""
    from ozonav.formats.movingai import format_movingai_map, format_scen
    with tempfile.TemporaryDirectory() as tmp:
        if map_path is None:
            map_path, scen_path = Path(tmp) / "x.map", Path(tmp) / "x.scen"
            map_path.write_text(format_movingai_map(instance.grid), encoding="utf-8")
            scen_path.write_text(format_scen(instance, map_name="x.map"), encoding="utf-8")
        out = Path(tmp) / "stats.csv"
        began = time.perf_counter()
        try:
            # Its -t limit counts CPU seconds, so on a busy machine the wall clock runs past it.
            subprocess.run([str(peer), "-m", str(map_path), "-a", str(scen_path), "-k", str(instance.num_agents),
                            "-t", str(time_limit), "-o", str(out), "-s", "0"],
                           capture_output=True, timeout=3 * time_limit + 30, check=False)
        except subprocess.TimeoutExpired:
            return {"status": "limit", "runtime_s": None, "nodes": None, "sum_of_costs": None,
                    "process_s": time.perf_counter() - began}
        process_s = time.perf_counter() - began
        rows = list(csv.DictReader(out.open(encoding="utf-8"))) if out.is_file() else []
    if not rows:
        return {"status": "error", "runtime_s": None, "nodes": None, "sum_of_costs": None, "process_s": process_s}
    row = rows[-1]
    cost, runtime = int(float(row["solution cost"])), float(row["runtime"])
    # Its "runtime" starts after its set-up (one heuristic table per agent, "preprocessing
    # runtime"); ours includes the distance tables, so the comparison adds the two (cpu_s).
    setup = float(row.get("preprocessing runtime") or 0)
    solved = cost >= 0 and runtime < time_limit
    return {"status": "solved" if solved else "limit", "runtime_s": runtime, "preprocessing_s": setup,
            "cpu_s": runtime + setup, "nodes": int(float(row["#high-level expanded"])),
            "sum_of_costs": cost if solved else None, "process_s": process_s}


def _ratio(a, b) -> float | None:
    if a is None or b is None:
        return None
    return a / max(b, 1e-6)


#: Runs of one instance are repeated only while ours takes less than this (seconds): a long run
#: is less sensitive to a busy machine than a millisecond one, and repeating it costs most.
REPEAT_BELOW_S = 2.0


def seconds(run: dict) -> float | None:
    """The time a table compares: CPU seconds of the whole solve, set-up included (ours ``cpu_s``;
    the peer's search and set-up CPU, or its README runtime)."""
    return run.get("cpu_s", run["runtime_s"])


def best_of(repeat: int, *runs) -> list[dict]:
    """Each of ``runs`` (ours first) ``repeat`` times, interleaved, each run's fastest result.

    Interleaving (ours, peer, ours, peer, ...) gives both the same machine state; the fastest of
    several runs is the least disturbed by the other jobs on a shared machine. Node counts are the
    same in every run (both solvers are deterministic); ``runs_s`` lists every time (:func:`seconds`).
    """
    best: list[dict | None] = [None] * len(runs)
    times: list[list] = [[] for _ in runs]
    for _ in range(max(1, repeat)):
        for j, run in enumerate(runs):
            r = run()
            times[j].append(seconds(r))
            if best[j] is None or (seconds(r) is not None and seconds(best[j]) is not None
                                   and r["status"] == best[j]["status"] and seconds(r) < seconds(best[j])):
                best[j] = r
        if best[0]["status"] != "solved" or (seconds(best[0]) or 0) >= REPEAT_BELOW_S:
            break
    return [b | {"runs_s": t} for b, t in zip(best, times)]


def table(time_limit: float, peer: Path | None, log=print, repeat: int = 3) -> list[dict]:
    """The 18 instances and the dense one: ours, the peer (run or reference), ratios.

    With a peer, each instance runs ``repeat`` times interleaved with it and the fastest run of each
    counts (:func:`best_of`; instances where ours needs ``REPEAT_BELOW_S`` or more run once)."""
    refs = reference(DATA / "README.md")
    rows = []
    cases = [(m, k, soc) for m, k, soc in optima(DATA / "README.md")] + [("dense", DENSE["agents"], None)]
    log(f"{'instance':<22}{'opt':>5} | {'ours cpu':>8}{'nodes':>7} | {'peer cpu':>8}{'nodes':>7} | "
        f"{'time x':>7}{'nodes x':>8}")
    for map_name, k, soc in cases:
        if map_name == "dense":
            inst = dense_instance(DENSE["side"], DENSE["density"], DENSE["agents"], DENSE["seed"])
            name, paths = inst.name + f" k{k}", {}
        else:
            inst = _instance(map_name, k)
            name = f"{map_name} k{k}"
            paths = {"map_path": DATA / f"{map_name}.map", "scen_path": DATA / f"{map_name}-even-10.scen"}
        if peer is not None:
            ours, theirs = best_of(repeat, functools.partial(run_ours, inst, time_limit),
                                   functools.partial(run_peer, peer, inst, time_limit, **paths))
            theirs["source"] = "run"
        else:
            ours = run_ours(inst, time_limit)
            if (map_name, k) in refs:
                s, n = refs[(map_name, k)]
                theirs = {"status": "solved", "runtime_s": s, "nodes": n, "sum_of_costs": soc, "source": "README"}
            else:
                theirs = {"status": "-", "runtime_s": None, "nodes": None, "sum_of_costs": None, "source": "none"}
        if soc is None and theirs["sum_of_costs"] is not None:
            soc = theirs["sum_of_costs"]
        solved = ours["status"] == "solved"
        row = {"instance": name, "optimum": soc, "ours": ours, "peer": theirs,
               "time_ratio": _ratio(seconds(ours), seconds(theirs)) if solved else None,
               # the ratio to the peer's search alone (its set-up left out), as this table printed before
               "search_ratio": _ratio(seconds(ours), theirs["runtime_s"]) if solved else None,
               "node_ratio": _ratio(ours["nodes"], max(theirs["nodes"] or 0, 1)) if solved and theirs["nodes"] is not None
               else None,
               "optimal": None if not solved or soc is None else ours["sum_of_costs"] == soc and ours["valid"]}
        rows.append(row)
        mark = "" if row["optimal"] in (None, True) else " WRONG"
        ours_s = f"{seconds(ours):8.3f}" if solved else f"{'limit':>8}"
        peer_s = "-" if seconds(theirs) is None else f"{seconds(theirs):.4f}"
        tr = "-" if row["time_ratio"] is None else f"{row['time_ratio']:.1f}"
        nr = "-" if row["node_ratio"] is None else f"{row['node_ratio']:.1f}"
        log(f"{name:<22}{str(soc or '-'):>5} | {ours_s}{str(ours['nodes']):>7} | {peer_s:>8}{str(theirs['nodes']):>7} | "
            f"{tr:>7}{nr:>8}{mark}", flush=True)
    return rows


def goals(rows: list[dict]) -> dict:
    """Issue 25's goals, measured: solved, nodes within 2x, time ratios where the peer >= 1 ms.

    The time ratios compare whole solves (set-up included on both sides); ``search_only`` gives
    the same figures against the peer's search alone (its "runtime", without its set-up), the
    definition this table used until issue 25's third round.
    """
    bench18 = [r for r in rows if not r["instance"].startswith("random-16-16")]
    solved = sum(r["ours"]["status"] == "solved" for r in bench18)
    within2 = sum(r["node_ratio"] is not None and r["ours"]["nodes"] <= 2 * max(r["peer"]["nodes"], 1) for r in bench18)

    def ratios_over(peer_time, ratio: str) -> dict:
        slow = [r for r in bench18 if (peer_time(r["peer"]) or 0) >= 0.001]
        ratios = [r[ratio] for r in slow if r[ratio] is not None]
        return {"instances_peer_ge_1ms": len(slow), "unsolved_among_them": len(slow) - len(ratios),
                "geomean_time_ratio_solved": statistics.geometric_mean(ratios) if ratios else None,
                "worst_time_ratio_solved": max(ratios, default=None),
                "over_10x": sum(x > 10 for x in ratios) + len(slow) - len(ratios)}

    out = {"solved": f"{solved}/{len(bench18)}", "nodes_within_2x": f"{within2}/{len(bench18)}"}
    out |= ratios_over(seconds, "time_ratio")
    out["search_only"] = ratios_over(lambda run: run["runtime_s"], "search_ratio")
    return out


def frontier(map_name: str, time_limit: float, peer: Path | None, *, step: int = 10, log=print) -> dict:
    """Agents 10, 20, ... until two failures in a row, for ours and (when run) the peer."""
    available = _instance(map_name, None).num_agents
    out = {}

    def attempt(who: str, k: int) -> dict:
        inst = _instance(map_name, k)
        if who == "ours":
            r = run_ours(inst, time_limit)
        else:
            r = run_peer(peer, inst, time_limit, map_path=DATA / f"{map_name}.map",
                         scen_path=DATA / f"{map_name}-even-10.scen")
        log(f"  {who:<5}{map_name:<17} k={k:<4}{r['status']:<8}{(r['runtime_s'] or 0):>8.2f} s {r['nodes']} nodes",
            flush=True)
        return {"agents": k} | r

    for who in ("ours", "peer") if peer is not None else ("ours",):
        best, rows = climb(range(step, available + 1, step), functools.partial(attempt, who))
        out[who] = {"largest_solved": best, "rows": rows}
    return out


def ablation(time_limit: float, log=print) -> dict[str, dict]:
    """Solved counts and total time on the benchmark set with one improvement off at a time."""
    out = {}
    instances = optima(DATA / "README.md")
    for name, flags in ABLATION.items():
        rows = [run_ours(_instance(m, k), time_limit, **flags) | {"map": m, "agents": k, "optimum": soc}
                for m, k, soc in instances]
        wrong = [r for r in rows if r["sum_of_costs"] not in (None, r["optimum"])]
        solved = sum(r["status"] == "solved" for r in rows)
        total = sum(r["runtime_s"] for r in rows)
        log(f"  {name:<15} solved {solved:>2}/{len(rows)}  total {total:7.1f} s  nodes "
            f"{sum(r['nodes'] or 0 for r in rows)}" + (f"  WRONG on {len(wrong)}" if wrong else ""), flush=True)
        out[name] = {"flags": {k: list(v) if isinstance(v, tuple) else v for k, v in flags.items()},
                     "solved": solved, "total_runtime_s": round(total, 2), "wrong": len(wrong), "rows": rows}
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench frontier", description=__doc__.splitlines()[0])
    parser.add_argument("--time-limit", type=float, default=30.0, metavar="S", help="per instance of the table")
    parser.add_argument("--peer", type=Path, default=None,
                        help="CBSH2-RTC binary (default $CBSH2RTC, or /work/peer/cbsh2rtc when present)")
    parser.add_argument("--no-peer", action="store_true", help="use the README's reference figures")
    parser.add_argument("--frontier", action="store_true", help="also the agent-count frontier (long)")
    parser.add_argument("--frontier-limit", type=float, default=60.0, metavar="S")
    parser.add_argument("--maps", default=",".join(FRONTIER_MAPS), help="comma-separated maps for the frontier")
    parser.add_argument("--ablation", action="store_true", help="also run the 18 instances per switched-off flag")
    parser.add_argument("--no-table", action="store_true")
    parser.add_argument("--repeat", type=int, default=3, metavar="N",
                        help="runs per instance of the table, interleaved with the peer; the fastest counts")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if not (DATA / "README.md").is_file():
        print(f"  skipped: no benchmark data at {DATA}")
        return 0
    peer = args.peer or (Path(os.environ["CBSH2RTC"]) if os.environ.get("CBSH2RTC") else None)
    if peer is None and DEFAULT_PEER.is_file():
        peer = DEFAULT_PEER
    if args.no_peer:
        peer = None
    if peer is not None and not os.access(peer, os.X_OK):
        print(f"bench: --peer {peer} is not an executable file", flush=True)
        return 2
    print(f"  peer: {peer if peer else 'CBSH2-RTC reference figures (benchmark README)'}", flush=True)
    report = {"time_limit_s": args.time_limit, "peer": str(peer) if peer else "README reference",
              "machine": platform.platform(), "python": platform.python_version(),
              "load_average": os.getloadavg(), "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    if not args.no_table:
        rows = table(args.time_limit, peer, repeat=args.repeat)
        report["rows"], report["goals"] = rows, goals(rows)
        g = report["goals"]
        geo, worst = g["geomean_time_ratio_solved"], g["worst_time_ratio_solved"]
        print(f"  solved {g['solved']}; nodes within 2x of CBSH2-RTC on {g['nodes_within_2x']}; on the "
              f"{g['instances_peer_ge_1ms']} instances where it needs >= 1 ms ({g['unsolved_among_them']} unsolved "
              f"by us): geometric-mean time ratio over the solved ones {geo or 0:.1f}x (goal 3x), worst "
              f"{worst or 0:.1f}x (goal 10x), {g['over_10x']} over 10x or unsolved (whole solves, set-up "
              f"included on both sides)", flush=True)
        o = g["search_only"]
        print(f"  against the peer's search alone (its set-up left out): {o['instances_peer_ge_1ms']} instances "
              f">= 1 ms, geometric mean {o['geomean_time_ratio_solved'] or 0:.1f}x, worst "
              f"{o['worst_time_ratio_solved'] or 0:.1f}x", flush=True)
    if args.frontier:
        report["frontier"] = {}
        for map_name in [m for m in args.maps.split(",") if m]:
            found = frontier(map_name, args.frontier_limit, peer, log=print)
            theirs = found.get("peer", {}).get("largest_solved", "reference")
            print(f"  frontier {map_name}: ours {found['ours']['largest_solved']}, CBSH2-RTC {theirs} "
                  f"within {args.frontier_limit:g} s", flush=True)
            report["frontier"][map_name] = found
    if args.ablation:
        report["ablation"] = ablation(args.time_limit, log=print)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_text(args.out, json.dumps(report, indent=1, default=str) + "\n")
    print(f"  written to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
