"""Multi-valued decision diagrams (MDDs): every cell an agent can be on at each time on a path of a given cost.

The MDD of an agent for cost ``c`` under its constraints has one level per time ``0 .. c``; level
``t`` is the set of cells the agent occupies at ``t`` on *some* path that obeys the constraints and
arrives at its goal for good at exactly ``c`` (Sharon et al., ICTS, AIJ 2013). A level with one cell
is a *singleton*: every such path is there at that time, so a conflict there cannot be avoided
without raising the agent's cost. ICBS classifies conflicts this way (a *cardinal* conflict when
that holds for both agents; Boyarski et al., IJCAI 2015), the CG heuristic counts cardinal conflicts
(Felner et al., ICAPS 2018), and the DG and WDG heuristics test pairs of MDDs for *dependency*
(:func:`dependent`; Li et al., IJCAI 2019).

The levels are exact for the constraints of :mod:`ozonav.solvers.lowlevel` when ``c`` is the
agent's least cost under them (the agent is off its goal at ``c - 1``, so "arrive after" and
"arrive by" hold on every path). Moves between levels are not stored; a search through the levels
may take a move an edge constraint forbids, which only makes agents look less constrained.

>>> from ozonav.grid import Grid
>>> from ozonav.solvers.lowlevel import Compact
>>> g = Compact(Grid(2, 2))
>>> [sorted(level) for level in build_mdd(g, 0, 3, 2)]
[[0], [1, 2], [3]]
"""

from __future__ import annotations

from .lowlevel import INF, Compact, Table


def build_mdd(g: Compact, start: int, goal: int, cost: int, *, constraints: tuple = (),
              table: Table | None = None) -> tuple[frozenset[int], ...] | None:
    """The MDD levels of one agent for paths of exactly ``cost`` (``None`` if there is none)."""
    ct = table if table is not None else Table(constraints, goal)
    h = g.dist_to(goal)
    vertex, edge, after, moves = ct.vertex, ct.edge, ct.after, g.moves
    if h[start] > cost or (start, 0) in vertex:
        return None
    # Forward: cells reachable at t that can still reach the goal by `cost`. Constraints by
    # time, so that an unconstrained step (most of them) is one comprehension.
    banned: dict[int, set[int]] = {}
    for v, t in vertex:
        banned.setdefault(t, set()).add(v)
    cut: dict[int, set[tuple[int, int]]] = {}
    for u, v, t in edge:
        cut.setdefault(t, set()).add((u, v))
    layers = [{start}]
    for t in range(cost):
        nt, left = t + 1, cost - t - 1
        here = layers[t]
        nxt_layer = {v for u in here for v in moves[u] if h[v] <= left}
        if nt in banned:
            nxt_layer -= banned[nt]
        if after:
            nxt_layer = {v for v in nxt_layer if nt < after.get(v, INF)}
        if t in cut:
            # A cell stays if some allowed move reaches it.
            moves_t = cut[t]
            nxt_layer = {v for v in nxt_layer
                         if any(u in here and (u == v or (u, v) not in moves_t) for u in moves[v])}
        if not nxt_layer:
            return None
        layers.append(nxt_layer)
    if goal not in layers[cost]:
        return None
    # Backward: keep only cells from which the goal at `cost` is reachable through kept cells.
    kept = [frozenset()] * (cost + 1)
    kept[cost] = frozenset((goal,))
    for t in range(cost - 1, -1, -1):
        below = kept[t + 1]
        if t in cut:
            moves_t = cut[t]
            kept_t = {u for u in layers[t]
                      if any(v in below and (u == v or (u, v) not in moves_t) for v in moves[u])}
        else:
            kept_t = {u for u in layers[t] if not below.isdisjoint(moves[u])}
        if t == cost - 1:
            kept_t.discard(goal)  # arrive at `cost`, not before
        if not kept_t:
            return None
        kept[t] = frozenset(kept_t)
    return tuple(kept)


def level(mdd: tuple[frozenset[int], ...], t: int, goal: int) -> frozenset[int]:
    """The MDD level at ``t``; after the cost the agent stays on its goal.

    >>> level((frozenset({0}), frozenset({1})), 5, 1)
    frozenset({1})
    """
    return mdd[t] if t < len(mdd) else frozenset((goal,))


def dependent(g: Compact, mdd_a, goal_a: int, mdd_b, goal_b: int, *, limit: int = 20000) -> bool:
    """Whether two agents cannot both keep their costs: no conflict-free pair of MDD paths.

    Searches the product of the two MDDs (the DG of Li et al., IJCAI 2019), depth first.
    Beyond ``limit`` states it answers ``False``, which only weakens the heuristic.

    >>> from ozonav.grid import Grid
    >>> from ozonav.solvers.lowlevel import Compact
    >>> g = Compact(Grid(3, 1))
    >>> dependent(g, build_mdd(g, 0, 2, 2), 2, build_mdd(g, 2, 0, 2), 0)
    True
    """
    depth = max(len(mdd_a), len(mdd_b)) - 1
    # Depth first: most pairs are independent, and a depth-first search finds their witness
    # (one conflict-free pair of paths) in about ``depth`` steps instead of every reachable pair.
    first = (0, next(iter(mdd_a[0])), next(iter(mdd_b[0])))
    stack, seen = [first], {first}
    moves = g.moves
    while stack:
        t, u, w = stack.pop()
        if t == depth:
            return False
        nt = t + 1
        next_a, next_b = level(mdd_a, nt, goal_a), level(mdd_b, nt, goal_b)
        for u2 in moves[u]:
            if u2 not in next_a:
                continue
            for w2 in moves[w]:
                if w2 in next_b and u2 != w2 and not (u2 == w and w2 == u):
                    state = (nt, u2, w2)
                    if state not in seen:
                        seen.add(state)
                        stack.append(state)
        if len(seen) > limit:
            return False
    return True


def width_one(mdd, t: int, goal: int, cell: int) -> bool:
    """Whether every path of the MDD is on ``cell`` at ``t``."""
    lv = level(mdd, t, goal)
    return len(lv) == 1 and cell in lv


__all__ = ["build_mdd", "level", "dependent", "width_one"]
