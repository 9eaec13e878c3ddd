"""OzoNav: multi-agent path finding for teaching, displayed to Ozobot Evo robots (ESO-Nav).

The core names are here; the rest lives in its module::

    from ozonav import Instance, read_plan, sum_of_costs
    from ozonav import maps
    from ozonav.solvers.cbs import cbs
    from ozonav.validate import check_plan

The names load on first use (PEP 562), so ``ozonav --help`` does not pay for the grid model.
"""

from __future__ import annotations

import importlib

#: Each core name and the module it comes from.
_HOME = {
    "ConfigError": "errors", "InstanceError": "errors", "InvalidPlanError": "errors",
    "MapFormatError": "errors", "OzonavError": "errors", "PlanError": "errors",
    "Grid": "grid", "Instance": "grid",
    "fuel": "plan", "makespan": "plan", "read_plan": "plan", "sum_of_costs": "plan", "write_plan": "plan",
    "Cell": "types", "Path": "types", "Plan": "types",
}

__all__ = sorted(_HOME)
__version__ = "0.1.0"


def __getattr__(name: str):
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'ozonav' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{home}", __name__), name)
    globals()[name] = value  # looked up once
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOME))
