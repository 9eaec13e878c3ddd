"""Admissible high-level heuristics for CBS: vertex covers of agent-pair graphs.

A CBS node's *g* is the sum of its paths' costs. If two agents conflict "for sure" (every pair of
their optimal paths collides), at least one of them must become more expensive in every solution
below the node. Put such pairs as edges of a graph; any solution pays at least the size of a
*minimum vertex cover* of that graph, so that size is an admissible *h* (Felner et al. 2018):

* **CG** - edges are pairs with a cardinal conflict (Felner et al., ICAPS 2018);
* **DG** - edges are pairs whose MDDs have no conflict-free pair of paths (dependent agents;
  Li et al., IJCAI 2019);
* **WDG** - edges are weighted by how much the two agents' optimal joint cost exceeds the sum of
  their costs (solved by a small CBS on the two agents), and *h* is a minimum *weighted* vertex
  cover: integers ``x_i`` with ``x_i + x_j >= w_ij`` minimising their sum (Li et al., IJCAI 2019).

:class:`PairGraph` builds these graphs for the nodes of one improved-CBS search
(:mod:`ozonav.solvers.cbs_fast`); :func:`min_vertex_cover` turns a graph into *h*.

>>> min_vertex_cover({(0, 1): 1, (1, 2): 1, (2, 0): 1})
2
>>> min_vertex_cover({(0, 1): 2, (1, 2): 1})
2
>>> min_vertex_cover({(0, 1): 3, (1, 2): 2, (0, 3): 1})
3
"""

from __future__ import annotations

from collections.abc import Callable

from .lowlevel import INF
from .mdd import dependent

#: Components larger than this are bounded by a matching instead of solved exactly.
EXACT_LIMIT = 16
#: Branch-and-bound calls per component before falling back to the matching bound.
SEARCH_BUDGET = 20000


def min_vertex_cover(weights: dict[tuple[int, int], int]) -> int:
    """The minimum (weighted) vertex cover value of a graph given as ``{(i, j): w_ij}``.

    Exact per connected component (branch and bound), a maximum-weight greedy matching bound for
    components larger than :data:`EXACT_LIMIT` or that take more than :data:`SEARCH_BUDGET`
    steps - both never exceed the true value.
    """
    adjacency: dict[int, dict[int, int]] = {}
    for (i, j), w in weights.items():
        if w <= 0 or i == j:
            continue
        adjacency.setdefault(i, {})[j] = max(w, adjacency.get(i, {}).get(j, 0))
        adjacency.setdefault(j, {})[i] = max(w, adjacency.get(j, {}).get(i, 0))
    total, seen = 0, set()
    for root in sorted(adjacency):
        if root in seen:
            continue
        component, stack = [], [root]
        seen.add(root)
        while stack:
            v = stack.pop()
            component.append(v)
            for u in adjacency[v]:
                if u not in seen:
                    seen.add(u)
                    stack.append(u)
        if len(component) > EXACT_LIMIT:
            total += _matching_bound(component, adjacency)
        else:
            # High degree first: their values decide most edges, so the bound prunes early.
            exact = _exact_cover(sorted(component, key=lambda v: (-len(adjacency[v]), v)), adjacency)
            total += _matching_bound(component, adjacency) if exact is None else exact
    return total


def _matching_bound(component: list[int], adjacency: dict[int, dict[int, int]]) -> int:
    # Disjoint edges each need their own weight paid: any matching's weight is a lower bound.
    edges = sorted(((w, i, j) for i in component for j, w in adjacency[i].items() if i < j), reverse=True)
    used, bound = set(), 0
    for w, i, j in edges:
        if i not in used and j not in used:
            used.update((i, j))
            bound += w
    return bound


