"""A small CBS to modify (notebook 10): the classic high level with two hooks, and its checker.

:func:`small_cbs` is CBS as in :mod:`ozonav.solvers.cbs` (Sharon et al. 2015), cut to its core and
opened at the two places where the improvements of notebook 04 plug in:

``choose(node, replan)``
    Which conflict of the node to split (default: the earliest). Prioritizing cardinal conflicts
    (Boyarski et al. 2015) goes here.
``h(node, replan)``
    An admissible estimate of the cost still to add to the node (default 0); OPEN is ordered by
    ``cost + h``. The CG heuristic (Felner et al. 2018) goes here.

``replan(agent, constraints)`` is the library's low level (space-time A*), cached per constraint
set, for the hooks to ask "what would this child cost?". Node counts are deterministic: compare
variants with a node limit, never with a clock.

>>> from ozonav.grid import Grid, Instance
>>> r = small_cbs(Instance(Grid(3, 2), [(0, 0), (2, 0)], [(2, 0), (0, 0)]))
>>> r.status.value, r.sum_of_costs, r.stats["nodes_expanded"]
('solved', 6, 6)
"""

from __future__ import annotations

import functools
import heapq
import time
from collections.abc import Callable
from dataclasses import dataclass
from itertools import combinations, count

import numpy as np

from ..grid import Instance
from ..plan import cost, sum_of_costs
from ..search import Constraint, distance_table, space_time_search
from ..solvers.cbs import Conflict, first_conflict, split
from ..solvers.result import Result, Status
from ..types import Path
from ._common import Verdict, SEED, _call, _say, _verdict, delegated, random_instance
from ._guard import forbidden_reference

#: The node limit of every run in the lab: deterministic, unlike a time limit.
NODE_LIMIT = 400


@dataclass(frozen=True)
class LabNode:
    """A constraint-tree node: the constraints so far, one path per agent, their sum of costs, and
    the first conflict of every colliding pair of agents (earliest first)."""

    constraints: tuple[Constraint, ...]
    paths: tuple[Path, ...]
    cost: int
    conflicts: tuple[Conflict, ...]


def node_conflicts(paths) -> tuple[Conflict, ...]:
    """The first conflict of each pair of agents, earliest first (then by agents)."""
    found = []
    for i, j in combinations(range(len(paths)), 2):
        c = first_conflict([paths[i], paths[j]])
        if c is not None:
            a1, a2 = (i, j) if c.a1 == 0 else (j, i)
            found.append(Conflict(c.kind, a1, a2, c.cell, c.t1, c.t2, c.to_cell))
    return tuple(sorted(found, key=lambda c: (c.t1, min(c.a1, c.a2), max(c.a1, c.a2))))


def small_cbs(instance: Instance, *, choose: Callable | None = None, h: Callable | None = None,
              node_limit: int = NODE_LIMIT, constraints: tuple = ()) -> Result:
    """A plan of least sum of costs by plain CBS with the ``choose`` and ``h`` hooks (module doc).

    Status ``limit`` when ``node_limit`` nodes have been expanded; ``stats["nodes_expanded"]``
    counts the expanded nodes. ``constraints`` start the root with them (the subtree below a
    node: the checker uses it to learn what a node still needs).
    """
    began = time.perf_counter()
    tables = [distance_table(instance.grid, g) for g in instance.goals]
    stats = {"nodes_expanded": 0, "nodes_generated": 0, "low_level_calls": 0}
    cache: dict = {}

    def replan(agent: int, constraints) -> Path | None:
        key = (agent, frozenset(c for c in constraints if c.agent == agent))
        if key not in cache:
            stats["low_level_calls"] += 1
            cache[key] = space_time_search(instance.grid, instance.starts[agent], instance.goals[agent],
                                           constraints=key[1], agent=agent, heuristic=tables[agent]).path
        return cache[key]

    def result(status: Status, plan=None, reason: str = "") -> Result:
        return Result(status, plan, "small-cbs", "soc", time.perf_counter() - began, stats, reason=reason)

    def node(constraints, paths) -> LabNode:
        return LabNode(constraints, paths, sum_of_costs(paths), node_conflicts(paths))

    root_paths = tuple(replan(i, constraints) for i in range(instance.num_agents))
    if any(p is None for p in root_paths):
        return result(Status.UNSOLVABLE, reason="an agent cannot reach its goal")
    tie = count()
    OPEN: list = []

    def push(n: LabNode) -> None:
        stats["nodes_generated"] += 1
        estimate = 0 if h is None else h(n, replan)
        # Best first on cost + h; among equals the newest node first, as ozonav.solvers.cbs does.
        heapq.heappush(OPEN, (n.cost + estimate, -next(tie), n))

    push(node(tuple(constraints), root_paths))
    while OPEN:                                    # CBS high level (Sharon et al. 2015, Alg. 1)
        if stats["nodes_expanded"] >= node_limit:
            return result(Status.LIMIT, reason=f"node limit of {node_limit} reached")
        *_, N = heapq.heappop(OPEN)
        stats["nodes_expanded"] += 1
        if not N.conflicts:
            return result(Status.SOLVED, [list(p) for p in N.paths])
        C = N.conflicts[0] if choose is None else choose(N, replan)
        if C not in N.conflicts:
            raise ValueError(f"choose returned {C!r}, not one of the node's conflicts")
        for agent, new in split(C):
            constraints = N.constraints + new
            path = replan(agent, constraints)
            if path is not None:
                push(node(constraints, N.paths[:agent] + (path,) + N.paths[agent + 1:]))
    return result(Status.UNSOLVABLE, reason="every branch of the constraint tree is infeasible")


