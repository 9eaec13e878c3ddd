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
- a *line end* (no line under the array) makes it run straight on and stop (7 mm past where its
  sensors lost the line, whatever its speed): the origin of the kiss and wait-on-turn problems
  (thesis 4.2.2.2-3);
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
>>> bot.result, round(bot.x)      # sensors 7 mm ahead lose the line at 100, then it runs on 7 mm
('line end', 101)
"""

from __future__ import annotations

import math

import numpy as np

from .body import BACK, LEFT, RIGHT, STILL, STRAIGHT, WAYS, Event, Mode, Move, RobotSpec, Scan
from .codes import UTURN_CODE, CodeReadingMixin
from .following import LineFollowingMixin
from .noise import Noise
from .sensing import SceneIndex, Surface, WHITE
from .sensors import SensorsMixin, sense_all


class Robot(SensorsMixin, LineFollowingMixin, CodeReadingMixin):
    """One simulated Ozobot: its pose, its firmware state and what it has done.

    The behaviour drives it through :meth:`begin_follow`, :meth:`begin_wait`, :meth:`stop_motors`,
    :meth:`pick` and :attr:`speed`; :meth:`step` advances it by one time step, sensing first.

    Parameters
    ----------
    rng
        Draws the robot's imperfections; without one the robot is ideal whatever ``noise`` says.
    light
        The run's light and calibration factor on the sensing chances (:meth:`Noise.light`).
    """

    def __init__(self, spec: RobotSpec, x: float, y: float, heading: float, *, noise: Noise | None = None,
                 rng: np.random.Generator | None = None, light: float = 1.0):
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
        self.light = light
        self._in_curve = False                      # following a curve (heading well off the axes)
        self._curve_sign = 0.0
        self._ended: tuple[float, bool] | None = None   # the last line end: (time, on a curve)
        self._since_curve = math.inf                # mm driven since it left a curve
        self._curve_at = -math.inf                  # odometer where it was last well into a curve
        self._blind = 0.0                           # mm it will not see the line for
        self._rest_since: float | None = 0.0        # standing still since (s)
        self._started = False
        self._seen_at: float | None = None
        self.faults: dict[str, float] = {}          # failures forced from a time (ozonav.sim.inject)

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
            if self.mode not in STILL:
                self._code = []
            self.mode = Mode.IDLE

    def standing_without_line(self) -> bool:
        """Standing still (not at an intersection) with no line under the line sensors."""
        return self.mode in (Mode.IDLE, Mode.AWAIT) and not self._on

    def pick(self, way: str) -> None:
        """Choose the way to take at the current intersection (``straight``, ``left``, ``right``)."""
        if way not in (*WAYS, BACK):
            raise ValueError(f"pick_direction: expected one of left, straight, right, back, not {way!r}")
        self.picked = way

    def knock_off(self) -> None:
        """Pushed by another robot: it leaves its line and stops for good (severe collision)."""
        self.mode, self.busy, self.result = Mode.OFF, False, "knocked off"

    # -- simulation ------------------------------------------------------------------------------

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
            elif mode == Mode.AWAIT and self._on and self._seen_at is None and self._caught_head():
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

    def _event(self, kind: str, **info) -> None:
        self.events.append(Event(self.t, kind, self.x, self.y, self.heading, tuple(sorted(info.items()))))


__all__ = ["RobotSpec", "Robot", "Mode", "STILL", "Move", "Scan", "Event", "sense_all",
           "LEFT", "STRAIGHT", "RIGHT", "BACK", "WAYS", "UTURN_CODE"]
