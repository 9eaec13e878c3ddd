"""Checker of notebook 06's k-robust exercise: a validity check written by the student."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..grid import Grid, Instance
from ..validate import plan_findings
from ._common import Verdict, SEED, _call, _verdict, random_instance, random_plan

SIGNATURE = "is_k_robust(plan, k)"


def robust_cases(seed: int = SEED + 12, count: int = 120) -> list:
    """Seeded plans with ``k``: random walks (mostly invalid) and solver plans (valid, some k-robust)."""
    from ..solvers.cbs import cbs
    rng = np.random.default_rng(seed)
    cases = []
    while len(cases) < count:
        k = int(rng.integers(1, 3))
        if rng.random() < 0.6:
            grid = Grid(int(rng.integers(3, 5)), int(rng.integers(2, 4)))
            plan = random_plan(rng, grid, int(rng.integers(2, 4)), int(rng.integers(2, 7)))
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


def check_k_robust(is_k_robust: Callable, *, cases: list | None = None) -> Verdict:
    """``is_k_robust(plan, k)``: whether no two agents collide (vertex, swap) and no agent enters a
    cell another agent occupied in the last ``k`` steps; compared with :func:`ozonav.validate.plan_findings`."""
    cases = robust_cases() if cases is None else cases
    for instance, plan, k in cases:
        findings = plan_findings(instance, plan, robust=k)
        expected = not findings
        ok, got = _call(is_k_robust, [list(p) for p in plan], k)
        if not ok:
            return _verdict(False, got, f"call it like {SIGNATURE}; return True or False.")
        if not isinstance(got, (bool, np.bool_)):
            return _verdict(False, f"is_k_robust returned {got!r}, not True or False.")
        if bool(got) != expected:
            paths = "; ".join(f"agent {i}: {p}" for i, p in enumerate(plan, start=1))
            if expected:
                return _verdict(False, f"with k={k} the plan [{paths}] is k-robust, you said it is not.",
                                "waiting on a cell is not entering it, and the window is the k steps before t "
                                "(t - k .. t - 1), not more.")
            rule = findings[0]
            hint = {"vertex": "two agents arriving on one cell at the same time is a (vertex) conflict too.",
                    "robust": "look back k steps: t - 1, ..., t - k; an agent that has arrived stays on its goal."
                    }.get(rule.kind, "a swap is also a robustness violation: the cell was just occupied.")
            return _verdict(False, f"with k={k} the plan [{paths}] is not k-robust ({rule}), you said it is.", hint)
    return _verdict(True, f"your check agrees with ozonav.validate on {len(cases)} plans "
                    f"({sum(1 for i, p, k in cases if not plan_findings(i, p, robust=k))} of them k-robust).")


__all__ = ["check_k_robust", "robust_cases"]
