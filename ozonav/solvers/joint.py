"""Exhaustive search over joint states: the independent reference for tiny instances.

A *joint state* is where every agent stands at once. All agents act together each step (each
waits or moves along an edge); a step is allowed when no two agents end on one cell (vertex
conflict), no two swap along an edge (swap conflict) and, for ``robust=k``, no agent enters a cell
that another agent occupied in the last ``k`` steps. Breadth-first search over these states gives
the least makespan; Dijkstra gives the least sum of costs. When the goal state is never reached,
the instance is unsolvable: that is a proof, not a guess.

This module deliberately shares no code with CBS or SAT (only the grid model), so the tests can
use it to check their optimality. It is exponential in the number of agents: use it on maps with a
handful of agents and cells.

>>> from ozonav.grid import Grid, Instance
>>> corridor = Instance(Grid(3, 1), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
>>> prove_unsolvable(corridor)
'agents 1 and 2 must pass each other in a corridor (the map is a single path)'
>>> joint_optimum(Instance(Grid(3, 2), [(0, 0), (2, 0)], [(2, 0), (0, 0)])).sum_of_costs
6
"""

from __future__ import annotations

import heapq
import math
import time
from collections import deque
from collections.abc import Callable
from itertools import count, product

from .. import arguments
from ..grid import Grid, Instance
from ..search import breadth_first
from ..types import Cell, Plan
from .deadlines import deadline as deadline_of
from .result import Result, Status

Joint = tuple[Cell, ...]  # one cell per agent, in instance order
# A search state: the last robust + 1 joint positions (oldest first) and, for sum of costs, the
# bitmask of agents that have finished (they stay at their goal from now on).
State = tuple[tuple[Joint, ...], int]


def unreachable_goal(instance: Instance) -> str | None:
    """The reason why some agent's goal lies outside its start's connected part, or ``None``.

    >>> from ozonav.grid import Grid, Instance
    >>> unreachable_goal(Instance(Grid(3, 1, blocked={(1, 0)}), [(0, 0)], [(2, 0)]))
    'agent 1: its goal (2, 0) cannot be reached from its start (0, 0)'
    """
    component = _components(instance.grid)
    for agent, (s, g) in enumerate(zip(instance.starts, instance.goals)):
        if component[s] != component[g]:
            return unreachable_reason(instance, agent)
    return None


def unreachable_reason(instance: Instance, agent: int) -> str:
    """The reason for ``agent`` (a code index) whose goal lies outside its start's part of the map."""
    return (f"agent {agent + 1}: its goal {instance.goals[agent]} cannot be reached from its start "
            f"{instance.starts[agent]}")


def _components(grid: Grid) -> dict[Cell, int]:
    label: dict[Cell, int] = {}
    for root in grid.cells:
        if root not in label:
            root_id = len(label)
            label.update((cell, root_id) for layer in breadth_first(root, grid.neighbours) for cell in layer)
    return label


def corridor_order(instance: Instance) -> str | None:
    """The reason why agents in a corridor would have to pass each other, or ``None``.

    In a connected part of the map that is a simple path (no branch, no cycle) agents can never
    change their order along it: passing needs a third cell beside the line.
    """
    grid = instance.grid
    component = _components(grid)
    by_component: dict[int, list[Cell]] = {}
    for cell in grid.cells:
        by_component.setdefault(component[cell], []).append(cell)
    for cells in by_component.values():
        degrees = [len(grid.neighbours(c)) for c in cells]
        edges = sum(degrees) // 2
        if len(cells) < 2 or max(degrees) > 2 or edges != len(cells) - 1:
            continue  # not a simple path: branches or a cycle allow passing
        end = next(c for c, d in zip(cells, degrees) if d == 1)
        order = {end: 0}
        prev, cell = None, end
        while True:
            nxt = [n for n in grid.neighbours(cell) if n != prev]
            if not nxt:
                break
            prev, cell = cell, nxt[0]
            order[cell] = len(order)
        agents = [a for a, s in enumerate(instance.starts) if s in order]
        agents.sort(key=lambda a: order[instance.starts[a]])
        for a, b in zip(agents, agents[1:]):
            if order.get(instance.goals[a], -1) > order.get(instance.goals[b], len(order)):
                lo, hi = sorted((a + 1, b + 1))
                return f"agents {lo} and {hi} must pass each other in a corridor (the map is a single path)"
    return None


