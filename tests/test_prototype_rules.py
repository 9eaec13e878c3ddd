"""Version 3 against the thesis prototype, rule by rule, on all twelve thesis plans.

The numbers are the prototype's (``ozobot-mapf-simulator`` at a715803, MIT; read in its code and
measured by running its agent headless at 60 fps on its 3.646 px/mm monitor with its 52 mm
tiles, 190 px): ``docs/DISPLAY-RULES.md`` cites file and line for each. Every check holds within
1 mm and one frame (1/60 s) on the prototype profile, on every plan where the rule applies.
"""

import dataclasses
import functools
import math

import pytest

from ozonav import maps
from ozonav.display.config import BLACK, BLUE, RED, DisplayConfig, preset
from ozonav.display.geometry import Polyline
from ozonav.display.scene import color_at, scene_at, timeline
from ozonav.display.version4 import Version4
from ozonav.display.waits import line_end_mm
from ozonav.grid import Instance
from ozonav.maneuvers import is_reverse, is_turn, is_wait_on_turn, visits
from ozonav.sim.experiments import experiment_plans

MM, FRAME = 1.0, 1 / 60
PROTO = preset("monitor-24", "prototype")
TILE, STEP, TAIL = PROTO.tile_mm, PROTO.step_time_s, PROTO.tail_s
PLANS = experiment_plans()


@functools.lru_cache(maxsize=None)
def _alone(instance, path):
    return timeline(Instance(instance.grid, starts=[path[0]], goals=[path[-1]]), [list(path)], PROTO, 3)


def agent_timeline(instance, path):
    """One agent's version 3 alone (its items, nothing of the others), on the prototype profile."""
    return _alone(instance, tuple(map(tuple, path)))


def visits_where(rule):
    """(plan, agent, path, visits, index) of every visit ``rule(visits, i)`` holds for."""
    found = []
    for name, inst, plan in PLANS:
        for path in plan:
            vs = visits(path)
            found += [(name, inst, path, vs, i) for i in range(len(vs)) if rule(vs, i)]
    return found


WOTS = visits_where(lambda vs, i: is_wait_on_turn(vs[i]))


def frame_of(tl, t, point):
    return color_at(scene_at(tl, t), point)


def local(v, along, side):
    """The point ``along`` mm from the middle of v's tile in its entry direction (negative: before
    the middle) and ``side`` mm towards its next move."""
    (cx, cy), (gx, gy) = v.came, v.goes
    mx, my = (v.cell[0] + 0.5) * TILE, (v.cell[1] + 0.5) * TILE
    return (mx + cx * along + gx * side, my + cy * along + gy * side)


def on_arc(v, deg):
    """The point ``deg`` degrees into the quarter arc of v's tile, from its entry edge."""
    (cx, cy), (gx, gy) = v.came, v.goes
    corner, r, a = local(v, -TILE / 2, TILE / 2), PROTO.curve_radius_mm, math.radians(deg)
    return (corner[0] + r * math.sin(a) * cx - r * math.cos(a) * gx,
            corner[1] + r * math.sin(a) * cy - r * math.cos(a) * gy)


def test_the_twelve_plans_have_the_waits_on_a_turn_the_rules_are_about():
    assert {name for name, *_ in WOTS} == {"swap", "swap_robust", "ordering_robust", "evacuation",
                                           "evacuation_robust", "roundabout_robust"}
    assert len(WOTS) == 9


