"""Symmetry reasoning for the improved CBS: target and rectangle conflicts (Li et al. 2019-2021).

Each kind replaces a conflict that plain CBS would split one time step at a time by one split
that rules out a whole family of symmetric collisions; each is complete (every plan obeys one child),
argued next to its function.

Corridor conflicts, the third kind, live in :mod:`ozonav.solvers.corridors`.
"""

from __future__ import annotations

from typing import NamedTuple

from .conflicts import VertexConflict
from .lowlevel import ArriveAfter, ArriveBy, Compact, NotAt, NotFrom
from .mdd import level


# -- target reasoning ---------------------------------------------------------------------------

def target_of(conflict, goals: list[int], costs: list[int]) -> tuple[int, int] | None:
    """``(sitter, passer)`` when a vertex conflict is on a goal its agent already sits on.

    Target reasoning (Li et al., ICAPS 2020): the sitter ``s`` reached its goal for good at
    ``costs[s] <= t`` and the passer stands on it at ``t``. Either the sitter arrives after ``t``
    (:class:`ArriveAfter`), or it arrives by ``t`` and then nobody else may stand on its goal from
    ``t`` on (:class:`ArriveBy` for it, :class:`NotFrom` for the passer). Every plan does one of
    the two, so :func:`target_split` is complete.
    """
    if not isinstance(conflict, VertexConflict):
        return None
    for sitter, passer in ((conflict.b, conflict.a), (conflict.a, conflict.b)):
        if conflict.cell == goals[sitter] and conflict.t >= costs[sitter]:
            return sitter, passer
    return None


def target_split(sitter: int, passer: int, conflict: VertexConflict, num_agents: int) -> list[tuple[int, dict]]:
    """The two children; in the second *every* other agent is kept off the goal from ``t`` on.

    (As in CBSH2-RTC, whose length constraint on the sitter binds all agents: any of them on the
    goal later would collide with the sitter, so this loses no plan and saves one split per
    agent that would cross the goal later.)
    """
    t = conflict.t
    off = (NotFrom(conflict.cell, t),)
    right = {i: off for i in range(num_agents) if i != sitter}
    right[sitter] = (ArriveBy(t),)
    return [(sitter, {sitter: (ArriveAfter(t),)}), (passer, right)]


# -- rectangle reasoning ------------------------------------------------------------------------

class RectangleConflict(NamedTuple):
    """Agents ``a`` and ``b`` collide at ``cell`` at ``t`` inside a rectangle; the barriers split it."""

    a: int
    b: int
    cell: int
    t: int
    barrier_a: tuple
    barrier_b: tuple
    kind = "rectangle"

    @property
    def time(self) -> int:
        return self.t


def rectangle(g: Compact, conflict: VertexConflict, path_a: tuple, path_b: tuple, mdd_a, mdd_b,
              goal_a: int, goal_b: int) -> tuple[RectangleConflict, bool, bool] | None:
    """The rectangle conflict behind a vertex conflict, and whether each barrier cuts its MDD.

    After Li et al. (AAAI 2019; with MDDs as in their AIJ 2021 paper). An *entry* of agent ``i``
    is a time ``s_i <= t`` at which every path of its current cost is at one cell ``S_i``
    (a singleton of its MDD; time 0 and its start always qualify), with ``|S_i - cell| = t - s_i``
    (Manhattan): the path moves straight towards the conflict. An *exit* ``G_i`` is the same
    after ``t``. Flip the axes so that both agents move right and down. Let ``Rs`` be the larger
    of the entries' coordinates and ``Rg`` the smaller of the exits'; call *horizontal* the agent
    whose entry is left of and below the other's (it enters the box ``[Rs, Rg]`` from the left)
    and *vertical* the other one (it enters from the top). The horizontal agent's barrier is the
    right side ``x = Rg.x`` of the box, the vertical one's the bottom ``y = Rg.y``, each cell
    ``v`` at the time the agent reaches it moving straight from its entry: ``s_i + |S_i - v|``.

    **Completeness.** Suppose a plan has agent ``i`` on a cell ``v`` of its barrier at that time.
    Its path then passed ``S_i`` at ``s_i``: for ``s_i = 0`` trivially; otherwise ``v`` is kept
    only where it lies in the (exact) MDD at a time before the agent's cost, so the path's prefix
    followed by an MDD path from ``(v, time)`` on is a path of the current cost that obeys the
    agent's constraints - and every such path is at ``S_i`` at ``s_i``. A path at ``v`` exactly
    ``|S_i - v|`` steps after ``S_i`` moved straight without waiting: the horizontal agent crossed
    the box from its left side to its right side, the vertical one from top to bottom. Two such
    4-connected crossings share a cell ``w``, which both reach at ``s_i + |S_i - w|`` - the same
    time for both, since ``s_a + |S_a - cell| = t = s_b + |S_b - cell|`` and ``w`` lies beyond both
    entries. That is a collision, so no plan has both agents on their barriers: the two children
    "horizontal agent off its barrier" / "vertical agent off its barrier" lose no plan.

    Returned only when both current paths touch their barriers (each child then replans).
    """
    t, cell = conflict.t, conflict.cell
    if t >= len(path_a) - 1 or t >= len(path_b) - 1:
        return None  # at or after an agent's arrival: a target conflict
    w = g.width
    cx, cy = cell % w, cell // w
    best = None
    for ea in _entries(mdd_a, path_a, t, cx, cy, w):
        for eb in _entries(mdd_b, path_b, t, cx, cy, w):
            xa = _exits(mdd_a, path_a, goal_a, t, cx, cy, w)
            xb = _exits(mdd_b, path_b, goal_b, t, cx, cy, w)
            found = _barriers(g, ea, eb, xa, xb, mdd_a, mdd_b, goal_a, goal_b, (cx, cy))
            if found is None:
                continue
            bar_a, bar_b, area = found
            if not (_touches(path_a, bar_a) and _touches(path_b, bar_b)):
                continue
            cut_a, cut_b = _cuts(g, mdd_a, goal_a, bar_a), _cuts(g, mdd_b, goal_b, bar_b)
            key = (cut_a + cut_b, area)
            if best is None or key > best[0]:
                best = (key, RectangleConflict(conflict.a, conflict.b, cell, t, bar_a, bar_b), cut_a, cut_b)
            if cut_a and cut_b:
                return best[1:]
    return None if best is None else best[1:]


