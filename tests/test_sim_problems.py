"""Every ESO-Nav problem of thesis chapter 4, reproduced by virtual Ozobots on a tiny map.

For each problem the display version that lacks the fix fails for that reason, and the final
version (3, with the thesis robot program) succeeds. Runs use ``noise="none"`` unless the problem
is itself random (the robots' choice at intersections, the placement without arrows), so each
assertion is about the display and the robot, not luck; seeds make the random ones reproducible.
"""


from ozonav.grid import Grid, Instance
from ozonav.sim.noise import Noise
from ozonav.sim.robot import RobotSpec
from ozonav.sim.run import simulate

CORRIDOR = Instance(Grid(4, 1), starts=[(0, 0)], goals=[(3, 0)])


def outcomes(experiment):
    return [(r.failure.kind, r.failure.robot) if r.failure else "success" for r in experiment.results]


def test_initial_orientation_without_the_preview_arrows():
    plan = [[(0, 0), (1, 0), (2, 0), (3, 0)]]
    free = simulate(CORRIDOR, plan, runs=12, seed=1, noise="none", arrows=False)
    placed_right = [abs(r.events[0][0].heading) < 0.1 if r.events[0] else False for r in free.results]
    assert free.classes["orientation"] >= 6 and free.successes >= 1
    # Exactly the robots put down facing the first move succeed.
    assert [r.outcome == "success" for r in free.results] == placed_right
    assert simulate(CORRIDOR, plan, runs=3, noise="none").successes == 3


def test_random_direction_at_crossing_paths_in_version_0():
    # Agent 1 crosses the column agent 2 comes down later: in version 0 both full lines are shown,
    # so each robot meets an intersection and picks a way at random.
    inst = Instance(Grid(5, 3), starts=[(0, 1), (2, 0)], goals=[(4, 1), (2, 2)])
    plan = [[(0, 1), (1, 1), (2, 1), (3, 1), (4, 1)], [(2, 0), (2, 0), (2, 0), (2, 0), (2, 1), (2, 2)]]
    v0 = simulate(inst, plan, version=0, runs=6, seed=0, noise="none")
    assert v0.classes["wrong_way"] >= 2
    assert all(r.failure.cell == (2, 1) for r in v0.results if r.failure and r.failure.kind == "wrong_way")
    assert simulate(inst, plan, version=3, runs=2, noise="none").successes == 2


def test_no_wait_in_version_0():
    # Agent 1 must wait two steps for agent 2 to cross the middle; a full path cannot say "wait".
    inst = Instance(Grid(3, 3), starts=[(0, 1), (1, 0)], goals=[(2, 1), (1, 2)])
    plan = [[(0, 1), (0, 1), (0, 1), (1, 1), (2, 1)], [(1, 0), (1, 1), (1, 2)]]
    v0 = simulate(inst, plan, version=0, runs=3, noise="none")
    assert v0.failures == 3 and {r.failure.kind for r in v0.results} <= {"SC", "wrong_way"}
    assert v0.classes["SC"] >= 1 and all(r.failure.cell == (1, 1) for r in v0.results)
    assert simulate(inst, plan, version=1, noise="none").successes == 1
    assert simulate(inst, plan, version=3, noise="none").successes == 1


ZIGZAG = Instance(Grid(5, 4), starts=[(0, 0), (0, 3)], goals=[(3, 2), (4, 3)])
ZIGZAG_PLAN = [[(0, 0), (1, 0), (1, 1), (2, 1), (2, 2), (3, 2)], [(0, 3), (1, 3), (2, 3), (3, 3), (4, 3)]]


def test_desynchronization_of_a_turning_path_in_version_1():
    # Same length, but robot 1 pivots at four sharp corners and falls behind its segment.
    v1 = simulate(ZIGZAG, ZIGZAG_PLAN, version=1, noise="none")
    assert outcomes(v1) == [("lost_line", 0)]
    assert v1.results[0].failure.cell != (0, 0)             # it got going, then lost the segment
    assert simulate(ZIGZAG, ZIGZAG_PLAN, version=3, noise="none").successes == 1


