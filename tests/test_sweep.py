"""The benchmark sweep of notebook 05b and its checker."""

from __future__ import annotations

from ozonav.exercises import scale
from ozonav.exercises.scale import check_suboptimality, suboptimality
from ozonav.formats import read_movingai
from ozonav.grid import Grid
from ozonav.maps import folder
from ozonav.sweep import random_agents, read_rows, success_rates, sweep, write_rows


def test_shipped_movingai_maps_read():
    movingai = folder() / "movingai"
    for name, free, agents in (("empty-8-8", 64, 32), ("random-32-32-10", 922, 90), ("room-32-32-4", 682, 130)):
        inst = read_movingai(movingai / f"{name}.map", scen=movingai / f"{name}-even-10.scen")
        assert (len(inst.grid.cells), inst.num_agents) == (free, agents)


def test_sweep_is_deterministic_with_node_limits_and_agrees_on_the_optimum():
    grid = read_movingai(folder() / "movingai" / "empty-8-8.map").grid
    rows = sweep(grid, [4, 8], ["CBS", "improved CBS", "SAT", "PIBT"], instances=2, seed=3, node_limit=100)
    again = sweep(grid, [4, 8], ["CBS", "improved CBS", "SAT", "PIBT"], instances=2, seed=3, node_limit=100)
    strip = [{k: v for k, v in r.items() if k != "seconds"} for r in rows]
    assert strip == [{k: v for k, v in r.items() if k != "seconds"} for r in again]
    soc = {}
    for r in rows:
        if r["status"] == "solved":
            soc.setdefault((r["agents"], r["instance"]), {})[r["solver"]] = r["soc"]
    for by_solver in soc.values():
        optimal = {by_solver[s] for s in ("CBS", "improved CBS", "SAT") if s in by_solver}
        assert len(optimal) == 1
        assert by_solver["PIBT"] >= optimal.pop()


def test_a_solver_that_failed_everywhere_is_skipped_at_larger_sizes():
    grid = Grid(3, 1)
    rows = sweep(grid, [2, 3], ["PIBT"], instances=2, seed=0, node_limit=2)
    statuses = [(r["agents"], r["status"]) for r in rows]
    if all(s != "solved" for k, s in statuses if k == 2):
        assert all(s == "skipped" for k, s in statuses if k == 3)


def test_rows_round_trip_through_csv(tmp_path):
    rows = sweep(Grid(4, 4), [2], ["PIBT"], instances=2, seed=1)
    write_rows(rows, tmp_path / "s.csv")
    back = read_rows(tmp_path / "s.csv")
    assert [(r["solver"], r["agents"], r["soc"]) for r in back] == [(r["solver"], r["agents"], r["soc"]) for r in rows]
    assert success_rates(back)[0]["success"] == 1.0


def test_random_agents_seeded():
    assert random_agents(Grid(5, 5), 4, seed=2) == random_agents(Grid(5, 5), 4, seed=2)
    assert random_agents(Grid(5, 5), 4, seed=2) != random_agents(Grid(5, 5), 4, seed=3)


# --- check_suboptimality: right, two typical wrong answers, trivial ----------------------------------

def paired_ratio(rows):
    """A student's answer: pair the two solvers' runs on each instance both solved."""
    soc = {(r["solver"], r["agents"], r["instance"]): r["soc"] for r in rows if r["status"] == "solved"}
    ratios = {}
    for (solver, k, i), value in soc.items():
        if solver == "PIBT" and ("improved CBS", k, i) in soc:
            ratios.setdefault(k, []).append(value / soc[("improved CBS", k, i)])
    return {k: sum(v) / len(v) for k, v in ratios.items()}


def test_suboptimality_right(capsys):
    assert check_suboptimality(paired_ratio)
    assert capsys.readouterr().out.startswith("right:")
    assert not check_suboptimality(suboptimality)          # the library's own is no answer
    assert "calls the library's" in capsys.readouterr().out


def test_suboptimality_unpaired_means_are_told_to_pair(capsys):
    def unpaired(rows):
        # mean SoC of each solver over all its solved runs, then the ratio: not the same instances
        def mean(solver, k):
            socs = [r["soc"] for r in rows if r["solver"] == solver and r["agents"] == k and r["status"] == "solved"]
            return sum(socs) / len(socs)
        return {k: mean("PIBT", k) / mean("improved CBS", k) for k in sorted({r["agents"] for r in rows})}
    assert not check_suboptimality(unpaired)
    assert "leave it out for both solvers" in capsys.readouterr().out


def test_suboptimality_inverted_is_told(capsys, monkeypatch):
    monkeypatch.setattr(scale, "RATIOS", ())          # the library's ratio, inverted: the guard off
    assert not check_suboptimality(lambda rows: {k: 1 / v for k, v in suboptimality(rows).items()})
    assert "that is optimal / PIBT" in capsys.readouterr().out


def test_suboptimality_trivial_rejected(capsys):
    assert not check_suboptimality(lambda rows: {})
    assert "you returned no ratio" in capsys.readouterr().out
    assert not check_suboptimality(lambda rows: {10: 1.0, 20: 1.0, 30: 1.0})
