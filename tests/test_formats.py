"""Map formats: round trips on random grids, the thesis example, and errors that name file and line."""

from __future__ import annotations

import random

import pytest

from conftest import random_instance
from ozonav.errors import InstanceError, MapFormatError, OzonavError
from ozonav.formats import (format_movingai_map, format_ozomap, format_scen, format_text_map, load_instance,
                            name_from_filename, octile_distance, ozomap_filename, parse_movingai_map, parse_ozomap,
                            parse_scen, parse_text_map, read_header, save_instance, size_from_filename)
from ozonav import maps
from ozonav.grid import Grid, Instance, wall

FIGURE_4_4 = """V =
(0,1,0)
(1,0,0)
(2,0,2)
(3,0,0)
(4,0,0)
(5,2,1)
E =
{0,1}
{1,3}
{2,4}
{3,5}
{4,5}
"""

TINY_TEXT = """# a comment
name: tiny
description: two agents
+---+---+---+
| s1     ###|
+   +---+---+
| g1  s2  g2|
+---+---+---+
"""

SEEDS = range(60)


def _without_walls(instance: Instance) -> Instance:
    grid = instance.grid
    return Instance(Grid(grid.width, grid.height, grid.blocked), instance.starts, instance.goals, instance.name)


# --------------------------------------------------------------------------- the thesis format

def test_figure_4_4_is_the_u_shaped_2x3_map():
    inst = parse_ozomap(FIGURE_4_4, width=2, height=3)
    assert inst.grid.size == "2x3" and not inst.grid.blocked
    assert inst.starts == ((0, 0), (1, 2)) and inst.goals == ((1, 2), (0, 1))
    assert inst.grid.walls == {wall((0, 0), (0, 1)), wall((0, 1), (1, 1))}
    assert format_ozomap(inst) == FIGURE_4_4


@pytest.mark.parametrize("seed", SEEDS)
def test_ozomap_round_trip(seed):
    inst = random_instance(random.Random(seed))
    text = format_ozomap(inst)
    assert parse_ozomap(text, width=inst.grid.width, height=inst.grid.height, name=inst.name) == inst


@pytest.mark.parametrize("seed", SEEDS[:20])
def test_ozomap_file_round_trip_through_its_name(tmp_path, seed):
    inst = random_instance(random.Random(seed))
    path = tmp_path / ozomap_filename(inst)
    assert save_instance(inst, path) == [path]
    assert load_instance(path) == inst


def test_ozomap_writer_sorts_edges_and_lists_vertices_in_index_order():
    inst = Instance(Grid(3, 2, blocked={(1, 0)}), [(2, 1)], [(0, 0)])
    assert format_ozomap(inst).splitlines() == [
        "V =", "(0,0,1)", "(2,0,0)", "(3,0,0)", "(4,0,0)", "(5,1,0)", "E =", "{0,3}", "{2,5}", "{3,4}", "{4,5}"]


def test_ozomap_height_defaults_to_the_last_listed_row():
    inst = parse_ozomap("V =\n(0,0,0)\n(3,0,0)\nE =\n", width=2)
    assert inst.grid.size == "2x2" and inst.grid.blocked == {(1, 0), (0, 1)}


def test_ozomap_tolerates_spaces_and_blank_lines():
    inst = parse_ozomap("V =\n( 0 , 1 , 0 )\n\n(1,0,1)\nE =\n{ 0 , 1 }\n", width=2)
    assert inst.starts == ((0, 0),) and inst.grid.has_edge((0, 0), (1, 0))


def test_file_names_give_size_and_name():
    assert size_from_filename("10x2_6a_snake.ozomap") == (10, 2)
    assert size_from_filename("x10x2.ozomap") is None and size_from_filename("10x2snake.ozomap") is None
    assert name_from_filename("2x3_2a_example.ozomap") == "example"
    assert name_from_filename("5x5_rot.mpf") == "rot" and name_from_filename("5x5.mpf") == "5x5"


