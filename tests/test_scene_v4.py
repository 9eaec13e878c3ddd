"""Display version 4: version 3 with our switchable improvements, read through color_at."""

import math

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
SLOW = Version4(slow_before_stop=True)
DELAY = Version4(code_delay_s=0.4)
WAIT_ON_TURN = (Instance(Grid(3, 3), starts=[(0, 0)], goals=[(1, 2)]), [[(0, 0), (1, 0), (1, 0), (1, 1), (1, 2)]])


@pytest.mark.parametrize("case", ["turn", "line", "wait_on_turn", "corridor", "ordering_robust", "swap"])
def test_with_every_improvement_off_version_4_is_version_3(case):
    inst, plan = {"turn": TURN, "line": LINE, "wait_on_turn": WAIT_ON_TURN, "corridor": corridor(),
                  "ordering_robust": maps.experiment("ordering_robust"), "swap": maps.experiment("swap")}[case]
    assert timeline(inst, plan, CFG, 4, Version4.off()).items == timeline(inst, plan, CFG, 3).items


def test_version_4_defaults_are_the_measured_ones():
    # The recommended set (docs/DISPLAY-RULES.md, version 4): the program sets off at the blue
    # speed, the guide of a wait on a turn runs along the next move, and a stop's line is drawn to
    # the middle at the departure (as version 3 was drawn when version 4 was measured); nothing
    # else changes the screen: a plan without a wait on a turn looks as on version 3 but for its
    # departures from stops. Every other screen switch still changes it when turned on.
    assert Version4() == Version4(blue_at_curve_speed=False, double_bar_before_turn=False,
                                  two_blue_bars_before_turn=False, slow_before_stop=False, code_delay_s=0.0,
                                  white_at_blue_speed=True, guide_along_next_move=True, stop_line_at_departure=True)
    inst, plan = corridor()
    v3 = timeline(inst, plan, CFG, 3).items
    gap = Version4(white_at_blue_speed=False, guide_along_next_move=False)
    assert timeline(inst, plan, CFG, 4).items == timeline(inst, plan, CFG, 4, Version4()).items
    assert timeline(inst, plan, CFG, 4).items == timeline(inst, plan, CFG, 4, gap).items != v3
    assert timeline(inst, plan, CFG, 4, Version4(stop_line_at_departure=False)).items == v3
    for on in (SLOW, DELAY, Version4(two_blue_bars_before_turn=True)):
        assert timeline(inst, plan, CFG, 4, on).items != v3
    inst, plan = WAIT_ON_TURN
    assert timeline(inst, plan, CFG, 4).items != timeline(inst, plan, CFG, 3).items


def test_a_second_blue_bar_half_way_between_the_last_two_before_a_turn():
    inst, plan = TURN
    v3 = timeline(inst, plan, CFG, 3)
    v4 = timeline(inst, plan, CFG, 4, Version4(double_bar_before_turn=True, slow_before_stop=False))
    # Tile (1, 0) has bars at 61.25, 77.5, 93.75; the turn is on (2, 0).
    assert bar_colors(v3, 85.6) == set() and bar_colors(v4, 85.6) == {BLUE}
    assert bar_colors(v4, 93.75) == {BLUE} and bar_colors(v4, 77.5) == {BLUE, BLACK, RED}
    # The new bar's zone turns blue; before the bar at 77.5 nothing changes.
    assert colors_over_time(v4, (84, 25)) == {BLUE} != colors_over_time(v3, (84, 25))
    assert colors_over_time(v4, (75, 25)) == colors_over_time(v3, (75, 25)) == {BLUE, BLACK, RED}


