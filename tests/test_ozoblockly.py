"""The OzoBlockly programs: structure of the XML, speeds, memorized paths, committed files."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from ozonav.cli.ozoblockly import main
from ozonav.display.config import DisplayConfig
from ozonav.display.version4 import Version4, curve_head_speed, program_speeds
from ozonav.errors import ConfigError, PlanError
from ozonav.ozoblockly import (COMMITTED_FILES, LINE_FLAG, THESIS_SPEEDS, WAY_BLOCK, Step, block_counts, default_speeds,
                               eso_ozonav_program, export_plan, heading_at_start, memorized_program,
                               memorized_steps, read_ozocode, to_ozocode)

REPO = Path(__file__).resolve().parent.parent


def parsed(root: ET.Element) -> ET.Element:
    """What the editor sees: the written text parsed back (namespace included)."""
    return ET.fromstring(to_ozocode(root))


def tag(node: ET.Element) -> str:
    return node.tag.rsplit("}", 1)[-1]


def child(node: ET.Element, kind: str, name: str | None = None) -> ET.Element:
    found = [c for c in node if tag(c) == kind and (name is None or c.get("name") == name)]
    assert len(found) == 1, f"expected one <{kind} name={name}> in <block type={node.get('type')}>"
    return found[0]


def inner(node: ET.Element, kind: str, name: str | None = None) -> ET.Element:
    """The block inside a value/statement/next of ``node``."""
    return child(child(node, kind, name), "block")


def sequence(first: ET.Element) -> list[ET.Element]:
    """A statement chain followed through <next>."""
    out = [first]
    while any(tag(c) == "next" for c in out[-1]):
        out.append(inner(out[-1], "next"))
    return out


def field(node: ET.Element, name: str) -> str:
    return child(node, "field", name).text


def test_root_is_a_blockly_workspace():
    root = parsed(eso_ozonav_program())
    assert root.tag == "{http://www.w3.org/1999/xhtml}xml"
    assert [b.get("type") for b in root] == ["controls_repeat_forever", "procedures_defreturn"]


@pytest.mark.parametrize("way_test", ["block", "color"])
def test_main_loop_follows_algorithm_4(way_test):
    loop = parsed(eso_ozonav_program(way_test=way_test))[0]
    body = [b.get("type") for b in sequence(inner(loop, "statement", "BRANCH"))]
    assert body[-3:] == ["system_set_lf_speed", "controls_if", "ozobot_go_to_next_intersection"]
    branch = sequence(inner(loop, "statement", "BRANCH"))[-2]
    assert child(branch, "mutation").attrib == {"else": "1"}
    straight = inner(branch, "statement", "DO0")
    assert (straight.get("type"), field(straight, "DIRECTION")) == ("ozobot_choose_way_at_intersection",
                                                                    "DIRECTION_FORWARD")
    assert inner(branch, "statement", "ELSE").get("type") == "ozobot_stopMotors"
    test = inner(branch, "value", "IF0")
    if way_test == "block":
        assert (test.get("type"), field(test, "DIRECTION")) == (WAY_BLOCK, "DIRECTION_FORWARD")
    else:  # only confirmed blocks: "a line is under me" = the speed is not the white one
        assert (test.get("type"), field(test, "OP")) == ("logic_compare", "NEQ")
        assert field(inner(test, "value", "B"), "NUM") == "21"


def test_with_white_at_a_line_speed_the_confirmed_blocks_program_notes_the_line_in_a_variable():
    # Version 4 sets off on white at the blue speed, so "the speed is not white's" cannot tell a
    # line from none: the speed function sets onLine (1 on red, black, blue; 0 otherwise).
    root = parsed(eso_ozonav_program({"red": 38, "black": 31, "blue": 25, "white": 25}, way_test="color"))
    branch = sequence(inner(root[0], "statement", "BRANCH"))[-2]
    test = inner(branch, "value", "IF0")
    assert (test.get("type"), field(test, "OP")) == ("logic_compare", "EQ")
    assert field(inner(test, "value", "A"), "VAR") == LINE_FLAG and field(inner(test, "value", "B"), "NUM") == "1"
    _, choose = sequence(inner(root[1], "statement", "STACK"))
    flags = []
    for body in [f"DO{i}" for i in range(3)] + ["ELSE"]:
        speed, flag = sequence(inner(choose, "statement", body))
        assert field(flag, "VAR") == LINE_FLAG
        flags.append(field(inner(flag, "value", "VALUE"), "NUM"))
    assert flags == ["1", "1", "1", "0"]
    assert speed_table(root) == {"red": 38, "black": 31, "blue": 25, "white": 25}
    # With a white speed of its own the program has no such variable (the thesis's files).
    assert LINE_FLAG not in ET.tostring(eso_ozonav_program(way_test="color"), encoding="unicode")


def test_the_speed_comes_from_the_speed_function():
    root = parsed(eso_ozonav_program())
    set_speed = sequence(inner(root[0], "statement", "BRANCH"))[0]
    call = inner(set_speed, "value", "LF_SPEED_MMPS")
    assert call.get("type") == "procedures_callreturn"
    assert child(call, "mutation").get("name") == field(root[1], "NAME") == "getSpeedFromLineColor"


def speed_table(root: ET.Element) -> dict[str, int]:
    """Color -> speed, read off the speed function's if / else-if / else."""
    names = {"#ff0000": "red", "#000000": "black", "#0000ff": "blue"}
    read, choose = sequence(inner(root[1], "statement", "STACK"))
    assert inner(read, "value", "VALUE").get("type") == "system_get_surface_color"
    assert child(choose, "mutation").attrib == {"elseif": "2", "else": "1"}
    table = {}
    for i in range(3):
        test = inner(choose, "value", f"IF{i}")
        assert field(test, "OP") == "EQ"
        color = field(inner(test, "value", "B"), "INDEXED_COLOR")
        table[names[color]] = int(field(inner(inner(choose, "statement", f"DO{i}"), "value", "VALUE"), "NUM"))
    table["white"] = int(field(inner(inner(choose, "statement", "ELSE"), "value", "VALUE"), "NUM"))
    assert field(inner(root[1], "value", "RETURN"), "VAR") == "speed"
    return table


