"""The virtual Ozobot calibrated against thesis Table 5.3 (or a lecturer's run records), with a held-out split.

The robot's imperfections (:class:`~ozonav.sim.noise.Noise`) have physical meanings (missed bars,
curve exits, line ends not recognised, lifted wheels, the flash-code window, the light level of a
run). Their sizes are not known, so they are *fitted*.

The protocol (frozen; a refit on new records follows it too)
------------------------------------------------------------
1. *Target*: thesis Table 5.3, shipped as the record file ``maps/records/thesis-table-5.3.csv``
   (:func:`~ozonav.sim.experiments.thesis_table`), or a lecturer's records
   (``python -m ozonav.sim --fit --data runs.csv``, :func:`fit_records`), rows of one display version.
2. *Split*: the parameters are fitted on the six classic plans (:data:`FITTED`); the 1-robust plans
   (:data:`HELD_OUT`; the thesis ran no ``rotation_robust``) are never used in the fit, so the table
   on them is a prediction. With records the user names the held-out plans (``--holdout``); the
   fit uses every other plan of the records.
3. *Loss* of a table: per plan, the squared difference of the successes plus the squared
   differences of the five thesis classes, simulated counts scaled to the target's runs; failures
   of classes the thesis did not record (wrong way, orientation, lost line) count against the
   target's failures of no thesis class (none in the thesis; unclassified ones in records).
4. *Seeds*: every candidate runs on the same seeds (common random numbers, so two candidates differ
   by the parameter, not by luck), on at least three seeds (default 0, 100, 200: plan ``p`` of
   :func:`~ozonav.sim.experiments.experiment_plans` uses ``seed + p``). A candidate's loss is the
   mean and spread (sample standard deviation) over the seeds (:class:`Loss`).
5. *Search*: coordinate descent, one parameter at a time over a small grid (:data:`SEARCH`). The
   candidate with the lowest mean loss replaces the current value only if it beats it by more than
   the spread (the larger of the two). If it does not also beat every other candidate by more
   than the spread, the parameter is *undecided* (:attr:`Fit.undecided`): the records cannot tell
   those values apart, and the fit says so.

What was set before or outside the fit (honestly, not by this protocol)
------------------------------------------------------------------------
- Four :class:`~ozonav.sim.body.RobotSpec` constants were set so that *ideal* robots (no noise)
  pass all twelve plans on version 3, as the prototype's robots did: the run-on after a line end
  (``coast_mm`` 6 mm, a distance), the steering gain (``steer_gain`` 3, the line under the middle
  of the array), the driven/set speed ratio (``speed_gain`` 30.86/30, an inference from thesis
  4.3.2, not a measurement) and the reaction to a line appearing (``start_delay_s`` 0.1 s). They
  were set on all twelve plans, the held-out ones included: the held-out plans are held out of the
  noise fit only.
- Two model rules were changed after held-out runs had been looked at, both prompted by runs of
  ``snake_robust``: a severe collision with a robot that had already lost its line is that
  robot's failure, not SC (run 16; commit 20947fa), and a caught head counts as met on a curve
  when the heading was 30 degrees off the grid within the last 30 mm (not: 10 degrees off at
  the line end; run 28; commit b434bcf). They were not re-derived from the fitted plans only.
- The noise's body and placement errors (speed, latency, sensor offset, placement, coasting,
  light level) are set by hand to a well-set-up robot; only the sensing chances of
  :data:`SEARCH` are fitted.
- No model rule was changed for the refit of issue #20 (one was tried on the fitted plans and not
  kept: below).

Ideal robots pass every plan only with small margins (on the prototype's guide the run-on may be
6 to 14 mm, not 16; the reaction time 0.08-0.12 s, measured on the earlier display), so the chances below also meet systematic failures: robots
that fall behind on a run of curves after a wait (EC) and a guiding line whose end is missed (WoT).

The shipped noise, and its refit by this protocol
-------------------------------------------------
Fitted first at 16 runs per candidate on seed 0 only, before this protocol (``python -m
ozonav.sim --fit``, then ``--params miss_p`` after the last change of the model): ``miss_p``
0.015, ``oblique_end_p`` 1 (a robot that caught its head on a curve does not take the line up
again: thesis 5.2, a missed bar before a turn "almost always" fails), ``guide_end_p`` 0,
``lift_p`` 0.02, ``code_window_s`` unlimited, ``curve_exit_p`` 0. Its margins were within the
seed noise (0.015 beat 0.02 by 38 against 47 on one seed; the loss at 32 runs is 120, 132 and 206
on three seeds).

The refit of issue #20 by the protocol, on the corrected version 3 (``maps/records/refit-v3.txt``
holds its output and commands; simulated runs): target Table 5.3; the six fitted plans only (the
held-out plans were not run during it); 8 runs per candidate and plan on seeds 0, 100 and 200;
one pass of coordinate descent from the shipped noise over ``miss_p`` (0.01, 0.015, 0.02, 0.03),
``lift_p`` (0, 0.02, 0.06), ``guide_end_p`` (0, 0.02, 0.05) and ``oblique_end_p`` (0.25, 0.5, 1),
in that order. ``code_window_s`` and ``curve_exit_p`` were not searched (CPU on the shared
machine) and keep the values above. The ``miss_p`` candidates are those of the reduced refit
stored in ``maps/records/refit-v3-miss_p.txt`` (the same model, plans, runs and seeds: its start
loss, 14.2 +- 7.3 with 21.5, 7.0 and 14.0 per seed, was reproduced to the digit).
No candidate beat the shipped value by more than the spread, so the refit keeps the shipped noise
and every parameter searched is *undecided* (loss on the fitted plans, mean +- spread over the three
seeds): start 14.2 +- 7.3; ``miss_p`` 0.01 14.2 +- 7.3, 0.02 11.8 +- 6.7, 0.03 21.5 +- 16.0;
``lift_p`` 0 13.7 +- 8.0, 0.06 19.0 +- 7.8; ``guide_end_p`` 0.02 and 0.05 14.2 +- 7.3 (the same
runs: no askew guide end changed an outcome); ``oblique_end_p`` 0.25 15.3 +- 5.5, 0.5 14.3 +- 7.0.
Eight runs per plan on three seeds cannot tell these values apart; 25 min of one core at a load of
15-23 (``python -m ozonav.sim --fit --runs 8 --params miss_p,lift_p,guide_end_p,oblique_end_p``
repeats it in one command).

Evaluated on three seeds fixed before the refit's result was known and never run before, 5, 505
and 1005, at 32 runs (mean difference of successes from the thesis, per seed in brackets):
fitted snake -1.7, rotation -0.7 (+2, -1, -3), swap -4.3 (-7, -3, -3), ordering -0.3, evacuation
-7.0 (-6, -10, -5), roundabout +3.3 (+2, +3, +5): within 3 on **3 of 6** (the goal of issue #20,
5 of 6, is not met; on seeds 7, 1007, 2007 it was 4 of 6), the dominant class agreeing on all
five that failed in the thesis (swap and evacuation by their WoT); held out snake_robust -4.0,
swap_robust -16.3 (-18, -14, -17), ordering_robust +4.0, evacuation_robust -4.3,
roundabout_robust +3.3: within 5 on 4 of 5 (met), the dominant class on none of four (WoT on
swap_robust, ordering_robust and roundabout_robust, where the thesis saw SC and CC, CC, MI; EC on
evacuation_robust, where it saw MI). Loss at 32 runs: fitted 200 +- 39,
held out 718 +- 123.

Why swap and evacuation lose too many runs (read on the fitted plans, the shipped noise, 16 runs on
seeds 0, 100, 200): at their waits on a turn (swap: WoT 7 of 48 runs, all robot 1 at (0, 1); the
thesis 1 of 32; evacuation: WoT 7 of 48, all robot 3 at (6, 0); the thesis 2 of 32), not by the
thesis's mechanism (a U-turn at the guide's end, 5.2: ``guide_end_p``) but because the robot
parks beside its next line and never sees it come back. It meets the guide's 74-degree bend as an
intersection (the straight part's end, lengthened 2.2 mm past the bend, reads as a way straight),
goes straight as Algorithm 4 says, then steers round onto the stroke and ends 8-12 degrees
further round than it (82-86 degrees from its entry direction); the 15.5 mm stroke is too short
to straighten it, and it stops with its centre 12-13 mm beside the next move's line, where its
outermost line sensor (9 mm off the middle) ends 0-2 mm short of that line's edge. An ideal
robot turns 3 degrees past the stroke and reaches 0.7 mm into it (``tests/test_seven_problems.py``);
the body and placement noise decides. Thesis 4.2.3.1 says the
guide put the real robots' sensors "above the position where the following line will reappear":
the model misses that by about 2 mm, in the pivot at a sharp bend or the reach of the array,
neither of which a fact fixes (to measure: ``lessons/robot-setup.md``). Not changed this round.
A model rule tried on the fitted plans only and not kept: a longer run-on after a line end
(``coast_mm`` 9 instead of 6, towards the thesis's robots that stop "nearly in the middle",
4.2.2.2; ideal robots pass all twelve plans with 9, 12 and 14 mm, not 16, where the U-turn code
is no longer under the front): 16 runs, seeds 0, 100, 200, loss 75.3 (157, 27, 42 per seed)
against 43.0 (59, 23, 47) for 6 mm, swap WoT 8 against 7 (the robot's heading, not how far it
runs, keeps it beside the line), evacuation EC 9 against 4.

On version 3 with the prototype's moving ends (issue #20, second round: the line leads its head
by 2.2 mm, a stop's line end is held to the end of its arrival step, and a robot leaves a straight
stop from a dot in the middle, the stretch before it never drawn; ``docs/DISPLAY-RULES.md``) the
same robot and seeds (``maps/records/table-5.3-v3-heads.txt``): fitted within 3 on 3 of 6 (swap
-5.7, evacuation -6.0, roundabout +5.0), held out within 5 on 3 of 5: evacuation_robust fails every
run (0 of 32 on each seed, EC). Its robot 1 waits one step on a straight stop; the virtual robot
(its array 7 mm ahead loses the line about 1 mm past the line end, then it runs on 6 mm) stops
with its sensors 3 mm before the middle, 0.5-0.8 mm short of the dot (2.2-2.5 mm either side of
the middle), and the next line runs away from it: it never sets off. The thesis's robots
passed 30 of 32, so they stopped nearer the middle (4.2.2.2): the run-on is a margin of the model
that the prototype's departure measures and the classic plans (no straight stop) cannot fit.

What it cannot reach (still so): the roundabouts' many misses without the snake's U-bends losing
robots too (the thesis saw no MI on the snake), and the 1-robust ordering's U-turn code failures
(CC 4): the robot reads the code every time and cannot read it twice.

>>> loss({"snake": (32, {})}, {"snake": thesis_table()["snake"]})
0.0
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path as FilePath

from ..errors import ArgumentValueError
from ..records import THESIS_CLASSES, Record
from .comparison import compare
from .experiments import ThesisResult, experiment_plans, plan_seed, results, thesis_table
from .noise import Noise
from .run import Experiment, simulate

#: The plans the parameters are fitted on, and the held-out plans they predict.
FITTED: tuple[str, ...] = ("snake", "rotation", "swap", "ordering", "evacuation", "roundabout")
HELD_OUT: tuple[str, ...] = tuple(name + "_robust" for name in FITTED)
#: The seeds every candidate runs on (at least three: the loss's spread is measured over them).
SEEDS: tuple[int, ...] = (0, 100, 200)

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
Plans = Sequence[tuple[str, object, list]]  # (plan name, instance, plan), as experiment_plans()


@dataclass(frozen=True)
class Loss:
    """A candidate's loss on each seed, compared by the mean with the spread over the seeds.

    >>> a, b = Loss((10.0, 12.0, 14.0)), Loss((30.0, 31.0, 29.0))
    >>> str(a), a.beats(b), Loss((10.0, 30.0)).beats(b)
    ('12.0 +- 2.0 (3 seeds)', True, False)
    """

    per_seed: tuple[float, ...]

    @property
    def mean(self) -> float:
        return statistics.fmean(self.per_seed)

    @property
    def spread(self) -> float:
        """The sample standard deviation over the seeds (0 for one seed)."""
        return statistics.stdev(self.per_seed) if len(self.per_seed) > 1 else 0.0

    def beats(self, other: "Loss") -> bool:
        """Lower by more than the spread (the larger of the two)."""
        return other.mean - self.mean > max(self.spread, other.spread)

    def __str__(self) -> str:
        return f"{self.mean:.1f} +- {self.spread:.1f} ({len(self.per_seed)} seed{'s' * (len(self.per_seed) > 1)})"


@dataclass(frozen=True)
class FitStep:
    """One candidate of the coordinate descent: the current noise with ``param = value`` had ``loss``."""

    param: str
    value: float
    loss: Loss


@dataclass(frozen=True)
class Fit:
    """The fitted noise, its loss on the fitted plans, every candidate tried, and the parameters
    whose best value did not beat every other candidate by more than the spread."""

    noise: Noise
    loss: Loss
    steps: tuple[FitStep, ...]
    undecided: tuple[str, ...] = ()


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
          plans: Plans | None = None, progress: Callable[[str, int, int], None] | None = None,
          **options) -> dict[str, Experiment]:
    """The named plans run ``runs`` times with ``noise``; plan ``p`` of ``plans`` (default: all
    twelve of :func:`~ozonav.sim.experiments.experiment_plans`) uses seed ``seed + p``, whichever
    plans are named (:func:`~ozonav.sim.experiments.plan_seed`, as
    :func:`~ozonav.sim.experiments.thesis_experiment`)."""
    wanted = set(names)
    every = experiment_plans() if plans is None else plans
    order = tuple(name for name, _, _ in every)
    rows = {}
    for name, instance, plan in every:
        if name in wanted:
            report = (lambda done, total, name=name: progress(name, done, total)) if progress else None
            rows[name] = simulate(instance, plan, runs=runs, seed=plan_seed(seed, name, order), noise=noise,
                                  version=version, progress=report, **options)
    return rows


def tables(noise: Noise, names: Iterable[str], *, seeds: Sequence[int] = SEEDS, **options) -> dict[int, dict[str, Experiment]]:
    """:func:`table` on each seed: ``{seed: {plan: experiment}}``."""
    names = tuple(names)
    return {seed: table(noise, names, seed=seed, **options) for seed in seeds}


def seed_loss(runs_by_seed: dict[int, dict[str, Experiment]], target: dict[str, ThesisResult] | None = None) -> Loss:
    """The :func:`loss` of each seed's table against ``target`` (default: Table 5.3)."""
    return Loss(tuple(loss({k: outcome(e) for k, e in rows.items()}, target) for rows in runs_by_seed.values()))


