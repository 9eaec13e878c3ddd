"""Property-based fuzz (hypothesis) over the map formats and plan files, a few seconds in all.

Any text or JSON value either reads or raises an OzonavError naming the source; anything the
writers write reads back as the same value; a valid file with a few characters changed never
escapes as another exception.
"""

from __future__ import annotations

import json

from hypothesis import HealthCheck, given, settings, strategies as st

from ozonav.errors import OzonavError
from ozonav.formats import (format_movingai_map, format_ozomap, format_scen, format_text_map, parse_movingai_map,
                            parse_ozomap, parse_scen, parse_text_map)
from ozonav.grid import Grid, Instance
from ozonav.plan import plan_from_json, read_plan, write_plan

FAST = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

# Characters the formats use, plus a few that they do not (non-ASCII digits, a BOM, control codes).
ALPHABET = st.sampled_from(list("+-| sSgG0123456789().,{}=VE@.TWOG\n\t\r#:xyz") + ["\u0663", "\ufeff", "\x00", "é"])
TEXT = st.text(ALPHABET, max_size=200)
JSON = st.recursive(st.none() | st.booleans() | st.integers(-5, 10**30) | st.floats() | st.text(max_size=3),
                    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.sampled_from(["paths", "x"]), inner,
                                                                                 max_size=2),
                    max_leaves=12)


def _only_ozonav_errors(fn, *args, **kwargs):
    try:
        return fn(*args, **kwargs)
    except OzonavError as error:
        assert str(error).startswith(str(kwargs.get("source", error.path or ""))), str(error)
        return None


@FAST
@given(TEXT)
def test_any_text_reads_as_a_map_or_a_located_error(text):
    _only_ozonav_errors(parse_text_map, text, source="m.txt")
    _only_ozonav_errors(parse_ozomap, text, width=3, source="m.ozomap")
    _only_ozonav_errors(parse_movingai_map, text, source="m.map")
    _only_ozonav_errors(parse_scen, text, Grid(3, 2), source="m.scen")


@FAST
@given(JSON)
def test_any_json_value_reads_as_a_plan_or_a_located_error(value):
    plan = _only_ozonav_errors(plan_from_json, value, source="p.json")
    if plan is not None:
        assert all(isinstance(x, int) and isinstance(y, int) for path in plan for x, y in path)


@st.composite
def instances(draw):
    width, height = draw(st.integers(1, 5)), draw(st.integers(1, 4))
    cells = [(x, y) for y in range(height) for x in range(width)]
    blocked = draw(st.sets(st.sampled_from(cells), max_size=len(cells) // 3))
    free = [c for c in cells if c not in blocked]
    k = draw(st.integers(0, min(3, len(free))))
    starts = draw(st.permutations(free))[:k]
    goals = draw(st.permutations(free))[:k]
    return Instance(Grid(width, height, frozenset(blocked)), tuple(starts), tuple(goals), "fuzz")


@FAST
@given(instances())
def test_every_format_reads_back_what_it_wrote(instance):
    assert parse_text_map(format_text_map(instance)) == instance
    again = parse_ozomap(format_ozomap(instance), width=instance.grid.width, height=instance.grid.height, name="fuzz")
    assert again == instance
    grid = parse_movingai_map(format_movingai_map(instance.grid))
    assert grid == instance.grid
    assert parse_scen(format_scen(instance), grid) == (list(instance.starts), list(instance.goals))


@FAST
@given(instances(), st.lists(st.tuples(st.integers(0, 10**6), ALPHABET), min_size=1, max_size=4))
def test_a_valid_map_with_a_few_characters_changed_never_escapes(instance, changes):
    for text, parse in ((format_text_map(instance), lambda t: parse_text_map(t, source="m.txt")),
                        (format_ozomap(instance), lambda t: parse_ozomap(t, width=instance.grid.width, source="m.oz"))):
        chars = list(text)
        for at, char in changes:
            chars[at % len(chars)] = char
        _only_ozonav_errors(parse, "".join(chars))


PATHS = st.lists(st.lists(st.tuples(st.integers(-3, 10**12), st.integers(-3, 10**12)), min_size=1, max_size=6),
                 max_size=4)


@FAST
@given(PATHS)
def test_write_plan_writes_what_read_plan_reads(tmp_path_factory, plan):
    file = tmp_path_factory.mktemp("plans") / "p.json"
    write_plan(plan, file)
    assert read_plan(file) == [list(p) for p in plan]


@FAST
@given(st.binary(max_size=200) | JSON.map(lambda v: json.dumps(v).encode()))
def test_any_plan_file_reads_or_is_a_located_error(tmp_path_factory, data):
    file = tmp_path_factory.mktemp("plans") / "p.json"
    file.write_bytes(data)
    try:
        read_plan(file)
    except OzonavError as error:
        assert str(error).startswith(str(file))
