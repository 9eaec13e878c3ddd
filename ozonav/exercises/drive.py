"""The "Duckietown test": the student's own planner drives the (virtual) robots, not the library's.

A planner that passes its checker returns valid, optimal plans; whether Ozobots can drive them on
the screen is another question (notebooks 06-07: an optimal plan may turn back without a wait).
:func:`drive_your_plan` runs the student's solver on a map, checks the plan, and runs it once on
the simulated Ozobot (:func:`ozonav.sim.run_once`, no noise by default). On the real robots: save
the plan to ``live.show(instance, plan)`` (notebook 08, ``lessons/robot-setup.md``).
"""

from __future__ import annotations

from collections.abc import Callable

from ..grid import Instance
from ._common import Verdict, _call, _verdict


def drive_your_plan(instance: Instance, solver: Callable[[Instance], object], *, version: int = 4,
                    seed: int = 0, noise: str = "none") -> Verdict:
    """Run ``solver(instance)`` and drive its plan once on the simulated Ozobots (display
    ``version``); right when every robot reaches its goal."""
    from ..sim import run_once
    from ..validate import plan_findings
    ok, got = _call(solver, instance, cause="your solver did not return (notebook 04's exercise 2b first).")
    if not ok:
        return _verdict(False, got, "solver(instance) returns a plan, a list of paths.")
    plan = getattr(got, "plan", got)
    if plan is None:
        return _verdict(False, f"your solver returned no plan for {instance.name or 'this map'}.",
                        "finish your solver first: its checker must say right.")
    findings = plan_findings(instance, plan)
    if findings:
        return _verdict(False, f"your plan is invalid, robots would collide: {findings[0]}.",
                        "your solver's checker catches this: run it first.")
    r = run_once(instance, plan, version=version, noise=noise, seed=seed)
    where = f"on the simulated Ozobots (display version {version}, noise {noise!r}, seed {seed})"
    if r.failure is None:
        return _verdict(True, f"your plan for {instance.name or 'this map'} ran {where}: every robot reached "
                        f"its goal in {r.duration:.1f} s.")
    return _verdict(False, f"your plan is valid, but {where} it failed: {r.failure}.",
                    "a robot cannot turn back without a wait: ozonav.oscillations.wait_before_turning_back "
                    "(notebook 06) makes such a plan drivable at one step more.")


__all__ = ["drive_your_plan"]