@pytest.mark.parametrize("case", WOTS, ids=lambda c: f"{c[0]}-{c[4]}")
def test_the_guide_of_a_wait_on_a_turn(case):
    name, inst, path, vs, i = case
    v = vs[i]
    tl = agent_timeline(inst, path)
    guide = [it for it in tl.items if it.layer == "plan" and isinstance(it.shape, Polyline)
             and it.t_on == pytest.approx((v.arrive - 0.5) * STEP)]
    strokes = {it.shape.points for it in guide}
    assert len(strokes) == 2
    # Entry edge to tile/3 before the middle, both ends lengthened 8 px (2.19 mm), then a 15.5 mm
    # stroke at 74 degrees from the entry direction, ending tile/4 (13 mm) short of the next line.
    e = 8 / 3.646
    entry = next(p for p in strokes if math.dist(p[0], local(v, -TILE / 2 - e, 0)) < MM)
    stroke = next(p for p in strokes if p is not entry)
    assert math.dist(entry[1], local(v, -TILE / 3 + e, 0)) < MM
    assert math.dist(stroke[0], local(v, -TILE / 3, 0)) < MM
    assert math.dist(stroke[1], local(v, -TILE / 4, TILE / 3.5)) < MM
    assert math.dist(*stroke) == pytest.approx(15.5, abs=0.1)
    (ax, ay), (bx, by) = stroke
    along = (bx - ax) * v.came[0] + (by - ay) * v.came[1]
    assert math.degrees(math.acos(along / math.dist(*stroke))) == pytest.approx(74, abs=0.5)
    # Redrawn while the arrival is the current step, then blue -> black -> red, gone 1.2 s later.
    mid = ((ax + bx) / 2, (ay + by) / 2)
    end_of_step = (v.arrive + 0.5) * STEP
    expected = [((v.arrive - 0.5) * STEP + FRAME, BLUE), (end_of_step - FRAME, BLUE),
                (end_of_step + TAIL / 3 - FRAME, BLUE), (end_of_step + TAIL / 3 + FRAME, BLACK),
                (end_of_step + 2 * TAIL / 3 + FRAME, RED), (end_of_step + TAIL - FRAME, RED)]
    for t, color in expected:
        assert frame_of(tl, t, mid) == color, (t, color)
    assert frame_of(tl, (v.arrive - 0.5) * STEP - FRAME, mid) != BLUE
    assert not [it for it in guide if it.t_off > end_of_step + TAIL + FRAME]


@pytest.mark.parametrize("case", WOTS, ids=lambda c: f"{c[0]}-{c[4]}")
def test_the_next_line_after_a_wait_on_a_turn_is_the_arc_from_the_entry_edge(case):
    name, inst, path, vs, i = case
    v = vs[i]
    tl = agent_timeline(inst, path)
    edge = local(v, -TILE / 2, 0)
    pieces = [it for it in tl.items if it.layer == "plan" and isinstance(it.shape, Polyline)
              and math.dist(it.shape.points[0], edge) < 0.1]
    # Its head starts at the entry edge half a step before the departure (the guide's entry line
    # starts 2.2 mm outside the tile): the first millimetre shows when the head reaches its middle,
    # within a frame of the prototype's first sliver inside the tile.
    start, deg_per_s = (v.leave - 0.5) * STEP, 45 / (STEP / 2)
    first = math.degrees(0.5 / PROTO.curve_radius_mm) / deg_per_s
    assert min(it.t_on for it in pieces) == pytest.approx(start + first, abs=FRAME)
    # Then the arc's end is at the head, ending square (the prototype's sliver ends at it):
    # where it is clear of the guide (33 and 39 degrees), 1 mm behind it blue, 1 mm ahead not yet.
    mm_deg = math.degrees(MM / PROTO.curve_radius_mm)
    for dt in (0.6, 0.7):
        head = dt * deg_per_s
        assert frame_of(tl, start + dt, on_arc(v, head - mm_deg)) == BLUE
        assert frame_of(tl, start + dt, on_arc(v, head + mm_deg)) not in (BLUE, BLACK)
    # Half way along the arc (45 degrees) at the departure, blue.
    piece_deg = math.degrees(PROTO.piece_mm / PROTO.curve_radius_mm)
    assert frame_of(tl, v.leave * STEP - piece_deg / 90 * STEP - 2 * FRAME, on_arc(v, 46)) not in (BLUE, BLACK)
    assert frame_of(tl, v.leave * STEP + FRAME, on_arc(v, 44)) == BLUE


CURVES_AFTER = visits_where(lambda vs, i: i > 0 and is_wait_on_turn(vs[i - 1]) and is_turn(vs[i]))


