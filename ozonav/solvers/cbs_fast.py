"""Improved Conflict-Based Search: the same optimum as plain CBS, found with far fewer nodes.

:func:`cbs_fast` is the CBS of :mod:`ozonav.solvers.cbs` with the improvements of the last decade,
each behind a keyword flag so a notebook can switch one off and watch the node count grow:

``prioritize_conflicts``
    Classify conflicts with MDDs as cardinal / semi-cardinal / non-cardinal and split a cardinal
    one first (ICBS, Boyarski et al. 2015): both children cost more, so the lower bound rises.
``bypass``
    When a child keeps the cost and has fewer conflicts, adopt its path instead of branching
    (Boyarski et al. 2015).
``heuristic``
    An admissible *h* for the high level: ``"cg"`` (cardinal conflict graph, Felner et al. 2018),
    ``"dg"`` (dependency graph), ``"wdg"`` (weighted dependency graph, Li et al. 2019) or ``None``.
``symmetry``
    Target reasoning (Li et al. 2020): when an agent crosses the goal of an agent that already
    sits there, split on the second agent's path *length* instead of one time step. Corridor
    reasoning (Li et al. 2020, :mod:`ozonav.solvers.symmetry`): two agents crossing a corridor in
    opposite directions split once on who goes first. Rectangle reasoning (Li et al. 2019): two
    agents whose start-goal rectangles cross split on barriers, not on single cells.

Besides, the low level is fast (see :mod:`ozonav.solvers.lowlevel`): int cells, distance tables
once per goal, constraint tables, paths shared between a node and its children, conflicts found
incrementally (only the replanned agent's pairs), and a conflict-avoidance table that makes
equally short paths avoid the others. Low-level paths are memoised per constraint set.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
>>> r = cbs_fast(inst)
>>> r.status.value, r.sum_of_costs, r.solver
('solved', 6, 'cbs')
"""

from __future__ import annotations

import heapq
import time

from .. import arguments
from ..grid import Instance
from ..plan import fuel
from .joint import joint_state_bound, prove_unsolvable, structural_reason
from .heuristics import min_vertex_cover
from .lowlevel import INF, Compact, low_level, occupancy, path_cost
from .mdd import build_mdd, dependent, width_one
from .result import Result, Status
from .symmetry import Corridors, rectangle_split

#: Expanded nodes (or seconds) after which a struggling search tries to prove the instance
#: unsolvable; the improved CBS expands few but costly nodes, so time counts too.
PROOF_AFTER_NODES = 50
PROOF_AFTER_S = 1.0
#: The largest joint state space that proof explores.
PROOF_MAX_STATES = 1_000_000
#: Node budget of the two-agent CBS that weighs one edge of the WDG.
WDG_NODE_LIMIT = 64
#: Largest edge weight of the WDG.
WDG_MAX_WEIGHT = 8

HEURISTICS = ("cg", "dg", "wdg", None)
SYMMETRIES = ("target", "corridor", "rectangle")

# Conflict tuples: ("v", a, b, cell, t) both at cell at t; ("e", a, b, u, v, t) a moves u->v while
# b moves v->u; ("f", a, b, cell, ta, tb) k-robust: a at cell at ta, b at tb, 0 < |ta - tb| <= k.
CARDINAL, SEMI, NON = 0, 1, 2


def pair_conflicts(a: int, p: tuple, b: int, q: tuple, robust: int = 0) -> list[tuple]:
    """Every conflict between the paths ``p`` of agent ``a`` and ``q`` of agent ``b``.

    >>> pair_conflicts(0, (0, 1, 2), 1, (2, 1, 0))
    [('v', 0, 1, 1, 1)]
    >>> pair_conflicts(0, (0, 1), 1, (1, 0))
    [('e', 0, 1, 0, 1, 0)]
    """
    if robust == 0 and p[-1] != q[-1] and set(p).isdisjoint(q):
        return []
    lp, lq = len(p) - 1, len(q) - 1
    end = max(lp, lq) + 1
    out = []
    # From `end` on both agents stand still on different cells, so no conflict starts later,
    # and a gap d >= end - t sees the same final cells as d = end - t: the loops stop there.
    for t in range(end):
        u = p[t] if t < lp else p[lp]
        w = q[t] if t < lq else q[lq]
        if u == w:
            out.append(("v", a, b, u, t))
            continue
        if robust == 0:
            if t + 1 < end:
                u2 = p[t + 1] if t + 1 < lp else p[lp]
                if u2 == w and u != u2 and (q[t + 1] if t + 1 < lq else q[lq]) == u:
                    out.append(("e", a, b, u, u2, t))
            continue
        for d in range(1, min(robust, end - t) + 1):
            if (q[t + d] if t + d < lq else q[lq]) == u:
                out.append(("f", a, b, u, t, t + d))
            if (p[t + d] if t + d < lp else p[lp]) == w:
                out.append(("f", b, a, w, t, t + d))
    return out


