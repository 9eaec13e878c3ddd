"""The constraint tree of the improved CBS: its nodes, the conflict to split and the children's constraints.

:class:`Node` is one node of the tree (paths shared with its parent, conflicts per agent pair, the
MDDs and conflict classes it inherits). :class:`Branching` is the part of the search
(:class:`ozonav.solvers.cbs_fast._Search` is built on it) that decides *which* conflict a node
splits and *how*: each conflict's class from the agents' MDDs (cardinal, semi-cardinal,
non-cardinal; Boyarski et al. 2015) and kind (target, corridor, rectangle or standard, in
CBSH2-RTC's order within a class), the constraints of the two children, and a child built from
them. It reads the search's ``goals``, ``num_agents``, ``robust``, ``g``, ``stats``, its symmetry
switches (``targets``, ``corridors``, ``rectangles``), ``prioritize``, its memoised
``mdd(node, agent)``, and for a child ``replan`` and ``update_conflicts``.
"""

from __future__ import annotations

from .conflicts import SwapConflict, VertexConflict
from .corridors import CorridorConflict
from .lowlevel import NotAt, NotDuring, NotMove
from .mdd import width_one
from ..plan import cost
from .symmetry import RectangleConflict, rectangle, target_of, target_split

CARDINAL, SEMI, NON = 0, 1, 2
TARGET, CORRIDOR, RECTANGLE, STANDARD = 0, 1, 2, 3  # the order of conflict kinds within one class


class Node:
    """A constraint-tree node. Lists are copied per child, their items (paths, tuples) shared."""

    __slots__ = ("paths", "costs", "cons", "conflicts", "g", "h", "h_done", "mdds", "depth", "fuel", "ranks",
                 "changed")

    def __init__(self, paths, costs, cons, conflicts, mdds, depth):
        self.paths, self.costs, self.cons = paths, costs, cons
        self.conflicts, self.mdds, self.depth = conflicts, mdds, depth
        self.g = sum(costs)
        self.h, self.h_done = 0, False
        self.fuel = 0
        self.ranks: dict = {}  # pair -> (class, kind order, time, conflict) of its most urgent conflict
        self.changed: list[int] = []  # the agents replanned against the parent

    @property
    def num_conflicts(self) -> int:
        return sum(len(v) for v in self.conflicts.values())


