"""The display scene: map layer, preview, versions 0-3, timing and colors, read through color_at."""

import math

import pytest

from conftest import corridor
from ozonav.display.config import BLACK, BLUE, CYAN, RED, WHITE, YELLOW, DisplayConfig
from ozonav.display.geometry import Circle, Polygon, Polyline
from ozonav.display.waits import line_end_mm
from ozonav.display.scene import PREVIEW_DOT, ROBOT_COLORS, classify_color, color_at, scene_at, timeline
from ozonav.errors import ConfigError, PlanError
from ozonav.grid import Grid, Instance, wall

CFG = DisplayConfig()
STEP, TAIL, SPEED = CFG.step_time_s, CFG.tail_s, CFG.tile_mm / CFG.step_time_s


def at(tl, t, point):
    return color_at(scene_at(tl, t), point)


def line_4x1(path=None):
    inst = Instance(Grid(4, 1), starts=[(0, 0)], goals=[(3, 0)])
    return inst, [path or [(0, 0), (1, 0), (2, 0), (3, 0)]]


# --- map layer -------------------------------------------------------------------------------

def test_walls_on_missing_edges_and_around_the_perimeter():
    walled = Instance(Grid(2, 1, walls={wall((0, 0), (1, 0))}), starts=[], goals=[])
    open_ = Instance(Grid(2, 1), starts=[], goals=[])
    tw, to = timeline(walled, None), timeline(open_, None)
    assert at(tw, 0, (50, 25)) == BLACK and at(tw, 0, (50.9, 25)) == BLACK and at(tw, 0, (51.2, 25)) == WHITE
    assert at(to, 0, (50, 25)) == WHITE
    for p in [(25, 0.5), (25, 49.5), (0.5, 25), (99.5, 25), (0.2, 0.2), (99.8, 49.8)]:
        assert at(to, 0, p) == BLACK, p
    assert at(to, 0, (25, 2.3)) == WHITE  # walls are 2 mm wide


def test_blocked_tiles_are_light_and_walled():
    inst = Instance(Grid(3, 1, blocked={(1, 0)}), starts=[], goals=[])
    tl = timeline(inst, None)
    assert classify_color(at(tl, 0, (75, 25))) == "white"       # a robot does not follow it
    assert at(tl, 0, (75, 25)) != WHITE                          # but people see it
    assert at(tl, 0, (50, 25)) == BLACK and at(tl, 0, (100, 25)) == BLACK  # walls stop a robot
    two = Instance(Grid(3, 1, blocked={(1, 0), (2, 0)}), starts=[], goals=[])
    assert at(timeline(two, None), 0, (100, 25)) != BLACK        # no wall between two blocked tiles


def test_start_goal_tints_and_checker_are_unreadable():
    inst = Instance(Grid(3, 1), starts=[(0, 0), (2, 0)], goals=[(1, 0), (2, 0)])
    tl = timeline(inst, None)
    assert at(tl, 0, (25, 25)) == CFG.start_tint and at(tl, 0, (75, 25)) == CFG.goal_tint
    checker = {at(tl, 0, (100 + x + 0.5, 10 + y + 0.5)) for x in range(3, 45, 3) for y in range(0, 30, 3)}
    assert checker == {CFG.start_tint, CFG.goal_tint}
    for color in (CFG.start_tint, CFG.goal_tint):
        assert classify_color(color) == "white"


def test_tile_borders_are_optional_and_light():
    inst = Instance(Grid(2, 1), starts=[], goals=[])
    assert at(timeline(inst, None), 0, (50, 25)) == WHITE
    with_borders = timeline(inst, None, DisplayConfig(tile_borders=True))
    assert at(with_borders, 0, (50, 25)) == CFG.border_color
    assert classify_color(CFG.border_color) == "white"


# --- the color sensor model ------------------------------------------------------------------

def test_classify_saturated_colors_as_themselves():
    corners = {"black": (0, 0, 0), "red": (255, 0, 0), "green": (0, 255, 0), "yellow": (255, 255, 0),
               "blue": (0, 0, 255), "magenta": (255, 0, 255), "cyan": (0, 255, 255), "white": (255, 255, 255)}
    assert set(corners) == set(ROBOT_COLORS)
    for name, rgb in corners.items():
        assert classify_color(rgb) == name