def test_the_last_two_bars_before_a_turn_blue():
    inst, plan = TURN
    v3 = timeline(inst, plan, CFG, 3)
    v4 = timeline(inst, plan, CFG, 4, Version4(two_blue_bars_before_turn=True))
    # Tile (1, 0) has bars at 61.25, 77.5, 93.75; the turn is on (2, 0). No bar is added.
    assert bar_colors(v3, 77.5) == {BLUE, BLACK, RED} and bar_colors(v4, 77.5) == {BLUE}
    assert bar_colors(v4, 93.75) == bar_colors(v3, 93.75) == {BLUE}
    assert bar_colors(v4, 61.25) == bar_colors(v3, 61.25) == {BLUE, BLACK, RED} and bar_colors(v4, 85.6) == set()
    # The line between them and the bar zone behind the first are blue; before that nothing changes.
    for x in (72, 75, 84, 90):
        assert colors_over_time(v4, (x, 25)) == {BLUE}, x
    assert colors_over_time(v4, (75, 25)) != colors_over_time(v3, (75, 25))
    assert colors_over_time(v4, (60, 25)) == colors_over_time(v3, (60, 25))


def test_the_second_bar_is_only_added_within_the_stretch_since_the_last_turn():
    # Turn on (1, 0) (the start tile before it has no bars: nothing added there), one straight tile
    # (1, 1) with bars at 61.25, 77.5, 93.75 going down, turn on (1, 2): one bar added, at 85.6.
    inst = Instance(Grid(3, 4), starts=[(0, 0)], goals=[(2, 2)])
    plan = [[(0, 0), (1, 0), (1, 1), (1, 2), (2, 2)]]
    tl = timeline(inst, plan, CFG, 4, Version4(double_bar_before_turn=True, slow_before_stop=False))
    ys = [50 + 11.25, 50 + 27.5, 50 + 43.75]
    assert [bar_colors(tl, 85, y) for y in ys] == [{BLUE, BLACK, RED}, {BLUE, BLACK, RED}, {BLUE}]
    assert bar_colors(tl, 85, 85.625) == {BLUE}
    bars = [i for i in tl.items if isinstance(i.shape, Polyline)
            and math.dist(*i.shape.points[:2]) == pytest.approx(CFG.bar_length_mm)]
    assert len({i.shape.points for i in bars}) == 4


def test_slow_before_a_stop():
    inst, plan = LINE                     # the goal (3, 0) is a stop; bars on (1, 0) and (2, 0)
    v3, v4 = timeline(inst, plan, CFG, 3), timeline(inst, plan, CFG, 4, SLOW)
    off = timeline(inst, plan, CFG, 4, Version4(slow_before_stop=False))
    assert bar_colors(v3, 143.75) == bar_colors(off, 143.75) == {BLUE, BLACK, RED}
    assert bar_colors(v4, 143.75) == {BLUE}
    assert bar_colors(v4, 127.5) == {BLUE, BLACK, RED}
    # And the line from it to where it ends, 10.3 mm before the goal's middle.
    for x in (147, 150, 160):
        assert colors_over_time(v4, (x, 25)) == {BLUE}, x
    wot_inst, wot_plan = WAIT_ON_TURN     # a wait on a turn is a stop too: its line in is blue
    assert colors_over_time(timeline(wot_inst, wot_plan, CFG, 4, SLOW), (60, 25)) == {BLUE}


