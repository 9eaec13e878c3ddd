"""EECBS: bounded-suboptimal CBS by explicit estimation search, with a focal search low level.

EECBS (Li, Ruml and Koenig, AAAI 2021) trades optimality for speed with a guarantee: its plan
costs at most ``w`` times the optimal sum of costs. Both levels use *focal search*: among the
candidates whose bound is within the factor ``w`` of the best bound, take the one with the
fewest conflicts, which usually leads to a plan much sooner than the cheapest candidate would.

Low level: a space-time A* that keeps OPEN (by ``f = t + h``) and FOCAL (the states with
``f <= w * f_min``, by conflicts with the other agents' paths, then ``f``). The path it returns
costs at most ``w`` times its lower bound ``f_min``, and that lower bound is kept per agent.

High level: every constraint-tree node has a cost (its paths' sum of costs), a lower bound
``LB`` (the sum of its agents' lower bounds) and ``d`` (its number of conflicts). Explicit
Estimation Search (Thayer and Ruml 2011) orders three lists of the open nodes: CLEANUP by
``LB``, OPEN by the estimate ``f^ = cost + d * e_h / (1 - e_d)``, where ``e_h`` and ``e_d`` are
the average one-step errors of cost and of ``d`` learned online from each expansion's best child,
and FOCAL (the nodes with ``f^ <= w * min f^``) by ``d``. It expands FOCAL's best if that costs at
most ``w`` times the least ``LB``, else OPEN's best under the same test, else CLEANUP's best, which
raises the least ``LB``. Every expanded node thus costs at most ``w * LB_min <= w * optimum``
(CLEANUP's best costs at most ``w`` times its own ``LB`` by the low level's bound), so the first
node without conflicts is a plan within the bound.

Of the CBS improvements the paper adds on top, this has bypass, and target and corridor
reasoning (Li et al., ICAPS 2020; the corridor split is improved CBS's,
:mod:`ozonav.solvers.corridors`); not conflict priorities, rectangle reasoning, nor the WDG
heuristic for ``LB`` (its admissible ``h`` is 0).

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
>>> r = eecbs(inst, w=1.2)
>>> r.status.value, r.sum_of_costs, r.stats["lower_bound"] * 1.2 >= r.sum_of_costs
('solved', 6, True)
"""

from __future__ import annotations

import heapq
import math
import time
from itertools import count

from .. import arguments
from ..errors import ArgumentValueError
from ..grid import Instance
from ..plan import cost
from . import prepared
from .compact import INF
from .conflicts import SwapConflict, pair_conflicts
from .corridors import Corridors
from .deadlines import Clock, OutOfTime, deadline as deadline_of
from .joint import ProofTrigger
from .avoidance import occupancy
from .lowlevel import ArriveAfter, NotAt, NotFrom, NotMove, Table
from .result import Result, Status
from .symmetry import target_of

#: The name of this engine in results, on the command line and in benchmarks.
NAME = "eecbs"
#: The suboptimality bound used when none is given (the paper's experiments use 1.2).
DEFAULT_W = 1.2
STATS = ("nodes_generated", "nodes_expanded", "bypasses", "corridor_splits", "low_level_calls", "low_expanded", "cleanup_expansions",
         "focal_expansions", "open_expansions")


