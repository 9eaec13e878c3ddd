"""The display scene: map layer, preview, versions 0-3, timing and colors, read through color_at."""

import math

import pytest

from conftest import corridor
from ozonav.display.config import BLACK, BLUE, CYAN, RED, WHITE, YELLOW, DisplayConfig
from ozonav.display.geometry import Circle, Polygon, Polyline
from ozonav.display.scene import ROBOT_COLORS, classify_color, color_at, scene_at, timeline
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
    for rgb in (CFG.start_tint, CFG.goal_tint, CFG.arrow_color, CFG.blocked_color, (250, 250, 240)):
        assert classify_color(rgb) == "white"
    # Everything a robot must read keeps its name.
    named = {CFG.line_color: "black", CFG.slow_color: "blue", CFG.fast_color: "red"}
    named.update({c: classify_color(c) for c in CFG.code_colors})
    assert [classify_color(c) for c in CFG.code_colors] == ["red", "yellow", "cyan", "yellow"]
    for rgb, name in named.items():
        assert classify_color(rgb) == name


# --- preview and the synchronised start ------------------------------------------------------

def test_preview_arrows_point_along_the_first_move_before_start_only():
    inst = Instance(Grid(3, 3), starts=[(0, 0), (2, 2), (1, 1)], goals=[(0, 1), (1, 2), (1, 1)])
    plan = [[(0, 0), (0, 1)], [(2, 2), (2, 2), (1, 2)], [(1, 1)]]
    tl = timeline(inst, plan, CFG, 3)
    # Agent 1 goes down: the arrow's head is below the middle (25, 25), its shaft above.
    assert at(tl, -1, (25, 35)) == CFG.arrow_color and at(tl, -1, (25, 17)) == CFG.arrow_color
    assert at(tl, -1, (35, 25)) != CFG.arrow_color
    # Agent 2 first waits, then goes left: the arrow points left.
    assert at(tl, -1, (125 - 10, 125)) == CFG.arrow_color and at(tl, -1, (125, 135)) != CFG.arrow_color
    # Agent 3 never moves: a dot.
    assert any(isinstance(s, Circle) and s.center == (75, 75) for s in scene_at(tl, -1))
    # Gone at Start.
    assert at(tl, 0, (25, 35)) != CFG.arrow_color and at(tl, 0, (75, 75)) != CFG.arrow_color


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
    t = 1.5 * STEP
    head = 100.0
    y = 25 + 2.4  # off the bars' middles does not matter: bars take the color under them
    assert at(tl, t, (head - 0.15 * SPEED, y)) == BLUE
    assert at(tl, t, (head - 0.6 * SPEED, y)) == BLACK
    assert at(tl, t, (head - 1.0 * SPEED, y)) == RED
    assert at(tl, t, (head - 1.3 * SPEED, y)) == WHITE   # older than the tail: gone
    assert at(tl, t, (head + 6, y)) == WHITE             # nothing ahead of the head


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
    assert not [s for s in scene_at(tl, arrive + TAIL + 0.01) if s.color == BLACK and isinstance(s, Polyline)
                and s.width == CFG.line_mm]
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
    # When the agent leaves, the line continues from the stop point through the middle.
    leave = 4 * STEP + 0.05
    assert at(v2, leave, (stop + 1, 25)) == BLACK and at(v2, leave, (125.5, 25)) == BLACK
    # The goal is a stop too: the last line ends before the goal's middle for good.
    end = timeline(inst, plan, CFG, 2)
    assert all(at(end, 5 * STEP + dt, (175 - CFG.stop_offset_mm + 1, 25)) == CFG.goal_tint for dt in (0, 0.5, 1, 5))
    assert at(end, 5 * STEP, (175 - CFG.stop_offset_mm - 1, 25)) == BLACK


# --- U-turn Color Code and guiding line -------------------------------------------------------

