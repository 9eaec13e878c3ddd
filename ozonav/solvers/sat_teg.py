"""The time-expanded graph grown inside one SAT solver: bounds relaxed without re-encoding.

:mod:`ozonav.solvers.sat_encode` builds one formula per bound; :class:`Teg` keeps one solver and
*extends* it when the bound grows (MDD-SAT's next ``delta``, Algorithm 2's next makespan), so
what the solver learned on the smaller bounds is kept. Variables and rules are those of
:mod:`~ozonav.solvers.sat_encode`, with the same reachability pruning: agent ``i`` may stand on
``cell`` at ``t`` only if ``dist(start, cell) <= t`` and ``dist(cell, goal) <= horizon_i - t``.

Every clause is added once and stays true for every later bound, because each one holds for
*every* conflict-free plan (read on the positions that have variables so far):

* at most one cell per agent and step, at most one agent per cell and step (sequential counters
  that take one more literal whenever a variable appears), moves imply both their ends, no swaps,
  the k-robust gaps;
* ``late(i, t)``: agent ``i`` has not arrived for good by ``t`` (``dist_i <= t <= horizon_i``), a
  function of the path as in :mod:`~ozonav.solvers.sat_encode`; standing off the goal at ``t``
  with ``d`` steps still to go implies ``late(i, t + d - 1)``;
* from a cell the agent waits or moves to one of the cells of the next layer *or* is late at its
  horizon: a next cell left out by the pruning lies too far from the goal to arrive in time.
  When the layer grows, a stronger copy with the new cells is added; the old one stays true.

The bound is only in the *assumptions*: ``not late(i, horizon_i)`` for every agent, and for the
sum of costs ``not rhs[b]`` of an incremental totalizer over the late steps (sum of costs
``<= lower + b``). So one graph answers every budget up to its ``delta``, budgets can go down
as well as up, and every learned clause stays sound.

>>> from pysat.solvers import Solver
>>> from ozonav.grid import Grid, Instance
>>> from ozonav.solvers.sat_encode import distances
>>> inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
>>> with Solver(name="cadical195") as s:
...     teg = Teg(inst, s, distances(inst), objective="soc")
...     teg.grow(1)
...     s.solve(assumptions=teg.assumptions(1))    # sum of costs <= 4 + 1?
...     teg.grow(2)
...     s.solve(assumptions=teg.assumptions(2))    # <= 4 + 2?
...     teg.cost(s.get_model()), [len(path) - 1 for path in teg.plan(s.get_model())]
False
True
(6, [4, 2])
"""

from __future__ import annotations

import time
from collections import defaultdict

from pysat.card import ITotalizer

from ..grid import Instance
from ..plan import trimmed
from ..types import Cell, Plan
from .sat_encode import Deadline


class _Steps(dict):
    """``steps[cell]``: the cell (a wait) and its neighbours, found when first asked for."""

    def __init__(self, neighbours):
        super().__init__()
        self.neighbours = neighbours

    def __missing__(self, cell: Cell) -> tuple[Cell, ...]:
        found = self[cell] = (cell, *self.neighbours(cell))
        return found