def test_classify_dark_blue_as_black_and_decorations_as_white():
    assert classify_color((0, 0, 110)) == "black"
    for rgb in (CFG.start_tint, CFG.goal_tint, PREVIEW_DOT, CFG.blocked_color, (250, 250, 240)):
        assert classify_color(rgb) == "white"
    # Everything a robot must read keeps its name.
    named = {CFG.line_color: "black", CFG.slow_color: "blue", CFG.fast_color: "red"}
    named.update({c: classify_color(c) for c in CFG.code_colors})
    assert [classify_color(c) for c in CFG.code_colors] == ["red", "yellow", "cyan", "yellow"]
    for rgb, name in named.items():
        assert classify_color(rgb) == name


# --- preview and the synchronised start ------------------------------------------------------

def test_preview_is_a_small_black_triangle_at_the_edge_of_the_first_move_before_start_only():
    inst = Instance(Grid(3, 3), starts=[(0, 0), (2, 2), (1, 1)], goals=[(0, 1), (1, 2), (1, 1)])
    plan = [[(0, 0), (0, 1)], [(2, 2), (2, 2), (1, 2)], [(1, 1)]]
    tl = timeline(inst, plan, CFG, 3)
    assert CFG.arrow_color == BLACK
    # Agent 1 goes down: a triangle 1..7 mm above the bottom edge of (0, 0), pointing down.
    assert at(tl, -1, (25, 46)) == BLACK and at(tl, -1, (25, 48.5)) == BLACK
    assert at(tl, -1, (25 + 4, 44)) == BLACK and at(tl, -1, (25 + 4, 48.5)) != BLACK   # narrows to its tip
    assert at(tl, -1, (25, 41)) != BLACK and at(tl, -1, (25, 25)) != BLACK           # nothing at the middle
    # Agent 2 first waits, then goes left: the triangle is at the left edge of (2, 2).
    assert at(tl, -1, (104, 125)) == BLACK and at(tl, -1, (146, 125)) != BLACK
    # Agent 3 never moves: a light dot.
    assert any(isinstance(s, Circle) and s.center == (75, 75) and s.color == PREVIEW_DOT for s in scene_at(tl, -1))
    # Gone at Start.
    assert at(tl, 0, (25, 46)) != BLACK and at(tl, 0, (75, 75)) != PREVIEW_DOT


@pytest.mark.parametrize("version", [0, 1, 2, 3])
def test_no_line_before_start_and_lines_at_start(version):
    inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 1)], goals=[(2, 0), (0, 1)])
    plan = [[(0, 0), (1, 0), (2, 0)], [(2, 1), (1, 1), (0, 1)]]
    tl = timeline(inst, plan, CFG, version)
    assert all(item.layer != "plan" for item in tl.items if item.t_on < 0)
    assert not [i for i in tl.items if i.layer == "plan" and i.visible(-1e-9)]
    # Right at Start, a line lies under each robot, ahead of it.
    assert at(tl, 0.0, (27, 25)) != WHITE and at(tl, 0.0, (125 - 2, 75)) != WHITE
    assert classify_color(at(tl, 0.0, (27, 25))) in ("black", "blue")


def test_item_windows_are_well_formed():
    inst, plan = corridor()
    for version in range(4):
        tl = timeline(inst, plan, CFG, version)
        for item in tl.items:
            assert item.t_on < item.t_off
            if item.layer == "map":
                assert (item.t_on, item.t_off) == (-math.inf, math.inf)
            elif item.layer == "preview":
                assert item.t_off == 0
            else:
                assert item.t_on >= 0
        finite = [i.t_off for i in tl.items if 0 < i.t_off < math.inf]
        assert tl.duration == (max(finite) if version else 7 * STEP)  # v0: when the last agent arrives


