"""Version 3's bars (artificial intersections) and the colours they give the line before them.

Bars sit a third of a tile apart, a quarter of that shifted forwards (12.5, 29.2, 45.8 mm from the
entry edge of a 50 mm tile), only on tiles driven straight through. The last bar before a turn is
blue; version 4 may add a second one and treat stops like turns (:class:`~ozonav.display.version4.Version4`).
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
        slows = piece.curved or (v4.slow_before_stop and piece.stop)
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
            bar = ahead[0]
            until = max(bar.passed, piece.passed) + config.tail_s
            pieces[i] = replace(piece, clock=bar.passed, until=until, slow=piece.slow or bar.blue)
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
            out.append(replace(piece, a=a, b=p, s=s0, passed=start, round_caps=False))
            start, s0, a = piece.passed + (c - piece.s) * piece.s_per_mm, c, p
        out.append(replace(piece, a=a, s=s0, passed=start) if inside else piece)
    return out


def _bar_positions(visit: Visit, is_entry: bool, config: DisplayConfig) -> list[float]:
    """Arc lengths within a straight half where bars go: three per tile, shifted forwards."""
    tile, h = config.tile_mm, config.tile_mm / 2
    us = [tile * (k + 0.75) / 3 for k in range(3)]
    return [u for u in us if u < h] if is_entry else [u - h for u in us if u > h]


__all__: list[str] = []