def on_simple_path(start, neighbours: Callable, check: Callable[[], object] | None = None) -> bool:
    """Whether the part of the map around ``start`` is a simple path of two cells or more.

    A search from ``start`` that stops at the first branching cell tells it (at once on an open
    map), so a solver can ask before :func:`corridor_order`'s passes over the whole map.
    ``neighbours`` gives a node's neighbours (cells, or the compact grid's vertex indices);
    ``check()`` is called between layers.
    """
    cells = degrees = 0
    for layer in breadth_first(start, neighbours):
        if check is not None:
            check()
        counts = [len(neighbours(c)) for c in layer]
        if max(counts) > 2:
            return False
        cells, degrees = cells + len(layer), degrees + sum(counts)
    return cells > 1 and degrees // 2 == cells - 1


def structural_reason(instance: Instance) -> str | None:
    """A cheap, sound argument that the instance has no solution, or ``None`` if none applies."""
    return unreachable_goal(instance) or corridor_order(instance)


def structural_reason_of(instance: Instance, reached: Callable[[int], bool], starts, neighbours: Callable,
                         check: Callable[[], object] | None = None) -> str | None:
    """:func:`structural_reason` from what a CBS engine computes anyway, without its map-wide passes.

    ``reached(i)`` tells whether agent ``i``'s start lies in its goal's distance table (needed
    anyway), so an unreachable goal costs nothing more. The corridor-order argument applies only
    where an agent's part of the map is a simple path (:func:`on_simple_path`); ``starts`` and
    ``neighbours`` are in the engine's own nodes (cells, or the compact grid's vertex indices) and
    ``check()`` is called between the layers of that search.
    """
    for agent in range(instance.num_agents):
        if not reached(agent):
            return unreachable_reason(instance, agent)
    if any(on_simple_path(s, neighbours, check) for s in starts):
        return corridor_order(instance)
    return None


def joint_state_bound(instance: Instance, *, robust: int = 0) -> int:
    """An upper bound on the number of joint states a search may visit.

    Placements of the agents on distinct cells, times the ways the last ``robust`` steps can
    have led there (at most five choices per agent and step), times the finished flags. The
    free cells are counted from the size and the blocked cells, never listed: on a 512 x 512
    map listing them took 0.14-0.3 s that no time limit could stop.
    """
    grid = instance.grid
    n, cells = instance.num_agents, grid.width * grid.height - len(grid.blocked)  # blocked: inside
    return math.perm(cells, n) * 5 ** (n * robust) * 2 ** n


def _steps(grid: Grid, history: tuple[Joint, ...], finished: int, robust: int):
    """Every allowed next joint position, in a fixed order (each agent: wait, then STEPS order)."""
    current = history[-1]
    n = len(current)
    # Cells each agent may not enter: the cells others held in the last `robust` steps.
    recent = [set() for _ in range(n)]
    if robust:
        for past in history[-robust:]:
            for i, cell in enumerate(past):
                for j in range(n):
                    if j != i:
                        recent[j].add(cell)
    options = []
    for i, cell in enumerate(current):
        moves = [cell] if finished >> i & 1 else [cell, *grid.neighbours(cell)]
        options.append([c for c in moves if c not in recent[i]])
    chosen: list[Cell] = []

    def extend(i: int):
        if i == n:
            yield tuple(chosen)
            return
        for cell in options[i]:
            if cell in chosen:
                continue  # vertex conflict
            # swap conflict: agent j moves onto i's cell while i moves onto j's
            if any(chosen[j] == current[i] and current[j] == cell for j in range(i)):
                continue
            chosen.append(cell)
            yield from extend(i + 1)
            chosen.pop()

    yield from extend(0)


def _plan_from(parents: dict, state: State) -> Plan:
    joints = []
    while state is not None:
        state, moved, joint = parents[state]
        if moved:
            joints.append(joint)
    joints.reverse()
    return [[joint[i] for joint in joints] for i in range(len(joints[0]))]


