"""The calibration against thesis Table 5.3: the loss, the coordinate descent, the side-by-side table.

The full fit (six plans, 16-32 runs per candidate) is ``python -m ozonav.sim --fit``, in
``make bench`` (bench/sim.py); here it runs on one small plan with two runs per candidate.
"""

import math

from ozonav.sim.calibration import FITTED, HELD_OUT, SEARCH, Loss, compare, fit, loss, outcome, table
from ozonav.sim.experiments import thesis_table
from ozonav.sim.noise import NOISE_LEVELS, Noise


def test_the_fitted_and_held_out_plans_split_table_5_3():
    assert set(FITTED) | set(HELD_OUT) == set(thesis_table()) | {"rotation_robust"}
    assert not set(FITTED) & set(HELD_OUT)
    assert all(len(values) <= 6 for values in SEARCH.values())   # a small search, not a sweep


def test_the_loss_counts_successes_and_classes_scaled_to_32_runs():
    assert loss({"ordering": (30, {"SC": 1, "CC": 1})}) == 0
    assert loss({"ordering": (60, {"SC": 2, "CC": 2})}) == 0     # 64 runs: twice the thesis's counts
    assert loss({"ordering": (15, {"SC": 1})}) == 0.5            # 16 runs: SC and CC 0.5 each
    assert loss({"ordering": (32, {})}) == 4 + 1 + 1
    assert loss({"snake": (31, {"lost_line": 1})}) == 1 + 1      # an unrecorded class is a wrong one
    assert loss({"rotation_robust": (0, {"MI": 32})}) == 0       # no thesis row: not counted


def test_coordinate_descent_keeps_the_best_candidate_on_common_seeds():
    start = NOISE_LEVELS["default"]
    result = fit(start, {"miss_p": (0.0, 1.0)}, names=("rotation",), runs=2, seeds=(1, 2, 3))
    tried = {s.value: s.loss for s in result.steps if s.param == "miss_p"}
    assert set(tried) <= {0.0, 1.0} and result.steps[0].param == "start"
    assert all(len(s.loss.per_seed) == 3 for s in result.steps)
    # Missing every bar cannot be what the thesis saw.
    assert result.noise.miss_p != 1.0 and tried.get(1.0, Loss((math.inf,))).mean > result.loss.mean
    # Two runs on three seeds cannot tell 0 from the start's 0.015: the start stays, undecided.
    best = min(result.steps, key=lambda s: s.loss.mean)
    assert best.value == 0.0 and not best.loss.beats(result.steps[0].loss)
    assert result.noise == start and result.loss == result.steps[0].loss and result.undecided == ("miss_p",)
    # Same seeds, same loss: the candidate's table is reproducible.
    again = table(result.noise, ("rotation",), runs=2, seed=2)
    assert loss({k: outcome(e) for k, e in again.items()}) == result.loss.per_seed[1]


def test_a_candidate_wins_only_beyond_the_spread_over_seeds():
    assert Loss((10.0, 11.0, 12.0)).beats(Loss((20.0, 21.0, 22.0)))
    assert not Loss((10.0, 11.0, 12.0)).beats(Loss((11.0, 13.0, 15.0)))       # 2 apart, spread 2
    assert not Loss((5.0, 30.0, 10.0)).beats(Loss((20.0, 21.0, 22.0)))        # its own spread is large
    assert str(Loss((1.0, 2.0, 3.0))) == "2.0 +- 1.0 (3 seeds)" and Loss((4.0,)).spread == 0


def test_the_side_by_side_table():
    rows = table(Noise(), ("rotation", "rotation_robust"), runs=2)
    text = compare(rows).splitlines()
    assert text[0].startswith("plan | thesis ok fail SC MI CC WoT EC | sim ok")
    rotation = next(line for line in text if line.startswith("rotation "))
    assert "29    3  0  3  0  0  0" in rotation and "  2    0  0  0  0  0  0     0" in rotation
    assert "+3.0" in rotation and "no (no failure)" in rotation
    assert "(not run in the thesis)" in next(line for line in text if line.startswith("rotation_robust"))


def test_the_fit_command_runs_end_to_end_on_a_small_case():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "ozonav.sim", "--fit", "--runs", "1", "--final-runs", "1",
                          "--maps", "ordering", "--params", "lift_p", "--seeds", "0,1,2"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "lift_p = " in out.stdout and "fitted: Noise(" in out.stdout and "(3 seeds)" in out.stdout
    assert "held out: ordering_robust; 1 runs on each seed" in out.stdout
    assert out.stderr == ""                       # no progress bar: stderr is not a terminal


def test_the_table_command_puts_thesis_and_simulation_side_by_side():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "ozonav.sim", "--runs", "1", "--maps", "ordering", "--noise", "none"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert "version 3, noise none, 1 runs, seed 0" in lines[0]
    assert lines[1].startswith("plan | thesis ok fail") and lines[2].startswith("ordering ")