def focal_path(g, start: int, goal: int, table: Table, avoid, w: float, *, horizon: int = 0,
               clock: Clock | None = None, stats: dict | None = None) -> tuple[tuple[int, ...], int] | None:
    """A path obeying ``table`` of cost ``<= w * lb`` and its lower bound ``lb`` (``None``: no path).

    Focal search (Pearl and Kim 1982) in space and time: FOCAL orders the states with
    ``f <= w * f_min`` by their conflicts with ``avoid`` (see :func:`~ozonav.solvers.avoidance.occupancy`).
    States later than every constraint (and ``horizon``) merge with their cell, so the search is
    finite. As in :func:`~ozonav.solvers.lowlevel.low_level`, the goal reached by waiting on it
    since before ``min_arrival`` is a state of its own (it arrived too early: it must leave).

    >>> from ozonav.grid import Grid
    >>> from ozonav.solvers.compact import Compact
    >>> focal_path(Compact(Grid(3, 1)), 0, 2, Table((NotAt(1, 1),), 2), ({}, {}, set()), 1.0)
    ((0, 0, 1, 2), 3)
    """
    h = g.dist_to(goal)
    vertex, edge, after = table.vertex, table.edge, table.after
    min_arrival, max_arrival = table.min_arrival, table.max_arrival
    if h[start] >= INF or (start, 0) in vertex or after.get(start, INF) <= 0 or min_arrival >= INF \
            or min_arrival > max_arrival or h[start] > max_arrival:
        return None
    at, parked, swaps = avoid
    n, moves = g.n, g.moves
    n2, phantom = 2 * n, goal + n
    cap = max(table.last, min_arrival, horizon) + 1
    tie = count()
    # A state: [f, conflicts, t, cellx, parent, closed]; best[(capped t) * 2n + cellx] is the live one.
    first = [max(h[start], min_arrival), 0, 0, start, None, False]
    best = {start: first}
    OPEN = [(first[0], 0, first)]  # by f: its least valid entry is f_min
    FOCAL = [(0, first[0], 0, 0, first)]  # by conflicts, then f, then the deeper
    later: list = []  # states with f above the focal bound, by f
    bound = math.floor(w * first[0])
    expanded = 0
    pop, push = heapq.heappop, heapq.heappush
    while True:
        while OPEN and OPEN[0][2][5]:
            pop(OPEN)
        if not OPEN:
            return None
        f_min = OPEN[0][0]
        bound = max(bound, math.floor(w * f_min))  # f_min never falls: h is consistent
        while later and later[0][0] <= bound:
            s = pop(later)[2]
            if not s[5]:
                push(FOCAL, (s[1], s[0], -s[2], next(tie), s))
        while FOCAL and FOCAL[0][4][5]:
            pop(FOCAL)
        state = pop(FOCAL)[4]  # not empty: the state of f_min is in the bound
        conf, t, cellx = state[1], state[2], state[3]
        state[5] = True
        expanded += 1
        if clock is not None and not expanded & 1023:
            clock.check()
        if cellx == goal and t >= min_arrival:
            if stats is not None:
                stats["low_expanded"] += expanded
            path = []
            while state is not None:
                path.append(state[3] % n)
                state = state[4]
            return tuple(reversed(path)), max(f_min, h[start])
        cell = cellx if cellx < n else goal
        nt = t + 1
        tkey = nt * n
        base = (nt if nt < cap else cap) * n2
        for v in moves[cell]:
            hv = h[v]
            if hv >= INF or nt + hv > max_arrival or (v, nt) in vertex or (v != cell and (cell, v, t) in edge) \
                    or (after and nt >= after.get(v, INF)):
                continue
            vx = phantom if v == goal and cell == goal and (cellx == phantom or nt <= min_arrival) else v
            nconf = conf + at.get(tkey + v, 0) + (v in parked and nt >= parked[v]) + (v != cell and (t * n + cell) * n + v in swaps)
            old = best.get(base + vx)
            if old is not None and (old[2], old[1]) <= (nt, nconf):
                continue
            if old is not None:
                old[5] = True  # replaced by the better state below
            fv = nt + hv if nt + hv > min_arrival else min_arrival
            s = best[base + vx] = [fv, nconf, nt, vx, state, False]
            push(OPEN, (fv, next(tie), s))
            if fv <= bound:
                push(FOCAL, (nconf, fv, -nt, next(tie), s))
            else:
                push(later, (fv, next(tie), s))


class _Node:
    __slots__ = ("paths", "lbs", "cons", "conflicts", "cost", "lb", "d", "f_hat", "done")

    def __init__(self, paths, lbs, cons, conflicts):
        self.paths, self.lbs, self.cons, self.conflicts = paths, lbs, cons, conflicts
        self.cost = sum(cost(p) for p in paths)
        self.lb = sum(lbs)
        self.d = sum(len(cs) for cs in conflicts.values())
        self.f_hat, self.done = float(self.cost), False


def _conflicts_of(paths, agent: int, old: dict) -> dict:
    """The conflicts of ``paths`` when only ``agent``'s path changed since ``old`` (``None``: all)."""
    n = len(paths)
    if old is None:
        pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]
        found = {}
    else:
        pairs = [(min(agent, b), max(agent, b)) for b in range(n) if b != agent]
        found = {pair: cs for pair, cs in old.items() if agent not in pair}
    for a, b in pairs:
        cs = pair_conflicts(a, paths[a], b, paths[b])
        if cs:
            found[(a, b)] = cs
    return found


