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
    An admissible *h* for the high level (:mod:`ozonav.solvers.heuristics`): ``"cg"`` (cardinal
    conflict graph, Felner et al. 2018), ``"dg"`` (dependency graph) or ``"wdg"`` (weighted
    dependency graph, both Li et al. 2019), or ``None``.
``symmetry``
    Symmetry reasoning: *target* (:mod:`ozonav.solvers.symmetry`: an agent crossing the goal of
    an agent that already sits there: split on the sitter's arrival time), *corridor*
    (:mod:`ozonav.solvers.corridors`: two agents crossing a corridor in opposite directions:
    split once on who goes first) and *rectangle* (:mod:`ozonav.solvers.symmetry`
    again: two agents whose straight moves cross: split on barriers, not on single cells).

The module holds the search: replanning, conflict detection, children, bypass, the WDG's
two-agent searches and the loop; the nodes and the rules for which conflict to split and how are
:mod:`ozonav.solvers.cbs_tree`. The low level is
:mod:`ozonav.solvers.lowlevel` (int cells, distance tables once per goal, constraint tables,
paths shared between a node and its children, memoised per constraint set); conflicts are found
incrementally (:mod:`ozonav.solvers.conflicts`, only the replanned agent's pairs).

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
>>> r = cbs_fast(inst)
>>> r.status.value, r.sum_of_costs, r.solver
('solved', 6, 'cbs_fast')
"""

from __future__ import annotations

import heapq
import time

from .. import arguments
from ..grid import Instance
from ..plan import cost, fuel
from .cbs_tree import CARDINAL, TARGET, Branching, Node, settled
from .conflicts import pair_conflicts
from .heuristics import HEURISTICS, PairGraph
from .joint import ProofTrigger
from .deadlines import Clock, OutOfTime, deadline as deadline_of
from . import prepared
from .compact import INF, Compact
from .avoidance import occupancy
from .lowlevel import low_level
from .mdd import build_mdd
from .result import Result, Status
from .corridors import Corridors

#: The name of this engine in results, on the command line and in benchmarks.
NAME = "cbs_fast"
#: Node budget of the two-agent CBS that weighs one edge of the WDG.
WDG_NODE_LIMIT = 64
SYMMETRIES = ("target", "corridor", "rectangle")
#: The counters in ``Result.stats``.
STATS = ("nodes_generated", "nodes_expanded", "conflicts", "bypasses", "low_level_calls", "low_expanded", "mdds",
         "wdg_subsolves", "target_splits", "target_bypasses", "corridor_splits", "rectangle_splits")


class _Search(Branching):
    """One run of the improved CBS: the caches and counters every node shares.

    A WDG edge is weighed by a two-agent ``_Search`` that shares the grid, the clock and the
    low-level path memo (its keys name cells, not agents) and has caches of its own.
    """

    def __init__(self, g: Compact, starts: list[int], goals: list[int], *, robust: int, prioritize: bool,
                 bypass: bool, heuristic: str | None, symmetry: frozenset, clock: Clock,
                 node_limit: int | None, fuel_ties: bool = False, path_cache: dict | None = None,
                 cat_memo: dict | None = None, mdd_cache: dict | None = None):
        self.g, self.starts, self.goals = g, starts, goals
        self.num_agents = len(starts)
        self.robust = robust
        self.prioritize = prioritize or heuristic is not None
        self.bypass = bypass and not fuel_ties
        self.fuel_ties = fuel_ties
        self.symmetry = symmetry
        # Symmetry reasoning relies on the classic (0-robust) conflict rules.
        self.targets = "target" in symmetry and not robust
        self.corridors = Corridors(g, starts) if "corridor" in symmetry and not robust else None
        self.rectangles = "rectangle" in symmetry and not robust
        self.clock, self.node_limit = clock, node_limit
        self.stats = dict.fromkeys(STATS, 0)
        self.heuristic = None if heuristic is None else PairGraph(heuristic, self, self.pair_optimum)
        # MDDs by (start, goal, constraints, cost): a WDG sub-search meets its two agents' MDDs of
        # the node it weighs, so it shares this cache (and cat_memo) with the search it serves.
        self.mdd_cache: dict = {} if mdd_cache is None else mdd_cache
        self.path_cache: dict = {} if path_cache is None else path_cache
        # Paths a WDG sub-search plans avoid only its other agent: they are optimal but collide
        # more with the rest, so they go to a memo of their own (shared by the sub-searches)
        # rather than into the paths of this search's nodes (dense 16x16 seed 0: 1552 -> 464 nodes).
        self.sub_path_cache: dict = {}
        self.pair_memo: dict = {}
        self.cat_memo: dict = {} if cat_memo is None else cat_memo  # each path's avoidance keys
        self.last_bound = 0

    # -- low level ----------------------------------------------------------------------------
    def replan(self, agent: int, cons: tuple, paths) -> tuple | None:
        """A least-cost path under ``cons``, avoiding ``paths`` among equals; memoised.

        The same agent meets the same constraint set in many nodes (siblings, WDG sub-searches);
        the path found once is optimal for it wherever it comes up, so it is reused - only the
        tie-break towards fewer conflicts saw other paths then.
        """
        key = (self.starts[agent], self.goals[agent], cons)
        path = self.path_cache.get(key, False)
        if path is not False:
            return path
        self.stats["low_level_calls"] += 1
        horizon = max((len(p) for i, p in enumerate(paths) if i != agent and p is not None), default=0)
        path = low_level(self.g, self.starts[agent], self.goals[agent], constraints=cons,
                         avoid=occupancy(paths, agent, self.g.n, self.cat_memo), horizon=horizon, stats=self.stats,
                         clock=self.clock)
        self.path_cache[key] = path
        return path

    def mdd(self, node: Node, agent: int):
        m = node.mdds.get(agent)
        if m is None:
            key = (self.starts[agent], self.goals[agent], node.cons[agent], node.costs[agent])
            m = self.mdd_cache.get(key)
            if m is None:
                self.clock.check()
                self.stats["mdds"] += 1
                m = build_mdd(self.g, self.starts[agent], self.goals[agent], node.costs[agent],
                              constraints=node.cons[agent])
                self.mdd_cache[key] = m
            node.mdds[agent] = m
        return m

    # -- conflicts ----------------------------------------------------------------------------
    def all_conflicts(self, paths) -> dict:
        found = {}
        cells = [set(p) for p in paths]
        for a in range(self.num_agents):
            for b in range(a + 1, self.num_agents):
                if not self.robust and paths[a][-1] != paths[b][-1] and cells[a].isdisjoint(paths[b]):
                    continue  # no common cell: no conflict (pair_conflicts' own first test, sets built once)
                cs = pair_conflicts(a, paths[a], b, paths[b], self.robust)
                if cs:
                    found[(a, b)] = cs
        return found

    def update_conflicts(self, conflicts: dict, paths, agent: int) -> dict:
        """The conflicts after ``agent`` got a new path: only its pairs are checked again."""
        found = {pair: cs for pair, cs in conflicts.items() if agent not in pair}
        memo = self.pair_memo
        mine = paths[agent]
        cells, end = set(mine), mine[-1]
        for b in range(self.num_agents):
            if b == agent or (not self.robust and paths[b][-1] != end and cells.isdisjoint(paths[b])):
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

    # -- heuristic ----------------------------------------------------------------------------
    def pair_optimum(self, node: Node, a: int, b: int) -> int:
        """The two agents' optimal sum of costs under the node's constraints (or a lower bound).

        A small CBS of its own on just the two agents (bypass and cardinal-first, CG heuristic); at
        its node budget it returns its least open f, which is still a lower bound.
        """
        sub = _Search(self.g, [self.starts[a], self.starts[b]], [self.goals[a], self.goals[b]],
                      robust=self.robust, prioritize=True, bypass=self.bypass, heuristic="cg",
                      symmetry=self.symmetry, clock=self.clock, node_limit=WDG_NODE_LIMIT,
                      path_cache=self.sub_path_cache, cat_memo=self.cat_memo, mdd_cache=self.mdd_cache)
        self.stats["wdg_subsolves"] += 1
        paths = [node.paths[a], node.paths[b]]
        root = Node(paths, [node.costs[a], node.costs[b]], [node.cons[a], node.cons[b]],
                     sub.all_conflicts(paths), {}, 0)
        status, found, _ = sub.run(root)
        for key in ("low_level_calls", "low_expanded", "mdds"):
            self.stats[key] += sub.stats[key]
        return found.g if status is Status.SOLVED else sub.last_bound

    # -- high level ---------------------------------------------------------------------------
    def run(self, root: Node, *, proof: ProofTrigger | None = None):
        """CBS high level (Sharon et al. 2015, Alg. 1) with lazy *h* and bypass.

        Returns ``(status, node or None, reason)``; raises :class:`OutOfTime` past the deadline.
        """
        OPEN: list = []
        order = 0

        def push(node: Node) -> None:
            nonlocal order
            order += 1
            self.stats["nodes_generated"] += 1
            # Least f; then fewest conflicts; then the deepest/newest, which dives to a goal.
            heapq.heappush(OPEN, (node.g + node.h, node.fuel, node.num_conflicts, -node.depth, -order, node))

        push(root)
        while OPEN:
            # At a limit the least open f is still a valid lower bound (the WDG uses it).
            self.last_bound = OPEN[0][0]
            self.clock.check()
            if self.node_limit is not None and self.stats["nodes_expanded"] >= self.node_limit:
                return Status.LIMIT, None, f"node limit of {self.node_limit} reached"
            if proof is not None:
                reason = proof.check(self.stats["nodes_expanded"])
                if reason:
                    return Status.UNSOLVABLE, None, reason
            f, *_, node = heapq.heappop(OPEN)
            if not node.conflicts:
                return Status.SOLVED, node, ""
            if not node.h_done and self.heuristic is not None:
                node.h_done = True
                node.h = max(node.h, self.heuristic.h(node))
                if node.g + node.h > f:
                    push(node)  # its bound rose: let cheaper nodes go first
                    self.stats["nodes_generated"] -= 1
                    continue
            self.stats["nodes_expanded"] += 1
            self.expand(node, push)
        self.last_bound = INF
        return Status.UNSOLVABLE, None, "every branch of the constraint tree is infeasible"

    def expand(self, node: Node, push) -> None:
        while True:
            c, rank, order = self.choose(node)
            self.stats["conflicts"] += 1
            kids = [(agent, self.child(node, agent, added)) for agent, added in self.branches(node, c)]
            if self.bypass and rank != CARDINAL:
                # Bypass (Boyarski et al. 2015): a child that costs the same and collides less
                # has a path that obeys this node's constraints too - take it instead of branching.
                # A target split's child keeps the agents it replanned off the goal only by the
                # NotFrom the bypass drops: one of them that still has a conflict is replanned
                # again below, without it, and may cross the goal again - the same target
                # conflict then came back at every depth (empty-16-16 k44: 7969 expanded nodes;
                # 219 with this rule, 240 with no bypass on target splits at all).
                kid = next((kid for _, kid in kids if kid is not None and kid.g == node.g
                            and kid.num_conflicts < node.num_conflicts
                            and (order != TARGET or settled(kid))), None)
                if kid is not None:
                    self.stats["bypasses"] += 1
                    self.stats["target_bypasses"] += order == TARGET
                    node.paths, node.conflicts = kid.paths, kid.conflicts
                    node.ranks = {pair: r for pair, r in node.ranks.items()
                                  if pair[0] not in kid.changed and pair[1] not in kid.changed}
                    if node.conflicts:
                        continue
                    push(node)
                    return
            for _, kid in kids:
                if kid is not None:
                    kid.fuel = fuel(kid.paths) if self.fuel_ties else 0
                    push(kid)
            return


def symmetry_kinds(symmetry: bool | tuple[str, ...]) -> frozenset:
    """The symmetry kinds a ``symmetry`` argument asks for (``True``: all of :data:`SYMMETRIES`)."""
    if symmetry is True:
        return frozenset(SYMMETRIES)
    if not symmetry:
        return frozenset()
    if isinstance(symmetry, str):
        symmetry = (symmetry,)
    kinds = frozenset(symmetry)
    if kinds - set(SYMMETRIES):
        raise ValueError(f"symmetry reasoning is one of {SYMMETRIES}, not {sorted(kinds - set(SYMMETRIES))}")
    return kinds


def cbs_fast(instance: Instance, *, robust: int = 0, time_limit: float | None = None,
             node_limit: int | None = None, prioritize_conflicts: bool = True, bypass: bool = True,
             heuristic: str | None = "wdg", symmetry: bool | tuple[str, ...] = True,
             prefer_fewer_moves: bool = False, cpu_limit: float | None = None) -> Result:
    """A plan of least sum of costs by CBS with switchable improvements (see the module doc).

    Parameters
    ----------
    robust
        ``k`` for k-robust plans; the classic rules are ``0``. With ``k > 0`` symmetry reasoning
        is off and ``"dg"``/``"wdg"`` fall back to ``"cg"`` (their joint search knows only the
        classic conflicts).
    time_limit, node_limit
        Stop with status ``limit`` after this many seconds / expanded nodes. The time limit holds
        in every phase (root paths, distance tables, MDDs, heuristic, proof).
    cpu_limit
        Also stop (status ``limit``) once this process has used this many CPU seconds in the
        call (``time.process_time``): a budget of work that a busy machine does not shorten.
        With it no unsolvability proof is tried (it could outlast the budget).
    heuristic
        ``"wdg"``, ``"dg"``, ``"cg"`` or ``None``.
    symmetry
        ``True`` for every kind of symmetry reasoning in :data:`SYMMETRIES`, ``False`` for none,
        or a tuple of the kinds to use, e.g. ``("target",)``.
    prefer_fewer_moves
        Break ties among equally cheap nodes by fewer moves and turn bypass off (it would swap
        in paths without looking at moves); the sum of costs stays optimal.

    Raises :class:`~ozonav.errors.LimitError` before any work when the distance tables would not
    fit in the memory budget (:mod:`ozonav.solvers.deadlines`).

    >>> from ozonav.grid import Grid, Instance
    >>> inst = Instance(Grid(3, 3), [(0, 1), (1, 0)], [(2, 1), (1, 2)])
    >>> [cbs_fast(inst, heuristic=h).sum_of_costs for h in HEURISTICS]
    [5, 5, 5, 5]
    """
    robust, time_limit = arguments.solver_arguments(instance, robust, time_limit, node_limit)
    if heuristic not in HEURISTICS:
        raise ValueError(f"heuristic must be one of {HEURISTICS}, not {heuristic!r}")
    kinds = symmetry_kinds(symmetry)
    began = time.perf_counter()
    if cpu_limit is not None:
        cpu_limit = arguments.seconds(cpu_limit, "cpu_limit")
    clock = Clock(deadline_of(time_limit), cpu_at=None if cpu_limit is None else time.process_time() + cpu_limit)
    stats = dict.fromkeys(STATS, 0)

    def result(status: Status, plan=None, reason: str = "") -> Result:
        return Result(status, plan, NAME, "soc", time.perf_counter() - began, stats, reason=reason)

    try:
        g, starts, goals, early = prepared.opening(instance, clock)  # built once per map, tables included
        if early is not None:
            status, path, reason = early
            cell = instance.grid.cell
            return result(status, None if path is None else [[cell(v) for v in path]], reason=reason)
        search = _Search(g, starts, goals,
                         robust=robust, prioritize=prioritize_conflicts, bypass=bypass, heuristic=heuristic,
                         symmetry=kinds, clock=clock, node_limit=node_limit, fuel_ties=prefer_fewer_moves)
        stats = search.stats
        paths: list = [None] * search.num_agents
        for i in range(search.num_agents):  # each agent avoids the ones planned before it
            clock.check()
            paths[i] = search.replan(i, (), paths)
            if paths[i] is None:
                return result(Status.UNSOLVABLE, reason=f"agent {i + 1} cannot reach its goal")
        root = Node(paths, [cost(p) for p in paths], [()] * search.num_agents, search.all_conflicts(paths), {}, 0)
        root.fuel = fuel(paths) if prefer_fewer_moves else 0
        # Under a CPU budget (the portfolio's quick phase) no proof search: it could outlast the
        # budget, and the race's joint engine does that work.
        proof = ProofTrigger(instance, robust=robust, deadline=clock.at) if cpu_limit is None else None
        status, node, reason = search.run(root, proof=proof)
    except OutOfTime:
        spent = f"time limit of {time_limit:g} s" if clock.at is not None and time.perf_counter() > clock.at \
            else f"CPU limit of {cpu_limit:g} s"
        return result(Status.LIMIT, reason=f"{spent} reached")
    finally:
        prepared.trim()  # what this solve built stays only while it fits the cache's budget
    if status is not Status.SOLVED:
        return result(status, reason=reason)
    cell = instance.grid.cell
    return result(Status.SOLVED, [[cell(v) for v in p] for p in node.paths])


__all__ = ["cbs_fast", "NAME", "HEURISTICS", "SYMMETRIES", "symmetry_kinds"]