def test_kiss_of_robots_stopping_face_to_face_in_version_1():
    # Robots that coast 15 mm past a line end (thesis 4.2.2.2; the calibrated robot runs on 6 mm,
    # so version 1 stops its centre at the middle, 50 mm from the other).
    inst = Instance(Grid(4, 1), starts=[(0, 0), (3, 0)], goals=[(1, 0), (2, 0)])
    plan = [[(0, 0), (1, 0)], [(3, 0), (2, 0)]]
    v1 = simulate(inst, plan, version=1, noise="none", spec=RobotSpec(coast_mm=15))
    contact = v1.results[0].contacts
    assert v1.successes == 1 and len(contact) == 1 and not contact[0].severe and contact[0].robots == (0, 1)
    assert contact[0].cell in {(1, 0), (2, 0)}
    v3 = simulate(inst, plan, version=3, noise="none")
    assert v3.successes == 1 and v3.results[0].contacts == ()


WAIT_ON_TURN = Instance(Grid(2, 2), starts=[(0, 0)], goals=[(1, 1)])
WAIT_ON_TURN_PLAN = [[(0, 0), (1, 0), (1, 0), (1, 1)]]


def test_wait_on_a_turn_without_the_guiding_line():
    v1 = simulate(WAIT_ON_TURN, WAIT_ON_TURN_PLAN, version=1, noise="none")
    assert outcomes(v1) == [("WoT", 0)] and v1.results[0].failure.cell == (1, 0)


def test_wait_on_a_turn_with_the_guiding_line():
    assert simulate(WAIT_ON_TURN, WAIT_ON_TURN_PLAN, version=3, noise="none").successes == 1


def test_no_u_turn_in_a_corridor_swap_in_version_1():
    # Robot 1 parks in the pocket (1, 1) while robot 2 passes, then must leave the way it came.
    inst = Instance(Grid(4, 2, blocked={(0, 1), (2, 1), (3, 1)}), starts=[(0, 0), (3, 0)], goals=[(3, 0), (0, 0)])
    plan = [[(0, 0), (1, 0), (1, 1), (1, 1), (1, 0), (2, 0), (3, 0)], [(3, 0), (3, 0), (2, 0), (1, 0), (0, 0)]]
    # (Version 1's robot, close behind its head, loses the line at the pocket's sharp corner
    # already; either way it never turns round.)
    v1 = simulate(inst, plan, version=1, noise="none")
    assert v1.successes == 0 and v1.results[0].failure.robot == 0
    assert not any(e.kind == "uturn" for e in v1.results[0].events[0])
    v3 = simulate(inst, plan, version=3, noise="none")
    assert v3.successes == 1
    assert sum(e.kind == "uturn" for e in v3.results[0].events[0]) == 1


def test_curve_following_without_speed_colors_in_version_2():
    # On a curve the segment's head slows down (shorter line, same step time); a robot at the
    # straight-line speed overtakes it and meets the line's end while turning, which a real robot
    # does not always recognise (it turns round: Noise.oblique_end_p, here always).
    inst = Instance(Grid(3, 3), starts=[(0, 0)], goals=[(2, 2)])
    plan = [[(0, 0), (1, 0), (1, 1), (2, 1), (2, 2)]]
    ideal = simulate(inst, plan, version=2, noise="none").results[0]
    assert sum(e.kind == "line end" for e in ideal.events[0]) >= 3        # it keeps catching the head
    oblique = Noise(oblique_end_p=1.0)
    assert outcomes(simulate(inst, plan, version=2, noise=oblique)) == [("EC", 0)]
    assert simulate(inst, plan, version=3, noise=oblique).successes == 1   # blue curves: it never does
    assert simulate(ZIGZAG, ZIGZAG_PLAN, version=2, noise=oblique).classes["EC"] == 1


def test_an_oscillation_left_in_the_plan_is_named():
    # A -> B -> A without a wait: no robot reverses that fast (thesis 4.3.3).
    inst = Instance(Grid(3, 2, blocked={(0, 1), (2, 1)}), starts=[(0, 0)], goals=[(2, 0)])
    plan = [[(0, 0), (1, 0), (1, 1), (1, 0), (2, 0)]]
    failure = simulate(inst, plan, version=3, noise="none").results[0].failure
    assert failure.kind == "lost_line" and "oscillation" in failure.why and failure.cell == (1, 1)
