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


@pytest.mark.parametrize("curves", [4, 6])
def test_setting_off_at_the_blue_speed_keeps_up_with_a_run_of_curves_after_a_wait_on_a_turn(curves):
    # Parked at the end of the guiding line, beside its next line, the robot's colour sensor sees
    # white when the line appears: the thesis program sets off at 21.6 mm/s and, with no bar on
    # the curves, falls a whole tail behind the 24.2 mm/s head (EC) even as an ideal robot.
    inst, plan = staircase(curves)
    v3 = run_once(inst, plan, version=3, noise="none")
    v4 = run_once(inst, plan, version=4, v4=Version4(white_at_blue_speed=True, blue_at_curve_speed=False),
                  noise="none")
    assert (v3.outcome, v3.failure.kind) == ("failure", "EC")
    assert v4.outcome == "success"
    assert run_once(inst, plan, version=4, v4=OFF, noise="none").outcome == "failure"


def test_three_curves_after_a_wait_on_a_turn_work_on_both():
    inst, plan = staircase(3)             # the evacuation's robot 3: ideal robots run it on version 3
    assert run_once(inst, plan, version=3, noise="none").outcome == "success"
    assert run_once(inst, plan, version=4, noise="none").outcome == "success"


def guide_end_angles(v4: Version4) -> list[float]:
    """Degrees off square at which 16 calibrated robots meet the end of a wait on a turn's guide."""
    inst = Instance(Grid(3, 3), starts=[(0, 0)], goals=[(1, 2)])
    runs = simulate(inst, [[(0, 0), (1, 0), (1, 0), (1, 1), (1, 2)]], version=4, v4=v4, runs=16, seed=0).results
    angles = []
    for r in runs:
        assert r.outcome == "success"
        end = next(e for e in r.events[0] if e.kind == "line end")        # the first: the guide's
        assert 50 < end.x < 100 and end.y < 50
        h = end.heading % (math.pi / 2)
        angles.append(math.degrees(min(h, math.pi / 2 - h)))
    return angles


def test_the_guide_along_the_next_move_is_met_square():
    # Version 3's guide ends diagonally: the array leaves it corner first, about 40 degrees askew
    # (a line end the firmware may not see as one, thesis 5.2: WoT). Version 4's turns at the
    # middle (the robot pivots) and runs 15 mm along the next move's line: met within 20 degrees,
    # 5 on average.
    assert min(guide_end_angles(OFF)) > 35
    square = guide_end_angles(Version4(guide_along_next_move=True))
    assert max(square) < 20 and sum(square) / len(square) < 6
