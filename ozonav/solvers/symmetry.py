"""Corridor and rectangle reasoning for the improved CBS (after Li et al., AAAI 2019, ICAPS 2020).

Two agents that must cross a corridor - a chain of cells with two neighbours each - in opposite
directions cannot pass inside it: one goes through first, the other waits. Plain CBS discovers
this one time step at a time, generating a node for every possible wait of either agent. Corridor
reasoning splits once, on *who goes first*, with range constraints on the corridor's ends.

Let the corridor run from end ``e1`` to end ``e2`` over ``k`` moves, agent ``a1`` cross it
towards ``e2`` and ``a2`` towards ``e1``. If ``a2`` goes first, reaching ``e1`` no earlier than
``t2(e1)`` (a lower bound: its BFS distance), then ``a1`` enters the corridor only after ``a2``
left it and reaches ``e2`` no earlier than ``t2(e1) + k + 1``. So either

* ``a1`` is not at ``e2`` during ``[0, R1]``, ``R1 = min(t2(e1) + k, t1'(e2) - 1)``, or
* ``a2`` is not at ``e1`` during ``[0, R2]``, ``R2 = min(t1(e2) + k, t2'(e1) - 1)``,

where ``t1'(e2)`` is ``a1``'s BFS distance to ``e2`` with the corridor removed: before that time
``a1`` can only arrive at ``e2`` *through* the corridor. Every plan obeys one of the two (if both
were broken, both agents crossed, in some order, too early), so the split is complete. It needs
both starts outside the corridor (and ``a1`` not starting at ``e2``, ``a2`` not at ``e1``).

>>> from ozonav.grid import Grid
>>> from ozonav.solvers.lowlevel import Compact
>>> g = Compact(Grid(5, 3, blocked={(1, 0), (2, 0), (3, 0), (1, 2), (2, 2), (3, 2)}))
>>> corridor(g, g.index((2, 1)))
((8, 7, 6), 9, 5)
"""

from __future__ import annotations

from collections import deque

from .lowlevel import INF, Compact


def corridor(g: Compact, v: int):
    """The corridor through ``v``: ``(inner cells in order, end1, end2)``, or ``None``.

    ``v`` must have exactly two neighbours; the chain grows both ways while cells have two
    neighbours. A chain that closes into a cycle is not a corridor.
    """
    nbrs = g.neighbours
    if len(nbrs[v]) != 2:
        return None
    ends = []
    sides = []
    for first in nbrs[v]:
        prev, cur, side = v, first, []
        while len(nbrs[cur]) == 2:
            side.append(cur)
            a, b = nbrs[cur]
            prev, cur = cur, (b if a == prev else a)
            if cur == v:
                return None  # a ring
        ends.append(cur)
        sides.append(side)
    inner = tuple(reversed(sides[0])) + (v,) + tuple(sides[1])
    return inner, ends[0], ends[1]


def _distances_avoiding(g: Compact, source: int, blocked: frozenset[int]) -> list[int]:
    dist = [INF] * g.n
    dist[source] = 0
    queue = deque([source])
    while queue:
        c = queue.popleft()
        for nxt in g.neighbours[c]:
            if dist[nxt] == INF and nxt not in blocked:
                dist[nxt] = dist[c] + 1
                queue.append(nxt)
    return dist


class Corridors:
    """Corridor lookups and the distance tables they need, cached for one search."""

    def __init__(self, g: Compact, starts: list[int]):
        self.g, self.starts = g, starts
        self._corridor: dict[int, object] = {}
        self._avoid: dict[tuple, list[int]] = {}

    def at(self, v: int):
        if v not in self._corridor:
            self._corridor[v] = corridor(self.g, v)
        return self._corridor[v]

    def avoiding(self, agent: int, inner: tuple) -> list[int]:
        key = (agent, inner[0], inner[-1])
        if key not in self._avoid:
            self._avoid[key] = _distances_avoiding(self.g, self.starts[agent], frozenset(inner))
        return self._avoid[key]

    def split(self, conflict: tuple, paths) -> list[tuple[int, dict]] | None:
        """Corridor branches for a vertex or swap conflict inside a corridor, else ``None``."""
        if conflict[0] == "v":
            _, a, b, cell, _t = conflict
            cells = (cell,)
        elif conflict[0] == "e":
            _, a, b, u, w, _t = conflict
            cells = (u, w)
        else:
            return None
        found = next((self.at(c) for c in cells if self.at(c) is not None), None)
        if found is None:
            return None
        inner, e1, e2 = found
        if e1 == e2:
            return None
        k = len(inner) + 1
        inside = set(inner)
        dist_to = self.g.dist_to
        for a1, a2, end1, end2 in ((a, b, e1, e2), (a, b, e2, e1)):
            s1, s2 = self.starts[a1], self.starts[a2]
            if s1 in inside or s2 in inside or s1 == end2 or s2 == end1:
                continue
            t1 = dist_to(end2)[s1]   # a1's earliest time at its far end (BFS, no constraints)
            t2 = dist_to(end1)[s2]
            r1 = min(t2 + k, self.avoiding(a1, inner)[end2] - 1)
            r2 = min(t1 + k, self.avoiding(a2, inner)[end1] - 1)
            if r1 < 0 or r2 < 0:
                continue
            # Only worth it when both current paths break their range (each child then replans).
            if _visits_by(paths[a1], end2, r1) and _visits_by(paths[a2], end1, r2):
                return [(a1, {a1: (("range", end2, 0, r1),)}), (a2, {a2: (("range", end1, 0, r2),)})]
        return None