def lab_instances(count_: int = 8, *, seed: int = SEED + 20) -> list[Instance]:
    """Seeded 5x5 maps with 5 agents that plain CBS solves within the node limit, not at once."""
    return list(_lab_instances(count_, seed))


@functools.lru_cache(maxsize=4)
def _lab_instances(count_: int, seed: int) -> tuple[Instance, ...]:
    rng = np.random.default_rng(seed)
    chosen = []
    while len(chosen) < count_:
        inst = random_instance(rng, 5, 5, 5, blocked=0.2, walls=0.05)
        r = small_cbs(inst, node_limit=NODE_LIMIT // 2)
        if r.solved and r.stats["nodes_expanded"] >= 10:
            chosen.append(inst)
    return tuple(chosen)


def ablation(instances: list[Instance], **variants: dict) -> dict[str, list]:
    """Expanded nodes per instance (``None`` at the node limit) of the library's ``cbs_fast`` with
    the given flag settings, e.g. ``ablation(maps, plain={"prioritize_conflicts": False, ...})``."""
    from ..solvers.cbs_fast import cbs_fast
    table = {}
    for name, flags in variants.items():
        runs = [cbs_fast(inst, node_limit=NODE_LIMIT, **flags) for inst in instances]
        table[name] = [r.stats["nodes_expanded"] if r.solved else None for r in runs]
    return table


def classify(node: LabNode, conflict: Conflict, replan: Callable) -> str:
    """``"cardinal"`` when both children cost more than the node, ``"semi-cardinal"`` when one
    does, else ``"non-cardinal"`` (a child without a path costs more)."""
    more = 0
    for agent, new in split(conflict):
        path = replan(agent, node.constraints + new)
        more += path is None or cost(path) > cost(node.paths[agent])
    return ("non-cardinal", "semi-cardinal", "cardinal")[more]


RANK = {"cardinal": 0, "semi-cardinal": 1, "non-cardinal": 2}
#: The library's answers to the hooks, forbidden while they run.
HOOKS = ("ozonav.exercises.cbs_lab:classify",)


#: A map where agent 1 has a cardinal conflict with each of the others at the root, and one wait of
#: agent 1 resolves both: the optimum is only 1 above the root's cost, so an h that counts every
#: cardinal conflict (2) instead of a matching of them overestimates (found by a seeded search).
H_TRAP = ((4, 4), ((0, 3), (2, 3), (3, 1)), ((1, 1), (1, 3), (0, 2)), ((3, 3), (2, 1), (3, 2)))

#: How many nodes of each lab map the checker tests the student's h on (each costs a sub-search).
H_NODES = 30


def still_needed(inst: Instance, node: LabNode) -> int | None:
    """The least cost a solution below ``node`` adds to its cost (None: none within the node limit,
    where any h is admissible for an infeasible subtree but the checker does not know which)."""
    below = small_cbs(inst, constraints=node.constraints)
    return below.sum_of_costs - node.cost if below.solved else None


def _checked_run(inst: Instance, where: str, best: int, choose, h):
    """Run the student's hooks, noting the first wrong choice or overestimate: ``(ok, result, wrong)``.

    ``h`` is checked against the true remaining cost at up to :data:`H_NODES` nodes of the run
    (the root first): an h that is admissible at the root only, e.g. one that counts every
    cardinal conflict instead of a matching of them, overestimates deeper down.
    """
    wrong: list[str] = []
    tested: set = set()
    judge = classify                  # held here: the guard replaces the module's classify for the hooks
    for hook in (choose, h):
        held = hook and forbidden_reference(hook, HOOKS)
        if held:
            return False, delegated(held), wrong

    def checked_choose(node, replan):
        c = choose(node, replan)
        if not wrong and c in node.conflicts:
            kinds = {x: judge(node, x, replan) for x in node.conflicts}
            if RANK[kinds[c]] > min(RANK[v] for v in kinds.values()):
                better = min(node.conflicts, key=lambda x: RANK[kinds[x]])
                wrong.append(f"{where}: at a node with conflicts [{'; '.join(map(str, node.conflicts))}] you "
                             f"chose {c} ({kinds[c]}), but {better} is {kinds[better]}")
        return c

    def checked_h(node, replan):
        value = h(node, replan)
        if wrong or value <= 0 or len(tested) >= H_NODES or node.constraints in tested:
            return value                   # (0 never overestimates: no sub-search needed)
        tested.add(node.constraints)
        need = best - node.cost if node.constraints == () else still_needed(inst, node)
        if need is not None and value > need:
            at = ("at the root" if node.constraints == () else
                  f"at a node with constraints [{'; '.join(map(str, node.constraints))}] and conflicts "
                  f"[{'; '.join(map(str, node.conflicts))}]")
            wrong.append(f"{where}: {at} your h is {value}, but the best plan below it costs only {need} more "
                         f"than its {node.cost}: h overestimates")
        return value

    # The budget covers the checker's own sub-searches of the h test too: generous, as only a hook
    # that never returns (or one far slower than the low level) spends it.
    ok, result = _call(lambda: small_cbs(inst, choose=choose and checked_choose, h=h and checked_h), seconds=60,
                       cause="your hook is far too slow or never returns: replan is cached, call it per child only.",
                       forbid=HOOKS, scan=False)
    return ok, result, wrong


def check_improvement(*, choose: Callable | None = None, h: Callable | None = None,
                      instances: list[Instance] | None = None) -> Verdict:
    """Your ``choose`` and/or ``h`` hooks for :func:`small_cbs`, on the lab maps.

    ``choose`` must pick a cardinal conflict whenever the node has one, else a semi-cardinal one
    (ICBS). ``h`` must not exceed what the root still needs (optimum minus the root's cost). With
    either, every plan must be valid and optimal, and the maps must take fewer expanded nodes in
    all than plain CBS (a run at the node limit counts as the limit).
    """
    from ..solvers.cbs_fast import cbs_fast
    from ..validate import plan_findings
    if choose is None and h is None:
        return _verdict(False, "give choose=..., h=... or both.", "check_improvement(choose=my_choose).")
    instances = lab_instances() if instances is None else instances
    if h is not None:                      # admissibility first, on the map made to catch overcounting
        from ..grid import Grid
        (w, hh), blocked, starts, goals = H_TRAP
        trap = Instance(Grid(w, hh, blocked=set(blocked)), list(starts), list(goals))
        ok, said, wrong = _checked_run(trap, f"a test map (starts {list(starts)}, goals {list(goals)})",
                                       cbs_fast(trap).sum_of_costs, None, h)
        if not ok:
            return _verdict(False, said, "choose(node, replan) returns one of node.conflicts; "
                            "h(node, replan) returns a number.")
        if wrong:
            return _verdict(False, wrong[0] + ".", "count only conflicts that surely cost a step (cardinal), and "
                            "each agent at most once: one wait can resolve two of them.")
    base_total = mine_total = 0
    rows = []
    for k, inst in enumerate(instances, start=1):
        where = f"map {k} (starts {list(inst.starts)}, goals {list(inst.goals)})"
        best = cbs_fast(inst).sum_of_costs
        base = small_cbs(inst)
        ok, mine, wrong = _checked_run(inst, where, best, choose, h)
        if not ok:
            return _verdict(False, mine, "choose(node, replan) returns one of node.conflicts; "
                            "h(node, replan) returns a number.")
        if wrong:
            hint = ("a conflict is cardinal when both children cost more than the node: replan(agent, "
                    "node.constraints + constraints) for each child of split(conflict)." if "chose" in wrong[0] else
                    "count only conflicts that surely cost a step (cardinal), and each agent at most once.")
            return _verdict(False, wrong[0] + ".", hint)
        if mine.solved:
            findings = plan_findings(inst, mine.plan)
            if findings:
                return _verdict(False, f"{where}: the plan is invalid: {findings[0]}.")
            if mine.sum_of_costs != best:
                return _verdict(False, f"{where}: sum of costs {mine.sum_of_costs}, but {best} is optimal: "
                                "your h overestimates.", "h must never exceed the cost still to add.")
        b, m = base.stats["nodes_expanded"], mine.stats["nodes_expanded"]
        base_total, mine_total = base_total + b, mine_total + m
        rows.append(f"  map {k}: plain {b:3d}, yours {m:3d}" + ("" if mine.solved else " (node limit)"))
    if mine_total >= base_total:
        verdict = _verdict(False, f"no fewer nodes: yours expand {mine_total} in all, plain CBS {base_total}.",
                           "an estimate that is always 0 changes nothing: count the conflicts that surely cost.")
    else:
        verdict = _verdict(True, f"optimal on {len(instances)} maps with {mine_total} nodes instead of "
                           f"{base_total} ({mine_total / base_total:.0%}).")
    _say("\n".join(rows))
    return verdict


__all__ = ["LabNode", "small_cbs", "node_conflicts", "classify", "lab_instances", "ablation", "check_improvement",
           "NODE_LIMIT"]
