"""Each thesis failure class (Table 5.3) produced on a constructed case, and told apart.

Every case runs the final display (version 3) with one imperfection switched fully on, so that
the class comes from that imperfection and nothing else; the same case with an ideal robot
succeeds. (Classes the early display versions cause are in test_sim_problems.py.)
"""

import pytest

from ozonav.grid import Grid, Instance
from ozonav.sim.failures import Failure
from ozonav.sim.noise import Noise
from ozonav.sim.robot import RobotSpec
from ozonav.sim.run import simulate

# A robot drives three tiles straight on and turns right into a column.
HOOK = Instance(Grid(4, 3), starts=[(0, 0)], goals=[(3, 2)])
HOOK_PLAN = [[(0, 0), (1, 0), (2, 0), (3, 0), (3, 1), (3, 2)]]
# It parks on a turn tile (a wait on a turn) and goes on round the corner.
WAIT_ON_TURN = Instance(Grid(2, 2), starts=[(0, 0)], goals=[(1, 1)])
WAIT_ON_TURN_PLAN = [[(0, 0), (1, 0), (1, 0), (1, 1)]]
# Robot 1 waits in a pocket while robot 2 passes, then makes a U-turn on the U-turn code.
POCKET = Instance(Grid(4, 2, blocked={(0, 1), (2, 1), (3, 1)}), starts=[(0, 0), (3, 0)], goals=[(3, 0), (0, 0)])
POCKET_PLAN = [[(0, 0), (1, 0), (1, 1), (1, 1), (1, 0), (2, 0), (3, 0)], [(3, 0), (3, 0), (2, 0), (1, 0), (0, 0)]]
# Two robots drive towards each other and stop face to face on neighbouring tiles (in version 1,
# whose lines end at the middle, robots that coast 15 mm as in thesis 4.2.2.2 touch).
COASTING = RobotSpec(coast_mm=15)
KISS = Instance(Grid(4, 1), starts=[(0, 0), (3, 0)], goals=[(1, 0), (2, 0)])
KISS_PLAN = [[(0, 0), (1, 0)], [(3, 0), (2, 0)]]
# Robot 1 turns a corner down the middle column; robot 2 crosses the middle row after it.
CROSS = Instance(Grid(3, 3), starts=[(0, 0), (2, 1)], goals=[(1, 2), (0, 1)])
CROSS_PLAN = [[(0, 0), (1, 0), (1, 1), (1, 2)], [(2, 1), (2, 1), (2, 1), (2, 1), (2, 1), (1, 1), (0, 1)]]


def failure(instance, plan, version=3, **options):
    result = simulate(instance, plan, version=version, runs=1, seed=0, **options).results[0]
    return result.failure, result


@pytest.mark.parametrize("instance, plan", [(HOOK, HOOK_PLAN), (WAIT_ON_TURN, WAIT_ON_TURN_PLAN),
                                            (POCKET, POCKET_PLAN), (CROSS, CROSS_PLAN)])
def test_the_cases_succeed_with_an_ideal_robot(instance, plan):
    assert simulate(instance, plan, noise="none").successes == 1
    assert simulate(instance, plan, noise="none", spec=RobotSpec(push_s=0.5)).successes == 1


def test_missed_intersection_before_a_turn():
    # Missing every bar, the robot never takes its speed from the line: thesis MI.
    f, result = failure(HOOK, HOOK_PLAN, noise=Noise(miss_p=1.0))
    assert f.kind == "MI" and any(e.kind == "missed" for e in result.events[0])


def test_exit_from_a_curve():
    f, result = failure(HOOK, HOOK_PLAN, noise=Noise(curve_exit_p=1.0))
    assert f.kind == "EC" and f.cell in {(3, 0), (3, 1)}
    assert [e.kind for e in result.events[0]].count("curve exit") == 1


def test_wait_on_a_turn_line_end_not_recognised():
    # At the end of the guiding line the robot does not see a line end and turns round: it fails
    # there. (Turning round twice, back and forth along the guide, leaves it facing its next line.)
    runs = simulate(WAIT_ON_TURN, WAIT_ON_TURN_PLAN, runs=8, seed=0, noise=Noise(guide_end_p=0.5)).results
    once = [r for r in runs if [e.kind for e in r.events[0]].count("uturn") == 1]
    assert once and all(r.failure.kind == "WoT" and r.failure.cell == (1, 0) for r in once)
    assert all(any(dict(e.info).get("seen") for e in r.events[0] if e.kind == "line end") for r in once)


def test_color_code_not_read():
    # The firmware stops looking for a flashing code as soon as it stands: no U-turn.
    f, _ = failure(POCKET, POCKET_PLAN, noise=Noise(code_window_s=0.0))
    assert (f.kind, f.robot, f.cell) == ("CC", 0, (1, 1)) and "turned 0 times" in f.why


