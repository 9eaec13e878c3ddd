"""The virtual Ozobot calibrated against thesis Table 5.3: fitted on the classic plans, tested on the 1-robust ones.

The robot's imperfections (:class:`~ozonav.sim.noise.Noise`) have physical meanings (missed bars,
curve exits, line ends not recognised, lifted wheels, the flash-code window, the light level of a
run). Their sizes are not known, so they are *fitted*: :func:`fit` changes one parameter at a
time over a small grid (coordinate descent), keeping the value whose table is closest to the
thesis's on the six classic plans, every candidate run on the same seeds (common random numbers,
so two candidates differ by the parameter, not by luck). The six 1-robust plans are never used
in the fit: :func:`compare` on them is a prediction.

The loss of a table is, per plan, the squared difference of the successes plus the squared
differences of the five thesis classes (counts scaled to 32 runs); classes the thesis did not
record (wrong way, orientation, lost line) count as failures of the wrong kind.

What the model gets from physics, not from the fit (:class:`~ozonav.sim.robot.RobotSpec`): with
ideal robots all twelve plans succeed on version 3, as on the real prototype. That took three
corrections of the first model, each measured on ideal robots: Algorithm 4 loops while no line is
under the robot and sets off at the colour under it (not always white); the run-on after a line end
is a distance (6 mm), not a time; the steering centres the line under the array so the sensors keep
up with a blue curve's head. Margins stay small (the wait on a turn works for run-ons of about 5-7
mm, the reaction time 0.08-0.12 s), so the chances below also meet systematic failures: robots
that fall behind on a run of curves after a wait (EC) and a guiding line whose end is missed (WoT).

Fitted at 16 runs per candidate (seed 0, ``python -m ozonav.sim --fit``; then ``--params
miss_p`` again after the last change of the model): ``miss_p`` 0.015, ``oblique_end_p`` 1 (a
robot that caught its head on a curve does not take the line up again: thesis 5.2, a missed bar
before a turn "almost always" fails), ``guide_end_p`` 0, ``lift_p`` 0.02, ``code_window_s``
unlimited; loss 38 at 16 runs, 120 at 32 (the model before this one: 150). At 32 runs (ok,
classes; thesis -> sim) the fitted plans: snake 32 -> 32, rotation 29 (MI 3) -> 27 (MI 4, EC
1), swap 30 (MI 1, WoT 1) -> 31 (SC 1), ordering 30 (SC 1, CC 1) -> 29 (CC 2, EC 1), evacuation
28 (SC 2, WoT 2) -> 23 (MI 2, WoT 3, EC 4), roundabout 23 (MI 9) -> 27 (MI 3, EC 2); held out:
snake_robust 32 -> 28 (MI 4), swap_robust 30 (SC 1, CC 1) -> 31 (MI 1), ordering_robust 24 (CC
4, WoT 3, EC 1) -> 31 (SC 1), evacuation_robust 30 (MI 2) -> 24 (MI 3, EC 5), roundabout_robust
19 (MI 8, WoT 3, EC 2) -> 28 (MI 3, WoT 1). A missed bar is now fatal only where the geometry
makes it so (the blue bar before a run of curves), and MI is the largest class of the rotation
and both roundabouts, as in the thesis. What it cannot reach: as many misses on the roundabouts
as the thesis saw without the snake's U-bends (two curves in a row) losing robots too (the
thesis saw no MI on the snake: at 0.02 the roundabout has MI 5-6, the snake_robust 4-7); the
1-robust ordering's U-turn code failures and unrecognised guide ends (CC 4, WoT 3): the code
robot stands on the code from 0.1-0.6 s after it begins (in 15 of 16 runs; once before it) and
reads it every time (``code_window_s`` 0.3 or 0.6 changed no classic run), a second reading is
impossible (the front array leaves the 6.5 mm circle when it turns round), and ``guide_end_p``
fits 0 because an askew line end is also met at a caught head, so it costs the swap more WoT
than it gives the ordering (0.05: swap 26 with WoT 5, ordering_robust 27 with WoT 5);
evacuation's systematic losses after its wait on a turn (robot 3 sets off at the white speed
into three curves without a bar: WoT, EC).

>>> loss({"snake": (32, {})}, {"snake": thesis_table()["snake"]})
0.0
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace

from ..records import THESIS_CLASSES
from .experiments import ThesisResult, experiment_plans, thesis_table
from .failures import FAILURE_CLASSES
from .noise import Noise
from .run import Experiment, simulate

#: The plans the parameters are fitted on, and the held-out plans they predict.
FITTED: tuple[str, ...] = ("snake", "rotation", "swap", "ordering", "evacuation", "roundabout")
HELD_OUT: tuple[str, ...] = tuple(name + "_robust" for name in FITTED)

#: The grid each parameter is searched over (physical ranges, a handful of values each).
SEARCH: dict[str, tuple[float, ...]] = {
    "miss_p": (0.01, 0.015, 0.02, 0.03),
    "oblique_end_p": (0.25, 0.5, 1.0),
    "guide_end_p": (0.0, 0.02, 0.05),
    "code_window_s": (0.3, 0.6, math.inf),
    "lift_p": (0.0, 0.02, 0.06),
    "curve_exit_p": (0.0, 0.002),
}

Outcome = tuple[int, dict[str, int]]       # successes, failed runs by class


@dataclass(frozen=True)
class FitStep:
    """One candidate of the coordinate descent: ``noise`` with ``param = value`` had ``loss``."""

    param: str
    value: float
    loss: float


@dataclass(frozen=True)
class Fit:
    """The fitted noise, its loss on the fitted plans and every candidate tried."""

    noise: Noise
    loss: float
    steps: tuple[FitStep, ...]


def outcome(experiment: Experiment) -> Outcome:
    """What the thesis table records of an experiment: successes and failures by class."""
    return experiment.successes, {k: v for k, v in experiment.classes.items() if v}


def loss(sim: dict[str, Outcome], thesis: dict[str, ThesisResult] | None = None) -> float:
    """How far simulated outcomes are from the thesis's (or the records' rows ``thesis``; see the
    module doc); plans without a row do not count."""
    thesis = thesis_table() if thesis is None else thesis
    total = 0.0
    for name, (successes, classes) in sim.items():
        row = thesis.get(name)
        if row is None:
            continue
        runs = successes + sum(classes.values())
        scale = runs / row.runs if runs else 1.0
        total += (successes - row.successes * scale) ** 2
        for k in THESIS_CLASSES:
            total += (classes.get(k, 0) - row.classes[k] * scale) ** 2
        total += (sum(v for k, v in classes.items() if k not in THESIS_CLASSES) - row.other * scale) ** 2
    return total


def table(noise: Noise, names: Iterable[str], *, runs: int = 32, seed: int = 0, version: int = 3,
          progress: Callable[[str, int, int], None] | None = None, **options) -> dict[str, Experiment]:
    """The named experiment plans run ``runs`` times with ``noise``; plan ``p`` of
    :func:`~ozonav.sim.experiments.experiment_plans` uses seed ``seed + p`` (as
    :func:`~ozonav.sim.experiments.thesis_experiment`)."""
    wanted = set(names)
    rows = {}
    for p, (name, instance, plan) in enumerate(experiment_plans()):
        if name in wanted:
            report = (lambda done, total, name=name: progress(name, done, total)) if progress else None
            rows[name] = simulate(instance, plan, runs=runs, seed=seed + p, noise=noise, version=version,
                                  progress=report, **options)
    return rows


def fit(start: Noise, search: dict[str, tuple[float, ...]] = SEARCH, *, names: tuple[str, ...] = FITTED,
        runs: int = 16, seed: int = 0, passes: int = 1,
        progress: Callable[[FitStep], None] | None = None) -> Fit:
    """Coordinate descent from ``start`` over ``search`` (see the module doc), ``passes`` times."""
    def evaluate(noise: Noise) -> float:
        return loss({name: outcome(e) for name, e in table(noise, names, runs=runs, seed=seed).items()})

    best, best_loss = start, evaluate(start)
    steps = [FitStep("start", 0.0, best_loss)]
    for _ in range(passes):
        for param, values in search.items():
            for value in values:
                if value == getattr(best, param):
                    continue
                candidate = replace(best, **{param: value})
                step = FitStep(param, value, evaluate(candidate))
                steps.append(step)
                if progress is not None:
                    progress(step)
                if step.loss < best_loss:
                    best, best_loss = candidate, step.loss
    return Fit(best, best_loss, tuple(steps))


def compare(rows: dict[str, Experiment], thesis: dict[str, ThesisResult] | None = None) -> str:
    """Thesis Table 5.3 and the simulation side by side: per plan the thesis's successes and
    classes, the simulated ones (scaled to the thesis's 32 runs when fewer were run), the
    difference in successes and whether the dominant failure class agrees.

    >>> print(compare({}))  # doctest: +NORMALIZE_WHITESPACE
    plan | thesis ok fail SC MI CC WoT EC | sim ok fail SC MI CC WoT EC other | d_ok dominant
    """
    head = ("plan | thesis ok fail SC MI CC WoT EC | sim ok fail SC MI CC WoT EC other | d_ok dominant")
    lines = [head]
    thesis = thesis_table() if thesis is None else thesis
    for name, e in rows.items():
        row = thesis.get(name)
        classes = e.classes
        other = sum(v for k, v in classes.items() if k not in THESIS_CLASSES)
        sim = f"{e.successes:3d} {e.failures:4d} " + " ".join(f"{classes[k]:2d}" for k in THESIS_CLASSES) + f" {other:5d}"
        if row is None:
            lines.append(f"{name:18s} | {'(not run in the thesis)':33s} | {sim} |")
            continue
        ref = f"{row.successes:3d} {row.failures:4d} " + " ".join(f"{row.classes[k]:2d}" for k in THESIS_CLASSES)
        d_ok = e.successes * row.runs / e.runs - row.successes
        lines.append(f"{name:18s} | {ref:>33s} | {sim} | {d_ok:+5.1f} {_dominant_agrees(row, classes)}")
    return "\n".join(lines)


def _dominant_agrees(row: ThesisResult, classes: dict[str, int]) -> str:
    """``yes``/``no`` whether the simulation's most frequent class is (one of) the thesis's, ``-``
    for a plan that never failed in the thesis."""
    if row.failures == 0:
        return "-"
    top = max(row.classes.values())
    mine = max(classes.values()) if classes else 0
    if mine == 0:
        return "no (no failure)"
    ours = sorted(k for k in FAILURE_CLASSES if classes[k] == mine)
    theirs = {k for k, v in row.classes.items() if v == top}
    return "yes" if set(ours) & theirs else f"no ({'/'.join(ours)})"


__all__ = ["FITTED", "HELD_OUT", "THESIS_CLASSES", "SEARCH", "Fit", "FitStep", "outcome", "loss", "table", "fit",
           "compare"]