class _Node:
    """A constraint-tree node. Lists are copied per child, their items (paths, tuples) shared."""

    __slots__ = ("paths", "costs", "cons", "conflicts", "g", "h", "h_done", "mdds", "depth", "fuel", "ranks")

    def __init__(self, paths, costs, cons, conflicts, mdds, depth):
        self.paths, self.costs, self.cons = paths, costs, cons
        self.conflicts, self.mdds, self.depth = conflicts, mdds, depth
        self.g = sum(costs)
        self.h, self.h_done = 0, False
        self.fuel = 0
        self.ranks: dict = {}  # pair -> (class, time, conflict) of its most urgent conflict

    @property
    def num_conflicts(self) -> int:
        return sum(len(v) for v in self.conflicts.values())


class _Search:
    """One run of the improved CBS: the caches and counters every node shares."""

    def __init__(self, instance: Instance, *, robust, prioritize_conflicts, bypass, heuristic,
                 symmetry, prefer_fewer_moves, deadline, node_limit):
        self.g = Compact(instance.grid)
        self.starts = [self.g.index(c) for c in instance.starts]
        self.goals = [self.g.index(c) for c in instance.goals]
        self.k = len(self.starts)
        self.robust = robust
        self.prioritize = prioritize_conflicts or heuristic is not None
        self.bypass = bypass and not prefer_fewer_moves
        self.heuristic = heuristic
        # Symmetry reasoning relies on the classic (0-robust) conflict rules.
        kinds = set(SYMMETRIES if symmetry is True else () if not symmetry else symmetry)
        if kinds - set(SYMMETRIES):
            raise ValueError(f"symmetry reasoning is one of {SYMMETRIES}, not {sorted(kinds - set(SYMMETRIES))}")
        if robust:
            kinds = set()
        self.targets = "target" in kinds
        self.corridors = Corridors(self.g, self.starts) if "corridor" in kinds else None
        self.rectangles = "rectangle" in kinds
        self.deadline, self.node_limit = deadline, node_limit
        self.stats = {"nodes_generated": 0, "nodes_expanded": 0, "conflicts": 0, "bypasses": 0,
                      "low_level_calls": 0, "low_expanded": 0, "mdds": 0, "wdg_subsolves": 0, "target_splits": 0,
                      "corridor_splits": 0, "rectangle_splits": 0}
        self.dep_cache: dict = {}
        self.wdg_cache: dict = {}
        self.mdd_cache: dict = {}
        self.path_cache: dict = {}  # shared with the WDG sub-searches (keys name cells, not agents)
        self.pair_memo: dict = {}

    # -- low level ----------------------------------------------------------------------------
    def replan(self, agent: int, cons: tuple, paths) -> tuple | None:
        """A least-cost path under ``cons``, avoiding ``paths`` among equals; memoised.

        The same agent meets the same constraint set in many nodes (siblings, WDG sub-searches);
        the path found once is optimal for it wherever it comes up, so it is reused - only the
        tie-break towards fewer conflicts saw other paths then. Profiling showed the low level
        at 70 % of the time before; with the memo it is a few percent.
        """
        key = (self.starts[agent], self.goals[agent], cons)
        path = self.path_cache.get(key, False)
        if path is not False:
            return path
        self.stats["low_level_calls"] += 1
        horizon = max((len(p) for i, p in enumerate(paths) if i != agent and p is not None), default=0)
        path = low_level(self.g, self.starts[agent], self.goals[agent], constraints=cons,
                         avoid=occupancy(paths, agent, self.g.n), horizon=horizon, stats=self.stats)
        self.path_cache[key] = path
        return path

    def mdd(self, node: _Node, agent: int):
        m = node.mdds.get(agent)
        if m is None:
            key = (agent, node.cons[agent], node.costs[agent])
            m = self.mdd_cache.get(key)
            if m is None:
                self.stats["mdds"] += 1
                m = build_mdd(self.g, self.starts[agent], self.goals[agent], node.costs[agent],
                              constraints=node.cons[agent])
                self.mdd_cache[key] = m
            node.mdds[agent] = m
        return m

    # -- conflicts ----------------------------------------------------------------------------
    def all_conflicts(self, paths) -> dict:
        found = {}
        for a in range(self.k):
            for b in range(a + 1, self.k):
                cs = pair_conflicts(a, paths[a], b, paths[b], self.robust)
                if cs:
                    found[(a, b)] = cs
        return found

    def update_conflicts(self, conflicts: dict, paths, agent: int) -> dict:
        """The conflicts after ``agent`` got a new path: only its pairs are checked again."""
        found = {pair: cs for pair, cs in conflicts.items() if agent not in pair}
        memo = self.pair_memo
        for b in range(self.k):
            if b == agent:
                continue
            a, c = (agent, b) if agent < b else (b, agent)
            p, q = paths[a], paths[c]
            # Paths are shared, memoised tuples, so the same pair of paths comes up again and
            # again: remember its conflicts (the entry keeps p and q alive, so ids stay unique).
            key = (a, c, id(p), id(q))
            hit = memo.get(key)
            if hit is None:
                hit = memo[key] = (p, q, pair_conflicts(a, p, c, q, self.robust))
            if hit[2]:
                found[(a, c)] = hit[2]
        return found

    def target_of(self, node: _Node, c: tuple):
        """``(sitter, passer)`` when a vertex conflict is on a goal its agent already sits on."""
        if c[0] != "v":
            return None
        _, a, b, cell, t = c
        for sitter, passer in ((b, a), (a, b)):
            if cell == self.goals[sitter] and t >= node.costs[sitter]:
                return sitter, passer
        return None

    def classify(self, node: _Node, c: tuple) -> int:
        kind, a, b = c[0], c[1], c[2]
        if kind == "v":
            target = self.target_of(node, c) if self.targets else None
            if target is not None:
                # Left child (sitter arrives after t) always costs the sitter more; the right one
                # (passer off the goal from t on) costs the passer more when it must be there.
                sitter, passer = target
                mp = self.mdd(node, passer)
                on = mp is not None and width_one(mp, c[4], self.goals[passer], c[3])
                return CARDINAL if on else SEMI
            ca = self._singleton(node, a, c[4], c[3])
            cb = self._singleton(node, b, c[4], c[3])
        elif kind == "e":
            _, a, b, u, v, t = c
            ca = self._singleton(node, a, t, u) and self._singleton(node, a, t + 1, v)
            cb = self._singleton(node, b, t, v) and self._singleton(node, b, t + 1, u)
        else:
            _, a, b, cell, ta, tb = c
            ca, cb = self._singleton(node, a, ta, cell), self._singleton(node, b, tb, cell)
        return CARDINAL if ca and cb else SEMI if ca or cb else NON

    def _singleton(self, node: _Node, agent: int, t: int, cell: int) -> bool:
        m = self.mdd(node, agent)
        return m is not None and width_one(m, t, self.goals[agent], cell)

    def choose(self, node: _Node) -> tuple[tuple, int]:
        """The conflict to split and its class: cardinal first, then semi, then the earliest."""
        if not self.prioritize:
            first = min((cs[0] for cs in node.conflicts.values()), key=_time)
            return first, NON
        rank, _, best = min(self.pair_best(node, pair) for pair in node.conflicts)
        return best, rank

    def pair_best(self, node: _Node, pair: tuple[int, int]) -> tuple[int, int, tuple]:
        """``(class, time, conflict)`` of the pair's most urgent conflict, kept in the node.

        A child inherits the entries of the pairs whose paths and constraints it did not touch.
        """
        best = node.ranks.get(pair)
        if best is None:
            for c in node.conflicts[pair]:
                rank = self.classify(node, c)
                if best is None or (rank, _time(c)) < best[:2]:
                    best = (rank, _time(c), c)
                if rank == CARDINAL:
                    break  # later conflicts of this pair cannot beat its first cardinal one
            node.ranks[pair] = best
        return best

    def branches(self, node: _Node, c: tuple, rank: int = NON) -> list[tuple[int, dict]]:
        """The children of a conflict: (agent to replan, {agent: added constraints})."""
        kind = c[0]
        if kind == "v":
            target = self.target_of(node, c) if self.targets else None
            if target is not None:
                # Target reasoning (Li et al. 2020): either the sitter arrives after t, or it
                # arrives by t and then nobody else may stand on its goal from t on.
                sitter, passer = target
                t, cell = c[4], c[3]
                self.stats["target_splits"] += 1
                return [(sitter, {sitter: (("gt", t),)}),
                        (passer, {passer: (("from", cell, t),), sitter: (("le", t),)})]
        if self.corridors is not None and kind in ("v", "e"):
            split = self.corridors.split(c, node.paths)
            if split is not None:
                self.stats["corridor_splits"] += 1
                return split
        if self.rectangles and kind == "v" and rank != NON:
            split = rectangle_split(self.g, c[1], c[2], self.starts, self.goals, node.paths)
            if split is not None:
                self.stats["rectangle_splits"] += 1
                return split
        if kind == "v":
            _, a, b, cell, t = c
            return [(a, {a: (("v", cell, t),)}), (b, {b: (("v", cell, t),)})]
        if kind == "e":
            _, a, b, u, v, t = c
            return [(a, {a: (("e", u, v, t),)}), (b, {b: (("e", v, u, t),)})]
        _, a, b, cell, ta, tb = c
        return [(a, {a: (("v", cell, ta),)}), (b, {b: (("v", cell, tb),)})]

    def child(self, node: _Node, agent: int, added: dict) -> _Node | None:
        cons = list(node.cons)
        for i, extra in added.items():
            cons[i] = cons[i] + extra
        paths = list(node.paths)
        path = self.replan(agent, cons[agent], paths)
        if path is None:
            return None
        paths[agent] = path
        costs = list(node.costs)
        costs[agent] = path_cost(path)
        mdds = dict(node.mdds)
        for i in added:
            mdds.pop(i, None)
        kid = _Node(paths, costs, cons, self.update_conflicts(node.conflicts, paths, agent), mdds,
                    node.depth + 1)
        kid.ranks = {pair: r for pair, r in node.ranks.items()
                     if agent not in pair and not any(i in pair for i in added)}
        kid.h = max(0, node.h - (kid.g - node.g))  # path-max: the parent's bound still holds
        return kid

    # -- heuristic ----------------------------------------------------------------------------
    def compute_h(self, node: _Node) -> int:
        if self.heuristic is None:
            return 0
        weights = {}
        for a, b in node.conflicts:
            cardinal = self.pair_best(node, (a, b))[0] == CARDINAL
            if self.heuristic == "cg" or self.robust:
                # DG/WDG need the classic conflict rules in their joint MDD search.
                if cardinal:
                    weights[(a, b)] = 1
                continue
            if not cardinal and not self.is_dependent(node, a, b):
                continue
            weights[(a, b)] = self.pair_weight(node, a, b) if self.heuristic == "wdg" else 1
            if weights[(a, b)] >= INF:
                return INF  # these two agents cannot both obey the node's constraints
        return min_vertex_cover(weights)

    def is_dependent(self, node: _Node, a: int, b: int) -> bool:
        ma, mb = self.mdd(node, a), self.mdd(node, b)
        if ma is None or mb is None:
            return False
        key = (id(ma), id(mb))
        hit = self.dep_cache.get(key)
        if hit is None:
            hit = (ma, mb, dependent(self.g, ma, self.goals[a], mb, self.goals[b]))
            self.dep_cache[key] = hit  # keeps ma, mb alive so their ids stay unique
        return hit[2]

    def pair_weight(self, node: _Node, a: int, b: int) -> int:
        """How much the two agents' joint optimum exceeds their costs (a lower bound of it)."""
        key = (a, b, node.cons[a], node.cons[b])
        w = self.wdg_cache.get(key)
        if w is None:
            self.stats["wdg_subsolves"] += 1
            best = _pair_optimum(self, node, a, b)
            # They are dependent, so at least one pays a step; capped so the cover stays cheap
            # (a smaller weight is still a lower bound).
            w = INF if best >= INF else min(max(best - node.costs[a] - node.costs[b], 1), WDG_MAX_WEIGHT)
            self.wdg_cache[key] = w
        return w

    # -- high level ---------------------------------------------------------------------------
    def run(self, root: _Node, *, proof: Instance | None = None):
        """CBS high level (Sharon et al. 2015, Alg. 1) with lazy *h* and bypass.

        Returns ``(status, node or None, reason)``.
        """
        OPEN: list = []
        order = 0

        def push(node: _Node) -> None:
            nonlocal order
            order += 1
            self.stats["nodes_generated"] += 1
            # Least f; then fewest conflicts; then the deepest/newest, which dives to a goal.
            heapq.heappush(OPEN, (node.g + node.h, node.fuel, node.num_conflicts, -node.depth, -order, node))

        push(root)
        proof_tried = proof is None
        proof_at = time.perf_counter() + PROOF_AFTER_S
        while OPEN:
            # At a limit the least open f is still a valid lower bound (the WDG uses it).
            self.last_bound = OPEN[0][0]
            if self.deadline is not None and time.perf_counter() > self.deadline:
                return Status.LIMIT, None, "time limit reached"
            if self.node_limit is not None and self.stats["nodes_expanded"] >= self.node_limit:
                return Status.LIMIT, None, f"node limit of {self.node_limit} reached"
            if not proof_tried and (self.stats["nodes_expanded"] >= PROOF_AFTER_NODES
                                    or time.perf_counter() > proof_at):
                proof_tried = True
                reason = self.try_proof(proof)
                if reason:
                    return Status.UNSOLVABLE, None, reason
            f, *_, node = heapq.heappop(OPEN)
            if not node.conflicts:
                return Status.SOLVED, node, ""
            if not node.h_done:
                node.h_done = True
                node.h = max(node.h, self.compute_h(node))
                if node.g + node.h > f:
                    push(node)  # its bound rose: let cheaper nodes go first
                    self.stats["nodes_generated"] -= 1
                    continue
            self.stats["nodes_expanded"] += 1
            self.expand(node, push)
        self.last_bound = INF
        return Status.UNSOLVABLE, None, "every branch of the constraint tree is infeasible"

    def expand(self, node: _Node, push) -> None:
        while True:
            c, rank = self.choose(node)
            self.stats["conflicts"] += 1
            kids = [(agent, self.child(node, agent, added)) for agent, added in self.branches(node, c, rank)]
            if self.bypass and rank != CARDINAL:
                # Bypass (Boyarski et al. 2015): a child that costs the same and collides less
                # has a path that obeys this node's constraints too - take it instead of branching.
                taken = next(((agent, kid) for agent, kid in kids if kid is not None and kid.g == node.g
                              and kid.num_conflicts < node.num_conflicts), None)
                if taken is not None:
                    self.stats["bypasses"] += 1
                    agent, kid = taken
                    node.paths, node.conflicts = kid.paths, kid.conflicts
                    node.ranks = {pair: r for pair, r in node.ranks.items() if agent not in pair}
                    if node.conflicts:
                        continue
                    push(node)
                    return
            for _, kid in kids:
                if kid is not None:
                    kid.fuel = fuel(kid.paths) if self.fuel_ties else 0
                    push(kid)
            return

    fuel_ties = False
    last_bound = 0

    def try_proof(self, instance: Instance) -> str | None:
        if joint_state_bound(instance, robust=self.robust) > PROOF_MAX_STATES:
            return None
        left = None if self.deadline is None else max(0.0, self.deadline - time.perf_counter())
        return prove_unsolvable(instance, robust=self.robust, max_states=PROOF_MAX_STATES, time_limit=left)