def test_a_touch_is_harmless_a_lifted_wheel_is_a_severe_collision():
    _, touch = failure(KISS, KISS_PLAN, version=1, noise="none", spec=COASTING)
    assert touch.outcome == "success" and touch.touches == 1
    f, lifted = failure(KISS, KISS_PLAN, version=1, noise=Noise(lift_p=1.0), spec=COASTING)
    assert f.kind == "SC" and lifted.contacts[0].severe and lifted.contacts[0].lifted and "lifted" in f.why


def test_a_robot_lost_on_a_curve_failed_first_whatever_it_caused_later():
    # Robot 1 leaves the corner off its line and stands in the middle; robot 2, crossing later,
    # runs into it and loses its own line. The run failed first at the curve: EC, not robot 2.
    f, result = failure(CROSS, CROSS_PLAN, noise=Noise(curve_exit_p=1.0), spec=RobotSpec(push_s=0.5))
    assert result.contacts and all(c.robots == (0, 1) for c in result.contacts)
    assert (f.kind, f.robot) == ("EC", 0) and f.time < result.contacts[0].t


def test_a_head_on_collision_of_robots_on_time_is_severe():
    # Robots swapping places through each other (an invalid plan) meet head on.
    inst = Instance(Grid(4, 1), starts=[(0, 0), (3, 0)], goals=[(3, 0), (0, 0)])
    f, result = failure(inst, [[(0, 0), (1, 0), (2, 0), (3, 0)], [(3, 0), (2, 0), (1, 0), (0, 0)]], noise="none")
    assert f.kind == "SC" and "head on" in f.why and result.contacts[0].severe


def test_a_robot_that_drove_did_see_a_line():
    # Version 1 desynchronizes a robot that pivots at sharp corners: it drove, then lost its line.
    inst = Instance(Grid(5, 4), starts=[(0, 0)], goals=[(3, 2)])
    f, result = failure(inst, [[(0, 0), (1, 0), (1, 1), (2, 1), (2, 2), (3, 2)]], version=1, noise="none")
    assert f.kind == "lost_line" and f.why == "lost the line" and f.cell != (0, 0)


# Two tiles straight on, then down a staircase through three curves in a row (as the rotation's
# robots and, with four, the roundabout's go).
STAIRS = Instance(Grid(4, 4), starts=[(0, 0)], goals=[(3, 3)])
STAIRS_PLAN = [[(0, 0), (1, 0), (2, 0), (2, 1), (3, 1), (3, 2), (3, 3)]]


@pytest.mark.parametrize("instance, plan, curves", [(STAIRS, STAIRS_PLAN, 3), (HOOK, HOOK_PLAN, 1)])
def test_a_missed_blue_bar_is_fatal_where_the_robot_catches_its_head_in_a_run_of_curves(monkeypatch, instance, plan,
                                                                                           curves):
    # Thesis 5.2: a missed intersection "almost always" fails the run when the robot should have
    # slowed down before a turn. The robot misses only a blue bar met at the black speed (the one
    # before the turn: the robot rides in the black middle of its segment) and enters the
    # curves at the black speed: through three curves it catches its segment's head, and unless it
    # takes the line up again as the head moves on (Noise.oblique_end_p) it is lost; through one
    # curve it does not get that far.
    from ozonav.sim import following
    from ozonav.sim.sensing import COLORS
    monkeypatch.setattr(following.LineFollowingMixin, "_miss_chance",
                        lambda robot: 1.0 if COLORS[robot.color] == "blue" and round(robot.speed) == 30 else 0.0)
    f, result = failure(instance, plan, noise=Noise(miss_p=1e-9, oblique_end_p=1.0))
    kinds = [e.kind for e in result.events[0]]
    assert kinds.count("missed") >= 1
    caught = [e for e in result.events[0] if "caught its head" in str(dict(e.info).get("seen", ""))]
    if curves == 3:
        assert f.kind == "MI" and caught
        # Without oblique_end_p it took the line up again on the display before version 3 was
        # made the prototype's; on the faithful one it meets the first bar after the curves, 11 mm
        # into the straight tile, still turning, and follows the bar (29 mm long) off its path.
        again = failure(instance, plan, noise=Noise(miss_p=1e-9))[0]
        assert again is not None and again.kind == "EC" and again.cell == (3, 2)
    else:
        assert f is None and not caught


def test_a_failure_prints_its_robot_counted_from_1_like_the_reason():
    f = Failure("SC", 0, (3, 1), 7.62, "robots 1 and 3 pushed into each other (head on)")
    assert str(f) == "SC: robot 1 at (3, 1) after 7.62 s: robots 1 and 3 pushed into each other (head on)"
    assert str(Failure("lost_line", 2, (0, 0), 1.0)) == "lost_line: robot 3 at (0, 0) after 1.00 s"
