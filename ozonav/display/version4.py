"""Display version 4: our improvements over ESO-OzoNav 3, each switchable (:class:`Version4`),
and the robot program's speeds that go with every version: the speeds a robot must drive
(:func:`program_speeds`) and the whole numbers its program sets for them (:func:`set_speeds`,
what ``ozoblockly/*.ozocode`` holds and the virtual robot runs)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ConfigError
from .config import PROTOTYPE_TILE_MM, THESIS_SPEEDS, DisplayConfig, robot_speeds

#: Driven / set speed of an Ozobot Evo: 30.86 / 30, an *inference*, not a measurement. Thesis
#: 4.3.2 says the program's black speed (30 mm/s, Algorithm 5) "corresponds to" the head of the
#: prototype's display, which moved 50 mm per 1.62 s step (30.86 mm/s); the prototype's robots ran
#: Algorithm 5 as printed, so they drove about 3 % faster than set (wheel size, firmware
#: calibration). Measure it on your robots (``lessons/robot-setup.md``) and regenerate the programs
#: with ``python -m ozonav.ozoblockly --gain G``; the virtual robot's is ``RobotSpec.speed_gain``.
SPEED_GAIN: float = PROTOTYPE_TILE_MM / 1.62 / THESIS_SPEEDS["black"]


@dataclass(frozen=True)
class Version4:
    """Our improvements over ESO-OzoNav 3 (display version 4), each switchable.

    Each answers a failure class the virtual robot shows on version 3 (``docs/DISPLAY-RULES.md``,
    version 4, with the measured effect of each). With every switch off (``Version4.off()``)
    version 4 is exactly version 3: the same screen and the thesis's robot program.

    blue_at_curve_speed
        The robot program's blue speed is the speed of the line's head on a curve, rounded up to
        a whole mm/s (the program holds whole numbers): 25 mm/s on the default display instead
        of the thesis's 23/30 of black (23.7 mm/s). A curve is shorter than a straight tile but
        takes the same step, so its head moves at 24.2 mm/s; curves are blue and have no bars, so
        a robot that enters a run of curves late cannot catch up on the thesis's blue (EC). The
        only switch that changes the robot program (``ozoblockly/eso-ozonav-v4*.ozocode``); the
        screen is the same. Measured: a large gain on the first robot model, none on the current
        one (``docs/DISPLAY-RULES.md``).
    double_bar_before_turn
        A second blue bar half way between the last two bars before a turn. Missed intersections
        (MI) fail a run when the robot misses the one bar that slows it before a curve; with two,
        a robot that misses one still reads blue at the other, only 8 mm earlier.
    two_blue_bars_before_turn
        The last *two* bars before a turn blue, and the line from the first of them on (no bar
        added). A robot that misses the last bar (MI) has already slowed at the one before; every
        robot slows about 17 mm earlier, which the bars after the curve make up.
    slow_before_stop
        Treat every stop (a wait, the goal, a U-turn, a wait on a turn) like a turn: its last bar
        and the line after it are blue. Every robot then arrives at the slow speed and coasts the
        same short way, so it stops on the U-turn code (CC) and parks on its guiding line (WoT).
    white_at_blue_speed
        The robot program's speed for "no line" (white, thesis Algorithm 5's 21/30 of black) is
        its blue speed. A robot reads white when it sets off: the colour sensor, 1.5 mm in front of
        its centre, is not on the line yet when the line reaches the sensor array 7 mm in front
        (placed a little behind the start tile's middle, or parked beside the next move's line at
        the end of a wait on a turn). It then drives at the white speed until its next bar, and a
        start or wait tile has no bars, nor has a run of curves after it: on the thesis's 21 mm/s
        it falls behind the curve's head (24.2 mm/s) by a tile or more and loses its segment
        (EC, MI and WoT on the evacuations). The thesis chose the low speed so that "the path
        segment could take the lead" (4.3.2); it leads anyway, since the robot only sets off when
        the head has passed its sensors, and blue is the head's slowest speed.
        (Measured on the display before version 3 was made the prototype's; on the faithful
        version 3, whose next line after a wait on a turn starts half a step early from the
        entry edge, its constructed case no longer fails: ``tests/test_version4_robots.py``.)
    guide_along_next_move
        The guiding line of a wait on a turn runs on to the tile middle, turns there at a right
        angle and runs 15 mm along the next move's line, shown until the agent leaves, and the
        next line starts from the middle at the departure; instead of version 3's (the
        prototype's) 15 mm stroke, 74 degrees off the entry direction and ending 12.5 mm short of
        the next move's line, redrawn only while the agent arrives, and the next line as the
        quarter arc from the entry edge. At an oblique end the sensor array leaves the line corner
        first, a line end the firmware may not recognise (thesis 5.2, WoT: "a U-turn at the end
        of the following guiding line ... most likely when Ozobot loses the following line
        without detecting a line end"). The corner is a plain turn the firmware takes by
        pivoting, so the robot meets the end square and parks on its next line facing its next
        move.
    stop_line_at_departure
        Leaving a straight stop or a U-turn, the last ``stop_offset_mm`` of the stop's line (to the
        tile middle) is drawn at the departure and the next line runs from the middle, as OzoNav
        drew it before version 3 was made the prototype's; version 3 (the prototype) never draws
        that stretch and shows only a dot in the middle from half a step before the departure,
        leaving a gap of about 8 mm between the stop's line end and the dot
        (``docs/DISPLAY-RULES.md``, row 2.8). A robot that stopped at the line end sees the line
        again at its sensors when it must set off.
    code_delay_s
        Start the U-turn code this long after the scheduled arrival (it still shows ``code_s``, or
        until the agent leaves). A robot rides behind its segment's head, so a late one would
        otherwise find the code half over (CC: read only in part, or read and turned too late).
    """

    # Measured (docs/DISPLAY-RULES.md, the ablation): on (the recommended set) the two that
    # remove failures, white_at_blue_speed and guide_along_next_move; off the faster blue (it lets
    # robots catch their segment's head on runs of curves), the bar switches (they cost runs) and
    # the stop and code switches (they changed no outcome).
    blue_at_curve_speed: bool = False
    double_bar_before_turn: bool = False
    two_blue_bars_before_turn: bool = False
    slow_before_stop: bool = False
    code_delay_s: float = 0.0
    white_at_blue_speed: bool = True
    guide_along_next_move: bool = True
    stop_line_at_departure: bool = True

    def __post_init__(self) -> None:
        from ..errors import ConfigError
        for name in ("blue_at_curve_speed", "double_bar_before_turn", "two_blue_bars_before_turn", "slow_before_stop",
                     "white_at_blue_speed", "guide_along_next_move", "stop_line_at_departure"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"{name} must be true or false, not {getattr(self, name)!r}")
        delay = self.code_delay_s
        if isinstance(delay, bool) or not isinstance(delay, (int, float)) or not 0 <= delay < 10:
            raise ConfigError(f"code_delay_s must be a number of seconds from 0 to 10, not {delay!r}")

    @classmethod
    def off(cls) -> "Version4":
        """Every improvement switched off: version 4 is then version 3."""
        return cls(blue_at_curve_speed=False, double_bar_before_turn=False, two_blue_bars_before_turn=False,
                   slow_before_stop=False, code_delay_s=0.0, white_at_blue_speed=False,
                   guide_along_next_move=False, stop_line_at_departure=False)


def curve_head_speed(config: DisplayConfig) -> float:
    """The speed (mm/s) of the line's head on a curve tile: its track in one step.

    >>> round(curve_head_speed(DisplayConfig()), 2)
    24.24
    """
    from .geometry import length, quarter_turn
    half = config.tile_mm / 2
    track = quarter_turn((half, half), (1, 0), (0, 1), half, config.curve_radius_mm)
    return length(track) / config.step_time_s


def program_speeds(config: DisplayConfig | None = None, version: int = 3, v4: Version4 | None = None) -> dict[str, float]:
    """The robot program's speeds (mm/s) by line colour for a display version.

    Versions 0-3: the thesis's (:func:`~ozonav.display.config.robot_speeds`). Version 4 (``v4``,
    default ``Version4()``) with ``blue_at_curve_speed``: blue is :func:`curve_head_speed`
    rounded up to a whole mm/s; with ``white_at_blue_speed``: white ("no line") is blue.

    >>> program_speeds(version=3)
    {'red': 38.07, 'black': 30.86, 'blue': 23.66, 'white': 21.6}
    >>> program_speeds(version=4, v4=Version4(blue_at_curve_speed=True, white_at_blue_speed=True))
    {'red': 38.07, 'black': 30.86, 'blue': 25, 'white': 25}
    """
    config = DisplayConfig() if config is None else config
    speeds = robot_speeds(config)
    v4 = (v4 or Version4()) if version == 4 else Version4.off()
    if v4.blue_at_curve_speed:
        speeds["blue"] = math.ceil(curve_head_speed(config) - 1e-9)
    if v4.white_at_blue_speed:
        speeds["white"] = speeds["blue"]
    return speeds


def set_speeds(config: DisplayConfig | None = None, version: int = 3, v4: Version4 | None = None, *,
               gain: float = SPEED_GAIN) -> dict[str, int]:
    """The whole numbers (mm/s) the robot program sets so that a robot of ``gain`` drives
    :func:`program_speeds`: the speeds in ``ozoblockly/*.ozocode`` and the ones the virtual robot's
    program sets (it drives them times ``RobotSpec.speed_gain``). On the default display, version
    3 is thesis Algorithm 5 as printed.

    >>> set_speeds(version=3), set_speeds(version=4)
    ({'red': 37, 'black': 30, 'blue': 23, 'white': 21}, {'red': 37, 'black': 30, 'blue': 23, 'white': 23})
    >>> set_speeds(version=3, gain=1.0)
    {'red': 38, 'black': 31, 'blue': 24, 'white': 22}
    """
    if isinstance(gain, bool) or not isinstance(gain, (int, float)) or not 0.5 <= gain <= 2.0:
        raise ConfigError(f"the speed gain (driven / set speed) must be a number from 0.5 to 2, not {gain!r}")
    return {c: int(round(v / gain)) for c, v in program_speeds(config, version, v4).items()}


#: The display version the course recommends, read by notebooks 07, 08 and 09 and named by
#: ``lessons/robot-setup.md`` (with its program, :data:`RECOMMENDED_PROGRAM`). Version 4 only while
#: it beats version 3 by more than the spread over seeds on the virtual robot
#: (``docs/DISPLAY-RULES.md``, version 4: ``python -m bench version4 --seeds 0,100,200``).
RECOMMENDED_VERSION: int = 4
#: The robot program (``ozoblockly/``) of :data:`RECOMMENDED_VERSION`.
RECOMMENDED_PROGRAM: str = "eso-ozonav-v4.ozocode" if RECOMMENDED_VERSION == 4 else "eso-ozonav.ozocode"

__all__ = ["Version4", "SPEED_GAIN", "RECOMMENDED_VERSION", "RECOMMENDED_PROGRAM", "curve_head_speed", "program_speeds", "set_speeds"]