def test_scene_shows_a_uturn_code_exactly_where_the_report_counts_one():
    from ozonav.maneuvers import maneuver_report
    inst = Instance(Grid(4, 3), starts=[(0, 0), (3, 2)], goals=[(3, 0), (0, 2)])
    plan = [[(0, 0), (1, 0), (1, 0), (0, 0), (0, 0), (0, 1), (0, 1), (1, 1), (2, 1), (2, 1), (1, 1), (1, 0),
             (2, 0), (3, 0)],
            [(3, 2), (2, 2), (2, 2), (3, 2), (2, 2), (1, 2), (0, 2)]]
    report = maneuver_report(plan)
    # U-turn waits: agent 1 at (1, 0) and (2, 1), agent 2 at (2, 2); (3, 2) is an oscillation.
    assert (report.total.color_codes, report.total.oscillations, report.total.waits_on_turn) == (3, 1, 2)
    for version in (2, 3):
        circles = [i for i in timeline(inst, plan, CFG, version).items if isinstance(i.shape, Circle)]
        # A display is a chain of windows, each starting where the previous one ended.
        displays = [i.shape.center for i in circles if all(j.t_off != i.t_on for j in circles)]
        assert sorted(displays) == [(75, 25), (125, 75), (125, 125)]


# --- version 0 -------------------------------------------------------------------------------

def test_version_0_shows_the_full_paths_from_start_on():
    inst, plan = corridor()
    tl = timeline(inst, plan, CFG, 0)
    for t in (0.0, 3.0, 100.0):
        for x in range(25, 226, 10):
            assert at(tl, t, (x, 75)) == BLACK
        assert at(tl, t, (125, 26)) == BLACK  # into the pocket, to its middle
    assert at(tl, t, (125, 20)) == WHITE


# --- versions 1-3: head, tail, timing --------------------------------------------------------

@pytest.mark.parametrize("version", [1, 2, 3])
def test_head_is_at_the_scheduled_position(version):
    inst, plan = line_4x1()
    tl = timeline(inst, plan, CFG, version)
    for k in range(4):
        assert tl.head(0, k * STEP) == pytest.approx((25 + 50 * k, 25))
    assert tl.head(0, 1.5 * STEP) == pytest.approx((100, 25))
    assert tl.head(0, -5) == (25, 25) and tl.head(0, 50) == pytest.approx((175, 25))
    color = at(tl, 1.5 * STEP, tl.head(0, 1.5 * STEP))
    assert color == (BLUE if version == 3 else BLACK)


def test_version_3_colors_by_age_blue_black_red():
    inst, plan = line_4x1()
    tl = timeline(inst, plan, CFG, 3)
    x, y = 80.5, 25 + 2.4       # just after the bar at 79.2: outside every bar's colour zone
    passed = (x - 25) / SPEED   # when the head passed it
    assert at(tl, passed - 0.2, (x, y)) == WHITE          # nothing ahead of the head
    assert at(tl, passed + 0.2 * TAIL, (x, y)) == BLUE
    assert at(tl, passed + 0.5 * TAIL, (x, y)) == BLACK
    assert at(tl, passed + 0.8 * TAIL, (x, y)) == RED
    # Gone a tail after the head's mark last covered it: 2.2 mm (0.07 s) after the head passed.
    assert at(tl, passed + TAIL + 0.06, (x, y)) == RED
    assert at(tl, passed + TAIL + 0.09, (x, y)) == WHITE


@pytest.mark.parametrize("version", [1, 2])
def test_versions_1_and_2_are_black(version):
    inst, plan = corridor()
    colors = {item.shape.color for item in timeline(inst, plan, CFG, version).items if item.layer == "plan"}
    assert colors == {BLACK} if version == 1 else colors == {BLACK, *CFG.code_colors}


def test_waiting_shrinks_the_tail_to_the_head():
    inst, plan = line_4x1([(0, 0), (1, 0), (2, 0), (2, 0), (2, 0), (2, 0), (3, 0)])
    tl = timeline(inst, plan, CFG, 1)
    arrive = 2 * STEP
    assert at(tl, arrive + 0.3, (120, 25)) == BLACK
    assert at(tl, arrive + 0.3, (90, 25)) == WHITE       # passed 1 s before: beyond the tail
    # Only the waiting head's mark is left: a dot 2.2 mm either side of the middle (the prototype's
    # version 1 draws from tail to head, both in the middle: animated_agent.py 26-31, drawables.py 26-39).
    left = [s for s in scene_at(tl, arrive + TAIL + 0.1) if s.color == BLACK and isinstance(s, Polyline)
            and s.width == CFG.line_mm]
    assert left and all(abs(p[0] - 125) <= line_end_mm(CFG) + 1e-6 for s in left for p in s.points)
    # The head waits in the middle, then the line grows ahead of it again.
    assert tl.head(0, arrive + 2) == pytest.approx((125, 25))
    assert at(tl, 5 * STEP + 0.2, (131, 25)) == BLACK


