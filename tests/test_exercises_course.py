"""The teach-by-doing checkers of notebooks 02, 03b, 05, 06 and 10: for each, the right answer
(the lesson plan's solution) passes, two typical wrong answers fail with the feedback they need,
and a trivial answer (the starter, or an empty answer) is rejected."""

from __future__ import annotations

import heapq
from itertools import count

import pytest

from ozonav import exercises as ex
from ozonav.plan import position
from ozonav.search import EdgeConstraint, VertexConstraint, distance_table, space_time_astar


def verdict(capsys, ok: bool) -> str:
    out = capsys.readouterr().out
    assert out.startswith("right:" if ok else "not yet:"), out
    return out


def starter(*args):
    raise NotImplementedError


# --- 02 space-time A* --------------------------------------------------------------------------

def make_space_time_astar(*, edges=True, goal_rule=True, waits=True, capped=True):
    """The lesson's solution; the flags switch off one idea each (the typical mistakes). Without
    ``capped``, times are never folded and unreachable cells are not pruned: endless where no path is."""
    def search(grid, start, goal, constraints):
        vertex = {(c.cell, c.t) for c in constraints if isinstance(c, VertexConstraint)}
        edge = {(c.from_cell, c.to_cell, c.t) for c in constraints if isinstance(c, EdgeConstraint)} if edges else set()
        last_goal = max((t for cell, t in vertex if cell == goal), default=-1) if goal_rule else -1
        horizon = max((c.t for c in constraints), default=0) + 1 if capped else float("inf")
        h = distance_table(grid, goal)
        if not capped:
            h = {c: h.get(c, abs(c[0] - goal[0]) + abs(c[1] - goal[1])) for c in grid.cells}
        if start not in h or (start, 0) in vertex:
            return None
        tie = count()
        open_ = [(h[start], next(tie), start, 0)]
        parent = {(start, 0): None}
        closed = set()
        while open_:
            _, _, cell, t = heapq.heappop(open_)
            if (cell, min(t, horizon)) in closed:
                continue
            closed.add((cell, min(t, horizon)))
            if cell == goal and t > last_goal:
                path, node = [], (cell, t)
                while node:
                    path.append(node[0])
                    node = parent[node]
                return path[::-1]
            for nxt in ([cell] if waits else []) + grid.neighbours(cell):
                if nxt in h and (nxt, t + 1) not in vertex and (cell, nxt, t) not in edge \
                        and (nxt, t + 1) not in parent and (nxt, min(t + 1, horizon)) not in closed:
                    parent[(nxt, t + 1)] = (cell, t)
                    heapq.heappush(open_, (t + 1 + h[nxt], next(tie), nxt, t + 1))
        return None
    return search


def test_space_time_astar(capsys):
    assert ex.check_space_time_astar(make_space_time_astar())
    verdict(capsys, True)
    assert not ex.check_space_time_astar(make_space_time_astar(edges=False))
    assert "edge constraint forbids" in verdict(capsys, False)
    assert not ex.check_space_time_astar(make_space_time_astar(goal_rule=False))
    assert "stays on its goal" in verdict(capsys, False)
    assert not ex.check_space_time_astar(make_space_time_astar(waits=False))
    assert "a wait is often shorter" in verdict(capsys, False)
    assert not ex.check_space_time_astar(lambda grid, start, goal, constraints: None)
    assert "you found no path" in verdict(capsys, False)
    assert not ex.check_space_time_astar(starter)
    assert "not done yet" in verdict(capsys, False)


# --- 03b prioritized planning ------------------------------------------------------------------

def make_prioritized(*, swaps=True, parked=True, in_order=True):
    def plan_in_order(instance, order):
        order = order if in_order else range(instance.num_agents)
        paths = {}
        for agent in order:
            horizon = max((len(p) - 1 for p in paths.values()), default=0) + len(instance.grid.cells)
            constraints = []
            for p in paths.values():
                constraints += [VertexConstraint(agent, position(p, t), t)
                                for t in range(horizon + 1 if parked else len(p))]
                if swaps:
                    constraints += [EdgeConstraint(agent, p[t + 1], p[t], t) for t in range(len(p) - 1)]
            path = space_time_astar(instance.grid, instance.starts[agent], instance.goals[agent],
                                    constraints=constraints, agent=agent, max_time=horizon)
            if path is None:
                return None
            paths[agent] = path
        return [paths[a] for a in range(instance.num_agents)]
    return plan_in_order


