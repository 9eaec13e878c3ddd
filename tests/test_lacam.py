"""LaCAM*: complete (it proves unsolvable what the joint search proves unsolvable), anytime, and every
plan it returns passes the plan validator; checked against the exhaustive joint search."""

from __future__ import annotations

import random

import pytest

from ozonav import maps
from ozonav.errors import ArgumentValueError
from ozonav.formats import read_movingai
from ozonav.grid import Grid, Instance
from ozonav.solvers import solve
from ozonav.solvers.joint import joint_optimum
from ozonav.solvers.lacam import lacam
from ozonav.sweep import random_agents
from ozonav.validate import plan_findings

RANDOM_MAP = maps.folder() / "movingai" / "random-32-32-10.map"


def tiny_instances(count: int, seed: int):
    """Random instances of 1-3 agents on maps of 4-12 cells, some unsolvable (unreachable goals included)."""
    rng = random.Random(seed)
    for _ in range(count):
        w, h = rng.choice([(2, 2), (3, 2), (4, 2), (3, 3), (4, 3)])
        cells = [(x, y) for x in range(w) for y in range(h)]
        blocked = set(rng.sample(cells, rng.randint(0, 2)))
        free = [c for c in cells if c not in blocked]
        k = rng.randint(1, min(3, len(free) - 1))
        yield Instance(Grid(w, h, blocked=blocked), rng.sample(free, k), rng.sample(free, k))


def test_agrees_with_the_joint_search_and_every_plan_is_valid():
    solved = unsolvable = proven = 0
    for n, inst in enumerate(tiny_instances(70, seed=3)):
        truth = joint_optimum(inst)
        r = lacam(inst, seed=n)
        assert r.status == truth.status, (inst, r.reason, truth.reason)
        if not r.solved:
            unsolvable += 1
            continue
        solved += 1
        assert plan_findings(inst, r.plan) == [], inst
        assert r.sum_of_costs >= truth.sum_of_costs
        # The proven optimal sum of loss is a lower bound of the optimal sum of costs ...
        assert r.stats["lower_bound"] <= truth.sum_of_costs
        if r.stats["proven_optimal"]:  # ... and equal to it when the plan's sum of costs meets it
            proven += 1
            assert r.sum_of_costs == truth.sum_of_costs
    assert unsolvable >= 5 and solved >= 40 and proven >= 0.8 * solved, (solved, unsolvable, proven)


def test_proves_unsolvable_beyond_the_structural_arguments():
    # Four agents fill a 2x2 square: they can only rotate together, never exchange two of them.
    # No corridor, no unreachable goal: only the exhausted search proves it.
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    inst = Instance(Grid(2, 2), square, [square[1], square[0], square[2], square[3]])
    r = lacam(inst)
    assert r.status.value == "unsolvable" and "explored all 4 reachable configurations" in r.reason
    rotated = Instance(Grid(2, 2), square, square[1:] + square[:1])
    assert lacam(rotated).sum_of_costs == 4


def test_solves_where_pibt_alone_circles():
    # PIBT never parks an agent in the pocket of this corridor (notebook 05b); LaCAM searches on.
    corridor = maps.load("narrow_corridor")
    r = lacam(corridor, time_limit=5)
    assert r.solved and plan_findings(corridor, r.plan) == []


def test_anytime_improves_on_the_first_plan_and_honours_the_limit():
    inst = random_agents(read_movingai(RANDOM_MAP).grid, 60, seed=5)
    first = lacam(inst, anytime=False, seed=1)
    assert first.solved and plan_findings(inst, first.plan) == []
    best = lacam(inst, time_limit=1.0, seed=1)
    assert best.solved and plan_findings(inst, best.plan) == []
    assert best.stats["first_sum_of_costs"] == first.sum_of_costs  # the same search up to its first plan
    assert best.sum_of_costs <= first.sum_of_costs and not best.stats["proven_optimal"]
    assert best.runtime_s <= 1.0 * 1.1 + 0.5


def test_the_command_line_engine_returns_the_first_plan_unless_asked_to_keep_improving():
    # `ozonav solve --solver lacam` (issue 25): LaCAM's first plan, not the whole --time-limit
    # spent improving it; `--anytime` is LaCAM* (improves on this instance's first plan).
    inst = random_agents(read_movingai(RANDOM_MAP).grid, 60, seed=5)
    first = lacam(inst, anytime=False)
    assert solve(inst, solver="lacam", time_limit=30).plan == first.plan
    improved = solve(inst, solver="lacam", anytime=True, time_limit=1.0)
    assert improved.sum_of_costs < first.sum_of_costs == improved.stats["first_sum_of_costs"]
    with pytest.raises(ArgumentValueError, match="anytime: a switch of lacam"):
        solve(inst, solver="eecbs", anytime=True)


def test_same_seed_same_plan_and_limits():
    inst = random_agents(read_movingai(RANDOM_MAP).grid, 30, seed=2)
    assert lacam(inst, anytime=False, seed=4).plan == lacam(inst, anytime=False, seed=4).plan
    stopped = lacam(Instance(Grid(4, 4), [(0, 0), (3, 3)], [(3, 3), (0, 0)]), node_limit=3)
    assert stopped.solved or stopped.status.value == "limit"
    with pytest.raises(ArgumentValueError, match="robust=0"):
        lacam(inst, robust=1)
    assert solve(inst, solver="lacam", time_limit=0.5).solver == "lacam"
