"""The propositional encoding of MAPF on a time-expanded graph (Surynek; thesis section 1.2.4.2).

For a makespan bound ``T`` every agent gets its own copy of the map at every time step
``0 .. T`` (the *time-expanded graph*, TEG). A variable ``("at", i, cell, t)`` is true when agent
``i`` stands on ``cell`` at time ``t``; a variable ``("move", i, a, b, t)`` is true when it goes
from ``a`` to ``b`` between ``t`` and ``t + 1`` (``a == b`` is a wait). The clauses say:

1. each agent starts at its start and is at its goal at its horizon (and stays there);
2. each agent stands on exactly one cell at each step;
3. it only moves along an edge of the map or waits;
4. no two agents share a cell at the same step (vertex conflict);
5. no two agents swap over one edge (swap conflict);
6. k-robust: no agent enters a cell another agent occupied during the last ``k`` steps.

Reachability pruning keeps the formula small: agent ``i`` may be on ``cell`` at time ``t`` only if
``dist(start_i, cell) <= t`` and ``dist(cell, goal_i) <= horizon_i - t``. Every other TEG vertex
could never lie on a plan within the bound, so it gets no variable at all.

For sum of costs (MDD-SAT, Surynek et al. 2016) a cost budget ``delta`` is added: agent ``i`` must
arrive for good by ``dist_i + delta`` (its horizon), a variable ``("late", i, t)`` for
``dist_i <= t < dist_i + delta`` is true when agent ``i`` has not yet arrived for good at ``t``,
and a cardinality constraint allows at most ``delta`` late steps over all agents. The late steps
of an agent are exactly its cost beyond its shortest distance, so the formula is satisfiable iff
some plan has a sum of costs ``<= sum(dist_i) + delta``.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(2, 0)])
>>> f = encode(inst, makespan=2)
>>> from pysat.solvers import Solver
>>> with Solver(name="cadical195", bootstrap_with=f.clauses) as s:
...     s.solve(), decode(f, s.get_model())
(True, [[(0, 0), (1, 0), (2, 0)]])
"""

from __future__ import annotations

import time
from collections import defaultdict
from dataclasses import dataclass
from math import inf

from pysat.card import CardEnc, EncType
from pysat.formula import CNF, IDPool

from ..errors import InstanceError
from ..grid import Instance
from ..plan import trimmed
from ..types import Cell, Plan


@dataclass(frozen=True)
class Formula:
    """One encoded bound: the clauses, the variable pool that names them, and the bound.

    ``horizons[i]`` is the time from which agent ``i`` must stay at its goal (``makespan`` for
    every agent under the makespan objective, ``dist_i + delta`` under sum of costs).
    """

    clauses: list[list[int]]
    pool: IDPool
    instance: Instance
    makespan: int
    horizons: tuple[int, ...]
    delta: int | None = None
    robust: int = 0

    @property
    def variables(self) -> int:
        return self.pool.top

    @property
    def moves(self) -> list[int]:
        """The variables of real moves (not waits): their true count is the plan's fuel."""
        return [var for key, var in self.pool.obj2id.items() if key[0] == "move" and key[2] != key[3]]

    @property
    def cnf(self) -> CNF:
        """The clauses as a pysat ``CNF`` (``.to_file("f.cnf")`` writes DIMACS)."""
        cnf = CNF(from_clauses=self.clauses)
        cnf.nv = max(cnf.nv, self.variables)  # also count variables no clause mentions
        return cnf


class Deadline(Exception):
    """The deadline passed while a formula was being built."""


def distances(instance: Instance, deadline: float | None = None
              ) -> list[tuple[dict[Cell, int], dict[Cell, int]]]:
    """Per agent, BFS distances from its start and to its goal (the map is undirected).

    Raises
    ------
    InstanceError
        If an agent's goal cannot be reached from its start at all.
    Deadline
        If ``time.perf_counter()`` passes ``deadline`` (checked between agents).
    """
    def check() -> None:
        if deadline is not None and time.perf_counter() > deadline:
            raise Deadline
    instance.grid.prepare(check)  # the neighbour table, the clock read once a row
    tables, adjacency = [], instance.grid._adjacency.__getitem__
    for agent, (start, goal) in enumerate(zip(instance.starts, instance.goals), start=1):
        to_goal = _bfs(adjacency, goal, deadline)
        if start not in to_goal:
            raise InstanceError(f"agent {agent}: goal {goal} cannot be reached from start {start}")
        tables.append((_bfs(adjacency, start, deadline), to_goal))
    return tables