def test_version_1_turns_sharp_version_2_curved():
    inst = Instance(Grid(3, 3), starts=[(0, 0)], goals=[(1, 2)])
    plan = [[(0, 0), (1, 0), (1, 1), (1, 2)]]
    t = 1.5 * STEP  # head half way down the turn tile's exit; the whole turn is within the tail
    v1, v2 = timeline(inst, plan, CFG, 1), timeline(inst, plan, CFG, 2)
    # Sharp: the corner at the tile middle (75, 25), closed on its outer side.
    assert at(v1, t, (75, 25)) == BLACK and at(v1, t, (76.5, 23.5)) == BLACK
    # Curved: a quarter circle around the corner (50, 50) of radius 25 through the middle of the arc.
    arc_mid = (50 + 25 / math.sqrt(2), 50 - 25 / math.sqrt(2))
    assert at(v2, t, (75, 25)) == WHITE and at(v2, t, arc_mid) == BLACK
    assert v2.head(0, STEP) == pytest.approx(arc_mid)
    # The curve leaves the tile at the middle of its bottom edge.
    assert at(v2, t, (75, 49)) == BLACK and at(v2, t, (62.5, 50 - 12.5 * math.sqrt(3))) == BLACK


def test_kiss_version_2_ends_the_line_before_the_middle_of_a_stop():
    inst, plan = line_4x1([(0, 0), (1, 0), (2, 0), (2, 0), (2, 0), (3, 0)])
    v1, v2 = timeline(inst, plan, CFG, 1), timeline(inst, plan, CFG, 2)
    t = 2 * STEP + 0.1
    stop = 125 - CFG.stop_offset_mm
    assert at(v2, t, (stop - 1, 25)) == BLACK
    assert at(v2, t, (stop + 1, 25)) == WHITE and at(v2, t, (125, 25)) == WHITE
    assert at(v1, t, (124, 25)) == BLACK
    # When the agent leaves, the line runs on from a dot in the middle; the stretch from the stop
    # point to the dot is never drawn (the prototype: test_prototype_heads).
    leave = 4 * STEP + 0.05
    assert at(v2, leave, (stop + 1, 25)) == WHITE and at(v2, leave, (125.5, 25)) == BLACK
    # The goal is a stop too: the last line ends before the goal's middle for good, its head's
    # mark redrawn there for good.
    end = timeline(inst, plan, CFG, 2)
    assert all(at(end, 5 * STEP + dt, (175 - CFG.stop_offset_mm + 1, 25)) == CFG.goal_tint for dt in (0, 0.5, 1, 5))
    assert all(at(end, 5 * STEP + dt, (175 - CFG.stop_offset_mm - 1, 25)) == BLACK for dt in (0, 5, 50))


# --- U-turn Color Code and guiding line -------------------------------------------------------

@pytest.mark.parametrize("version", [2, 3])
def test_uturn_code_flashes_from_the_scheduled_arrival_once_for_1_2_s(version):
    inst, plan = corridor()
    tl = timeline(inst, plan, CFG, version)
    arrive, leave = 3 * STEP, 4 * STEP          # agent 1 waits in the pocket (2, 0)
    # 4 mm beside the middle, off the line: from half a step before the departure the dot in the
    # middle, drawn later, covers the code's centre, as in the prototype (newest on top).
    middle = (125, 29)
    assert (CFG.code_s, CFG.code_color_s) == (1.2, 0.042)   # the prototype's 1.2 s and 42 ms
    dot = CFG.slow_color if version == 3 else CFG.line_color
    assert at(tl, leave - STEP / 2 - 0.02, (125, 25)) in CFG.code_colors and at(tl, leave - STEP / 2 + 0.02, (125, 25)) == dot
    assert at(tl, arrive - 0.01, middle) == WHITE
    loop = [RED, YELLOW, CYAN, YELLOW]
    n = math.ceil(CFG.code_s / CFG.code_color_s - 1e-9)     # 29 colours, the last one cut short
    for k in range(n):
        t = arrive + (k + 0.5) * CFG.code_color_s if k < n - 1 else arrive + CFG.code_s - 0.005
        assert at(tl, t, middle) == loop[k % 4], k
    assert at(tl, arrive + CFG.code_s + 0.005, middle) == WHITE   # once: not again before the departure
    assert arrive + CFG.code_s + 0.3 < leave


