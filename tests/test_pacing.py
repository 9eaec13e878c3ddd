"""Per-robot clocks (ozonav.pacing): a line waits for its robot and for the robots it depends on."""

from __future__ import annotations

import pytest

from ozonav import maps
from ozonav.closedloop import Controller
from ozonav.errors import ArgumentValueError
from ozonav.pacing import Pacer, progress_along
from ozonav.sim.loop import CALM, Perturbation, run_loop

CROSS = [[(0, 0), (1, 0), (2, 0)], [(1, 1), (1, 1), (1, 0), (1, 1)]]   # robot 2 enters (1, 0) after robot 1


def at(cell, f=0.0, to=None):
    """A position in tiles: ``f`` of the way from ``cell``'s middle towards ``to``."""
    to = to or cell
    return (cell[0] + 0.5 + f * (to[0] - cell[0]), cell[1] + 0.5 + f * (to[1] - cell[1]))


def test_a_stalled_robots_line_head_waits_within_the_distance():
    p = Pacer(CROSS, distance=0.6)
    p.observe([at((0, 0)), at((1, 1))])
    assert p.hold(0, 0.6) is None and p.hold(0, 0.7) == "pacing"
    p.observe([at((0, 0), 0.5, (1, 0)), at((1, 1))])          # it moved on: so may its head
    assert p.hold(0, 1.1) is None


def test_a_dependant_waits_short_of_the_cell_until_the_robot_ahead_has_left():
    p = Pacer(CROSS, clearance=0.85)
    p.observe([at((0, 0)), at((1, 1))])
    assert p.hold(1, 1.1) is None                                # 0.1 of its move: still far
    assert p.hold(1, 1.3) == "waits for robot 1 to leave (1, 0)"  # robot 1 not there yet
    p.observe([at((0, 0), 0.5, (1, 0)), at((1, 1))])
    p.observe([at((1, 0)), at((1, 1))])                         # in the cell: still in the way
    assert p.hold(1, 1.3) is not None
    p.observe([at((1, 0), 0.8, (2, 0)), at((1, 1))])            # (nearly) in its next cell: gone
    assert p.hold(1, 1.5) is None


def test_a_robot_lost_from_view_holds_itself_and_exactly_its_dependants():
    plan = CROSS + [[(0, 3), (1, 3), (2, 3)]]                    # robot 3 far from both
    p = Pacer(plan, lost_after=2)
    for _ in range(2):
        p.observe([None, at((1, 1)), at((0, 3))])                # robot 1 vanishes at its start
    assert p.lost == ((0, (0, 0), "not seen for 2 frames"),)
    assert p.hold(0, 0.1) == "lost"
    assert p.hold(2, 0.5) is None                                # the others go on,
    assert p.hold(1, 1.1) is None                                # robot 2 up to short of (1, 0)
    assert p.hold(1, 1.3) == "waits for robot 1 to leave (1, 0)"
    p.observe([at((0, 0)), at((1, 1)), at((0, 3))])              # put back where it was: resumes
    assert p.lost == () and p.hold(0, 0.1) is None


def test_robots_rotating_in_one_step_turn_in_step():
    plan = [[(0, 0), (1, 0)], [(1, 0), (1, 1)], [(1, 1), (0, 1)], [(0, 1), (0, 0)]]
    p = Pacer(plan)
    assert p.waits == {}                                         # the cycle's edges are not gated
    p.observe([at(path[0]) for path in plan])
    p.ran([0.3, 0.0, 0.0, 0.0])                                  # robot 1's clock ran ahead
    assert p.hold(0, 0.4) == "turns with robot 2" and p.hold(1, 0.1) is None


def test_a_uturn_code_waits_for_its_robot_and_is_never_cut():
    plan = [[(0, 0), (1, 0), (1, 0), (1, 0), (0, 0)]]
    p = Pacer(plan, code_steps=0.74)
    p.observe([at((0, 0), 0.5, (1, 0))])
    p.ran([0.9])
    assert p.hold(0, 1.05) == "waits to arrive for its U-turn code"
    p.observe([at((0, 0), 0.8, (1, 0))])
    assert p.hold(0, 1.05) is None
    p.ran([1.2])
    p.observe([None])
    p.observe([None])
    p.observe([None])                                            # lost half way through the code
    assert p.hold(0, 1.3) is None and p.hold(0, 1.8) is None  # the code runs to its end
    p.ran([1.8])
    assert p.hold(0, 1.9) == "lost"


def test_progress_is_not_read_backwards_on_a_path_that_goes_back():
    points = [(0, 0), (1, 0), (1, 1), (1, 0)]                    # down to (1, 1) and back up
    x, y = at((1, 1), 0.6, (1, 0))
    assert progress_along(points, 2.0, x, y) == pytest.approx(2.6)
    c = Controller([[(0, 0), (1, 0), (1, 1), (1, 0)]])
    c.progress[0] = 2.0
    assert c.progress_of(0, x, y) == pytest.approx(2.6)


def test_bad_settings_are_one_clear_error():
    with pytest.raises(ArgumentValueError, match="distance must be"):
        Pacer(CROSS, distance=0)
    with pytest.raises(ArgumentValueError, match="lost_after"):
        Pacer(CROSS, lost_after=0)
    with pytest.raises(ArgumentValueError, match="seen has 1 entries for 2 robots"):
        Pacer(CROSS).observe([None])


def test_paced_runs_finish_where_open_loop_fails_and_cost_nothing_calm():
    instance, plan = maps.experiment("ordering")
    runs = [(run_loop(plan, closed=False, perturbation=Perturbation(), seed=[0, k]),
             run_loop(plan, closed=True, perturbation=Perturbation(), seed=[0, k], pace=Pacer(plan, curved=False)))
            for k in range(6)]
    assert sum(o.outcome == "ok" for o, _ in runs) <= 2
    assert all(c.outcome == "ok" for _, c in runs)
    calm = run_loop(plan, closed=True, perturbation=CALM, seed=0, pace=Pacer(plan, curved=False))
    assert calm.outcome == "ok"