def test_prioritized(capsys):
    assert ex.check_prioritized(make_prioritized())
    out = verdict(capsys, True)
    assert "where the order fails" in out and " 0 where" not in out
    assert not ex.check_prioritized(make_prioritized(swaps=False))
    assert "swap conflict of agents" in verdict(capsys, False)
    assert not ex.check_prioritized(make_prioritized(parked=False))
    assert "stays on its goal" in verdict(capsys, False)
    assert not ex.check_prioritized(make_prioritized(in_order=False))
    assert "given order" in verdict(capsys, False)
    assert not ex.check_prioritized(lambda instance, order: None)
    assert "you returned no plan, but prioritized planning in this order finds" in verdict(capsys, False)
    assert not ex.check_prioritized(starter)
    assert "not done yet" in verdict(capsys, False)


def test_prioritized_library_passes_its_own_checker(capsys, monkeypatch):
    from ozonav.exercises import priorities
    from ozonav.solvers.prioritized import prioritized
    library = lambda inst, order: prioritized(inst, order=order).plan  # noqa: E731
    assert not ex.check_prioritized(library)                  # as a student's answer: delegation
    assert "calls the library's ozonav.solvers.prioritized.prioritized" in verdict(capsys, False)
    monkeypatch.setattr(priorities, "PRIORITIZED", ())        # the guard off: the checker agrees with it
    assert ex.check_prioritized(library)
    verdict(capsys, True)


# --- 05 collision clauses ----------------------------------------------------------------------

def make_collision_clauses(*, swaps=True, following=False):
    def collision_clauses(formula):
        at, move = {}, {}
        for key, var in formula.pool.obj2id.items():
            if key[0] == "at":
                at.setdefault((key[2], key[3]), []).append((key[1], var))
            elif key[0] == "move" and key[2] != key[3]:
                move.setdefault((key[2], key[3], key[4]), []).append((key[1], var))
        clauses = [[-a, -b] for agents in at.values() for i, a in agents for j, b in agents if i < j]
        if swaps:
            clauses += [[-a, -b] for (u, v, t), agents in move.items() for i, a in agents
                        for j, b in move.get((v, u, t), ()) if i < j]
        if following:      # too strong: also forbids entering a cell just left (1-robust)
            clauses += [[-a, -b] for (cell, t), agents in at.items() for i, a in agents
                        for j, b in at.get((cell, t - 1), ()) if i != j]
        return clauses
    return collision_clauses


def test_collision_clauses(capsys):
    assert ex.check_collision_clauses(make_collision_clauses())
    verdict(capsys, True)
    assert not ex.check_collision_clauses(make_collision_clauses(swaps=False))
    assert "swap conflict" in verdict(capsys, False)
    assert not ex.check_collision_clauses(make_collision_clauses(following=True))
    assert "they forbid e.g." in verdict(capsys, False)
    assert not ex.check_collision_clauses(lambda formula: [])
    out = verdict(capsys, False)
    assert "allows" in out and "only" in out
    assert not ex.check_collision_clauses(starter)
    assert "not done yet" in verdict(capsys, False)


def test_plan_count_matches_joint_search_enumeration():
    """The model count is a plan count: on the 2x2 swap it equals a brute-force enumeration."""
    from itertools import product
    from ozonav.grid import Instance
    from ozonav.solvers.sat_encode import encode
    from ozonav.validate import is_valid
    grid, starts, goals, bound = ex.clauses.CASES[0]
    inst = Instance(grid, starts, goals)
    counted = len(ex.clauses.plans(encode(inst, makespan=bound)))
    steps = {c: [c, *grid.neighbours(c)] for c in grid.cells}

    def walks(s, g):
        out = [[s]]
        for _ in range(bound):
            out = [w + [n] for w in out for n in steps[w[-1]]]
        return [w for w in out if w[-1] == g]
    brute = sum(is_valid(inst, list(p)) for p in product(*(walks(s, g) for s, g in zip(starts, goals))))
    assert counted == brute > 1


# --- 06 k-robust check -------------------------------------------------------------------------

def make_k_robust(*, window=0, vertex=True):
    def is_k_robust(plan, k):
        horizon = max(len(p) for p in plan)
        for t in range(horizon):
            for i, p in enumerate(plan):
                for j, q in enumerate(plan):
                    if i == j:
                        continue
                    if vertex and i < j and position(p, t) == position(q, t):
                        return False
                    if t and position(p, t) != position(p, t - 1):
                        if any(position(q, s) == position(p, t) for s in range(max(0, t - k - window), t)):
                            return False
        return True
    return is_k_robust