def test_uturn_code_windows_follow_each_other_42_ms_each():
    inst, plan = corridor()
    codes = [i for i in timeline(inst, plan, CFG, 3).items if isinstance(i.shape, Circle)]
    assert codes[0].t_on == 3 * STEP and codes[-1].t_off == pytest.approx(3 * STEP + CFG.code_s)
    assert all(a.t_off == b.t_on for a, b in zip(codes, codes[1:]))
    assert all(i.t_off - i.t_on == pytest.approx(0.042) for i in codes[:-1])
    # At 60 Hz a colour covers 2 or 3 frames whatever the phase: never 1, so none is skipped.
    for phase in (0.0, 0.004, 0.0123):
        frames = [sum(i.t_on <= phase + f / 60 < i.t_off for f in range(600)) for i in codes[:-1]]
        assert set(frames) <= {2, 3}


def test_uturn_code_on_a_long_wait_shows_once_from_the_arrival():
    inst, plan = corridor()
    plan = [plan[0][:4] + [(2, 0)] * 4 + plan[0][4:], plan[1]]  # agent 1 waits 5 steps in the pocket
    circles = [i for i in timeline(inst, plan, CFG, 3).items if isinstance(i.shape, Circle)]
    assert circles[0].t_on == 3 * STEP and circles[0].shape.color == RED
    assert circles[-1].t_off == pytest.approx(3 * STEP + CFG.code_s) and circles[-1].t_off < 8 * STEP


def test_uturn_code_on_a_short_wait_ends_when_the_agent_leaves():
    fast = DisplayConfig(step_time_s=1.0)       # a one-step wait of 1 s, shorter than the code
    inst, plan = corridor()
    circles = [i for i in timeline(inst, plan, fast, 3).items if isinstance(i.shape, Circle)]
    assert circles[0].t_on == 3.0 and circles[-1].t_off == 4.0


def test_no_uturn_code_in_version_1_and_none_without_a_wait():
    inst, plan = corridor()
    assert not [i for i in timeline(inst, plan, CFG, 1).items if isinstance(i.shape, Circle)]
    osc = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(0, 0)])
    assert not [i for i in timeline(osc, [[(0, 0), (1, 0), (0, 0)]], CFG, 3).items if isinstance(i.shape, Circle)]


def test_guiding_line_when_waiting_on_a_turn_as_the_prototype_drew_it():
    inst = Instance(Grid(3, 3), starts=[(0, 0)], goals=[(1, 2)])
    plan = [[(0, 0), (1, 0), (1, 0), (1, 1), (1, 2)]]
    # The agent comes in from the left into (1, 0) (middle (75, 25)), waits a step, then goes down.
    bend, end = (75 - 50 / 3, 25), (75 - 12.5, 25 + 50 / 3.5)     # tile/3, tile/4 and tile/3.5
    assert math.dist(bend, end) == pytest.approx(14.88, abs=0.01)
    assert math.degrees(math.atan2(end[1] - bend[1], end[0] - bend[0])) == pytest.approx(73.7, abs=0.1)
    on_stroke = ((bend[0] + end[0]) / 2, (bend[1] + end[1]) / 2)
    v1, v2, v3 = (timeline(inst, plan, CFG, v) for v in (1, 2, 3))
    # Drawn whole while the arrival is the current plan step: from the head's entry (0.5 steps)
    # to half a step after the arrival; then it ages, blue -> black -> red, and is gone 1.2 s later.
    for t in (0.5 * STEP + 0.01, STEP, 1.5 * STEP - 0.01):
        assert at(v3, t, on_stroke) == BLUE and at(v2, t, on_stroke) == BLACK and at(v3, t, (52, 25)) == BLUE, t
    assert at(v3, 0.5 * STEP - 0.01, on_stroke) == WHITE and at(v1, STEP, on_stroke) == WHITE
    gone = 1.5 * STEP
    assert [at(v3, gone + dt, on_stroke) for dt in (0.38, 0.42, 0.78, 0.82, 1.18, 1.22)] == \
        [BLUE, BLACK, BLACK, RED, RED, WHITE]
    assert at(v2, gone + 1.18, on_stroke) == BLACK and at(v2, gone + 1.22, on_stroke) == WHITE
    assert at(v2, STEP, (end[0] - 0.5, end[1] - 0.5)) == BLACK and at(v2, STEP, (end[0], end[1] + 3)) == WHITE
    # Straight in from the edge to the bend (lengthened 2.2 mm past it), never on to the middle.
    assert at(v2, STEP, (bend[0] + 2, 25)) == BLACK
    assert all(at(v2, t, (66, 25)) == WHITE for t in (0.6 * STEP, STEP, 1.4 * STEP))
    # The head waits in the middle; the next line is the quarter arc from the entry edge, its head
    # starting half a step before the departure (an arc point 30 degrees in: passed at 1.83 steps).
    assert v2.head(0, 1.5 * STEP) == pytest.approx((75, 25))
    arc = (50 + 25 * math.sin(math.radians(30)), 50 - 25 * math.cos(math.radians(30)))
    assert at(v2, 1.7 * STEP, arc) == WHITE and at(v2, 1.85 * STEP, arc) == BLACK and at(v3, 1.85 * STEP, arc) == BLUE


