"""The answer of every solver: a :class:`Result` with a status, the plan and statistics.

>>> r = Result(Status.SOLVED, [[(0, 0), (1, 0)], [(2, 0)]], solver="cbs", objective="soc",
...            runtime_s=0.01, stats={"expanded": 1})
>>> r.sum_of_costs, r.makespan, r.fuel, r.solved
(1, 1, 1, True)
>>> r.to_json()["paths"]
[[[0, 0], [1, 0]], [[2, 0]]]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from ..plan import fuel, makespan, plan_to_json, sum_of_costs
from ..types import Plan


class Status(str, Enum):
    """How a search ended: a plan, a proof that none exists, or a time/node limit."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    LIMIT = "limit"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class Result:
    """What a solver returns.

    Parameters
    ----------
    status
        :class:`Status` (a plain string ``"solved"``, ``"unsolvable"`` or ``"limit"`` is accepted).
    plan
        One path per agent when solved, else ``None``.
    objective
        What the plan minimises: ``"soc"`` (sum of costs) or ``"makespan"``.
    stats
        Solver counters (nodes generated/expanded, conflicts, clauses...), all JSON numbers.
    reason
        Why the instance is unsolvable, or which limit stopped the search.
    tree
        The search tree when the solver was asked to record it (CBS: ``TreeNode`` values).

    The metrics are properties computed from the plan, so they are never stale.
    """

    status: Status
    plan: Plan | None
    solver: str
    objective: str
    runtime_s: float
    stats: dict[str, Any] = field(default_factory=dict)
    reason: str = ""
    tree: tuple | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status(self.status))
        if self.plan is not None:
            object.__setattr__(self, "plan", [list(p) for p in self.plan])
        object.__setattr__(self, "stats", dict(self.stats))

    @property
    def solved(self) -> bool:
        return self.status is Status.SOLVED

    @property
    def sum_of_costs(self) -> int | None:
        return None if self.plan is None else sum_of_costs(self.plan)

    @property
    def makespan(self) -> int | None:
        return None if self.plan is None else makespan(self.plan)

    @property
    def fuel(self) -> int | None:
        """Moves made by all agents (waits are free)."""
        return None if self.plan is None else fuel(self.plan)

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready object; ``paths`` has the plan-file shape (``None`` without a plan)."""
        return {
            "status": self.status.value,
            "solver": self.solver,
            "objective": self.objective,
            "sum_of_costs": self.sum_of_costs,
            "makespan": self.makespan,
            "fuel": self.fuel,
            "runtime_s": round(self.runtime_s, 6),
            "paths": None if self.plan is None else plan_to_json(self.plan)["paths"],
            "stats": dict(self.stats),
            "reason": self.reason,
        }


__all__ = ["Status", "Result"]