@pytest.mark.parametrize("version", [2, 3])
def test_uturn_code_flashes_in_the_second_half_of_the_wait_three_frames_each(version):
    inst, plan = corridor()
    tl = timeline(inst, plan, CFG, version)
    arrive, leave = 3 * STEP, 4 * STEP
    middle = (125, 25)
    frames = [n / 60 for n in range(math.ceil(arrive * 60), math.ceil(leave * 60))]
    colors = [at(tl, t, middle) for t in frames]
    first = next(i for i, c in enumerate(colors) if c != WHITE)
    start = max((arrive + leave) / 2, leave - CFG.code_s)  # the second half, at most code_s
    assert frames[first] >= start > frames[first - 1]
    assert set(colors[:first]) == {WHITE}
    runs = []
    for c in colors[first:]:
        if runs and runs[-1][0] == c:
            runs[-1][1] += 1
        else:
            runs.append([c, 1])
    assert [c for c, _ in runs] == [[RED, YELLOW, CYAN, YELLOW][i % 4] for i in range(len(runs))]
    assert all(n == 3 for _, n in runs[:-1]) and 1 <= runs[-1][1] <= 3
    assert at(tl, leave + 0.01, middle) != RED and at(tl, leave + 0.2, middle) not in (YELLOW, CYAN)


@pytest.mark.parametrize("phase", [0.0, 0.004, 0.0123])
def test_uturn_code_colors_last_exactly_three_frames_whatever_the_phase(phase):
    inst, plan = corridor()
    tl = timeline(inst, plan, CFG, 3)
    codes = [i for i in tl.items if isinstance(i.shape, Circle)]
    assert codes and all(i.t_off - i.t_on == pytest.approx(0.05) for i in codes[:-1])
    for item in codes[:-1]:
        n = sum(item.t_on <= phase + k / 60 < item.t_off for k in range(int(item.t_on * 60) - 2,
                                                                          int(item.t_off * 60) + 3))
        assert n == 3


def test_uturn_code_on_a_long_wait_ends_with_the_wait_and_lasts_code_s():
    inst, plan = corridor()
    plan = [plan[0][:4] + [(2, 0)] * 4 + plan[0][4:], plan[1]]  # agent 1 waits 5 steps in the pocket
    circles = [i for i in timeline(inst, plan, CFG, 3).items if isinstance(i.shape, Circle)]
    leave = 8 * STEP
    assert circles[-1].t_off == leave
    assert circles[0].t_on == pytest.approx(leave - CFG.code_s)
    assert len(circles) == round(CFG.code_s / CFG.code_color_s) and circles[0].shape.color == RED


def test_no_uturn_code_in_version_1_and_none_without_a_wait():
    inst, plan = corridor()
    assert not [i for i in timeline(inst, plan, CFG, 1).items if isinstance(i.shape, Circle)]
    osc = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(0, 0)])
    assert not [i for i in timeline(osc, [[(0, 0), (1, 0), (0, 0)]], CFG, 3).items if isinstance(i.shape, Circle)]


def test_guiding_line_when_waiting_on_a_turn():
    inst = Instance(Grid(3, 3), starts=[(0, 0)], goals=[(1, 2)])
    plan = [[(0, 0), (1, 0), (1, 0), (1, 1), (1, 2)]]
    # The head waits in the middle of the arc around (50, 50); the guiding line starts there and
    # points along the next move (down), so the robot parks turned towards it.
    arc_mid = (50 + 25 / math.sqrt(2), 50 - 25 / math.sqrt(2))
    guide_point = (arc_mid[0], arc_mid[1] + CFG.guide_mm - 1)
    v1, v2, v3 = (timeline(inst, plan, CFG, v) for v in (1, 2, 3))
    late_in_wait = 2 * STEP - 0.05
    assert at(v2, late_in_wait, guide_point) == BLACK and at(v3, late_in_wait, guide_point) == BLUE
    assert at(v2, late_in_wait, (arc_mid[0], arc_mid[1] + CFG.guide_mm + 0.5)) == WHITE
    assert at(v1, late_in_wait, guide_point) == WHITE
    assert at(v2, STEP - 0.01, guide_point) == WHITE          # not before the head arrives
    assert at(v2, 2 * STEP + 0.6, guide_point) == WHITE       # nor after it left
    guides = [i for i in v2.items if isinstance(i.shape, Polyline)
              and math.dist(*i.shape.points) == pytest.approx(CFG.guide_mm)]
    assert [(i.t_on, i.t_off) for i in guides] == [(STEP, 2 * STEP)]
    assert guides[0].shape.points[0] == pytest.approx(arc_mid)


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