class Teg:
    """A time-expanded graph of ``instance`` in ``solver``, extended by :meth:`grow`.

    ``objective="soc"``: ``grow(delta)`` gives agent ``i`` the horizon ``dist_i + delta`` (less
    ``reserve[i]``, steps a lower bound proves the other agents need) and counts late steps; ``objective="makespan"``: ``grow(makespan)`` gives every agent that
    horizon. ``tables`` are :func:`~ozonav.solvers.sat_encode.distances` of the instance.
    """

    def __init__(self, instance: Instance, solver, tables, *, objective: str = "soc",
                 robust: int = 0, deadline: float | None = None, reserve: list[int] | None = None):
        self.instance, self.solver, self.objective, self.robust = instance, solver, objective, robust
        # Sum of costs: steps of the budget the other agents need anyway (agent i's horizon is
        # dist_i + delta - reserve[i]; :mod:`ozonav.solvers.sat_bounds`).
        self.reserve = [0] * instance.num_agents if reserve is None else list(reserve)
        self.deadline = deadline
        self.to_goal = [to_goal for _, to_goal in tables]
        self.shortest = [t[s] for t, s in zip(self.to_goal, instance.starts)]
        self.lower = sum(self.shortest)
        self.steps = _Steps(instance.grid.neighbours)  # (cell, *neighbours), when first asked
        # Per agent, its cells by dist(start) + dist(goal): horizon H uses the buckets up to H.
        self.buckets: list[dict[int, list[tuple[Cell, int, int]]]] = []
        for from_start, to_goal in tables:
            if deadline is not None and time.perf_counter() > deadline:
                raise Deadline
            by_sum: dict[int, list] = defaultdict(list)
            for c, ds in from_start.items():
                by_sum[ds + to_goal[c]].append((c, ds, to_goal[c]))
            self.buckets.append(by_sum)
        n = instance.num_agents
        self.bound: int | None = None
        self.horizons = [-1] * n
        self.makespan = -1
        self.top = 0            # the last variable used
        self.clauses = 0        # clauses given to the solver so far
        self.at: list[list[dict[Cell, int]]] = [[] for _ in range(n)]
        self.late: list[list[int]] = [[] for _ in range(n)]  # late[i][k]: late(i, shortest_i + k)
        self.moves: list[int] = []                           # real moves (not waits): fuel
        self._move: dict[tuple, int] = {}
        self._open: list[set[tuple[int, Cell]]] = [set() for _ in range(n)]  # (t, cell) pruned next
        self._agent_amo: dict[tuple[int, int], int] = {}      # (i, t) -> counter's prefix
        self._cell_amo: dict[tuple[Cell, int], int] = {}      # (cell, t) -> counter's prefix
        self._occupants: dict[tuple[Cell, int], list[tuple[int, int]]] = defaultdict(list)
        self._movers: dict[tuple[Cell, Cell, int], list[tuple[int, int]]] = defaultdict(list)
        self._counter: ITotalizer | None = None
        self._counted = [0] * n                               # late steps in the counter
        self._buffer: list[list[int]] = []

    def _var(self) -> int:
        self.top += 1
        return self.top

    def _add(self, clause: list[int]) -> None:
        self._buffer.append(clause)
        if len(self._buffer) >= 20_000:
            self._flush()

    def _flush(self) -> None:
        if self._buffer:
            self.solver.append_formula(self._buffer)
            self.clauses += len(self._buffer)
            self._buffer = []
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise Deadline

    def _one_more(self, groups: dict, key, lit: int) -> None:
        """At most one of the literals given for ``key``: a sequential counter, one at a time."""
        prefix = groups.get(key)
        if prefix is None:
            groups[key] = lit
            return
        new = self._var()
        self._add([-prefix, -lit])
        self._add([-lit, new])
        self._add([-prefix, new])
        groups[key] = new

    def horizons_of(self, bound: int) -> list[int]:
        """Each agent's horizon, the last step it may arrive, in the graph of ``bound``."""
        if self.objective == "soc":
            return [d + max(bound - r, 0) for d, r in zip(self.shortest, self.reserve)]
        return [bound] * self.instance.num_agents

    def grow(self, bound: int) -> None:
        """Extend the graph to ``bound`` (a ``delta`` for sum of costs, else a makespan)."""
        if self.bound is not None and bound < self.bound:
            raise ValueError(f"the graph only grows: {bound} < {self.bound}")
        horizons = self.horizons_of(bound)
        old_makespan, self.makespan = self.makespan, max(horizons, default=0)
        for i, horizon in enumerate(horizons):
            old, self.horizons[i] = self.horizons[i], horizon
            if horizon < self.shortest[i]:
                self._add([])  # the goal is farther than the bound: no plan at all
                continue
            self._extend_late(i)
            self._grow_agent(i, old, horizon, old_makespan)
            self._flush()
        if self.objective == "soc":
            self._count_late(bound)
        self.bound = bound
        self._flush()

    def _extend_late(self, i: int) -> None:
        late, first, at = self.late[i], self.shortest[i], self.at[i]
        while len(at) <= self.makespan:
            at.append({})
        while first + len(late) <= self.horizons[i]:
            late.append(self._var())

    def _grow_agent(self, i: int, old_h: int, new_h: int, old_m: int) -> None:
        goal, at, late, first = self.instance.goals[i], self.at[i], self.late[i], self.shortest[i]
        new_m = self.makespan
        new: dict[int, list[tuple[Cell, int]]] = defaultdict(list)  # t -> [(cell, d_goal)]
        for total in range(new_h + 1):
            for c, ds, dg in self.buckets[i].get(total, ()):
                if c == goal:
                    begin, end = (ds if old_h < 0 else old_m + 1), new_m
                else:
                    begin, end = (ds if total > old_h else old_h - dg + 1), new_h - dg
                for t in range(max(begin, ds), end + 1):
                    new[t].append((c, dg))
        for t in sorted(new):
            for c, dg in new[t]:
                self._position(i, c, t, dg)
        # The late chain on the new steps (on_goal(t) exists from `first` on).
        for k in range(max(old_h - first + 1, 0), len(late)):
            t, var = first + k, late[k]
            self._add([at[t][goal], var])                 # off goal -> late
            if k:
                self._add([-var, late[k - 1]])            # late at t -> late at t - 1
                self._add([-late[k - 1], -at[t - 1][goal], var])  # late -> off goal or late later
        # Moves out of every cell whose next layer gained cells (or that is new).
        changed = set()
        for t, cells in new.items():
            for c, _ in cells:
                if t < new_m:
                    changed.add((t, c))
                if t > 0:
                    changed.update((t - 1, a) for a in self.steps[c] if a in at[t - 1])
        # Cells with a pruned next cell: their way out (late at the horizon) moved on.
        changed.update(self._open[i])
        self._open[i] = set()
        beyond = late[-1]
        for t, a in sorted(changed):
            options = [b for b in self.steps[a] if b in at[t + 1]]
            lits = [self._move_var(i, a, b, t) for b in options]
            if len(options) < len(self.steps[a]):
                lits.append(beyond)  # a pruned next cell: the agent would arrive too late
                self._open[i].add((t, a))
            self._add([-at[t][a], *lits])
        if old_h < 0:
            self._add([at[0][self.instance.starts[i]]])

    def _position(self, i: int, c: Cell, t: int, dg: int) -> None:
        var = self.at[i][t][c] = self._var()
        self._one_more(self._agent_amo, (i, t), var)
        self._one_more(self._cell_amo, (c, t), var)
        if dg and t + dg > self.shortest[i]:  # off the goal with dg steps to go: late until then
            self._add([-var, self.late[i][t + dg - 1 - self.shortest[i]]])
        for gap in range(1, self.robust + 1):
            for s in (t - gap, t + gap):
                for j, other in self._occupants.get((c, s), ()):
                    if j != i:
                        self._add([-var, -other])
        self._occupants[(c, t)].append((i, var))

    def _move_var(self, i: int, a: Cell, b: Cell, t: int) -> int:
        move = self._move.get((i, a, b, t))
        if move is None:
            move = self._move[(i, a, b, t)] = self._var()
            self._add([-move, self.at[i][t][a]])
            self._add([-move, self.at[i][t + 1][b]])
            if a != b:
                self.moves.append(move)
                if self.robust == 0:  # with robust >= 1 a swap breaks the one-step gap
                    for j, back in self._movers.get((b, a, t), ()):
                        if j != i:
                            self._add([-move, -back])
                self._movers[(a, b, t)].append((i, move))
        return move

    def _count_late(self, delta: int) -> None:
        """Count the late steps made since the last call (an incremental totalizer)."""
        fresh = [var for late, old in zip(self.late, self._counted) for var in late[old:]]
        self._counted = [len(late) for late in self.late]
        if not fresh and self._counter is None:
            return
        if self._counter is None:
            self._counter = ITotalizer(lits=fresh, ubound=delta, top_id=self.top)
            added = self._counter.cnf.clauses
        else:
            before = len(self._counter.cnf.clauses)
            if fresh:
                self._counter.extend(lits=fresh, ubound=delta, top_id=self.top)
            if len(self._counter.rhs) <= delta:
                self._counter.increase(ubound=delta, top_id=max(self.top, self._counter.top_id))
            added = self._counter.cnf.clauses[before:]
        self.top = max(self.top, self._counter.top_id)
        for clause in added:
            self._add(list(clause))

    def assumptions(self, budget: int | None = None) -> list[int]:
        """Every agent arrived by its horizon and (sum of costs) at most ``lower + budget``."""
        lits = [-late[-1] for late in self.late if late]
        if budget is not None and self._counter is not None and budget < len(self._counter.rhs):
            lits.append(-self._counter.rhs[budget])
        return lits

    def plan(self, model: list[int]) -> Plan:
        """The plan of a satisfying assignment, each path without its trailing waits."""
        true = {lit for lit in model if lit > 0}
        return [trimmed([next(c for c, var in cells.items() if var in true) for cells in layers])
                for layers in self.at]

    def cost(self, model: list[int]) -> int:
        """The sum of costs of the model's plan (the late steps counted)."""
        true = {lit for lit in model if lit > 0}
        return self.lower + sum(var in true for late in self.late for var in late)


__all__ = ["Teg", "Deadline"]
