"""Version 4's changes on constructed cases, run by the virtual robot: each removes the failure it
was made for (docs/DISPLAY-RULES.md, version 4)."""

import math

import pytest

from ozonav.display.version4 import Version4
from ozonav.grid import Grid, Instance
from ozonav.sim import run_once, simulate

OFF = Version4.off()


def staircase(curves: int):
    """In from the left to (1, 0), a wait on a turn there, then ``curves`` turn tiles in a row (a
    staircase down and right, no bars), one straight tile and the goal."""
    path, x, y = [(0, 0), (1, 0), (1, 0)], 1, 0
    for k in range(curves):
        y, x = (y + 1, x) if k % 2 == 0 else (y, x + 1)
        path.append((x, y))
    path += [(x, y + 1), (x, y + 2)] if curves % 2 == 0 else [(x + 1, y), (x + 2, y)]
    width, height = max(p[0] for p in path) + 1, max(p[1] for p in path) + 1
    return Instance(Grid(width, height), starts=[path[0]], goals=[path[-1]]), [path]


@pytest.mark.parametrize("curves", [3, 4, 6])
def test_ideal_robots_keep_up_with_a_run_of_curves_after_a_wait_on_a_turn_on_the_faithful_version_3(curves):
    # On the display before version 3 was made the prototype's (a next line from the middle at the
    # departure), an ideal robot set off reading white at 21.6 mm/s and fell a tail behind four or
    # more curves (EC): white_at_blue_speed's case. The prototype draws the next line from the
    # entry edge half a step before the departure and the first curve 48 degrees ahead of its head:
    # ideal robots keep up on version 3, and on version 4 with or without the switch.
    inst, plan = staircase(curves)
    assert run_once(inst, plan, version=3, noise="none").outcome == "success"
    for white in (False, True):
        v4 = Version4(white_at_blue_speed=white, blue_at_curve_speed=False)
        assert run_once(inst, plan, version=4, v4=v4, noise="none").outcome == "success"


def guide_end_angles(v4: Version4) -> tuple[list[float], int]:
    """Degrees off square at which 16 calibrated robots meet the end of a wait on a turn's guide
    (every run gets there), and how many runs failed."""
    inst = Instance(Grid(3, 3), starts=[(0, 0)], goals=[(1, 2)])
    runs = simulate(inst, [[(0, 0), (1, 0), (1, 0), (1, 1), (1, 2)]], version=4, v4=v4, runs=16, seed=0).results
    angles = []
    for r in runs:
        end = next(e for e in r.events[0] if e.kind == "line end")        # the first: the guide's
        assert 50 < end.x < 100 and end.y < 50
        h = end.heading % (math.pi / 2)
        angles.append(math.degrees(min(h, math.pi / 2 - h)))
    return angles, sum(r.outcome != "success" for r in runs)


def test_the_guide_along_the_next_move_is_met_square():
    # Version 3's guide (the prototype's) ends in a stroke 74 degrees off the entry direction: the
    # array leaves it askew, 4-16 degrees off square (10 on average), and 6 of 16 calibrated robots
    # fail (2 before the moving ends were the prototype's: the arc that leaves the wait ends square
    # at its head now, no longer 0-7.5 mm ahead of it). Version 4's turns at the middle (the robot
    # pivots) and runs 15 mm along the next move's line: met within 10 degrees, 4 on average, and no
    # run fails.
    askew, failed = guide_end_angles(OFF)
    assert min(askew) > 3 and sum(askew) / len(askew) > 8 and failed == 6
    square, failed = guide_end_angles(Version4(guide_along_next_move=True))
    assert max(square) < 12 and sum(square) / len(square) < 6 and failed == 0
