"""From a map's pixels to a plan: rooms (their pixels, areas and centres), doors and positions.

- **rooms mode** with segments (Valetudo): each segment is a room, named as the owner named it
  (``room_names``); without segments the rooms are found (``segment.find_rooms``). Two rooms share a
  door when they touch along at least the door width.
- **cells mode**: every square of the given size that is at least half floor is a room ``r{row}c{col}``
  (from 1, at the top-left square holding floor), at the position [column, row] (from 0); doors join
  squares side by side or one above the other whose floor pixels touch.

Only the free area reachable from the largest one is used: the pixels of the others are counted in
``dropped`` and left out. A segment that the largest area reaches is kept whole, as the robot drew it
(its area is the one Valetudo shows).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dusty_cli.maps.contacts import contacts
from dusty_cli.maps.needs import MapError, ndimage
from dusty_cli.maps.reference import MapReference
from dusty_cli.maps.segment import find_rooms
from dusty_cli.maps.source import MapGrid, clean_name, read_map
from dusty_cli.names import listing, normalize_name

DOOR_WIDTH = 0.6
"""Metres: two rooms share a door where they touch along at least this length."""
MAX_CELL_ROOMS = 1_000_000


@dataclass(frozen=True, eq=False)
class Plan:
    """What an import found: rooms and doors, with each room's pixels."""

    grid: MapGrid
    mode: str
    """``segments`` (the map's own rooms), ``found`` (rooms found by the watershed) or ``cells``."""
    names: tuple[str, ...]
    labels: np.ndarray
    """int32 like the map's arrays: room index + 1 on each room's pixels, 0 elsewhere."""
    pixels: np.ndarray
    """int64 (rooms,): each room's pixel count."""
    centres: np.ndarray
    """float (rooms, 2): each room's centre (x, y) in array pixels, a pixel's centre at +0.5; a point well
    inside the room (the farthest from its edge) rather than its centroid, which may lie outside."""
    doors: np.ndarray
    """int64 (doors, 2): room indices a < b."""
    door_edges: np.ndarray
    """int64 (doors,): the pixel edges each door's rooms share (its width in pixels)."""
    door_lines: np.ndarray
    """float (doors, 4): where each door's rooms touch, x1, y1, x2, y2 in array pixels."""
    dropped: int
    """Free pixels left out: not reachable from the largest free area (and, in cells mode, in squares
    less than half floor)."""
    door_width: float
    cell_size: float | None = None
    cells: np.ndarray | None = None
    """int64 (rooms, 2): each square's (column, row) from 0, in cells mode."""

    @property
    def areas(self) -> np.ndarray:
        """Each room's floor area in m²."""
        areas: np.ndarray = self.pixels * self.grid.resolution**2
        return areas

    @property
    def door_widths(self) -> np.ndarray:
        """Each door's width in metres: the pixel edges its two rooms share, times the pixel size."""
        widths: np.ndarray = self.door_edges * self.grid.resolution
        return widths

    def positions(self) -> np.ndarray:
        """Each room's position: [column, row] in cells mode, else its centre in metres from the map's
        top-left corner (y downward)."""
        if self.cells is not None:
            return self.cells.astype(np.float64)
        offset = np.array([self.grid.x0, self.grid.y0], dtype=np.float64)
        metres: np.ndarray = np.round((self.centres + offset) * self.grid.resolution, 4)
        return metres

    def room_at(self, column: int, row: int) -> int | None:
        """The room holding the array pixel (column, row), or None."""
        if 0 <= row < self.labels.shape[0] and 0 <= column < self.labels.shape[1]:
            label = int(self.labels[row, column])
            return label - 1 if label else None
        return None


def build_plan(grid: MapGrid, *, door_width: float = DOOR_WIDTH, cells: float | None = None) -> Plan:
    """The plan of ``grid``: cells of ``cells`` metres, else rooms (segments, or found)."""
    ndi = ndimage()
    reachable = largest_area(grid.free, ndi)
    dropped = int(grid.free.sum() - reachable.sum())
    if cells is not None:
        return _cells_plan(grid, reachable, dropped, cells, ndi)
    if grid.segments is not None and (grid.segments[reachable] > 0).any():
        present = np.unique(grid.segments[reachable & (grid.segments > 0)])
        whole = np.zeros(len(grid.segment_names) + 1, dtype=bool)
        whole[present] = True
        labels = np.where(whole[grid.segments], grid.segments, 0).astype(np.int32)  # a reached segment is kept whole
        dropped = int((grid.free & ~reachable & (labels == 0)).sum())
        renumber = np.zeros(len(grid.segment_names) + 1, dtype=np.int32)
        renumber[present] = np.arange(1, len(present) + 1, dtype=np.int32)
        labels = np.asarray(renumber[labels])
        names = room_names([grid.segment_names[i - 1] for i in present], [grid.segment_ids[i - 1] for i in present])
        mode = "segments"
    else:
        labels = find_rooms(reachable, grid.resolution, door_width)
        names = tuple(f"room {i}" for i in range(1, int(labels.max()) + 1))
        mode = "found"
    count = len(names)
    pixels = np.bincount(labels.ravel(), minlength=count + 1)[1:].astype(np.int64)
    touching = contacts(labels)
    wide = touching.edges * grid.resolution >= door_width - 1e-9
    return Plan(
        grid,
        mode,
        names,
        labels,
        pixels,
        _centres(labels, count, ndi),
        touching.pairs[wide] - 1,
        touching.edges[wide],
        touching.lines[wide],
        dropped,
        door_width,
    )