def test_three_bars_per_tile_shifted_in_the_direction_of_motion():
    inst, plan = line_4x1()
    tl = timeline(inst, plan, CFG, 3)
    shifted = [50 * (k + 0.75) / 3 for k in range(3)]   # 12.5, 29.2, 45.8 from the entry edge
    expected = [round(x, 1) for x in shifted if x > 25]  # the start tile: only after the middle
    expected += [round(50 * t + x, 1) for t in (1, 2) for x in shifted]
    expected += [round(150 + x, 1) for x in shifted if x < 25 - CFG.stop_offset_mm]  # before the stop
    assert bar_centers(tl, 10, 0, 200) == expected
    # Moving the other way, the bars shift the other way.
    back = Instance(Grid(4, 1), starts=[(3, 0)], goals=[(0, 0)])
    tb = timeline(back, [[(3, 0), (2, 0), (1, 0), (0, 0)]], CFG, 3)
    assert bar_centers(tb, 10, 0, 200) == [round(200 - x, 1) for x in reversed(expected)]
    assert not bar_centers(timeline(inst, plan, CFG, 2), 10, 0, 200)


def test_bars_none_on_curves_and_last_before_a_turn_blue():
    inst = Instance(Grid(4, 2), starts=[(0, 0)], goals=[(2, 1)])
    plan = [[(0, 0), (1, 0), (2, 0), (2, 1)]]
    tl = timeline(inst, plan, CFG, 3)
    bars = [i for i in tl.items if isinstance(i.shape, Polyline)
            and math.dist(*i.shape.points) == pytest.approx(CFG.bar_length_mm)]
    centers = {tuple(round(v, 2) for v in ((i.shape.points[0][0] + i.shape.points[1][0]) / 2,
                                           (i.shape.points[0][1] + i.shape.points[1][1]) / 2)) for i in bars}
    assert not [c for c in centers if 100 <= c[0] <= 150 and c[1] <= 50]   # the turn tile (2, 0)
    last = max(c[0] for c in centers if c[1] == 25)
    assert last == pytest.approx(95.83, abs=0.01)
    colors = lambda x: {i.shape.color for i in bars if i.shape.covers((x, 35))}  # noqa: E731
    assert colors(last) == {BLUE}
    assert colors(79.17) == {BLUE, BLACK, RED}
    # A bar shows the color of the path piece under it (the one starting there), at every moment.
    for t in [k * 0.05 for k in range(120)]:
        shapes = scene_at(tl, t)
        pieces = [s for s in shapes if isinstance(s, Polyline) and math.dist(*s.points) <= CFG.piece_mm + 1e-6]
        for x in (62.5, 79.17, last):
            bar_color = color_at(shapes, (x, 35))
            if bar_color != WHITE and x != last:
                assert color_at(pieces, (x + 1, 25)) == bar_color
            elif bar_color == BLUE:  # the last bar before the turn: blue while the path shows
                assert color_at(pieces, (x + 1, 25)) != WHITE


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
        timeline(inst, [[(0, 0)]], CFG, 4)


def test_a_six_robot_map_stays_a_few_thousand_items():
    # Six robots crossing a 12 x 2 map: straight runs, a turn and a wait each.
    grid = Grid(12, 2)
    starts = [(i, 0) for i in range(6)]
    goals = [(i + 6, 1) for i in range(6)]
    plan = [[(x, 0) for x in range(i, i + 6)] + [(i + 5, 0), (i + 5, 1), (i + 6, 1)] for i in reversed(range(6))]
    plan.reverse()
    tl = timeline(Instance(grid, starts, goals), plan, CFG, 3)
    moves = sum(len(p) - 1 for p in plan)
    assert 20 * moves < len(tl.items) < 60 * moves < 4000
    assert len(timeline(Instance(grid, starts, goals), plan, DisplayConfig(piece_mm=2.5), 3).items) > len(tl.items)


def test_shapes_cover_points_exactly():
    poly = Polygon(((0, 0), (10, 0), (10, 10), (0, 10)), RED)
    assert poly.covers((5, 5)) and not poly.covers((11, 5))
    line = Polyline(((0, 0), (10, 0), (10, 10)), BLACK, 2)
    assert not line.covers((10.9, -0.9))
    assert line.covers((10.5, -0.5)) and not line.covers((-0.1, 0)) and not line.covers((5, 1.1))
