"""Display version 4: version 3 with our switchable improvements, read through color_at."""

import pytest

from conftest import corridor
from ozonav import maps
from ozonav.display.config import BLACK, BLUE, RED, WHITE, DisplayConfig
from ozonav.display.geometry import Circle, Polyline
from ozonav.display.scene import Version4, color_at, scene_at, timeline
from ozonav.errors import ConfigError
from ozonav.grid import Grid, Instance

CFG = DisplayConfig()
STEP = CFG.step_time_s
TIMES = [k * 0.05 for k in range(200)]


def colors_over_time(tl, point):
    return {color_at(scene_at(tl, t), point) for t in TIMES} - {WHITE, CFG.start_tint, CFG.goal_tint}


def bar_colors(tl, x, y=35):
    """Every colour a bar across the path at ``x`` takes (seen off the line, where only bars reach)."""
    return {i.shape.color for i in tl.items if isinstance(i.shape, Polyline)
            and i.shape.width == CFG.bar_width_mm and i.shape.covers((x, y))}


TURN = (Instance(Grid(4, 2), starts=[(0, 0)], goals=[(2, 1)]), [[(0, 0), (1, 0), (2, 0), (2, 1)]])
LINE = (Instance(Grid(4, 1), starts=[(0, 0)], goals=[(3, 0)]), [[(0, 0), (1, 0), (2, 0), (3, 0)]])
WAIT_ON_TURN = (Instance(Grid(3, 3), starts=[(0, 0)], goals=[(1, 2)]), [[(0, 0), (1, 0), (1, 0), (1, 1), (1, 2)]])


@pytest.mark.parametrize("case", ["turn", "line", "wait_on_turn", "corridor", "ordering_robust", "swap"])
def test_with_every_improvement_off_version_4_is_version_3(case):
    inst, plan = {"turn": TURN, "line": LINE, "wait_on_turn": WAIT_ON_TURN, "corridor": corridor(),
                  "ordering_robust": maps.experiment("ordering_robust"), "swap": maps.experiment("swap")}[case]
    assert timeline(inst, plan, CFG, 4, Version4.off()).items == timeline(inst, plan, CFG, 3).items


def test_version_4_differs_from_3_and_defaults_to_every_improvement():
    inst, plan = corridor()
    v4 = timeline(inst, plan, CFG, 4)
    assert v4.items == timeline(inst, plan, CFG, 4, Version4()).items != timeline(inst, plan, CFG, 3).items
    assert Version4() == Version4(blue_bars_before_turn=2, slow_before_stop=True, code_loops=4)


def test_two_blue_bars_before_a_turn():
    inst, plan = TURN
    v3, v4 = timeline(inst, plan, CFG, 3), timeline(inst, plan, CFG, 4)
    # Tile (1, 0) has bars at 62.5, 79.2, 95.8; the turn is on (2, 0).
    assert bar_colors(v3, 95.83) == {BLUE} and bar_colors(v3, 79.17) == {BLUE, BLACK, RED}
    assert bar_colors(v4, 95.83) == {BLUE} and bar_colors(v4, 79.17) == {BLUE}
    assert bar_colors(v4, 62.5) == {BLUE, BLACK, RED}
    # The line from the first of them to the curve stays blue, as after the last one in version 3.
    assert colors_over_time(v4, (85, 25)) == {BLUE} and colors_over_time(v3, (81, 25)) == {BLUE, BLACK, RED}
    assert colors_over_time(v4, (60, 25)) == {BLUE, BLACK, RED}


def test_bars_before_an_earlier_turn_are_not_counted_again():
    # Turn on (1, 0), one straight tile (1, 1) with three bars, turn on (1, 2): only the last two
    # bars of (1, 1) slow the robot for the second turn; none are left for the first.
    inst = Instance(Grid(3, 4), starts=[(0, 0)], goals=[(2, 2)])
    plan = [[(0, 0), (1, 0), (1, 1), (1, 2), (2, 2)]]
    tl = timeline(inst, plan, CFG, 4, Version4(slow_before_stop=False))
    ys = [50 + 50 * (k + 0.75) / 3 for k in range(3)]         # 62.5, 79.2, 95.8 going down
    colors = [bar_colors(tl, 85, y) for y in ys]
    assert colors == [{BLUE, BLACK, RED}, {BLUE}, {BLUE}]


def test_slow_before_a_stop():
    inst, plan = LINE                     # the goal (3, 0) is a stop; bars on (1, 0) and (2, 0)
    v3, v4 = timeline(inst, plan, CFG, 3), timeline(inst, plan, CFG, 4)
    off = timeline(inst, plan, CFG, 4, Version4(slow_before_stop=False))
    assert bar_colors(v3, 145.83) == bar_colors(off, 145.83) == {BLUE, BLACK, RED}
    assert bar_colors(v4, 145.83) == bar_colors(v4, 129.17) == {BLUE}
    assert bar_colors(v4, 112.5) == {BLUE, BLACK, RED}
    # And the line from them to where it ends, 13 mm before the goal's middle.
    for x in (131, 150, 160):
        assert colors_over_time(v4, (x, 25)) == {BLUE}, x
    # A stop on a wait on a turn and on a U-turn gets the same.
    inst, plan = corridor()               # agent 2 waits on (3, 1) coming from the right: no bars before
    wot_inst, wot_plan = WAIT_ON_TURN
    assert colors_over_time(timeline(wot_inst, wot_plan, CFG, 4), (60, 25)) == {BLUE}


def test_uturn_code_shows_four_loops_from_the_arrival():
    inst, plan = corridor()
    codes = lambda tl: [i for i in tl.items if isinstance(i.shape, Circle)]  # noqa: E731
    v3, v4 = codes(timeline(inst, plan, CFG, 3)), codes(timeline(inst, plan, CFG, 4))
    arrive = 3 * STEP
    assert v4[0].t_on == v3[0].t_on == arrive
    assert len(v4) == 16 and v4[-1].t_off == pytest.approx(arrive + 16 * CFG.code_color_s)
    assert v3[-1].t_off == pytest.approx(arrive + CFG.code_s)
    tl = timeline(inst, plan, CFG, 4)
    assert color_at(scene_at(tl, arrive + 0.7), (125, 25)) == WHITE
    assert color_at(scene_at(timeline(inst, plan, CFG, 4, Version4(code_loops=None)), arrive + 0.7),
                    (125, 25)) != WHITE


def test_bad_options_are_refused():
    inst, plan = LINE
    with pytest.raises(ConfigError, match="only apply to version 4"):
        timeline(inst, plan, CFG, 3, Version4())
    with pytest.raises(ConfigError, match="version must be 0, 1, 2, 3 or 4"):
        timeline(inst, plan, CFG, 5)
    for bad in ({"blue_bars_before_turn": 0}, {"slow_before_stop": "yes"}, {"code_loops": 0}):
        with pytest.raises(ConfigError):
            Version4(**bad)
