"""The virtual Ozobot's sensors and firmware, on small hand-made surfaces."""

import math

import numpy as np
import pytest

from ozonav.display.config import DisplayConfig
from ozonav.display.geometry import Circle, Polyline
from ozonav.display.scene import Item, classify_color, color_at, scene_at, timeline
from ozonav.errors import ConfigError
from ozonav.grid import Grid, Instance
from ozonav.sim.noise import Noise, noise_level
from ozonav.sim.robot import Robot, RobotSpec, sense_all
from ozonav.sim.sensing import COLORS, SceneIndex

BLACK, RED, YELLOW, CYAN = (0, 0, 0), (255, 0, 0), (255, 255, 0), (0, 255, 255)
SPEC = RobotSpec()


def drive(robot, surface, seconds, dt=0.02, t0=0.0):
    for k in range(int(round(seconds / dt))):
        robot.step(t0 + k * dt, dt, surface)
    return robot


def follow_until_done(robot, surface, seconds=6.0, dt=0.02):
    """Step a following robot until its follow command ends (junction or line end)."""
    for k in range(int(round(seconds / dt))):
        robot.step(k * dt, dt, surface)
        if not robot.busy:
            break
    return robot


def line(*points, color=BLACK, width=5.0):
    return Polyline(tuple(points), color, width)


@pytest.mark.parametrize("version", [0, 1, 2, 3])
def test_index_answers_exactly_what_color_at_answers(version):
    # A plan with a turn, a wait on a turn, a U-turn code, tints and walls: every kind of shape.
    grid = Grid(4, 2, blocked={(3, 1)})
    inst = Instance(grid, starts=[(0, 0), (2, 1)], goals=[(1, 1), (3, 0)])
    plan = [[(0, 0), (1, 0), (1, 0), (1, 1)], [(2, 1), (2, 0), (2, 1), (2, 1), (2, 0), (3, 0)]]
    tl = timeline(inst, plan, DisplayConfig(), version)
    index = SceneIndex.from_timeline(tl)
    rng = np.random.default_rng(7)
    for t in np.linspace(-0.5, tl.duration + 0.5, 23):
        points = rng.uniform((0, 0), tl.size_mm, size=(300, 2))
        shapes = scene_at(tl, float(t))
        expected = [COLORS.index(classify_color(color_at(shapes, tuple(p)))) for p in points]
        assert index.colors(points, float(t)).tolist() == expected


def test_thin_marks_are_colors_but_not_lines():
    surface = SceneIndex.from_shapes([line((0, 0), (20, 0), width=2.0), line((0, 10), (20, 10))])
    reading = surface.sense(np.array([[10.0, 0.0], [10.0, 10.0]]), 0.0)
    assert reading.color.tolist() == [COLORS.index("black")] * 2
    assert reading.line.tolist() == [False, True]


def test_follows_a_line_and_coasts_past_its_end():
    surface = SceneIndex.from_shapes([line((0, 25), (100, 25))])
    robot = Robot(SPEC, 10, 27, 0.1)            # a little off the line and askew
    robot.begin_follow()
    drive(robot, surface, 6)
    assert robot.result == "line end" and robot.mode == "idle"
    # The sensors lost the line at x = 100; the robot then coasted on.
    stop = 100 - SPEC.sensor_ahead_mm + SPEC.overshoot_mm()
    assert stop < robot.x < stop + 2
    assert abs(robot.y - 25) < 1 and abs(robot.heading) < 0.1    # it weaves a little (steer_gain)


@pytest.mark.parametrize("speed", [21.0, 30.0, 38.0])
def test_the_run_on_after_a_line_end_does_not_depend_on_the_speed(speed):
    # One stop offset and one guiding line served robots arriving at 21-37 mm/s (see RobotSpec).
    surface = SceneIndex.from_shapes([line((0, 25), (100, 25))])
    robot = Robot(SPEC, 10, 25, 0.0)
    robot.speed = speed
    robot.begin_follow()
    drive(robot, surface, 6)
    assert robot.result == "line end" and abs(robot.x - (100 + SPEC.stops_past_line_end_mm())) < 1.5   # a 20 ms step


def test_on_a_blue_curve_the_sensors_keep_up_with_the_curve_head():
    # Thesis 4.3.2: the blue speed matches the curve animation. The sensors ride the line and the
    # axle cuts inside, so the sensors run along the 25 mm curve a little faster than the wheels.
    from ozonav.display.config import robot_speeds
    config = DisplayConfig()
    r = config.curve_radius_mm
    head = (math.pi / 2 * r) / config.step_time_s                       # a quarter arc per step
    arc = [(100 + r * math.sin(k / 100 * 1.8 * math.pi), 100 - r * math.cos(k / 100 * 1.8 * math.pi))
           for k in range(101)]
    surface = SceneIndex.from_shapes([line(*arc)])
    robot = Robot(SPEC, 100, 100 - r, 0.0)
    robot.speed = SPEC.set_mm_s(robot_speeds(config)["blue"])    # the program's 23 (RobotSpec.speed_gain)
    robot.begin_follow()
    angles = []
    for k in range(300):
        robot.step(k * 0.02, 0.02, surface)
        if k in (100, 200):
            sx = robot.x + SPEC.sensor_ahead_mm * math.cos(robot.heading)
            sy = robot.y + SPEC.sensor_ahead_mm * math.sin(robot.heading)
            angles.append(math.atan2(sy - 100, sx - 100))
    sensors = (angles[1] - angles[0]) * r / 2.0
    drives = SPEC.drives_mm_s(robot.speed)
    assert round(robot.speed, 2) == 23 and drives < head < sensors < 1.05 * drives


