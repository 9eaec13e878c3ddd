"""Animated paths of display versions 1-4 (and 0's full paths), cut into timed pieces.

Each agent's *track* is the line its head follows: per tile an entry half (edge to middle) and an
exit half (middle to edge), straight, or a quarter circle on a turn (versions 2 and 3). Plan step
``t`` is due at ``t * step_time_s``; the head crosses each half in half a step (so on a curve,
which is shorter, it is slower: why curves are blue). Paths are cut into pieces of at most
``piece_mm`` whose windows come from the schedule, so a renderer only compares times: a piece
appears when the head enters it and goes ``tail_s`` later. Version 3 colours a piece by its age
(blue, black, red by thirds of ``tail_s``) and adds the bars (artificial intersections).

Every rule is the thesis prototype's; ``docs/DISPLAY-RULES.md`` lists each with its thesis
section, the prototype's file and line, and our constant. Where neither the thesis nor the
prototype says, or where we still differ from it:

- On a stop the head still reaches the tile middle on schedule, but the last ``stop_offset_mm`` of
  the line is only drawn when the agent leaves (its pieces count as passed at the departure; the
  prototype draws only a dot in the middle, from half a step before: ``DISPLAY-RULES.md``).
- On a wait on a turn the scheduled head runs straight to the middle and waits there; the screen
  shows the guiding line (:mod:`ozonav.display.waits`) and then the quarter arc from the entry
  edge, its head starting half a step before the departure, as the prototype drew them.
- A piece appears whole when the head reaches its start, so the line's end leads the head by up
  to ``piece_mm`` (the prototype's by 2.2-2.5 mm, its head mark); pieces of a curve have round caps.
- U-turn code colours change every ``code_color_s`` from the scheduled arrival, whatever the
  frame phase.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..maneuvers import Visit, is_perpendicular, is_wait_on_turn, visits
from ..types import Plan
from .bars import _Bar, _bar_colors, _bar_positions
from .config import DisplayConfig
from .geometry import Arc, Circle, Polyline, length, locate
from .heads import arc_overlap, covered, head_draws
from .schedule import INF, Half, Item, Track, _aged, _Piece, _point, cell_center, track
from .version4 import Version4
from .waits import _guide_corner, _wait_items


#: How far ahead of its head the prototype draws the first curve after a wait on a turn, while the
#: head is on the curve's first half: the arc from 3 degrees behind the head to 48 degrees ahead
#: on a left turn (as seen on the screen), 45 on a right turn (``path_position.py`` 126-128, 149-151).
AHEAD_DEG = {"left": 48.0, "right": 45.0}


def full_path_items(plan: Plan, config: DisplayConfig) -> list[Item]:
    """Version 0: each path as one line through the tile middles, shown from Start on."""
    items = []
    for path in plan:
        cells = [v.cell for v in visits(path)]
        if len(cells) > 1:
            points = tuple(cell_center(c, config) for c in cells)
            items.append(Item(Polyline(points, config.line_color, config.line_mm), 0.0, INF, "plan"))
    return items


def animated_items(plan: Plan, config: DisplayConfig, version: int, v4: Version4 | None = None) -> list[Item]:
    """Versions 1-4: pieces of the path shown while the head passed them less than ``tail_s`` ago
    (version 4: version 3 with the improvements ``v4``, default ``Version4()``). In draw order:
    every agent's lines, then every agent's bars, then the guides (:func:`agent_items`)."""
    groups = [agent_items(path, config, version, v4) for path in plan]
    return [item for g in range(3) for agent in groups for item in agent[g]]


def agent_items(path, config: DisplayConfig, version: int, v4: Version4 | None = None):
    """One agent's items of :func:`animated_items`: ``(lines, bars, marks)``. Its U-turn codes come
    first among its lines, under them: the prototype draws the newest on top, and the dot in the
    middle of a departure after a one-step wait comes 0.4 s before the code ends (``heads.py``);
    marks are the guides.

    Agents are drawn independently of each other, so a re-timed path changes only its own items
    (:mod:`ozonav.display.retime`)."""
    v4 = (v4 or Version4()) if version == 4 else Version4.off()
    wot_arc = version >= 2 and not v4.guide_along_next_move
    _, parts = track(path, config, curved=version >= 2, wot_arc=wot_arc)
    pieces: list[_Piece] = []
    bars: list[_Bar] = []
    offset = 0.0
    vs = visits(path)
    after_wot = {i + 1 for i, v in enumerate(vs) if is_wait_on_turn(v)}
    index = {v.arrive: i for i, v in enumerate(vs)}   # a visit is known by its arrival
    contexts, ahead = [], {}
    for k, (half, visit, is_entry, is_curve) in enumerate(parts):
        i = index[visit.arrive]
        context = _Context(before_wot=i + 1 < len(vs) and is_wait_on_turn(vs[i + 1]),
                           after_wot=wot_arc and i in after_wot)
        contexts.append(context)
        # The first curve after a wait on a turn: while its head is on the entry half, the prototype
        # draws the arc up to AHEAD_DEG ahead of it (ozobot_agent.py 34-35, path_position.py 126-128, 149-151).
        if context.after_wot and is_curve and is_entry and not visit.waits:
            cross = visit.came[0] * visit.goes[1] - visit.came[1] * visit.goes[0]
            ahead[k] = (AHEAD_DEG["left"] if cross < 0 else AHEAD_DEG["right"]) / 90 * 2 * length(half.prims)
    draws = head_draws(parts, config, version, v4, ahead)
    for (half, visit, is_entry, is_curve), context in zip(parts, contexts):
        p, b = _cut(half, visit, is_entry, is_curve, config, version, offset, v4, context, draws)
        pieces += p
        bars += b
        offset += length(half.prims)
    if version >= 3:
        pieces, bars = _bar_colors(pieces, bars, config, v4)
    marks = _wait_items(path, config, version, v4) if version >= 2 else []
    lines = []
    for piece in pieces:
        shape = lambda color, piece=piece: Polyline((piece.a, piece.b), color, config.line_mm, piece.round_caps)  # noqa: E731
        lines += _aged(shape, piece.passed, piece.curved or piece.slow, config, version, piece.clock, piece.until)
    bar_items = []
    for bar in bars:
        n = (-bar.tangent[1] * config.bar_length_mm / 2, bar.tangent[0] * config.bar_length_mm / 2)
        ends = ((bar.at[0] + n[0], bar.at[1] + n[1]), (bar.at[0] - n[0], bar.at[1] - n[1]))
        shape = lambda color, ends=ends: Polyline(ends, color, config.bar_width_mm)  # noqa: E731
        bar_items += _aged(shape, bar.passed, bar.blue, config, version)
    codes = [item for item in marks if isinstance(item.shape, Circle)]
    return codes + lines, bar_items, [item for item in marks if not isinstance(item.shape, Circle)]


@dataclass(frozen=True)
class _Context:
    """Where a tile stands relative to a wait on a turn (version 3's rules around it)."""

    before_wot: bool = False     # the next tile is a wait on a turn
    after_wot: bool = False      # the previous tile was one (and its arc is drawn from the entry edge)


def _cut(half: Half, visit: Visit, is_entry: bool, is_curve: bool, config: DisplayConfig, version: int,
         offset: float = 0.0, v4: Version4 | None = None, context: _Context = _Context(), draws=()):
    """Pieces and bars of one half tile (``offset``: the track's arc length where it starts): each
    piece shows from when the head's mark first covers its middle to ``tail_s`` after it last
    does (``draws``, :func:`~ozonav.display.heads.head_draws`)."""
    v4 = v4 or Version4.off()
    total = length(half.prims)
    speed_t = (half.t1 - half.t0) / total
    # On a stop the line ends stop_offset_mm before the middle (kiss problem: the robot coasts on);
    # the prototype never draws the rest (heads.py), version 4's stop_line_at_departure draws it at
    # the departure. On a wait on a turn version 4's guide takes over where the stop's line ends.
    sharp_corner = not is_curve and is_perpendicular(visit.came, visit.goes)
    stop = (version >= 2 and is_entry and not is_curve and (visit.waits or visit.is_last))
    wot = is_entry and is_wait_on_turn(visit)
    hidden, reveal = INF, INF
    if stop:
        hidden = total - (_guide_corner(config, v4) if wot else config.stop_offset_mm)
        if not wot and v4.stop_line_at_departure and visit.leave is not None:
            reveal = visit.leave * config.step_time_s
    # Bars only on tiles driven straight through: none on start, goal, wait or turn tiles; the
    # first after leaving a wait on a turn left out (ozobot_agent.py 64-66).
    through = visit.came is not None and visit.came == visit.goes and not visit.waits
    bar_at = _bar_positions(visit, is_entry, config, context.before_wot) if version >= 3 and through else []
    if context.after_wot and is_entry:
        bar_at = bar_at[1:]
    marks = {0.0, total}
    run = 0.0
    for prim in half.prims:
        run += prim.length
        marks.add(min(run, total))
    if hidden < INF:
        marks.add(hidden)
    marks.update(bar_at)
    marks = sorted(marks)
    pieces = []
    for s0, s1 in zip(marks, marks[1:]):
        if s1 - s0 < 1e-9:
            continue
        n = max(1, math.ceil((s1 - s0) / config.piece_mm - 1e-9))
        for k in range(n):
            a, b = s0 + (s1 - s0) * k / n, s0 + (s1 - s0) * (k + 1) / n
            if a >= hidden - 1e-9 and reveal < INF:
                windows = [(reveal, reveal)]
            else:
                windows = covered(draws, offset + (a + b) / 2)
            if wot and is_curve:      # the arc after a wait on a turn: under the guide until it is drawn
                windows = [w for w in windows if w[1] >= half.t0 - 1e-9]
            if not windows:
                continue
            prim_a, sa = locate(half.prims, (a + b) / 2)
            on_arc = isinstance(prim_a, Arc)
            pa, pb = _point(half.prims, a), _point(half.prims, b)
            if on_arc:     # square ends, lengthened so that the pieces of a curve meet
                e = arc_overlap(config, b - a) / max(math.dist(pa, pb), 1e-12)
                pa, pb = (pa[0] - (pb[0] - pa[0]) * e, pa[1] - (pb[1] - pa[1]) * e), \
                         (pb[0] + (pb[0] - pa[0]) * e, pb[1] + (pb[1] - pa[1]) * e)
            # A sharp corner (version 1) gets a round cap at the tile middle so that it closes.
            at_corner = sharp_corner and (b >= total - 1e-9 if is_entry else a <= 1e-9)
            pieces += [_Piece(pa, pb, offset + a, first, on_arc, at_corner, 0.0 if a >= hidden - 1e-9 else speed_t,
                              stop, clock=last, until=last + config.tail_s, wot=wot) for first, last in windows]
    bars = []
    for s in bar_at:
        prim, sp = locate(half.prims, s)
        bars.append(_Bar(prim.point(sp), prim.tangent(sp), offset + s, half.t0 + s * speed_t))
    return pieces, bars


__all__ = ["Version4", "Item", "Half", "Track", "INF", "cell_center", "track", "full_path_items", "animated_items", "agent_items"]