def _bfs(adjacency, source: Cell, deadline: float | None) -> dict[Cell, int]:
    """Move counts from ``source`` (the map is undirected), layer by layer with the clock read
    between layers: the same table as :func:`ozonav.search.distance_table`, a few times faster
    on large maps because it walks the grid's neighbour tuples directly (``adjacency(cell)``)."""
    dist = {source: 0}
    frontier, d = [source], 0
    while frontier:
        if deadline is not None and time.perf_counter() > deadline:
            raise Deadline
        d += 1
        nxt = []
        for cell in frontier:
            for n in adjacency(cell):
                if n not in dist:
                    dist[n] = d
                    nxt.append(n)
        frontier = nxt
    return dist


def encode(instance: Instance, *, makespan: int | None = None, delta: int | None = None,
           robust: int = 0, conflicts: bool = True) -> Formula:
    """Encode "is there a plan within this bound?" as CNF.

    Give ``makespan`` for the makespan question (every agent at its goal by ``makespan``), or
    ``delta`` for the sum-of-costs question (sum of costs ``<= sum of shortest distances + delta``;
    the makespan is then ``max dist_i + delta``, which no such plan needs to exceed).
    ``conflicts=False`` leaves out clauses (4) to (6), so the agents ignore each other (notebook
    05's exercise writes them).

    >>> from ozonav.grid import Grid, Instance
    >>> inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 1)], goals=[(2, 0), (0, 0)])
    >>> f = encode(inst, delta=1)
    >>> f.makespan, f.horizons, f.pool.id(("late", 0, 2)) <= f.variables
    (4, (3, 4), True)
    """
    if (makespan is None) == (delta is None):
        raise ValueError("give exactly one of makespan= or delta=")
    if robust < 0:
        raise ValueError(f"robust must be >= 0, not {robust}")
    tables = distances(instance)
    shortest = [to_goal[start] for (_, to_goal), start in zip(tables, instance.starts)]
    if delta is None:
        horizons = tuple(makespan for _ in shortest)
    else:
        horizons = tuple(d + delta for d in shortest)
        makespan = max(horizons, default=0)
    grid = instance.grid
    # Where an agent can be one step after a cell: the cell itself (a wait), then its neighbours.
    steps = {c: (c, *grid.neighbours(c)) for c in grid.cells}
    pool = IDPool()
    # A plain list: pysat's CNF.append costs more than the rest of the encoding.
    clauses: list[list[int]] = []
    # Who may be where, indexed for the conflict clauses: (cell, t) -> [(agent, var)], and
    # (a, b, t) -> [(agent, var)] for real moves a != b.
    occupants: dict[tuple[Cell, int], list[tuple[int, int]]] = defaultdict(list)
    movers: dict[tuple[Cell, Cell, int], list[tuple[int, int]]] = defaultdict(list)

    for i, (from_start, to_goal) in enumerate(tables):
        horizon, goal = horizons[i], instance.goals[i]
        if shortest[i] > horizon:
            clauses.append([])  # the goal is farther than the bound: no plan at all
            continue
        # The agent's layer of the TEG at time t: the cells it can be on within its horizon
        # (reachability pruning). After its horizon it stands on its goal: one-cell layers up
        # to the common makespan, so the others still see it there.
        ellipse = [(c, from_start[c], to_goal[c]) for c in grid.cells
                   if from_start.get(c, inf) + to_goal.get(c, inf) <= horizon]
        layers = [[c for c, d_start, d_goal in ellipse
                   if d_start <= t and d_goal <= max(horizon - t, 0)]
                  for t in range(makespan + 1)]
        at = [{c: pool.id(("at", i, c, t)) for c in layer} for t, layer in enumerate(layers)]
        for t, cells in enumerate(at):
            lits = list(cells.values())
            clauses.append(lits)  # (2) at least one cell ...
            clauses.extend(_at_most_one(lits, pool))  # ... and at most one
            for c, var in cells.items():
                occupants[(c, t)].append((i, var))
        clauses.append([at[0][instance.starts[i]]])  # (1)
        clauses.append([at[makespan][goal]])
        for t in range(makespan):
            for a, var_a in at[t].items():
                # (3) from a the agent waits or takes an edge; a move implies both of its ends.
                successors = [b for b in steps[a] if b in at[t + 1]]
                moves = [pool.id(("move", i, a, b, t)) for b in successors]
                clauses.append([-var_a, *moves])
                for b, move in zip(successors, moves):
                    clauses.append([-move, var_a])
                    clauses.append([-move, at[t + 1][b]])
                    if a != b:
                        movers[(a, b, t)].append((i, move))
        if delta is not None:
            _add_late_steps(clauses, pool, i, at, goal, shortest[i], horizon)

    if conflicts:
        clauses.extend(_conflict_clauses(occupants, movers, robust, pool))
    if delta is not None:
        late = [pool.id(("late", i, t)) for i in range(instance.num_agents)
                for t in range(shortest[i], horizons[i])]
        # The cost budget: at most delta late steps over all agents (a sequential counter).
        clauses.extend(CardEnc.atmost(late, bound=delta, vpool=pool,
                                      encoding=EncType.seqcounter).clauses)
    return Formula(clauses, pool, instance, makespan, horizons, delta, robust)


