"""Grid plans written as a text map: the ``grid:`` key of an apartment file.

A grid is a block of rows, one character per cell::

    grid: |
      ..#D
      ....

``.`` is floor, ``#`` a wall, ``D`` floor with dust (``CELLS``). Each cell that is not
a wall is a room named ``r{row}c{column}`` (both from 1, as ``dusty generate grid``
names them), in row order; a door joins each two rooms side by side or one above the
other, listed as the generator lists them (from each room in turn: to the right,
then down); a room's position is ``(column, row)`` counted from 0. The whole block is
read with numpy in one pass, never one YAML event per cell.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from dusty_cli.errors import ApartmentError
from dusty_cli.model.limits import MAX_ROOMS
from dusty_cli.names import plural
from dusty_cli.reading.yamlread import shown

CELLS = {".": "floor", "#": "wall", "D": "dust"}
"""The characters of a grid and what each cell is."""

CELLS_SAID = "'.' for floor, '#' for a wall, 'D' for a dusty room"
"""The cells as a message says them."""

_ALLOWED = np.zeros(256, dtype=bool)
_ALLOWED[[ord(c) for c in CELLS]] = True
_ALLOWED[ord("\n")] = True
_WALL, _DUST = ord("#"), ord("D")

Place = Callable[[int, int], str]
"""``file:line:column`` of the cell at (row, column), both counted from 0."""


@dataclass(frozen=True, eq=False)
class GridRooms:
    """The rooms, doors, dust and positions a grid stands for."""

    rooms: list[str]
    door_a: np.ndarray
    """Per door, its first room (int64); ``door_b`` its second."""
    door_b: np.ndarray
    dust: np.ndarray
    """The rooms marked ``D``, in row order (int64)."""
    positions: tuple[tuple[float, float], ...]
    cells: int
    """Rows times columns, walls included."""


def grid_rooms(text: str, place: Place) -> GridRooms:
    """Read the block ``text`` (the value of ``grid``); a bad character or a ragged row is refused at its place."""
    body = text.rstrip("\n")
    cells = _cells(body, place)
    height, width = cells.shape
    floor = cells != _WALL
    flat = floor.ravel()
    room_of = np.cumsum(flat) - 1
    n_rooms = int(room_of[-1]) + 1
    if n_rooms > MAX_ROOMS:
        raise ApartmentError(
            f"{place(0, 0)}: 'grid' has {n_rooms:,} rooms; dusty reads apartments of at most {MAX_ROOMS:,} rooms"
        )
    if n_rooms == 0:
        raise ApartmentError(
            f"{place(0, 0)}: every cell of 'grid' is a wall; mark the rooms with '.' (or 'D' for dust)"
        )
    row, column = np.nonzero(floor)
    rooms = _names(floor)
    index = np.arange(height * width, dtype=np.int64).reshape(height, width)
    right = index[:, :-1][floor[:, :-1] & floor[:, 1:]]
    down = index[:-1, :][floor[:-1, :] & floor[1:, :]]
    order = np.argsort(np.concatenate([2 * right, 2 * down + 1]), kind="stable")
    first = np.concatenate([right, down])[order]
    second = np.concatenate([right + 1, down + width])[order]
    dust = np.flatnonzero(cells.ravel()[flat] == _DUST)
    positions = tuple(zip(column.astype(np.float64).tolist(), row.astype(np.float64).tolist()))
    return GridRooms(rooms, room_of[first], room_of[second], dust.astype(np.int64), positions, height * width)


def _names(floor: np.ndarray) -> list[str]:
    """``r{row}c{column}`` (from 1) of each floor cell, in row order (built row by row: a million in well
    under a second)."""
    columns = [str(c) for c in range(1, floor.shape[1] + 1)]
    names: list[str] = []
    for r, cells in enumerate(floor.tolist(), start=1):
        prefix = f"r{r}c"
        names.extend([prefix + c for c, here in zip(columns, cells) if here])
    return names


def _cells(body: str, place: Place) -> np.ndarray:
    """The characters as a (rows, columns) array of bytes, every one a cell character and every row as wide."""
    if not body:
        raise ApartmentError(f"{place(0, 0)}: 'grid' is empty; write one row of cells per line ({CELLS_SAID})")
    if not body.isascii():
        at = next(i for i, c in enumerate(body) if not c.isascii())
        raise _bad_character(body, at, place)
    data = np.frombuffer(body.encode("ascii"), dtype=np.uint8)
    breaks = np.flatnonzero(data == ord("\n"))
    starts = np.concatenate([[0], breaks + 1])
    lengths = np.concatenate([breaks, [data.size]]) - starts
    width = int(lengths[0])
    bad = np.flatnonzero(~_ALLOWED[data])
    ragged = np.flatnonzero((lengths != width) | (lengths == 0))
    bad_at = int(bad[0]) if bad.size else data.size
    ragged_at = int(starts[ragged[0]] + min(lengths[ragged[0]], width)) if ragged.size else data.size
    if bad_at < data.size and bad_at <= ragged_at:
        raise _bad_character(body, bad_at, place)
    if ragged.size:
        row = int(ragged[0])
        length = int(lengths[row])
        if length == 0:
            raise ApartmentError(
                f"{place(row, 0)}: row {row + 1} of 'grid' is empty; write one row of cells per line, "
                f"every row as wide ({CELLS_SAID})"
            )
        raise ApartmentError(
            f"{place(row, min(length, width))}: row {row + 1} of 'grid' has {plural(length, 'cell', thousands=True)}"
            f" and row 1 has {width:,}; give every row the same number of characters ('#' for a wall)"
        )
    return np.append(data, np.uint8(ord("\n"))).reshape(len(starts), width + 1)[:, :width]


def _bad_character(body: str, at: int, place: Place) -> ApartmentError:
    row = body.count("\n", 0, at)
    column = at - (body.rfind("\n", 0, at) + 1)
    return ApartmentError(
        f"{place(row, column)}: the character '{shown(body[at])}' is not a cell of 'grid'; use {CELLS_SAID}"
    )