def test_thesis_speeds_by_default():
    assert speed_table(parsed(eso_ozonav_program())) == {"red": 37, "black": 30, "blue": 23, "white": 21}


def test_speeds_are_rounded_to_ozobot_integers():
    root = parsed(eso_ozonav_program({"red": 44.6, "black": 36, "blue": 27.5, "white": 25, "green": 999}))
    assert speed_table(root) == {"red": 45, "black": 36, "blue": 28, "white": 25}


@pytest.mark.parametrize("bad", [0, 128, -5, float("nan"), "fast", True])
def test_speeds_outside_the_ozobot_range_are_refused(bad):
    with pytest.raises(ConfigError, match="red speed"):
        eso_ozonav_program({**THESIS_SPEEDS, "red": bad})


def test_a_missing_color_is_named():
    with pytest.raises(ConfigError, match="missing blue"):
        eso_ozonav_program({"red": 37, "black": 30, "white": 21})


def test_speeds_follow_the_display_configuration():
    # On the default display the program is thesis Algorithm 5 as printed: a robot of the inferred
    # gain (30.86 / 30) set to black 30 drives the head's 50 mm per 1.62 s.
    assert default_speeds() == dict(THESIS_SPEEDS)
    slow = default_speeds(DisplayConfig(step_time_s=2.5))        # 20 mm/s driven on black
    assert slow == {"red": 24, "black": 19, "blue": 15, "white": 14}
    assert speed_table(parsed(eso_ozonav_program(slow))) == slow
    # A robot measured to drive what it is set to gets the driven speeds themselves.
    assert default_speeds(gain=1.0) == {"red": 38, "black": 31, "blue": 24, "white": 22}
    assert default_speeds(DisplayConfig(step_time_s=50 / 30), gain=1.0) == dict(THESIS_SPEEDS)


def test_output_is_deterministic():
    assert to_ozocode(eso_ozonav_program()) == to_ozocode(eso_ozonav_program())


@pytest.mark.parametrize("name", sorted(COMMITTED_FILES))
def test_committed_files_regenerate_byte_for_byte(name, tmp_path):
    assert main(["--out", str(tmp_path)]) == 0
    committed = REPO / "ozoblockly" / name
    assert (tmp_path / name).read_bytes() == committed.read_bytes(), \
        "regenerate with `python -m ozonav.ozoblockly` and commit"
    assert speed_table(read_ozocode(committed)) == default_speeds(version=COMMITTED_FILES[name][1])


