"""The conventions of OzoNav, stated once.

A cell is ``(x, y)``: ``x`` the column, ``y`` the row, ``(0, 0)`` the top-left tile. Its vertex
index is ``y * width + x``, as in the thesis map format. Agents are numbered 0, 1, ... in code and
1, 2, ... in files and messages (the thesis format numbers agent 1 first).

A path lists the cell an agent occupies at each time step: ``path[t]``. After its path ends an
agent stays at its last cell (its goal). A plan is one path per agent, in instance order.
"""

from __future__ import annotations

Cell = tuple[int, int]
Path = list[Cell]
Plan = list[Path]

__all__ = ["Cell", "Path", "Plan"]