@pytest.mark.parametrize("case", CURVES_AFTER, ids=lambda c: f"{c[0]}-{c[4]}")
def test_the_first_curve_after_a_wait_on_a_turn_is_drawn_up_to_48_degrees_ahead(case):
    name, inst, path, vs, i = case
    v = vs[i]
    tl = agent_timeline(inst, path)
    (cx, cy), (gx, gy) = v.came, v.goes
    left = cx * gy - cy * gx < 0                 # as seen on the screen (y down)
    ahead = 48 if left else 45
    r = PROTO.curve_radius_mm
    t0 = (v.arrive - 0.5) * STEP
    # When its head enters the curve, the arc shows up to `ahead` degrees, and nothing beyond it
    # (the prototype's arc ends are square).
    piece_deg, mm_deg = math.degrees(PROTO.piece_mm / r), math.degrees(MM / r)
    assert frame_of(tl, t0 + FRAME, on_arc(v, ahead - 1)) == BLUE
    assert frame_of(tl, t0 + FRAME, on_arc(v, ahead + mm_deg)) not in (BLUE, BLACK, RED)
    assert frame_of(tl, t0 - FRAME, on_arc(v, 10)) not in (BLUE, BLACK, RED)
    # Half way through its first half, 22.5 degrees further.
    assert frame_of(tl, t0 + STEP / 4 + FRAME, on_arc(v, ahead + 22.5 - piece_deg - 1)) == BLUE


def bars_of(tl):
    return [it for it in tl.items if it.layer == "plan" and isinstance(it.shape, Polyline)
            and not it.shape.round_caps and math.dist(*it.shape.points) == pytest.approx(PROTO.bar_length_mm)]