def _search(instance: Instance, objective: str, robust: int, max_states: int,
            deadline: float | None) -> tuple[Status, Plan | None, int]:
    grid, goals = instance.grid, tuple(instance.goals)
    n = instance.num_agents
    start: State = ((tuple(instance.starts),) * (robust + 1), 0)
    # parents[state] = (previous state, whether a time step passed, joint position now)
    parents = {start: (None, True, start[0][-1])}
    all_done = (1 << n) - 1
    if objective == "makespan":
        queue = deque([start])
        while queue:
            state = queue.popleft()
            history = state[0]
            if history[-1] == goals:
                return Status.SOLVED, _plan_from(parents, state), len(parents)
            if deadline is not None and time.perf_counter() > deadline:
                return Status.LIMIT, None, len(parents)
            for joint in _steps(grid, history, 0, robust):
                nxt = ((*history[1:], joint), 0)
                if nxt not in parents:
                    if len(parents) >= max_states:
                        return Status.LIMIT, None, len(parents)
                    parents[nxt] = (state, True, joint)
                    queue.append(nxt)
        return Status.UNSOLVABLE, None, len(parents)

    # Sum of costs: each step costs one per unfinished agent; an agent standing on its goal may
    # finish (for free) and then never moves again, so its cost is the time it finished.
    tie = count()
    dist = {start: 0}
    heap = [(0, next(tie), start)]
    done: set[State] = set()
    while heap:
        g, _, state = heapq.heappop(heap)
        if state in done:
            continue
        done.add(state)
        history, finished = state
        if finished == all_done:
            return Status.SOLVED, _plan_from(parents, state), len(parents)
        if deadline is not None and time.perf_counter() > deadline:
            return Status.LIMIT, None, len(parents)
        successors = []
        for i in range(n):
            if not finished >> i & 1 and history[-1][i] == goals[i]:
                successors.append(((history, finished | 1 << i), g, False))
        step_cost = n - bin(finished).count("1")
        for joint in _steps(grid, history, finished, robust):
            successors.append((((*history[1:], joint), finished), g + step_cost, True))
        for nxt, ng, moved in successors:
            if ng < dist.get(nxt, ng + 1):
                if nxt not in dist and len(dist) >= max_states:
                    return Status.LIMIT, None, len(dist)
                dist[nxt] = ng
                parents[nxt] = (state, moved, nxt[0][-1])
                heapq.heappush(heap, (ng, next(tie), nxt))
    return Status.UNSOLVABLE, None, len(dist)


#: Successor arrays of at most this many entries are built at once by the array search.
_CHUNK = 2_000_000