def test_a_plain_90_degree_turn_is_not_an_intersection():
    surface = SceneIndex.from_shapes([line((0, 25), (50, 25), (50, 100))])
    robot = Robot(SPEC, 10, 25, 0.0)
    robot.begin_follow()
    drive(robot, surface, 6)
    kinds = [e.kind for e in robot.events]
    assert "turn" in kinds and robot.result == "line end"
    assert abs(robot.x - 50) < 2 and robot.y > 100 and abs(robot.heading - math.pi / 2) < 0.1


@pytest.mark.parametrize("branches, ways", [
    ([line((50, 0), (50, 50))], {"left", "straight", "right"}),     # a crossing
    ([line((50, 25), (50, 50))], {"straight", "right"}),            # a branch to the right (down)
])
def test_junctions_are_reported_with_their_ways(branches, ways):
    main = line((0, 25), (100, 25)) if "straight" in ways else line((0, 25), (50, 25))
    surface = SceneIndex.from_shapes([main, *branches])
    robot = Robot(SPEC, 10, 25, 0.0)
    robot.begin_follow()
    follow_until_done(robot, surface)
    assert robot.result == "intersection" and set(robot.ways) == ways
    assert abs(robot.x - 50) < SPEC.sensor_ahead_mm


def test_a_t_junction_without_a_way_on():
    surface = SceneIndex.from_shapes([line((0, 25), (50, 25)), line((50, 0), (50, 50))])
    robot = Robot(SPEC, 10, 25, 0.0)
    robot.begin_follow()
    follow_until_done(robot, surface)
    assert set(robot.ways) == {"left", "right"}


def test_a_standing_robot_waits_for_a_line_and_then_reacts():
    shown_at = 1.0
    surface = SceneIndex([Item(line((0, 25), (100, 25)), shown_at)])
    robot = Robot(SPEC, 25, 25, 0.0)
    robot.begin_follow()
    drive(robot, surface, shown_at + SPEC.start_delay_s - 0.04)
    assert robot.x == 25
    drive(robot, surface, 0.2, t0=shown_at + SPEC.start_delay_s)
    assert robot.x > 25 and [e.kind for e in robot.events] == ["start"]


def flashing(center, t_on, t_off, colors=(RED, YELLOW, CYAN, YELLOW), d=0.05, radius=6.5):
    items, k = [], 0
    while t_on + k * d < t_off - 1e-9:
        items.append(Item(Circle(center, radius, colors[k % len(colors)]), t_on + k * d,
                          min(t_on + (k + 1) * d, t_off)))
        k += 1
    return items


@pytest.mark.parametrize("seconds, turns", [(0.15, 0), (0.6, 1)])
def test_the_flashing_u_turn_code_is_read_once_per_whole_loop_seen_standing(seconds, turns):
    # Too short: not one whole loop, no turn. Long enough: one U-turn. (The code is read under
    # the middle of the front array. Reading it twice, the thesis's late robot, is not reproduced:
    # after its turn the robot takes the colored circle under its array for a line and drives off.)
    surface = SceneIndex(flashing((50, 25), 0.5, 0.5 + seconds, radius=SPEC.sensor_ahead_mm + 2))
    robot = Robot(SPEC, 50, 25, 0.0)
    robot.begin_follow()                        # no line: it stands and waits
    drive(robot, surface, 4)
    assert sum(e.kind == "uturn" for e in robot.events) == turns
    assert math.isclose(math.cos(robot.heading), (-1) ** turns, abs_tol=1e-6)


def test_a_code_circle_under_the_front_is_read_once_however_long_it_flashes():
    surface = SceneIndex(flashing((50 + SPEC.sensor_ahead_mm, 25), 0.5, 1.8))
    robot = Robot(SPEC, 50, 25, 0.0)
    robot.begin_follow()
    drive(robot, surface, 4)
    assert sum(e.kind == "uturn" for e in robot.events) == 1


def test_a_static_color_change_is_not_a_code():
    surface = SceneIndex([Item(Circle((50, 25), 6.5, c), 0.5 + k * 0.4, 0.9 + k * 0.4)
                          for k, c in enumerate([RED, YELLOW, CYAN, YELLOW, RED, YELLOW, CYAN])])
    robot = Robot(SPEC, 50 - SPEC.color_ahead_mm, 25, 0.0)
    robot.begin_follow()
    drive(robot, surface, 4)
    assert not any(e.kind == "uturn" for e in robot.events)


def test_a_missed_intersection_is_driven_straight_through():
    surface = SceneIndex.from_shapes([line((0, 25), (100, 25)), line((50, 0), (50, 50))])
    robot = Robot(SPEC, 10, 25, 0.0, noise=Noise(miss_p=1.0), rng=np.random.default_rng(1))
    robot.begin_follow()
    drive(robot, surface, 5)
    assert [e.kind for e in robot.events] == ["missed", "line end"] and robot.result == "line end"


def test_noise_is_reproducible_from_the_seed():
    surface = SceneIndex.from_shapes([line((0, 25), (50, 25), (50, 100))])

    def final(seed):
        robots = [Robot(SPEC, 10, 25, 0.0, noise=noise_level("high"), rng=np.random.default_rng([seed, i]))
                  for i in range(2)]
        for r in robots:
            r.begin_follow()
        for k in range(200):
            sense_all(robots, surface, k * 0.02)
            for r in robots:
                r.step(k * 0.02, 0.02)
        return [(r.x, r.y, r.heading) for r in robots]

    assert final(3) == final(3)
    assert final(3) != final(4)


def test_noise_levels_by_name():
    assert noise_level("none") == Noise()
    assert noise_level("high").miss_p > noise_level("default").miss_p > 0
    with pytest.raises(ConfigError, match="unknown noise level"):
        noise_level("loud")
