"""Maneuver counts (thesis Table 5.2 and more) on hand-made plans."""

import pytest

from ozonav.maneuvers import (Counts, agent_counts, is_oscillation, is_turn, is_uturn_wait, is_wait_on_turn,
                              maneuver_report, visits)


def test_visits_merge_waits_and_drop_goal_waits():
    vs = visits([(0, 0), (0, 0), (1, 0), (1, 0), (1, 1), (1, 1), (1, 1)])
    assert [(v.cell, v.arrive, v.leave, v.came, v.goes) for v in vs] == [
        ((0, 0), 0, 1, None, (1, 0)),
        ((1, 0), 2, 3, (1, 0), (0, 1)),
        ((1, 1), 4, None, (0, 1), None),
    ]
    assert vs[0].waits and vs[1].waits and not vs[2].waits
    assert vs[0].is_first and vs[2].is_last


def test_single_cell_path_is_one_last_visit():
    (v,) = visits([(3, 2), (3, 2)])
    assert v.is_first and v.is_last and not v.waits


@pytest.mark.parametrize("path, turn, uturn, wot, osc", [
    ([(0, 0), (1, 0), (1, 1)], 1, 0, 0, 0),                      # right then down, no wait: a turn
    ([(0, 0), (1, 0), (2, 0)], 0, 0, 0, 0),                      # straight
    ([(0, 0), (1, 0), (1, 0), (1, 1)], 0, 0, 1, 0),              # waits where it turns
    ([(0, 0), (1, 0), (1, 0), (1, 0), (0, 0)], 0, 1, 0, 0),      # waits, leaves the way it came
    ([(0, 0), (1, 0), (0, 0)], 0, 0, 0, 1),                      # A -> B -> A: oscillation
    ([(0, 0), (1, 0), (1, 0), (2, 0)], 0, 0, 0, 0),              # a stop on a straight line
    ([(0, 0), (0, 0), (0, 1)], 0, 0, 0, 0),                      # waiting at the start is no maneuver
])
def test_predicates_on_one_middle_visit(path, turn, uturn, wot, osc):
    middle = [v for v in visits(path) if not v.is_first and not v.is_last]
    assert sum(map(is_turn, middle)) == turn
    assert sum(map(is_uturn_wait, middle)) == uturn
    assert sum(map(is_wait_on_turn, middle)) == wot
    assert sum(map(is_oscillation, middle)) == osc


def test_agent_counts_of_a_corridor_swap():
    # Thesis Figure 4.11: agent 1 parks in the pocket (2, 0), waits, and comes back out (a U-turn).
    plan = [
        [(0, 1), (1, 1), (2, 1), (2, 0), (2, 0), (2, 1), (3, 1), (4, 1)],
        [(4, 1), (3, 1), (3, 1), (3, 1), (2, 1), (1, 1), (0, 1)],
    ]
    a, b = agent_counts(plan, 0), agent_counts(plan, 1)
    # Agent 1 turns into the pocket and turns again coming out; both without waiting.
    assert (a.turns, a.color_codes, a.waits_on_turn, a.oscillations) == (2, 1, 0, 0)
    assert (b.turns, b.color_codes, b.waits_on_turn, b.oscillations) == (0, 0, 0, 0)
    assert a.makespan == a.sum_of_costs == 7 and b.sum_of_costs == 6
    # Agent 1 comes back into (2, 1) at t=5, just after agent 2 left it for (1, 1): following.
    assert a.following == 1 and b.following == 0


def test_following_moves_count_entering_a_cell_just_left():
    # Two agents in a row moving right: agent 2 enters each cell agent 1 has just left.
    plan = [[(1, 0), (2, 0), (3, 0)], [(0, 0), (1, 0), (2, 0)]]
    assert agent_counts(plan, 1).following == 2
    assert agent_counts(plan, 0).following == 0
    # With a gap of one step it is no following move.
    plan = [[(2, 0), (3, 0), (4, 0)], [(0, 0), (1, 0), (2, 0)]]
    assert agent_counts(plan, 1).following == 0


def test_report_totals_and_json_keys():
    plan = [[(0, 0), (1, 0), (1, 1), (1, 1), (1, 0), (2, 0)], [(3, 0), (3, 0), (3, 0)],
            [(0, 2), (1, 2), (1, 2), (2, 2), (2, 2), (2, 1)]]
    report = maneuver_report(plan)
    assert report.total == Counts(turns=2, color_codes=1, waits_on_turn=1, oscillations=0, following=0,
                                  makespan=5, sum_of_costs=10)
    data = report.to_json()
    keys = {"turns", "color_codes", "waits_on_turn", "oscillations", "following", "makespan", "sum_of_costs"}
    assert set(data) == {"total", "agents"} and set(data["total"]) == keys
    assert [a["sum_of_costs"] for a in data["agents"]] == [5, 0, 5]
    assert all(set(a) == keys for a in data["agents"])


def test_empty_plan_report():
    assert maneuver_report([]).total.makespan == 0