def fit(start: Noise, search: dict[str, tuple[float, ...]] = SEARCH, *, names: Sequence[str] = FITTED,
        target: dict[str, ThesisResult] | None = None, runs: int = 16, seeds: Sequence[int] = SEEDS,
        version: int = 3, passes: int = 1, plans: Plans | None = None,
        progress: Callable[[FitStep], None] | None = None) -> Fit:
    """Coordinate descent from ``start`` over ``search`` against ``target`` (default: thesis Table
    5.3) on the plans ``names``, every candidate on ``seeds`` (see the module doc), ``passes`` times."""
    seeds = tuple(seeds)
    if not seeds or len(set(seeds)) != len(seeds):
        raise ArgumentValueError(f"the fit needs distinct seeds, not {seeds!r}")

    def evaluate(noise: Noise) -> Loss:
        return seed_loss(tables(noise, names, seeds=seeds, runs=runs, version=version, plans=plans), target)

    best, best_loss = start, evaluate(start)
    steps = [FitStep("start", 0.0, best_loss)]
    if progress is not None:
        progress(steps[0])
    undecided: list[str] = []
    for _ in range(passes):
        for param, values in search.items():
            tried = {getattr(best, param): best_loss}
            for value in values:
                if value in tried:
                    continue
                step = FitStep(param, value, evaluate(replace(best, **{param: value})))
                steps.append(step)
                tried[value] = step.loss
                if progress is not None:
                    progress(step)
            value, top = min(tried.items(), key=lambda item: item[1].mean)
            if top.beats(best_loss):
                best, best_loss = replace(best, **{param: value}), top
            if not all(top.beats(other) for v, other in tried.items() if v != value) and param not in undecided:
                undecided.append(param)
    return Fit(best, best_loss, tuple(steps), tuple(undecided))


