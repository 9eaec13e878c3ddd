"""Failure classes from trajectories alone (ozonav.sim.observed) against the simulator's own."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from ozonav.grid import Grid, Instance
from ozonav.sim.experiments import experiment_plans
from ozonav.sim.inject import Fault
from ozonav.sim.noise import CALIBRATED, Noise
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


@pytest.mark.parametrize("name, fault", [("ordering", Fault("curve_exit", 0, 0.82)),
                                         ("evacuation", Fault("curve_exit", 1, 4.06))])
def test_a_robot_that_lost_its_line_and_turned_round_failed_first_though_others_then_touch_it(name, fault):
    # It overshoots leaving a curve, catches its segment's head, turns round on the spot and
    # meets the robot behind it: the turn (begun between two poses 0.3 s apart) came first, so
    # the loss is its own (EC), not a collision.
    inst, plan = PLANS[name]
    noise = Noise(speed_sd=0.015, latency_s=0.05, place_mm=1.5, place_deg=3.0, oblique_end_p=1.0)
    r = run_once(inst, plan, record=True, version=3, noise=noise, faults=(fault,))
    assert (r.failure.kind, r.failure.robot) == ("EC", fault.robot)
    pick = np.r_[np.arange(0, len(r.times) - 1, 15), len(r.times) - 1]
    got = observed_failure(inst, plan, r.times[pick], r.poses[pick], version=3)
    assert (got.kind, got.robot) == ("EC", fault.robot)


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