def test_k_robust(capsys):
    assert ex.check_k_robust(make_k_robust())
    verdict(capsys, True)
    assert not ex.check_k_robust(make_k_robust(window=-1))       # looks back k - 1 steps only
    assert "look back k steps" in verdict(capsys, False)
    assert not ex.check_k_robust(make_k_robust(vertex=False))     # forgets two agents arriving together
    assert "a (vertex) conflict too" in verdict(capsys, False)
    assert not ex.check_k_robust(lambda plan, k: True)
    verdict(capsys, False)
    assert not ex.check_k_robust(starter)
    assert "not done yet" in verdict(capsys, False)


def test_verdict_is_a_bool_that_jupyter_does_not_echo():
    v = ex.check_edge_count(ex.random_grid(__import__("numpy").random.default_rng(0), 2, 2), -1)
    assert not v and v == False and hasattr(v, "_ipython_display_")  # noqa: E712


@pytest.mark.parametrize("name", ["check_space_time_astar", "check_prioritized", "check_collision_clauses",
                                  "check_k_robust"])
def test_new_checkers_are_exported(name):
    assert name in ex.__all__


# --- 10 modify a solver ------------------------------------------------------------------------

def cardinal_first(node, replan, *, with_parent=True):
    from ozonav.plan import cost
    from ozonav.solvers.cbs import split

    def more(c):
        n = 0
        for agent, new in split(c):
            path = replan(agent, (node.constraints if with_parent else ()) + new)
            n += path is None or cost(path) > cost(node.paths[agent])
        return n
    return max(node.conflicts, key=more)          # first of the best (max keeps the first maximum)


def disjoint_cardinal_count(node, replan):        # lesson 10, exercise 2
    from ozonav.plan import cost
    from ozonav.solvers.cbs import split
    used, total = set(), 0
    for c in node.conflicts:
        if c.a1 not in used and c.a2 not in used and all(
                (p := replan(a, node.constraints + new)) is None or cost(p) > cost(node.paths[a])
                for a, new in split(c)):
            used |= {c.a1, c.a2}
            total += 1
    return total


def test_improvement_right_answers(capsys):
    assert ex.cbs_lab.check_improvement(choose=cardinal_first)
    out = verdict(capsys, True)
    assert "instead of 208" in out                    # plain small_cbs on the 8 lab maps
    assert ex.cbs_lab.check_improvement(h=disjoint_cardinal_count)
    verdict(capsys, True)


def test_improvement_wrong_answers(capsys):
    lab = ex.cbs_lab
    assert not lab.check_improvement(h=lambda node, replan: len(node.conflicts))   # counts every conflict
    assert "h overestimates" in verdict(capsys, False)
    # forgets the node's own constraints when replanning a child: misjudges cardinality
    assert not lab.check_improvement(choose=lambda node, replan: cardinal_first(node, replan, with_parent=False))
    assert "is cardinal" in verdict(capsys, False)
    assert not lab.check_improvement(choose=lambda node, replan: node.conflicts[-1])  # the latest conflict
    assert "you chose" in verdict(capsys, False)


def test_improvement_trivial_answers(capsys):
    lab = ex.cbs_lab
    assert not lab.check_improvement(choose=starter)
    assert "not done yet" in verdict(capsys, False)
    assert not lab.check_improvement(h=lambda node, replan: 0)
    assert "no fewer nodes" in verdict(capsys, False)
    assert not lab.check_improvement()
    verdict(capsys, False)


def test_small_cbs_is_optimal_and_deterministic():
    from ozonav.solvers.cbs_fast import cbs_fast
    lab = ex.cbs_lab.lab_instances(4)
    runs = [ex.cbs_lab.small_cbs(inst) for inst in lab]
    assert [r.sum_of_costs for r in runs] == [cbs_fast(inst).sum_of_costs for inst in lab]
    assert [r.stats["nodes_expanded"] for r in runs] == [ex.cbs_lab.small_cbs(i).stats["nodes_expanded"] for i in lab]
    limited = ex.cbs_lab.small_cbs(lab[0], node_limit=2)
    assert limited.status.value == "limit" and "node limit of 2" in limited.reason
