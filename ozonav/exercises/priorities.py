"""Checker of notebook 03b: prioritized planning written by the student."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..plan import cost
from ..search import space_time_astar
from ..solvers.prioritized import avoidance_constraints, prioritized
from ..validate import plan_findings
from ._common import Verdict, SEED, _call, _verdict, random_instance
from ._guard import PRIORITIZED

SIGNATURE = "my_prioritized(instance, order)"
#: How a finding kind of :mod:`ozonav.validate` reads in a sentence.
KIND_NAMES = {"vertex": "vertex conflict", "swap": "swap conflict", "robust": "robustness violation"}


def check_prioritized(plan_in_order: Callable, *, trials: int = 25) -> Verdict:
    """``plan_in_order(instance, order)``: prioritized planning in ``order`` (agents from 0).

    On seeded random maps and orders, each agent ``order[k]`` must take a least-cost path among
    the paths *you* gave agents ``order[:k]`` (they stay on their goals forever), the plan must be
    valid and listed in instance order, and ``None`` is right only when some agent has no such path.
    """
    rng = np.random.default_rng(SEED + 11)
    solved = failed = 0
    for trial in range(1, trials + 1):
        instance = random_instance(rng, int(rng.integers(3, 5)), int(rng.integers(2, 5)), int(rng.integers(2, 4)),
                                   blocked=0.15, walls=0.05)
        order = [int(a) for a in rng.permutation(instance.num_agents)]
        where = (f"random map {trial} (agents from 0, {instance.grid.size}, blocked {sorted(instance.grid.blocked)}, "
                 f"starts {list(instance.starts)}, goals {list(instance.goals)}), order {order}")
        ok, got = _call(plan_in_order, instance, list(order), forbid=PRIORITIZED, cause=f"on {where}: a later "
                        "agent's search without a time horizon never ends when the earlier agents block it; "
                        "pass max_time (the longest earlier path + the number of cells).")
        if not ok:
            return _verdict(False, got, f"call it like {SIGNATURE}; return one path per agent, or None.")
        if got is None:
            reference = prioritized(instance, order=order)
            if reference.solved:
                return _verdict(False, f"{where}: you returned no plan, but prioritized planning in this order "
                                f"finds {reference.plan}.",
                                "a later agent may wait and detour: give it a long enough time horizon.")
            failed += 1
            continue
        try:
            plan = [None if p is None else [tuple(c) for c in p] for p in got]
        except TypeError:
            return _verdict(False, f"{where}: you returned {got!r}, not a list of paths.")
        if len(plan) != instance.num_agents:
            return _verdict(False, f"{where}: your plan has {len(plan)} paths for {instance.num_agents} agents.",
                            "return the paths in instance order (agent 0 first), whatever the planning order.")
        planned = []
        for agent in order:
            horizon = max((len(p) - 1 for p in planned), default=0) + len(instance.grid.cells)
            best = space_time_astar(instance.grid, instance.starts[agent], instance.goals[agent], agent=agent,
                                    constraints=avoidance_constraints(agent, planned, horizon), max_time=horizon)
            mine = plan[agent]
            earlier = ", ".join(str(a) for a in order[:len(planned)]) or "none"
            if best is None:
                return _verdict(False, f"{where}: agent {agent} cannot avoid agents {earlier} as you "
                                "planned them, so prioritized planning fails here; you returned a plan.",
                                "an agent planned later may not push an earlier one: return None.")
            if mine is None:
                return _verdict(False, f"{where}: agent {agent} has no path in your plan; around agents "
                                f"{earlier} it has {best}.", "return one path per agent, or None for the whole plan.")
            if not planned and cost(mine) != cost(best):
                return _verdict(False, f"{where}: agent {agent} comes first in the order, so it takes a "
                                f"shortest path ({cost(best)} steps); yours takes {cost(mine)}.",
                                "plan the agents in the given order, not in instance order.")
            sub = [*order[:len(planned)], agent]
            findings = plan_findings(_sub(instance, sub), [*planned, mine])
            if findings:
                f = findings[0]
                what = (f"{KIND_NAMES.get(f.kind, f.kind.replace('_', ' '))} of agents {' and '.join(str(sub[a]) for a in f.agents)} "
                        f"at t={f.time}, cells {list(f.cells)}")
                hint = ("an agent that has arrived stays on its goal: forbid its goal cell at every later time "
                        "too, up to the horizon." if _after_arrival(f, planned) else
                        "forbid the later agent every cell of an earlier agent at each t, and the reverse "
                        "of each of its moves (a swap).")
                return _verdict(False, f"{where}: planning agent {agent} after agents {earlier} gives an "
                                f"invalid plan: {what}.", hint)
            if cost(mine) != cost(best):
                return _verdict(False, f"{where}: agent {agent} arrives at t={cost(mine)}; around agents "
                                f"{earlier} it can arrive at t={cost(best)}: {best}.",
                                "each agent takes a least-cost path given the earlier ones (space-time A*).")
            planned.append(mine)
        solved += 1
    if not solved:
        return _verdict(False, f"no plan on any of the {trials} random maps.",
                        "return a list of paths, one per agent, each from its start to its goal.")
    return _verdict(True, f"your prioritized planning agrees with the library on {trials} random maps "
                    f"and orders ({solved} solved, {failed} where the order fails).")


def _sub(instance, agents):
    """The instance restricted to ``agents`` (in that order)."""
    from ..grid import Instance
    return Instance(instance.grid, [instance.starts[a] for a in agents], [instance.goals[a] for a in agents])


def _after_arrival(finding, planned) -> bool:
    """Whether a finding happens after the earlier agent involved had arrived for good."""
    return any(finding.time is not None and a < len(planned) and finding.time >= cost(planned[a])
               for a in finding.agents)


__all__ = ["check_prioritized"]
