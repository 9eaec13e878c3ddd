"""Limits of the CBS engines: time limits honoured in every phase on large maps, memory refused up front.

The bounds asserted are generous (the machine is shared); exact figures are in ``make bench``.
"""

from __future__ import annotations

import math
import random
import time

import pytest

from ozonav.errors import LimitError
from ozonav.grid import Grid, Instance
from ozonav.solvers.cbs import cbs
from ozonav.solvers.cbs_fast import cbs_fast
from ozonav.solvers.joint import joint_optimum

#: Slack over the issue's bound (T + 10 % + 0.5 s) for a loaded machine.
SLACK_S = 3.0


def _open(side: int, k: int, seed: int = 0) -> Instance:
    rng = random.Random(seed)
    cells = rng.sample(range(side * side), 2 * k)
    as_cell = [(c % side, c // side) for c in cells]
    return Instance(Grid(side, side), as_cell[:k], as_cell[k:])


def _within(limit: float, run) -> object:
    began = time.perf_counter()
    result = run()
    assert time.perf_counter() - began <= limit * 1.1 + 0.5 + SLACK_S
    return result


@pytest.mark.parametrize("side, agents, limit", [(512, 50, 0.0), (512, 200, 1.0), (1000, 2, 1.0)])
def test_cbs_fast_returns_at_its_time_limit_on_large_maps(side, agents, limit):
    # Two agents on 1000 x 1000 need two full distance tables (seconds); one alone needs none.
    inst = _open(side, agents)
    r = _within(limit, lambda: cbs_fast(inst, time_limit=limit))
    assert r.status.value == "limit" and "time limit" in r.reason


def test_one_agent_on_the_largest_map_needs_no_map_wide_set_up():
    # Its set-up is proportionate to one shortest path: solved far inside a limit that two
    # agents' distance tables overrun (the test above).
    r = _within(10.0, lambda: cbs_fast(_open(1000, 1), time_limit=10.0))
    assert r.solved and r.stats["nodes_expanded"] == 0


@pytest.mark.parametrize("side, agents, limit", [(512, 50, 0.0), (512, 50, 1.0), (1000, 1, 1.0)])
def test_plain_cbs_returns_at_its_time_limit_on_large_maps(side, agents, limit):
    # Preparing the map's neighbour table and the distance tables takes seconds at this size:
    # the clock is read once a row and once a BFS layer (the structural check used to take ~20 s).
    inst = _open(side, agents)
    r = _within(limit, lambda: cbs(inst, time_limit=limit))
    assert r.status.value == "limit" and "time limit" in r.reason


def test_plain_cbs_and_joint_search_return_at_their_time_limit():
    inst = _open(64, 40)
    assert _within(0.0, lambda: cbs(inst, time_limit=0)).status.value == "limit"
    crowded = _open(6, 6, seed=2)
    r = _within(0.5, lambda: joint_optimum(crowded, time_limit=0.5, max_states=10**9))
    assert r.status.value in ("limit", "solved")


def test_distance_tables_over_the_memory_budget_are_refused_before_any_work():
    inst = _open(512, 10_000)
    began = time.perf_counter()
    for solver in (cbs_fast, cbs):
        with pytest.raises(LimitError, match="memory budget") as info:
            solver(inst, time_limit=60)
        assert "GB" in str(info.value)
    assert time.perf_counter() - began < 2 + SLACK_S


@pytest.mark.parametrize("bad, error", [(math.nan, ValueError), (-1.0, ValueError), ("10", TypeError),
                                        (True, TypeError)])
def test_time_limit_must_be_a_number_of_seconds(bad, error):
    inst = Instance(Grid(2, 1), [(0, 0)], [(1, 0)])
    for solver in (cbs_fast, cbs, joint_optimum):
        with pytest.raises(error, match="time_limit"):
            solver(inst, time_limit=bad)