@pytest.mark.parametrize("text, line, words", [
    ("(0,1,0)\nE =\n", 1, "expected 'V ='"),
    ("V =\n(0,1)\nE =\n", 2, "expected a vertex '(v,s,g)'"),
    ("V =\n(0,-1,0)\nE =\n", 2, "whole numbers"),
    ("V =\n(0,1.5,0)\nE =\n", 2, "whole numbers"),
    ("V =\n(__import__('os'),0,0)\nE =\n", 2, "expected a vertex"),
    ("V =\n(0,0,0)\n(0,0,0)\nE =\n", 3, "vertex 0 is listed twice (first on line 2)"),
    ("V =\n(0,1,0)\n(1,1,1)\nE =\n", 3, "agent 1 has a second start (first on line 2)"),
    ("V =\n(0,1,0)\n(1,0,0)\nE =\n", 2, "agent 1 has a start but no goal"),
    ("V =\n(0,0,1)\n(1,0,0)\nE =\n", 2, "agent 1 has a goal but no start"),
    ("V =\n(0,0,0)\n(1,0,0)\nE =\n{0,2}\n", 5, "vertex 2 is not listed"),
    ("V =\n(0,0,0)\n(1,0,0)\n(3,0,0)\nE =\n{0,3}\n", 6, "joins cells (0, 0) and (1, 1), which are not"),
    ("V =\n(1,0,0)\n(2,0,0)\nE =\n{1,2}\n", 5, "not neighbours"),     # 1 ends row 0, 2 starts row 1
    ("V =\n(0,0,0)\n(1,0,0)\nE =\n{0,1}\n{1,0}\n", 6, "listed twice (first on line 5)"),
    ("V =\n(0,0,0)\nE =\n{0,0}\n", 4, "not neighbours"),
    ("V =\n(0,0,0)\nE =\nV =\n", 4, "unexpected 'V ='"),
    ("V =\n(0,0,0)\nE =\n(1,0,0)\n", 4, "expected an edge"),
    ("V =\n(9,0,0)\nE =\n", 2, "outside the 2x3 grid"),
])
def test_ozomap_errors_name_the_line(text, line, words):
    with pytest.raises(MapFormatError) as caught:
        parse_ozomap(text, width=2, height=3, source="m.ozomap")
    assert caught.value.path == "m.ozomap" and caught.value.line == line
    assert words in str(caught.value) and str(caught.value).startswith(f"m.ozomap:{line}: ")


def test_ozomap_missing_sections_and_gaps_in_agent_numbers():
    with pytest.raises(MapFormatError, match="missing 'E ='"):
        parse_ozomap("V =\n(0,0,0)\n", width=1)
    with pytest.raises(MapFormatError, match="agent 1 is missing"):
        parse_ozomap("V =\n(0,2,0)\n(1,0,2)\nE =\n", width=2)


def test_ozomap_needs_a_width(tmp_path):
    path = tmp_path / "example.ozomap"
    path.write_text(FIGURE_4_4)
    with pytest.raises(MapFormatError, match=r"example.ozomap: the grid width is unknown.*--width"):
        load_instance(path)
    assert load_instance(path, width=2).grid.size == "2x3"
    sized = tmp_path / "2x3_example.mpf"
    sized.write_text(FIGURE_4_4)
    assert load_instance(sized).starts == ((0, 0), (1, 2))
    with pytest.raises(MapFormatError, match="width 3 contradicts the 2x3"):
        load_instance(sized, width=3)


# --------------------------------------------------------------------------- the text format

def test_text_map_reads_walls_blocked_tiles_and_agents():
    inst = parse_text_map(TINY_TEXT, source="tiny.txt")
    assert inst.name == "tiny" and inst.grid.size == "3x2"
    assert inst.grid.blocked == {(2, 0)}
    assert inst.grid.walls == {wall((1, 0), (1, 1))}       # the one next to ### is dropped
    assert inst.starts == ((0, 0), (1, 1)) and inst.goals == ((0, 1), (2, 1))
    assert read_header(TINY_TEXT) == {"name": "tiny", "description": "two agents"}


