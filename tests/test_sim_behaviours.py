"""Robot programs with the OzoBlockly primitives: the default behaviour, the thesis program, students' own."""

import pytest

from ozonav.display.geometry import Polyline
from ozonav.sim.behaviours import (Bot, Driver, ProgramError, default_behaviour, run_program, speed_from_line_color,
                                   thesis_program)
from ozonav.sim.robot import Robot, RobotSpec
from ozonav.sim.sensing import SceneIndex

import numpy as np

BLACK, RED, BLUE = (0, 0, 0), (255, 0, 0), (0, 0, 255)
SPEEDS = {"red": 37.0, "black": 30.0, "blue": 23.0, "white": 21.0}


def plus(color=BLACK, start=0):
    return SceneIndex.from_shapes([Polyline(((start, 50), (100, 50)), color, 5),
                                   Polyline(((50, 0), (50, 100)), color, 5)])


def test_a_students_program_turns_where_it_is_told():
    def right_then_stop(bot):
        yield from bot.follow_line_to_next_intersection_or_line_end()
        assert bot.is_way_left() and bot.is_way_straight() and bot.is_way_right()
        bot.pick_direction("right")
        yield from bot.follow_line_to_next_intersection_or_line_end()
        bot.stop_motors()

    robot = run_program(right_then_stop, Robot(RobotSpec(), 10, 50, 0.0), plus(), seconds=6)
    assert abs(robot.x - 50) < 2 and robot.y > 100          # down the right branch (y grows downwards)


def test_wait_blocks_in_simulated_time():
    times = []

    def program(bot):
        times.append(bot.time)
        yield from bot.wait(0.5)
        times.append(bot.time)

    run_program(program, Robot(RobotSpec(), 0, 0, 0.0), plus(), seconds=2)
    assert times[0] == 0 and times[1] == pytest.approx(0.5, abs=0.021)


def test_the_default_behaviour_picks_among_the_ways_at_random_never_back():
    ends = set()
    for seed in range(12):
        robot = Robot(RobotSpec(), 10, 50, 0.0, rng=np.random.default_rng(seed))
        run_program(default_behaviour, robot, plus(), seconds=6)
        ends.add((round(robot.x / 50), round(robot.y / 50)))
        assert robot.x > 40                                   # it never came back
    assert ends == {(1, 0), (2, 1), (1, 2)}                   # up, straight on, down


@pytest.mark.parametrize("color, speed", [(RED, 37.0), (BLACK, 30.0), (BLUE, 23.0)])
def test_the_thesis_program_reads_its_speed_at_every_intersection(color, speed):
    # The color sensor starts off the line (white: the slowest speed), the line sensors on it.
    robot = run_program(thesis_program, Robot(RobotSpec(), 5, 50, 0.0), plus(color, start=10), seconds=0.2,
                        speeds=SPEEDS)
    assert robot.speed == SPEEDS["white"]
    robot = run_program(thesis_program, Robot(RobotSpec(), 5, 50, 0.0), plus(color, start=10), seconds=2.5,
                        speeds=SPEEDS)
    assert robot.speed == speed                 # read on the crossing


def test_the_thesis_program_goes_straight_and_stops_at_the_line_end():
    robot = run_program(thesis_program, Robot(RobotSpec(), 10, 50, 0.0), plus(), seconds=6, speeds=SPEEDS)
    assert robot.x > 100 and abs(robot.y - 50) < 2 and robot.mode in ("idle", "await")


def test_speed_from_line_color_is_algorithm_5():
    class FakeBot:
        def __init__(self, color):
            self.color = color

        def get_surface_color(self):
            return self.color

    assert [speed_from_line_color(FakeBot(c), SPEEDS) for c in ("red", "black", "blue", "white", "green")] == \
        [37.0, 30.0, 23.0, 21.0, 21.0]


def test_a_program_that_never_lets_time_pass_is_stopped():
    def busy(bot):
        while True:
            bot.set_line_following_speed(30)
        yield

    driver = Driver(busy, Bot(Robot(RobotSpec(), 0, 0, 0.0), index=2))
    with pytest.raises(ProgramError, match="robot 3: the program ran"):
        driver.resume()


@pytest.mark.parametrize("call, message", [
    (lambda bot: bot.set_line_following_speed(200), "at most|must be in"),
    (lambda bot: bot.pick_direction("up"), "pick_direction needs"),
])
def test_bad_block_arguments_name_the_robot(call, message):
    with pytest.raises(ProgramError, match=message):
        call(Bot(Robot(RobotSpec(), 0, 0, 0.0)))


@pytest.mark.parametrize("start, speed", [(3, 23.0), (9, 21.0)])
def test_the_thesis_program_re_reads_the_color_while_it_waits_for_its_line(start, speed):
    # Algorithm 4 loops while no line is under the robot (the follow block ends at once), so it
    # sets off at the colour under its colour sensor when the line appears: the blue head of its
    # segment under it (a start), or white when only the line sensors reach the line (thesis 4.3.2).
    from ozonav.display.schedule import Item
    surface = SceneIndex([Item(Polyline(((start, 50), (100, 50)), BLUE, 5), 1.0)])
    robot = run_program(thesis_program, Robot(RobotSpec(), 5, 50, 0.0), surface, seconds=1.6, speeds=SPEEDS)
    assert robot.speed == speed and robot.x > 6


def test_version_3_runs_the_thesis_program_as_printed_and_black_keeps_pace_with_the_head():
    # "Version 3 as the prototype ran it" (RobotSpec.speed_gain): the robots are set to thesis
    # Algorithm 5's numbers, and a robot set to the black 30 drives one tile per 1.62 s step, as
    # thesis 4.3.2 says it did on the prototype's display.
    from ozonav.display.config import DisplayConfig
    from ozonav.grid import Grid, Instance
    from ozonav.sim import run_once
    seen = []

    def spy(bot):
        seen.append(dict(bot.speeds))
        while True:
            yield from thesis_program(bot)

    def ride(bot):
        bot.set_line_following_speed(30)
        yield from bot.follow_line_to_next_intersection_or_line_end()

    inst = Instance(Grid(4, 1), starts=[(0, 0)], goals=[(3, 0)])
    run_once(inst, [[(0, 0), (1, 0), (2, 0), (3, 0)]], version=3, noise="none", behaviour=spy)
    assert {c: round(v, 2) for c, v in seen[0].items()} == SPEEDS
    config = DisplayConfig()
    straight = SceneIndex.from_shapes([Polyline(((0, 50), (300, 50)), BLACK, 5)])
    robot = run_program(ride, Robot(RobotSpec(), 10, 50, 0.0), straight, seconds=0.5)
    x0 = robot.x
    robot = run_program(ride, Robot(RobotSpec(), 10, 50, 0.0), straight, seconds=1.5)
    assert (robot.x - x0) / 1.0 == pytest.approx(config.tile_mm / config.step_time_s, abs=0.05)
    assert RobotSpec().drives_mm_s(23) < 24.24       # the blue is a little under the curve's head