# --- version 3: artificial intersections -----------------------------------------------------

def bar_centers(tl, y_off, lo, hi):
    """x positions of bars crossing the line y = 25 + y_off (off the path), over all time."""
    xs = [lo + k * 0.05 for k in range(int((hi - lo) / 0.05) + 1)]
    shapes = {Polyline(i.shape.points, BLACK, i.shape.width) for i in tl.items
              if i.layer == "plan" and isinstance(i.shape, Polyline)}  # each place once, whatever its color
    hit = [any(s.covers((x, 25 + y_off)) for s in shapes) for x in xs]
    centers, start = [], None
    for x, h in zip(xs + [hi + 1], hit + [False]):
        if h and start is None:
            start = x
        if not h and start is not None:
            centers.append(round((start + x - 0.05) / 2, 1))
            start = None
    return centers


def test_three_bars_per_tile_shifted_in_the_direction_of_motion_only_where_driven_straight_through():
    inst, plan = line_4x1()
    tl = timeline(inst, plan, CFG, 3)
    shifted = [11.25, 27.5, 43.75]   # the head at 0.45 of the entry half, 0.10 and 0.75 of the exit half
    # None on the start tile (0, 0) nor the goal (3, 0): only on (1, 0) and (2, 0).
    expected = [50 * t + x for t in (1, 2) for x in shifted]
    assert bar_centers(tl, 10, 0, 200) == pytest.approx(expected, abs=0.1)
    # Moving the other way, the bars shift the other way.
    back = Instance(Grid(4, 1), starts=[(3, 0)], goals=[(0, 0)])
    tb = timeline(back, [[(3, 0), (2, 0), (1, 0), (0, 0)]], CFG, 3)
    assert bar_centers(tb, 10, 0, 200) == pytest.approx([200 - x for x in reversed(expected)], abs=0.1)
    assert not bar_centers(timeline(inst, plan, CFG, 2), 10, 0, 200)
    # A wait on (1, 0) takes its bars away; (2, 0) keeps its three.
    waits = timeline(inst, [[(0, 0), (1, 0), (1, 0), (2, 0), (3, 0)]], CFG, 3)
    assert bar_centers(waits, 10, 0, 200) == pytest.approx(expected[3:], abs=0.1)


def test_bars_none_on_curves_and_the_last_before_a_turn_blue_with_the_line_after_it():
    inst = Instance(Grid(4, 2), starts=[(0, 0)], goals=[(2, 1)])
    plan = [[(0, 0), (1, 0), (2, 0), (2, 1)]]
    tl = timeline(inst, plan, CFG, 3)
    bars = [i for i in tl.items if isinstance(i.shape, Polyline)
            and math.dist(*i.shape.points) == pytest.approx(CFG.bar_length_mm)]
    centers = {tuple(round(v, 2) for v in ((i.shape.points[0][0] + i.shape.points[1][0]) / 2,
                                           (i.shape.points[0][1] + i.shape.points[1][1]) / 2)) for i in bars}
    assert sorted(c[0] for c in centers) == [61.25, 77.5, 93.75]     # only on (1, 0); none on the turn (2, 0)
    last = 93.75
    colors = lambda x: {i.shape.color for i in bars if i.shape.covers((x, 35))}  # noqa: E731
    assert colors(last) == {BLUE}
    assert colors(77.5) == {BLUE, BLACK, RED}
    # The line from the last bar to the curve is blue as long as it shows.
    after = {at(tl, t, (98, 25)) for t in [k * 0.05 for k in range(120)]} - {WHITE}
    assert after == {BLUE}


