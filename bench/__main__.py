"""``python -m bench [NAME [ARGS...]]``: run every benchmark, or only NAME with its own arguments.

>>> [name for name, _ in BENCHMARKS]
['startup', 'classroom', 'portfolio', 'sat-loops', 'solvers', 'frontier', 'limits', 'display', 'sim', 'version4', 'webcam', 'camera', 'camera-classes', 'notebooks', 'figures', 'tables', 'reliability', 'closedloop', 'scale', 'live-patch']
"""

from __future__ import annotations

import importlib
import sys

#: (name, module): run in this order by ``make bench``; add a benchmark by adding a line here.
BENCHMARKS: list[tuple[str, str]] = [
    ("startup", "bench.startup"),
    ("classroom", "bench.classroom"),
    ("portfolio", "bench.portfolio"),
    ("sat-loops", "bench.sat_loops"),
    ("solvers", "bench.solvers"),
    ("frontier", "bench.cbs_fast"),
    ("limits", "bench.limits"),
    ("display", "bench.display"),
    ("sim", "bench.sim"),
    ("version4", "bench.version4"),
    ("webcam", "bench.webcam"),
    ("camera", "bench.camera"),
    ("camera-classes", "bench.camera_classes"),
    ("notebooks", "bench.notebooks"),
    ("figures", "bench.figures"),
    ("tables", "bench.tables"),
    ("reliability", "bench.reliability"),
    ("closedloop", "bench.closedloop"),
    ("scale", "bench.at_scale"),
    ("live-patch", "bench.live_patch"),
]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    names = dict(BENCHMARKS)
    if argv and argv[0] in ("-h", "--help"):
        print(__doc__.splitlines()[0])
        print("benchmarks: " + ", ".join(names))
        return 0
    if argv:
        if argv[0] not in names:
            print(f"bench: unknown benchmark {argv[0]!r}; known: {', '.join(names)}", file=sys.stderr)
            return 2
        selected, rest = [(argv[0], names[argv[0]])], argv[1:]
    else:
        selected, rest = BENCHMARKS, []
    code = 0
    for name, module in selected:
        print(f"== bench {name}", flush=True)
        try:
            run = importlib.import_module(module).main
        except ImportError as error:  # a benchmark whose module is not there yet is skipped
            print(f"  skipped: {error}")
            continue
        code = max(code, run(rest))
    return code


if __name__ == "__main__":
    raise SystemExit(main())
