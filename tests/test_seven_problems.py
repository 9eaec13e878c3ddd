"""The seven problems of thesis chapter 4 on the *default* virtual robot (calibrated noise, seeded).

``tests/test_sim_problems.py`` shows each problem with ideal robots; here the robot is the one the
course ships (``noise="default"``, the default :class:`~ozonav.sim.body.RobotSpec`), as a student
meets it: on the version before the fix the problem's failure class dominates, with the fix it
is gone or rare. Where that cannot hold on this robot, the test pins what the notebooks say
instead (notebook 07: the kiss; the U-turn code of version 2 is read, but this robot mostly loses
the pocket's curves first, which version 3's colours fix; the wait on a turn is tested on version
3, the guide with the program).
"""

from ozonav.display.config import DisplayConfig
from ozonav.grid import Grid, Instance
from ozonav.sim.failures import cell_of
from ozonav.sim.run import simulate

CFG = DisplayConfig()

RUNS = 4


def runs(inst, plan, version, seed=0):
    return simulate(inst, plan, version=version, runs=RUNS, seed=seed, noise="default")


def test_random_direction_version_0_then_fixed_by_the_segments_of_version_1():
    inst = Instance(Grid(5, 3), starts=[(0, 1), (2, 0)], goals=[(4, 1), (2, 2)])
    plan = [[(0, 1), (1, 1), (2, 1), (3, 1), (4, 1)], [(2, 0), (2, 0), (2, 0), (2, 0), (2, 1), (2, 2)]]
    v0 = runs(inst, plan, 0)
    assert v0.classes["wrong_way"] >= 2 and v0.failures >= RUNS // 2
    assert runs(inst, plan, 1).successes == RUNS


def test_no_wait_version_0_then_fixed_by_version_1():
    inst = Instance(Grid(3, 3), starts=[(0, 1), (1, 0)], goals=[(2, 1), (1, 2)])
    plan = [[(0, 1), (0, 1), (0, 1), (1, 1), (2, 1)], [(1, 0), (1, 1), (1, 2)]]
    assert runs(inst, plan, 0).classes["SC"] == RUNS
    assert runs(inst, plan, 1).successes == RUNS


ZIGZAG = Instance(Grid(5, 4), starts=[(0, 0), (0, 3)], goals=[(3, 2), (4, 3)])
ZIGZAG_PLAN = [[(0, 0), (1, 0), (1, 1), (2, 1), (2, 2), (3, 2)], [(0, 3), (1, 3), (2, 3), (3, 3), (4, 3)]]


def test_desynchronization_version_1_then_fixed_by_the_colours_of_version_3():
    v1 = runs(ZIGZAG, ZIGZAG_PLAN, 1)
    assert v1.classes["lost_line"] == RUNS and {r.failure.robot for r in v1.results} == {0}
    assert runs(ZIGZAG, ZIGZAG_PLAN, 3).successes == RUNS


def test_kiss_does_not_happen_on_the_default_robot_as_notebook_07_says():
    # It runs on 6 mm after a line end (RobotSpec.coast_mm), so on version 1, whose lines end in
    # the tile middle, it stops about there, 50 mm from the robot in the next tile: no touch.
    inst = Instance(Grid(4, 1), starts=[(0, 0), (3, 0)], goals=[(1, 0), (2, 0)])
    plan = [[(0, 0), (1, 0)], [(3, 0), (2, 0)]]
    v1 = runs(inst, plan, 1)
    assert v1.successes == RUNS and not any(r.contacts for r in v1.results)


WAIT_ON_TURN = Instance(Grid(2, 2), starts=[(0, 0)], goals=[(1, 1)])
WAIT_ON_TURN_PLAN = [[(0, 0), (1, 0), (1, 0), (1, 1)]]


def test_wait_on_a_turn_version_1_then_the_guide_with_the_program_of_version_3():
    assert runs(WAIT_ON_TURN, WAIT_ON_TURN_PLAN, 1).classes["WoT"] == RUNS
    v3 = runs(WAIT_ON_TURN, WAIT_ON_TURN_PLAN, 3)
    assert v3.successes >= RUNS - 1 and v3.classes["WoT"] <= 1


POCKET = Instance(Grid(4, 2, blocked={(0, 1), (2, 1), (3, 1)}), starts=[(0, 0), (3, 0)], goals=[(3, 0), (0, 0)])
POCKET_PLAN = [[(0, 0), (1, 0), (1, 1), (1, 1), (1, 0), (2, 0), (3, 0)], [(3, 0), (3, 0), (2, 0), (1, 0), (0, 0)]]


def turned_in_the_pocket(run) -> bool:
    return any(e.kind == "uturn" and cell_of(e.x, e.y, CFG.tile_mm) == (1, 1) for e in run.events[0])


def test_no_u_turn_version_1_then_the_code_with_the_colours_of_version_3():
    v1 = runs(POCKET, POCKET_PLAN, 1)
    assert v1.successes == 0 and not any(turned_in_the_pocket(r) for r in v1.results)
    # Version 2 shows the code, but this robot, at one speed, mostly loses the pocket's curves
    # first (EC: the curve following problem, which version 3 fixes).
    assert runs(POCKET, POCKET_PLAN, 2).classes["EC"] >= RUNS // 2
    v3 = runs(POCKET, POCKET_PLAN, 3)
    assert v3.successes >= RUNS - 1 and all(turned_in_the_pocket(r) for r in v3.results)


def test_curve_following_version_2_then_fixed_by_blue_curves_in_version_3():
    inst = Instance(Grid(3, 3), starts=[(0, 0)], goals=[(2, 2)])
    plan = [[(0, 0), (1, 0), (1, 1), (2, 1), (2, 2)]]
    # (all of them on version 2 before the curves ended square at the head as the prototype's do)
    assert runs(inst, plan, 2).classes["EC"] >= RUNS - 1
    assert runs(inst, plan, 3).successes == RUNS


def test_the_margin_at_a_wait_on_a_turn_that_the_calibration_names():
    # ozonav.sim.calibration: after the prototype's guide the robot parks 12-13 mm beside its next
    # line; an ideal one turns 3 degrees past the 74-degree stroke and its outermost line sensor
    # reaches just under 1 mm into that line (x = 75 +- 2.5); noisy ones turn further and miss it.
    import math
    from ozonav.sim.body import RobotSpec
    from ozonav.sim.run import run_once
    r = run_once(WAIT_ON_TURN, WAIT_ON_TURN_PLAN, version=3, noise="none", record=True)
    end = next(e for e in r.events[0] if e.kind == "line end")
    k = next(i for i, t in enumerate(r.times) if t > end.t + 0.5)
    x, y, heading = r.poses[k, 0]
    reach = RobotSpec().sensor_points(x, y, heading)[:-1, 0].max() - (75 - CFG.line_mm / 2)
    assert r.outcome == "success" and 73 < math.degrees(heading) < 80 and 0 < reach < 1.5
    assert 11.5 < 75 - x < 13.5