#: Entry candidates tried per agent (the earliest ones: the larger the box, the stronger the split).
MAX_ENTRIES = 3


def _entries(mdd, path, t, cx, cy, w):
    found = []
    for s in range(t + 1):
        v = path[s]
        if abs(v % w - cx) + abs(v // w - cy) == t - s and (s == 0 or len(level(mdd, s, path[-1])) == 1):
            found.append((s, v))
            if len(found) == MAX_ENTRIES:
                break
    return found


def _exits(mdd, path, goal, t, cx, cy, w):
    """The latest cell the path reaches straight from the conflict (a singleton if there is one).

    Exits only place the barriers; any choice keeps the split complete.
    """
    last, straight = len(path) - 1, None
    for e in range(last, t, -1):
        v = path[e]
        if abs(v % w - cx) + abs(v // w - cy) == e - t:
            if len(level(mdd, e, goal)) == 1:
                return v
            straight = v if straight is None else straight
    return path[t] if straight is None else straight


def _barriers(g, ea, eb, xa, xb, mdd_a, mdd_b, goal_a, goal_b, c):
    w = g.width
    (sa_t, sa), (sb_t, sb) = ea, eb
    pts = [(sa % w, sa // w), (sb % w, sb // w), (xa % w, xa // w), (xb % w, xb // w)]
    flip = []
    for axis in (0, 1):
        # Both agents move straight from their entries to the conflict: towards it on each axis.
        da, db = c[axis] - pts[0][axis], c[axis] - pts[1][axis]
        if da * db < 0:
            return None
        d = da or db or (pts[2][axis] - c[axis]) or (pts[3][axis] - c[axis])
        flip.append(-1 if d < 0 else 1)
    fx, fy = flip
    C = (c[0] * fx, c[1] * fy)
    Sa, Sb, Ga, Gb = [(p[0] * fx, p[1] * fy) for p in pts]
    Ga, Gb = (max(Ga[0], C[0]), max(Ga[1], C[1])), (max(Gb[0], C[0]), max(Gb[1], C[1]))
    if Sa == Sb:
        return None
    rs = (max(Sa[0], Sb[0]), max(Sa[1], Sb[1]))
    rg = (min(Ga[0], Gb[0]), min(Ga[1], Gb[1]))
    if rg[0] < rs[0] or rg[1] < rs[1] or rs == rg:
        return None
    if Sa[0] <= Sb[0] and Sa[1] >= Sb[1]:
        horizontal = "a"
    elif Sb[0] <= Sa[0] and Sb[1] >= Sa[1]:
        horizontal = "b"
    else:
        return None  # one entry lies behind the other in both axes: no crossing is forced
    free = g.free

    def barrier(S, s_t, cells, mdd, goal):
        out = []
        cost = len(mdd) - 1
        for X, Y in cells:
            v = (Y * fy) * w + X * fx
            if v not in free:
                continue
            time = s_t + abs(X - S[0]) + abs(Y - S[1])
            # Past the start, a barrier cell needs the MDD argument (see rectangle()).
            if s_t > 0 and (time >= cost or v not in mdd[time]):
                continue
            out.append(NotAt(v, time))
        return tuple(out)

    right = [(rg[0], y) for y in range(rs[1], rg[1] + 1)]
    bottom = [(x, rg[1]) for x in range(rs[0], rg[0] + 1)]
    if horizontal == "a":
        bar_a, bar_b = barrier(Sa, sa_t, right, mdd_a, goal_a), barrier(Sb, sb_t, bottom, mdd_b, goal_b)
    else:
        bar_a, bar_b = barrier(Sa, sa_t, bottom, mdd_a, goal_a), barrier(Sb, sb_t, right, mdd_b, goal_b)
    if not bar_a or not bar_b:
        return None
    return bar_a, bar_b, (rg[0] - rs[0] + 1) * (rg[1] - rs[1] + 1)


def _touches(path: tuple, barrier: tuple) -> bool:
    last = len(path) - 1
    return any(path[min(c.t, last)] == c.cell for c in barrier)


def _cuts(g: Compact, mdd, goal: int, barrier: tuple) -> bool:
    """Whether every path through the MDD's levels meets the barrier (its agent must pay more)."""
    blocked = {(c.cell, c.t) for c in barrier}
    moves = g.moves
    depth = max(len(mdd) - 1, max(c.t for c in barrier))
    here = {next(iter(mdd[0]))} - {v for v, t in blocked if t == 0}
    for t in range(1, depth + 1):
        lv = level(mdd, t, goal)
        here = {v for u in here for v in moves[u] if v in lv and (v, t) not in blocked}
        if not here:
            return True
    return False


__all__ = ["target_of", "target_split", "RectangleConflict", "rectangle"]