def test_guide_along_next_move_runs_on_to_the_middle_and_15_mm_along_the_next_line():
    inst, plan = WAIT_ON_TURN             # in from the left into (1, 0), middle (75, 25), then down
    v3 = timeline(inst, plan, CFG, 3)
    v4 = timeline(inst, plan, CFG, 4, Version4(guide_along_next_move=True))
    late_in_wait = 2 * STEP - 0.05
    at = lambda tl, p: color_at(scene_at(tl, late_in_wait), p)  # noqa: E731
    d = CFG.stop_offset_mm                # it runs on from where a stop's line ends, 10.3 mm before the middle
    # Straight on past that bend to the middle, then down the next move's line to 25 + 15 mm.
    for p in ((75 - d + 2, 25), (73, 25), (75, 27), (75, 25 + 14.5)):
        assert at(v4, p) == BLUE, p
    assert at(v4, (75, 25 + 15.5)) == WHITE and at(v4, (78, 25)) == WHITE
    assert at(v3, (73, 25)) == WHITE      # version 3 has none of that: its diagonal instead
    stroke = ((75 - 50 / 3 + 75 - 12.5) / 2, 25 + 50 / 3.5 / 2)   # the middle of version 3's stroke
    assert at(v3, stroke) == BLACK and at(v4, stroke) == WHITE     # aged: its stop step is over
    # As in version 3: straight in up to the bend before the head reaches it, the guide shown from
    # when the head reaches the bend until the agent leaves, the next line from the middle then.
    t_bend = (0.5 + 0.5 * (25 - d) / 25) * STEP
    assert color_at(scene_at(v4, t_bend - 0.05), (75 - d - 3, 25)) == BLUE
    assert color_at(scene_at(v4, t_bend - 0.02), (75, 30)) == WHITE
    assert color_at(scene_at(v4, t_bend + 0.02), (75, 30)) == BLUE
    assert color_at(scene_at(v4, 2 * STEP + 0.01), (75, 25 + 14.5)) == WHITE
    guides = lambda tl: [i for i in tl.items if isinstance(i.shape, Polyline) and len(i.shape.points) == 3]  # noqa: E731
    assert len(guides(v4)) == 1 and not guides(v3)


def test_uturn_code_starts_code_delay_s_after_the_arrival():
    inst, plan = corridor()
    codes = lambda tl: [i for i in tl.items if isinstance(i.shape, Circle)]  # noqa: E731
    v3, v4 = codes(timeline(inst, plan, CFG, 3)), codes(timeline(inst, plan, CFG, 4, DELAY))
    arrive, leave = 3 * STEP, 4 * STEP
    assert v3[0].t_on == arrive and v4[0].t_on == pytest.approx(arrive + 0.4)
    assert v4[-1].t_off == pytest.approx(arrive + 0.4 + CFG.code_s) and v4[-1].t_off < leave
    tl = timeline(inst, plan, CFG, 4, DELAY)
    assert color_at(scene_at(tl, arrive + 0.2), (125, 25)) == WHITE
    assert color_at(scene_at(tl, arrive + 0.42), (125, 25)) == RED
    late = timeline(inst, plan, CFG, 4, Version4(code_delay_s=1.0))   # never past the departure
    assert codes(late)[-1].t_off == leave


def test_bad_options_are_refused():
    inst, plan = LINE
    with pytest.raises(ConfigError, match="only apply to version 4"):
        timeline(inst, plan, CFG, 3, Version4())
    with pytest.raises(ConfigError, match="version must be 0, 1, 2, 3 or 4"):
        timeline(inst, plan, CFG, 5)
    for bad in ({"blue_at_curve_speed": 1}, {"double_bar_before_turn": 1}, {"two_blue_bars_before_turn": 0}, {"slow_before_stop": "yes"}, {"code_delay_s": -1},
                {"white_at_blue_speed": None}, {"guide_along_next_move": 1}):
        with pytest.raises(ConfigError):
            Version4(**bad)


def test_the_course_reads_one_recommended_version():
    # Notebooks 07, 08 and 09 use the library's constant, and the robot setup names its program.
    import json
    from pathlib import Path

    from ozonav.display import RECOMMENDED_PROGRAM, RECOMMENDED_VERSION
    root = Path(__file__).resolve().parent.parent
    assert RECOMMENDED_VERSION in (3, 4) and (root / "ozoblockly" / RECOMMENDED_PROGRAM).is_file()
    for name in ("07-from-plan-to-screen", "08-robot-display", "09-experiments"):
        cells = json.loads((root / "notebooks" / f"{name}.ipynb").read_text())["cells"]
        code = "".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
        assert "RECOMMENDED_VERSION" in code, name
    assert f"ozoblockly/{RECOMMENDED_PROGRAM}" in (root / "lessons" / "robot-setup.md").read_text()
