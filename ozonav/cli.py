"""The ``ozonav`` command line: check, solve, render, report and simulate.

Exit codes: 0 success, 1 a negative answer (invalid plan, no solution within the limit),
2 unusable input. An :class:`~ozonav.errors.OzonavError` is printed on one line, never a traceback.
Each command's ``_cmd_*`` function only parses arguments and calls the library.
"""

from __future__ import annotations

import argparse
import json
import sys

from .errors import OzonavError, PlanError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse exits 2 too; keep its message on one line
        self.print_usage(sys.stderr)
        self.exit(2, f"ozonav: error: {message}\n")


def _print_json(obj: object) -> None:
    json.dump(obj, sys.stdout, indent=None, separators=(",", ":"))
    sys.stdout.write("\n")


def _load_instance(args: argparse.Namespace):
    from .errors import InstanceError
    from .formats import load_instance
    if (str(args.map).lower().endswith(".map") and getattr(args, "scen", None) is None
            and (args.command == "solve" or getattr(args, "plan", None))):  # else a 0-agent instance
        raise InstanceError("a MovingAI .map holds no agents: give its scenario with --scen", path=args.map)
    return load_instance(args.map, width=getattr(args, "width", None),
                         scen=getattr(args, "scen", None), agents=getattr(args, "agents", None))


def _check_out(args: argparse.Namespace) -> None:
    """Refuse an ``--out`` that would overwrite an input or cannot be written, before any work."""
    from pathlib import Path
    from . import maps
    target = Path(args.out)
    if target.is_dir():
        raise OzonavError("--out names a directory, not a file", path=args.out)
    if not target.parent.is_dir():
        raise OzonavError(f"--out: there is no directory {target.parent}", path=args.out)
    for name in ("map", "scen", "plan", "config"):
        given = getattr(args, name, None)
        if name == "map" and given and not Path(given).exists() and given in maps.names():
            given = maps.path(given)                      # a bundled map is an input file too
        if given and target.exists() and Path(given).exists() and target.samefile(given):
            raise OzonavError(f"--out would overwrite the input {name} file; choose another name", path=args.out)


def _cmd_check(args: argparse.Namespace) -> int:
    from .plan import read_plan
    from .validate import plan_findings
    instance = _load_instance(args)
    plan = read_plan(args.plan)
    if len(plan) != instance.num_agents:  # not a plan for this map: unusable input, not invalid
        raise PlanError(f"the plan has {len(plan)} paths, the instance has {instance.num_agents} agents",
                        path=args.plan)
    findings = plan_findings(instance, plan, robust=args.robust, source=args.plan)
    if args.json:
        _print_json({"valid": not findings, "findings": [f.to_json() for f in findings]})
    else:
        for finding in findings:
            print(finding)
        if not findings:
            agents = f"{len(plan)} agent" + ("" if len(plan) == 1 else "s")
            print(f"valid: {agents}" + (f", {args.robust}-robust" if args.robust else ""))
    return 1 if findings else 0


def _cmd_solve(args: argparse.Namespace) -> int:
    from .solvers.command import run_solve
    if args.out:
        _check_out(args)
    return run_solve(args, _load_instance(args), _print_json)


def _cmd_render(args: argparse.Namespace) -> int:
    from .display.command import run_render
    _check_out(args)
    return run_render(args, _load_instance(args))


def _cmd_report(args: argparse.Namespace) -> int:
    from .display.command import run_report
    return run_report(args, _load_instance(args), _print_json)


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .sim.command import run_simulate
    return run_simulate(args, _load_instance(args), _print_json)


def _map_arguments(p: argparse.ArgumentParser, *, scen: bool = False) -> None:
    p.add_argument("map", help="map file (.ozomap/.mpf, .map, or OzoNav .txt) or a bundled map name")
    p.add_argument("--width", type=int, help="grid width for .ozomap files whose name has no WxH")
    if scen:
        p.add_argument("--scen", help="MovingAI scenario for a .map file")
        p.add_argument("--agents", type=int, help="use the first K agents of the scenario")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="ozonav", description="Multi-agent path finding for Ozobot robots.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("check", help="check a plan against a map (exit 0 valid, 1 invalid)")
    _map_arguments(p, scen=True)
    p.add_argument("plan", help="plan JSON file")
    p.add_argument("--robust", type=int, default=0, metavar="K", help="also check k-robustness")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_cmd_check)

    p = sub.add_parser("solve", help="find an optimal plan")
    _map_arguments(p, scen=True)
    p.add_argument("--solver", default="cbs", help="cbs (fastest optimal), cbs-plain or sat")
    p.add_argument("--objective", choices=("soc", "makespan"), default="soc")
    p.add_argument("--robust", type=int, default=0, metavar="K")
    p.add_argument("--time-limit", type=float, default=60.0, metavar="S")
    p.add_argument("--no-oscillations", action="store_true", help="remove oscillations, prefer fewer moves")
    # Improvements of --solver cbs (ozonav.solvers.cbs_fast), to switch off for experiments.
    p.add_argument("--heuristic", choices=("wdg", "dg", "cg", "none"), default="wdg", help="cbs: high-level heuristic")
    p.add_argument("--no-prioritize", action="store_true", help="cbs: no cardinal-first conflict choice")
    p.add_argument("--no-bypass", action="store_true", help="cbs: no bypass")
    p.add_argument("--no-symmetry", action="store_true", help="cbs: no target/corridor/rectangle reasoning")
    p.add_argument("--out", metavar="PLAN.json", help="write the plan file")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=_cmd_solve)

    p = sub.add_parser("render", help="draw the display at time T to a PNG")
    _map_arguments(p, scen=True)
    p.add_argument("plan", nargs="?", help="plan JSON file (absent: the map alone; with a plan, --time below 0 is the preview with arrows)")
    p.add_argument("--version", type=int, choices=(0, 1, 2, 3), default=3)
    p.add_argument("--time", type=float, default=0.0, metavar="T", help="seconds since Start")
    p.add_argument("--out", required=True, metavar="FILE.png")
    p.add_argument("--config", metavar="CFG", help="site configuration file")
    p.set_defaults(run=_cmd_render)

    p = sub.add_parser("report", help="count the maneuvers of a plan (thesis Table 5.2)")
    _map_arguments(p, scen=True)
    p.add_argument("plan")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=_cmd_report)

    p = sub.add_parser("simulate", help="drive virtual Ozobots on the display")
    _map_arguments(p, scen=True)
    p.add_argument("plan")
    p.add_argument("--version", type=int, choices=(0, 1, 2, 3), default=3)
    p.add_argument("--runs", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--noise", default="default", metavar="LEVEL")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=_cmd_simulate)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except OzonavError as error:
        print(f"ozonav: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ozonav: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
