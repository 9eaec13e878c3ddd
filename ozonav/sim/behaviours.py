"""Robot behaviours: the Ozobot's default behaviour and programs written with OzoBlockly primitives.

A behaviour is a Python generator function of one argument, a :class:`Bot`. The non-blocking
OzoBlockly blocks are plain calls (``bot.set_line_following_speed(30)``, ``bot.is_way_straight()``,
``bot.get_surface_color()``, ``bot.pick_direction("left")``, ``bot.stop_motors()``); the blocks
that take time are generators used with ``yield from`` (``follow_line_to_next_intersection_or_line_end``,
``wait``), so that the program waits in *simulated* time while the robot drives.

The thesis program (Algorithms 4-5) reads, line for line:

>>> import inspect
>>> for line in inspect.getsource(thesis_program).splitlines()[-7:]:
...     print(line)
    while True:                                                       # Algorithm 4
        bot.set_line_following_speed(speed_from_line_color(bot, speeds))
        if bot.is_way_straight():
            bot.pick_direction("straight")
        else:
            bot.stop_motors()
        yield from bot.follow_line_to_next_intersection_or_line_end()

A student's program has the same shape; :func:`run_program` runs one on a small surface.
"""

from __future__ import annotations

from collections.abc import Callable, Generator

from ..display.config import THESIS_SPEEDS
from ..errors import OzonavError
from .robot import BACK, LEFT, RIGHT, STRAIGHT, Robot
from .sensing import COLORS

Behaviour = Callable[["Bot"], Generator]

#: OzoBlockly numbers are -127..127, so no speed above 127 mm/s.
MAX_SPEED = 127.0
#: Non-blocking calls allowed between two blocking ones before the program counts as stuck.
_MAX_CALLS = 100_000


class ProgramError(OzonavError):
    """A robot program misbehaves: a bad argument, or a loop that never lets time pass."""


class Bot:
    """What a robot program can do: the OzoBlockly primitives for one :class:`~ozonav.sim.robot.Robot`.

    ``speeds`` are the program's line-following speeds by color as it sets them (default: thesis
    Algorithm 5's 37/30/23/21; the robot drives them times :attr:`RobotSpec.speed_gain
    <ozonav.sim.body.RobotSpec.speed_gain>`, so a run passes the display's
    :func:`~ozonav.display.config.robot_speeds` divided by it); ``index`` is the robot's agent
    number (0-based).
    """

    def __init__(self, robot: Robot, *, speeds: dict[str, float] | None = None, index: int = 0):
        self.robot = robot
        self.speeds = dict(speeds or THESIS_SPEEDS)
        self.index = index
        self._calls = 0

    def _tick(self) -> None:
        self._calls += 1
        if self._calls > _MAX_CALLS:
            raise ProgramError(f"robot {self.index + 1}: the program ran {_MAX_CALLS} blocks without "
                               "waiting or driving (a loop without 'yield from'?)")

    # -- blocking blocks (use with ``yield from``) -------------------------------------------

    def follow_line_to_next_intersection_or_line_end(self) -> Generator[None, None, str]:
        """Follow the line; returns ``"intersection"`` or ``"line end"``.

        With no line under its line sensors a standing robot has nothing to follow: the block
        ends after one firmware tick with ``"line end"`` (a program that loops on it, as
        Algorithm 4 does, reads the colour again at every pass and sets off, after its reaction
        time, once the line appears: at the speed of the colour under it then, white = slowest,
        thesis 4.3.2). At an intersection the robot stops over it; the way picked before the next
        follow is taken (none picked: a random way, as the firmware does).
        """
        self._calls = 0
        robot = self.robot
        if robot.standing_without_line():
            # The firmware finds no line to follow: the block ends at once, as at a line end, and
            # the program loops (Algorithm 4 re-reads the colour at every pass).
            yield
            return "line end"
        robot.begin_follow()
        while robot.busy:
            yield
        return robot.result

    def wait(self, seconds: float) -> Generator[None, None, None]:
        """Stand still for ``seconds`` (OzoBlockly *wait*; motors off)."""
        self._calls = 0
        if seconds < 0:
            raise ProgramError(f"robot {self.index + 1}: wait needs a non-negative time, not {seconds}")
        self.robot.begin_wait(seconds)
        while self.robot.busy:
            yield

    # -- non-blocking blocks ----------------------------------------------------------------

    def is_way_straight(self) -> bool:
        """Whether the intersection the robot stopped at has a way straight on."""
        self._tick()
        return STRAIGHT in self.robot.ways

    def is_way_left(self) -> bool:
        self._tick()
        return LEFT in self.robot.ways

    def is_way_right(self) -> bool:
        self._tick()
        return RIGHT in self.robot.ways

    def ways(self) -> tuple[str, ...]:
        """The ways at the current intersection (empty after a line end)."""
        self._tick()
        return tuple(w for w in (LEFT, STRAIGHT, RIGHT) if w in self.robot.ways)

    def pick_direction(self, way: str) -> None:
        """Take ``way`` (``straight``, ``left``, ``right`` or ``back``) at this intersection."""
        self._tick()
        if way not in (LEFT, STRAIGHT, RIGHT, BACK):
            raise ProgramError(f"robot {self.index + 1}: pick_direction needs straight, left, right or back, "
                               f"not {way!r}")
        self.robot.pick(way)

    def set_line_following_speed(self, mm_s: float) -> None:
        """The speed of line following in mm/s (OzoBlockly numbers: at most 127)."""
        self._tick()
        if not 0 < mm_s <= MAX_SPEED:
            raise ProgramError(f"robot {self.index + 1}: line-following speed must be in (0, {MAX_SPEED:g}] mm/s, "
                               f"not {mm_s}")
        self.robot.speed = float(mm_s)

    def get_surface_color(self) -> str:
        """The color under the color sensor: one of the 8 Ozobot colors."""
        self._tick()
        return COLORS[self.robot.color]

    def stop_motors(self) -> None:
        self._tick()
        self.robot.stop_motors()

    def random_choice(self, options):
        """One of ``options`` at random, from the robot's own seeded generator."""
        self._tick()
        options = list(options)
        return options[int(self.robot.rng.integers(len(options)))]

    @property
    def time(self) -> float:
        """Seconds since Start (the simulated clock)."""
        return self.robot.t


