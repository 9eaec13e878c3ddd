"""Checker of notebook 05b: comparing solvers fairly, on the instances both solved.

>>> check_suboptimality(lambda rows: {})
not yet: you returned no ratio; 3 numbers of agents have instances both solvers solved.
  hint: for each number of agents, pair the runs of the two solvers on the same instance.
Verdict(False)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ._common import SEED, _call, _verdict
from ._guard import RATIOS


def _rows(rng: np.random.Generator) -> list[dict]:
    """Sweep-like rows: an optimal solver that fails on larger instances, a fast one that does not."""
    rows = []
    for k in (10, 20, 30):
        for i in range(4):
            best = int(10 * k + rng.integers(0, 20))
            solved = rng.random() < (1.0 if k == 10 else 0.6 if k == 20 else 0.3) or i == 0
            rows.append(dict(solver="improved CBS", agents=k, instance=i, status="solved" if solved else "limit",
                             soc=best if solved else None))
            rows.append(dict(solver="PIBT", agents=k, instance=i, status="solved",
                             soc=int(best * (1.1 + 0.05 * k / 10 + 0.1 * rng.random()))))
    return rows


def suboptimality(rows: list[dict], solver: str = "PIBT", optimal: str = "improved CBS") -> dict[int, float]:
    """``{k: mean of SoC(solver) / SoC(optimal)}`` over the instances of ``k`` agents both solved."""
    soc = {(r["solver"], r["agents"], r["instance"]): r["soc"] for r in rows if r["status"] == "solved"}
    ratios: dict[int, list[float]] = {}
    for (name, k, i), value in soc.items():
        if name == solver and (optimal, k, i) in soc:
            ratios.setdefault(k, []).append(value / soc[(optimal, k, i)])
    return {k: sum(v) / len(v) for k, v in sorted(ratios.items())}


def check_suboptimality(fn: Callable[[list[dict]], dict], *, trials: int = 5) -> bool:
    """``fn(rows)``: ``{agents: mean ratio PIBT SoC / improved CBS SoC}`` on the instances both solved."""
    rng = np.random.default_rng(SEED + 50)
    for _ in range(trials):
        rows = _rows(rng)
        expected = suboptimality(rows)
        ok, got = _call(fn, [dict(r) for r in rows], seconds=5, forbid=RATIOS, cause="a loop that never reaches its end (an index never increased, or no bound).")
        if not ok:
            return _verdict(False, got, "fn(rows) takes the sweep rows and returns a dict.")
        if not isinstance(got, dict) or not got:
            return _verdict(False, f"you returned no ratio; {len(expected)} numbers of agents have instances both "
                            "solvers solved.", "for each number of agents, pair the runs of the two solvers on the "
                            "same instance.")
        try:
            got = {int(k): float(v) for k, v in got.items()}
        except (TypeError, ValueError):
            return _verdict(False, f"{got!r} is not a dict of numbers of agents to ratios.")
        if set(got) != set(expected):
            return _verdict(False, f"ratios for {sorted(got)} agents; the rows give {sorted(expected)}.")
        k = next((k for k in expected if abs(got[k] - expected[k]) > 1e-6), None)
        if k is None:
            continue
        if abs(got[k] * expected[k] - 1) < 1e-2:
            return _verdict(False, f"at {k} agents you gave {got[k]:.3f}; that is optimal / PIBT, the ratio is "
                            f"{expected[k]:.3f}.", "suboptimality is PIBT's SoC divided by the optimal SoC (>= 1).")
        return _verdict(False, f"at {k} agents you gave {got[k]:.3f}, the ratio on the instances both solved is "
                        f"{expected[k]:.3f}.", "an instance the optimal solver did not solve has no optimum to compare "
                        "with: leave it out for both solvers, then average the per-instance ratios.")
    return _verdict(True, f"paired ratios right on {trials} random sweeps: PIBT pays "
                    f"{100 * (max(expected.values()) - 1):.0f} % more at most there.")


__all__ = ["check_suboptimality", "suboptimality"]