def test_the_committed_programs_hold_the_speeds_the_simulator_sets():
    """One truth (issue #20): the .ozocode a lecturer loads is the program the simulator runs."""
    from ozonav.grid import Grid, Instance
    from ozonav.sim import RobotSpec, run_once
    from ozonav.sim.behaviours import thesis_program
    seen = []

    def spy(bot):
        seen.append((dict(bot.speeds), {c: bot.robot.spec.drives_mm_s(v) for c, v in bot.speeds.items()}))
        yield from thesis_program(bot)

    inst = Instance(Grid(2, 1), starts=[(0, 0)], goals=[(1, 0)])
    for version, v4 in ((3, None), (4, None), (4, Version4.off())):
        run_once(inst, [[(0, 0), (1, 0)]], version=version, v4=v4, noise="none", behaviour=spy)
    (v3, v3_driven), (v4, v4_driven), (v4_off, _) = seen
    files = {name: speed_table(read_ozocode(REPO / "ozoblockly" / name)) for name in COMMITTED_FILES}
    for name, (_, version) in COMMITTED_FILES.items():
        assert files[name] == (v3 if version == 3 else v4), name
    assert v3 == v4_off == dict(THESIS_SPEEDS)                    # Algorithm 5 as printed
    # What the robots drive: the set speeds times the body's gain, the display's speeds within
    # the rounding of whole numbers.
    for driven, wanted in ((v3_driven, program_speeds(DisplayConfig(), 3)), (v4_driven, program_speeds(DisplayConfig(), 4))):
        assert all(abs(driven[c] - wanted[c]) <= 0.5 * RobotSpec().speed_gain for c in wanted)
    # Version 4 sets off at the blue speed; red, black and blue are the thesis program's.
    assert v4["white"] == v4["blue"] == v3["blue"] > v3["white"]
    assert {c: v4[c] for c in ("red", "black", "blue")} == {c: v3[c] for c in ("red", "black", "blue")}
    # A robot of another gain runs the program generated for that gain.
    seen.clear()
    run_once(inst, [[(0, 0), (1, 0)]], version=3, noise="none", behaviour=spy, spec=RobotSpec(speed_gain=1.0))
    assert seen[0][0] == default_speeds(gain=1.0)
    # With the faster blue switched on, the robot drives at least the curve's head speed.
    fast = program_speeds(DisplayConfig(), 4, Version4(blue_at_curve_speed=True))
    assert fast["blue"] == fast["white"] == 25 > curve_head_speed(DisplayConfig()) > program_speeds(DisplayConfig(), 3)["blue"]


def test_the_gain_goes_into_every_program(tmp_path):
    assert main(["--out", str(tmp_path), "--gain", "1"]) == 0
    for name in COMMITTED_FILES:
        assert speed_table(read_ozocode(tmp_path / name))["black"] == 31
    with pytest.raises(ConfigError, match="speed gain"):
        default_speeds(gain=0)


def test_one_program_per_display_version_named_for_it_of_confirmed_blocks_only():
    assert {name: version for name, (_, version) in COMMITTED_FILES.items()} == {
        "eso-ozonav-v3.ozocode": 3, "eso-ozonav-v4.ozocode": 4}
    assert sorted(p.name for p in (REPO / "ozoblockly").glob("*.ozocode")) == sorted(COMMITTED_FILES)
    for name in COMMITTED_FILES:
        assert WAY_BLOCK not in block_counts(read_ozocode(REPO / "ozoblockly" / name)), name


def test_speed_overrides_go_into_every_program(tmp_path):
    assert main(["--out", str(tmp_path), "--blue", "26"]) == 0
    for name in COMMITTED_FILES:
        assert speed_table(read_ozocode(tmp_path / name))["blue"] == 26


# --- memorized paths -----------------------------------------------------------------------

def test_heading_is_the_first_move():
    assert heading_at_start([(1, 1), (1, 1), (0, 1)]) == (-1, 0)
    assert heading_at_start([(1, 1)]) == (1, 0)


@pytest.mark.parametrize("path, actions", [
    ([(0, 0), (1, 0), (2, 0)], ["forward", "forward"]),
    ([(0, 0), (1, 0), (1, 1)], ["forward", "right"]),        # facing right, turning down: right
    ([(0, 1), (1, 1), (1, 0)], ["forward", "left"]),         # facing right, turning up: left
    ([(1, 1), (1, 0), (0, 0)], ["forward", "left"]),         # facing up, turning left: left
    ([(0, 0), (1, 0), (0, 0)], ["forward", "back"]),
    ([(0, 0), (0, 0), (0, 0), (0, 1), (0, 1)], ["wait", "forward"]),
])
def test_steps_are_relative_to_the_heading(path, actions):
    assert [s.action for s in memorized_steps(path)] == actions


def test_waits_merge_and_goal_waits_drop():
    assert memorized_steps([(0, 0), (0, 0), (0, 0), (1, 0), (1, 0), (1, 0)]) == [Step("wait", 0, 2),
                                                                              Step("forward", 2)]