def _exact_cover(nodes: list[int], adjacency: dict[int, dict[int, int]]) -> int | None:
    """Branch and bound over the value of each vertex in turn (``None`` past the budget)."""
    best = [sum(max(adjacency[v].values()) for v in nodes)]  # x_v = max weight covers everything
    value: dict[int, int] = {}
    calls = [0]

    def lower(k: int) -> int:
        # Edges between unassigned vertices still need at least a matching's worth.
        rest = nodes[k:]
        restset = set(rest)
        need = 0
        used = set()
        for v in rest:
            if v in used:
                continue
            for u, w in adjacency[v].items():
                if u in restset and u not in used and u != v:
                    used.update((u, v))
                    need += w
                    break
        return need

    def search(k: int, cost: int) -> None:
        calls[0] += 1
        if calls[0] > SEARCH_BUDGET:
            raise _OverBudget
        if cost + lower(k) >= best[0]:
            return
        if k == len(nodes):
            best[0] = cost
            return
        v = nodes[k]
        # x_v must cover edges to already assigned neighbours; try every useful value.
        floor = max((w - value[u] for u, w in adjacency[v].items() if u in value), default=0)
        floor = max(floor, 0)
        top = max((w for u, w in adjacency[v].items() if u not in value), default=0)
        for x in range(floor, max(floor, top) + 1):
            value[v] = x
            search(k + 1, cost + x)
            del value[v]

    try:
        search(0, 0)
    except _OverBudget:
        return None
    return best[0]


class _OverBudget(Exception):
    pass


#: Largest edge weight of the WDG (a smaller weight is still a lower bound; the cover stays cheap).
WDG_MAX_WEIGHT = 8
HEURISTICS = ("cg", "dg", "wdg", None)


class PairGraph:
    """The CG, DG or WDG of CBS nodes and its vertex cover, with the caches of one search.

    ``search`` gives ``pair_best(node, pair)`` (the class of a pair's most urgent conflict,
    ``0`` = cardinal), ``mdd(node, agent)``, ``g`` (the compact grid), ``goals`` and ``robust``;
    ``pair_optimum(node, a, b)`` is a lower bound on the two agents' joint optimum under the
    node's constraints (a small CBS of their own).
    """

    def __init__(self, kind: str, search, pair_optimum: Callable[[object, int, int], int]):
        self.kind, self.search, self.pair_optimum = kind, search, pair_optimum
        self.dependency: dict = {}
        self.weights: dict = {}

    def h(self, node) -> int:
        """An admissible *h* of the node (``INF``: two agents cannot both obey its constraints)."""
        search = self.search
        weights = {}
        for pair in node.conflicts:
            cardinal = search.pair_best(node, pair)[0] == 0
            if self.kind == "cg" or search.robust:
                # DG/WDG need the classic conflict rules in their joint MDD search.
                if cardinal:
                    weights[pair] = 1
                continue
            a, b = pair
            if not cardinal and not self.is_dependent(node, a, b):
                continue
            weights[pair] = self.weight(node, a, b) if self.kind == "wdg" else 1
            if weights[pair] >= INF:
                return INF
        return min_vertex_cover(weights)

    def is_dependent(self, node, a: int, b: int) -> bool:
        search = self.search
        ma, mb = search.mdd(node, a), search.mdd(node, b)
        if ma is None or mb is None:
            return False
        key = (id(ma), id(mb))
        hit = self.dependency.get(key)
        if hit is None:
            hit = (ma, mb, dependent(search.g, ma, search.goals[a], mb, search.goals[b]))
            self.dependency[key] = hit  # keeps ma, mb alive so their ids stay unique
        return hit[2]

    def weight(self, node, a: int, b: int) -> int:
        """How much the two agents' joint optimum exceeds their costs (a lower bound of it)."""
        key = (a, b, node.cons[a], node.cons[b])
        w = self.weights.get(key)
        if w is None:
            best = self.pair_optimum(node, a, b)
            # They are dependent, so at least one pays a step.
            w = INF if best >= INF else min(max(best - node.costs[a] - node.costs[b], 1), WDG_MAX_WEIGHT)
            self.weights[key] = w
        return w


__all__ = ["min_vertex_cover", "EXACT_LIMIT", "PairGraph", "HEURISTICS", "WDG_MAX_WEIGHT"]
