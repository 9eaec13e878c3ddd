"""Version 3's bars (artificial intersections) and the colours they give the line before them.

Bars sit where the prototype put them (:data:`BAR_OFFSETS`: 11.25, 27.5 and 43.75 mm from the
entry edge of a 50 mm tile), only on tiles driven straight through, none on the entry half of the
tile after a wait on a turn. The last bar before a turn or a wait on a turn is blue; version 4 may
add a second one and treat stops like turns (:class:`~ozonav.display.version4.Version4`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..maneuvers import Visit
from .config import DisplayConfig
from .geometry import Point
from .schedule import INF, _Piece
from .version4 import Version4


@dataclass(frozen=True)
class _Bar:
    at: Point
    tangent: Point
    s: float
    passed: float
    blue: bool = False


def _bar_colors(pieces: list[_Piece], bars: list[_Bar], config: DisplayConfig, v4: Version4):
    """Version 3, one agent: the last bar before a turn and the line after it stay blue; the
    ``bar_zone_mm`` of line behind every bar shows the bar's colour (where the robot's colour
    sensor is when its line sensors meet the bar) and stays as long as the bar. Version 4 may add a
    second blue bar before a turn and treat stops like turns (:class:`Version4`)."""
    pieces, bars = list(pieces), list(bars)
    extra: list[_Bar] = []
    k = 0                  # bars[:k] lie behind the current piece
    since = -INF           # where the last turn or stop began: bars before it belong to it
    for i, piece in enumerate(pieces):
        while k < len(bars) and bars[k].s <= piece.s + 1e-9:
            k += 1
        # The last bar before a turn, and before a wait on a turn (ozobot_agent.py 67-75,
        # position_tile.py 32-34: a wait on a turn is a turn tile), is blue.
        slows = piece.curved or piece.wot or (v4.slow_before_stop and piece.stop)
        if not slows:
            continue
        if not piece.curved:
            pieces[i] = replace(piece, slow=True)            # the line into the stop, too
        if k and bars[k - 1].s > since:
            last = bars[k - 1] = replace(bars[k - 1], blue=True)
            first = last
            if piece.curved and v4.two_blue_bars_before_turn and k >= 2 and bars[k - 2].s > since:
                first = bars[k - 2] = replace(bars[k - 2], blue=True)
            for j in range(i - 1, -1, -1):
                if pieces[j].s < first.s - 1e-9:
                    break
                pieces[j] = replace(pieces[j], slow=True)
            if piece.curved and v4.double_bar_before_turn and k >= 2 and bars[k - 2].s > since:
                extra.append(_between(bars[k - 2], last))
        since = piece.s
    bars = sorted(bars + extra, key=lambda b: b.s)
    zone = config.bar_zone_mm
    pieces = _split_at(pieces, sorted(b.s - zone for b in bars))
    for i, piece in enumerate(pieces):
        if piece.curved:
            continue
        middle = piece.s + math.dist(piece.a, piece.b) / 2
        ahead = [b for b in bars if b.s - zone <= middle < b.s]
        if ahead:
            # The bar and its zone are drawn once, when the head reaches the bar; a mark drawn
            # later is drawn on top (the last 2.2 mm before the bar): the newer one's age shows.
            bar = ahead[0]
            clock = max(bar.passed, piece.passed if piece.clock is None else piece.clock)
            pieces[i] = replace(piece, clock=clock, until=clock + config.tail_s, slow=piece.slow or bar.blue)
    return pieces, bars


def _between(a: _Bar, b: _Bar) -> _Bar:
    """A blue bar half way between two bars of one straight stretch."""
    mid = ((a.at[0] + b.at[0]) / 2, (a.at[1] + b.at[1]) / 2)
    return _Bar(mid, b.tangent, (a.s + b.s) / 2, (a.passed + b.passed) / 2, blue=True)


def _split_at(pieces: list[_Piece], cuts: list[float]) -> list[_Piece]:
    """The straight pieces cut where ``cuts`` (arc lengths) fall inside them."""
    out = []
    for piece in pieces:
        n = math.dist(piece.a, piece.b)
        inside = [c for c in cuts if piece.s + 1e-6 < c < piece.s + n - 1e-6] if not piece.curved else []
        start, s0, a = piece.passed, piece.s, piece.a
        for c in inside:
            f = (c - piece.s) / n
            p = (piece.a[0] + f * (piece.b[0] - piece.a[0]), piece.a[1] + f * (piece.b[1] - piece.a[1]))
            out.append(_shifted(piece, a, p, s0, start - piece.passed))
            start, s0, a = piece.passed + (c - piece.s) * piece.s_per_mm, c, p
        out.append(_shifted(piece, a, piece.b, s0, start - piece.passed) if inside else piece)
    return out


def _shifted(piece: _Piece, a: Point, b: Point, s: float, dt: float) -> _Piece:
    """The part ``a``-``b`` of a straight piece, from arc length ``s``: its times ``dt`` later."""
    later = {name: getattr(piece, name) + dt for name in ("clock", "until") if getattr(piece, name) is not None}
    return replace(piece, a=a, b=b, s=s, passed=piece.passed + dt, round_caps=False, **later)


#: Where the prototype puts a tile's three bars: the head's position when it first passes these
#: fractions of its half tile, entry half then exit half (``path_position.py`` 160-174); before a
#: wait on a turn the exit half's two come earlier.
BAR_OFFSETS = (0.45, 0.10, 0.75)
BAR_OFFSETS_BEFORE_WOT = (0.45, 0.03, 0.60)


def _bar_positions(visit: Visit, is_entry: bool, config: DisplayConfig, before_wot: bool = False) -> list[float]:
    """Arc lengths within a straight half where bars go: three per tile, one on the entry half
    (11.25 mm from the edge of a 50 mm tile), two on the exit half (2.5 and 18.75 mm after the
    middle; before a wait on a turn 0.75 and 15 mm)."""
    h = config.tile_mm / 2
    first, *second = BAR_OFFSETS_BEFORE_WOT if before_wot else BAR_OFFSETS
    return [first * h] if is_entry else [f * h for f in second]


__all__: list[str] = []
