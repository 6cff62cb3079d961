"""Where rooms go in a drawing: grid detection, automatic layout, and boxes that never overlap.

Automatic layout is stress majorization (Gansner, Koren and North, "Graph drawing by
stress majorization", 2004) on the shortest-path distances between rooms: each room is
moved, step by step, to where its distances on the page best match its distances
through doors. It starts from a layout computed from three pivot rooms, never from
random numbers, so the same apartment always gets the same picture. Separate parts of
the apartment (rooms no door joins) are laid out alone and set side by side.

Rooms then snap to the cells of a grid of box-sized cells, one room per cell, each room
taking the free cell nearest to where the layout put it: that is what guarantees that no
two boxes overlap.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from dusty_cli.model.graph import adjacency, components, distances

if TYPE_CHECKING:
    from numpy.typing import NDArray

    Floats = NDArray[np.float64]

MAX_AUTO_ROOMS = 500
"""Above this many rooms the automatic layout is neither fast nor readable: positions are asked for."""

_ITERATIONS = 300
_SETTLED = 1e-3
"""Majorization stops when ten steps lower the stress by less than this fraction."""


def grid_cells(
    positions: Sequence[tuple[float, float]] | None, doors: Sequence[tuple[int, int]] = ()
) -> list[tuple[int, int]] | None:
    """Each room's ``(column, row)`` from 0 when the positions form a grid plan, else None.

    A grid plan has every room on a point of whole numbers and every door between two
    rooms one step apart (left, right, up or down), and fills at least a quarter of the
    rectangle around it (a few rooms far apart are a plan, not a grid of empty cells).
    Positions are distinct (the loader sees to it), so each cell holds one room.
    """
    cells = grid_cell_array(positions, doors)
    return None if cells is None else [(c, r) for c, r in cells.tolist()]


def grid_cell_array(
    positions: Sequence[tuple[float, float]] | None, doors: Sequence[tuple[int, int]] | NDArray[np.int64] = ()
) -> NDArray[np.int64] | None:
    """``grid_cells`` as an ``(n_rooms, 2)`` array; ``doors`` may be a ``(k, 2)`` array of room pairs."""
    if positions is None or len(positions) == 0:
        return None
    points = np.asarray(positions, dtype=np.float64)
    if not np.all(points == np.round(points)) or np.abs(points).max() > 1e9:
        return None
    cells = points.astype(np.int64)
    cells -= cells.min(axis=0)
    columns, rows = (cells.max(axis=0) + 1).tolist()
    if columns * rows > max(4 * len(cells), 64):
        return None
    if len(doors):
        pairs = np.asarray(doors, dtype=np.int64)
        steps = np.abs(cells[pairs[:, 0]] - cells[pairs[:, 1]]).sum(axis=1)
        if np.any(steps != 1):
            return None
    return cells


def auto_layout(n_rooms: int, doors: Sequence[tuple[int, int]]) -> Floats:
    """An ``(n_rooms, 2)`` array of positions, a door being about one unit long.

    Deterministic: no random numbers, and the same input gives the same floats.
    """
    indptr, targets = adjacency(n_rooms, list(doors))
    parts = components(indptr, targets)
    laid = [_layout_part(part, indptr, targets) for part in parts]
    return _pack(parts, laid, n_rooms)


def snap_to_cells(points: Floats, cell_width: float, cell_height: float, spread: float = 1.15) -> NDArray[np.int64]:
    """One distinct integer cell ``(column, row)`` per point, near where the point is.

    ``points`` are in door lengths; a door becomes about ``spread`` cell widths long,
    whatever the cells' shape. Rooms nearest the middle choose first, so the middle stays compact.
    """
    n = len(points)
    if n == 0:
        return np.zeros((0, 2), dtype=np.int64)
    scale = spread * cell_width
    wanted = (points - points.min(axis=0)) * scale / np.array([cell_width, cell_height])
    order = np.lexsort((np.arange(n), np.hypot(*(wanted - wanted.mean(axis=0)).T)))
    taken: set[tuple[int, int]] = set()
    cells = np.zeros((n, 2), dtype=np.int64)
    offsets = _offsets(4, cell_width / cell_height)
    for room in order:
        u, v = wanted[room]
        base = (math.floor(u + 0.5), math.floor(v + 0.5))
        radius = 4
        while True:
            found = next(
                ((base[0] + dx, base[1] + dy) for dx, dy in offsets if (base[0] + dx, base[1] + dy) not in taken), None
            )
            if found is not None:
                break
            radius *= 2
            offsets = _offsets(radius, cell_width / cell_height)
        taken.add(found)
        cells[room] = found
    cells -= cells.min(axis=0)
    return cells


FAITHFUL_UP_TO = 40_000.0
"""Positions are drawn to scale while that keeps the drawing within this many pixels across and down;
beyond (a few rooms far closer than the rest), rooms keep their order, one cell each (``place``)."""


def place(points: Floats, cell_width: float, cell_height: float) -> Floats:
    """Each room's centre in pixels from 0, for rooms at ``points`` in boxes of ``cell_width`` x ``cell_height``.

    To scale (``fit_scale``) while the drawing stays within ``FAITHFUL_UP_TO`` pixels, else the rooms in
    the order of their positions, snapped to cells. Any finite positions are fine, from 5e-324 to 1e308:
    the positions are first brought into [0, 1] by one factor, so nothing overflows or divides by zero.
    """
    n = len(points)
    raw = np.asarray(points, dtype=np.float64).reshape(n, 2)
    unit = _unit_square(raw)
    if n < 2:
        return np.zeros((n, 2))
    closest = closest_apart(unit, cell_width, cell_height)
    if closest > 0 and closest * FAITHFUL_UP_TO >= 1:  # to scale: the larger side becomes 1 / closest pixels
        with np.errstate(all="ignore"):
            centres: Floats = (raw - raw.min(axis=0)) * fit_scale(raw, cell_width, cell_height)
        if np.all(np.isfinite(centres)) and centres.max() <= FAITHFUL_UP_TO:
            return centres
        drawn: Floats = unit / closest
        return drawn
    cells = snap_to_cells(unit * (2 * math.sqrt(n) / 1.6), cell_width, cell_height)
    snapped: Floats = cells.astype(np.float64) * np.array([cell_width, cell_height])
    return snapped


def _unit_square(points: Floats) -> Floats:
    """The points moved and scaled by one factor (keeping their shape) so that they span [0, 1] on their longer side."""
    if not np.all(np.isfinite(points)):
        raise ValueError("positions must be finite numbers")
    if not len(points):
        return points.copy()
    big = float(np.abs(points).max()) or 1.0
    shifted = points / big  # within [-1, 1]: the difference of two never overflows
    shifted = shifted - shifted.min(axis=0)
    span = float(shifted.max())
    unit: Floats = shifted / span if span > 0 else shifted
    return unit


def fit_scale(points: Floats, cell_width: float, cell_height: float) -> float:
    """The smallest factor that keeps boxes of ``cell_width`` x ``cell_height`` around the points apart.

    Two boxes are apart when their centres differ by a cell width across or a cell height down,
    so the factor comes from the closest pair in that measure (``closest_apart``); ``math.inf``
    when two points are too close for floats to tell.
    """
    if len(points) < 2:
        return 1.0
    closest = closest_apart(points, cell_width, cell_height)
    return 1.0 / closest if closest > 0 else math.inf


def closest_apart(points: Floats, cell_width: float, cell_height: float) -> float:
    """The closest two points' distance in cells: the larger of their distances across (in cell widths) and
    down (in cell heights). Divide and conquer on the points sorted across: n log n time, linear memory."""
    scaled = np.asarray(points, dtype=np.float64) / np.array([cell_width, cell_height])
    if len(scaled) < 2:
        return math.inf
    order = np.lexsort((scaled[:, 1], scaled[:, 0]))
    closest, _, _ = _closest(scaled[order, 0], scaled[order, 1])
    return closest


_BRUTE_UP_TO = 32


def _closest(x: Floats, y: Floats) -> tuple[float, Floats, Floats]:
    """The closest distance (larger of across and down) among points sorted by ``x``, and the points sorted by y."""
    n = len(x)
    if n <= _BRUTE_UP_TO:
        apart = np.maximum(np.abs(x[:, None] - x[None, :]), np.abs(y[:, None] - y[None, :]))
        upper = apart[np.triu_indices(n, 1)]
        order = np.argsort(y, kind="stable")
        return (float(upper.min()) if len(upper) else math.inf), x[order], y[order]
    middle = n // 2
    split = float(x[middle])
    left, left_x, left_y = _closest(x[:middle], y[:middle])
    right, right_x, right_y = _closest(x[middle:], y[middle:])
    closest = min(left, right)
    both_y = np.concatenate((left_y, right_y))
    order = np.argsort(both_y, kind="stable")  # two sorted runs: merged in linear time
    by_y_x, by_y_y = np.concatenate((left_x, right_x))[order], both_y[order]
    near = np.abs(by_y_x - split) < closest
    strip_x, strip_y = by_y_x[near], by_y_y[near]
    # Within the strip a closer pair is at most 7 places apart in y order: a 2 x 1 block of the current
    # distance holds at most 4 points that are that far apart from each other on one side of the split.
    for k in range(1, min(8, len(strip_x))):
        apart = np.maximum(np.abs(strip_x[k:] - strip_x[:-k]), strip_y[k:] - strip_y[:-k])
        closest = min(closest, float(apart.min()))
    return closest, by_y_x, by_y_y


# ----------------------------------------------------------------------------
# The steps


def _distances(part: list[int], indptr: NDArray[np.int64], targets: NDArray[np.int64]) -> Floats:
    """Doors on the shortest way between every two rooms of one connected part (a walk from each)."""
    table = np.zeros((len(part), len(part)))
    for i, source in enumerate(part):
        table[i] = distances(indptr, targets, [source])[part]
    return table


def _layout_part(part: list[int], indptr: NDArray[np.int64], targets: NDArray[np.int64]) -> Floats:
    n = len(part)
    if n == 1:
        return np.zeros((1, 2))
    if n == 2:
        return np.array([[0.0, 0.0], [1.0, 0.0]])
    d = _distances(part, indptr, targets)
    x = _pivot_start(d)
    weights = np.where(d > 0, 1.0 / np.maximum(d, 1e-12) ** 2, 0.0)
    total = weights.sum(axis=1)
    wd = weights * d
    previous = math.inf
    length, scratch = np.empty_like(d), np.empty_like(d)
    weights_sum_x = np.empty_like(x)
    for step in range(_ITERATIONS):
        # No BLAS (matmul) here: its threads fight for busy CPUs, and its last bits differ between machines.
        # The distances on the page, in place: |xi|^2 + |xj|^2 - 2 xi.xj.
        squares = (x**2).sum(axis=1)
        np.multiply.outer(x[:, 0], x[:, 0], out=length)
        np.multiply.outer(x[:, 1], x[:, 1], out=scratch)
        length += scratch
        length *= -2
        length += squares[:, None]
        length += squares[None, :]
        np.maximum(length, 1e-12, out=length)
        np.sqrt(length, out=length)
        if step % 10 == 0:  # the stress, to stop once it hardly falls any more
            np.subtract(length, d, out=scratch)
            scratch **= 2
            scratch *= weights
            stress = float(scratch.sum())
            if previous < math.inf and previous - stress <= _SETTLED * previous:
                break
            previous = stress
        np.divide(wd, length, out=length)  # now the pull between each two rooms
        pulls = length.sum(axis=1)
        for axis in (0, 1):
            np.multiply(weights, x[:, axis], out=scratch)
            weights_sum_x[:, axis] = scratch.sum(axis=1)
            np.multiply(length, x[:, axis], out=scratch)
            weights_sum_x[:, axis] += pulls * x[:, axis] - scratch.sum(axis=1)
        x = weights_sum_x / total[:, None]
    # Rounded, so that the last bits of a sum never decide a cell.
    return np.round(_upright(x), 6)


def _pivot_start(d: Floats) -> Floats:
    """A first layout from three far-apart rooms: x along the first two, y away from their line.

    A small fixed offset per room keeps rooms that the pivots cannot tell apart from starting
    on the same point (where majorization could never separate them).
    """
    n = len(d)
    a = int(np.argmax(d[0]))
    b = int(np.argmax(d[a]))
    span = max(d[a, b], 1.0)
    x = (d[a] ** 2 - d[b] ** 2) / (2 * span)
    c = int(np.argmax(np.minimum(d[a], d[b])))
    y = d[c] - d[c].mean()
    wobble = ((np.arange(n) * 0.6180339887498949) % 1.0) - 0.5
    return np.stack([x + 0.05 * wobble, 0.6 * y + 0.3 * wobble[::-1]], axis=1)


def _upright(x: Floats) -> Floats:
    """Turn the layout so its long side is horizontal, and mirror it so the first room is top left."""
    centred = x - x.mean(axis=0)
    sxx, syy, sxy = (centred[:, 0] ** 2).sum(), (centred[:, 1] ** 2).sum(), (centred[:, 0] * centred[:, 1]).sum()
    angle = 0.5 * math.atan2(2 * sxy, sxx - syy)
    cos, sin = math.cos(angle), math.sin(angle)
    turned = np.stack([centred[:, 0] * cos + centred[:, 1] * sin, centred[:, 1] * cos - centred[:, 0] * sin], axis=1)
    if turned[0, 0] > 0:
        turned[:, 0] = -turned[:, 0]
    if turned[0, 1] > 0:
        turned[:, 1] = -turned[:, 1]
    return turned


def _pack(parts: list[list[int]], laid: list[Floats], n_rooms: int) -> Floats:
    """Set the parts side by side in rows about as wide as the biggest part, or as their square root."""
    sizes = [p.max(axis=0) - p.min(axis=0) if len(p) else np.zeros(2) for p in laid]
    total_area = sum((w + 1.0) * (h + 1.0) for w, h in sizes)
    row_width = max(max(w for w, _ in sizes) + 1.0, math.sqrt(total_area) * 1.3)
    out = np.zeros((n_rooms, 2))
    x = y = row_height = 0.0
    for part, points, (w, h) in zip(parts, laid, sizes):
        if x > 0 and x + w > row_width:
            x, y, row_height = 0.0, y + row_height + 1.0, 0.0
        out[part] = points - points.min(axis=0) + np.array([x, y])
        x += w + 1.0
        row_height = max(row_height, h)
    return out


def _offsets(radius: int, aspect: float) -> list[tuple[int, int]]:
    """Cell offsets within ``radius``, nearest first (distance in page units), ties in a fixed order."""
    cells = [(dx, dy) for dy in range(-radius, radius + 1) for dx in range(-radius, radius + 1)]
    return sorted(cells, key=lambda c: ((c[0] * aspect) ** 2 + c[1] ** 2, c[1], c[0]))