def _time(c: tuple) -> int:
    return c[-1] if c[0] in ("v", "f") else c[5]


def _pair_optimum(search: _Search, node: _Node, a: int, b: int) -> int:
    """The two agents' optimal sum of costs under the node's constraints (or a lower bound).

    A small CBS of its own on just the two agents (bypass and cardinal-first, CG heuristic); at
    its node budget it returns its least open f, which is still a lower bound.
    """
    sub = _Search.__new__(_Search)
    sub.__dict__.update(search.__dict__)
    sub.k = 2
    sub.starts = [search.starts[a], search.starts[b]]
    sub.goals = [search.goals[a], search.goals[b]]
    sub.heuristic = "cg"
    sub.node_limit = WDG_NODE_LIMIT
    sub.stats = dict.fromkeys(search.stats, 0)
    sub.mdd_cache, sub.dep_cache, sub.wdg_cache = {}, {}, {}
    if search.corridors is not None:
        sub.corridors = Corridors(search.g, sub.starts)
    paths = [node.paths[a], node.paths[b]]
    root = _Node(paths, [node.costs[a], node.costs[b]], [node.cons[a], node.cons[b]],
                 sub.all_conflicts(paths), {}, 0)
    status, found, _ = sub.run(root)
    for key in ("low_level_calls", "low_expanded", "mdds"):
        search.stats[key] += sub.stats[key]
    if status is Status.SOLVED:
        return found.g
    return sub.last_bound


