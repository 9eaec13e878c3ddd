"""Conflict-Based Search: optimal sum of costs, classic and k-robust.

CBS (Sharon et al. 2015; thesis Algorithm 1) searches a *constraint tree*. Each node holds a set
of constraints, one path per agent that obeys them (found by space-time A*), and the sum of costs
of those paths. The node of least cost is expanded: if its paths have no conflict they are an
optimal plan; otherwise the first conflict between two agents is split into two children, each
forbidding one of the agents what it did in the conflict, and that agent is planned again.

k-robust CBS (Atzmon et al. 2018) also treats as a conflict an agent entering a cell that another
agent occupied fewer than ``k + 1`` steps before, so plans keep a gap of ``k`` empty steps behind
every robot (``k = 1``: no robot follows another closely).

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
>>> result = cbs(inst)
>>> result.status.value, result.sum_of_costs
('solved', 6)
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass, replace
from itertools import count

from .. import arguments
from ..grid import Grid, Instance
from ..plan import cost, fuel, position, sum_of_costs
from ..search import Constraint, EdgeConstraint, VertexConstraint, breadth_first, space_time_search
from ..types import Cell, Path, Plan
from .joint import ProofTrigger, structural_reason_of
from .deadlines import OutOfTime, check_tables, deadline
from .result import Result, Status

#: The name of this engine in results, on the command line and in benchmarks.
NAME = "cbs"


@dataclass(frozen=True)
class Conflict:
    """Agents ``a1`` and ``a2`` collide.

    ``kind`` is ``"vertex"`` (both at ``cell`` at time ``t1 == t2``), ``"swap"`` (``a1`` moves
    ``cell -> to_cell`` while ``a2`` moves back, from ``t1`` to ``t1 + 1``) or ``"robust"``
    (``a1`` at ``cell`` at ``t1``, ``a2`` enters it at ``t2``, ``0 < t2 - t1 <= k``).

    >>> str(Conflict("vertex", 0, 1, (2, 0), 3, 3))
    'vertex conflict: agents 1 and 2 at (2, 0) at t=3'
    >>> str(Conflict("swap", 0, 1, (0, 0), 2, 2, (1, 0)))     # the time convention of ozonav.validate
    'swap conflict: agents 1 and 2 swap (0, 0) <-> (1, 0) between t=2 and t=3'
    """

    kind: str
    a1: int
    a2: int
    cell: Cell
    t1: int
    t2: int
    to_cell: Cell | None = None

    def __str__(self) -> str:
        agents = f"agents {self.a1 + 1} and {self.a2 + 1}"
        if self.kind == "swap":
            # Timed as ozonav.validate times it: between the departure t1 and the arrival t1 + 1.
            return f"swap conflict: {agents} swap {self.cell} <-> {self.to_cell} between t={self.t1} and t={self.t1 + 1}"
        if self.kind == "robust":
            return f"robust conflict: {agents} at {self.cell} at t={self.t1} and t={self.t2}"
        return f"vertex conflict: {agents} at {self.cell} at t={self.t1}"


def first_conflict(plan: Plan, *, robust: int = 0) -> Conflict | None:
    """The earliest conflict of ``plan`` (by time, then agent), or ``None``.

    >>> first_conflict([[(0, 0), (1, 0)], [(1, 0), (0, 0)]])
    Conflict(kind='swap', a1=0, a2=1, cell=(0, 0), t1=0, t2=0, to_cell=(1, 0))
    >>> print(first_conflict([[(0, 0), (1, 0)], [(1, 0), (2, 0)]], robust=1))
    robust conflict: agents 2 and 1 at (1, 0) at t=0 and t=1
    """
    horizon = max((len(p) for p in plan), default=0)
    # Beyond the longest path nobody moves, so a conflict shows up by then (goals differ).
    occupied: list[dict[Cell, int]] = []  # occupied[t][cell] = agent
    for t in range(horizon):
        here: dict[Cell, int] = {}
        for j, path in enumerate(plan):
            cell = position(path, t)
            if cell in here:
                return Conflict("vertex", here[cell], j, cell, t, t)
            here[cell] = j
        for j, path in enumerate(plan):
            cell = position(path, t)
            if robust == 0 and t > 0:
                i = occupied[t - 1].get(cell)
                # i left `cell` for where j came from: they swapped along one edge
                if i is not None and i < j and position(plan[i], t) == position(path, t - 1):
                    return Conflict("swap", i, j, cell, t - 1, t - 1, position(path, t - 1))
            for d in range(1, min(robust, t) + 1):
                i = occupied[t - d].get(cell)
                if i is not None and i != j:
                    return Conflict("robust", i, j, cell, t - d, t)
        occupied.append(here)
    return None


def split(conflict: Conflict, *, robust: int = 0) -> tuple[tuple[int, tuple[Constraint, ...]], ...]:
    """The two children of a conflict: for each, the agent to replan and its new constraints.

    A swap forbids each agent its move. A vertex or robust conflict (``a1`` at ``cell`` at
    ``t1``, ``a2`` at ``t2``, ``t1 <= t2 <= t1 + k``) forbids ``a1`` the cell during
    ``[t1, t2 + k]`` and ``a2`` during ``[t2, t1 + k]``. Any two times from these ranges are at
    most ``k`` apart, so every valid plan obeys one child: no solution is lost.

    >>> [(a, [str(c) for c in cs]) for a, cs in split(Conflict("vertex", 0, 1, (1, 0), 2, 2))]
    [(0, ['agent 1 not at (1, 0) at t=2']), (1, ['agent 2 not at (1, 0) at t=2'])]
    """
    c = conflict
    if c.kind == "swap":
        return ((c.a1, (EdgeConstraint(c.a1, c.cell, c.to_cell, c.t1),)),
                (c.a2, (EdgeConstraint(c.a2, c.to_cell, c.cell, c.t1),)))
    return ((c.a1, tuple(VertexConstraint(c.a1, c.cell, t) for t in range(c.t1, c.t2 + robust + 1))),
            (c.a2, tuple(VertexConstraint(c.a2, c.cell, t) for t in range(c.t2, c.t1 + robust + 1))))


@dataclass(frozen=True)
class TreeNode:
    """One node of the recorded constraint tree (``record_tree=True``).

    ``constraints`` are the ones added at this node (empty at the root); ``conflict`` is the
    conflict found when the node was expanded (``None``: not expanded, or ``solution`` is true).
    """

    id: int
    parent: int | None
    agent: int | None
    constraints: tuple[Constraint, ...]
    cost: int
    conflict: Conflict | None = None
    expanded: bool = False
    solution: bool = False


def tree_graph(tree: tuple[TreeNode, ...]):
    """The recorded constraint tree as a networkx ``DiGraph`` (parent -> child), ready to draw.

    Node attributes: ``cost``, ``expanded``, ``solution``, ``conflict`` (text or ``""``) and
    ``label`` (the constraints added at the node, one a line).

    >>> from ozonav.grid import Grid, Instance
    >>> g = tree_graph(cbs(Instance(Grid(3, 2), [(0, 0), (2, 0)], [(2, 0), (0, 0)]), record_tree=True).tree)
    >>> g.nodes[0]["label"], sorted(g.successors(0))
    ('root', [1, 2])
    """
    import networkx as nx
    graph = nx.DiGraph()
    for node in tree:
        graph.add_node(node.id, cost=node.cost, expanded=node.expanded, solution=node.solution,
                       conflict="" if node.conflict is None else str(node.conflict),
                       label="\n".join(str(c) for c in node.constraints) or "root")
        if node.parent is not None:
            graph.add_edge(node.parent, node.id)
    return graph


@dataclass(frozen=True)
class _Node:
    id: int
    constraints: tuple[Constraint, ...]
    solution: tuple[Path, ...]
    cost: int
    fuel: int


def cbs(instance: Instance, *, robust: int = 0, time_limit: float | None = None,
        node_limit: int | None = None, record_tree: bool = False,
        prefer_fewer_moves: bool = False) -> Result:
    """A plan of least sum of costs by Conflict-Based Search.

    Parameters
    ----------
    robust
        ``k`` for a k-robust plan (``0``: classic vertex and swap conflicts only).
    time_limit, node_limit
        Stop with status ``limit`` after this many seconds / expanded constraint-tree nodes.
    record_tree
        Keep the constraint tree in ``Result.tree`` (a tuple of :class:`TreeNode`).
    prefer_fewer_moves
        Among plans of least sum of costs return one with the fewest moves (fuel): nodes and
        paths are compared by (cost, moves), which keeps CBS optimal for that pair.

    An instance that provably has no plan (an unreachable goal, agents that would have to pass
    in a corridor, or an exhausted small joint state space) ends with status ``unsolvable``.

    >>> from ozonav.grid import Grid, Instance
    >>> cbs(Instance(Grid(3, 1), [(0, 0)], [(2, 0)])).plan
    [[(0, 0), (1, 0), (2, 0)]]
    """
    robust, time_limit = arguments.solver_arguments(instance, robust, time_limit, node_limit)
    began = time.perf_counter()
    stop_at = deadline(time_limit)
    check_tables(instance.grid.width * instance.grid.height, len(set(instance.goals)))
    grid, starts, goals = instance.grid, instance.starts, instance.goals
    stats = {"nodes_generated": 0, "nodes_expanded": 0, "conflicts": 0, "low_level_expansions": 0}
    tree: list[TreeNode] = []

    def result(status: Status, plan: Plan | None = None, reason: str = "") -> Result:
        return Result(status, plan, NAME, "soc", time.perf_counter() - began, stats,
                      reason=reason, tree=tuple(tree) if record_tree else None)

    try:
        check = lambda: _check(stop_at)  # noqa: E731
        grid.prepare(check)                             # seconds on a large map: stoppable
        tables = {g: _distance_table(grid, g, check) for g in dict.fromkeys(goals)}
        reason = structural_reason_of(instance, lambda i: starts[i] in tables[goals[i]], starts,
                                      grid.neighbours, check)
    except OutOfTime:
        return result(Status.LIMIT, reason=f"time limit of {time_limit:g} s reached")
    if reason:
        return result(Status.UNSOLVABLE, reason=reason)

    def low_level(agent: int, constraints: tuple[Constraint, ...]) -> Path | None:
        out = space_time_search(grid, starts[agent], goals[agent], constraints=constraints,
                                agent=agent, heuristic=tables[goals[agent]],
                                prefer_fewer_moves=prefer_fewer_moves)
        stats["low_level_expansions"] += out.expanded
        return out.path

    ids = count()
    OPEN: list = []

    def insert(node: _Node, parent: int | None = None, agent: int | None = None,
               added: tuple[Constraint, ...] = ()) -> None:
        stats["nodes_generated"] += 1
        if record_tree:
            tree.append(TreeNode(node.id, parent, agent, added, node.cost))
        # Best first on cost (then fuel when asked); among equals the newest node first, which
        # dives towards a solution instead of widening the tree (any tie-break keeps optimality).
        heapq.heappush(OPEN, (node.cost, node.fuel if prefer_fewer_moves else 0, -node.id, node))

    proof = ProofTrigger(instance, robust=robust, deadline=stop_at)

    def stop() -> Result | None:
        """A limit reached, or a proof that no plan exists; None to go on."""
        if stop_at is not None and time.perf_counter() > stop_at:
            return result(Status.LIMIT, reason=f"time limit of {time_limit:g} s reached")
        if node_limit is not None and stats["nodes_expanded"] >= node_limit:
            return result(Status.LIMIT, reason=f"node limit of {node_limit} reached")
        why = proof.check(stats["nodes_expanded"])
        return result(Status.UNSOLVABLE, reason=why) if why else None

    # CBS high level (Sharon et al. 2015, Alg. 1; thesis Algorithm 1, line numbers on the right)
    R_solution: tuple[Path, ...] = ()
    for i in range(instance.num_agents):                                            # 1-2
        stopped = stop()
        if stopped:
            return stopped
        R_solution += (low_level(i, ()),)
    R = _Node(next(ids), (), R_solution, sum_of_costs(R_solution), fuel(R_solution))  # 3
    insert(R)                                                                       # 4
    while OPEN:                                                                     # 5
        stopped = stop()
        if stopped:
            return stopped
        *_, N = heapq.heappop(OPEN)                                                 # 6
        stats["nodes_expanded"] += 1
        C = first_conflict(N.solution, robust=robust)                               # 7, 10
        if record_tree:
            tree[N.id] = replace(tree[N.id], conflict=C, expanded=True, solution=C is None)
        if C is None:                                                               # 8
            return result(Status.SOLVED, [list(p) for p in N.solution])             # 9
        stats["conflicts"] += 1
        for agent, new in split(C, robust=robust):                                  # 11
            constraints = N.constraints + new                                       # 12-13
            path = low_level(agent, constraints)                                    # 14-15
            if path is None:                                                        # 16
                continue  # this agent cannot obey the constraints: no child
            solution = N.solution[:agent] + (path,) + N.solution[agent + 1:]
            child = _Node(next(ids), constraints, solution,                         # 17: N'
                          N.cost - cost(N.solution[agent]) + cost(path),
                          N.fuel - fuel([N.solution[agent]]) + fuel([path]))
            insert(child, N.id, agent, new)                                         # 18
    return result(Status.UNSOLVABLE, reason="every branch of the constraint tree is infeasible")


def _check(stop_at: float | None) -> None:
    if stop_at is not None and time.perf_counter() > stop_at:
        raise OutOfTime()


def _distance_table(grid: Grid, goal: Cell, check) -> dict[Cell, int]:
    """:func:`ozonav.search.distance_table` (which notebook 01 shows students as it is), calling
    ``check()`` between BFS layers."""
    table = {}
    for d, layer in enumerate(breadth_first(goal, grid.neighbours)):
        check()
        table.update(dict.fromkeys(layer, d))
    return table


__all__ = ["cbs", "Conflict", "TreeNode", "first_conflict", "split", "tree_graph"]
