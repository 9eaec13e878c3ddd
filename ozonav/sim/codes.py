"""Reading the flashing U-turn Color Code (thesis 2.3.1, 5.2) while the robot stands.

After one whole loop of the code under the front (red, yellow, cyan, yellow, each about
``code_color_s``) the robot turns round; colors flashing under a standing robot are a code being
read, not a line to follow.
"""

from __future__ import annotations

import math

from .body import Mode, Move
from .inject import forced
from .sensing import COLORS

#: The flashing U-turn Color Code (thesis 2.3.1), as color indices.
UTURN_CODE: tuple[int, ...] = tuple(COLORS.index(c) for c in ("red", "yellow", "cyan", "yellow"))


class CodeReadingMixin:
    """Code reading for :class:`~ozonav.sim.robot.Robot` (uses ``front``, ``t``, ``mode``, ``_code``)."""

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
        looking = looking and not (self.faults and forced(self, "code"))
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


def _is_rotation(seq: tuple, loop: tuple) -> bool:
    n = len(loop)
    return len(seq) == n and any(seq == loop[k:] + loop[:k] for k in range(n))


__all__ = ["CodeReadingMixin", "UTURN_CODE"]
