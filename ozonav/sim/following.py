"""Line following: steering on the line position under the array, junctions (scan, pick, pivot), line ends, curves.

The firmware's part of :class:`~ozonav.sim.robot.Robot` that drives along a line: it steers on the
line sensors, notices a junction when the line is wide, judges its ways, pivots towards a side
way, coasts on after a line end, and notes curves (where its imperfections bite, see
:class:`~ozonav.sim.noise.Noise`). :mod:`ozonav.sim.robot` describes the rules.
"""

from __future__ import annotations

import math

import numpy as np

from .body import BACK, LEFT, RIGHT, STRAIGHT, Mode, Move, Scan
from .inject import forced


#: A line that comes back under a robot this soon (s) after it met a line end on a curve is its
#: segment's head moving on: the robot had caught up with it (:meth:`LineFollowingMixin._caught_head`).
REAPPEAR_S = 0.5
#: A line end within this distance (mm) of where the heading was last 30 degrees off the grid is met
#: on a curve (three quarters of a curve tile's 39 mm arc: a robot catching its head cuts the curve).
CURVE_MM = 30.0


class LineFollowingMixin:
    """Line following for :class:`~ozonav.sim.robot.Robot` (uses its state set in ``__init__``)."""

    def _axis_off(self) -> float:
        """How far (rad) the heading is from the nearest grid axis."""
        h = self.heading % (math.pi / 2)
        return min(h, math.pi / 2 - h)

    def _track_curve(self, ds: float, turn: float) -> None:
        """Note entering and leaving curves (the heading turns well off the grid axes and back)."""
        off = self._axis_off()
        if off > math.radians(30):
            self._curve_at = self.odometer
            self._in_curve = True
            self._curve_sign = math.copysign(1.0, turn) if turn else self._curve_sign
        elif self._in_curve and off < math.radians(10):
            self._in_curve = False
            self._since_curve = 0.0
            p = self.noise.curve_exit_p * self.light
            drawn = bool(p and self.rng.random() < p)
            if forced(self, "curve_exit") or drawn:
                # It keeps turning too far and for a moment sees no line: it leaves the curve off it.
                self._event("curve exit")
                self.heading += self._curve_sign * math.radians(self.noise.exit_deg)
                self._blind = self.noise.blind_mm
        else:
            self._since_curve += ds

    def _speed(self) -> float:
        return self.speed * self.spec.speed_gain * self.speed_factor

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
        # The arc through the line point (a ahead, e to the left); left = negative. While the line
        # is under the middle of the array the firmware centres it steer_gain times harder (on a
        # curve the sensors ride the line); further out (a sharp corner) pure pursuit.
        gain = self.spec.steer_gain if abs(e) <= self.spec.fine_mm else 1.0
        turn = -v * gain * 2 * e / (a * a + e * e)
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
            drawn = bool(self.noise.miss_p and self.rng.random() < self._miss_chance())
            if forced(self, "miss") or drawn:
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
        askew = self._in_curve or self._axis_off() > math.radians(20)
        p = self.noise.guide_end_p * self.light
        drawn = bool(p and askew and self.rng.random() < p)
        if askew and (forced(self, "guide_end") or drawn):
            # A line end met askew (the diagonal end of a guiding line), not recognised as one: it
            # turns round instead (Noise.guide_end_p).
            self._event("line end", seen="no: turns round")
            self._turn_round()
            return
        # On a curve: its heading was 30 degrees or more off the grid within the last CURVE_MM
        # driven (the middle of a curve tile's 39 mm arc is 45 degrees off; a run of curves passes
        # the axes at every tile edge, a robot set off askew from a stop is a few degrees off).
        self._ended = (self.t, self.odometer - self._curve_at <= CURVE_MM)
        self._event("line end")
        length = self.spec.overshoot_mm(self._speed())
        if self.noise.overshoot_sd:
            length *= max(0.2, 1 + self.rng.normal(0, self.noise.overshoot_sd))
        self._move = Move(length)
        self.mode = Mode.COAST

    def _turn_round(self) -> None:
        """Turn round on the spot, ending the running command with a line end."""
        self._move = Move(math.pi, ends="line end")
        self._after_uturn = Mode.IDLE
        self.mode = Mode.UTURN

    def _caught_head(self) -> bool:
        """A line came back under the robot within ``REAPPEAR_S`` of a line end it met on a curve:
        it had caught up with its segment's head, which moved on along the curve, and the line
        reappears askew beside a robot still stopping. With the chance ``Noise.oblique_end_p``
        the firmware does not take it up again and turns round (see :class:`~ozonav.sim.noise.Noise`)."""
        ended, self._ended = self._ended, None
        if ended is None or not ended[1] or self.t - ended[0] > REAPPEAR_S:
            return False
        p = self.noise.oblique_end_p * self.light
        if p and self.rng.random() < p:
            self._event("line end", seen="no: caught its head on a curve, turns round")
            self._turn_round()
            return True
        return False

    def _random_way(self, ways) -> str:
        options = sorted(ways)
        return options[int(self.rng.integers(len(options)))] if options else STRAIGHT


__all__ = ["LineFollowingMixin"]
