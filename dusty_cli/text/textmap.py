"""The terminal map of a grid plan: one line per row of the grid, one cell per room.

Each cell is the room's greedy move as the policy decided it (``policy.greedy_next()``):
``←`` ``↑`` ``→`` ``↓``, ``D`` for a dusty room, ``·`` for a room with no learned move,
and a blank where the grid has no room. Cells are separated by one space. The map is
plain lines; the command line prints them under the heading ``Map``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dusty_cli.model.layout import grid_cell_array

if TYPE_CHECKING:
    from dusty_cli.learning.policy import Policy

ARROWS = {(-1, 0): "←", (0, -1): "↑", (1, 0): "→", (0, 1): "↓"}
DUSTY = "D"
NO_MOVE = "·"
_MARKS = np.array([[" ", ARROWS[(0, -1)], " "], [ARROWS[(-1, 0)], " ", ARROWS[(1, 0)]], [" ", ARROWS[(0, 1)], " "]])
"""The mark of a move by its step: ``_MARKS[dy + 1, dx + 1]``."""


def map_lines(policy: Policy, width: int, height: int | None = None) -> list[str]:
    """The map of ``policy``'s apartment in at most ``width`` columns (and ``height`` lines).

    The policy carries the apartment's positions, doors and dusty rooms (a saved one too).
    Empty when the positions do not form a grid plan (``layout.grid_cell_array``). A map too wide or
    too tall is cut, and its last line says how many columns and rows were left out.
    """
    if not policy.positions:
        return []
    cells = grid_cell_array(policy.positions, policy.door_array())
    if cells is None:
        return []
    columns, rows = (cells.max(axis=0) + 1).tolist()
    shown_columns = min(columns, max(1, (width + 1) // 2))
    shown_rows = rows if height is None else min(rows, max(1, height - 1))
    following = np.asarray(policy.greedy_next(), dtype=np.int64)
    step = np.clip(cells[np.maximum(following, 0)] - cells, -1, 1)  # a unit step wherever a move is shown
    marks = _MARKS[step[:, 1] + 1, step[:, 0] + 1]
    marks[following < 0] = NO_MOVE
    marks[np.asarray(policy.dusty, dtype=np.int64)] = DUSTY
    shown = (cells[:, 0] < shown_columns) & (cells[:, 1] < shown_rows)
    grid = np.full((shown_rows, shown_columns), " ", dtype="<U1")
    grid[cells[shown, 1], cells[shown, 0]] = marks[shown]
    lines = [" ".join(line).rstrip() for line in grid.tolist()]
    left_out = []
    if shown_columns < columns:
        left_out.append(f"{columns - shown_columns} of {columns} columns")
    if shown_rows < rows:
        left_out.append(f"{rows - shown_rows} of {rows} rows")
    if left_out:
        lines.append(f"(cut to fit the terminal: {' and '.join(left_out)} not shown)")
    return lines
