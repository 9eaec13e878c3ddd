"""Symmetry reasoning for the improved CBS: target, corridor and rectangle conflicts (Li et al. 2019-2021).

Each kind replaces a conflict that plain CBS would split one time step at a time by one split
that rules out a whole family of symmetric collisions; each is complete (every plan obeys one child),
argued next to its function.

**Corridor reasoning** (Li et al., ICAPS 2020).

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
``a1`` not starting at ``e2`` and ``a2`` not at ``e1``.

**Starts inside the corridor** (as CBSH2-RTC's corridor reasoning allows). Take first arrivals
``T1 <= R1`` at ``e2`` and ``T2 <= R2`` at ``e1``; before ``t'`` they come out of the corridor, so
each agent is inside it during ``[S_i, T_i - 1]``, where ``S_i`` is its last entry (by its near end,
or ``0`` from a start inside: it is never at its far end before ``T_i``). On a chain two agents
cannot change their order without colliding, so if both were inside at once with ``a1`` nearer
``e1`` (the case unless both start inside in the other order, which is skipped), one of them could
not reach its far end. So the intervals are disjoint, say ``T2 <= S1``: ``a1`` is on ``e1`` at
``S1 - 1``, which a vertex or swap collision with ``a2``'s arrival there rules out unless
``S1 >= T2 + 2``, and then ``T1 >= S1 + k - 1 >= t2(e1) + k + 1 > R1``. From a start ``p`` moves
inside, ``t'`` counts the way out by the near end and round: ``p + `` the BFS distance from the
near end to the far end with the inner cells as walls.

>>> from ozonav.grid import Grid
>>> from ozonav.solvers.lowlevel import Compact
>>> g = Compact(Grid(5, 3, blocked={(1, 0), (2, 0), (3, 0), (1, 2), (2, 2), (3, 2)}))
>>> corridor(g, g.grid.index((2, 1)))
((8, 7, 6), 9, 5)
"""

from __future__ import annotations

from typing import NamedTuple

from .conflicts import SwapConflict, VertexConflict
from .lowlevel import ArriveAfter, ArriveBy, Compact, NotAt, NotDuring, NotFrom, Table, earliest_arrival
from .mdd import level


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


