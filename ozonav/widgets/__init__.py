"""Jupyter widgets of the course (ipywidgets / ipycanvas); nothing below this layer imports them.

>>> from ozonav.widgets import EditorModel
>>> EditorModel(2, 2, agents=1).missing()
['agent 1: start', 'agent 1: goal']
"""

from .editor import EditorModel, MapEditor, border_at, tile_at

__all__ = ["EditorModel", "MapEditor", "border_at", "tile_at"]
