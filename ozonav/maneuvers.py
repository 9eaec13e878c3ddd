"""Maneuvers of a plan that are hard for robots (thesis Table 5.2), and the predicates behind them.

A path is read as a sequence of :class:`Visit` s: maximal runs of one cell, with the direction the
agent came from and the one it leaves in. One predicate per idea, shared with the display (which
shows a U-turn Color Code exactly where :func:`is_uturn_wait` holds, a guiding line where
:func:`is_wait_on_turn` holds):

- *turn*: the direction changes by 90 degrees without a wait;
- *U-turn wait*: the agent waits, then leaves the way it came (the display flashes the U-turn code);
- *wait on a turn*: the agent waits where its incoming and outgoing directions differ by 90 degrees;
- *oscillation*: A -> B -> A without a wait (no robot can reverse that fast);
- *following move*: entering a cell another agent left at the previous step.

>>> plan = [[(0, 0), (1, 0), (1, 1), (1, 1), (1, 0)], [(2, 0), (2, 0), (1, 0), (0, 0)]]
>>> report = maneuver_report(plan)
>>> report.total.turns, report.total.color_codes, report.agents[1].following
(1, 1, 1)
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from .plan import cost, position, trimmed
from .types import Cell, Path, Plan

Direction = tuple[int, int]


@dataclass(frozen=True)
class Visit:
    """One stay of an agent on a cell: it is there from ``arrive`` to ``leave`` (plan steps).

    ``came`` is the direction of the move into the cell (None at the start), ``goes`` the
    direction of the move out of it (None for the last visit, where the agent stays).
    """

    cell: Cell
    arrive: int
    leave: int | None
    came: Direction | None
    goes: Direction | None

    @property
    def waits(self) -> bool:
        """Whether the agent stays at least one step before moving on (not for the last visit)."""
        return self.leave is not None and self.leave > self.arrive

    @property
    def is_first(self) -> bool:
        return self.came is None

    @property
    def is_last(self) -> bool:
        return self.goes is None


def direction(a: Cell, b: Cell) -> Direction:
    """The unit step from ``a`` to ``b`` ((0, 0) for a wait)."""
    return (b[0] - a[0], b[1] - a[1])


def visits(path: Path) -> tuple[Visit, ...]:
    """The visits of a path (waits at the goal after its cost are dropped).

    >>> [(v.cell, v.arrive, v.leave) for v in visits([(0, 0), (0, 0), (1, 0), (1, 0)])]
    [((0, 0), 0, 1), ((1, 0), 2, None)]
    """
    path = trimmed(path)
    runs: list[tuple[Cell, int, int]] = []
    for t, cell in enumerate(path):
        if runs and runs[-1][0] == cell:
            runs[-1] = (cell, runs[-1][1], t)
        else:
            runs.append((cell, t, t))
    result = []
    for i, (cell, arrive, last) in enumerate(runs):
        came = direction(runs[i - 1][0], cell) if i > 0 else None
        goes = direction(cell, runs[i + 1][0]) if i + 1 < len(runs) else None
        result.append(Visit(cell, arrive, last if goes is not None else None, came, goes))
    return tuple(result)


def is_perpendicular(a: Direction | None, b: Direction | None) -> bool:
    return a is not None and b is not None and a[0] * b[0] + a[1] * b[1] == 0


def is_reverse(a: Direction | None, b: Direction | None) -> bool:
    return a is not None and b is not None and a == (-b[0], -b[1])


def is_turn(visit: Visit) -> bool:
    """A 90-degree turn made without waiting (thesis Table 5.2 "Turns")."""
    return not visit.waits and is_perpendicular(visit.came, visit.goes)


def is_uturn_wait(visit: Visit) -> bool:
    """The agent waits and then leaves the way it came: the display shows the U-turn Color Code."""
    return visit.waits and is_reverse(visit.came, visit.goes)


def is_wait_on_turn(visit: Visit) -> bool:
    """The agent waits where it turns by 90 degrees (thesis "wait on a turn", WoT)."""
    return visit.waits and is_perpendicular(visit.came, visit.goes)


def is_oscillation(visit: Visit) -> bool:
    """A -> B -> A with no wait on B (thesis 4.3.3)."""
    return not visit.waits and is_reverse(visit.came, visit.goes)


def following_moves(plan: Plan, agent: int) -> int:
    """How often ``agent`` enters a cell that another agent left at the previous step."""
    path = plan[agent]
    count = 0
    for t in range(cost(path)):
        here, there = position(path, t), position(path, t + 1)
        if here == there:
            continue
        if any(position(other, t) == there and position(other, t + 1) != there
               for j, other in enumerate(plan) if j != agent):
            count += 1
    return count


@dataclass(frozen=True)
class Counts:
    """Maneuver counts of one agent or of a whole plan."""

    turns: int
    color_codes: int
    waits_on_turn: int
    oscillations: int
    following: int
    makespan: int
    sum_of_costs: int

    def to_json(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class ManeuverReport:
    """The plan's totals and the counts per agent (for one agent, makespan = SoC = its cost)."""

    total: Counts
    agents: tuple[Counts, ...]

    def to_json(self) -> dict:
        return {"total": self.total.to_json(), "agents": [a.to_json() for a in self.agents]}


def agent_counts(plan: Plan, agent: int) -> Counts:
    """The maneuver counts of one agent of ``plan``."""
    vs = visits(plan[agent])
    c = cost(plan[agent])
    return Counts(turns=sum(map(is_turn, vs)), color_codes=sum(map(is_uturn_wait, vs)),
                  waits_on_turn=sum(map(is_wait_on_turn, vs)), oscillations=sum(map(is_oscillation, vs)),
                  following=following_moves(plan, agent), makespan=c, sum_of_costs=c)


def maneuver_report(plan: Plan) -> ManeuverReport:
    """Per agent and in total: turns, U-turn codes, waits on a turn, oscillations, following moves,
    makespan and sum of costs."""
    agents = tuple(agent_counts(plan, i) for i in range(len(plan)))
    total = Counts(*(sum(getattr(a, k) for a in agents) for k in ("turns", "color_codes", "waits_on_turn",
                                                                     "oscillations", "following")),
                   makespan=max((a.makespan for a in agents), default=0),
                   sum_of_costs=sum(a.sum_of_costs for a in agents))
    return ManeuverReport(total, agents)


__all__ = ["Visit", "visits", "direction", "is_perpendicular", "is_reverse", "is_turn", "is_uturn_wait",
           "is_wait_on_turn", "is_oscillation", "following_moves", "Counts", "ManeuverReport",
           "agent_counts", "maneuver_report"]
