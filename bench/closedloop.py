"""Open against closed loop on the twelve thesis plans, simulated on a kinematic model (``ozonav.sim.loop``).

``python -m bench closedloop [--runs 32] [--seeds 0 1 2]``: for each plan and each of open loop,
closed loop (the controller's default ``keep``, the plan's own gap) and closed loop with ``keep=1``
(no following), the same seeds and runs (run ``k`` of seed ``s`` draws from ``[s, k]``); prints the
successes, collisions, lost lines and stuck runs, and the makespan beyond the plan's (seconds, mean
and worst over successful runs), first under :class:`~ozonav.sim.loop.Perturbation` defaults, then
without robot perturbations (``CALM``: only the camera's pose noise). Plans whose action dependency
graph has a cycle (robots rotating in one step) cannot run closed loop and say so. Nothing asserted.
"""

from __future__ import annotations

import argparse


def main(argv: list[str] | None = None) -> int:
    from ozonav import maps
    from ozonav.display.config import DisplayConfig
    from ozonav.errors import PlanError
    from ozonav.plan import makespan
    from ozonav.sim.calibration import FITTED, HELD_OUT
    from ozonav.sim.loop import CALM, Perturbation, run_loop

    parser = argparse.ArgumentParser(prog="python -m bench closedloop")
    parser.add_argument("--runs", type=int, default=32)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    args = parser.parse_args(argv)
    step = DisplayConfig().step_time_s
    modes = [("open", dict(closed=False)), ("closed", dict(closed=True)), ("closed keep=1", dict(closed=True, keep=1))]
    for title, perturbation in (("perturbed", Perturbation()), ("calm (pose noise only)", CALM)):
        print(f"-- {title}: {perturbation}; {len(args.seeds)} seeds x {args.runs} runs per plan and mode")
        print(f"{'plan':20} {'mode':14} {'ok':>9} {'coll':>5} {'lost':>5} {'stuck':>5} {'extra s mean':>12} {'worst':>6}")
        for name in FITTED + HELD_OUT:
            _instance, plan = maps.experiment(name)
            planned = makespan(plan) * step
            for mode, options in modes:
                try:
                    runs = [run_loop(plan, perturbation=perturbation, seed=[s, k], **options)
                            for s in args.seeds for k in range(args.runs)]
                except PlanError as error:
                    print(f"{name:20} {mode:14} cannot run: {str(error)[:60]}...")
                    continue
                count = {o: sum(r.outcome == o for r in runs) for o in ("ok", "collision", "lost line", "stuck")}
                extra = [r.makespan_s - planned for r in runs if r.outcome == "ok"]
                mean = f"{sum(extra) / len(extra):12.1f}" if extra else f"{'-':>12}"
                worst = f"{max(extra):6.1f}" if extra else f"{'-':>6}"
                print(f"{name:20} {mode:14} {count['ok']:4}/{len(runs):<4} {count['collision']:5} "
                      f"{count['lost line']:5} {count['stuck']:5} {mean} {worst}", flush=True)
    return 0
