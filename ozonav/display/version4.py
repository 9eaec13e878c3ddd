"""Display version 4: our improvements over ESO-OzoNav 3, each switchable (:class:`Version4`)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Version4:
    """Our improvements over ESO-OzoNav 3 (display version 4), each switchable.

    Each answers a failure class of thesis Table 5.3 (``docs/DISPLAY-RULES.md``, version 4). With
    every switch off (``Version4.off()``) version 4 draws exactly version 3.

    double_bar_before_turn
        A second blue bar half way between the last two bars before a turn. Missed intersections
        (MI) fail a run when the robot misses the one bar that slows it before a curve; with two,
        a robot that misses one still reads blue at the other, only 8 mm earlier.
    slow_before_stop
        Treat every stop (a wait, the goal, a U-turn, a wait on a turn) like a turn: its last bar
        and the line after it are blue. Every robot then arrives at the slow speed and coasts the
        same short way, so it stops on the U-turn code (CC) and parks on its guiding line (WoT).
    code_delay_s
        Start the U-turn code this long after the scheduled arrival (it still shows ``code_s``, or
        until the agent leaves). A robot rides behind its segment's head, so a late one would
        otherwise find the code half over (CC: read only in part, or read and turned too late).
    """

    double_bar_before_turn: bool = False   # measured: it costs EC on the roundabout (DISPLAY-RULES.md)
    slow_before_stop: bool = True
    code_delay_s: float = 0.4

    def __post_init__(self) -> None:
        from ..errors import ConfigError
        for name in ("double_bar_before_turn", "slow_before_stop"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"{name} must be true or false, not {getattr(self, name)!r}")
        delay = self.code_delay_s
        if isinstance(delay, bool) or not isinstance(delay, (int, float)) or not 0 <= delay < 10:
            raise ConfigError(f"code_delay_s must be a number of seconds from 0 to 10, not {delay!r}")

    @classmethod
    def off(cls) -> "Version4":
        """Every improvement switched off: version 4 is then version 3."""
        return cls(double_bar_before_turn=False, slow_before_stop=False, code_delay_s=0.0)


__all__ = ["Version4"]
