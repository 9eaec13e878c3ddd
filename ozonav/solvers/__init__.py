"""Optimal MAPF solvers: Conflict-Based Search, SAT, and exhaustive joint-state search.

Each solver takes an :class:`~ozonav.grid.Instance` and returns a :class:`Result`. The default,
:func:`solve`, races the optimal engines (:mod:`ozonav.solvers.portfolio`); one engine by name::

    from ozonav.solvers import solve
    solve(instance)                   # the portfolio: result.stats["winner"] names the engine
    solve(instance, solver="sat")     # one engine: "cbs_fast", "cbs" or "sat"
    from ozonav.solvers.cbs import cbs
    from ozonav.solvers.joint import joint_optimum, prove_unsolvable

Solver modules are imported on use, so importing this package stays cheap (python-sat loads only
with the SAT solver).
"""

from __future__ import annotations

from .result import Result, Status
# Bound here, after the submodule of the same name is imported, so that the package's ``solve`` is
# always the function (a lazy import inside a wrapper let the module replace it).
from .solve import solve


__all__ = ["Result", "Status", "solve"]