def largest_area(free: np.ndarray, ndi: object) -> np.ndarray:
    """The pixels of the largest 4-connected free area (the first in reading order among equals)."""
    parts, count = ndi.label(free)  # type: ignore[attr-defined]
    if count <= 1:
        return free.copy()
    sizes = np.bincount(parts.ravel(), minlength=count + 1)
    sizes[0] = 0
    largest: np.ndarray = parts == int(np.argmax(sizes))
    return largest


def room_names(raw: list[str | None], ids: list[str]) -> tuple[str, ...]:
    """Segment names as room names: trimmed and NFC; a missing (or blank) name is ``room ID`` (the
    segment's id); a name already taken (compared loosely, as dusty compares room names) gets the
    first free suffix `` 2``, `` 3``, … in segment order."""
    taken: set[str] = set()
    out: list[str] = []
    for name, segment in zip(raw, ids):
        base = clean_name(name) or f"room {clean_name(segment) or len(out) + 1}"
        candidate, suffix = base, 1
        while normalize_name(candidate) in taken or not normalize_name(candidate):
            suffix += 1
            candidate = f"{base} {suffix}"
        taken.add(normalize_name(candidate))
        out.append(candidate)
    return tuple(out)


def _centres(labels: np.ndarray, count: int, ndi: object) -> np.ndarray:
    """Each room's pixel farthest from its edge (ties: nearest its centroid, then first in reading order)."""
    centres = np.zeros((count, 2), dtype=np.float64)
    boxes = ndi.find_objects(labels, max_label=count)  # type: ignore[attr-defined]
    for index, box in enumerate(boxes):
        if box is None:
            continue
        rows, columns = box
        mask = np.pad(labels[box] == index + 1, 1)
        depth = ndi.distance_transform_edt(mask)[1:-1, 1:-1]  # type: ignore[attr-defined]
        ys, xs = np.nonzero(depth == depth.max())
        inside_y, inside_x = np.nonzero(mask[1:-1, 1:-1])
        cy, cx = inside_y.mean(), inside_x.mean()
        best = int(np.lexsort((xs, ys, (ys - cy) ** 2 + (xs - cx) ** 2))[0])
        centres[index] = (columns.start + xs[best] + 0.5, rows.start + ys[best] + 0.5)
    return centres


