"""Open against closed loop on the twelve thesis plans, simulated (``docs/CLOSEDLOOP.md``).

``python -m bench closedloop [--model virtual|kinematic] [--runs 32] [--seeds 0 1 2] [--plans ...]
[--calm-runs 4] [--perturb all|speed|stalls|late] [--paced] [--out maps/records/sim-closed-loop.csv] [--lookahead]``: for each plan, open loop
and closed loop (the controller's default ``keep``; ``--keep 1`` adds a mode without following; ``--paced``
adds closed loop on per-robot clocks, :class:`ozonav.pacing.Pacer`), the
same seeds and runs (run ``k`` of seed ``s``), under :class:`~ozonav.sim.loop.Perturbation` defaults
and without robot perturbations (``CALM``). ``virtual``: the virtual Ozobots on the re-timed display
(:func:`ozonav.sim.closed.run_virtual`, version 3); ``kinematic``: the fast point model
(:func:`ozonav.sim.loop.run_loop`). Prints successes, failure classes and the makespan beyond the
plan's (seconds, mean and worst over successful runs); ``--out`` stores every run as CSV rows
(:func:`ozonav.sim.closed.loop_table` reads them). ``--lookahead`` prints the display rules'
look-ahead measured over every single hold of every plan (slow: minutes). Nothing asserted.
"""

from __future__ import annotations

import argparse
import time


def main(argv: list[str] | None = None) -> int:
    from ozonav import maps
    from ozonav.display.config import DisplayConfig
    from ozonav.errors import PlanError
    from ozonav.pacing import Pacer
    from ozonav.sim.closed import pacer
    from ozonav.plan import makespan
    from ozonav.sim.calibration import FITTED, HELD_OUT
    from ozonav.sim.closed import LoopRow, loop_table, run_virtual, write_rows
    from ozonav.sim.loop import CALM, Perturbation, run_loop

    parser = argparse.ArgumentParser(prog="python -m bench closedloop")
    parser.add_argument("--model", choices=("virtual", "kinematic"), default="virtual")
    parser.add_argument("--runs", type=int, default=32)
    parser.add_argument("--calm-runs", type=int, default=None, help="runs per seed without perturbations")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--plans", nargs="+", default=list(FITTED + HELD_OUT))
    parser.add_argument("--keep", type=int, nargs="*", default=[], help="extra closed-loop modes with this keep")
    parser.add_argument("--out", default=None, help="store every run here (CSV)")
    parser.add_argument("--lookahead", action="store_true")
    parser.add_argument("--perturb", choices=("all", "speed", "stalls", "late"), default="all",
                        help="only one kind of perturbation (the others off)")
    parser.add_argument("--paced", action="store_true", help="add closed loop on per-robot clocks (ozonav.pacing)")
    parser.add_argument("--modes", nargs="+", default=None, help="run only these modes (open, closed, paced, ...)")
    args = parser.parse_args(argv)
    if args.lookahead:
        from ozonav.display.retime import lookahead_steps, measured_lookahead
        for version in (1, 2, 3, 4):
            worst = {n: measured_lookahead(maps.experiment(n)[1], version=version) for n in args.plans}
            print(f"version {version}: lookahead_steps {lookahead_steps(version):.3f}, measured max "
                  f"{max(worst.values()):.3f} ({', '.join(f'{n} {v:.3f}' for n, v in worst.items())})", flush=True)
        return 0
    step = DisplayConfig().step_time_s
    modes = [("open", dict(closed=False)), ("closed", dict(closed=True))]
    modes += [(f"closed keep={k}", dict(closed=True, keep=k)) for k in args.keep]
    if args.paced:
        modes.append(("paced", dict(closed=True)))
    if args.modes:
        modes = [m for m in modes if m[0] in args.modes]
    rows: list[LoopRow] = []
    calm_runs = args.runs if args.calm_runs is None else args.calm_runs
    from dataclasses import replace
    only = {"all": {}, "speed": dict(stall_per_s=0.0, late_p=0.0), "stalls": dict(speed_spread=0.0, late_p=0.0),
            "late": dict(speed_spread=0.0, stall_per_s=0.0)}[args.perturb]
    perturbed = "perturbed" if args.perturb == "all" else args.perturb
    for title, perturbation, runs in ((perturbed, replace(Perturbation(), **only), args.runs), ("calm", CALM, calm_runs)):
        if not runs:
            continue
        print(f"-- {args.model}, {title}: {perturbation}; seeds {args.seeds} x {runs} runs per plan and mode", flush=True)
        for name in args.plans:
            instance, plan = maps.experiment(name)
            planned = makespan(plan) * step
            for mode, options in modes:
                started = time.perf_counter()
                try:
                    for s in args.seeds:
                        for k in range(runs):
                            if mode == "paced":
                                options = dict(closed=True, pace=pacer(plan) if args.model == "virtual" else Pacer(plan, curved=False))
                            if args.model == "virtual":
                                r = run_virtual(instance, plan, perturbation=perturbation, seed=s, run=k, **options)
                            else:
                                r = run_loop(plan, perturbation=perturbation, seed=[s, k], **options)
                            rows.append(LoopRow(args.model, name, mode, title, s, k, r.outcome, round(r.makespan_s, 2),
                                                round(planned, 2), r.holds))
                except PlanError as error:
                    print(f"{name:20} {mode:14} cannot run: {str(error)[:70]}...")
                    continue
                mine = [r for r in rows if (r.plan, r.mode, r.perturbed) == (name, mode, title)]
                print(loop_table(mine, header=False) + f"   ({time.perf_counter() - started:.0f} s)", flush=True)
            if args.out:
                write_rows(rows, args.out)
    return 0
