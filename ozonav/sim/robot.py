"""A virtual Ozobot Evo: differential-drive kinematics, line and color sensors, line-following firmware.

The robot is a disc of :attr:`RobotSpec.radius_mm` whose pose ``(x, y, heading)`` is its centre in
display millimetres (``x`` right, ``y`` down) and its heading in radians (0 = right, pi/2 = down,
so turning *left* decreases the heading). It turns by driving its wheels at different speeds:
while following a line its turn rate is the pure-pursuit curvature towards the line under the
sensor array times its speed; at a corner or a chosen branch it pivots on the spot.

Sensors, read from the display scene at the simulated time (:mod:`ozonav.sim.sensing`):

- a *line sensor array*: points on a line across the heading, ``sensor_ahead_mm`` in front of the
  centre, offsets :attr:`RobotSpec.sensor_offsets_mm` (positive = left);
- one *color sensor* under the front, classified into the 8 Ozobot colors.

The firmware (what the robot does by itself, thesis 2.2.2) follows the line, and

- a *junction* is seen when the line under the array becomes much wider than a line (a crossing
  bar or branch); the robot drives over it, notes which of left / straight / right has a line,
  and: one way only and it is a side = a plain 90-degree turn, which it takes without calling it
  an intersection; two or more ways = an *intersection*, reported to the behaviour, which picks;
- a *line end* (no line under the array) makes it coast straight on and stop, a little further
  when faster (12 mm at 30 mm/s): the origin of the kiss and wait-on-turn problems (thesis
  4.2.2.2-3);
- while its motors are off it reads the *flashing U-turn Color Code* under the color sensor:
  after one whole loop of the code (red, yellow, cyan, yellow, each ``code_color_s``) it pivots
  180 degrees. Standing there too briefly reads nothing (no turn); if the code is still flashing
  after the turn, it reads it again and turns back (two turns) - thesis 2.3.1 and 5.2.

Example: a robot on a straight line follows it to its end and stops a little beyond it.

>>> from ozonav.display.geometry import Polyline
>>> from ozonav.sim.sensing import SceneIndex
>>> surface = SceneIndex.from_shapes([Polyline(((0, 25), (100, 25)), (0, 0, 0), 5)])
>>> bot = Robot(RobotSpec(), 10, 25, 0.0)
>>> bot.begin_follow()
>>> for k in range(200):
...     bot.step(k * 0.02, 0.02, surface)
>>> bot.result, round(bot.x)      # sensors 7 mm ahead lose the line at 100, then it coasts 10 mm
('line end', 104)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ..display.config import OZOBOT_CODE_COLOR_S
from .noise import Noise
from .sensing import COLORS, SceneIndex, Surface, WHITE

LEFT, STRAIGHT, RIGHT, BACK = "left", "straight", "right", "back"
WAYS = (LEFT, STRAIGHT, RIGHT)

#: The flashing U-turn Color Code (thesis 2.3.1), as color indices.
UTURN_CODE: tuple[int, ...] = tuple(COLORS.index(c) for c in ("red", "yellow", "cyan", "yellow"))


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


class Robot:
    """One simulated Ozobot: its pose, its firmware state and what it has done.

    The behaviour drives it through :meth:`begin_follow`, :meth:`begin_wait`, :meth:`stop_motors`,
    :meth:`pick` and :attr:`speed`; :meth:`step` advances it by one time step, sensing first.

    Parameters
    ----------
    rng
        Draws the robot's imperfections; without one the robot is ideal whatever ``noise`` says.
    light
        The run's light and calibration factor on the sensing chances (:meth:`Noise.light`).
    nearby
        ``nearby(x, y, t)``: how many other robots' lines are within a tile (path complexity).
    """

    def __init__(self, spec: RobotSpec, x: float, y: float, heading: float, *, noise: Noise | None = None,
                 rng: np.random.Generator | None = None, light: float = 1.0,
                 nearby: Callable[[float, float, float], int] | None = None):
        self.spec = spec
        self.x, self.y, self.heading = float(x), float(y), float(heading)
        self.placed = (self.x, self.y, self.heading)
        self.noise = noise if (noise is not None and rng is not None) else Noise()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.speed = spec.default_speed_mm_s          # the set line-following speed
        self.speed_factor = 1.0 + (self.rng.normal(0, self.noise.speed_sd) if self.noise.speed_sd else 0.0)
        # (ahead, left) offset of the whole sensor board from where the spec puts it.
        self.sensor_shift = (tuple(self.rng.normal(0, self.noise.sensor_mm, 2)) if self.noise.sensor_mm
                             else (0.0, 0.0))
        self.mode = Mode.IDLE
        self.velocity = 0.0       # forward speed in the last step (mm/s)
        self.odometer = 0.0       # distance driven (mm)
        self.ways: frozenset[str] = frozenset()
        self.picked: str | None = None
        self.result: str | None = None              # of the last blocking command
        self.busy = False                           # a blocking command is running
        self.events: list[Event] = []
        self.color = WHITE                          # last color sensor reading
        self.front = WHITE                          # last color under the middle of the front array
        self.line = np.zeros(len(spec.sensor_offsets_mm), bool)
        self._on: list[int] = []                    # indices of the line sensors that see a line
        self.t = 0.0
        self._lateral = 0.0
        self._lost = 0.0
        self._settle = 0.0
        self._settle_all = False                    # settling after a start: steer on every sensor
        self._scan = Scan(np.zeros(len(spec.sensor_offsets_mm), bool))
        self._move = Move(0.0)
        self._wait_until = 0.0
        self._code: list[list] = []                 # [color, since] runs while standing
        self._after_uturn = Mode.IDLE
        self.light, self._nearby = light, nearby
        self._in_curve = False                      # following a curve (heading well off the axes)
        self._curve_sign = 0.0
        self._since_curve = math.inf                # mm driven since it left a curve
        self._blind = 0.0                           # mm it will not see the line for
        self._rest_since: float | None = 0.0        # standing still since (s)
        self._started = False
        self._seen_at: float | None = None

    # -- commands from the behaviour -------------------------------------------------------

    def begin_follow(self) -> None:
        """Follow the line to the next intersection or line end (waits for a line if none)."""
        self.busy, self.result = True, None
        way, self.picked = self.picked, None
        if self.mode == Mode.JUNCTION:
            way = way if way in self.ways else self._random_way(self.ways)
            self._event("junction", ways=tuple(sorted(self.ways)), chosen=way)
            self.ways = frozenset()
            if way == STRAIGHT:
                self.mode = Mode.FOLLOW
            else:
                self._begin_turn(way, self._scan.after)
            return
        self.ways = frozenset()
        self.mode = Mode.AWAIT
        self._lost = 0.0

    def begin_wait(self, seconds: float) -> None:
        """Stand still for ``seconds`` (the motors stop)."""
        self.stop_motors()
        self.busy, self.result = True, None
        self._wait_until = self.t + max(0.0, float(seconds))
        self.mode = Mode.WAIT

    def stop_motors(self) -> None:
        if self.mode not in (Mode.UTURN, Mode.OFF):
            self.mode = Mode.IDLE
            self._code = []

    def pick(self, way: str) -> None:
        """Choose the way to take at the current intersection (``straight``, ``left``, ``right``)."""
        if way not in (*WAYS, BACK):
            raise ValueError(f"pick_direction: expected one of left, straight, right, back, not {way!r}")
        self.picked = way

    def knock_off(self) -> None:
        """Pushed by another robot: it leaves its line and stops for good (severe collision)."""
        self.mode, self.busy, self.result = Mode.OFF, False, "knocked off"

    # -- simulation ------------------------------------------------------------------------------

    def sense(self, surface: Surface | SceneIndex, t: float) -> None:
        """Read every sensor at time ``t`` (use :func:`sense_all` for many robots at once)."""
        points = self.spec.sensor_points(self.x, self.y, self.heading)
        if self.sensor_shift != (0.0, 0.0):
            (a, b), c, s = self.sensor_shift, math.cos(self.heading), math.sin(self.heading)
            points = points + np.array([a * c + b * s, a * s - b * c])
        if isinstance(surface, SceneIndex):
            reading = surface.sense(points, t)
            mid = len(self.spec.sensor_offsets_mm) // 2
            self.take_reading(reading.line[:-1], int(reading.color[-1]), front=int(reading.color[mid]))
        else:
            colors = surface.colors(points, t)
            mid = len(self.spec.sensor_offsets_mm) // 2
            self.take_reading(colors[:-1] != WHITE, int(colors[-1]), front=int(colors[mid]))

    def take_reading(self, line: np.ndarray, color: int, on: list[int] | None = None,
                     front: int | None = None) -> None:
        """Take what the sensors read: the line array, the color index (``on``: the indices of
        ``line`` that are set, when the caller has them; ``front``: the color under the middle of
        the array, where flashing codes are read; default ``color``)."""
        if self.noise.color_error and self.rng.random() < self.noise.color_error:
            color = int(self.rng.integers(len(COLORS)))
        self.front = color if front is None else front
        self.line, self.color = np.asarray(line, bool), color
        self._on = np.flatnonzero(self.line).tolist() if on is None else on

    def step(self, t: float, dt: float, surface: Surface | SceneIndex | None = None) -> None:
        """Advance by ``dt`` from time ``t``: sense (when given a surface), decide, move."""
        self.t = t
        if surface is not None:
            self.sense(surface, t)
        mode = self.mode
        v, turn = 0.0, 0.0
        if mode in (Mode.IDLE, Mode.AWAIT, Mode.WAIT):
            self._read_code()
            if self.mode == Mode.UTURN:
                mode = Mode.UTURN
            elif mode == Mode.AWAIT and self._on:
                # A line appeared under the robot: it starts after its reaction time. It has not
                # come along that line, so what is under the array when it sets off (the tip of a
                # bar, a line being drawn) is not a junction to judge.
                if self._seen_at is None or self._flashing():
                    # Colors flashing under the robot are a code being read, not a line to follow.
                    self._seen_at = t
                if t + 1e-9 >= self._seen_at + self.spec.start_delay_s:
                    self.mode = mode = Mode.FOLLOW
                    self._seen_at = None
                    self._lateral = 0.0
                    self._settle = self.spec.settle_mm
                    self._settle_all = True
            elif mode == Mode.AWAIT:
                self._seen_at = None
                if not self._started:
                    self._started = True
                    self._event("start")
            elif mode == Mode.WAIT and t + 1e-9 >= self._wait_until:
                self.mode, self.busy, self.result = Mode.IDLE, False, "waited"
        if mode == Mode.FOLLOW:
            v, turn = self._follow(dt)
        elif mode == Mode.SCAN:
            v = self._speed()
            self._scan_step(v * dt)
        elif mode == Mode.COAST:
            v = self._speed()
            self._move.left -= v * dt
            if self._move.left <= 0:
                v += self._move.left / dt
                self.mode, self.busy, self.result = Mode.IDLE, False, "line end"
                self._code = []
        elif mode == Mode.ADVANCE:
            v = self._speed()
            self._move.left -= v * dt
            if self._move.left <= 0:
                v += self._move.left / dt
                self.mode = Mode.PIVOT
                self._move.delay = t + self._move.latency
        elif mode == Mode.PIVOT:
            turn = self._pivot_step(dt)
        elif mode == Mode.UTURN:
            rate = self.spec.turn_rate
            step = min(rate * dt, self._move.left)
            self._move.left -= step
            turn = -step / dt                     # U-turns go left
            if self._move.left <= 1e-12:
                self.mode = self._after_uturn
                self._code = []
                self._in_curve = False
                self._event("uturn")
                if self._move.ends:
                    self.busy, self.result = False, self._move.ends
        self.velocity = v
        self.odometer += abs(v) * dt
        if v == 0 and turn == 0:
            if self._rest_since is None:
                self._rest_since = t
        else:
            self._rest_since = None
        # Integrate: arcs of constant speed and turn rate are good enough at 20-50 ms steps.
        mid = self.heading + turn * dt / 2
        self.x += v * dt * math.cos(mid)
        self.y += v * dt * math.sin(mid)
        self.heading += turn * dt
        if mode == Mode.FOLLOW:
            self._track_curve(abs(v) * dt, turn)
        elif mode in (Mode.PIVOT, Mode.UTURN):
            self._in_curve = False

    def _axis_off(self) -> float:
        """How far (rad) the heading is from the nearest grid axis."""
        h = self.heading % (math.pi / 2)
        return min(h, math.pi / 2 - h)

    def _track_curve(self, ds: float, turn: float) -> None:
        """Note entering and leaving curves (the heading turns well off the grid axes and back)."""
        off = self._axis_off()
        if off > math.radians(30):
            self._in_curve = True
            self._curve_sign = math.copysign(1.0, turn) if turn else self._curve_sign
        elif self._in_curve and off < math.radians(10):
            self._in_curve = False
            self._since_curve = 0.0
            p = self.noise.curve_exit_p * self.light
            if p and self.rng.random() < p:
                # It keeps turning too far and for a moment sees no line: it leaves the curve off it.
                self._event("curve exit")
                self.heading += self._curve_sign * math.radians(self.noise.exit_deg)
                self._blind = self.noise.blind_mm
        else:
            self._since_curve += ds

    # -- firmware internals ------------------------------------------------------------------

    def _speed(self) -> float:
        return self.speed * self.speed_factor

    # The line array is 7 booleans: plain Python on the indices that see a line is several times
    # faster than numpy on such small arrays (this runs for every robot at every step).

    def _on_offsets(self) -> list[float]:
        offsets = self.spec.sensor_offsets_mm
        return [offsets[i] for i in self._on]

    def _is_wide(self) -> bool:
        on = self._on
        if len(on) < 2:
            return False
        offsets = self.spec.sensor_offsets_mm
        span = max(offsets[i] for i in on) - min(offsets[i] for i in on)
        return span >= self.spec.wide_mm - 1e-9 or any(b - a > 1 for a, b in zip(on, on[1:]))

    def _follow(self, dt: float) -> tuple[float, float]:
        v = self._speed()
        if self._blind > 0:
            self._blind -= v * dt
            self._on = []
        if not self._on:
            self._lost += v * dt
            if self._lost >= self.spec.lost_mm:
                self._line_end()
            return v, 0.0
        self._lost = 0.0
        if self._settle > 0:
            # Leaving a junction after a turn: steer on the middle of the array only (the branch
            # it turned from is still under the side). Setting off from a stop (a wait on a turn
            # parks it askew), steer on whatever it sees; in both cases judge no junction yet.
            self._settle -= v * dt
            near = [x for x in self._on_offsets() if self._settle_all or abs(x) <= 4.5]
            e = sum(near) / len(near) if near else self._lateral
        elif self._is_wide():
            self.mode = Mode.SCAN
            self._scan = Scan(self.line.copy())
            return v, 0.0
        else:
            on = self._on_offsets()
            e = sum(on) / len(on)
        self._lateral = e
        a = self.spec.sensor_ahead_mm
        # Pure pursuit: the arc through the line point (a ahead, e to the left); left = negative.
        turn = -v * 2 * e / (a * a + e * e)
        turn = max(-self.spec.max_steer, min(self.spec.max_steer, turn))
        return v, turn

    def _scan_step(self, ds: float) -> None:
        scan = self._scan
        scan.done += ds
        scan.seen |= self.line
        scan.quiet = scan.quiet + 1 if not self._is_wide() else 0
        if scan.quiet < 2 and scan.done < self.spec.scan_mm:
            return
        seen = scan.seen
        center = np.abs(np.asarray(self.spec.sensor_offsets_mm)) <= 3.0 + 1e-9
        ways = set()
        # A side way is a line under both outer sensors of that side (one is a flicker at the
        # tip of a bar or a line seen askew, not a branch).
        if seen[0] and seen[1]:
            ways.add(LEFT)
        if seen[-1] and seen[-2]:
            ways.add(RIGHT)
        if (self.line & center).any():
            ways.add(STRAIGHT)
        # The crossing was under the array halfway through the scan.
        scan.after = scan.done / 2
        if len(ways) >= 2:
            if self.noise.miss_p and self.rng.random() < self._miss_chance():
                self._event("missed", ways=tuple(sorted(ways)))
                if STRAIGHT in ways:
                    self.mode = Mode.FOLLOW
                    return
                ways = {self._random_way(ways - {STRAIGHT})}
            else:
                self.ways = frozenset(ways)
                self.mode, self.busy, self.result = Mode.JUNCTION, False, "intersection"
                return
        if ways == {STRAIGHT}:
            self.mode = Mode.FOLLOW
        elif ways:
            way = next(iter(ways))
            self._event("turn", way=way)
            self._begin_turn(way, scan.after)
        else:
            self._line_end()

    def _miss_chance(self) -> float:
        """The chance of not noticing this intersection (see :class:`~ozonav.sim.noise.Noise`)."""
        n = self.noise
        p = n.miss_p * self.light
        if n.miss_speed:
            p *= math.exp(n.miss_speed * (self._speed() / 30.0 - 1.0))
        if n.miss_curve and self._since_curve < n.curve_mm:
            p *= 1.0 + n.miss_curve
        if n.miss_lines and self._nearby is not None:
            p *= 1.0 + n.miss_lines * self._nearby(self.x, self.y, self.t)
        return min(1.0, p)

    def _begin_turn(self, way: str, after: float) -> None:
        """Drive on until the centre is over the junction, then pivot towards ``way``."""
        latency = self.rng.uniform(0, self.noise.latency_s) if self.noise.latency_s else 0.0
        if way == BACK:
            self._move = Move(math.pi)
            self._after_uturn = Mode.FOLLOW
            self.mode = Mode.UTURN
            return
        self._move = Move(max(0.0, self.spec.sensor_ahead_mm - after), way, latency=latency)
        self.mode = Mode.ADVANCE

    def _pivot_step(self, dt: float) -> float:
        move = self._move
        if self.t < move.delay:
            return 0.0
        sign = -1.0 if move.way == LEFT else 1.0
        middle = np.abs(np.asarray(self.spec.sensor_offsets_mm)) <= 1e-9
        if move.turned >= math.radians(60) and (self.line & middle).any():
            self.mode = Mode.FOLLOW
            self._lost = 0.0
            self._settle = self.spec.settle_mm
            self._settle_all = False
            return 0.0
        if move.turned >= math.radians(135):
            self._event("lost", during="turn")
            self.mode, self.busy, self.result = Mode.IDLE, False, "line end"
            return 0.0
        step = self.spec.turn_rate * dt
        move.turned += step
        return sign * step / dt

    def _line_end(self) -> None:
        p = self.noise.oblique_end_p * self.light
        if p and (self._in_curve or self._axis_off() > math.radians(20)) and self.rng.random() < p:
            # A line end met while turning, not recognised as one: it turns round instead.
            self._event("line end", seen="no: turns round")
            self._move = Move(math.pi, ends="line end")
            self._after_uturn = Mode.IDLE
            self.mode = Mode.UTURN
            return
        self._event("line end")
        length = self.spec.overshoot_mm(self._speed())
        if self.noise.overshoot_sd:
            length *= max(0.2, 1 + self.rng.normal(0, self.noise.overshoot_sd))
        self._move = Move(length)
        self.mode = Mode.COAST

    def _random_way(self, ways) -> str:
        options = sorted(ways)
        return options[int(self.rng.integers(len(options)))] if options else STRAIGHT

    def _read_code(self) -> None:
        """Standing still: collect runs of colors under the front and look for one whole loop of
        the U-turn code."""
        runs = self._code
        if runs and runs[-1][0] == self.front:
            return
        runs.append([self.front, self.t])
        del runs[:-7]
        # runs[-1] just began; runs[-5:-1] ended complete if runs[-6] exists before them (the
        # first run seen may have started before the robot stopped: it does not count).
        if len(runs) < 6:
            return
        complete = runs[-5:-1]
        colors = tuple(r[0] for r in complete)
        lasted = [runs[k + 1][1] - runs[k][1] for k in range(len(runs) - 5, len(runs) - 1)]
        d = self.spec.code_color_s
        looking = self._rest_since is None or self.t - self._rest_since <= self.noise.code_window_s
        if looking and _is_rotation(colors, UTURN_CODE) and all(0.4 * d <= s <= 2.5 * d for s in lasted):
            self._event("code", code="u-turn")
            self._after_uturn = self.mode if self.mode in (Mode.IDLE, Mode.AWAIT) else Mode.IDLE
            if self.mode == Mode.WAIT:
                self._after_uturn = Mode.WAIT
            self._move = Move(math.pi)
            self.mode = Mode.UTURN
            self._code = []

    def _flashing(self) -> bool:
        """Whether code colors flash under the robot just now (two changes within 2.5 colors)."""
        runs, window = self._code, 2.5 * self.spec.code_color_s
        return (len(runs) >= 3 and self.t - runs[-2][1] <= window
                and runs[-1][0] in UTURN_CODE and runs[-2][0] in UTURN_CODE)

    def _event(self, kind: str, **info) -> None:
        self.events.append(Event(self.t, kind, self.x, self.y, self.heading, tuple(sorted(info.items()))))


def _is_rotation(seq: tuple, loop: tuple) -> bool:
    n = len(loop)
    return len(seq) == n and any(seq == loop[k:] + loop[:k] for k in range(n))


def sense_all(robots: list[Robot], surface: Surface | SceneIndex, t: float) -> None:
    """Read the sensors of every robot with one scene query (the fast path of a run)."""
    if not robots:
        return
    spec = robots[0].spec
    if any(r.spec is not spec for r in robots):
        for r in robots:
            r.sense(surface, t)
        return
    pose = np.array([(r.x, r.y, r.heading) for r in robots])
    c, s = np.cos(pose[:, 2:3]), np.sin(pose[:, 2:3])
    ahead = np.append(np.full(len(spec.sensor_offsets_mm), spec.sensor_ahead_mm), spec.color_ahead_mm)
    side = np.append(np.asarray(spec.sensor_offsets_mm), 0.0)
    # Same layout as RobotSpec.sensor_points: ahead along the heading, side to the left (s, -c).
    x = pose[:, 0:1] + ahead * c + side * s
    y = pose[:, 1:2] + ahead * s - side * c
    shift = np.array([r.sensor_shift for r in robots])
    if shift.any():
        x = x + shift[:, 0:1] * c + shift[:, 1:2] * s
        y = y + shift[:, 0:1] * s - shift[:, 1:2] * c
    points = np.stack([x.ravel(), y.ravel()], axis=1)
    n = len(ahead)
    if isinstance(surface, SceneIndex):
        reading = surface.sense(points, t)
        line, color = reading.line.reshape(-1, n), reading.color.reshape(-1, n)
    else:
        color = np.asarray(surface.colors(points, t)).reshape(-1, n)
        line = color != WHITE
    sensors = line[:, :-1]
    colors = color[:, -1].tolist()
    middle = len(spec.sensor_offsets_mm) // 2
    fronts = color[:, middle].tolist()
    for k, (robot, row) in enumerate(zip(robots, sensors.tolist())):
        robot.take_reading(sensors[k], colors[k], [i for i, seen in enumerate(row) if seen], fronts[k])


__all__ = ["RobotSpec", "Robot", "Mode", "STILL", "Move", "Scan", "Event", "sense_all",
           "LEFT", "STRAIGHT", "RIGHT", "BACK", "WAYS", "UTURN_CODE"]