def eecbs(instance: Instance, *, w: float = DEFAULT_W, robust: int = 0, time_limit: float | None = None,
          node_limit: int | None = None) -> Result:
    """A plan of sum of costs at most ``w`` times the optimum, by EECBS (see the module doc).

    ``stats["lower_bound"]`` is the least ``LB`` of the open nodes when the plan was found: the
    optimum is at least that, and the plan costs at most ``w`` times it. ``robust`` must be 0.

    Raises :class:`~ozonav.errors.ArgumentValueError` for ``w < 1`` or ``robust > 0`` and
    :class:`~ozonav.errors.LimitError` when the distance tables would not fit the memory budget.
    """
    robust, time_limit = arguments.solver_arguments(instance, robust, time_limit, node_limit)
    if isinstance(w, bool) or not isinstance(w, (int, float)) or not w >= 1 or math.isinf(w):
        raise ArgumentValueError(f"w must be a number >= 1 (the suboptimality bound), not {w!r}")
    if robust:
        raise ArgumentValueError(f"eecbs plans with the classic conflicts only (robust=0), not robust={robust}: "
                                 "use cbs_fast or sat for k-robust plans")
    began = time.perf_counter()
    clock = Clock(deadline_of(time_limit))
    stats = dict.fromkeys(STATS, 0)

    def result(status: Status, plan=None, reason: str = "") -> Result:
        return Result(status, plan, NAME, "soc", time.perf_counter() - began, stats, reason=reason)

    try:
        g, starts, goals, early = prepared.opening(instance, clock)
        cell = instance.grid.cell
        if early is not None:
            status, path, reason = early
            if path is not None:
                stats["lower_bound"] = len(path) - 1
            return result(status, None if path is None else [[cell(v) for v in path]], reason=reason)
        proof = ProofTrigger(instance, deadline=clock.at)
        status, node, reason = _Search(g, starts, goals, w, clock, node_limit, stats).run(proof)
    except OutOfTime:
        return result(Status.LIMIT, reason=f"time limit of {time_limit:g} s reached")
    finally:
        prepared.trim()
    if status is not Status.SOLVED:
        return result(status, reason=reason)
    return result(Status.SOLVED, [[cell(v) for v in p] for p in node.paths])


