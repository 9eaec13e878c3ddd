"""Checkers of notebooks 06 (oscillations), 07-08 (screen and robots) and 09 (experiments)."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np

from ..grid import Grid
from ..types import Path
from ._common import Verdict, SEED, _call, _verdict, random_plan
from ._guard import OSCILLATIONS, TURNS

def check_oscillation_finder(find: Callable[[Path], Iterable[int]], *, trials: int = 200) -> Verdict:
    """``find(path)``: the times ``t`` at which the agent stands on B in an A -> B -> A with no wait."""
    from ..maneuvers import is_oscillation, visits
    rng = np.random.default_rng(SEED + 6)
    grid = Grid(3, 3)
    for _ in range(trials):
        path = random_plan(rng, grid, 1, int(rng.integers(2, 9)))[0]
        expected = [v.arrive for v in visits(path) if is_oscillation(v)]
        ok, got = _call(find, path, seconds=5, forbid=OSCILLATIONS, cause=f"on path {path}: " "a loop that never reaches its end (an index never increased, or no bound).")
        if not ok:
            return _verdict(False, got, "call it like find(path) with a list of (x, y) cells.")
        try:
            got = sorted(int(t) for t in got)
        except (TypeError, ValueError):
            return _verdict(False, f"find returned {got!r}, not a list of times.")
        if got != expected:
            return _verdict(False, f"path {path}: oscillations at t={expected}, you found t={got}.",
                            "an oscillation is path[t-1] == path[t+1] != path[t]; a wait on B (path[t+1] == path[t]) "
                            "is not one.")
    return _verdict(True, f"your finder agrees with ozonav.maneuvers on {trials} random paths.")


# --- 07-08 from plan to screen, the robot display ------------------------------------------------

def check_robot_speed(config, answer: float) -> Verdict:
    """The black line speed (mm/s) a robot needs to keep up with ``config``'s animation."""
    from ..display.config import robot_speeds
    expected = robot_speeds(config)["black"]
    if isinstance(answer, (int, float)) and not isinstance(answer, bool) and abs(answer - expected) <= 0.05:
        return _verdict(True, f"{expected} mm/s: one {config.tile_mm:g} mm tile per {config.step_time_s:g} s step.")
    return _verdict(False, f"{answer!r} mm/s is not the black speed of this configuration.",
                    "on black the robot must move one tile per plan step: tile size / step time.")


def check_tile_pixels(screen, tile_mm: float, answer: float) -> Verdict:
    """How many device pixels one tile of ``tile_mm`` millimetres takes on ``screen``.

    The rule is the mean of the width and height densities (:attr:`Screen.px_per_mm`). On a real
    screen the two densities differ by well under one pixel per tile, so the tolerance is a quarter
    of that difference (at most 0.5 px): the width-only and height-only answers are told apart.
    """
    expected = tile_mm * screen.px_per_mm
    one_way = {"the width": tile_mm * screen.width_px / screen.width_mm,
               "the height": tile_mm * screen.height_px / screen.height_mm}
    gap = min(abs(v - expected) for v in one_way.values())
    tolerance = min(0.5, gap / 4) if gap else 0.5
    if not isinstance(answer, (int, float)) or isinstance(answer, bool):
        return _verdict(False, f"{answer!r} is not a number of pixels.", "give a number, e.g. 50 * ....")
    if abs(answer - expected) <= tolerance:
        return _verdict(True, f"{expected:.2f} px ({screen.px_per_mm:.3f} px per mm, the mean of both directions).")
    for side, value in one_way.items():
        if abs(answer - value) <= tolerance:
            return _verdict(False, f"{answer:g} px uses the pixel density of {side} only ({value:.2f} px).",
                            "the display averages the densities of width and height (screen.px_per_mm): "
                            "a screen's pixels are rarely exactly square.")
    return _verdict(False, f"{answer!r} px is not one {tile_mm:g} mm tile on this screen.",
                    "pixels per mm = resolution / physical size, averaged over width and height "
                    "(screen.width_px / screen.width_mm ...); then times the tile size.")


def check_memorized_steps(path: Path, answer: Iterable[str]) -> Verdict:
    """A path as memorized-path instructions (``forward``, ``left``, ``right``, ``back``, ``wait``
    per plan step; the robot starts facing its first move; waits at the goal are left out)."""
    from ..ozoblockly import memorized_steps
    expected = [s.action for s in memorized_steps(path) for _ in range(s.count)]
    got = list(answer)
    if got == expected:
        return _verdict(True, f"{len(expected)} instructions: " + ", ".join(expected) + ".")
    first = next((i for i, (a, b) in enumerate(zip(got, expected)) if a != b), min(len(got), len(expected)))
    return _verdict(False, f"instruction {first + 1} should be {expected[first] if first < len(expected) else 'nothing'!r}"
                    f", you wrote {got[first] if first < len(got) else 'nothing'!r}.",
                    "turns are relative to where the robot faces after its last move; y grows down the "
                    "screen, so facing right (+x), a move down (+y) is a right turn.")


# --- 09 experiments ---------------------------------------------------------------------------------

def check_turn_counter(turns: Callable[[Path], int], *, trials: int = 200) -> Verdict:
    """``turns(path)``: 90-degree turns made without waiting (thesis Table 5.2 "Turns")."""
    from ..maneuvers import is_turn, visits
    rng = np.random.default_rng(SEED + 9)
    grid = Grid(4, 4)
    for _ in range(trials):
        path = random_plan(rng, grid, 1, int(rng.integers(2, 10)))[0]
        expected = sum(map(is_turn, visits(path)))
        ok, got = _call(turns, path, seconds=5, forbid=TURNS, cause=f"on path {path}: " "a loop that never reaches its end (an index never increased, or no bound).")
        if not ok:
            return _verdict(False, got, "call it like turns(path) with a list of (x, y) cells.")
        if got != expected:
            return _verdict(False, f"path {path} has {expected} turn{'s' * (expected != 1)} without a wait; you counted {got!r}.",
                            "compare the direction into a cell with the direction out of it; a wait in between "
                            "makes it a wait on a turn, not a turn, and a U-turn is not a turn.")
    return _verdict(True, f"your turn counter agrees with ozonav.maneuvers on {trials} random paths.")


__all__ = ['check_oscillation_finder', 'check_robot_speed', 'check_tile_pixels', 'check_memorized_steps', 'check_turn_counter']
