"""The map editor of the course (thesis section 4.1.6): draw a grid map and its agents in Jupyter.

A new map is ``W x H`` tiles with ``N`` agents. The editor has the thesis's modes, switched with
the buttons or the keys **w** / **s** / **f**, plus **b**:

* *wall* (w): click a tile border to put a wall there or take it away;
* *start* (s) and *finish* (f): click a tile to place the next agent's start / goal (agents are
  placed in ascending order: the lowest-numbered agent without one gets it); click an existing
  one to remove it;
* *blocked* (b): click a tile to block it or free it.

**z** (or the Undo button) undoes the last change. ``editor.instance`` is the map as an
:class:`~ozonav.grid.Instance`, ready for the solvers; Save/Load use :mod:`ozonav.formats`
(``.txt``, ``.ozomap``, ``.map``).

The editing rules live in :class:`~ozonav.widgets.editor_model.EditorModel` (plain Python,
unit-tested without a canvas; re-exported here with :func:`border_at` and :func:`tile_at`);
:class:`MapEditor` only draws the model on an ipycanvas and turns clicks into model operations.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path as FilePath

from ..errors import OzonavError
from ..grid import Instance
from .editor_model import MODES, EditorModel, EditorState, border_at, tile_at

# --- the ipycanvas view ---------------------------------------------------------------------------

_COLORS = {"background": "#ffffff", "grid": "#d0d0d0", "blocked": "#9a9a9a", "wall": "#000000",
           "start": "#b8f0b8", "goal": "#f5b8b8", "text": "#202020"}


class MapEditor:
    """The map editor widget: a toolbar and a canvas drawing an :class:`EditorModel`.

    Show it by making it the last expression of a cell. ``editor.instance`` is the current map.

    Parameters
    ----------
    width, height, agents
        the new map's size and agent count; or give ``instance`` to edit an existing map.
    tile_px
        the size of a tile on the canvas (default: what fits 640 px, at most 48).
    """

    def __init__(self, width: int = 6, height: int = 4, agents: int = 2, *, instance: Instance | None = None,
                 tile_px: int | None = None):
        import ipywidgets as w
        from ipycanvas import Canvas

        self.model = EditorModel.from_instance(instance) if instance is not None else EditorModel(width, height, agents)
        self._tile_px = tile_px
        self._margin = 12
        self._listeners: list[Callable[[EditorModel], None]] = []
        self.canvas = Canvas(width=1, height=1)
        self.canvas.on_mouse_down(self._on_click)
        self.canvas.on_key_down(self._on_key)
        self.mode_buttons = w.ToggleButtons(options=[(f"{m} ({k})", m) for m, k in MODES.items()], value="wall",
                                            style={"button_width": "90px"})
        self.mode_buttons.observe(self._mode_changed, names="value")
        undo = w.Button(description="Undo (z)", layout=w.Layout(width="90px"))
        undo.on_click(lambda _: self.undo())
        self.size_inputs = [w.BoundedIntText(value=v, min=lo, max=hi, description=d, layout=w.Layout(width="120px"),
                                             style={"description_width": "16px"})
                            for v, lo, hi, d in ((self.model.state.width, 1, 40, "W"),
                                                 (self.model.state.height, 1, 40, "H"),
                                                 (self.model.state.agents, 0, 40, "N"))]
        new = w.Button(description="New map", layout=w.Layout(width="90px"))
        new.on_click(lambda _: self._run(lambda: self.model.new(*(i.value for i in self.size_inputs))))
        self.path_input = w.Text(value="my-map.txt", description="file", layout=w.Layout(width="260px"),
                                 style={"description_width": "30px"})
        save = w.Button(description="Save", layout=w.Layout(width="70px"))
        save.on_click(lambda _: self._save_clicked())
        self._confirm: tuple | None = None      # the files a second Save click may overwrite
        load = w.Button(description="Load", layout=w.Layout(width="70px"))
        load.on_click(lambda _: self._run(lambda: self.load(self.path_input.value)))
        self.status = w.HTML()
        self.widget = w.VBox([w.HBox([self.mode_buttons, undo]),
                              w.HBox([*self.size_inputs, new]),
                              w.HBox([self.path_input, save, load]),
                              self.canvas, self.status])
        self.redraw()
        self._say(self.summary())

    # -- public ------------------------------------------------------------------------------
    @property
    def instance(self) -> Instance:
        """The map being edited as an instance (InstanceError while an agent is not placed)."""
        return self.model.to_instance()

    def undo(self) -> None:
        self._run(self.model.undo, done=lambda undone: self.summary() if undone else "nothing to undo")

    def save(self, path: str | FilePath) -> list[FilePath]:
        """Save the map (format by extension: .txt, .ozomap, .map); the files written."""
        from ..formats import save_instance
        return save_instance(self.instance, path)

    def load(self, path: str | FilePath) -> None:
        """Load a map file or a bundled map name into the editor (undoable)."""
        from ..formats import load_instance
        self.model.load_instance(load_instance(path))
        self._sync_inputs()
        self.redraw()
        self._say(self.summary())

    def fill(self, *, walls=(), blocked=(), starts=(), goals=()) -> bool:
        """Place walls (pairs of tiles), blocked tiles, starts and goals from code, as clicks would,
        and show them on the canvas. A problem (a start on a blocked tile, one start too many) is
        shown in the status line instead of raised; returns whether every placement worked.

        >>> editor = MapEditor(3, 1, agents=1)
        >>> editor.fill(starts=[(0, 0)], goals=[(2, 0)]), editor.summary()
        (True, 'mode wall · ready: editor.instance is the map')
        """
        ops = ([lambda w=w: self.model.toggle_wall(*w) for w in walls]
               + [lambda c=c: self.model.toggle_blocked(c) for c in blocked]
               + [lambda c=c: self.model.place_start(c) for c in starts]
               + [lambda c=c: self.model.place_finish(c) for c in goals])
        return all(self._run(op) for op in ops)

    def finished(self) -> Instance | None:
        """The map as an instance when every agent is placed; else None, and the status line says
        what is still to place (:meth:`summary` too): no traceback in the notebook."""
        missing = self.model.missing()
        if not missing:
            return self.instance
        self._say("the map is not finished: place " + ", ".join(missing) + " (or Undo back to an empty map)",
                  error=True)
        return None

    def on_change(self, callback: Callable[[EditorModel], None]) -> None:
        """Call ``callback(model)`` after every change (e.g. to re-solve the map live)."""
        self._listeners.append(callback)

    def click(self, x: float, y: float) -> None:
        """What a mouse click at canvas pixel ``(x, y)`` does in the current mode."""
        self._on_click(x, y)

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)

    # -- events ------------------------------------------------------------------------------
    @property
    def tile_px(self) -> int:
        s = self.model.state
        return self._tile_px or max(12, min(48, 640 // max(s.width, s.height)))

    def _on_click(self, x: float, y: float) -> None:
        s = self.model.state
        geometry = dict(width=s.width, height=s.height, tile=self.tile_px, margin=self._margin)
        if self.model.mode == "wall":
            border = border_at(x, y, **geometry)
            if border is None:
                self._say("wall mode: click on the border between two tiles")
                return
            self._run(lambda: self.model.apply("wall", *border))
            return
        cell = tile_at(x, y, **geometry)
        if cell is not None:
            self._run(lambda: self.model.apply(self.model.mode, cell))

    def _mode_changed(self, change: dict) -> None:
        self.model.mode = change["new"]
        self._say(self.summary())

    def _on_key(self, key: str, shift_key: bool = False, ctrl_key: bool = False, meta_key: bool = False) -> None:
        key = key.lower()
        if key == "z":
            self.undo()
            return
        for mode, k in MODES.items():
            if key == k:
                self.mode_buttons.value = mode

    def _run(self, operation: Callable[[], object], *, done: Callable[[object], str] | None = None) -> bool:
        """Do an operation; show its error instead of raising it (a click has no caller)."""
        try:
            result = operation()
        except OzonavError as e:
            self._say(str(e), error=True)
            return False
        except (OSError, ValueError) as e:     # a file name the system refuses: shown, never lost
            self._say(f"{type(e).__name__}: {e}", error=True)
            return False
        self.redraw()
        self._say(done(result) if done is not None else self.summary())
        for listener in self._listeners:
            listener(self.model)
        return True

    def _save_clicked(self) -> None:
        """Save to the file named in the box; a file (or the ``.scen`` beside a ``.map``) that
        exists is overwritten only by a second click, after the status line has named it."""
        path = self.path_input.value.strip()
        try:
            existing = tuple(str(f) for f in _written_by(path, self.model.state.agents) if f.exists())
        except (OzonavError, OSError, ValueError) as e:
            self._say(f"cannot save to {path!r}: {e}", error=True)
            return
        if existing and self._confirm != (path, existing):
            self._confirm = (path, existing)
            self._say(f"{' and '.join(existing)} already exist{'s' if len(existing) == 1 else ''}: "
                      f"press Save again to overwrite", error=True)
            return
        self._confirm = None
        self._run(lambda: self.save(path), done=lambda files: "saved " + ", ".join(map(str, files)))

    def _sync_inputs(self) -> None:
        s = self.model.state
        for widget, value in zip(self.size_inputs, (s.width, s.height, s.agents)):
            widget.value = value

    def _say(self, text: str, *, error: bool = False) -> None:
        import html
        color = "#b00020" if error else "#333333"
        self.status.value = f'<span style="color:{color}">{html.escape(text)}</span>'

    # -- drawing -----------------------------------------------------------------------------
    def redraw(self) -> None:
        from ipycanvas import hold_canvas

        s, t, m = self.model.state, self.tile_px, self._margin
        c = self.canvas
        with hold_canvas():
            c.width, c.height = s.width * t + 2 * m, s.height * t + 2 * m
            # One canvas pixel per CSS pixel: ipycanvas would otherwise stretch it to the cell width.
            c.layout.width, c.layout.height = f"{c.width}px", f"{c.height}px"
            c.fill_style = _COLORS["background"]
            c.fill_rect(0, 0, c.width, c.height)
            for (x, y) in s.blocked:
                c.fill_style = _COLORS["blocked"]
                c.fill_rect(m + x * t, m + y * t, t, t)
            for kind, cells in (("start", s.starts), ("goal", s.goals)):
                for cell in cells:
                    if cell is None:
                        continue
                    x, y = cell
                    both = cell in (s.goals if kind == "start" else s.starts)
                    half = kind == "goal" and both       # a tile with a start and a goal: split it
                    c.fill_style = _COLORS[kind]
                    c.fill_rect(m + x * t + (t / 2 if half else 0), m + y * t, t / 2 if both else t, t)
            c.stroke_style, c.line_width = _COLORS["grid"], 1
            for i in range(1, s.width):
                c.stroke_line(m + i * t, m, m + i * t, m + s.height * t)
            for j in range(1, s.height):
                c.stroke_line(m, m + j * t, m + s.width * t, m + j * t)
            c.fill_style, c.font, c.text_align, c.text_baseline = _COLORS["text"], f"{max(9, t // 3)}px sans-serif", "center", "middle"
            for kind, cells, dx in (("s", s.starts, 0.3), ("g", s.goals, 0.7)):
                for agent, cell in enumerate(cells):
                    if cell is not None:
                        c.fill_text(f"{kind}{agent + 1}", m + (cell[0] + dx) * t, m + (cell[1] + 0.5) * t)
            c.stroke_style, c.line_width = _COLORS["wall"], 4
            for w_ in s.walls:
                (ax, ay), (bx, by) = sorted(w_)
                if ax != bx:                          # a vertical wall between horizontal neighbours
                    c.stroke_line(m + bx * t, m + ay * t, m + bx * t, m + (ay + 1) * t)
                else:
                    c.stroke_line(m + ax * t, m + by * t, m + (ax + 1) * t, m + by * t)
            c.stroke_rect(m, m, s.width * t, s.height * t)

    def summary(self) -> str:
        """The status line: the mode and what is still to place."""
        missing = self.model.missing()
        return f"mode {self.model.mode} · " + ("ready: editor.instance is the map" if not missing
                                               else "to place: " + ", ".join(missing))



def _written_by(path: str, agents: int) -> list[FilePath]:
    """The files :meth:`MapEditor.save` writes for ``path``: a ``.map`` also writes its ``.scen``."""
    from .. import arguments
    arguments.file_name(path, "file")
    target = FilePath(path)
    if target.suffix.lower() == ".map" and agents:
        return [target, target.with_suffix(".scen")]
    return [target]


__all__ = ["EditorModel", "EditorState", "MapEditor", "MODES", "border_at", "tile_at"]
