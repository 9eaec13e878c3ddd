"""Choose a solver by name and run it: :func:`solve`, the one entry point behind ``ozonav solve``.

The package exports it (``from ozonav.solvers import solve``); this module is named for what it
does so that no module shares the function's name.

>>> from ozonav.grid import Grid, Instance
>>> solve(Instance(Grid(3, 1), [(0, 0)], [(2, 0)]), solver="cbs").sum_of_costs
2
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from .. import arguments
from ..arguments import MAX_ROBUST
from ..errors import ArgumentValueError
from ..grid import Instance
from ..oscillations import remove_oscillations
from .result import Result

#: Engine names as the engines report them in ``Result.solver`` (and as benchmarks label them).
SOLVERS = ("portfolio", "cbs_fast", "cbs", "sat", "eecbs", "lacam")


def solve(instance: Instance, *, solver: str = "portfolio", objective: str = "soc", robust: int = 0,
          time_limit: float | None = None, no_oscillations: bool = False,
          improvements: dict | None = None, anytime: bool = False) -> Result:
    """Run one of :data:`SOLVERS` and, with ``no_oscillations``, clean its plan.

    ``"portfolio"`` (the default) races the optimal engines and keeps the first proof
    (:mod:`ozonav.solvers.portfolio`; for the makespan objective it is the SAT solver, the only
    engine that has it); ``result.stats["winner"]`` names the engine whose plan it is.
    ``"cbs_fast"`` is the improved CBS (:mod:`ozonav.solvers.cbs_fast`); ``"cbs"`` is the
    textbook version (:mod:`ozonav.solvers.cbs`); ``"sat"`` the SAT solver (both objectives). With ``no_oscillations`` CBS
    and SAT prefer fewer moves among optimal plans and any oscillation left is replaced by waits
    (``stats["oscillations_removed"]``). ``improvements`` are the keyword flags of ``cbs_fast``, for
    ``"cbs_fast"`` and for the portfolio's improved-CBS runs. ``"eecbs"`` (cost at most 1.2 x the
    optimum, :mod:`ozonav.solvers.eecbs`) and ``"lacam"`` (LaCAM, complete,
    :mod:`ozonav.solvers.lacam`) are the engines for many agents; they plan with ``robust=0`` only.
    ``"lacam"`` returns its first plan unless ``anytime`` asks it to keep improving it (LaCAM*)
    until it is proven optimal or ``time_limit`` is over: without a limit that search can be long.

    Raises :class:`~ozonav.errors.ArgumentValueError` (a ``ValueError``) for an unknown solver,
    an objective CBS does not have, ``anytime`` for an engine other than ``"lacam"``,
    ``improvements`` for an engine that has none (``"cbs"``,
    ``"sat"``, the makespan), a ``robust`` outside 0..:data:`MAX_ROBUST`, or a ``time_limit``
    that is neither ``None`` nor 0 or more seconds.
    """
    arguments.instance(instance)
    if solver not in SOLVERS:
        raise ArgumentValueError(f"unknown solver {solver!r}: use one of {', '.join(SOLVERS)}")
    arguments.choice(objective, "objective", ("soc", "makespan"))
    if objective != "soc" and solver == "portfolio":
        solver = "sat"  # the one engine that minimises the makespan
    if objective != "soc" and solver != "sat":
        raise ArgumentValueError(f"objective {objective!r} needs solver 'sat' (CBS minimises the sum of costs)")
    if improvements and solver not in ("cbs_fast", "portfolio"):
        ran = f"solver {solver!r}" + (f" (the {objective} objective)" if objective != "soc" else "")
        names = ", ".join(sorted(improvements))
        raise ArgumentValueError(f"{names}: {'a switch' if len(improvements) == 1 else 'switches'} of improved "
                                 f"CBS (cbs_fast), which {ran} does not run")
    if anytime and solver != "lacam":
        raise ArgumentValueError(f"anytime: a switch of lacam, not of solver {solver!r} (the optimal engines "
                                 "prove their first plan optimal; eecbs returns one within its bound)")
    robust = arguments.robust(robust)
    time_limit = arguments.seconds(time_limit, "time_limit")
    if solver == "portfolio":
        from .portfolio import portfolio
        result = portfolio(instance, robust=robust, time_limit=time_limit,
                           prefer_fewer_moves=no_oscillations, improvements=improvements)
    elif solver == "sat":
        from .sat import sat  # python-sat loads only when asked for
        result = sat(instance, objective=objective, robust=robust, time_limit=time_limit,
                     prefer_fewer_moves=no_oscillations)
    elif solver == "eecbs":
        from .eecbs import eecbs  # the engines at scale: bounded suboptimal ...
        result = eecbs(instance, robust=robust, time_limit=time_limit)
    elif solver == "lacam":
        from .lacam import lacam  # ... and complete (anytime when asked)
        result = lacam(instance, robust=robust, time_limit=time_limit, anytime=anytime)
    else:
        fn = _cbs(solver)
        result = fn(instance, robust=robust, time_limit=time_limit, prefer_fewer_moves=no_oscillations,
                    **(improvements or {}))  # only cbs_fast has them (checked above)
    if no_oscillations and result.plan is not None:
        plan, removed = remove_oscillations(instance, result.plan, robust=robust)
        result = dataclasses.replace(result, plan=plan,
                                     stats={**result.stats, "oscillations_removed": removed})
    return result


def _cbs(solver: str) -> Callable[..., Result]:
    if solver == "cbs_fast":
        from .cbs_fast import cbs_fast
        return cbs_fast
    from .cbs import cbs
    return cbs


__all__ = ["SOLVERS", "MAX_ROBUST", "solve"]