def test_a_bar_and_6_3_mm_behind_it_show_the_bars_colour():
    inst, plan = line_4x1()
    tl = timeline(inst, plan, CFG, 3)
    # The prototype's 15 px line behind a bar, lengthened by 8 px: 6.3 mm on its screen.
    assert CFG.bar_zone_mm == 6.3
    seen = set()
    for t in [k * 0.02 for k in range(300)]:
        shapes = scene_at(tl, t)
        for bar in (61.25, 77.5, 111.25, 127.5):
            bar_color = color_at(shapes, (bar, 35))      # on the bar, off the line
            if bar_color == WHITE:
                continue
            seen.add(bar_color)
            for behind in (1, 3.5, 6):                   # the robot moves right: behind = to the left
                assert color_at(shapes, (bar - behind, 25)) == bar_color, (t, bar, behind)
    assert seen == {BLUE, BLACK, RED}
    # Just after a bar the line has its own age: 0.6 s after the head passed x = 82, it is black
    # while the bar 4.5 mm behind that point (77.5), passed 0.15 s earlier, is too, and 15 mm
    # behind, out of any bar's zone, it is red.
    t = (82 - 25) / SPEED + 0.6
    assert at(tl, t, (82, 25)) == BLACK and at(tl, t, (77.5, 35)) == BLACK and at(tl, t, (67, 25)) == RED


# --- errors and size -------------------------------------------------------------------------

def test_plans_that_do_not_fit_raise_plan_error():
    inst = Instance(Grid(3, 1, walls={wall((1, 0), (2, 0))}), starts=[(0, 0)], goals=[(1, 0)])
    with pytest.raises(PlanError, match="the plan has 2 paths, the instance has 1 agents"):
        timeline(inst, [[(0, 0)], [(1, 0)]])
    with pytest.raises(PlanError, match=r"wrong start: agent 1 starts at \(1, 0\)"):
        timeline(inst, [[(1, 0)]])
    with pytest.raises(PlanError, match=r"bad move: agent 1 moves \(1, 0\) -> \(2, 0\) at t=2: through a wall"):
        timeline(inst, [[(0, 0), (1, 0), (2, 0)]])
    with pytest.raises(ConfigError, match="version"):
        timeline(inst, [[(0, 0)]], CFG, 5)


def test_a_six_robot_map_stays_a_few_thousand_items():
    # Six robots crossing a 12 x 2 map: straight runs, a turn and a wait each.
    grid = Grid(12, 2)
    starts = [(i, 0) for i in range(6)]
    goals = [(i + 6, 1) for i in range(6)]
    plan = [[(x, 0) for x in range(i, i + 6)] + [(i + 5, 0), (i + 5, 1), (i + 6, 1)] for i in reversed(range(6))]
    plan.reverse()
    tl = timeline(Instance(grid, starts, goals), plan, CFG, 3)
    moves = sum(len(p) - 1 for p in plan)
    assert 60 * moves < len(tl.items) < 150 * moves < 8000     # 1 mm pieces, three colours each
    assert len(timeline(Instance(grid, starts, goals), plan, DisplayConfig(piece_mm=0.5), 3).items) > len(tl.items)


def test_shapes_cover_points_exactly():
    poly = Polygon(((0, 0), (10, 0), (10, 10), (0, 10)), RED)
    assert poly.covers((5, 5)) and not poly.covers((11, 5))
    line = Polyline(((0, 0), (10, 0), (10, 10)), BLACK, 2)
    assert not line.covers((10.9, -0.9))
    assert line.covers((10.5, -0.5)) and not line.covers((-0.1, 0)) and not line.covers((5, 1.1))
