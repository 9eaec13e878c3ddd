"""Choose a solver by name and run it: the one entry point behind ``ozonav solve``.

>>> from ozonav.grid import Grid, Instance
>>> solve(Instance(Grid(3, 1), [(0, 0)], [(2, 0)]), solver="cbs-plain").sum_of_costs
2
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from ..errors import ArgumentValueError
from ..grid import Instance
from ..oscillations import remove_oscillations
from .result import Result

SOLVERS = ("portfolio", "cbs", "cbs-plain", "sat")
#: A larger k is almost surely a typo, and each conflict would add k constraints per branch.
MAX_ROBUST = 100


def solve(instance: Instance, *, solver: str = "portfolio", objective: str = "soc", robust: int = 0,
          time_limit: float | None = None, no_oscillations: bool = False,
          improvements: dict | None = None) -> Result:
    """Run one of :data:`SOLVERS` and, with ``no_oscillations``, clean its plan.

    ``"portfolio"`` (the default) races the optimal engines and keeps the first proof
    (:mod:`ozonav.solvers.portfolio`; for the makespan objective it is the SAT solver, the only
    engine that has it); ``result.stats["winner"]`` names the engine whose plan it is.
    ``"cbs"`` is the improved CBS (:mod:`ozonav.solvers.cbs_fast`); ``"cbs-plain"`` is the
    textbook version; ``"sat"`` the SAT solver (both objectives). With ``no_oscillations`` CBS
    and SAT prefer fewer moves among optimal plans and any oscillation left is replaced by waits
    (``stats["oscillations_removed"]``). ``improvements`` are the keyword flags of ``cbs_fast``.

    Raises :class:`~ozonav.errors.ArgumentValueError` (a ``ValueError``) for an unknown solver,
    an objective CBS does not have, a ``robust`` outside 0..:data:`MAX_ROBUST`, or a
    ``time_limit`` that is neither ``None`` nor 0 or more seconds.
    """
    if solver not in SOLVERS:
        raise ArgumentValueError(f"unknown solver {solver!r}: use one of {', '.join(SOLVERS)}")
    if objective != "soc" and solver == "portfolio":
        solver = "sat"  # the one engine that minimises the makespan
    if objective != "soc" and solver != "sat":
        raise ArgumentValueError(f"--objective {objective} needs --solver sat (CBS minimises the sum of costs)")
    if isinstance(robust, int) and not isinstance(robust, bool) and not 0 <= robust <= MAX_ROBUST:
        raise ArgumentValueError(f"--robust must be from 0 to {MAX_ROBUST}, not {robust} "
                         f"(k empty steps behind each robot; the thesis uses 1)")
    if time_limit is not None and not time_limit >= 0:  # NaN too: it would never stop
        raise ArgumentValueError(f"--time-limit must be 0 or more seconds, not {time_limit:g}")
    if solver == "portfolio":
        from .portfolio import portfolio
        result = portfolio(instance, robust=robust, time_limit=time_limit,
                           prefer_fewer_moves=no_oscillations)
    elif solver == "sat":
        from .sat import sat  # python-sat loads only when asked for
        result = sat(instance, objective=objective, robust=robust, time_limit=time_limit,
                     prefer_fewer_moves=no_oscillations)
    else:
        fn = _cbs(solver)
        extra = (improvements or {}) if solver == "cbs" else {}  # cbs_fast keyword flags
        result = fn(instance, robust=robust, time_limit=time_limit, prefer_fewer_moves=no_oscillations,
                    **extra)
    if no_oscillations and result.plan is not None:
        plan, removed = remove_oscillations(instance, result.plan, robust=robust)
        result = dataclasses.replace(result, plan=plan,
                                     stats={**result.stats, "oscillations_removed": removed})
    return result


def _cbs(solver: str) -> Callable[..., Result]:
    if solver == "cbs":
        from .cbs_fast import cbs_fast
        return cbs_fast
    from .cbs import cbs
    return cbs


__all__ = ["SOLVERS", "MAX_ROBUST", "solve"]
