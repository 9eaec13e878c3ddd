"""Checker of notebook 06's k-robust exercise: a validity check written by the student."""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

from ..grid import Grid, Instance
from ..validate import plan_findings
from ._common import Verdict, SEED, _call, _verdict, random_instance, random_plan
from ._guard import CONFLICTS

SIGNATURE = "is_k_robust(plan, k)"


#: Plans made for two classic mistakes, with their k: an agent that "vanishes" once its path ends
#: (agent 2 walks onto agent 1's goal after agent 1 has arrived: not robust), and a window that
#: reads ``path[t - k]`` with a negative index, i.e. the path's end (agent 1 enters at t=1 the cell
#: agent 2 ends on much later: 2-robust).
CRAFTED = (
    (Grid(3, 2), [[(0, 0), (1, 0)], [(2, 1), (2, 1), (2, 0), (1, 0), (0, 0)]], 1),
    (Grid(3, 2), [[(0, 0), (1, 0), (2, 0)], [(2, 1), (1, 1), (1, 1), (1, 1), (1, 0)]], 2),
)


def robust_cases(seed: int = SEED + 12, count: int = 120) -> list:
    """Seeded plans with ``k``: the :data:`CRAFTED` ones, random walks (mostly invalid) and solver
    plans (valid, some k-robust)."""
    from ..solvers.cbs import cbs
    rng = np.random.default_rng(seed)
    cases = [(Instance(grid, [p[0] for p in plan], [p[-1] for p in plan]), plan, k) for grid, plan, k in CRAFTED]
    while len(cases) < count:
        k = int(rng.integers(1, 3))
        if rng.random() < 0.6:
            grid = Grid(int(rng.integers(3, 5)), int(rng.integers(2, 4)))
            plan = random_plan(rng, grid, int(rng.integers(2, 4)), int(rng.integers(2, 7)))
            if rng.random() < 0.5:      # unequal lengths: an agent that has arrived stays on its goal
                plan = [p[: int(rng.integers(1, len(p) + 1))] for p in plan]
            ends = [p[-1] for p in plan]
            if len(set(ends)) < len(ends):
                continue
            instance = Instance(grid, [p[0] for p in plan], ends)
        else:
            instance = random_instance(rng, 4, 3, int(rng.integers(2, 4)), walls=0.0)
            result = cbs(instance, robust=int(rng.integers(0, 3)), node_limit=300)
            if not result.solved:
                continue
            plan = result.plan
        cases.append((instance, plan, k))
    return cases


@functools.lru_cache(maxsize=2)
def _default_cases() -> tuple:
    return tuple(robust_cases())


def check_k_robust(is_k_robust: Callable, *, cases: list | None = None) -> Verdict:
    """``is_k_robust(plan, k)``: whether no two agents collide (vertex, swap) and no agent enters a
    cell another agent occupied in the last ``k`` steps; compared with :func:`ozonav.validate.plan_findings`."""
    cases = _default_cases() if cases is None else cases
    for instance, plan, k in cases:
        findings = plan_findings(instance, plan, robust=k)
        expected = not findings
        ok, got = _call(is_k_robust, [list(p) for p in plan], k, seconds=5, forbid=CONFLICTS,
                        cause=f"on plan {plan}, k={k}: " "a loop that never reaches its end (an index never increased, or no bound).")
        if not ok:
            return _verdict(False, got, f"call it like {SIGNATURE}; return True or False.")
        if not isinstance(got, (bool, np.bool_)):
            return _verdict(False, f"is_k_robust returned {got!r}, not True or False.")
        if bool(got) != expected:
            paths = "; ".join(f"agent {i}: {p}" for i, p in enumerate(plan, start=1))
            if expected:
                return _verdict(False, f"with k={k} the plan [{paths}] is k-robust, you said it is not.",
                                "waiting on a cell is not entering it, and the window is the k steps before t "
                                "(t - k .. t - 1), not more; for t < k it starts at 0 (path[-1] is the path's end).")
            rule = findings[0]
            hint = {"vertex": "two agents arriving on one cell at the same time is a (vertex) conflict too.",
                    "robust": "look back k steps: t - 1, ..., t - k (never a negative index: path[-1] is the end); "
                              "an agent that has arrived stays on its goal."
                    }.get(rule.kind, "a swap is also a robustness violation: the cell was just occupied.")
            if rule.time is not None and any(rule.time >= len(plan[a]) for a in rule.agents):
                hint = ("an agent that has arrived stays on its goal, it does not vanish: after its path ends it "
                        "is still at path[-1] (ozonav.plan.position(path, t)).")
            return _verdict(False, f"with k={k} the plan [{paths}] is not k-robust ({rule}), you said it is.", hint)
    return _verdict(True, f"your check agrees with ozonav.validate on {len(cases)} plans "
                    f"({sum(1 for i, p, k in cases if not plan_findings(i, p, robust=k))} of them k-robust).")


__all__ = ["check_k_robust", "robust_cases"]