@dataclass(frozen=True)
class Split:
    """What a refit on records fits and predicts: the target rows, the fitted and the held-out plans."""

    target: dict[str, ThesisResult]
    fitted: tuple[str, ...]
    held_out: tuple[str, ...]


def split(target: dict[str, ThesisResult] | None = None, holdout: Iterable[str] | None = None, *,
          maps: Iterable[str] | None = None) -> Split:
    """The protocol's split of ``target``'s plans (default: Table 5.3): the plans named in ``holdout``
    (default: the 1-robust ones, :data:`HELD_OUT`) are predicted, the others fitted; ``maps``
    restricts both to plans of those experiment maps. A plan the simulator has no bundled
    experiment for, or a held-out plan not in the target, is an error.
    """
    target = thesis_table() if target is None else target
    known = [name for name, _, _ in experiment_plans()]
    unknown = sorted(set(target) - set(known))
    if unknown:
        raise ArgumentValueError(f"the records have plans the simulator cannot run: {', '.join(unknown)} "
                                 f"(it runs the bundled experiment plans {', '.join(known)})")
    holdout = tuple(n for n in HELD_OUT if n in target) if holdout is None else tuple(holdout)
    missing = [n for n in holdout if n not in target]
    if missing:
        raise ArgumentValueError(f"held-out plan{'s' * (len(missing) > 1)} {', '.join(missing)} not in the records "
                                 f"(they have {', '.join(n for n in known if n in target)})")
    wanted = None if maps is None else set(maps)
    names = [n for n in known if n in target and (wanted is None or n.removesuffix("_robust") in wanted)]
    fitted = tuple(n for n in names if n not in holdout)
    if not fitted:
        raise ArgumentValueError("no plan is left to fit: the records' other plans are all held out")
    return Split(target, fitted, tuple(n for n in names if n in holdout))