def test_a_jump_is_a_plan_error():
    with pytest.raises(PlanError, match="time 0"):
        memorized_steps([(0, 0), (2, 0)])


def test_memorized_program_starts_on_red_and_runs_the_steps():
    root = parsed(memorized_program([(0, 0), (1, 0), (1, 0), (1, 1), (1, 0)], speed=25, step_ms=1000))
    assert len(root) == 1
    blocks = sequence(root[0])
    wait = blocks[0]
    assert (wait.get("type"), field(wait, "MODE")) == ("controls_whileUntil", "WHILE")
    test = inner(wait, "value", "BOOL")
    assert field(test, "OP") == "NEQ"
    assert inner(test, "value", "A").get("type") == "system_get_surface_color"
    assert field(inner(test, "value", "B"), "INDEXED_COLOR") == "#ff0000"
    assert field(inner(blocks[1], "value", "LF_SPEED_MMPS"), "NUM") == "25"
    kinds = [(b.get("type"), (field(b, "DIRECTION") if b.get("type") == "ozobot_choose_way_at_intersection"
                              else "")) for b in blocks[2:]]
    assert kinds == [
        ("ozobot_choose_way_at_intersection", "DIRECTION_FORWARD"), ("ozobot_go_to_next_intersection", ""),
        ("system_delay", ""),
        ("ozobot_choose_way_at_intersection", "DIRECTION_RIGHT"), ("ozobot_go_to_next_intersection", ""),
        ("system_rotate", ""), ("system_rotate", ""),
        ("ozobot_choose_way_at_intersection", "DIRECTION_FORWARD"), ("ozobot_go_to_next_intersection", ""),
        ("ozobot_stopMotors", ""),
    ]
    assert field(inner(blocks[4], "value", "TIME_DELAY"), "NUM") == "100"


def test_every_number_fits_an_ozobot_integer():
    root = memorized_program([(0, 0)] * 20 + [(0, 1)], speed=30, step_ms=1620)
    numbers = [int(n.text) for n in root.iter("field") if n.get("name") == "NUM"]
    assert max(numbers) <= 127
    delays = [int(field(inner(b, "value", "TIME_DELAY"), "NUM")) for b in root.iter("block")
              if b.get("type") == "system_delay"]
    assert sum(delays) == 19 * 162


def test_export_plan_writes_one_program_per_robot(tmp_path):
    plan = [[(0, 0), (1, 0)], [(2, 0), (2, 0), (2, 1)]]
    files = export_plan(plan, tmp_path, speed=30)
    assert [f.name for f in files] == ["robot-01.ozocode", "robot-02.ozocode"]
    assert block_counts(read_ozocode(files[1]))["system_delay"] == 2  # 1733 ms = 127 + 46 ticks


def test_export_plan_names_the_agent(tmp_path):
    with pytest.raises(PlanError, match="agent 2: time 1"):
        export_plan([[(0, 0)], [(0, 0), (0, 1), (1, 2)]], tmp_path)


def test_line_grid_has_a_line_per_edge_and_a_red_start_flash():
    from ozonav.display.scene import color_at, scene_at
    from ozonav.grid import Grid, Instance, wall
    from ozonav.ozoblockly import line_grid_timeline
    inst = Instance(Grid(3, 2, blocked={(2, 1)}, walls={wall((0, 0), (1, 0))}), [(0, 0)], [(2, 0)])
    tl = line_grid_timeline(inst, flash_s=0.3)
    centre = lambda c: ((c[0] + 0.5) * 50, (c[1] + 0.5) * 50)                    # noqa: E731
    after = scene_at(tl, 1.0)
    assert color_at(after, centre((1, 1))) == (0, 0, 0)                        # an intersection
    between = lambda a, b: ((centre(a)[0] + centre(b)[0]) / 2, (centre(a)[1] + centre(b)[1]) / 2)  # noqa: E731
    assert color_at(after, between((1, 0), (2, 0))) == (0, 0, 0)              # an edge has its line
    assert color_at(after, (70, 25)) == (255, 255, 255)                       # no line across the wall
    assert color_at(after, centre((2, 1))) == (205, 205, 205)                  # nor into a blocked tile
    for t in (0.0, 0.29):
        assert color_at(scene_at(tl, t), centre((1, 1))) == (255, 0, 0)       # the start flash, over lines
    assert color_at(scene_at(tl, -0.5), centre((1, 1))) == (0, 0, 0)         # before Start: no flash
    with pytest.raises(ConfigError, match="flash_s"):
        line_grid_timeline(inst, flash_s=0)
