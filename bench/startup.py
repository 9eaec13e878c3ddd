"""Start-up: ``ozonav --help`` and ``ozonav solve`` of a trivial instance as whole processes, against the bare interpreter.

Issue 13's and 25's goal: ``--help`` and a trivial solve within 0.1 s of ``python -c pass`` started the same way. Both
run as fresh processes, interleaved (bare, ``python -m ozonav solve``, the ``ozonav`` entry
point, bare, ...) so that the load of a shared machine hits them alike; the table gives the
medians, the difference to the bare interpreter and the ratio. Bytecode is compiled once into a
temporary cache (``PYTHONPYCACHEPREFIX``, nothing written into the tree), as an installed
package has it. The ``cold`` rows run as a checkout with ``PYTHONDONTWRITEBYTECODE`` set runs:
the standard library's bytecode is there, OzoNav's is compiled on every start unless the tree
has a ``__pycache__`` (then they equal the first rows). The slowest imports of one solve
(``-X importtime``, self time) follow. Writes ``bench/results/startup.json``.

    python -m bench startup
    python -m bench startup --runs 51 --map maps/narrow_corridor.txt
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).with_name("results") / "startup.json"
TRIVIAL = ROOT / "maps" / "2x3_2a_example.ozomap"
GOAL_S = 0.1


def commands(map_file: Path, cold: bool) -> dict[str, list[str]]:
    """What is timed: the bare interpreter and the two ways to run ``ozonav solve``."""
    flags = ["-B"] if cold else []
    rows = {"bare python": [sys.executable, *flags, "-c", "pass"],
            "python -m ozonav --help": [sys.executable, *flags, "-m", "ozonav", "--help"],
            "python -m ozonav solve": [sys.executable, *flags, "-m", "ozonav", "solve", str(map_file)]}
    script = Path(sys.executable).with_name("ozonav")
    if script.is_file() and not cold:  # the console script runs python without our flags
        rows["ozonav solve (entry point)"] = [str(script), "solve", str(map_file)]
    return rows


def measure(rows: dict[str, list[str]], runs: int, env: dict[str, str]) -> dict[str, dict[str, list[float]]]:
    """Wall and CPU seconds (user + system) of each command, ``runs`` times, interleaved.

    One untimed warm-up run each first (it fills the bytecode cache). CPU time is what a loaded
    machine disturbs least: waiting for a core counts in the wall time only.
    """
    for command in rows.values():
        subprocess.run(command, stdout=subprocess.DEVNULL, env=env, cwd=ROOT, check=True)
    times: dict[str, dict[str, list[float]]] = {name: {"wall": [], "cpu": []} for name in rows}
    for _ in range(runs):
        for name, command in rows.items():
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            began = time.perf_counter()
            subprocess.run(command, stdout=subprocess.DEVNULL, env=env, cwd=ROOT, check=True)
            times[name]["wall"].append(time.perf_counter() - began)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            times[name]["cpu"].append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
    return times


def slowest_imports(map_file: Path, env: dict[str, str], top: int) -> list[tuple[str, float]]:
    """The ``top`` largest self import times (ms) of one solve, bytecode compiled."""
    err = subprocess.run([sys.executable, "-X", "importtime", "-m", "ozonav", "solve", str(map_file)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env,
                         cwd=ROOT, check=True).stderr
    found = [(m[4], int(m[1]) / 1000) for m in re.finditer(r"import time:\s+(\d+) \|\s+(\d+) \| ( *)(\S+)", err)]
    return sorted(found, key=lambda item: -item[1])[:top]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench startup", description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=21, help="timed runs of each command (default 21)")
    parser.add_argument("--map", type=Path, default=TRIVIAL, help="the trivial instance")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    cache = Path(tempfile.mkdtemp(prefix="ozonav-bench-pyc-"))
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONDONTWRITEBYTECODE", "PYTHONPYCACHEPREFIX")}
    compiled = {**env, "PYTHONPYCACHEPREFIX": str(cache / "compiled")}
    cold = {**env, "PYTHONDONTWRITEBYTECODE": "1"}       # the tree's own __pycache__, if it has one
    try:
        table = {"compiled": measure(commands(args.map, cold=False), args.runs, compiled),
                 "cold": measure(commands(args.map, cold=True), args.runs, cold)}
        imports = slowest_imports(args.map, compiled, top=10)
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    print(f"{args.runs} runs each, interleaved, of {args.map.name} (load {os.getloadavg()[0]:.1f}); "
          "wall and CPU seconds, medians")
    print(f"{'bytecode':<10}{'command':<28}{'wall':>7}{'min':>7}{'-bare':>7}{'ratio':>6}"
          f"{'cpu':>7}{'-bare':>7}{'ratio':>6}")
    rows, met = [], True
    for mode, times in table.items():
        bare = {kind: statistics.median(times["bare python"][kind]) for kind in ("wall", "cpu")}
        for name, seconds in times.items():
            row = {"bytecode": mode, "command": name, "min_wall_s": round(min(seconds["wall"]), 4)}
            line = f"{mode:<10}{name:<28}"
            for kind in ("wall", "cpu"):
                median = statistics.median(seconds[kind])
                row |= {f"{kind}_s": round(median, 4), f"{kind}_over_bare_s": round(median - bare[kind], 4),
                        f"{kind}_ratio": round(median / bare[kind], 2)}
                line += f"{median:>7.3f}" + (f"{min(seconds['wall']):>7.3f}" if kind == "wall" else "")
                line += f"{median - bare[kind]:>7.3f}{median / bare[kind]:>6.1f}"
            rows.append(row)
            print(line)
            if mode == "compiled" and name != "bare python":
                met = met and row["wall_over_bare_s"] <= GOAL_S
    print(f"goal: --help and a trivial solve within {GOAL_S} s of the bare interpreter (wall, compiled bytecode): "
          + ("met" if met else "NOT met") + " (under load see the CPU columns)")
    print("slowest imports of one solve (self ms): "
          + ", ".join(f"{name} {ms:.1f}" for name, ms in imports))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    from ozonav.files import write_text
    write_text(args.out, json.dumps({"machine": platform.platform(), "python": platform.python_version(),
                                     "load": os.getloadavg(), "map": args.map.name, "runs": args.runs,
                                     "goal_met": met, "rows": rows,
                                     "slowest_imports_ms": imports}, indent=1) + "\n")
    print(f"  written to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
