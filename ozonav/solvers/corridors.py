"""Corridor reasoning for the improved CBS (Li et al., ICAPS 2020; CBSH2-RTC's C and PC).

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
from .lowlevel import Compact, NotDuring, Table, earliest_arrival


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


__all__ = ["corridor", "Corridors", "CorridorConflict"]