def fit_records(records: str | FilePath | Iterable[Record], *, holdout: Iterable[str] | None = None,
                version: int = 3, start: Noise | None = None, search: dict[str, tuple[float, ...]] = SEARCH,
                maps: Iterable[str] | None = None, **options) -> tuple[Fit, Split]:
    """Refit the noise to run records (a file or :class:`~ozonav.records.Record` values) instead of
    Table 5.3, following the protocol (module doc); ``options`` go to :func:`fit`.

    Returns the fit and the split (compare the held-out plans with :func:`tables` and
    :func:`~ozonav.sim.comparison.compare_seeds`).
    """
    from ..records import read_records
    from .noise import CALIBRATED
    rows = read_records(records, unfilled=True) if isinstance(records, (str, FilePath)) else list(records)
    target = results(rows, version=version)
    if not target:
        raise ArgumentValueError(f"the records have no run of display version {version}")
    plan_split = split(target, holdout, maps=maps)
    result = fit(CALIBRATED if start is None else start, search, names=plan_split.fitted, target=target,
                 version=version, **options)
    return result, plan_split


__all__ = ["FITTED", "HELD_OUT", "SEEDS", "THESIS_CLASSES", "SEARCH", "Loss", "Fit", "FitStep", "Split", "outcome",
           "loss", "table", "tables", "seed_loss", "fit", "split", "fit_records", "compare"]
