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

from ..display.config import OZOBOT_CODE_COLOR_S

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

    After its sensors lose the line the robot coasts ``coast_mm + coast_s * speed`` on, so it
    overshoots a little further when faster; its centre stops :meth:`stops_past_line_end_mm` past
    the line end. The color sensor sits between the centre and the line sensors: when the robot has
    just crossed a bar (an artificial intersection) it is still over the bar's colour. A flashing
    code is read under the middle of the front array: standing where the prototype's line ends (13
    mm before the middle) the front is over the 6.5 mm code circle.

    The coasting and the color sensor's place are what the prototype's geometry was tuned to on
    real robots: its lines stop 13 mm before a stop tile's middle (the robot, coasting 9.5-15 mm
    at the blue to red speeds, stops with its front on the 6.5 mm code circle), and the 20 mm
    diagonal guiding line of a wait on a turn leaves a slow robot with its front over the next
    move's line (a robot coasting 2 mm further misses it).
    """

    radius_mm: float = 17.0
    sensor_ahead_mm: float = 7.0
    sensor_offsets_mm: tuple[float, ...] = (9.0, 6.0, 3.0, 0.0, -3.0, -6.0, -9.0)
    color_ahead_mm: float = 1.5
    coast_mm: float = 0.0             # coasting after a line end: 10 mm at the default speed,
    coast_s: float = 0.33             # 7.8 mm at the slow (blue) speed
    default_speed_mm_s: float = 30.0  # line-following speed out of the box
    turn_rate: float = 6.0            # pivot on the spot: 90 degrees in about 0.26 s
    max_steer: float = 6.0            # turn-rate limit while following
    # Line-position gain of the steering (1 = pure pursuit). With the 3 mm sensor pitch pure
    # pursuit already cuts a 25 mm curve a little (axle radius 24.4 mm), so the sensors run along
    # it 2 % faster than the set speed: at the blue speed 23.66 mm/s, 24.2 mm/s, the display's curve
    # head speed. A larger gain makes the robot weave on a straight line (quantised sensors).
    steer_gain: float = 1.0
    wide_mm: float = 9.0              # a line seen across this span of the array is a junction
    scan_mm: float = 9.0              # at most this far over a junction before judging its ways
    lost_mm: float = 1.0              # no line for this distance = line end (one gap is not)
    start_delay_s: float = 0.3        # from a line appearing under a standing robot to moving off
    settle_mm: float = 8.0            # after a turn or a start, junctions are ignored this far
    code_color_s: float = OZOBOT_CODE_COLOR_S   # one color of a flashing code, as the firmware expects it
    head_on_s: float = 0.25           # two robots pushing against each other this long: severe
    push_s: float = 2.0               # one robot pushing another this long: severe

    def overshoot_mm(self, speed: float | None = None) -> float:
        """How far the robot coasts after losing the line at ``speed`` (default: its default speed)."""
        return self.coast_mm + self.coast_s * (self.default_speed_mm_s if speed is None else speed)

    def stops_past_line_end_mm(self, speed: float | None = None) -> float:
        """How far past the end of its line the robot's centre stops, arriving at ``speed``: a line
        that ends this far before a tile middle stops the robot centred on it (compare
        :attr:`DisplayConfig.stop_offset_mm <ozonav.display.config.DisplayConfig.stop_offset_mm>`,
        where the display ends it).

        >>> round(RobotSpec().stops_past_line_end_mm(30.0), 1), round(RobotSpec().stops_past_line_end_mm(23.15), 1)
        (3.9, 1.6)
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


__all__ = ["RobotSpec", "Mode", "STILL", "Move", "Scan", "Event", "LEFT", "STRAIGHT", "RIGHT", "BACK", "WAYS"]
