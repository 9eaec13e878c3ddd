"""Closed-loop execution: re-time a plan at each step boundary from where the robots are seen.

ESO-Nav is open loop: the lines run on the wall clock, and a robot that falls behind loses its line
or meets a robot released on time. The :class:`Controller` closes the loop on *plans and time*, not
on pictures: at each step boundary ``T`` it compares each robot's seen *progress* (moves of its
path completed, a float: ``2.5`` is half way through its third move) with the plan, and inserts a
wait at ``T`` for a robot whose next move it may not release yet. The display then draws the
re-timed plan's remaining part with the chosen version's own rules, so a held robot is drawn as a
planned wait of that version. A move ``k`` of robot ``i`` is released at ``T`` when

* *pacing*: the robot has completed at least ``k - lead`` moves (its line head never runs more than
  ``1 + lead`` moves ahead of it), and
* *dependencies*: for every type-2 edge ``(j, m) -> (i, k)`` of the action dependency graph
  (:mod:`ozonav.execution`, Hönig et al. 2019) robot ``j``'s move ``m`` (leaving the cell ``i``
  enters) was released at least ``keep`` boundaries before (``keep`` defaults to the plan's
  smallest gap, so a k-robust plan stays k-robust; with ``keep=0`` in the same boundary, robots
  following as planned) and ``j`` is seen ``leave`` of the way out of that cell (a move released
  at ``T`` itself needs ``j`` within ``1 - leave`` of its start).

Robots that rotate along a cycle of cells in one step (``swap``) wait for each other in a cycle of
the graph: such a cycle's moves are released together, all or none. A display that looks ahead
needs each boundary decided ``early`` steps before it; the thresholds above are then lowered by it.

Every robot keeps its plan's cell order (a hold shifts the rest of its path by one step), and the
re-timed plan is valid whenever the robots drive it as shown. A robot not seen for ``lost_after``
boundaries, or seen off its path, is *lost*: it and exactly the robots whose moves depend on it
(transitively) hold, the others go on; :attr:`Controller.lost` says which robot and where. When it
is seen on its path again it resumes from there. This module is algorithms level (no display).

>>> plan = [[(0, 0), (1, 0), (2, 0)], [(1, 1), (1, 1), (1, 0), (1, 1)]]
>>> c = Controller(plan)
>>> c.step([0.0, 0.0]).released          # T=0: robot 1 moves, robot 2 waits as planned
(0,)
>>> c.step([0.3, 0.0]).held              # T=1: robot 1 is slow: it and robot 2 (entering (1, 0)) wait
((0, 'pacing'), (1, 'waits for robot 1 to leave (1, 0)'))
>>> c.plan
[[(0, 0), (1, 0), (1, 0), (2, 0)], [(1, 1), (1, 1), (1, 1), (1, 0), (1, 1)]]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import arguments
from .errors import ArgumentValueError, PlanShapeError
from .execution import ActionGraph, ActionId, action_graph
from .pacing import progress_along
from .plan import trimmed
from .types import Cell, Plan


@dataclass(frozen=True)
class Lost:
    """A robot not seen (or seen off its path) since boundary ``since``; last seen in ``cell``."""

    agent: int
    cell: Cell
    since: int
    why: str

    def __str__(self) -> str:
        return f"robot {self.agent + 1} lost near {self.cell} since step {self.since}: {self.why}"


@dataclass(frozen=True)
class Decision:
    """What the controller decided at boundary ``boundary``: moves released, robots held (and why)."""

    boundary: int
    released: tuple[int, ...]
    held: tuple[tuple[int, str], ...]
    lost: tuple[Lost, ...]


def min_gap(graph: ActionGraph) -> int:
    """The smallest number of steps between a robot leaving a cell and another entering it (0: following)."""
    gaps = [graph.actions[j][ell].t - graph.actions[i][k].t for (i, k), (j, ell) in graph.edges]
    return min(gaps, default=0)


class Controller:
    """Re-times ``plan`` step by step from the robots' seen progress (see the module doc).

    ``lead`` and ``leave`` are fractions of a move; ``lost_after`` a number of boundaries; ``keep``
    the boundaries between a release and a dependant's release (default: :func:`min_gap`). ``early``
    (steps): each boundary is decided that long before it (the display's look-ahead,
    :func:`ozonav.display.retime.lookahead_steps`), so the pacing and leaving thresholds are
    lowered by it: a robot on time is ``early`` moves short of where it will be at the boundary.
    """

    def __init__(self, plan: Plan, *, lead: float = 0.25, leave: float = 0.75, lost_after: int = 2,
                 keep: int | None = None, graph: ActionGraph | None = None, early: float = 0.0):
        if not 0 <= early <= 4:
            raise ArgumentValueError(f"early must be in [0, 4] steps, not {early}")
        if not 0 <= lead <= 1 or not 0 < leave <= 1:
            raise ArgumentValueError(f"lead must be in [0, 1] and leave in (0, 1], not {lead} and {leave}")
        if lost_after < 1:
            raise ArgumentValueError(f"lost_after must be at least 1 boundary, not {lost_after}")
        self.paths = [trimmed(p) for p in arguments.plan(plan, PlanShapeError)]
        self.graph = graph if graph is not None else action_graph(self.paths, cycles=True)
        # robots rotating in one step wait for each other in a cycle: each cycle's moves go together
        import networkx as nx
        self.group_of: dict[ActionId, frozenset[ActionId]] = {}
        for group in nx.strongly_connected_components(self.graph.graph()):
            if len(group) > 1:
                for a in group:
                    self.group_of[a] = frozenset(group)
        self.lead, self.leave, self.lost_after, self.early = lead, leave, lost_after, early
        self.keep = min_gap(self.graph) if keep is None else keep
        n = len(self.paths)
        self.preds: dict[ActionId, list[ActionId]] = {}
        for before, after in self.graph.edges:
            self.preds.setdefault(after, []).append(before)
        # move_of[i][u]: the action index of agent i's step u -> u + 1 of its plan (None: a wait)
        self.move_of: list[list[int | None]] = []
        for path in self.paths:
            k, moves = 0, []
            for u in range(len(path) - 1):
                moves.append(k if path[u] != path[u + 1] else None)
                k += path[u] != path[u + 1]
            self.move_of.append(moves)
        self.boundary = 0
        self.delay = [0] * n                          # waits inserted per agent
        self.released: list[list[int]] = [[] for _ in range(n)]   # boundary of each released move
        self.executed: list[list[Cell]] = [[p[0]] for p in self.paths]
        self.progress = [0.0] * n
        self.last_seen = [0] * n
        self.off_path = [False] * n
        self.decisions: list[Decision] = []

    # -- observations -----------------------------------------------------------------------------
    def points(self, agent: int) -> list[Cell]:
        """The cells agent ``agent`` passes: its start, then the target of each move."""
        return [self.graph.starts[agent]] + [a.target for a in self.graph.actions[agent]]

    def progress_of(self, agent: int, x: float, y: float, *, off_path: float = 0.45) -> float | None:
        """Progress of a robot seen at ``(x, y)`` (in tiles, cell ``(0, 0)`` centred on ``(0.5, 0.5)``).

        Searched near the robot's last progress; ``None`` when it is further than ``off_path``
        tiles from its path there (off its line).
        """
        return progress_along(self.points(agent), self.progress[agent], x, y, off_path=off_path)

    def _observe(self, seen) -> None:
        for i, s in enumerate(seen):
            self.off_path[i] = s == "off"
            if s is None or s == "off":
                continue
            self.progress[i] = min(max(self.progress[i], float(s)), len(self.graph.actions[i]))
            self.last_seen[i] = self.boundary

    @property
    def lost(self) -> tuple[Lost, ...]:
        """The robots lost now, with the cell where they were last seen on their path."""
        out = []
        for i in range(len(self.paths)):
            unseen = self.boundary - self.last_seen[i]
            if self.off_path[i] or unseen >= self.lost_after:
                cell = self.points(i)[int(round(self.progress[i]))]
                why = "seen off its line" if self.off_path[i] else f"not seen for {unseen} steps"
                out.append(Lost(i, cell, self.last_seen[i], why))
        return tuple(out)

    # -- decisions --------------------------------------------------------------------------------
    def _next_move(self, i: int) -> int | None:
        u = self.boundary - self.delay[i]
        return self.move_of[i][u] if u < len(self.move_of[i]) else None

    def _blocker(self, i: int, k: int, ready: set[int], lost: set[int]) -> str | None:
        """Why move ``k`` of robot ``i`` may not go now (None: it may); ``ready``: robots going now."""
        if i in lost:
            return "lost"
        if self.progress[i] < k - self.lead - self.early - 1e-9:
            return "pacing"
        T = self.boundary
        for j, m in self.preds.get((i, k), ()):
            rel = self.released[j]
            if m < len(rel):
                since = T - rel[m]
            elif m == len(rel) and j in ready:
                since = 0
            else:
                since = None
            together = (j, m) in self.group_of.get((i, k), ())      # in one cycle: no keep
            if since is None or (since < self.keep and not together) or self.progress[j] < m + min(since, 1) - (1 - self.leave) - self.early - 1e-9:
                return f"waits for robot {j + 1} to leave {self.graph.actions[j][m].source}"
        return None

    def step(self, seen) -> Decision:
        """Decide boundary ``T`` (then ``T + 1``) from ``seen[i]``: progress, ``None`` (not seen) or ``"off"``."""
        if len(seen) != len(self.paths):
            raise ArgumentValueError(f"seen has {len(seen)} entries for {len(self.paths)} robots")
        self._observe(seen)
        lost = self.lost
        lost_ids = {x.agent for x in lost}
        moving = {i: k for i in range(len(self.paths)) if (k := self._next_move(i)) is not None}
        ready: set[int] = set()
        grew = True
        while grew:                         # a move may follow one released in this same boundary
            grew = False
            for i, k in moving.items():
                if i in ready:
                    continue
                group = self.group_of.get((i, k))
                if group is None:
                    if self._blocker(i, k, ready, lost_ids) is None:
                        ready.add(i)
                        grew = True
                    continue
                # a cycle: all of its moves now, or none (each needs the next robot to go too)
                agents = {j for j, _ in group}
                if (all(moving.get(j) == m for j, m in group)
                        and all(self._blocker(j, m, ready | agents, lost_ids) is None for j, m in group)):
                    ready |= agents
                    grew = True
        held = tuple((i, self._blocker(i, k, ready, lost_ids)) for i, k in sorted(moving.items()) if i not in ready)
        for i in moving:
            if i in ready:
                self.released[i].append(self.boundary)
            else:
                self.delay[i] += 1
        self.boundary += 1
        for i in range(len(self.paths)):
            self.executed[i].append(self.cell_at(i, self.boundary))
        decision = Decision(self.boundary - 1, tuple(sorted(ready)), held, lost)
        self.decisions.append(decision)
        return decision

    def cell_at(self, i: int, t: int) -> Cell:
        """Agent ``i``'s cell at time ``t`` of the re-timed plan."""
        if t <= self.boundary:
            if t < len(self.executed[i]):
                return self.executed[i][t]
        path = self.paths[i]
        return path[min(max(t - self.delay[i], 0), len(path) - 1)]

    @property
    def plan(self) -> Plan:
        """The re-timed plan: what was shown up to the current boundary, then the rest shifted."""
        return [trimmed(self.executed[i][:self.boundary + 1]
                        + [self.cell_at(i, t) for t in range(self.boundary + 1, len(path) + self.delay[i])])
                for i, path in enumerate(self.paths)]

    @property
    def finished(self) -> bool:
        """Whether every robot's plan has been released to its end."""
        return all(self.boundary - self.delay[i] >= len(p) - 1 for i, p in enumerate(self.paths))

    def head(self, i: int, t: float) -> float:
        """Where agent ``i``'s line head is at time ``t`` (in steps, before the current boundary), in moves."""
        T = math.floor(t)
        done = sum(b < T for b in self.released[i])
        return done + min(t - T, 1.0) if T in self.released[i] else float(done)


__all__ = ["Controller", "Decision", "Lost", "min_gap"]
