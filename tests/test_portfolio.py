"""The portfolio: the same optimum as the exhaustive oracle and every engine, whoever wins.

The race starts real processes; the instances are small so each test takes seconds. The
determinism tested is the documented one: status and sum of costs never depend on the winner,
the plan is the winning engine's own plan, and the quick phase always gives the same plan.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from ozonav.formats import load_instance
from ozonav.grid import Grid, Instance
from ozonav.solvers import solve
from ozonav.solvers.cbs_fast import cbs_fast
from ozonav.solvers.joint import joint_optimum
from ozonav.solvers import portfolio as portfolio_module
from ozonav.solvers.portfolio import QUICK_NODES, portfolio
from ozonav.solvers.result import Result, Status
from ozonav.solvers.sat import sat
from ozonav.validate import plan_findings
from conftest import random_instance
from test_sat import NO_WALLS, TINY

PROTOTYPE = Path(__file__).resolve().parents[1] / "maps" / "prototype"
# Dense prototype maps whose joint state space the oracle can still search.
DENSE = ["3x3_2a", "5x2_2a_corridor_swap", "5x3_3a", "6x3_2a_priority_agent", "6x3_3a_corridor",
         "5x5_2a", "6x3_2a"]


def prototype(name: str) -> Instance:
    return load_instance(PROTOTYPE / f"{name}.ozomap")


def assert_gone(report: dict) -> None:
    """Every race process has ended and been reaped (no zombie left in the process table)."""
    for engine, entry in report.items():
        if "pid" in entry:
            assert not Path(f"/proc/{entry['pid']}").exists(), engine


@pytest.mark.parametrize("instance", TINY[::2], ids=lambda inst: inst.name)
@pytest.mark.parametrize("robust", [0, 1])
def test_quick_phase_agrees_with_the_oracle_and_is_deterministic(instance, robust):
    reference = joint_optimum(instance, "soc", robust=robust)
    result = portfolio(instance, robust=robust, time_limit=30)
    assert result.status == reference.status
    if result.solved:
        assert result.sum_of_costs == reference.sum_of_costs
        assert plan_findings(instance, result.plan, robust=robust) == []
        if result.stats["phase"] == "quick" and result.stats["winner"] == "cbs_fast":
            # cbs_fast's own plan, which does not depend on timing. (A second portfolio run is no
            # reference: under load its quick phase can hit the time cap and a race engine wins.)
            assert result.plan == cbs_fast(instance, robust=robust, time_limit=30).plan


@pytest.mark.parametrize("name", DENSE)
@pytest.mark.parametrize("robust", [0, 1])
def test_race_agrees_with_the_oracle_and_the_engines_on_dense_maps(name, robust):
    instance = prototype(name)
    reference = joint_optimum(instance, "soc", robust=robust, max_states=3_000_000)
    result = portfolio(instance, robust=robust, time_limit=60, quick=False, processes=2)
    assert result.stats["phase"] == "race" and result.stats["winner"] in ("cbs_fast", "sat", "joint")
    assert result.status == reference.status != Status.LIMIT
    assert_gone(result.stats["engines"])
    if result.solved:
        assert result.sum_of_costs == reference.sum_of_costs
        assert plan_findings(instance, result.plan, robust=robust) == []
        alone = sat(instance, objective="soc", robust=robust, time_limit=60)
        assert alone.sum_of_costs == result.sum_of_costs
        if result.stats["winner"] == "cbs_fast":  # the winner's own plan, as when run alone
            assert result.plan == cbs_fast(instance, robust=robust).plan


@pytest.mark.parametrize("name", DENSE[:4])
def test_one_core_interleaving_agrees_with_the_race(name):
    instance = prototype(name)
    one = portfolio(instance, time_limit=60, quick=False, processes=1)
    race = portfolio(instance, time_limit=60, quick=False, processes=2)
    assert one.stats["phase"] == "interleaved"
    assert one.status == race.status == Status.SOLVED and one.sum_of_costs == race.sum_of_costs


def test_an_unsolvable_instance_is_proved_by_some_engine():
    # A dead end off a corridor: two agents cannot pass; no structural argument sees it.
    dead_end = Instance(Grid(3, 2, blocked={(0, 1), (2, 1)}), [(0, 0), (1, 1), (2, 0)],
                        [(2, 0), (1, 1), (0, 0)])
    for processes in (1, 2):
        result = portfolio(dead_end, time_limit=60, quick=False, processes=processes)
        assert result.status == Status.UNSOLVABLE and result.plan is None and result.reason
        assert_gone(result.stats["engines"])


def test_losers_are_stopped_when_the_winner_is_found():
    # SAT proves this dense map optimal quickly while CBS would search far longer.
    instance = prototype("6x3_4a")
    began = time.perf_counter()
    result = portfolio(instance, time_limit=120, quick=False, processes=2, engines=("cbs_fast", "sat"))
    assert result.solved and result.sum_of_costs == 51 and result.stats["winner"] == "sat"
    assert result.stats["engines"]["cbs_fast"]["status"] == "stopped"
    assert time.perf_counter() - began < 60
    assert_gone(result.stats["engines"])


def test_the_time_limit_holds_in_the_race():
    instance = random_instance(7, width=32, height=32, agents=250, **NO_WALLS)
    began = time.perf_counter()
    result = portfolio(instance, time_limit=2, processes=2)
    assert result.status == Status.LIMIT and result.plan is None
    assert time.perf_counter() - began < 2 * 1.1 + 0.5 + 3  # generous: start-up under load
    assert_gone(result.stats["engines"])


def test_solve_defaults_to_the_portfolio():
    instance = Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
    result = solve(instance)
    assert result.solver == "portfolio" and result.sum_of_costs == 6
    # The quick phase settles this map within its node budget (counted, load-independent), so the
    # portfolio answers there, unless a paused process reached QUICK_SECONDS first.
    assert cbs_fast(instance, node_limit=QUICK_NODES).solved
    quick = result.stats["engines"]["cbs_fast (quick)"]
    assert (result.stats["phase"], result.stats["winner"]) == ("quick", "cbs_fast") or quick["status"] == "limit"
    assert solve(instance, solver="sat").solver == "sat"
    assert solve(instance, objective="makespan").makespan == 4  # the SAT engine has the makespan
    with pytest.raises(ValueError):
        portfolio(instance, engines=("nope",))


def test_the_race_works_from_a_jupyter_kernel():
    # A kernel has threads, so the race starts its processes fresh (spawn) rather than forked.
    import jupyter_client                     # installed with jupyterlab, a dependency: never skip

    manager, client = jupyter_client.manager.start_new_kernel(kernel_name="python3")
    try:
        code = ("from ozonav.formats import load_instance\n"
                "from ozonav.solvers.portfolio import portfolio\n"
                f"r = portfolio(load_instance({str(PROTOTYPE / '5x3_3a.ozomap')!r}), time_limit=60,"
                " quick=False, processes=2)\n"
                "print(r.status.value, r.sum_of_costs, r.stats['phase'])\n")
        outputs = []
        reply = client.execute_interactive(
            code, timeout=120, output_hook=lambda msg: outputs.append(msg["content"].get("text", "")))
        assert reply["content"]["status"] == "ok", reply["content"]
        reference = joint_optimum(prototype("5x3_3a"), "soc")
        assert "".join(outputs).split() == ["solved", str(reference.sum_of_costs), "race"]
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
    assert os.getpid()  # the test process itself is untouched


def test_bad_arguments_are_named():
    with pytest.raises(TypeError, match="instance"):
        portfolio(None)
    with pytest.raises(ValueError, match="robust"):
        portfolio(Instance(Grid(2, 1), [(0, 0)], [(1, 0)]), robust=-1)


def test_the_package_solve_is_the_function_and_no_module_shares_its_name():
    # Regression: the module was ozonav/solvers/solve.py, and importing it could rebind the
    # package's `solve` to the module; it is by_name.py now, so the name means one thing.
    import importlib

    import ozonav.solvers
    from ozonav.solvers import by_name
    assert ozonav.solvers.solve is by_name.solve and callable(ozonav.solvers.solve)
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("ozonav.solvers.solve")


PLAIN = {"heuristic": None, "prioritize_conflicts": False, "bypass": False, "symmetry": False}


#: portfolio() keywords under which each phase is the one that answers.
PHASES = {"quick": dict(), "race": dict(quick=False, engines=("cbs_fast", "joint"), processes=2),
          "interleaved": dict(quick=False, engines=("cbs_fast",), processes=1)}
#: What must reach the portfolio's cbs_fast, on a map where it changes cbs_fast's node count.
PASSED = {"flags": ("5x3_3a", dict(improvements=PLAIN), PLAIN),
          "fewer moves": ("5x2_2a", dict(prefer_fewer_moves=True), dict(prefer_fewer_moves=True))}


@pytest.mark.parametrize("phase", PHASES)
@pytest.mark.parametrize("passed", PASSED)
def test_cbs_fast_arguments_reach_every_phase(phase, passed, monkeypatch):
    # The flags of `ozonav solve --heuristic ... --no-bypass` and prefer_fewer_moves travel in one
    # EngineOptions value to the portfolio's cbs_fast in every phase: its node counts
    # (deterministic) are those of cbs_fast run alone with the same arguments, not without them.
    monkeypatch.setattr(portfolio_module, "QUICK_SECONDS", 30)  # the node budget ends it, not a pause
    name, given, keywords = PASSED[passed]
    instance = prototype(name)
    alone, default = (cbs_fast(instance, time_limit=30, **k) for k in (keywords, {}))
    assert alone.stats["nodes_expanded"] != default.stats["nodes_expanded"]
    result = portfolio(instance, time_limit=30, **given, **PHASES[phase])
    assert result.stats["phase"] == phase and result.stats["winner"] == "cbs_fast"
    assert result.stats["engine_stats"]["nodes_expanded"] == alone.stats["nodes_expanded"]
    assert result.sum_of_costs == alone.sum_of_costs


@pytest.mark.parametrize("flags", [{"no_such_flag": True}, {"robust": 1}, {"prefer_fewer_moves": True}])
def test_an_unknown_cbs_fast_flag_is_an_error(flags):
    # robust and prefer_fewer_moves are the portfolio's own arguments, not cbs_fast flags.
    with pytest.raises(TypeError):
        portfolio(prototype("3x3_2a"), improvements=flags)


def test_solve_refuses_cbs_fast_switches_for_an_engine_without_them():
    # They were silently ignored: `ozonav solve --solver sat --no-bypass` ran SAT as if unasked.
    instance = prototype("3x3_2a")
    for solver, objective in (("cbs", "soc"), ("sat", "soc"), ("portfolio", "makespan")):
        with pytest.raises(ValueError, match="bypass: a switch of improved CBS"):
            solve(instance, solver=solver, objective=objective, improvements={"bypass": False})
    plain = solve(instance, solver="cbs_fast", improvements=PLAIN)
    assert plain.solved and plain.stats["nodes_expanded"] == cbs_fast(instance, **PLAIN).stats["nodes_expanded"]
    assert solve(instance, solver="sat", improvements={}).solved  # none given: nothing to refuse


def test_engine_options_survive_a_fresh_process():
    # A race started with spawn (a Jupyter kernel) pickles the options to the child.
    import pickle
    from ozonav.solvers.portfolio import EngineOptions
    options = EngineOptions(robust=1, prefer_fewer_moves=True, improvements={"heuristic": "cg"})
    assert pickle.loads(pickle.dumps(options)) == options


def test_only_sat_keeps_full_priority_on_classroom_maps():
    from ozonav.solvers.portfolio import niceness
    small, large = prototype("6x3_6a"), random_instance(7, width=32, height=32, agents=10)
    assert [niceness(e, small) for e in ("cbs_fast", "sat", "joint")] == [10, 0, 10]
    assert [niceness(e, large) for e in ("cbs_fast", "sat", "joint")] == [0, 0, 10]


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="turns need Linux's /proc")
@pytest.mark.parametrize("name", ["6x3_4a", "6x3_3a_corridor"])
def test_turns_on_one_free_core_agree_with_the_oracle(name, monkeypatch):
    # A machine whose other work leaves one core idle: the engines take turns instead of racing.
    from ozonav.solvers import schedule
    monkeypatch.setattr(schedule.CoreSample, "free", lambda self: 1)
    monkeypatch.setattr(portfolio_module, "cores", lambda: 2)
    instance = prototype(name)
    reference = sat(instance, objective="soc", time_limit=60)
    result = portfolio(instance, time_limit=60, quick=False)
    assert result.stats["phase"] == "turns" and result.stats["free_cores"] == 1
    assert result.solved and result.sum_of_costs == reference.sum_of_costs
    assert plan_findings(instance, result.plan) == []
    assert result.stats["engines"]["turns"]["order"][0] == portfolio_module.favourite(instance) == "sat"
    assert_gone(result.stats["engines"])


def test_sat_proves_a_classroom_map_in_the_quick_phase_without_a_process():
    # Improved CBS needs seconds on this dense map, SAT a few hundredths of a CPU second: the
    # quick phase runs SAT in process after its short CBS try, so no race process is started.
    instance = prototype("6x3_4a")
    result = portfolio(instance, time_limit=60)
    assert result.stats["phase"] == "quick" and result.stats["winner"] == "sat"
    assert result.sum_of_costs == 51 and plan_findings(instance, result.plan) == []
    assert result.stats["engines"]["cbs_fast (quick)"]["status"] == "limit"
    assert not any("pid" in entry for entry in result.stats["engines"].values())


def test_the_quick_phases_share_one_time_limit(monkeypatch):
    # SAT's quick phase gets what improved CBS's left of the limit, not the whole limit again.
    from ozonav.solvers import cbs_fast as cbs_fast_module

    def slow(instance, **kw):
        time.sleep(0.6)
        return Result(Status.LIMIT, None, "cbs_fast", "soc", 0.6)

    monkeypatch.setattr(cbs_fast_module, "cbs_fast", slow)
    result = portfolio(prototype("6x3_6a"), time_limit=0.6)  # SAT alone needs 0.4-0.6 CPU s here
    assert result.status == Status.LIMIT
    assert result.stats["engines"]["sat (quick)"]["seconds"] < 0.2


def test_the_quick_phase_is_a_budget_of_cpu_time_not_wall_time(monkeypatch):
    # Sleeping (a busy machine that gives this process no core) does not use up the quick phase.
    from ozonav.solvers import deadlines
    slept = []
    real_check = deadlines.Clock.check

    def check(self):
        if not slept:
            slept.append(time.sleep(0.3))
        return real_check(self)

    monkeypatch.setattr(deadlines.Clock, "check", check)
    monkeypatch.setattr(portfolio_module, "QUICK_SECONDS", 0.2)
    result = portfolio(Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)]))
    assert slept and result.stats["phase"] == "quick" and result.sum_of_costs == 6



def single_threaded(test):
    """Run ``test`` in a fresh pytest process when this one has other threads: the portfolio forks
    only a single-threaded process (``race.can_fork``), and earlier tests of a whole run (browsers,
    kernels) may leave threads behind, which would silently turn the fork under test off."""
    @functools.wraps(test)
    def wrapper(*args, **kwargs):
        if threading.active_count() == 1:
            return test(*args, **kwargs)
        node = f"{Path(__file__).resolve()}::{test.__name__}"
        run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", node],
                             capture_output=True, text=True, timeout=300, cwd=Path(__file__).parent.parent)
        assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    return wrapper


@single_threaded
def test_the_race_goes_on_with_the_quick_phases_search(monkeypatch):
    # Issue 25: where improved CBS is the favourite, its quick phase is forked where its CPU
    # budget ends and the child is the race's improved-CBS process: the race never searches
    # again what the quick phase searched, and the plan is the one improved CBS finds alone.
    monkeypatch.setattr(portfolio_module, "QUICK_SECONDS", 0.0)     # the budget ends at once
    monkeypatch.setattr(portfolio_module, "cores", lambda: 2)
    instance = random_instance(1, width=16, height=16, agents=30, **NO_WALLS)
    assert portfolio_module.favourite(instance) == "cbs_fast"
    alone = cbs_fast(instance, time_limit=60)
    result = portfolio(instance, time_limit=60, processes=2)
    assert result.stats["continued"] == "cbs_fast" and result.stats["phase"] == "race"
    assert result.stats["engines"]["cbs_fast (quick)"]["status"] == "forked"
    assert result.status == alone.status == Status.SOLVED and result.sum_of_costs == alone.sum_of_costs
    if result.stats["winner"] == "cbs_fast":
        assert result.plan == alone.plan
        assert result.stats["engine_stats"]["nodes_expanded"] == alone.stats["nodes_expanded"]
    assert_gone(result.stats["engines"])


def test_no_fork_where_the_race_cannot_follow(monkeypatch):
    # One process asked for, or SAT the favourite: the quick phase is not forked.
    monkeypatch.setattr(portfolio_module, "QUICK_SECONDS", 0.0)
    instance = random_instance(1, width=16, height=16, agents=30, **NO_WALLS)
    one = portfolio(instance, time_limit=60, processes=1)
    assert "continued" not in one.stats and one.stats["phase"] == "interleaved" and one.solved
    assert portfolio_module._fork(("cbs_fast", "sat"), prototype("6x3_6a"), None) is None


def test_a_cpu_budget_handler_decides_whether_the_search_goes_on():
    from ozonav.solvers.deadlines import Clock, on_cpu_budget
    over = time.process_time() - 1
    for goes_on in (True, False):
        clock = Clock(None, cpu_at=over)
        with on_cpu_budget(lambda stop=not goes_on: stop):
            assert clock.expired() is not goes_on
        assert (clock.cpu_at is None) is goes_on
    assert Clock(None, cpu_at=over).expired()                       # no handler: over is over


def test_the_favourite_gets_eight_times_the_others_turns_together():
    from ozonav.solvers.schedule import FAVOURITE_SHARE, Turns
    turns = Turns(["cbs_fast", "sat", "joint"], 0.25, lambda engine: os.getpid())
    assert turns._share("cbs_fast") == 0.25 * FAVOURITE_SHARE * 2 and turns._share("sat") == 0.25
    assert FAVOURITE_SHARE >= 8


@single_threaded
def test_a_forked_quick_phase_left_alone_in_the_race_goes_on(monkeypatch):
    # The joint proof drops out on a map too large for it: the forked improved CBS is then the
    # race's only engine, and it must be waited for, not left running beside a fresh search.
    monkeypatch.setattr(portfolio_module, "QUICK_SECONDS", 0.0)
    monkeypatch.setattr(portfolio_module, "cores", lambda: 2)
    monkeypatch.setattr(portfolio_module, "JOINT_MAX_STATES", 0)
    instance = random_instance(1, width=16, height=16, agents=30, **NO_WALLS)
    result = portfolio(instance, time_limit=60, engines=("cbs_fast", "joint"))
    assert result.stats["continued"] == "cbs_fast" and result.stats["phase"] == "race"
    assert result.plan == cbs_fast(instance, time_limit=60).plan
    assert set(result.stats["engines"]) == {"cbs_fast (quick)", "cbs_fast"}
    assert_gone(result.stats["engines"])


@single_threaded
def test_a_fork_that_fails_leaves_the_race_to_start_its_own_process(monkeypatch):
    # No process to be had at the quick phase's end (EAGAIN): the race starts improved CBS afresh.
    real_fork, calls = os.fork, []

    def fork_once_failing():
        calls.append(1)
        if len(calls) == 1:
            raise OSError(11, "Resource temporarily unavailable")
        return real_fork()

    monkeypatch.setattr(os, "fork", fork_once_failing)
    monkeypatch.setattr(portfolio_module, "QUICK_SECONDS", 0.0)
    monkeypatch.setattr(portfolio_module, "cores", lambda: 2)
    instance = random_instance(1, width=16, height=16, agents=30, **NO_WALLS)
    result = portfolio(instance, time_limit=60, processes=2)
    assert calls and "continued" not in result.stats and result.stats["phase"] == "race"
    assert result.solved and result.sum_of_costs == cbs_fast(instance, time_limit=60).sum_of_costs
    assert_gone(result.stats["engines"])