def _cells_plan(grid: MapGrid, reachable: np.ndarray, dropped: int, size: float, ndi: object) -> Plan:
    if not grid.resolution - 1e-9 <= size <= 100:
        raise MapError(
            f"{grid.path}: cells of {size:g} m are smaller than the map's pixels ({grid.resolution:g} m) "
            "or larger than 100 m; give --cells at least the pixel size"
        )
    step = size / grid.resolution
    ys, xs = np.nonzero(reachable)
    top, left = int(ys.min()), int(xs.min())
    height, width = reachable.shape
    row_of = np.floor((np.arange(height) - top + 0.5) / step).astype(np.int64)
    column_of = np.floor((np.arange(width) - left + 0.5) / step).astype(np.int64)
    rows, columns = int(row_of[-1]) + 1, int(column_of[-1]) + 1
    if rows * columns > 4 * MAX_CELL_ROOMS:
        raise MapError(f"{grid.path}: --cells {size:g} makes {rows:,} x {columns:,} squares; give larger cells")
    per_row, per_column = _pixels_per_square(rows, step), _pixels_per_square(columns, step)
    cell = row_of[ys] * columns + column_of[xs]
    floor = np.bincount(cell, minlength=rows * columns)
    nominal = np.outer(per_row, per_column).ravel()
    kept = 2 * floor >= np.maximum(nominal, 1)
    kept &= floor > 0
    index = np.full(rows * columns, -1, dtype=np.int64)
    index[kept] = np.arange(int(kept.sum()))
    labels: np.ndarray = np.zeros(reachable.shape, dtype=np.int64)
    labels[ys, xs] = index[cell] + 1
    touching = contacts(labels)
    # the largest part of the squares' door graph
    # scipy ships no type hints
    from scipy.sparse import coo_matrix  # type: ignore[import-untyped]
    from scipy.sparse.csgraph import connected_components  # type: ignore[import-untyped]

    n = int(kept.sum())
    graph = coo_matrix((np.ones(len(touching.pairs)), tuple((touching.pairs - 1).T)), shape=(n, n))
    _, part = connected_components(graph, directed=False)
    biggest = int(np.argmax(np.bincount(part)))
    keep_room = part == biggest
    if n > MAX_CELL_ROOMS and keep_room.sum() > MAX_CELL_ROOMS:
        raise MapError(
            f"{grid.path}: --cells {size:g} makes {int(keep_room.sum()):,} rooms, more than the "
            f"{MAX_CELL_ROOMS:,} an apartment may have; give larger cells"
        )
    renumber = np.zeros(n + 1, dtype=np.int32)
    renumber[1:][keep_room] = np.arange(1, int(keep_room.sum()) + 1, dtype=np.int32)
    labels = renumber[labels]
    kept_cells = np.flatnonzero(kept)[keep_room]
    cell_rc = np.column_stack([kept_cells // columns, kept_cells % columns])
    first_row, first_column = int(cell_rc[:, 0].min()), int(cell_rc[:, 1].min())
    cell_rc -= (first_row, first_column)
    names = tuple(f"r{r + 1}c{c + 1}" for r, c in cell_rc.tolist())
    good = keep_room[touching.pairs[:, 0] - 1] & keep_room[touching.pairs[:, 1] - 1]
    pairs = renumber[touching.pairs[good]].astype(np.int64) - 1
    count = len(names)
    pixels = np.bincount(labels.ravel(), minlength=count + 1)[1:].astype(np.int64)
    centres = np.column_stack(
        [
            left + (cell_rc[:, 1] + first_column + 0.5) * step,
            top + (cell_rc[:, 0] + first_row + 0.5) * step,
        ]
    )
    return Plan(
        grid,
        "cells",
        names,
        labels.astype(np.int32),
        pixels,
        centres,
        pairs,
        touching.edges[good],
        touching.lines[good],
        dropped + int(reachable.sum() - pixels.sum()),
        0.0,
        size,
        cell_rc[:, ::-1].copy(),
    )


def _pixels_per_square(count: int, step: float) -> np.ndarray:
    """How many pixels (by their centres) each of ``count`` squares of ``step`` pixels spans along one axis."""
    edges = np.ceil(np.arange(count + 1) * step - 0.5)
    counts: np.ndarray = np.diff(edges).astype(np.int64)
    return counts


def pixel_runs(plan: Plan) -> list[np.ndarray]:
    """Each room's pixels as runs (x, y, count) in the source map's pixels, going in +x (Valetudo's form)."""
    labels = plan.labels
    width = labels.shape[1]
    flat = labels.ravel()
    change = np.ones(flat.shape, dtype=bool)
    change[1:] = flat[1:] != flat[:-1]
    change[::width] = True  # a run never goes past the end of its row
    starts = np.flatnonzero(change)
    lengths = np.diff(np.r_[starts, len(flat)])
    owners = flat[starts]
    keep = owners > 0
    starts, lengths, owners = starts[keep], lengths[keep], owners[keep]
    runs = np.column_stack([starts % width + plan.grid.x0, starts // width + plan.grid.y0, lengths]).astype(np.int64)
    order = np.argsort(owners, kind="stable")
    bounds = np.searchsorted(owners[order], np.arange(1, len(plan.names) + 2))
    return [runs[order[bounds[i] : bounds[i + 1]]] for i in range(len(plan.names))]


def plan_of(reference: MapReference) -> Plan:
    """The plan an apartment's ``map:`` key names, made again from the map as the import made it."""
    grid = read_map(reference.path, reference.resolution)
    return build_plan(
        grid, door_width=reference.door_width, cells=reference.cells if reference.mode == "cells" else None
    )


def matching(
    plan: Plan, rooms: Sequence[str], positions: Sequence[tuple[float, float]] | None, where: str
) -> list[int]:
    """For each of an apartment's ``rooms``, its room in ``plan``: by name (loosely), else by the room
    holding its position. Refused when the rooms are not the plan's, one for one."""
    keys = {normalize_name(name): index for index, name in enumerate(plan.names)}
    found = [keys.get(normalize_name(room)) for room in rooms]
    if None in found and positions is not None:
        found = [_at_position(plan, point) for point in positions]
    if len(rooms) == len(plan.names) and None not in found and len(set(found)) == len(found):
        return [int(index) for index in found if index is not None]
    missing = [room for room, index in zip(rooms, found) if index is None]
    why = (
        f"no room of the map is {listing([repr(m) for m in missing])}"
        if missing
        else "they are not the map's rooms one for one"
    )
    raise MapError(
        f"{where}: its rooms do not match its map {plan.grid.path} ({why}; the map has {len(plan.names)} rooms); "
        "import the map again"
    )


def _at_position(plan: Plan, point: tuple[float, float]) -> int | None:
    if plan.cells is not None:
        hits = np.flatnonzero((plan.cells[:, 0] == point[0]) & (plan.cells[:, 1] == point[1]))
        return int(hits[0]) if len(hits) else None
    column = math.floor(point[0] / plan.grid.resolution) - plan.grid.x0
    row = math.floor(point[1] / plan.grid.resolution) - plan.grid.y0
    return plan.room_at(column, row)