def bar_offsets(tl, v):
    """Where v's tile has bars: distance from its entry edge, mm, sorted; and their colours."""
    out = {}
    for it in bars_of(tl):
        (ax, ay), (bx, by) = it.shape.points
        mx, my = (ax + bx) / 2, (ay + by) / 2
        if (int(mx // TILE), int(my // TILE)) != v.cell:
            continue
        d = (mx - (v.cell[0] + 0.5) * TILE) * v.came[0] + (my - (v.cell[1] + 0.5) * TILE) * v.came[1] + TILE / 2
        out.setdefault(round(d, 2), set()).add(it.shape.color)
    return dict(sorted(out.items()))


STRAIGHT = visits_where(lambda vs, i: vs[i].came is not None and vs[i].came == vs[i].goes and not vs[i].waits)


def test_bars_where_the_prototype_put_them_on_every_straight_tile():
    before_wot = after_wot = 0
    for name, inst, path, vs, i in STRAIGHT:
        tl = agent_timeline(inst, path)
        v, nxt = vs[i], vs[i + 1]
        offsets = bar_offsets(tl, v)
        if is_wait_on_turn(vs[i - 1]):             # the first bar after leaving a wait on a turn: skipped
            after_wot += 1
            assert list(offsets) == pytest.approx([0.55 * TILE, 0.875 * TILE], abs=MM), (name, v)
            continue
        if is_wait_on_turn(nxt):                   # thresholds 0.45 / 0.03 / 0.60, the last one blue
            before_wot += 1
            assert list(offsets) == pytest.approx([0.225 * TILE, 0.515 * TILE, 0.8 * TILE], abs=MM), (name, v)
            assert list(offsets.values())[-1] == {BLUE}, (name, v)
            continue
        assert list(offsets) == pytest.approx([0.225 * TILE, 0.55 * TILE, 0.875 * TILE], abs=MM), (name, v)
        last = list(offsets.values())[-1]
        assert last == ({BLUE} if is_turn(nxt) else {BLUE, BLACK, RED}), (name, v)
    assert before_wot == 2 and after_wot == 2


def test_a_bar_is_drawn_29_mm_long_and_its_colour_zone_reaches_6_3_mm_behind_it():
    # The 25 mm indicator is 91 px, lengthened 8 px at each end: 107 px; its zone 15 + 8 px.
    assert PROTO.bar_length_mm * 3.646 == pytest.approx(107, abs=3.646 * MM)
    assert PROTO.bar_zone_mm * 3.646 == pytest.approx(23, abs=3.646 * MM)
    name, inst, plan = PLANS[0]
    path = plan[0]
    tl = agent_timeline(inst, path)
    checked = 0
    for i, v in enumerate(visits(path)):
        if not (v.came is not None and v.came == v.goes and not v.waits) or i == 0:
            continue
        for d in bar_offsets(tl, v):
            t_bar = (v.arrive - 0.5) * STEP + d / TILE * STEP
            for age in (0.2, 0.6, 1.0):
                shapes = scene_at(tl, t_bar + age)
                on_bar = local(v, d - TILE / 2, 0)
                on_bar = (on_bar[0] - v.came[1] * 12, on_bar[1] + v.came[0] * 12)  # off the line
                color = color_at(shapes, on_bar)
                assert color in (BLUE, BLACK, RED)
                for behind in (1, 3, 5.3):
                    assert color_at(shapes, local(v, d - TILE / 2 - behind, 0)) == color
            checked += 1
    assert checked >= 10


def test_the_prototype_profile_against_the_thesis_text():
    assert (PROTO.tile_mm, PROTO.tile_borders, PROTO.preview_mm) == (52, True, 1.6)
    assert DisplayConfig().tile_mm == 50
    inst, plan = maps.experiment("snake")
    tl = timeline(inst, plan, PROTO, 3)
    # The small preview triangle: the wall width, 7 px, centred on the tile edge, half outside.
    first = plan[0]
    gx, gy = first[1][0] - first[0][0], first[1][1] - first[0][1]
    edge = ((first[0][0] + 0.5 + gx / 2) * TILE, (first[0][1] + 0.5 + gy / 2) * TILE)
    assert frame_of(tl, -1, edge) == BLACK
    assert frame_of(tl, -1, (edge[0] - gx * 1.5, edge[1] - gy * 1.5)) != BLACK
    assert frame_of(tl, -1, (edge[0] + gy * 1.2, edge[1] + gx * 1.2)) != BLACK


# --- The moving ends of a line, stops and departures (heads.py) ---------------------------------
# The prototype draws a mark at the head every frame and keeps it tail_s: on a straight line a
# zero-length line lengthened 8 px at both ends, 18 px wide (ozobot_agent.py 92-102, drawables.py
# 16-40): the line leads the head by 8-9 px, 2.2-2.5 mm, and its tail end is as far behind where
# the head was tail_s ago; on a curve a 3 degree sliver ending square at the head
# (path_position.py 115-158).
LEAD = (8 / 3.646, 9 / 3.646)
LINE = (BLUE, BLACK, RED)


def along(v, point, mm, direction):
    return (point[0] + direction[0] * mm, point[1] + direction[1] * mm)


def test_on_a_straight_line_the_line_leads_the_head_by_2_2_mm_and_trails_the_tail_by_as_much():
    assert line_end_mm(PROTO) == pytest.approx(LEAD[0], abs=0.01)
    checked = 0
    for name, inst, path, vs, i in STRAIGHT:
        tl, v = agent_timeline(inst, path), vs[i]
        t = (v.leave + 0.2) * STEP             # head 0.4 into the exit half: clear of its bars
        head = tl.head(0, t)
        assert head == pytest.approx(local(v, 0.2 * TILE, 0))
        assert frame_of(tl, t, along(v, head, LEAD[0] - MM, v.goes)) == BLUE, (name, v)
        assert frame_of(tl, t, along(v, head, LEAD[1] + MM, v.goes)) not in LINE, (name, v)
        # A tail later the head's mark of that moment is the line's tail end.
        later = t + TAIL
        if i + 2 < len(vs) and not vs[i + 1].waits and not is_reverse(vs[i + 1].came, vs[i + 1].goes):
            assert frame_of(tl, later, along(v, head, -(LEAD[0] - MM), v.goes)) in LINE, (name, v)
            assert frame_of(tl, later, along(v, head, -(LEAD[1] + MM), v.goes)) not in LINE, (name, v)
        checked += 1
    assert checked == len(STRAIGHT) > 100


TURNS = visits_where(lambda vs, i: is_turn(vs[i]) and not is_wait_on_turn(vs[i - 1]))


def test_on_a_curve_the_line_ends_square_at_the_head_and_trails_3_degrees_behind():
    for name, inst, path, vs, i in TURNS:
        tl, v = agent_timeline(inst, path), vs[i]
        mm_deg = math.degrees(MM / PROTO.curve_radius_mm)
        t = (v.arrive + 0.25) * STEP          # head at 67.5 degrees
        assert tl.head(0, t) == pytest.approx(on_arc(v, 67.5), abs=0.01)
        assert frame_of(tl, t, on_arc(v, 67.5 - mm_deg)) == BLUE, (name, v)
        # no lead, no round cap: 1 mm ahead is white, also at the outer edge of the line
        assert frame_of(tl, t, on_arc(v, 67.5 + mm_deg)) not in LINE, (name, v)
        assert frame_of(tl, t + TAIL, on_arc(v, 67.5 - 3 + mm_deg)) == BLUE, (name, v)
        assert frame_of(tl, t + TAIL, on_arc(v, 67.5 - 3 - mm_deg)) not in LINE, (name, v)
    assert len(TURNS) > 100


STOPS = visits_where(lambda vs, i: vs[i].waits and vs[i].came is not None and not is_turn(vs[i])
                     and not is_wait_on_turn(vs[i]))


@pytest.mark.parametrize("case", STOPS, ids=lambda c: f"{c[0]}-{c[4]}")
def test_a_stop_holds_its_line_end_then_leaves_from_a_dot_in_the_middle_never_drawing_the_gap(case):
    # On a stop the head is held a quarter tile before the middle, redrawn there until the end of
    # the arrival step (path_position.py 58-67); nothing is drawn while it waits (ozobot_agent.py
    # 29-31); half a step before the departure it stands in the middle, a dot (its entry direction
    # is "none": path_position.py 46-56, tile.py 95-98), and it never draws the stretch between.
    name, inst, path, vs, i = case
    tl, v = agent_timeline(inst, path), vs[i]
    uturn = is_reverse(v.came, v.goes)
    end, hold, dot = -PROTO.stop_offset_mm, (v.arrive + 0.5) * STEP, (v.leave - 0.5) * STEP
    assert TILE / 4 - LEAD[1] - MM < -end < TILE / 4 - LEAD[0] + MM
    assert frame_of(tl, hold + TAIL - 2 * FRAME, local(v, end - MM, 0)) in LINE
    if not uturn:                             # (a U-turn's next line comes back over it)
        assert frame_of(tl, hold + TAIL + 2 * FRAME, local(v, end - MM, 0)) not in LINE
    gap = [end + MM, (end - PROTO.code_radius_mm) / 2 if uturn else end / 2,
           -PROTO.code_radius_mm - MM if uturn else -LEAD[1] - MM]
    for k in range(int((min(dot, v.leave * STEP + 0.3) - v.arrive * STEP) / 0.1)):
        t = v.arrive * STEP + 0.1 * k
        if uturn and t > dot:
            break
        assert not {frame_of(tl, t, local(v, d, 0)) for d in gap} & set(LINE), (t, gap)
    assert frame_of(tl, dot - 2 * FRAME, local(v, 0, 0)) != BLUE
    assert frame_of(tl, dot + 2 * FRAME, local(v, 0, 0)) == BLUE
    assert frame_of(tl, dot + 2 * FRAME, local(v, -(LEAD[0] - MM), 0)) == BLUE
    assert frame_of(tl, dot + 2 * FRAME, local(v, -(LEAD[1] + MM), 0)) != BLUE
    # Version 4's stop_line_at_departure draws the gap at the departure, as OzoNav did before.
    v4 = timeline(Instance(inst.grid, starts=[path[0]], goals=[path[-1]]), [list(path)], PROTO, 4,
                  Version4(stop_line_at_departure=True, guide_along_next_move=False))
    assert frame_of(v4, v.leave * STEP + FRAME, local(v, end / 2, 0)) == BLUE


def test_the_twelve_plans_have_stops_and_u_turns():
    # one straight stop (evacuation_robust) and two U-turns (the orderings)
    assert len(STOPS) == 3 and sum(is_reverse(v[3][v[4]].came, v[3][v[4]].goes) for v in STOPS) == 2


def test_at_the_goal_the_head_mark_stays_for_good():
    for name, inst, plan in PLANS:
        for path in plan:
            tl, v = agent_timeline(inst, path), visits(path)[-1]
            if v.came is None:
                continue
            v = dataclasses.replace(v, goes=v.came)
            for t in (tl.duration + 1, tl.duration + 60):
                assert frame_of(tl, t, local(v, -PROTO.stop_offset_mm - MM, 0)) == BLUE, name
                assert frame_of(tl, t, local(v, -PROTO.stop_offset_mm + MM, 0)) not in LINE, name
                assert frame_of(tl, t, local(v, -PROTO.stop_offset_mm - 2 * LEAD[1] - MM, 0)) not in LINE, name
