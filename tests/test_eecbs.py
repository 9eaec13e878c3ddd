"""EECBS: every plan is valid and costs at most w times the optimum, checked against two optimal
engines (the exhaustive joint search on tiny maps, improved CBS on larger ones)."""

from __future__ import annotations

import numpy as np
import pytest

from ozonav.errors import ArgumentValueError
from ozonav.exercises import random_instance
from ozonav.grid import Grid, Instance
from ozonav.solvers import solve
from ozonav.solvers.cbs_fast import cbs_fast
from ozonav.solvers.compact import Compact
from ozonav.solvers.eecbs import eecbs, focal_path
from ozonav.solvers.joint import joint_optimum
from ozonav.solvers.lowlevel import NotAt, Table, low_level
from ozonav.validate import plan_findings


def test_cost_within_w_of_the_joint_optimum():
    # Without target reasoning (plain CBS has none either) EECBS can branch for a long time where
    # an agent must leave its goal for a pocket behind it; seed 12 draws none of those, and draws
    # two unsolvable instances.
    rng = np.random.default_rng(12)
    checked = unsolvable = 0
    for _ in range(40):
        inst = random_instance(rng, 4, 3, int(rng.integers(2, 4)))
        truth = joint_optimum(inst)
        unsolvable += not truth.solved
        for w in (1.0, 1.2, 2.0):
            r = eecbs(inst, w=w, time_limit=10)
            assert r.status == truth.status, (inst, w, r.reason)
            if r.solved:
                checked += 1
                assert plan_findings(inst, r.plan) == []
                assert r.sum_of_costs <= w * truth.sum_of_costs
                assert r.stats["lower_bound"] <= truth.sum_of_costs
                assert r.sum_of_costs <= w * r.stats["lower_bound"]  # the bound it can show without the optimum
                if w == 1.0:
                    assert r.sum_of_costs == truth.sum_of_costs
    assert checked >= 100 and unsolvable >= 2


def test_cost_within_w_of_improved_cbs_on_crowded_maps():
    rng = np.random.default_rng(5)
    worse = 0
    for _ in range(8):
        inst = random_instance(rng, 8, 8, 12)
        best = cbs_fast(inst, time_limit=10)
        r = eecbs(inst, w=1.2, time_limit=10)
        assert best.solved and r.solved
        assert plan_findings(inst, r.plan) == []
        assert best.sum_of_costs <= r.sum_of_costs <= 1.2 * best.sum_of_costs
        worse += r.sum_of_costs > best.sum_of_costs
    assert worse >= 1  # it does trade cost for speed (else the test could not tell w from 1)


def test_focal_low_level_bound():
    g = Compact(Grid(6, 1))
    table = Table((NotAt(2, 2), NotAt(3, 3)), 5)
    optimal = low_level(g, 0, 5, constraints=(NotAt(2, 2), NotAt(3, 3)))
    # Another agent crosses the optimal path: the focal search may take a longer, conflict-free one.
    path, lb = focal_path(g, 0, 5, table, ({2 * 6 + 1: 1}, {}, set()), 1.5)
    assert lb <= len(optimal) - 1 and len(path) - 1 <= 1.5 * lb
    assert focal_path(g, 0, 5, Table((NotAt(0, 0),), 5), ({}, {}, set()), 1.2) is None


def test_unsolvable_and_bad_arguments():
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    stuck = Instance(Grid(2, 2), square, [square[1], square[0], square[2], square[3]])
    assert eecbs(stuck, time_limit=10).status.value == "unsolvable"  # by the joint proof, not a limit
    corridor = Instance(Grid(3, 1), [(0, 0), (2, 0)], [(2, 0), (0, 0)])
    assert eecbs(corridor).status.value == "unsolvable"
    for w in (0.9, float("nan"), "1.2", True):
        with pytest.raises(ArgumentValueError, match="w must be"):
            eecbs(corridor, w=w)
    with pytest.raises(ArgumentValueError, match="robust=0"):
        eecbs(corridor, robust=1)
    assert solve(Instance(Grid(3, 2), [(0, 0)], [(2, 1)]), solver="eecbs").sum_of_costs == 3
