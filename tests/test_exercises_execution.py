"""Notebook 08b's checker: the model solution, two typical wrong answers, a trivial one."""

from __future__ import annotations

from ozonav.exercises.execution import check_dependencies


def moves(plan):
    return [[(path[t], path[t + 1], t) for t in range(len(path) - 1) if path[t] != path[t + 1]] for path in plan]


def my_dependencies(plan, strict=False):          # the model solution of lessons/08b
    actions = moves(plan)
    edges = []
    for i, a_seq in enumerate(actions):
        for k, (leaves, _, t_k) in enumerate(a_seq):
            for j, b_seq in enumerate(actions):
                for ell, (_, enters, t_l) in enumerate(b_seq):
                    if i != j and enters == leaves and (t_k < t_l if strict else t_k <= t_l):
                        edges.append(((i, k), (j, ell)))
    return edges


def test_right(capsys):
    assert check_dependencies(my_dependencies)
    assert capsys.readouterr().out.startswith("right:")


def test_strict_times_miss_the_follower(capsys):
    assert not check_dependencies(lambda plan: my_dependencies(plan, strict=True))
    assert "in the same step (it follows it)" in capsys.readouterr().out


def test_backwards_edges_are_named(capsys):
    assert not check_dependencies(lambda plan: [(b, a) for a, b in my_dependencies(plan)])
    assert "your edges point backwards" in capsys.readouterr().out


def test_trivial_rejected(capsys):
    assert not check_dependencies(lambda plan: [])
    assert "you returned no edge" in capsys.readouterr().out
    assert not check_dependencies(lambda plan: None)
    assert "not a list" in capsys.readouterr().out