def _visits_by(path: tuple, cell: int, last: int) -> bool:
    if path[-1] == cell and len(path) - 1 <= last:
        return True
    return any(v == cell for v in path[: last + 1])




def rectangle_split(g: Compact, a: int, b: int, starts: list[int], goals: list[int], paths):
    """Rectangle reasoning for agents ``a`` and ``b`` (after Li et al., AAAI 2019), or ``None``.

    Flip the axes so that both agents move right and down (neither left nor up) from start to
    goal. Call *vertical* the agent that starts above the other one's start row and right of its
    column, and exits below the other's goal row and left of its goal column; the other one is
    *horizontal*. With ``R = [x0, x1] x [y0, y1]``, ``x0`` the vertical agent's start column,
    ``x1`` its goal column, ``y0`` the horizontal agent's start row and ``y1`` its goal row, and
    both starts on one anti-diagonal (``x + y`` equal, so both reach any cell of ``R`` at the same
    earliest time ``T``): a path at a cell at its earliest time ``T`` never waited nor turned back.
    The vertical agent at its bottom barrier ``y = y1`` and the horizontal one at its right
    barrier ``x = x1``, each at ``T``, would have crossed ``R`` top-to-bottom and left-to-right
    without waiting - two 4-connected crossings share a cell, which both reach at the same ``T``:
    a collision. So every plan keeps one of the two agents off its barrier at those times, and
    the split "vertical agent off its barrier" / "horizontal agent off its barrier" is complete.
    It is used only when both current paths touch their barrier (each child then replans).
    """
    w = g.width
    sa, sb, ga, gb = starts[a], starts[b], goals[a], goals[b]
    pa = [(sa % w, sa // w), (ga % w, ga // w)]
    pb = [(sb % w, sb // w), (gb % w, gb // w)]
    flips = []
    for axis in (0, 1):
        da = pa[1][axis] - pa[0][axis]
        db = pb[1][axis] - pb[0][axis]
        if da * db < 0 or (da == 0 and db == 0):
            return None
        flips.append(-1 if (da or db) < 0 else 1)
    fx, fy = flips

    def tr(p):
        return (p[0] * fx, p[1] * fy)

    def back(x, y):
        return (y * fy) * w + x * fx

    sa_, ga_, sb_, gb_ = tr(pa[0]), tr(pa[1]), tr(pb[0]), tr(pb[1])
    if sa_[0] + sa_[1] != sb_[0] + sb_[1]:
        return None
    for (v, sv, gv), (hz, sh, gh) in (((a, sa_, ga_), (b, sb_, gb_)), ((b, sb_, gb_), (a, sa_, ga_))):
        if not (sh[0] <= sv[0] and sv[1] <= sh[1] and gv[0] <= gh[0] and gh[1] <= gv[1]):
            continue
        x0, x1, y0, y1 = sv[0], gv[0], sh[1], gh[1]
        if x1 < x0 or y1 < y0:
            continue
        free = g.free
        bar_v = tuple(("v", back(x, y1), x - sv[0] + y1 - sv[1]) for x in range(x0, x1 + 1)
                      if back(x, y1) in free)
        bar_h = tuple(("v", back(x1, y), x1 - sh[0] + y - sh[1]) for y in range(y0, y1 + 1)
                      if back(x1, y) in free)
        if _touches(paths[v], bar_v) and _touches(paths[hz], bar_h):
            return [(v, {v: bar_v}), (hz, {hz: bar_h})]
    return None


def _touches(path: tuple, barrier: tuple) -> bool:
    last = len(path) - 1
    return any(path[min(t, last)] == cell for _, cell, t in barrier)


__all__ = ["corridor", "Corridors", "rectangle_split"]
