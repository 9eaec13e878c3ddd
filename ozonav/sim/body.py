"""The robot's body: its constants (:class:`RobotSpec`), firmware modes and movement state, events.

The ways a junction can offer (``LEFT``, ``STRAIGHT``, ``RIGHT``, and ``BACK`` for a turn round),
the firmware's :class:`Mode`, the small state of a movement (:class:`Move`) and of a junction
crossing (:class:`Scan`), and what a robot reports (:class:`Event`). :class:`~ozonav.sim.robot.Robot`
drives this body (:mod:`ozonav.sim.robot` describes the whole robot).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ..display.config import OZOBOT_CODE_COLOR_S, PROTOTYPE_TILE_MM
from ..display.version4 import SPEED_GAIN

#: The prototype's display moved a line's head one 50 mm tile per 1.62 s step (30.86 mm/s).
PROTOTYPE_HEAD_MM_S = PROTOTYPE_TILE_MM / 1.62

LEFT, STRAIGHT, RIGHT, BACK = "left", "straight", "right", "back"
WAYS = (LEFT, STRAIGHT, RIGHT)


class Mode(str, Enum):
    """What the firmware is doing (a ``str``, so ``robot.mode == "idle"`` reads naturally)."""

    IDLE = "idle"            # motors off, nothing asked (after a line end, a stop, a pick)
    AWAIT = "await"          # asked to follow, no line under it yet: waits for one to appear
    WAIT = "wait"            # a timed wait (OzoBlockly *wait*), motors off
    FOLLOW = "follow"        # following the line
    SCAN = "scan"            # driving over a junction, noting its ways
    JUNCTION = "junction"    # stopped at an intersection, the behaviour picks a way
    COAST = "coast"          # lost the line: coasting on before it stops
    ADVANCE = "advance"      # driving on until its centre is over a junction, before a pivot
    PIVOT = "pivot"          # pivoting on the spot towards a side way
    UTURN = "uturn"          # turning round (a U-turn code or a picked "back")
    OFF = "off"              # knocked off its line by another robot, for good


#: Modes in which the robot stands still.
STILL: frozenset[Mode] = frozenset({Mode.IDLE, Mode.AWAIT, Mode.WAIT, Mode.JUNCTION, Mode.OFF})


@dataclass
class Move:
    """A movement in progress: what is ``left`` of it (mm or rad), the pivot's way and progress."""

    left: float
    way: str | None = None
    turned: float = 0.0
    latency: float = 0.0
    delay: float = 0.0
    ends: str | None = None        # the result this move ends the running command with


@dataclass
class Scan:
    """Crossing a junction: the sensors that saw a line, how far it drove over it, quiet readings."""

    seen: np.ndarray
    done: float = 0.0
    quiet: int = 0
    after: float = 0.0


