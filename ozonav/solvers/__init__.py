"""Optimal MAPF solvers: Conflict-Based Search, SAT, and exhaustive joint-state search.

Each solver takes an :class:`~ozonav.grid.Instance` and returns a :class:`Result`. The default,
:func:`solve`, races the optimal engines (:mod:`ozonav.solvers.portfolio`); one engine by name::

    from ozonav.solvers import solve
    solve(instance)                   # the portfolio: result.stats["winner"] names the engine
    solve(instance, solver="sat")     # one engine: "cbs_fast", "cbs" or "sat" (SOLVERS)
    from ozonav.solvers.cbs import cbs
    from ozonav.solvers.joint import joint_optimum, prove_unsolvable

Solver modules are imported on use, so importing this package stays cheap (python-sat loads only
with the SAT solver).
"""

from __future__ import annotations

from .by_name import SOLVERS, solve
from .result import Result, Status


__all__ = ["SOLVERS", "Result", "Status", "solve"]