def default_behaviour(bot: Bot):
    """What an Ozobot does out of the box (thesis 2.2.2).

    It does nothing until a line appears under it, follows it at 30 mm/s, takes a way at random
    at every intersection (never straight back) and stops at a line end, a little beyond it.
    """
    bot.set_line_following_speed(30)
    while True:
        result = yield from bot.follow_line_to_next_intersection_or_line_end()
        if result == "intersection":
            bot.pick_direction(bot.random_choice(bot.ways()))


def speed_from_line_color(bot: Bot, speeds: dict[str, float]) -> float:
    """Thesis Algorithm 5: red fast, black normal, blue slow, anything else (no line) slowest."""
    color = bot.get_surface_color()
    if color == "red":
        return speeds["red"]
    if color == "black":
        return speeds["black"]
    if color == "blue":
        return speeds["blue"]
    return speeds["white"]


def thesis_program(bot: Bot, *, speeds: dict[str, float] | None = None):
    """The ESO-OzoNav robot program (thesis Algorithm 4): read the speed at every (artificial)
    intersection, always go straight, stop where the line ends."""
    speeds = bot.speeds if speeds is None else speeds
    while True:                                                       # Algorithm 4
        bot.set_line_following_speed(speed_from_line_color(bot, speeds))
        if bot.is_way_straight():
            bot.pick_direction("straight")
        else:
            bot.stop_motors()
        yield from bot.follow_line_to_next_intersection_or_line_end()


def behaviour_for(version: int) -> Behaviour:
    """The behaviour the thesis ran each display version with: the default one for 0-2, the
    program for 3 (its colors and artificial intersections only mean something to it)."""
    return thesis_program if version >= 3 else default_behaviour


class Driver:
    """Runs one behaviour on one robot: resumes the program whenever the robot is free."""

    def __init__(self, behaviour: Behaviour, bot: Bot):
        self.bot = bot
        self._program = behaviour(bot)
        self.finished = False

    def resume(self) -> None:
        """Let the program run until it blocks again (or ends)."""
        if self.finished or self.bot.robot.busy:
            return
        try:
            next(self._program)
        except StopIteration:
            self.finished = True


def run_program(behaviour: Behaviour, robot: Robot, surface, *, seconds: float, dt: float = 0.02,
                speeds: dict[str, float] | None = None) -> Robot:
    """Drive one robot with ``behaviour`` on a surface for ``seconds``; returns the robot.

    >>> from ozonav.display.geometry import Polyline
    >>> from ozonav.sim.robot import RobotSpec
    >>> from ozonav.sim.sensing import SceneIndex
    >>> plus = SceneIndex.from_shapes([Polyline(((0, 50), (100, 50)), (0, 0, 0), 5),
    ...                                Polyline(((50, 0), (50, 100)), (0, 0, 0), 5)])
    >>> def turn_left(bot):
    ...     yield from bot.follow_line_to_next_intersection_or_line_end()
    ...     bot.pick_direction("left")
    ...     yield from bot.follow_line_to_next_intersection_or_line_end()
    >>> bot = run_program(turn_left, Robot(RobotSpec(), 10, 50, 0.0), plus, seconds=5)
    >>> abs(bot.x - 50) < 2, bot.y < 0   # up the left branch (y grows downwards), past its end
    (True, True)
    """
    driver = Driver(behaviour, Bot(robot, speeds=speeds))
    for k in range(int(round(seconds / dt))):
        t = k * dt
        robot.sense(surface, t)
        driver.resume()
        robot.step(t, dt)
    return robot


__all__ = ["Bot", "Behaviour", "ProgramError", "default_behaviour", "thesis_program", "speed_from_line_color",
           "behaviour_for", "Driver", "run_program", "MAX_SPEED"]