@dataclass(frozen=True)
class RobotSpec:
    """The robot's body, sensors and firmware constants (lengths in mm, times in s, rates in rad/s).

    After its sensors lose the line the robot runs ``coast_mm + coast_s * speed`` on; its centre
    stops :meth:`stops_past_line_end_mm` past the line end. The color sensor sits between the
    centre and the line sensors: when the robot has just crossed a bar (an artificial intersection)
    it is still over the bar's colour. A flashing code is read under the middle of the front array:
    standing where the prototype's line ends (10.3 mm before the middle of a 50 mm tile) the front
    is over the 6.5 mm code circle.

    The constants below were set on the display before its version 3 was made the prototype's rule
    by rule (a 13 mm stop end, a 20 mm diagonal guide, bars at other places, a 15 mm colour zone).
    On the faithful version 3 (``docs/DISPLAY-RULES.md``) ideal robots still run all twelve thesis
    plans with them unchanged (``tests/test_sim_run.py``), so none was changed; the bounds quoted
    for the run-on were measured on the old guide and not again.

    Three constants are set so that ideal robots run every thesis plan on the prototype's
    display, as real robots did (19-32 of 32 runs, Table 5.3), each for a physical reason:

    - *Run-on after a line end: a distance, not a time* (``coast_mm = 6``, ``coast_s = 0``). The
      firmware confirms a line end over a stretch of travel (it bridges gaps in a line) and its
      geared motors stop within a fraction of a millimetre at 20-40 mm/s. The prototype used one
      stop offset (13 mm) and one 20 mm guiding line for arrivals at every speed from 21 to 37
      mm/s; in this model a wait on a turn works only if the robot runs on 7 mm or less (further,
      its sensors end beside the next move's line) and a U-turn code is read only if it runs on 5
      mm or more (shorter, its front stops outside the 6.5 mm circle). A run-on of 0.33 s (7.1 to
      12.5 mm) could not meet both: robots arriving at the black speed missed their next line.
    - *Steering keeps the line under the middle of the array* (``steer_gain = 3`` while the line
      is within ``fine_mm`` of the middle; pure pursuit's 1, which rides the axle on the line,
      further out, so a sharp corner is still met as a turn). The axle then cuts inside a curve
      and the sensors run along it faster than the wheels: measured on a 25 mm curve at the blue
      speed 23.66 mm/s, 24.5 mm/s (24.2 with pure pursuit), above the display's curve head (24.24
      mm/s), which the thesis's blue speed was chosen to match (4.3.2). With pure pursuit there
      was no margin: a robot a little slow fell behind on every run of curves. The quantised
      sensors (3 mm apart) make it weave by a few degrees on a straight line, as Ozobots do.
    - *Robots drive a little faster than set* (``speed_gain = 30.86 / 30``): the prototype's robots
      ran thesis Algorithm 5 as printed, black 30 and blue 23 mm/s, on a display whose head moved
      30.86 mm/s (50 mm per 1.62 s, the prototype's step), and the thesis says the black speed
      *corresponds to* that head speed (4.3.2). So a robot set to 30 drove about 30.9 mm/s (a
      tolerance of 3 %, wheel size and firmware calibration). Version 3 as the prototype ran it is
      therefore the program 37/30/23/21 on this body (it drives 38.1/30.9/23.7/21.6): the file
      ``ozoblockly/eso-ozonav.ozocode`` holds these numbers and the virtual robot's program sets
      them (:func:`~ozonav.display.version4.set_speeds`). The gain is an inference until measured
      on real robots (``lessons/robot-setup.md``); with a gain of 1 the same program falls behind:
      ideal robots then lose robot 3 of the evacuation, which sets off from a wait on a turn at
      the white speed into three curves without a bar.
    - *Reaction to a line appearing* (``start_delay_s = 0.1``). With 0.3 s a robot setting off
      from a wait into a run of curves (evacuation, robot 3) left 0.6 s behind its head at the
      white speed and lost its segment; real robots did not. 0.08-0.12 s all run the twelve plans.
    """

    radius_mm: float = 17.0
    sensor_ahead_mm: float = 7.0
    sensor_offsets_mm: tuple[float, ...] = (9.0, 6.0, 3.0, 0.0, -3.0, -6.0, -9.0)
    color_ahead_mm: float = 1.5
    coast_mm: float = 6.0             # run-on after the sensors lose the line (a distance) ...
    coast_s: float = 0.0              # ... plus this time at the speed (0: speed does not matter)
    default_speed_mm_s: float = 30.0  # line-following speed out of the box (set, see speed_gain)
    speed_gain: float = SPEED_GAIN    # driven / set speed (inferred, display.version4.SPEED_GAIN)
    turn_rate: float = 6.0            # pivot on the spot: 90 degrees in about 0.26 s
    max_steer: float = 6.0            # turn-rate limit while following
    steer_gain: float = 3.0           # line-position gain of the steering (1 = pure pursuit) ...
    fine_mm: float = 4.5              # ... while the line is this close to the array's middle
    wide_mm: float = 9.0              # a line seen across this span of the array is a junction
    scan_mm: float = 9.0              # at most this far over a junction before judging its ways
    lost_mm: float = 1.0              # no line for this distance = line end (one gap is not)
    start_delay_s: float = 0.1        # from a line appearing under a standing robot to moving off
    settle_mm: float = 8.0            # after a turn or a start, junctions are ignored this far
    code_color_s: float = OZOBOT_CODE_COLOR_S   # one color of a flashing code, as the firmware expects it
    head_on_s: float = 0.25           # two robots pushing against each other this long: severe
    push_s: float = 2.0               # one robot pushing another this long: severe

    def drives_mm_s(self, set_mm_s: float) -> float:
        """The speed (mm/s) the robot drives at when its program sets ``set_mm_s``.

        >>> round(RobotSpec().drives_mm_s(30), 2), round(RobotSpec().set_mm_s(30.86), 2)
        (30.86, 30.0)
        """
        return set_mm_s * self.speed_gain

    def set_mm_s(self, drive_mm_s: float) -> float:
        """The speed a program sets so that the robot drives ``drive_mm_s`` (see :meth:`drives_mm_s`)."""
        return drive_mm_s / self.speed_gain

    def overshoot_mm(self, speed: float | None = None) -> float:
        """How far the robot coasts after losing the line driving ``speed`` (default: its default speed)."""
        return self.coast_mm + self.coast_s * (self.drives_mm_s(self.default_speed_mm_s) if speed is None else speed)

    def stops_past_line_end_mm(self, speed: float | None = None) -> float:
        """How far past the end of its line the robot's centre stops, arriving at ``speed``: a line
        that ends this far before a tile middle stops the robot centred on it (compare
        :attr:`DisplayConfig.stop_offset_mm <ozonav.display.config.DisplayConfig.stop_offset_mm>`,
        where the display ends it).

        >>> RobotSpec().stops_past_line_end_mm(30.0), round(RobotSpec(coast_s=0.33).stops_past_line_end_mm(30.0), 1)
        (0.0, 9.9)
        """
        return self.overshoot_mm(speed) + self.lost_mm - self.sensor_ahead_mm

    def sensor_points(self, x: float, y: float, heading: float) -> np.ndarray:
        """The line sensors (left to right) then the color sensor, as an ``(n + 1, 2)`` array.

        >>> RobotSpec(sensor_offsets_mm=(3.0, -3.0)).sensor_points(0, 0, 0.0).round(1).tolist()
        [[7.0, -3.0], [7.0, 3.0], [1.5, 0.0]]
        """
        c, s = math.cos(heading), math.sin(heading)
        offsets = np.asarray(self.sensor_offsets_mm)
        # Left of the heading (c, s) in y-down coordinates is (s, -c).
        line = np.stack([x + self.sensor_ahead_mm * c + offsets * s, y + self.sensor_ahead_mm * s - offsets * c], axis=1)
        return np.vstack([line, [[x + self.color_ahead_mm * c, y + self.color_ahead_mm * s]]])


@dataclass(frozen=True)
class Event:
    """Something a robot did or noticed: ``kind`` at time ``t`` (s) at ``(x, y)`` (mm)."""

    t: float
    kind: str            # start, junction, missed, turn, line end, lost, code, uturn
    x: float
    y: float
    heading: float = 0.0
    info: tuple = ()


__all__ = ["RobotSpec", "PROTOTYPE_HEAD_MM_S", "Mode", "STILL", "Move", "Scan", "Event", "LEFT", "STRAIGHT", "RIGHT", "BACK", "WAYS"]