def cbs_fast(instance: Instance, *, robust: int = 0, time_limit: float | None = None,
             node_limit: int | None = None, prioritize_conflicts: bool = True, bypass: bool = True,
             heuristic: str | None = "wdg", symmetry: bool | tuple[str, ...] = True,
             prefer_fewer_moves: bool = False) -> Result:
    """A plan of least sum of costs by CBS with switchable improvements (see the module doc).

    Parameters
    ----------
    robust
        ``k`` for k-robust plans; the classic rules are ``0``. With ``k > 0`` symmetry reasoning
        is off and ``"dg"``/``"wdg"`` fall back to ``"cg"`` (their joint search knows only the
        classic conflicts).
    time_limit, node_limit
        Stop with status ``limit`` after this many seconds / expanded nodes.
    heuristic
        ``"wdg"``, ``"dg"``, ``"cg"`` or ``None``.
    symmetry
        ``True`` for every kind of symmetry reasoning in :data:`SYMMETRIES`, ``False`` for none,
        or a tuple of the kinds to use, e.g. ``("target",)``.
    prefer_fewer_moves
        Break ties among equally cheap nodes by fewer moves and turn bypass off (it would swap
        in paths without looking at moves); the sum of costs stays optimal.

    >>> from ozonav.grid import Grid, Instance
    >>> inst = Instance(Grid(3, 3), [(0, 1), (1, 0)], [(2, 1), (1, 2)])
    >>> [cbs_fast(inst, heuristic=h).sum_of_costs for h in HEURISTICS]
    [5, 5, 5, 5]
    """
    robust, time_limit = arguments.solver_arguments(instance, robust, time_limit, node_limit)
    if heuristic not in HEURISTICS:
        raise ValueError(f"heuristic must be one of {HEURISTICS}, not {heuristic!r}")
    began = time.perf_counter()
    deadline = None if time_limit is None else began + time_limit
    search = _Search(instance, robust=robust, prioritize_conflicts=prioritize_conflicts, bypass=bypass,
                     heuristic=heuristic, symmetry=symmetry, prefer_fewer_moves=prefer_fewer_moves,
                     deadline=deadline, node_limit=node_limit)
    search.fuel_ties = prefer_fewer_moves

    def result(status: Status, plan=None, reason: str = "") -> Result:
        return Result(status, plan, "cbs", "soc", time.perf_counter() - began, search.stats, reason=reason)

    reason = structural_reason(instance)
    if reason:
        return result(Status.UNSOLVABLE, reason=reason)
    paths: list = [None] * search.k
    for i in range(search.k):  # each agent avoids the ones planned before it
        paths[i] = search.replan(i, (), paths)
        if paths[i] is None:
            return result(Status.UNSOLVABLE, reason=f"agent {i + 1} cannot reach its goal")
    root = _Node(paths, [path_cost(p) for p in paths], [()] * search.k, search.all_conflicts(paths), {}, 0)
    root.fuel = fuel(paths) if prefer_fewer_moves else 0
    status, node, reason = search.run(root, proof=instance)
    if status is not Status.SOLVED:
        return result(status, reason=reason)
    cell = search.g.cell
    return result(Status.SOLVED, [[cell(v) for v in p] for p in node.paths])


__all__ = ["cbs_fast", "pair_conflicts", "HEURISTICS", "SYMMETRIES"]
