"""Failure classes from trajectories alone (ozonav.sim.observed) against the simulator's own."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from ozonav.grid import Grid, Instance
from ozonav.sim.experiments import experiment_plans
from ozonav.sim.noise import CALIBRATED
from ozonav.sim.observed import observed_failure
from ozonav.sim.run import run_once

PLANS = {name: (inst, plan) for name, inst, plan in experiment_plans()}


def at_10_hz(result):
    pick = np.r_[np.arange(0, len(result.times) - 1, 5), len(result.times) - 1]
    return result.times[pick], result.poses[pick]


@pytest.mark.parametrize("name, seed, knob, kind", [
    ("ordering", 0, {"lift_p": 1.0}, "SC"),          # robots 1 and 3 lift a wheel meeting head on
    ("snake_robust", 1, {"miss_p": 0.3}, "MI"),      # robot 1 turns round after a missed bar, then collides
])
def test_injected_failures_get_the_simulators_class_and_robot(name, seed, knob, kind):
    inst, plan = PLANS[name]
    r = run_once(inst, plan, seed=seed, record=True, version=3, noise=replace(CALIBRATED, **knob))
    assert r.failure.kind == kind
    times, poses = at_10_hz(r)
    got = observed_failure(inst, plan, times, poses, version=3)
    assert (got.kind, got.robot) == (r.failure.kind, r.failure.robot)
    # Frames where a robot was not seen (NaN) leave the verdict as it is.
    poses = poses.copy()
    poses[5::7, 1] = np.nan
    got = observed_failure(inst, plan, times, poses, version=3)
    assert (got.kind, got.robot) == (r.failure.kind, r.failure.robot)


def test_a_success_is_not_a_failure_and_a_robot_left_on_its_start_is():
    inst, plan = PLANS["ordering"]
    r = run_once(inst, plan, record=True, version=3, noise="none")
    assert r.outcome == "success"
    assert observed_failure(inst, plan, *at_10_hz(r), version=3) is None
    corridor = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(2, 0)])
    times = np.arange(0, 10, 0.1)
    still = np.tile([[25.0, 25.0, 0.0]], (len(times), 1, 1))
    f = observed_failure(corridor, [[(0, 0), (1, 0), (2, 0)]], times, still, version=3)
    assert (f.kind, f.robot, f.cell, f.time) == ("lost_line", 0, (0, 0), 0.0)
