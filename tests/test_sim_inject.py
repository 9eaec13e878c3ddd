"""Failures forced on one robot (ozonav.sim.inject): each gives its thesis class, the rest of the run unchanged."""

from __future__ import annotations

import math

import pytest

from ozonav.errors import ConfigError
from ozonav.sim.experiments import experiment_plans
from ozonav.sim.inject import Fault
from ozonav.sim.noise import Noise
from ozonav.sim.run import run_once

PLANS = {name: (inst, plan) for name, inst, plan in experiment_plans()}
#: Noises of these tests' own (not the calibrated robot's, which its owner refits): an ideal robot
#: that turns round when it catches its segment's head, and one with small body and placement errors.
CATCHES = Noise(oblique_end_p=1.0)
BODY = Noise(speed_sd=0.015, latency_s=0.05, place_mm=1.5, place_deg=3.0, oblique_end_p=1.0)


@pytest.mark.parametrize("name, noise, fault, kind, robot", [
    ("ordering", BODY, Fault("lift", 2), "SC", 0),              # robots 1 and 3 meet driving: a wheel lifts
    ("rotation", CATCHES, Fault("miss", 0, 4.29), "MI", 0),     # the blue bar before the curves goes unseen
    ("ordering", Noise(), Fault("code", 2, 0.0), "CC", 2),      # the U-turn code is never read
    ("swap", CATCHES, Fault("guide_end", 0, 1.95), "WoT", 0),   # turns round at the guiding line's end
    ("ordering", CATCHES, Fault("curve_exit", 0), "EC", 0),      # overshoots leaving its first curve
])
def test_a_fault_fails_the_run_with_its_class_on_its_robot(name, noise, fault, kind, robot):
    inst, plan = PLANS[name]
    r = run_once(inst, plan, noise=noise, version=3, faults=(fault,))
    assert (r.failure.kind, r.failure.robot) == (kind, robot)
    marks = [e for e in r.events[fault.robot] if e.kind == "fault"]
    assert len(marks) == 1 and marks[0].t >= fault.at and dict(marks[0].info) == {"fault": fault.kind}


def test_without_its_fault_the_same_run_succeeds_and_a_fault_never_reached_changes_nothing():
    inst, plan = PLANS["swap"]
    noise = Noise(speed_sd=0.015, latency_s=0.05, place_mm=1.5, place_deg=3.0, oblique_end_p=1.0, miss_p=0.02)
    base = run_once(inst, plan, noise=noise, version=3)
    assert base.outcome == "success"
    late = run_once(inst, plan, noise=noise, version=3, faults=(Fault("miss", 0, 1000.0), Fault("lift", 1, 1000.0)))
    assert (late.failure, late.final, late.events) == (base.failure, base.final, base.events)


@pytest.mark.parametrize("fault, message", [
    (lambda: Fault("stall", 0), "unknown fault 'stall'"),
    (lambda: Fault("miss", -1), "whole number >= 0"),
    (lambda: Fault("miss", 0, math.nan), "seconds >= 0"),
    (lambda: run_once(*PLANS["swap"], faults=(Fault("miss", 6),)), "plan has 6 robots"),
])
def test_a_bad_fault_is_one_clear_error(fault, message):
    with pytest.raises(ConfigError, match=message):
        fault()
