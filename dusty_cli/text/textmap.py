"""The terminal map of a grid plan: one line per row of the grid, one cell per room.

Each cell is the room's greedy move as the policy decided it (``policy.greedy_next()``):
``←`` ``↑`` ``→`` ``↓``, ``D`` for a dusty room, ``·`` for a room with no learned move,
and a blank where the grid has no room. Cells are separated by one space. The map is
plain lines; the command line prints them under the heading ``Map``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from dusty_cli.model.layout import grid_cells

if TYPE_CHECKING:
    from dusty_cli.learning.policy import Policy

ARROWS = {(-1, 0): "←", (0, -1): "↑", (1, 0): "→", (0, 1): "↓"}
DUSTY = "D"
NO_MOVE = "·"


def map_lines(policy: Policy, width: int, height: int | None = None) -> list[str]:
    """The map of ``policy``'s apartment in at most ``width`` columns (and ``height`` lines).

    The policy carries the apartment's positions, doors and dusty rooms (a saved one too).
    Empty when the positions do not form a grid plan (``layout.grid_cells``). A map too wide or
    too tall is cut, and its last line says how many columns and rows were left out.
    """
    cells = grid_cells(policy.positions, policy.doors) if policy.positions else None
    if cells is None:
        return []
    columns = max(c for c, _ in cells) + 1
    rows = max(r for _, r in cells) + 1
    grid = [[" "] * columns for _ in range(rows)]
    following = policy.greedy_next()
    dusty = set(policy.dusty)
    for room, (column, row) in enumerate(cells):
        if room in dusty:
            mark = DUSTY
        elif following[room] < 0:
            mark = NO_MOVE
        else:
            to_column, to_row = cells[following[room]]
            mark = ARROWS[(to_column - column, to_row - row)]
        grid[row][column] = mark
    shown_columns = min(columns, max(1, (width + 1) // 2))
    shown_rows = rows if height is None else min(rows, max(1, height - 1))
    lines = [" ".join(line[:shown_columns]).rstrip() for line in grid[:shown_rows]]
    left_out = []
    if shown_columns < columns:
        left_out.append(f"{columns - shown_columns} of {columns} columns")
    if shown_rows < rows:
        left_out.append(f"{rows - shown_rows} of {rows} rows")
    if left_out:
        lines.append(f"(cut to fit the terminal: {' and '.join(left_out)} not shown)")
    return lines
