"""The SAT search's lower bounds never pass the optimum: checked on the exhaustive oracle's plans.

:mod:`ozonav.solvers.sat_bounds` claims, for *every* conflict-free plan, a sum-of-costs lower
bound and, per agent, a lower bound on the other agents' delays. An optimal plan of the joint
search is such a plan, so the claims are held against its delays; then SAT with the bounds must
find the oracle's optimum (classic and 1-robust), including on maps with doors and corridors,
where the cut-cell bound is what lifts the start.
"""

from __future__ import annotations

from functools import lru_cache

import pytest

from ozonav.grid import Grid, Instance
from ozonav.plan import cost
from ozonav.solvers.joint import joint_optimum
from ozonav.solvers.sat import sat
from ozonav.solvers.sat_bounds import PairBounds, _cuts, _schedule_delay
from ozonav.search import distance_table
from conftest import random_instance
from test_sat import TINY

# Rooms joined by one door cell, agents crossing it (cut cells); then random narrow maps.
DOORS = [Instance(Grid(5, 3, blocked={(2, 0), (2, 2)}), [(0, 0), (0, 2), (1, 1)], [(4, 0), (4, 2), (3, 1)],
                  name="door-3"),
         Instance(Grid(5, 3, blocked={(2, 0), (2, 2)}), [(0, 0), (4, 2), (1, 1)], [(4, 0), (0, 2), (3, 1)],
                  name="door-both-ways"),
         Instance(Grid(6, 2, blocked={(2, 1), (3, 1)}), [(0, 0), (0, 1), (1, 1)], [(5, 0), (5, 1), (4, 1)],
                  name="corridor-3")]
NARROW = [random_instance(400 + seed, width=5, height=3, agents=3, blocked=0.3, walls=0.1)
          for seed in (0, 1, 2, 4, 5, 6, 8)]
CASES = {inst.name: inst for inst in TINY[::2] + DOORS + NARROW}


@lru_cache(maxsize=None)
def optimum(name: str, robust: int):
    return joint_optimum(CASES[name], "soc", robust=robust)


def delays(instance: Instance, plan) -> list[int]:
    return [cost(path) - distance_table(instance.grid, g)[s]
            for path, s, g in zip(plan, instance.starts, instance.goals)]


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("robust", [0, 1])
def test_bounds_hold_for_an_optimal_plan_and_sat_finds_the_optimum(name, robust):
    instance, reference = CASES[name], optimum(name, robust)
    shortest = [distance_table(instance.grid, g).get(s) for s, g in zip(instance.starts, instance.goals)]
    result = sat(instance, objective="soc", robust=robust, time_limit=30)
    assert result.status == reference.status
    if not reference.solved:
        return
    bounds = PairBounds.of(instance, robust=robust, shortest=shortest)
    assert bounds.unsolvable is None
    late = delays(instance, reference.plan)
    assert bounds.extra <= sum(late)
    for i, others in enumerate(bounds.without):
        assert others <= sum(late) - late[i]
    for (i, j), w in bounds.weights.items():
        assert late[i] + late[j] >= w
    assert result.sum_of_costs == reference.sum_of_costs
    assert result.stats["lower_bound"] <= reference.sum_of_costs


def test_the_door_lifts_the_start_bound():
    door = DOORS[0]
    shortest = [distance_table(door.grid, g)[s] for s, g in zip(door.starts, door.goals)]
    assert (2, 1) in [v for v, _ in _cuts(door, 0, None)]
    classic, robust = (PairBounds.of(door, robust=k, shortest=shortest).extra for k in (0, 1))
    assert robust > classic > 0
    assert robust <= sum(delays(door, optimum(door.name, 1).plan))


def test_schedule_delay_lets_agents_through_in_release_order():
    assert _schedule_delay([], 0) == 0
    assert _schedule_delay([3, 3, 3], 0) == 0 + 1 + 2
    assert _schedule_delay([5, 0, 1], 1) == 0 + 1 + 0   # 0, 2 (released 1), 5
    assert _schedule_delay([4, 4], 2) == 3


def test_an_unsolvable_pair_proves_the_instance_unsolvable():
    line = Instance(Grid(4, 1), [(0, 0), (3, 0), (1, 0)], [(3, 0), (0, 0), (1, 0)])
    result = sat(line, objective="soc", time_limit=10)
    assert result.status.value == "unsolvable"
