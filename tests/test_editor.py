"""The map editor: its model (placing, toggling, undo, the instance) and the click geometry."""

from __future__ import annotations

import subprocess
import sys

import pytest

from ozonav.errors import InstanceError, MapFormatError
from ozonav.grid import Grid, Instance, wall
from ozonav.widgets.editor import EditorModel, MapEditor, border_at, tile_at


def test_the_model_needs_no_widget_library():
    code = ("import sys\nimport ozonav.widgets.editor_model\n"
            "print(sorted(m for m in ('ipywidgets', 'ipycanvas', 'IPython') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "[]", out.stderr


def test_new_map_is_empty_and_unfinished():
    m = EditorModel(4, 3, agents=2)
    assert m.grid == Grid(4, 3)
    assert m.missing() == ["agent 1: start", "agent 1: goal", "agent 2: start", "agent 2: goal"]
    with pytest.raises(InstanceError, match="agent 1: start"):
        m.to_instance()


@pytest.mark.parametrize("size", [(0, 3), (3, -1), (2.5, 2)])
def test_bad_size_is_refused(size):
    with pytest.raises(MapFormatError):
        EditorModel(*size, agents=1)


def test_starts_go_to_agents_in_ascending_order():
    m = EditorModel(4, 1, agents=3)
    assert [m.place_start(c) for c in [(3, 0), (1, 0), (0, 0)]] == [0, 1, 2]
    assert m.state.starts == ((3, 0), (1, 0), (0, 0))


def test_clicking_a_start_removes_it_and_the_lowest_agent_gets_the_next():
    m = EditorModel(4, 1, agents=3)
    for c in [(0, 0), (1, 0), (2, 0)]:
        m.place_start(c)
    assert m.place_start((1, 0)) is None              # agent 2's start removed
    assert m.state.starts == ((0, 0), None, (2, 0))
    assert m.place_start((3, 0)) == 1                 # agent 2 is the lowest without a start
    assert m.state.starts == ((0, 0), (3, 0), (2, 0))


def test_more_starts_than_agents_is_an_error_that_changes_nothing():
    m = EditorModel(3, 1, agents=1)
    m.place_start((0, 0))
    before = m.state
    with pytest.raises(InstanceError, match="all 1 starts are placed"):
        m.place_start((1, 0))
    assert m.state == before


def test_start_and_goal_may_share_a_tile_but_not_a_blocked_one():
    m = EditorModel(2, 1, agents=1)
    m.toggle_blocked((1, 0))
    with pytest.raises(InstanceError, match=r"tile \(1, 0\) is blocked"):
        m.place_finish((1, 0))
    m.place_start((0, 0))
    m.place_finish((0, 0))
    assert m.to_instance().starts == m.to_instance().goals == ((0, 0),)


def test_blocking_a_tile_with_a_start_names_the_agent():
    m = EditorModel(2, 1, agents=2)
    m.place_start((0, 0))
    m.place_start((1, 0))
    with pytest.raises(InstanceError, match="agent 2's start is on"):
        m.toggle_blocked((1, 0))


def test_walls_toggle_between_neighbours_only():
    m = EditorModel(3, 3, agents=0)
    assert m.toggle_wall((1, 1), (1, 2)) is True
    assert m.grid.walls == {wall((1, 1), (1, 2))}
    assert not m.grid.has_edge((1, 1), (1, 2))
    assert m.toggle_wall((1, 2), (1, 1)) is False     # either order names the same wall
    assert m.grid.walls == frozenset()
    with pytest.raises(InstanceError, match="not neighbours"):
        m.toggle_wall((0, 0), (1, 1))
    with pytest.raises(InstanceError, match="outside"):
        m.toggle_wall((2, 0), (3, 0))


def test_undo_walks_back_every_change():
    m = EditorModel(3, 1, agents=1)
    states = [m.state]
    m.toggle_wall((0, 0), (1, 0)); states.append(m.state)
    m.place_start((0, 0)); states.append(m.state)
    m.toggle_blocked((2, 0)); states.append(m.state)
    m.new(5, 5, 2); states.append(m.state)
    for expected in reversed(states[:-1]):
        assert m.undo() is True
        assert m.state == expected
    assert m.undo() is False


def test_failed_operations_are_not_in_the_history():
    m = EditorModel(2, 1, agents=1)
    with pytest.raises(InstanceError):
        m.toggle_wall((0, 0), (0, 0))
    assert not m.can_undo


def test_round_trip_through_an_instance():
    grid = Grid(3, 2, blocked={(2, 1)}, walls={wall((0, 0), (1, 0))})
    inst = Instance(grid, starts=[(0, 0), (1, 1)], goals=[(2, 0), (0, 1)], name="tiny")
    m = EditorModel.from_instance(inst)
    assert m.to_instance() == inst
    m.place_start((0, 0))                             # remove agent 1's start, then put it back
    m.place_start((0, 0))
    assert m.to_instance() == inst


def test_apply_dispatches_on_the_mode():
    m = EditorModel(2, 2, agents=1)
    assert m.apply("wall", (0, 0), (0, 1)) is True
    assert m.apply("start", (0, 0)) == 0
    assert m.apply("finish", (1, 1)) == 0
    assert m.apply("block", (1, 0)) is True
    with pytest.raises(InstanceError, match="border"):
        m.apply("wall", (0, 0))
    with pytest.raises(InstanceError, match="unknown editor mode"):
        m.apply("paint", (0, 0))


def test_the_instance_is_solvable_right_away():
    from ozonav.search import distance_table
    m = EditorModel(3, 1, agents=1)
    m.place_start((0, 0))
    m.place_finish((2, 0))
    assert distance_table(m.to_instance().grid, (2, 0))[(0, 0)] == 2
    m.toggle_wall((1, 0), (2, 0))
    assert (0, 0) not in distance_table(m.to_instance().grid, (2, 0))


# --- click geometry -----------------------------------------------------------------------------

GEOM = dict(width=4, height=3, tile=40, margin=10)


@pytest.mark.parametrize("xy, cell", [((10, 10), (0, 0)), ((49.9, 49.9), (0, 0)), ((50, 10), (1, 0)),
                                      ((169, 129), (3, 2)), ((170, 20), None), ((5, 20), None)])
def test_tile_at(xy, cell):
    assert tile_at(*xy, **GEOM) == cell


@pytest.mark.parametrize("xy, border", [
    ((52, 30), ((0, 0), (1, 0))),       # near the vertical line x = 50 in row 0
    ((48, 110), ((0, 2), (1, 2))),      # the same line in row 2, from the left
    ((70, 48), ((1, 0), (1, 1))),       # near the horizontal line y = 50 in column 1
    ((160, 92), ((3, 1), (3, 2))),      # near y = 90 in the last column
    ((53, 51), ((1, 0), (1, 1))),       # near a corner: the horizontal line is nearer
    ((51, 53), ((0, 1), (1, 1))),       # ... and here the vertical one
    ((70, 30), None),                   # the middle of a tile
    ((11, 30), None),                   # the outer border is never a toggleable wall
    ((110, 129), None),                 # the bottom outer border
])
def test_border_at(xy, border):
    assert border_at(*xy, **GEOM) == border


# --- the widget, driven without a browser -------------------------------------------------------

def centre(editor: MapEditor, cell) -> tuple[float, float]:
    t, m = editor.tile_px, editor._margin
    return (m + (cell[0] + 0.5) * t, m + (cell[1] + 0.5) * t)


def test_widget_clicks_edit_the_model():
    editor = MapEditor(3, 1, agents=1, tile_px=40)
    assert (editor.canvas.width, editor.canvas.height) == (3 * 40 + 24, 40 + 24)
    assert (editor.canvas.layout.width, editor.canvas.layout.height) == ("144px", "64px")  # not stretched
    editor.click(12 + 40 + 1, 20)                     # wall mode: the border between 0 and 1
    assert editor.model.grid.walls == {wall((0, 0), (1, 0))}
    editor._on_key("s")
    assert editor.model.mode == "start"
    editor.click(*centre(editor, (0, 0)))
    editor._on_key("f")
    editor.click(*centre(editor, (2, 0)))
    assert "ready" in editor.status.value
    assert editor.instance.starts == ((0, 0),) and editor.instance.goals == ((2, 0),)
    editor._on_key("z")
    assert editor.model.state.goals == (None,)


def test_widget_shows_errors_instead_of_raising():
    editor = MapEditor(2, 1, agents=1, tile_px=40)
    editor._on_key("b")
    editor.click(*centre(editor, (1, 0)))
    editor._on_key("s")
    editor.click(*centre(editor, (1, 0)))             # a start on a blocked tile
    assert "blocked" in editor.status.value and "b00020" in editor.status.value


def test_widget_saves_and_loads_map_files(tmp_path):
    editor = MapEditor(3, 2, agents=1, tile_px=40)
    editor.model.toggle_wall((0, 0), (0, 1))
    editor.model.place_start((0, 0))
    editor.model.place_finish((2, 1))
    for name in ("m.txt", "3x2_m.ozomap"):
        editor.save(tmp_path / name)
        other = MapEditor(5, 5, agents=3)
        other.load(tmp_path / name)
        assert other.instance.grid == editor.instance.grid
        assert (other.instance.starts, other.instance.goals) == (editor.instance.starts, editor.instance.goals)
        assert [i.value for i in other.size_inputs] == [3, 2, 1]
        other.undo()
        assert other.model.state.width == 5


def test_the_editor_fills_from_code_and_explains_an_unfinished_map():
    from ozonav.widgets import MapEditor
    editor = MapEditor(6, 4, agents=2)
    assert editor.model.is_blank
    editor.model.place_start((4, 3))                   # a student placed one start, nothing else
    assert not editor.model.is_blank
    assert editor.finished() is None
    assert "the map is not finished: place agent 1: goal, agent 2: start, agent 2: goal" in editor.status.value
    assert editor.summary() == "mode wall · to place: agent 1: goal, agent 2: start, agent 2: goal"
    # From code, as the notebook's fallback does: shown on the canvas and in the status line.
    fresh = MapEditor(6, 4, agents=2)
    assert fresh.fill(walls=[((2, 1), (3, 1))], blocked=[(2, 2)], starts=[(0, 1), (5, 1)], goals=[(5, 2), (0, 2)])
    assert fresh.finished().starts == ((0, 1), (5, 1)) and "ready" in fresh.status.value
    assert not fresh.fill(starts=[(1, 1)])              # a third start: said, not raised
    assert "all 2 starts are placed" in fresh.status.value


def _placed_editor():
    editor = MapEditor(3, 2, agents=1, tile_px=40)
    editor.model.place_start((0, 0))
    editor.model.place_finish((2, 1))
    return editor


def test_save_asks_before_overwriting_a_map_and_its_scenario(tmp_path):
    editor = _placed_editor()
    for existing in (tmp_path / "m.map", tmp_path / "m.scen"):
        existing.write_text("keep me")
        editor.path_input.value = str(tmp_path / "m.map")
        editor._save_clicked()                        # the first click names what would be replaced
        assert "already exists: press Save again to overwrite" in editor.status.value
        assert existing.read_text() == "keep me"
        editor._save_clicked()                        # the second one replaces it
        assert editor.status.value.endswith("saved " + ", ".join(map(str, (tmp_path / "m.map", tmp_path / "m.scen")))
                                            + "</span>")
        assert existing.read_text() != "keep me"
        existing.unlink()
    (tmp_path / "m.map").unlink()
    editor._save_clicked()                            # nothing there: saved at once
    assert "saved" in editor.status.value


@pytest.mark.parametrize("name", ["", "m" * 300 + ".txt", "a\0b.txt", "no/such/folder/m.txt", "m.xyz"])
def test_a_bad_file_name_is_an_error_in_the_widget_not_lost(tmp_path, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    editor = _placed_editor()
    editor.path_input.value = name
    editor._save_clicked()
    assert "b00020" in editor.status.value and "saved" not in editor.status.value
    assert list(tmp_path.iterdir()) == []
