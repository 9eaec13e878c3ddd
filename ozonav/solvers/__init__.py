"""Optimal MAPF solvers: Conflict-Based Search, SAT, and exhaustive joint-state search.

Each solver takes an :class:`~ozonav.grid.Instance` and returns a :class:`Result`::

    from ozonav.solvers.cbs import cbs
    from ozonav.solvers.joint import joint_optimum, prove_unsolvable

Solver modules are imported on use, so importing this package stays cheap (python-sat loads only
with the SAT solver).
"""

from __future__ import annotations

from .result import Result, Status

__all__ = ["Result", "Status"]