def _makespan_arrays(instance: Instance, max_states: int,
                     deadline: float | None) -> tuple[Status, Plan | None, int] | None:
    """Breadth-first search for the least makespan, classic rules, one BFS layer at a time.

    The same search as the makespan branch of :func:`_search` (same order, so the same plan),
    with each layer's successors built as numpy arrays: a joint position is an integer
    ``sum(cell_index[i] * V**i)``. ``None`` (use the plain search) when that integer would not
    fit in 64 bits or the 5**n move combinations would not fit in memory.
    """
    grid, n = instance.grid, instance.num_agents
    cells = grid.cells
    index = {cell: i for i, cell in enumerate(cells)}
    V = len(cells)
    if not 0 < n <= 6 or V ** n >= 2 ** 62:
        return None
    import numpy as np  # here only: a solve that never searches joint makespans skips ~60 ms
    options = np.full((V, 5), -1, dtype=np.int64)  # wait first, then the STEPS order
    for cell, i in index.items():
        row = [i] + [index[c] for c in grid.neighbours(cell)]
        options[i, :len(row)] = row
    combos = np.array(list(product(range(5), repeat=n)), dtype=np.int64)  # agent 0 varies slowest
    weights = V ** np.arange(n, dtype=np.int64)
    start = np.array([index[c] for c in instance.starts], dtype=np.int64)
    goal_key = int(np.array([index[c] for c in instance.goals], dtype=np.int64) @ weights)
    parents: dict[int, int] = {int(start @ weights): -1}
    frontier = start[None, :]
    rows = max(1, _CHUNK // (len(combos) * n))
    while goal_key not in parents:
        if not len(frontier):
            return Status.UNSOLVABLE, None, len(parents)
        if deadline is not None and time.perf_counter() > deadline:
            return Status.LIMIT, None, len(parents)
        found, found_parents = [], []
        for lo in range(0, len(frontier), rows):
            if deadline is not None and time.perf_counter() > deadline:
                return Status.LIMIT, None, len(parents)
            here = frontier[lo:lo + rows]                       # (m, n)
            nxt = options[here[:, None, :], combos[None, :, :]]  # (m, C, n)
            ok = (nxt >= 0).all(axis=2)
            for i in range(n):
                for j in range(i + 1, n):
                    ok &= nxt[..., i] != nxt[..., j]  # vertex conflict
                    ok &= ~((nxt[..., i] == here[:, None, j]) & (nxt[..., j] == here[:, None, i]))  # swap
            keys = nxt @ weights
            found.append(keys[ok])
            found_parents.append(np.broadcast_to((here @ weights)[:, None], keys.shape)[ok])
        keys, parent_keys = np.concatenate(found), np.concatenate(found_parents)
        _, first = np.unique(keys, return_index=True)
        first.sort()  # first discovery order, as the queue of the plain search
        layer = []
        for key, parent in zip(keys[first].tolist(), parent_keys[first].tolist()):
            if key not in parents:
                if len(parents) >= max_states:
                    return Status.LIMIT, None, len(parents)
                parents[key] = parent
                layer.append(key)
        frontier = (np.array(layer, dtype=np.int64)[:, None] // weights) % V
    chain = [goal_key]
    while parents[chain[-1]] != -1:
        chain.append(parents[chain[-1]])
    joints = [[cells[(key // V ** i) % V] for i in range(n)] for key in reversed(chain)]
    return Status.SOLVED, [[joint[i] for joint in joints] for i in range(n)], len(parents)


def joint_optimum(instance: Instance, objective: str = "soc", *, robust: int = 0,
                  max_states: int = 1_000_000, time_limit: float | None = None,
                  reference: bool = False) -> Result:
    """An optimal plan by exhaustive joint-state search (status ``limit`` past ``max_states``).

    Parameters
    ----------
    objective
        ``"soc"`` (sum of costs, Dijkstra) or ``"makespan"`` (breadth-first search).
    robust
        ``k`` for k-robust plans: no agent enters a cell another agent held in the last k steps.
    reference
        Use the plain-Python search even where the array search applies (classic makespan);
        both give the same plan, the array one an order of magnitude faster.

    >>> from ozonav.grid import Grid, Instance
    >>> r = joint_optimum(Instance(Grid(2, 2), [(0, 0), (1, 0)], [(1, 0), (1, 1)]), "makespan")
    >>> r.status.value, r.makespan, r.plan
    ('solved', 1, [[(0, 0), (1, 0)], [(1, 0), (1, 1)]])
    """
    robust, time_limit = arguments.solver_arguments(instance, robust, time_limit)
    arguments.choice(objective, "objective", ("soc", "makespan"))
    arguments.whole(max_states, "max_states", 0)
    began = time.perf_counter()
    deadline = deadline_of(time_limit)
    reason = unreachable_goal(instance)
    if reason:
        return Result(Status.UNSOLVABLE, None, "joint", objective, time.perf_counter() - began,
                      {"states": 0}, reason=reason)
    fast = None
    if objective == "makespan" and robust == 0 and not reference:
        fast = _makespan_arrays(instance, max_states, deadline)
    status, plan, states = fast or _search(instance, objective, robust, max_states, deadline)
    reason = {Status.UNSOLVABLE: f"no sequence of joint moves reaches the goals ({states} joint states explored)",
              Status.LIMIT: f"stopped after {states} joint states"}.get(status, "")
    return Result(status, plan, "joint", objective, time.perf_counter() - began, {"states": states},
                  reason=reason)


def prove_unsolvable(instance: Instance, *, robust: int = 0, max_states: int = 1_000_000,
                     time_limit: float | None = None) -> str | None:
    """Why the instance has no solution, or ``None`` when it has one or the proof ran out of room.

    Structural arguments come first (an unreachable goal, agents that would have to pass each
    other in a corridor); then an exhaustive search over at most ``max_states`` joint states.

    >>> from ozonav.grid import Grid, Instance
    >>> # a T-shaped dead end: the branch cell lets the two agents pass
    >>> prove_unsolvable(Instance(Grid(3, 2, blocked={(0, 1), (2, 1)}), [(0, 0), (2, 0)], [(2, 0), (0, 0)])) is None
    True
    """
    arguments.solver_arguments(instance, robust, time_limit)
    reason = structural_reason(instance)
    if reason:
        return reason
    result = joint_optimum(instance, "makespan", robust=robust, max_states=max_states,
                           time_limit=time_limit)
    return result.reason if result.status is Status.UNSOLVABLE else None


#: Expanded nodes (or seconds) after which a struggling CBS tries to prove the instance unsolvable
#: (CBS alone never ends on an unsolvable instance: its tree is infinite).
PROOF_AFTER_NODES = 50
PROOF_AFTER_S = 1.0
#: The largest joint state space that proof explores.
PROOF_MAX_STATES = 1_000_000


class ProofTrigger:
    """When a search has struggled long enough, try once to prove that no plan exists.

    Both CBS versions call :meth:`check` before each expansion; it answers the reason when the
    instance is proven unsolvable, else ``None`` (not yet tried, the joint state space is too
    large, or the instance has a plan).
    """

    def __init__(self, instance: Instance, *, robust: int = 0, deadline: float | None = None):
        self.instance, self.robust, self.deadline = instance, robust, deadline
        self.tried = False
        self.at = time.perf_counter() + PROOF_AFTER_S

    def check(self, expanded: int) -> str | None:
        if self.tried or (expanded < PROOF_AFTER_NODES and time.perf_counter() < self.at):
            return None
        self.tried = True
        if joint_state_bound(self.instance, robust=self.robust) > PROOF_MAX_STATES:
            return None
        left = None if self.deadline is None else max(0.0, self.deadline - time.perf_counter())
        return prove_unsolvable(self.instance, robust=self.robust, max_states=PROOF_MAX_STATES, time_limit=left)


__all__ = ["joint_optimum", "ProofTrigger", "prove_unsolvable", "structural_reason", "structural_reason_of", "unreachable_goal", "unreachable_reason",
           "corridor_order", "joint_state_bound"]