class Branching:
    """Conflict choice and branching of the improved CBS (see the module doc for what it reads)."""

    def classify(self, node: Node, c) -> tuple[int, int, object]:
        """The class of a conflict, its kind's order and the conflict to split (a rectangle may
        replace it). Among conflicts of one class, target conflicts go first, then corridors, then rectangles,
        then the others (as CBSH2-RTC orders them)."""
        if isinstance(c, VertexConflict):
            target = target_of(c, self.goals, node.costs) if self.targets else None
            if target is not None:
                # Left child (sitter arrives after t) always costs the sitter more; the right one
                # (passer off the goal from t on) costs the passer more when it must be there.
                mp = self.mdd(node, target[1])
                on = mp is not None and width_one(mp, c.t, self.goals[target[1]], c.cell)
                return (CARDINAL if on else SEMI), TARGET, c
            ca = self._singleton(node, c.a, c.t, c.cell)
            cb = self._singleton(node, c.b, c.t, c.cell)
            rank = CARDINAL if ca and cb else SEMI if ca or cb else NON
            found = self.corridor_of(node, c, rank)
            if found is not None:
                return rank, CORRIDOR, found
            if rank != CARDINAL and self.rectangles:
                found = self.rectangle_of(node, c)
                if found is not None:
                    rect, cut_a, cut_b = found
                    return (CARDINAL if cut_a and cut_b else SEMI if cut_a or cut_b else NON), RECTANGLE, rect
            return rank, STANDARD, c
        if isinstance(c, SwapConflict):
            ca = self._singleton(node, c.a, c.t, c.u) and self._singleton(node, c.a, c.t + 1, c.v)
            cb = self._singleton(node, c.b, c.t, c.v) and self._singleton(node, c.b, c.t + 1, c.u)
            rank = CARDINAL if ca and cb else SEMI if ca or cb else NON
            found = self.corridor_of(node, c, rank)
            return rank, (STANDARD if found is None else CORRIDOR), (c if found is None else found)
        else:
            ca, cb = self._singleton(node, c.a, c.ta, c.cell), self._singleton(node, c.b, c.tb, c.cell)
        return (CARDINAL if ca and cb else SEMI if ca or cb else NON), STANDARD, c

    def corridor_of(self, node: Node, c, rank: int) -> CorridorConflict | None:
        """A corridor conflict behind ``c``: a real corridor (BFS bounds here, as every conflict
        is classified; the chosen conflict gets the constrained ones in branches()), or for a
        cardinal head-on conflict a pseudo-corridor over the edge the two cross (CBSH2-RTC's GC
        checks the same two)."""
        if self.corridors is None:
            return None
        split = self.corridors.split(c, node.paths)
        if split is None and rank == CARDINAL:
            pa, pb = node.paths[c.a], node.paths[c.b]
            if isinstance(c, SwapConflict):
                split = self.corridors.edge_split(c.a, c.b, c.u, c.v, node.paths, node.cons, self.goals)
            elif 0 < c.t < min(len(pa), len(pb)) - 1 and pa[c.t - 1] == pb[c.t + 1] and pb[c.t - 1] == pa[c.t + 1]:
                split = self.corridors.edge_split(c.a, c.b, c.cell, pa[c.t + 1], node.paths, node.cons, self.goals)
        return None if split is None else CorridorConflict(c.a, c.b, c.t, split)

    def rectangle_of(self, node: Node, c: VertexConflict):
        ma, mb = self.mdd(node, c.a), self.mdd(node, c.b)
        if ma is None or mb is None:
            return None
        return rectangle(self.g, c, node.paths[c.a], node.paths[c.b], ma, mb, self.goals[c.a], self.goals[c.b])

    def _singleton(self, node: Node, agent: int, t: int, cell: int) -> bool:
        m = self.mdd(node, agent)
        return m is not None and width_one(m, t, self.goals[agent], cell)

    def choose(self, node: Node):
        """The conflict to split, its class and its kind: cardinal first, then semi, then the earliest."""
        if not self.prioritize:
            c = min((cs[0] for cs in node.conflicts.values()), key=_time)
            return c, NON, (TARGET if self.targets and target_of(c, self.goals, node.costs) else STANDARD)
        rank, order, _, best = min((self.pair_best(node, pair) for pair in node.conflicts), key=_rank_key)
        return best, rank, order

    def pair_best(self, node: Node, pair: tuple[int, int]) -> tuple:
        """``(class, kind order, time, conflict)`` of the pair's most urgent conflict, kept in the node.

        A child inherits the entries of the pairs whose paths and constraints it did not touch.
        """
        best = node.ranks.get(pair)
        if best is None:
            for c in node.conflicts[pair]:
                rank, order, split = self.classify(node, c)
                if best is None or (rank, order, c.time) < best[:3]:
                    best = (rank, order, c.time, split)
                if rank == CARDINAL:
                    break  # later conflicts of this pair cannot beat its first cardinal one
            node.ranks[pair] = best
        return best

    def branches(self, node: Node, c) -> list[tuple[int, dict]]:
        """The children of a conflict: (agent to replan, {agent: added constraints})."""
        if isinstance(c, CorridorConflict):
            self.stats["corridor_splits"] += 1
            return c.children
        if isinstance(c, RectangleConflict):
            self.stats["rectangle_splits"] += 1
            return [(c.a, {c.a: c.barrier_a}), (c.b, {c.b: c.barrier_b})]
        if self.targets:
            target = target_of(c, self.goals, node.costs)
            if target is not None:
                self.stats["target_splits"] += 1
                return target_split(*target, c, self.num_agents)
        if self.corridors is not None:
            split = self.corridors.split(c, node.paths, node.cons, self.goals)
            if split is not None:
                self.stats["corridor_splits"] += 1
                return split
        if isinstance(c, VertexConflict):
            return [(c.a, {c.a: (NotAt(c.cell, c.t),)}), (c.b, {c.b: (NotAt(c.cell, c.t),)})]
        if isinstance(c, SwapConflict):
            return [(c.a, {c.a: (NotMove(c.u, c.v, c.t),)}), (c.b, {c.b: (NotMove(c.v, c.u, c.t),)})]
        # Robust (a at cell at ta, b at tb, ta < tb <= ta + k): as plain CBS splits it, a off the
        # cell during [ta, tb + k], b during [tb, ta + k] - any two such times are at most k apart.
        k = self.robust
        return [(c.a, {c.a: (NotDuring(c.cell, c.ta, c.tb + k),)}), (c.b, {c.b: (NotDuring(c.cell, c.tb, c.ta + k),)})]

    def child(self, node: Node, agent: int, added: dict) -> Node | None:
        """The child that adds ``added`` and replans ``agent`` - and any other agent whose path
        breaks a :class:`NotFrom` it was given (target reasoning gives one to every agent)."""
        paths, costs = list(node.paths), list(node.costs)
        mdds = dict(node.mdds)
        # A NotFrom that neither the agent's path nor its known MDD meets is dropped: it would
        # change every cache key of that agent (paths, MDDs, WDG weights) for nothing yet (the
        # child is still complete with fewer constraints).
        added = {i: extra for i, extra in added.items()
                 if i == agent or any(c.kind != "not_from" for c in extra) or _breaks(paths[i], extra)
                 or (i in mdds and mdds[i] is not None and _narrows(mdds[i], extra))}
        cons = list(node.cons)
        for i, extra in added.items():
            cons[i] = cons[i] + extra
        replan = [agent] + [i for i, extra in added.items() if i != agent and _breaks(paths[i], extra)]
        conflicts = node.conflicts
        for i in replan:
            path = self.replan(i, cons[i], paths)
            if path is None:
                return None
            paths[i], costs[i] = path, cost(path)
            conflicts = self.update_conflicts(conflicts, paths, i)
        touched = set(replan)
        for i, extra in added.items():
            m = mdds.get(i)
            if i in touched or (m is not None and _narrows(m, extra)):
                mdds.pop(i, None)
                touched.add(i)
        kid = Node(paths, costs, cons, conflicts, mdds, node.depth + 1)
        kid.changed = replan
        kid.ranks = {pair: r for pair, r in node.ranks.items() if pair[0] not in touched and pair[1] not in touched}
        kid.h = max(0, node.h - (kid.g - node.g))  # path-max: the parent's bound still holds
        return kid


def settled(kid: Node) -> bool:
    """Whether every agent the child replanned is free of conflicts in it."""
    changed = kid.changed
    return not any(a in changed or b in changed for a, b in kid.conflicts)


def _breaks(path: tuple, extra: tuple) -> bool:
    """Whether ``path`` stands on the cell of a :class:`NotFrom` in ``extra`` at its time or later."""
    last = len(path) - 1
    return any(c.kind == "not_from" and (path[last] == c.cell or c.cell in path[c.t:]) for c in extra)


def _narrows(mdd, extra: tuple) -> bool:
    """Whether a :class:`NotFrom` in ``extra`` removes a cell of the MDD (so it must be rebuilt)."""
    return any(c.kind == "not_from" and any(c.cell in lv for lv in mdd[c.t:]) for c in extra)


def _time(c) -> int:
    return c.time


def _rank_key(best: tuple) -> tuple[int, int, int]:
    return best[:3]


__all__ = ["Node", "Branching", "CARDINAL", "SEMI", "NON", "TARGET", "CORRIDOR", "RECTANGLE", "STANDARD",
           "settled"]
