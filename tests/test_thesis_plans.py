"""The bundled thesis experiment plans: Table 5.2 counts, optimal sums of costs, prototype files."""

from __future__ import annotations

import hashlib

import pytest

from ozonav import maps
from ozonav.errors import PlanError
from ozonav.maneuvers import maneuver_report
from ozonav.oscillations import count_oscillations
from ozonav.solvers.cbs import cbs
from ozonav.solvers.cbs_fast import cbs_fast
from ozonav.validate import plan_findings

# Thesis Table 5.2: plan -> (turns, U-turn Color Codes, waits on a turn). rotation_robust is not in
# the table: the thesis found it identical to the classic plan, and so do we.
TABLE_5_2 = {
    "snake": (12, 0, 0), "snake_robust": (12, 0, 0), "rotation": (20, 0, 0),
    "swap": (10, 0, 1), "swap_robust": (9, 0, 3), "ordering": (5, 1, 0), "ordering_robust": (3, 1, 2),
    "evacuation": (26, 0, 1), "evacuation_robust": (25, 0, 1),
    "roundabout": (33, 0, 0), "roundabout_robust": (30, 0, 1),
}
PLANS = sorted([*TABLE_5_2, "rotation_robust"])

# The prototype's stored plans (thesis-experiments/plans), bundled byte for byte under the table's
# names: SHA-256 of the published files.
PROTOTYPE_PLANS = {
    "evacuation": ("evac.json", "2cf2d8a04c89278fb67bfe2456f2bdd539e2f3c54e711489e0398eb859cb3d3f"),
    "evacuation_robust": ("evac_robust.json", "d92010d0d320d37d7eb1f533a213fc04e5b083be83ae3ba63af7ad5e229bac46"),
    "roundabout": ("roundabout.json", "694cc0ece3f0f7d45a3bf9d1daf6007bb40a1a52f2b61914518bb74fa0f3e8aa"),
    "roundabout_robust": ("roundabout_robust.json",
                          "01c4e8bc71130c7c71e278d2841db0b3d4ee70b2945b92051c57dce7f4f31b2d"),
    "swap": ("swap.json", "df5cd5917ac0636ad9f1108dc89ee27262797ccd8776ad02236007043914983b"),
    "swap_robust": ("swap_robust.json", "1fb3fdd9411f3498e732f63592dc8c83913efe8a6c6962aeab9c93be1f770871"),
}
# Optimal sums of costs: the thesis's for snake, rotation, ordering (boOX plans, not stored) and
# the stored plans' maps (thesis-experiments README); 1-robust optima as our solvers find them.
SOC = {"snake": 84, "rotation": 32, "ordering": 15, "swap": 49, "evacuation": 76, "roundabout": 69,
       "snake_robust": 99, "rotation_robust": 32, "ordering_robust": 21, "swap_robust": 53,
       "evacuation_robust": 91, "roundabout_robust": 75}


def robust(name: str) -> int:
    return 1 if name.endswith("_robust") else 0


def test_the_twelve_plans_are_bundled():
    assert maps.plan_names() == PLANS


@pytest.mark.parametrize("name", PLANS)
def test_plan_is_valid_on_its_map_and_has_no_oscillation(name):
    instance, plan = maps.experiment(name)
    assert instance.name == name.removesuffix("_robust")
    assert plan_findings(instance, plan, robust=robust(name)) == []
    assert count_oscillations(plan) == 0
    assert maneuver_report(plan).total.sum_of_costs == SOC[name]


@pytest.mark.parametrize("name", sorted(TABLE_5_2))
def test_counts_are_table_5_2(name):
    c = maneuver_report(maps.plan(name)).total
    turns, codes, waits_on_turn = TABLE_5_2[name]
    if name == "evacuation":
        # The thesis's own miscount: its stored plan has 27 turns without a wait, the table says 26.
        assert c.turns == 27 == turns + 1
    else:
        assert c.turns == turns
    assert (c.color_codes, c.waits_on_turn) == (codes, waits_on_turn)


def test_rotation_robust_is_the_classic_plan():
    assert maps.plan("rotation_robust") == maps.plan("rotation")


@pytest.mark.parametrize("name", sorted(PROTOTYPE_PLANS))
def test_stored_plans_are_the_prototype_files(name):
    original, sha256 = PROTOTYPE_PLANS[name]
    file = maps.plan_folder() / f"{name}.json"
    assert hashlib.sha256(file.read_bytes()).hexdigest() == sha256, original


@pytest.mark.parametrize("name", ["snake", "rotation", "ordering", "snake_robust", "rotation_robust",
                                  "ordering_robust"])
def test_our_plans_are_optimal(name):
    # Checked against plain CBS (another implementation than the cbs_fast that made them).
    instance, plan = maps.experiment(name)
    assert maneuver_report(plan).total.sum_of_costs == cbs(instance, robust=robust(name)).sum_of_costs


@pytest.mark.parametrize("name", ["swap", "evacuation", "roundabout"])
def test_stored_classic_plans_are_optimal(name):
    instance, plan = maps.experiment(name)
    assert maneuver_report(plan).total.sum_of_costs == cbs_fast(instance).sum_of_costs


def test_the_ordering_plan_is_the_solvers_with_one_wait_moved_off_a_turn():
    instance, plan = maps.experiment("ordering")
    solved = cbs_fast(instance).plan
    assert maneuver_report(solved).total.sum_of_costs == 15
    # agent 2 waits on its start instead of on its turn tile (1, 2): Table 5.2 counts no wait on a turn
    assert plan[1] == [(0, 2), (0, 2), (1, 2), (1, 1), (2, 1), (3, 1)]


def test_unknown_plan_names_say_what_is_bundled():
    with pytest.raises(PlanError, match="no bundled plan named 'swap_robst'; did you mean 'swap_robust'"):
        maps.plan("swap_robst")


@pytest.mark.parametrize("name", sorted(TABLE_5_2))
def test_report_command_prints_table_5_2(capsys, name):
    import json

    from ozonav.cli import main
    map_name = name.removesuffix("_robust")
    assert main(["report", map_name, str(maps.plan_folder() / f"{name}.json"), "--json"]) == 0
    total = json.loads(capsys.readouterr().out)["total"]
    turns, codes, waits_on_turn = TABLE_5_2[name]
    turns += name == "evacuation"          # the thesis's miscount, as above
    assert (total["turns"], total["color_codes"], total["waits_on_turn"]) == (turns, codes, waits_on_turn)