class Corridors:
    """Corridor lookups and the distance tables they need, cached for one search."""

    def __init__(self, g: Compact, starts: list[int]):
        self.g, self.starts = g, starts
        self._corridor: dict[int, object] = {}
        self._avoid: dict[tuple, list[int]] = {}
        self._earliest: dict[tuple, int] = {}

    def at(self, v: int):
        if v not in self._corridor:
            self._corridor[v] = corridor(self.g, v)
        return self._corridor[v]

    def avoiding(self, agent: int, inner: tuple) -> list[int]:
        key = (agent, inner[0], inner[-1])
        if key not in self._avoid:
            self._avoid[key] = self.g.dist_to(self.starts[agent], avoid=frozenset(inner))
        return self._avoid[key]

    def split(self, conflict: tuple, paths, cons=None, goals=None) -> list[tuple[int, dict]] | None:
        """Corridor branches for a vertex or swap conflict inside a corridor, else ``None``.

        The times come from BFS distances first; when those ranges miss a current path and the
        agents' constraints ``cons`` (with ``goals``) are given, from the earliest arrivals under
        those constraints (larger lower bounds, so wider ranges; CBSH2-RTC uses the same).
        """
        if isinstance(conflict, VertexConflict):
            a, b, cells = conflict.a, conflict.b, (conflict.cell,)
        elif isinstance(conflict, SwapConflict):
            a, b, cells = conflict.a, conflict.b, (conflict.u, conflict.v)
        else:
            return None
        found = next((self.at(c) for c in cells if self.at(c) is not None), None)
        if found is None:
            return None
        inner, e1, e2 = found
        if e1 == e2:
            return None
        k = len(inner) + 1
        place = {c: i + 1 for i, c in enumerate(inner)} | {e1: 0, e2: k}  # moves from e1
        dist_to = self.g.dist_to
        for a1, a2, end1, end2 in ((a, b, e1, e2), (a, b, e2, e1)):
            s1, s2 = self.starts[a1], self.starts[a2]
            if s1 == end2 or s2 == end1:
                continue
            # Places along the corridor from end1 (a1 heads to end2 = k, a2 to end1 = 0).
            p1, p2 = place.get(s1), place.get(s2)
            if end1 == e2:
                p1, p2 = (None if p1 is None else k - p1), (None if p2 is None else k - p2)
            if p1 is not None and p2 is not None and p1 > p2:
                continue  # both start inside, already in the order they want: no crossing forced
            v1, v2 = _first_visit(paths[a1], end2), _first_visit(paths[a2], end1)
            if v1 is None or v2 is None:
                continue  # a current path that never reaches its far end obeys its range anyway
            # Earliest times at the far ends (BFS from the starts: one table per agent, shared
            # by every corridor), then the times round; each only if the ranges can still hold
            # the current paths (a path first at its far end at v is in its range iff v <= r).
            t1, t2 = dist_to(s1)[end2], dist_to(s2)[end1]
            if t2 + k >= v1 and t1 + k >= v2:
                u1 = self.around(a1, inner, end1, end2, p1)
                if u1 - 1 >= v1:
                    u2 = self.around(a2, inner, end2, end1, None if p2 is None else k - p2)
                    if u2 - 1 >= v2:
                        return _corridor_split(a1, a2, end1, end2, min(t2 + k, u1 - 1), min(t1 + k, u2 - 1))
            if cons is None:
                continue
            # The same with the earliest arrivals under the agents' constraints, searched only
            # as far as the ranges can use (v + 2k): still lower bounds.
            c1, c2 = (cons[a1], goals[a1]), (cons[a2], goals[a2])
            t2 = self.earliest(s2, end1, cons[a2], c2, None, v1 + 2 * k)
            if t2 + k < v1:
                continue
            t1 = self.earliest(s1, end2, cons[a1], c1, None, v2 + 2 * k)
            if t1 + k < v2:
                continue
            u1 = self.earliest(s1, end2, cons[a1], c1, (inner[-1] if end2 == e2 else inner[0], end2), v1 + 2 * k)
            if u1 - 1 < v1:
                continue
            u2 = self.earliest(s2, end1, cons[a2], c2, (inner[0] if end1 == e1 else inner[-1], end1), v2 + 2 * k)
            if u2 - 1 >= v2:
                return _corridor_split(a1, a2, end1, end2, min(t2 + k, u1 - 1), min(t1 + k, u2 - 1))
        return None

    def edge_split(self, a1: int, a2: int, u: int, v: int, paths, cons, goals) -> list[tuple[int, dict]] | None:
        """A *pseudo-corridor* (CBSH2-RTC's PC): ``a1`` crosses the edge ``u -> v`` while ``a2``
        crosses it ``v -> u``. The corridor split with ``k = 1``: either ``a1`` is off ``v`` during
        ``[0, min(t2(u) + 1, t1'(v) - 1)]`` or ``a2`` off ``u`` during ``[0, min(t1(v) + 1,
        t2'(u) - 1)]`` (``t'``: earliest arrival without the edge). Complete for any edge: if
        both were broken, both first arrivals ``T1``, ``T2`` came over the edge; ``T1 = T2`` is a
        swap, and ``T1 < T2`` puts ``a2`` on ``v`` at ``T2 - 1 >= T1``, a collision unless
        ``T2 >= T1 + 2 >= t1(v) + 2`` - beyond its range (and the same the other way round)."""
        s1, s2 = self.starts[a1], self.starts[a2]
        v1, v2 = _first_visit(paths[a1], v), _first_visit(paths[a2], u)
        if v1 is None or v2 is None or s1 == v or s2 == u:
            return None
        c1, c2 = (cons[a1], goals[a1]), (cons[a2], goals[a2])
        t2 = self.earliest(s2, u, cons[a2], c2, None, v1 + 2)
        if t2 + 1 < v1:
            return None
        t1 = self.earliest(s1, v, cons[a1], c1, None, v2 + 2)
        if t1 + 1 < v2:
            return None
        u1 = self.earliest(s1, v, cons[a1], c1, (u, v), v1 + 2)
        if u1 - 1 < v1:
            return None
        u2 = self.earliest(s2, u, cons[a2], c2, (u, v), v2 + 2)
        if u2 - 1 < v2:
            return None
        return [(a1, {a1: (NotDuring(v, 0, min(t2 + 1, u1 - 1)),)}), (a2, {a2: (NotDuring(u, 0, min(t1 + 1, u2 - 1)),)})]

    def earliest(self, start: int, target: int, cons: tuple, table: tuple, cut, limit: int) -> int:
        """:func:`~ozonav.solvers.lowlevel.earliest_arrival`, memoised (the same agent meets the
        same corridor under the same constraints in many nodes)."""
        key = (start, target, cut, limit, cons)
        found = self._earliest.get(key)
        if found is None:
            found = self._earliest[key] = earliest_arrival(self.g, start, target, Table(*table), cut=cut,
                                                           limit=limit)
        return found

    def around(self, agent: int, inner: tuple, near: int, far: int, place: int | None) -> int:
        """A lower bound on the agent's first arrival at ``far`` by a move that does not come
        out of the corridor: from a start outside, the BFS distance with the inner cells as
        walls; from a start ``place`` moves inside (counted from ``near``), it must first leave
        by ``near`` (it cannot pass ``far`` before arriving there), then go round."""
        if place is None or place == 0:
            return self.avoiding(agent, inner)[far]
        key = (near, far, inner[0], inner[-1])
        if key not in self._avoid:
            self._avoid[key] = self.g.dist_to(far, avoid=frozenset(inner))
        return place + self._avoid[key][near]


class CorridorConflict(NamedTuple):
    """A conflict of ``a`` and ``b`` at ``t`` that corridor reasoning splits into ``children``."""

    a: int
    b: int
    t: int
    children: list
    kind = "corridor"

    @property
    def time(self) -> int:
        return self.t


def _corridor_split(a1: int, a2: int, end1: int, end2: int, r1: int, r2: int) -> list[tuple[int, dict]]:
    return [(a1, {a1: (NotDuring(end2, 0, r1),)}), (a2, {a2: (NotDuring(end1, 0, r2),)})]


def _first_visit(path: tuple, cell: int) -> int | None:
    try:
        return path.index(cell)
    except ValueError:
        return None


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


__all__ = ["corridor", "Corridors", "CorridorConflict", "target_of", "target_split", "RectangleConflict", "rectangle"]