def test_text_map_tokens_may_be_joined_and_tiles_wide():
    inst = parse_text_map("+------+-+\n| s1g2 |.|\n+      + +\n| S2 G1  |\n+------+-+\n")
    assert inst.starts == ((0, 0), (0, 1)) and inst.goals == ((0, 1), (0, 0))
    assert inst.grid.walls == {wall((0, 0), (1, 0))}


@pytest.mark.parametrize("seed", SEEDS)
def test_text_round_trip(seed):
    inst = random_instance(random.Random(seed))
    text = format_text_map(inst, description="random")
    assert parse_text_map(text) == inst
    assert read_header(text)["description"] == "random"


def test_text_writer_draws_the_tiny_map():
    inst = Instance(Grid(3, 2, {(2, 0)}, {wall((1, 0), (1, 1))}), [(0, 0), (1, 1)], [(0, 1), (2, 1)], "tiny")
    assert format_text_map(inst).splitlines() == [
        "name: tiny",
        "+-----+-----+-----+",
        "| s1        |#####|",
        "+     +-----+-----+",
        "| g1    s2    g2  |",
        "+-----+-----+-----+",
    ]


def test_text_map_agents_ten_and_up_widen_the_tiles():
    cells = [(x, 0) for x in range(11)]
    inst = Instance(Grid(11, 2), cells, [(x, 1) for x in range(11)], "wide")
    text = format_text_map(inst)
    assert "s11" in text and parse_text_map(text) == inst


BAD_TEXT = [
    ("+---+\n|s1 |\n+---+\n", 2, "agent 1 has a start at (0, 0) but no goal"),
    ("+---+---+\n| s1| g1|\n+---+---+\n| s1|   |\n+---+---+\n", 4, "agent 1 has a second start at (0, 1)"),
    ("+---+---+\n| s1|xyz|\n+---+---+\n", 2, "tile (1, 0): cannot read 'xyz'"),
    ("+---+---+\n| s1| g1 |\n+---+---+\n", 2, "is 10 characters long"),
    ("+---+---+\n|  s1 g1|\n+---+---+\n", 2, "column 5: between tiles write '|' for a wall or a space, got '1'"),
    ("+---+---+\n| s1  g1 \n+---+---+\n", 2, "the outer border needs '|'"),
    ("+---+---+\n| s1  g1|\n+- -+---+\n| s2  g2|\n+---+---+\n", 3, "write '---' for a wall or spaces"),
    ("+---+---+\n| s1  g1|\n+   +---+\n", 3, "write '---' for a wall"),
    ("+---+---+\n| s1  g1|\n+---+--+-\n", 3, "expected '+' at column 9"),
    ("+---+\n|s1 |\n+---+\n|g1 |\n", 4, "alternates"),
    ("+---+---+\n|#s1| g1|\n+---+---+\n", 2, "cannot read '#s1'"),
    ("+---+---+\n|s0 | g0|\n+---+---+\n", 2, "numbered from 1"),
    ("+---+---+\n| s2| g2|\n+---+---+\n", None, "agent 1 is missing"),
    ("name: x\nsize: 3\n+---+\n|   |\n+---+\n", 2, "unknown header 'size'"),
    ("name: x\nname: y\n+---+\n|   |\n+---+\n", 2, "'name:' is given twice"),
    ("what is this\n+---+\n|   |\n+---+\n", 1, "expected 'name: ...'"),
    ("+---+\n|   |\n\n+---+\n", 4, "one block of lines"),
    ("+---+\n|   |\n+---+\nafter\n", 4, "a drawing line starts with"),
    ("name: x\n", None, "no drawing"),
    ("++\n||\n++\n", 1, "two '+' corners touch"),
]


