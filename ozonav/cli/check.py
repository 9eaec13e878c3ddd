"""``ozonav check MAP PLAN [--robust K] [--json]``: exit 0 valid, 1 invalid, 2 unusable input."""

from __future__ import annotations

import argparse

from ._common import load_instance, map_arguments, print_json, whole_number

#: The sub-commands this module adds.
NAMES = ("check",)


def add_parser(sub) -> None:
    p = sub.add_parser("check", help="check a plan against a map (exit 0 valid, 1 invalid)")
    map_arguments(p)
    p.add_argument("plan", help="plan JSON file")
    p.add_argument("--robust", type=whole_number, default=0, metavar="K", help="also check k-robustness")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..plan import read_plan
    from ..validate import plan_findings, plan_fits
    instance = load_instance(args, needs_agents=True)
    plan = plan_fits(instance, read_plan(args.plan), source=args.plan)  # else unusable input, not invalid
    findings = plan_findings(instance, plan, robust=args.robust, source=args.plan)
    if args.json:
        print_json({"valid": not findings, "findings": [f.to_json() for f in findings],
                    "truncated": findings.truncated})
    else:
        for finding in findings:
            print(finding)
        if findings.truncated:
            print(f"... and more: only the first {len(findings):,} findings are listed")
        if not findings:
            agents = f"{len(plan)} agent" + ("" if len(plan) == 1 else "s")
            print(f"valid: {agents}" + (f", {args.robust}-robust" if args.robust else ""))
    return 1 if findings else 0