def _conflict_clauses(occupants: dict, movers: dict, robust: int, pool: IDPool) -> list[list[int]]:
    """Clauses (4) to (6): no two agents on one cell, no swaps, ``robust`` empty steps between.

    ``occupants[(cell, t)]`` and ``movers[(a, b, t)]`` list ``(agent, variable)`` pairs.
    """
    clauses = []
    for agents in occupants.values():  # (4) vertex conflicts
        clauses.extend(_at_most_one([var for _, var in agents], pool))
    if robust == 0:
        # (5) swap conflicts. With robust >= 1 a swap is already a conflict of (6): the second
        # agent enters a cell that the first one occupied one step before.
        for (a, b, t), forward in movers.items():
            for i, var in forward:
                for j, back in movers.get((b, a, t), ()):
                    if i < j:
                        clauses.append([-var, -back])
    for (cell, t), agents in occupants.items():  # (6) k-robust: i on cell at t, j there at t - gap
        for gap in range(1, robust + 1):
            for i, var in agents:
                for j, earlier in occupants.get((cell, t - gap), ()):
                    if i != j:
                        clauses.append([-var, -earlier])
    return clauses


def _add_late_steps(clauses: list[list[int]], pool: IDPool, i: int, at: list[dict[Cell, int]],
                    goal: Cell, shortest: int, horizon: int) -> None:
    """``late(i, t) <-> (i is off its goal at t) or late(i, t + 1)``, shortest <= t < horizon.

    So ``late(i, t)`` is true exactly when the agent arrives for good after ``t``: the number of
    true late steps is its cost minus its shortest distance. Both directions of the equivalence
    make the variable a function of the path, so counting models counts plans. ``late`` at the
    horizon is false (the agent is on its goal from there on). The goal is in every layer
    from ``shortest`` on, so ``at[t][goal]`` exists.
    """
    for t in range(shortest, horizon):
        late, on_goal = pool.id(("late", i, t)), at[t][goal]
        if t + 1 < horizon:
            later = pool.id(("late", i, t + 1))
            clauses.append([on_goal, late])          # off goal -> late
            clauses.append([-later, late])           # late at t + 1 -> late at t
            clauses.append([-late, -on_goal, later])  # late -> off goal or late at t + 1
        else:
            clauses.append([on_goal, late])
            clauses.append([-late, -on_goal])


def _at_most_one(lits: list[int], pool: IDPool) -> list[list[int]]:
    """At most one literal true: pairwise for short lists (readable, no new variables), a
    sequential counter beyond (linear size)."""
    if len(lits) <= 6:
        return [[-a, -b] for k, a in enumerate(lits) for b in lits[k + 1:]]
    return CardEnc.atmost(lits, bound=1, vpool=pool, encoding=EncType.seqcounter).clauses


def decode(formula: Formula, model: list[int]) -> Plan:
    """The plan of a satisfying assignment, each path without its trailing waits at the goal."""
    true = {lit for lit in model if lit > 0}
    cells: list[list[Cell | None]] = [[None] * (formula.makespan + 1)
                                      for _ in range(formula.instance.num_agents)]
    for key, var in formula.pool.obj2id.items():
        if key[0] == "at" and var in true:
            _, i, cell, t = key
            cells[i][t] = cell
    return [trimmed(path) for path in cells]


__all__ = ["Formula", "encode", "decode", "distances", "Deadline"]