@pytest.mark.parametrize("text, line, words", BAD_TEXT)
def test_text_errors_name_file_and_line(text, line, words):
    with pytest.raises(MapFormatError) as caught:
        parse_text_map(text, source="bad.txt")
    assert caught.value.path == "bad.txt" and caught.value.line == line
    assert words in str(caught.value)


def test_text_two_agents_sharing_a_goal_name_the_file():
    with pytest.raises(InstanceError, match=r"^bad.txt: agents 1 and 2 share the goal \(1, 0\)"):
        parse_text_map("+----+----+\n| s1 |g1g2|\n+----+----+\n| s2 |    |\n+----+----+\n", source="bad.txt")


# --------------------------------------------------------------------------- MovingAI

MAP = "type octile\nheight 3\nwidth 4\nmap\n..@.\nT.GS\n.O.W\n"


def test_movingai_map_tiles():
    grid = parse_movingai_map(MAP)
    assert grid.size == "4x3" and grid.blocked == {(2, 0), (0, 1), (1, 2), (3, 2)}
    assert format_movingai_map(grid) == "type octile\nheight 3\nwidth 4\nmap\n..@.\n@...\n.@.@\n"


@pytest.mark.parametrize("seed", SEEDS)
def test_movingai_round_trip(tmp_path, seed):
    inst = _without_walls(random_instance(random.Random(seed), walls=0))
    path = tmp_path / f"{inst.name}.map"
    written = save_instance(inst, path)
    assert written == ([path, path.with_suffix(".scen")] if inst.num_agents else [path])
    back = load_instance(path, scen=written[1] if inst.num_agents else None)
    assert back == inst


