"""Plan metrics and the plan file."""

from __future__ import annotations

import json

import pytest

from ozonav.errors import PlanError
from ozonav.plan import (cost, fuel, makespan, padded, plan_from_json, plan_to_json, position, read_plan,
                         sum_of_costs, trimmed, write_plan)


@pytest.mark.parametrize("path, expected", [
    ([(0, 0)], 0),
    ([(0, 0), (1, 0)], 1),
    ([(0, 0), (1, 0), (1, 0), (1, 0)], 1),                 # waits at the goal cost nothing
    ([(0, 0), (0, 0), (1, 0)], 2),                          # a wait on the way costs
    ([(1, 0), (0, 0), (1, 0), (1, 0)], 2),                  # leaving the goal and coming back
])
def test_cost_is_the_last_arrival_at_the_final_cell(path, expected):
    assert cost(path) == expected
    assert trimmed(path) == path[: expected + 1]


def test_metrics_of_a_plan():
    plan = [[(0, 0), (1, 0), (1, 0)], [(2, 0), (2, 1), (2, 1), (2, 0)], [(5, 5)]]
    assert sum_of_costs(plan) == 1 + 3 + 0 and makespan(plan) == 3 and fuel(plan) == 3
    assert makespan([]) == 0 and sum_of_costs([]) == 0


def test_position_stays_at_the_last_cell():
    path = [(0, 0), (1, 0)]
    assert [position(path, t) for t in range(4)] == [(0, 0), (1, 0), (1, 0), (1, 0)]


def test_padded_extends_with_waits():
    plan = [[(0, 0)], [(1, 0), (2, 0), (3, 0)]]
    assert padded(plan) == [[(0, 0)] * 3, [(1, 0), (2, 0), (3, 0)]]
    assert padded(plan, 4)[1] == [(1, 0), (2, 0), (3, 0), (3, 0)]
    assert plan == [[(0, 0)], [(1, 0), (2, 0), (3, 0)]]      # not changed in place


def test_plan_file_round_trip_one_agent_a_line(tmp_path):
    plan = [[(0, 0), (1, 0)], [(3, 2)]]
    write_plan(plan, tmp_path / "p.json")
    text = (tmp_path / "p.json").read_text()
    assert text.splitlines() == ['{"paths": [', '  [[0, 0], [1, 0]],', '  [[3, 2]]', ']}']
    assert read_plan(tmp_path / "p.json") == plan
    assert json.loads(text) == plan_to_json(plan)


@pytest.mark.parametrize("data, words", [
    ([], 'expected an object {"paths"'),
    ({"path": []}, 'expected an object {"paths"'),
    ({"paths": [[]]}, "agent 1: the path must be a non-empty list"),
    ({"paths": [[[0, 0]], "x"]}, "agent 2: the path must be a non-empty list"),
    ({"paths": [[[0, 0], [1]]]}, "agent 1, time 1: expected an [x, y] cell of two whole numbers, got [1]"),
    ({"paths": [[[0, 0.5]]]}, "got [0, 0.5]"),
    ({"paths": [[[True, 0]]]}, "got [true, 0]"),
    ({"paths": [[["0", 0]]]}, 'got ["0", 0]'),
])
def test_bad_plan_objects(data, words):
    with pytest.raises(PlanError) as caught:
        plan_from_json(data, source="p.json")
    assert str(caught.value).startswith("p.json: ") and words in str(caught.value)


def test_bad_plan_files(tmp_path):
    with pytest.raises(PlanError, match="missing.json: no such plan file"):
        read_plan(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text('{"paths": [\n  [[0, 0]],\n  [[1, 0]\n]}\n')
    with pytest.raises(PlanError, match=r"bad.json:4: not valid JSON"):
        read_plan(tmp_path / "bad.json")
