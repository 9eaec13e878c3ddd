"""Exhaustive joint-state search: the reference optimum the solver tests trust."""

from __future__ import annotations

import math
import random

import pytest

from conftest import grid_from, random_instance
from ozonav.grid import Grid, Instance
from ozonav.plan import cost
from ozonav.search import distance_table
from ozonav.solvers.joint import (corridor_order, joint_optimum, joint_state_bound, prove_unsolvable,
                                  unreachable_goal)
from ozonav.solvers.result import Status
from ozonav.validate import plan_findings


# Three agents on a small map with a few blocked cells, starts and goals anywhere free: some
# instances are unsolvable (a goal out of reach, agents that cannot pass), which must be proved.
SMALL = dict(width=(2, 4), height=(2, 3), agents=3, blocked=0.15, walls=0.0, one_part=False)


@pytest.mark.parametrize("rows, starts, goals, soc, span", [
    ("...", [(0, 0)], [(2, 0)], 2, 2),
    ("... ...", [(0, 0), (2, 0)], [(2, 0), (0, 0)], 6, 4),
    # a T: one agent ducks into the stem while the other passes
    ("... #.#", [(0, 0), (2, 0)], [(2, 0), (0, 0)], 7, 4),
    (".. ..", [(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (1, 1), (0, 1), (0, 0)], 4, 1),
])
def test_known_optima(rows, starts, goals, soc, span):
    inst = Instance(grid_from(rows), starts, goals)
    by_soc, by_span = joint_optimum(inst, "soc"), joint_optimum(inst, "makespan")
    assert by_soc.sum_of_costs == soc and by_span.makespan == span
    assert plan_findings(inst, by_soc.plan) == [] and plan_findings(inst, by_span.plan) == []


@pytest.mark.parametrize("seed", range(20))
def test_optima_are_valid_and_above_the_single_agent_bounds(seed):
    inst = random_instance(random.Random(seed), **SMALL)
    soc, span = joint_optimum(inst, "soc"), joint_optimum(inst, "makespan")
    assert soc.status is span.status
    if soc.status is not Status.SOLVED:
        assert prove_unsolvable(inst) is not None
        return
    dists = [distance_table(inst.grid, g)[s] for s, g in zip(inst.starts, inst.goals)]
    assert plan_findings(inst, soc.plan) == [] and plan_findings(inst, span.plan) == []
    assert soc.sum_of_costs >= sum(dists) and span.makespan >= max(dists)
    assert span.makespan <= soc.makespan and soc.sum_of_costs <= span.sum_of_costs
    robust = joint_optimum(inst, "soc", robust=1)
    if robust.solved:
        assert plan_findings(inst, robust.plan, robust=1) == []
        assert robust.sum_of_costs >= soc.sum_of_costs


def test_robust_optimum_keeps_a_gap():
    inst = Instance(grid_from("...."), [(1, 0), (0, 0)], [(3, 0), (2, 0)])
    assert joint_optimum(inst).sum_of_costs == 4
    assert joint_optimum(inst, robust=1).sum_of_costs == 5
    assert joint_optimum(inst, robust=2).sum_of_costs == 6


def test_agent_that_leaves_its_goal_pays_for_the_whole_time():
    # Agent 1 starts on its goal in a corridor branch and must let agent 2 pass through it.
    inst = Instance(grid_from("... #.#"), [(1, 0), (0, 0)], [(1, 0), (2, 0)])
    result = joint_optimum(inst)
    assert [cost(p) for p in result.plan] == [2, 2]


def test_structural_reasons():
    assert "cannot be reached" in unreachable_goal(Instance(grid_from(".#."), [(0, 0)], [(2, 0)]))
    corridor = Instance(grid_from("...... ......"), [(1, 0), (4, 0)], [(4, 0), (1, 0)])
    assert corridor_order(corridor) is None  # two rows: not a single path
    line = Instance(grid_from("....."), [(0, 0), (1, 0), (4, 0)], [(2, 0), (3, 0), (4, 0)])
    assert corridor_order(line) is None  # order kept
    line = Instance(grid_from("....."), [(0, 0), (1, 0)], [(3, 0), (2, 0)])
    assert "corridor" in corridor_order(line)


def test_unsolvable_by_exhaustion():
    # A full 2x2 cycle can only rotate: swapping two of its agents is impossible.
    inst = Instance(grid_from(".. .."), [(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (0, 0), (1, 1), (0, 1)])
    assert joint_optimum(inst).status is Status.UNSOLVABLE
    assert "joint states" in prove_unsolvable(inst)
    # 1-robust: three agents cannot rotate in a 2x2 cycle (each would follow the next one)
    three = Instance(grid_from(".. .."), [(0, 0), (1, 0), (1, 1)], [(1, 0), (1, 1), (0, 1)])
    assert joint_optimum(three).solved
    assert prove_unsolvable(three, robust=1) is None  # the empty cell still lets them shuffle


def test_state_limit_gives_limit_and_unknown():
    inst = Instance(Grid(5, 5), [(0, 0), (4, 4), (0, 4)], [(4, 4), (0, 0), (4, 0)])
    assert joint_optimum(inst, max_states=50).status is Status.LIMIT
    assert prove_unsolvable(inst, max_states=50) is None
    assert joint_state_bound(inst) >= 25 * 24 * 23


@pytest.mark.parametrize("seed", range(8))
def test_joint_state_bound_counts_the_free_cells_without_listing_them(seed):
    # Regression: it listed every cell (grid.cells, 0.14-0.3 s on 512 x 512) with no clock
    # check, before any engine of the portfolio or SAT could read its time limit.
    inst = random_instance(random.Random(f"bound-{seed}"), **SMALL)
    assert joint_state_bound(inst, robust=seed % 3) == (
        math.perm(len(inst.grid.cells), 3) * 5 ** (3 * (seed % 3)) * 2 ** 3)
    huge = Instance(Grid(512, 512, blocked={(x, 7) for x in range(500)}), [(0, 0), (9, 9)], [(9, 9), (0, 0)])
    assert joint_state_bound(huge) == math.perm(512 * 512 - 500, 2) * 4
    assert "cells" not in vars(huge.grid)  # the cached list of free cells was never built


def test_unknown_objective_is_refused():
    with pytest.raises(ValueError):
        joint_optimum(Instance(grid_from(".."), [(0, 0)], [(1, 0)]), "fuel")


@pytest.mark.parametrize("seed", range(12))
def test_array_search_matches_the_plain_search(seed):
    rng = random.Random(f"arrays-{seed}")
    inst = random_instance(rng, **SMALL)
    fast = joint_optimum(inst, "makespan")
    plain = joint_optimum(inst, "makespan", reference=True)
    # same order of discovery, so the same plan (the state counts differ: the array search
    # stops when the goal is generated, the plain one when it is taken from the queue)
    assert (fast.status, fast.plan) == (plain.status, plain.plan)