def test_scenario_first_k_agents_and_octile_lengths():
    grid = Grid(4, 4, blocked={(1, 1)})
    inst = Instance(grid, [(0, 0), (3, 3), (0, 3)], [(2, 2), (3, 1), (3, 0)])
    text = format_scen(inst, map_name="m.map")
    rows = [line.split("\t") for line in text.splitlines()[1:]]
    lengths = [float(r[8]) for r in rows]
    # no diagonal step may touch the blocked (1,1): (0,0)->(2,2) goes round it in 4 straight steps
    assert lengths == pytest.approx([4, 2, 2 + 2 * 2 ** 0.5], abs=1e-8)
    assert [int(r[0]) for r in rows] == [int(x // 4) for x in lengths]
    starts, goals = parse_scen(text, grid, agents=2)
    assert starts == [(0, 0), (3, 3)] and goals == [(2, 2), (3, 1)]


def test_octile_distance_matches_movingai_lengths():
    # two lines of MovingAI's empty-8-8-even-10.scen: (1,0)->(6,1) 5.41421356, (5,5)->(7,3) 2.82842712
    assert round(octile_distance(Grid(8, 8), (1, 0), (6, 1)), 8) == 5.41421356
    assert round(octile_distance(Grid(8, 8), (5, 5), (7, 3)), 8) == 2.82842712


def test_octile_distance_unreachable_is_zero():
    assert octile_distance(Grid(3, 1, blocked={(1, 0)}), (0, 0), (2, 0)) == 0.0


def test_movingai_refuses_walls():
    with pytest.raises(MapFormatError, match="no walls"):
        format_movingai_map(Grid(2, 1, walls={wall((0, 0), (1, 0))}))


@pytest.mark.parametrize("text, line, words", [
    ("typo octile\nheight 1\nwidth 1\nmap\n.\n", 1, "expected 'type octile'"),
    ("type octile\nheight x\nwidth 1\nmap\n.\n", 2, "expected 'height N'"),
    ("type octile\nheight 1\nwidth 0\nmap\n.\n", 3, "expected 'width N'"),
    ("type octile\nheight 1\nwidth 1\nmop\n.\n", 4, "expected 'map'"),
    ("type octile\nheight 2\nwidth 2\nmap\n..\n.\n", 6, "row 1 has 1 tiles"),
    ("type octile\nheight 2\nwidth 2\nmap\n..\n.x\n", 6, "column 2: unknown tile 'x'"),
    ("type octile\nheight 3\nwidth 1\nmap\n.\n.\n", 7, "height 3 but 2 rows"),
])
def test_movingai_map_errors(text, line, words):
    with pytest.raises(MapFormatError) as caught:
        parse_movingai_map(text, source="m.map")
    assert caught.value.line == line and words in str(caught.value) and str(caught.value).startswith("m.map:")


@pytest.mark.parametrize("body, line, error, words", [
    ("0\tm\t3\t1\t0\t0\t2\t0\t2\n0\tm\t3\t1\t0\t0\t1\t0\t1\n", 3, InstanceError,
     "agents 1 and 2 share the start (0, 0)"),
    ("0\tm\t3\t1\t1\t0\t2\t0\t1\n", 2, InstanceError, "start (1, 0) is a blocked cell"),
    ("0\tm\t3\t1\t0\t0\t5\t0\t1\n", 2, InstanceError, "goal (5, 0) lies outside"),
    ("0\tm\t3\t1\t0\t0.5\t2\t0\t1\n", 2, MapFormatError, "whole numbers"),
    ("0\tm\t3\t1\t0\t0\t2\n", 2, MapFormatError, "expected 9 tab-separated fields"),
    ("0\tm\t4\t1\t0\t0\t2\t0\t2\n", 2, MapFormatError, "for a 4x1 map, the map is 3x1"),
])
def test_scenario_errors(body, line, error, words):
    grid = Grid(3, 1, blocked={(1, 0)})
    with pytest.raises(error) as caught:
        parse_scen("version 1\n" + body, grid, source="s.scen")
    assert caught.value.line == line and words in str(caught.value) and str(caught.value).startswith("s.scen:")
    with pytest.raises(MapFormatError, match="s.scen:1: expected 'version 1'"):
        parse_scen(body, grid, source="s.scen")


def test_scenario_with_too_few_agents(tmp_path):
    (tmp_path / "m.map").write_text("type octile\nheight 1\nwidth 3\nmap\n...\n")
    (tmp_path / "m.scen").write_text("version 1\n0\tm.map\t3\t1\t0\t0\t2\t0\t2\n")
    assert load_instance(tmp_path / "m.map", scen=tmp_path / "m.scen").num_agents == 1
    assert load_instance(tmp_path / "m.map").num_agents == 0
    with pytest.raises(InstanceError, match="asked for 2 agents, the scenario has 1"):
        load_instance(tmp_path / "m.map", scen=tmp_path / "m.scen", agents=2)


# --------------------------------------------------------------------------- dispatch

def test_load_instance_by_bundled_name_and_agents():
    assert load_instance("snake").num_agents == 6
    assert load_instance("snake", agents=2).starts == load_instance("snake").starts[:2]


@pytest.mark.parametrize("call, words", [
    (lambda d: load_instance(d / "missing.txt"), "missing.txt: no such map file"),
    (lambda d: load_instance("no_such_map_name"), "no such file, and no bundled map"),
    (lambda d: load_instance(d / "m.png"), "unknown map extension '.png'"),
    (lambda d: load_instance(d / "t.txt", width=3), "a width only applies to .ozomap"),
    (lambda d: load_instance(d / "t.txt", scen=d / "s.scen"), "only applies to MovingAI .map"),
    (lambda d: load_instance(d / "t.txt", agents=5), "asked for 5 agents, the instance has 1"),
    (lambda d: load_instance(d / "t.txt", agents=-1), "whole number >= 0"),
    (lambda d: load_instance(d / "m.map", scen=d / "nope.scen"), "nope.scen: no such scenario file"),
    (lambda d: save_instance(Instance(Grid(1, 1), (), ()), d / "m.json"), "unknown map extension '.json'"),
])
def test_load_errors_are_ozonav_errors_naming_the_file(tmp_path, call, words):
    (tmp_path / "t.txt").write_text("+---+---+\n| s1| g1|\n+---+---+\n")
    (tmp_path / "m.png").write_bytes(b"\x89PNG")
    (tmp_path / "m.map").write_text("type octile\nheight 1\nwidth 1\nmap\n.\n")
    with pytest.raises(OzonavError) as caught:
        call(tmp_path)
    assert words in str(caught.value)


def test_non_utf8_file_is_a_map_error(tmp_path):
    path = tmp_path / "bad.txt"
    path.write_bytes(b"\xff\xfe+---+")
    with pytest.raises(MapFormatError, match="bad.txt: the map file is not UTF-8"):
        load_instance(path)


def test_text_file_takes_its_file_name_without_a_header(tmp_path):
    path = tmp_path / "4x1_1a_hall.txt"
    path.write_text("+-+-+-+-+\n|s1 g1  |\n+-+-+-+-+\n".replace("|s1 g1  |", "|s|g| | |"))
    with pytest.raises(MapFormatError, match=r"4x1_1a_hall.txt:2: tile \(0, 0\): cannot read 's'"):
        load_instance(path)
    path.write_text("+--+--+--+--+\n|s1|g1|  |  |\n+--+--+--+--+\n")
    assert load_instance(path).name == "hall"


# --------------------------------------------------------------------------- fuzzing: errors, never crashes

def _mutated_texts(text: str, rng: random.Random, count: int):
    alphabet = "+-|# sg0123456789.\n(){},=VEx@T"
    for _ in range(count):
        chars = list(text)
        for _ in range(rng.randint(1, 4)):
            i = rng.randrange(len(chars))
            action = rng.randrange(3)
            if action == 0:
                chars[i] = rng.choice(alphabet)
            elif action == 1:
                del chars[i]
            else:
                chars.insert(i, rng.choice(alphabet))
        yield "".join(chars)


@pytest.mark.parametrize("seed", range(10))
def test_damaged_files_raise_ozonav_errors_only(seed):
    rng = random.Random(seed)
    inst = random_instance(rng)
    grid = inst.grid
    flat = Grid(grid.width, grid.height, grid.blocked)
    readers = [
        (format_text_map(inst), lambda t: parse_text_map(t, source="m.txt")),
        (format_ozomap(inst), lambda t: parse_ozomap(t, width=grid.width, source="m.ozomap")),
        (format_movingai_map(flat), lambda t: parse_movingai_map(t, source="m.map")),
        (format_scen(Instance(flat, inst.starts, inst.goals), map_name="m.map"),
         lambda t: parse_scen(t, flat, source="m.scen")),
    ]
    for text, read in readers:
        for damaged in _mutated_texts(text, rng, 60):
            try:
                read(damaged)
            except OzonavError as e:
                assert e.path is not None and str(e).startswith(e.path)


@pytest.mark.parametrize("seed", range(20))
def test_formats_agree_with_each_other(seed):
    inst = random_instance(random.Random(seed))
    via_ozomap = parse_ozomap(format_ozomap(inst), width=inst.grid.width, height=inst.grid.height)
    assert parse_text_map(format_text_map(via_ozomap)) == Instance(inst.grid, inst.starts, inst.goals)


def test_saving_into_a_missing_folder_is_a_located_error(tmp_path):
    inst = Instance(Grid(2, 1), [(0, 0)], [(1, 0)])
    for name in ("m.txt", "2x1_m.ozomap", "m.map"):
        with pytest.raises(MapFormatError, match=f"{name}: cannot write the map file: No such file"):
            save_instance(inst, tmp_path / "missing" / name)


def test_a_typo_of_a_bundled_name_gets_a_hint_from_python_too():
    with pytest.raises(MapFormatError, match="did you mean 'snake'"):
        maps.load("snak")
