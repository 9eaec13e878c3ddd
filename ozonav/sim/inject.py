"""Failures forced on a run: one robot, one mechanism, from a given time (for tests and benches).

A :class:`Fault` makes one of the robot's failure mechanisms happen for certain at its first
chance from ``at`` seconds after Start; everything else about the run (its seed, its noise) is
unchanged, and the random draws the mechanism makes anyway are still made, so a run with a fault
is the same run as without it up to the fault. Which class the run then fails with is still the
simulator's judgement (:func:`ozonav.sim.failures.classify`): a fault is a cause, the class is
the ground truth. The fault shows in the robot's events as ``fault`` (its time and kind).

==============  =============================================================================
``lift``        its first meeting with another robot while both drive towards each other
                lifts a wheel (a severe collision, SC; :attr:`Noise.lift_p`)
``miss``        it does not notice the first intersection it comes to (MI; :attr:`Noise.miss_p`)
``code``        it reads no U-turn Color Code from ``at`` on (CC; :attr:`Noise.code_window_s`)
``guide_end``   the first line end it meets askew is not recognised: it turns round (WoT;
                :attr:`Noise.guide_end_p`)
``curve_exit``  leaving its first curve, it turns too far and loses the line (EC;
                :attr:`Noise.curve_exit_p`)
==============  =============================================================================

>>> Fault("stall", 0, 1.0)
Traceback (most recent call last):
ozonav.errors.ConfigError: unknown fault 'stall'; known: lift, miss, code, guide_end, curve_exit
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ConfigError

#: The faults and the thesis class each is meant to cause.
FAULTS: dict[str, str] = {"lift": "SC", "miss": "MI", "code": "CC", "guide_end": "WoT", "curve_exit": "EC"}
#: Faults that last from ``at`` on instead of acting once.
LASTING = ("code",)


@dataclass(frozen=True)
class Fault:
    """Force mechanism ``kind`` (:data:`FAULTS`) on ``robot`` (0-based) at its first chance from ``at`` s."""

    kind: str
    robot: int
    at: float = 0.0

    def __post_init__(self):
        if self.kind not in FAULTS:
            raise ConfigError(f"unknown fault {self.kind!r}; known: {', '.join(FAULTS)}")
        if isinstance(self.robot, bool) or not isinstance(self.robot, int) or self.robot < 0:
            raise ConfigError(f"a fault's robot must be a whole number >= 0 (counted from 0), not {self.robot!r}")
        if not isinstance(self.at, (int, float)) or not math.isfinite(self.at) or self.at < 0:
            raise ConfigError(f"a fault's time must be a number of seconds >= 0, not {self.at!r}")


def arm(robots, faults: tuple[Fault, ...]) -> None:
    """Give each robot its faults (``robot.faults``: kind -> from when)."""
    for f in faults:
        if f.robot >= len(robots):
            raise ConfigError(f"a fault for robot {f.robot} (counted from 0), but the plan has {len(robots)} robots")
        robots[f.robot].faults[f.kind] = float(f.at)


def forced(robot, kind: str) -> bool:
    """Whether fault ``kind`` acts on ``robot`` now (at ``robot.t``); a one-off fault is used up."""
    at = robot.faults.get(kind)
    if at is None or robot.t + 1e-9 < at:
        return False
    if kind not in LASTING:
        del robot.faults[kind]
        robot._event("fault", fault=kind)
    elif not any(e.kind == "fault" for e in robot.events):
        robot._event("fault", fault=kind)
    return True


__all__ = ["FAULTS", "Fault", "arm", "forced"]