class _Search:
    """The EECBS high level (Li, Ruml and Koenig 2021, Alg. 1 and sec. 4)."""

    def __init__(self, g, starts, goals, w, clock, node_limit, stats):
        self.g, self.starts, self.goals, self.w = g, starts, goals, w
        self.clock, self.node_limit, self.stats = clock, node_limit, stats
        self.tie = count()
        self.corridors = Corridors(g, starts)
        self.error_h = self.error_d = 0.0  # sums of the one-step errors (cost, conflicts)
        self.errors = 0
        self.cat_memo: dict = {}  # each path's avoidance keys (avoidance.occupancy)

    def path(self, agent: int, cons: tuple, paths) -> tuple | None:
        self.stats["low_level_calls"] += 1
        horizon = max((len(p) for i, p in enumerate(paths) if i != agent and p is not None), default=0)
        return focal_path(self.g, self.starts[agent], self.goals[agent], Table(cons, self.goals[agent]),
                          occupancy(paths, agent, self.g.n, self.cat_memo), self.w, horizon=horizon, clock=self.clock,
                          stats=self.stats)

    def estimate(self, node: _Node) -> None:
        """``f^ = cost + d * e_h / (1 - e_d)`` with the average errors learned so far."""
        if self.errors:
            e_h, e_d = self.error_h / self.errors, self.error_d / self.errors
            node.f_hat = node.cost + (node.d * e_h / (1 - e_d) if e_d < 1 else INF)
        else:
            node.f_hat = float(node.cost)

    def child(self, node: _Node, agent: int, extra: tuple) -> _Node | None:
        cons = list(node.cons)
        cons[agent] = cons[agent] + extra
        paths, lbs = list(node.paths), list(node.lbs)
        found = self.path(agent, cons[agent], paths)
        if found is None:
            return None
        paths[agent], lb = found
        lbs[agent] = max(lbs[agent], lb)  # constraints were only added: the parent's bound still holds
        return _Node(paths, lbs, cons, _conflicts_of(paths, agent, node.conflicts))

    def run(self, proof: ProofTrigger):
        n = len(self.starts)
        paths, lbs = [None] * n, [0] * n
        for i in range(n):
            self.clock.check()
            found = self.path(i, (), paths)
            if found is None:
                return Status.UNSOLVABLE, None, f"agent {i + 1} cannot reach its goal"
            paths[i], lbs[i] = found
        CLEANUP, OPEN, FOCAL, later = [], [], [], []
        push = heapq.heappush

        def add(node: _Node) -> None:
            self.estimate(node)
            self.stats["nodes_generated"] += 1
            k = next(self.tie)
            push(CLEANUP, (node.lb, k, node))
            push(OPEN, (node.f_hat, k, node))
            push(later, (node.f_hat, k, node))

        add(_Node(paths, lbs, [()] * n, _conflicts_of(paths, 0, None)))
        while True:
            self.clock.check()
            if self.node_limit is not None and self.stats["nodes_expanded"] >= self.node_limit:
                return Status.LIMIT, None, f"node limit of {self.node_limit} reached"
            reason = proof.check(self.stats["nodes_expanded"])
            if reason:
                return Status.UNSOLVABLE, None, reason
            node = self.select(CLEANUP, OPEN, FOCAL, later)
            if node is None:
                return Status.UNSOLVABLE, None, "every branch of the constraint tree is infeasible"
            node.done = True
            if not node.conflicts:
                self.stats["lower_bound"] = CLEANUP[0][0] if CLEANUP else node.lb
                return Status.SOLVED, node, ""
            self.stats["nodes_expanded"] += 1
            kids = self.expand(node)
            if kids is None:  # a bypass left the node without conflicts: a plan within the bound
                self.stats["lower_bound"] = CLEANUP[0][0] if CLEANUP else node.lb
                return Status.SOLVED, node, ""
            for kid in kids:
                add(kid)

    def expand(self, node: _Node) -> list[_Node] | None:
        """The children of ``node``'s earliest conflict, after any bypasses (``None``: no conflict left)."""
        while True:
            c = min((cs[0] for cs in node.conflicts.values()), key=lambda c: c.time)
            target = target_of(c, self.goals, [cost(p) for p in node.paths])
            corridor = None if target is not None else self.corridors.split(c, node.paths, node.cons, self.goals)
            if target is not None:  # target reasoning (Li et al. 2020): sitter later, or passer off for good
                sitter, passer = target
                branches = [(sitter, (ArriveAfter(c.t),)), (passer, (NotFrom(c.cell, c.t),))]
            elif corridor is not None:  # corridor reasoning (Li et al. 2020): who crosses first
                self.stats["corridor_splits"] += 1
                branches = [(agent, added[agent]) for agent, added in corridor]
            elif isinstance(c, SwapConflict):
                branches = [(c.a, (NotMove(c.u, c.v, c.t),)), (c.b, (NotMove(c.v, c.u, c.t),))]
            else:
                branches = [(c.a, (NotAt(c.cell, c.t),)), (c.b, (NotAt(c.cell, c.t),))]
            kids = [kid for kid in (self.child(node, a, con) for a, con in branches) if kid is not None]
            if kids:  # the one-step errors of the best child (EECBS sec. 4, after EES)
                best = min(kids, key=lambda k: (k.cost, k.d))
                self.error_h += best.cost - node.cost
                self.error_d += best.d - (node.d - 1)
                self.errors += 1
            # Bypass (Boyarski et al. 2015): a child no dearer with fewer conflicts lends its path;
            # it obeys this node's constraints, and costs no more than the path it replaces.
            bypass = None if target is not None or corridor is not None else next(
                (k for k in kids if k.cost <= node.cost and k.d < node.d), None)
            if bypass is None:
                return kids
            self.stats["bypasses"] += 1
            node.paths, node.conflicts = bypass.paths, bypass.conflicts
            node.cost, node.d = bypass.cost, bypass.d
            if not node.conflicts:
                return None

    def select(self, CLEANUP, OPEN, FOCAL, later) -> _Node | None:
        """EES's choice: FOCAL's best, else OPEN's best, if it costs at most ``w * LB_min``; else CLEANUP's best."""
        pop, push = heapq.heappop, heapq.heappush
        for heap in (CLEANUP, OPEN):
            while heap and heap[0][2].done:
                pop(heap)
        if not CLEANUP:
            return None
        bound = self.w * CLEANUP[0][0]
        focal_bound = self.w * OPEN[0][0]
        while later and (later[0][2].done or later[0][0] <= focal_bound):
            f_hat, k, node = pop(later)
            if not node.done:
                push(FOCAL, (node.d, f_hat, k, node))
        while FOCAL and (FOCAL[0][3].done or FOCAL[0][1] > focal_bound):
            d, f_hat, k, node = pop(FOCAL)
            if not node.done:
                push(later, (f_hat, k, node))  # the bound fell below it: back until it rises again
        if FOCAL and FOCAL[0][3].cost <= bound:
            self.stats["focal_expansions"] += 1
            return FOCAL[0][3]
        if OPEN[0][2].cost <= bound:
            self.stats["open_expansions"] += 1
            return OPEN[0][2]
        self.stats["cleanup_expansions"] += 1
        return CLEANUP[0][2]


__all__ = ["eecbs", "focal_path", "NAME", "DEFAULT_W"]
