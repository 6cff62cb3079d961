"""A drawing of an apartment and its policy as plain data, for every renderer (SVG, DOT, PNG).

The scene takes the values the trainer or the solver decided, through the ``Policy``:
each room is shaded by its best normalized Q (``policy.normalized()``), and each room
that is not dusty gets an arrow for every best move ``policy.best_moves(room)`` gives
(ties included). Nothing is decided here; this only places things.

Two kinds of drawing:

- ``plan``: rooms as labelled boxes joined by door lines, at the file's positions
  (scaled so no two boxes overlap) or laid out automatically (``layout``);
- ``grid``: when the positions form a grid plan (``layout.grid_cells``), a floor-plan
  heat map: one tile per cell, doors as openings in the walls, arrows from the middle
  of a tile to the edge it shares with the next tile (tied moves fan out from the middle).

Coordinates are page pixels, x to the right and y downward; every number is rounded
to 2 decimals so the renderers write the same bytes every time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dusty_cli.errors import ApartmentError
from dusty_cli.learning.solver import room_max
from dusty_cli.model.layout import MAX_AUTO_ROOMS, auto_layout, fit_scale, grid_cells, snap_to_cells

FONT_SIZE = 13.0
CHAR_WIDTH = 0.62
"""A generous width of an average character, in font sizes (DejaVu Sans and Pillow's font are narrower)."""
MAX_LABEL = 24
"""Room names longer than this many characters are shortened with '…' in the box (the full name is kept in data)."""
MARGIN = 20.0
HEADER = 58.0

LOW = (247, 251, 255)
HIGH = (74, 152, 201)
NO_VALUE = "#e6e6e6"
WALL = "#37474f"
DOOR = "#9aa5ab"
MOVE = "#c62828"
DUST = "#8d4a14"
INK = "#1b1b1b"


@dataclass(frozen=True)
class Room:
    index: int
    name: str
    x: float
    y: float
    width: float
    height: float
    fill: str
    value: float | None
    dusty: bool
    label: str
    """The name as shown (shortened when it does not fit); empty on tiles too small for text."""
    note: str
    """The second line: the value, and 'dusty' for a dusty room."""
    font_size: float
    stroke_width: float


@dataclass(frozen=True)
class Door:
    a: int
    b: int
    x1: float
    y1: float
    x2: float
    y2: float
    width: float
    colour: str
    bend: tuple[float, float] | None = None
    """The control point of a quadratic curve, for a door that would cross another room's box; None: straight."""


@dataclass(frozen=True)
class Move:
    a: int
    b: int
    points: tuple[tuple[float, float], ...]
    """Two points (a straight arrow) or three (start, control point, end of a quadratic curve)."""
    width: float


@dataclass(frozen=True)
class Text:
    x: float
    y: float
    text: str
    size: float
    anchor: str = "start"
    bold: bool = False


@dataclass(frozen=True)
class Swatch:
    x: float
    y: float
    width: float
    height: float
    fill: str
    stroke: str
    stroke_width: float


@dataclass(frozen=True)
class Scene:
    """Everything a renderer draws, in drawing order: swatches and texts (the legend), then
    doors, moves and rooms for a plan, or rooms, doors and moves for a grid."""

    width: float
    """Whole pixels, so a picture of it has exactly this size."""
    height: float
    kind: str
    title: str
    rooms: tuple[Room, ...]
    doors: tuple[Door, ...]
    moves: tuple[Move, ...]
    texts: tuple[Text, ...]
    swatches: tuple[Swatch, ...]
    legend_arrow: tuple[tuple[float, float], tuple[float, float]]
    arrow_width: float
    outlines: tuple[tuple[tuple[tuple[float, float], ...], ...], ...] = ()
    """A map drawing's rooms as their real shapes: per room, its rings of points (``run.mapscene``)."""
    anchors: tuple[tuple[float, float], ...] = ()
    """A map drawing's label point of each room, well inside its shape."""
    walls: tuple[tuple[tuple[float, float], ...], ...] = ()
    """A map drawing's walls: rings of points around the map's wall pixels."""


def build_scene(apartment, policy, values_from: str) -> Scene:
    """The drawing of ``apartment`` shaded and arrowed by ``policy``; ``values_from`` says whose values they are."""
    if tuple(policy.rooms) != tuple(apartment.rooms):
        raise ValueError("the policy's rooms are not the apartment's rooms")
    n = len(apartment.rooms)
    values = _room_values(policy, n)
    known = [v for v in values if v is not None]
    span = (min(known), max(known)) if known else (0.0, 1.0)
    dusty = set(apartment.dusty)
    best = [() if room in dusty else policy.best_moves(room) for room in range(n)]
    cells = grid_cells(apartment.positions, apartment.doors) if apartment.positions else None
    title = f"{apartment.name}: values from {values_from}"
    if cells is None and getattr(apartment, "map", None) is not None and apartment.map.mode == "rooms":
        from dusty_cli.run.mapscene import map_scene  # the real shapes, from the map the apartment was imported from

        legend = _legend(title, span, dusty_width=3.0)
        return map_scene(apartment, values, span, dusty, best, title, legend, _header_width(title))
    if cells is not None:
        return _grid_scene(apartment, cells, values, span, dusty, best, title)
    return _plan_scene(apartment, values, span, dusty, best, title)


def shade(value: float | None, low: float = 0.0, high: float = 1.0) -> str:
    """The fill of a room of this value: light at ``low``, blue at ``high``, grey for no value."""
    if value is None:
        return NO_VALUE
    v = min(max((value - low) / (high - low), 0.0), 1.0) if high > low else 1.0
    return "#" + "".join(f"{round(lo + (hi - lo) * v):02x}" for lo, hi in zip(LOW, HIGH))


def value_text(value: float | None) -> str:
    return "no value" if value is None else f"{value:.2f}"


# ----------------------------------------------------------------------------
# The two kinds


def _plan_scene(apartment, values, span, dusty, best, title) -> Scene:
    n = len(apartment.rooms)
    labels = [_shorten(name, MAX_LABEL) for name in apartment.rooms]
    longest = max(len(label) for label in [*labels, "dusty · 0.00"])
    box_w = _r(max(96.0, longest * FONT_SIZE * CHAR_WIDTH + 20))
    box_h = 42.0
    cell_w, cell_h = box_w + 56, box_h + 46
    if apartment.positions is not None:
        points = np.asarray(apartment.positions, dtype=np.float64)
        factor = fit_scale(points, cell_w, cell_h)
        centres = (points - points.min(axis=0)) * factor
        if centres.max() > 40_000:  # a few rooms far closer than the rest: keep their order, in cells
            spread = np.maximum(np.ptp(points, axis=0), 1e-300)
            unit = (points - points.min(axis=0)) / spread.max() * 2 * math.sqrt(n) / 1.6
            centres = snap_to_cells(unit, cell_w, cell_h) * np.array([cell_w, cell_h])
    else:
        if n > MAX_AUTO_ROOMS:
            raise ApartmentError(
                f"{apartment.source}: {n} rooms are more than the {MAX_AUTO_ROOMS} that dusty lays out "
                "automatically; give every room a position under 'positions' to draw it"
            )
        cells = snap_to_cells(auto_layout(n, apartment.doors), cell_w, cell_h)
        centres = cells * np.array([cell_w, cell_h], dtype=np.float64)
    left, top = MARGIN + box_w / 2, MARGIN + HEADER + box_h / 2  # where the first row's and column's centres are
    rooms = []
    boxes = []
    for i, name in enumerate(apartment.rooms):
        cx, cy = float(centres[i, 0]) + left, float(centres[i, 1]) + top
        x, y = _r(cx - box_w / 2), _r(cy - box_h / 2)
        boxes.append((x, y, box_w, box_h))
        note = value_text(values[i]) + (" · dusty" if i in dusty else "")
        rooms.append(
            Room(
                i,
                name,
                x,
                y,
                box_w,
                box_h,
                shade(values[i], *span),
                values[i],
                i in dusty,
                labels[i],
                note,
                FONT_SIZE,
                4.0 if i in dusty else 1.5,
            )
        )
    centre = [(x + w / 2, y + h / 2) for x, y, w, h in boxes]
    width = max(float(centres[:, 0].max()) + left + box_w / 2 + MARGIN if n else 0.0, _header_width(title))
    height = float(centres[:, 1].max()) + top + box_h / 2 + MARGIN
    page = (MARGIN / 2, MARGIN + HEADER - 8, width - MARGIN / 2, height - MARGIN / 2)
    bends = _bends(boxes, [(a, b) for a, b in apartment.doors] + [(a, b) for a in range(n) for b in best[a]], page)
    doors = []
    for a, b in apartment.doors:
        bend = bends.get((min(a, b), max(a, b)))
        doors.append(
            Door(
                a,
                b,
                _r(centre[a][0]),
                _r(centre[a][1]),
                _r(centre[b][0]),
                _r(centre[b][1]),
                2.0,
                DOOR,
                None if bend is None else (_r(bend[0]), _r(bend[1])),
            )
        )
    doors = tuple(doors)
    moves = []
    for a in range(n):
        for b in best[a]:
            shift = 4.0 if a in best[b] else 0.0
            bend = bends.get((min(a, b), max(a, b)))
            points = _between(boxes[a], boxes[b], shift) if bend is None else _curve(boxes[a], boxes[b], bend, shift)
            moves.append(Move(a, b, points, 2.5))
    texts, swatches, arrow = _legend(title, span, dusty_width=4.0)
    return Scene(
        float(math.ceil(width)),
        float(math.ceil(height)),
        "plan",
        title,
        tuple(rooms),
        doors,
        tuple(moves),
        texts,
        swatches,
        arrow,
        2.5,
    )


def _grid_scene(apartment, cells, values, span, dusty, best, title) -> Scene:
    n = len(apartment.rooms)
    columns = max(c for c, _ in cells) + 1
    rows = max(r for _, r in cells) + 1
    tile = float(min(72, max(8, math.floor(1400 / max(columns, rows)))))
    labelled = tile >= 48
    font = 11.0 if labelled else 0.0
    line = max(0.75, min(2.5, tile / 28))
    top = MARGIN + HEADER
    boxes = [(_r(MARGIN + c * tile), _r(top + r * tile), tile, tile) for c, r in cells]
    rooms = []
    for i, name in enumerate(apartment.rooms):
        x, y, w, h = boxes[i]
        label = _shorten(name, max(1, int((tile - 8) / (font * CHAR_WIDTH)))) if labelled else ""
        note = (("dust " if i in dusty and tile >= 64 else "") + value_text(values[i])) if labelled else ""
        wall = max(2.5, tile / 12) if i in dusty else max(0.5, tile / 48)
        rooms.append(
            Room(i, name, x, y, w, h, shade(values[i], *span), values[i], i in dusty, label, note, font, _r(wall))
        )
    doors = [_grid_door(a, b, cells, tile, top) for a, b in apartment.doors]
    moves = []
    for a in range(n):
        x, y, w, h = boxes[a]
        cx, cy = x + w / 2, y + h / 2
        for b in best[a]:
            dx, dy = cells[b][0] - cells[a][0], cells[b][1] - cells[a][1]
            start = (_r(cx), _r(cy))  # from the middle: tied moves fan out from one point
            end = (_r(cx + dx * w / 2), _r(cy + dy * h / 2))
            moves.append(Move(a, b, (start, end), _r(line)))
    width = max(MARGIN * 2 + columns * tile, _header_width(title))
    height = top + rows * tile + MARGIN
    texts, swatches, arrow = _legend(title, span, dusty_width=3.0)
    return Scene(
        float(math.ceil(width)),
        float(math.ceil(height)),
        "grid",
        title,
        tuple(rooms),
        tuple(doors),
        tuple(moves),
        texts,
        swatches,
        arrow,
        _r(line),
    )


def _grid_door(a: int, b: int, cells, tile: float, top: float) -> Door:
    """The opening of a grid door: the middle 44% of the wall the two tiles share."""
    (ca, ra), (cb, rb) = cells[a], cells[b]
    width = _r(max(1.0, tile / 14))
    if ra == rb:  # side by side: an opening in the vertical wall between them
        x = MARGIN + max(ca, cb) * tile
        y = top + ra * tile + tile / 2
        return Door(a, b, _r(x), _r(y - tile * 0.22), _r(x), _r(y + tile * 0.22), width, "#ffffff")
    y = top + max(ra, rb) * tile
    x = MARGIN + ca * tile + tile / 2
    return Door(a, b, _r(x - tile * 0.22), _r(y), _r(x + tile * 0.22), _r(y), width, "#ffffff")


# ----------------------------------------------------------------------------
# Shared steps


def _room_values(policy, n: int) -> list[float | None]:
    """Each room's best normalized Q, None for a room without moves."""
    indptr = np.asarray(policy.indptr)
    best = room_max(policy.normalized(), indptr)
    has = indptr[:-1] < indptr[1:]
    return [float(best[i]) if has[i] else None for i in range(n)]


def _between(a: tuple[float, float, float, float], b: tuple[float, float, float, float], shift: float) -> tuple:
    """An arrow from box ``a`` to box ``b``: along their centre line (over the door), shifted ``shift``
    to its right (so two opposite moves stay apart), from the edge of ``a`` to just inside the edge of ``b``."""
    ax, ay = a[0] + a[2] / 2, a[1] + a[3] / 2
    bx, by = b[0] + b[2] / 2, b[1] + b[3] / 2
    dx, dy = bx - ax, by - ay
    length = math.hypot(dx, dy) or 1.0
    ux, uy = dx / length, dy / length
    sx, sy = ax - uy * shift, ay + ux * shift
    ex, ey = bx - uy * shift, by + ux * shift
    t_out = _exit(sx, sy, ux, uy, a)
    t_in = length - _exit(ex, ey, -ux, -uy, b)
    start = (sx + ux * (t_out - 0.5), sy + uy * (t_out - 0.5))
    end = (sx + ux * (t_in + 0.5), sy + uy * (t_in + 0.5))
    return ((_r(start[0]), _r(start[1])), (_r(end[0]), _r(end[1])))


BEND_UP_TO = 4000
"""Lines that would cross another room's box are bent around it in plans of up to this many rooms."""


def _bends(boxes: list, pairs: list[tuple[int, int]], page: tuple[float, float, float, float]) -> dict:
    """For each pair of rooms whose straight centre line would cross a third room's box, the control
    point of a quadratic curve that crosses fewer boxes (tried at growing offsets, on either side),
    staying on the ``page`` (left, top, right, bottom)."""
    if len(boxes) > BEND_UP_TO or len(boxes) < 3:
        return {}
    rects = np.asarray(boxes, dtype=np.float64)
    out: dict[tuple[int, int], tuple[float, float]] = {}
    for a, b in pairs:
        key = (min(a, b), max(a, b))
        if key in out:
            continue
        (ax, ay), (bx, by) = _middle(boxes[key[0]]), _middle(boxes[key[1]])
        fewest = _crossed(rects, [(ax, ay), (bx, by)], key)
        if not fewest:
            continue
        length = math.hypot(bx - ax, by - ay)
        nx, ny = -(by - ay) / length, (bx - ax) / length
        mx, my = (ax + bx) / 2, (ay + by) / 2
        for offset in (0.2, -0.2, 0.35, -0.35, 0.5, -0.5, 0.7, -0.7, 0.9, -0.9):
            control = (mx + nx * offset * length, my + ny * offset * length)
            line = _sample((ax, ay), control, (bx, by))
            if not all(page[0] <= x <= page[2] and page[1] <= y <= page[3] for x, y in line):
                continue
            crossed = _crossed(rects, line, key)
            if crossed < fewest:
                fewest, out[key] = crossed, control
                if not crossed:
                    break
    return out


def _middle(box) -> tuple[float, float]:
    return box[0] + box[2] / 2, box[1] + box[3] / 2


def _sample(p0, p1, p2, steps: int = 16) -> list[tuple[float, float]]:
    return [_bezier(p0, p1, p2, i / steps) for i in range(steps + 1)]


def _bezier(p0, p1, p2, t: float) -> tuple[float, float]:
    u = 1 - t
    return (u * u * p0[0] + 2 * u * t * p1[0] + t * t * p2[0], u * u * p0[1] + 2 * u * t * p1[1] + t * t * p2[1])


def _crossed(rects: np.ndarray, line: list[tuple[float, float]], ends: tuple[int, int]) -> int:
    """How many boxes besides those of ``ends`` the polyline passes through (with a margin of 3 pixels)."""
    xs, ys = [p[0] for p in line], [p[1] for p in line]
    near = np.flatnonzero(
        (rects[:, 0] - 3 < max(xs))
        & (rects[:, 0] + rects[:, 2] + 3 > min(xs))
        & (rects[:, 1] - 3 < max(ys))
        & (rects[:, 1] + rects[:, 3] + 3 > min(ys))
    )
    near = near[(near != ends[0]) & (near != ends[1])]
    if not len(near):
        return 0
    rects = rects[near]
    x0, y0 = rects[:, 0] - 3, rects[:, 1] - 3
    x1, y1 = rects[:, 0] + rects[:, 2] + 3, rects[:, 1] + rects[:, 3] + 3
    points = np.asarray(line, dtype=np.float64)
    start, step = points[:-1, None, :], (points[1:] - points[:-1])[:, None, :]  # segments x rectangles
    # Liang-Barsky: the part of each segment inside each rectangle, all at once
    low = np.zeros((len(points) - 1, len(rects)))
    high = np.ones_like(low)
    hit = np.ones(low.shape, dtype=bool)
    for axis, lo_edge, hi_edge in ((0, x0, x1), (1, y0, y1)):
        p = np.broadcast_to(step[:, :, axis], low.shape)
        q_low, q_high = start[:, :, axis] - lo_edge, hi_edge - start[:, :, axis]
        flat = np.abs(p) < 1e-12
        hit &= ~flat | ((q_low >= 0) & (q_high >= 0))
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = -q_low / p, q_high / p
        low = np.where(flat, low, np.maximum(low, np.minimum(t1, t2)))
        high = np.where(flat, high, np.minimum(high, np.maximum(t1, t2)))
    crossed = (hit & (low < high)).any(axis=0)
    return int(crossed.sum())


def _curve(a, b, control: tuple[float, float], shift: float) -> tuple:
    """The part of the quadratic curve from the middle of box ``a`` to the middle of box ``b`` (bent
    through ``control``, moved ``shift`` to its right) that runs from the edge of ``a`` to just inside ``b``."""
    p0, p2 = _middle(a), _middle(b)
    length = math.hypot(p2[0] - p0[0], p2[1] - p0[1]) or 1.0
    nx, ny = -(p2[1] - p0[1]) / length * shift, (p2[0] - p0[0]) / length * shift
    p0, p1, p2 = (p0[0] + nx, p0[1] + ny), (control[0] + nx, control[1] + ny), (p2[0] + nx, p2[1] + ny)

    def inside(point, box) -> bool:
        return box[0] < point[0] < box[0] + box[2] and box[1] < point[1] < box[1] + box[3]

    def edge(box, start_inside: bool, lo: float, hi: float) -> float:
        for _ in range(40):  # the last t still inside (start_inside) or the first t inside (not)
            mid = (lo + hi) / 2
            if inside(_bezier(p0, p1, p2, mid), box) == start_inside:
                lo = mid
            else:
                hi = mid
        return lo if start_inside else hi

    t0 = edge(a, True, 0.0, 1.0)
    t1 = edge(b, False, t0, 1.0)
    # the piece of the curve between t0 and t1 is itself a quadratic curve (its blossom is the control point)
    start, end = _bezier(p0, p1, p2, t0), _bezier(p0, p1, p2, t1)
    mid = tuple((1 - t0) * (1 - t1) * p0[i] + ((1 - t0) * t1 + t0 * (1 - t1)) * p1[i] + t0 * t1 * p2[i] for i in (0, 1))
    return ((_r(start[0]), _r(start[1])), (_r(mid[0]), _r(mid[1])), (_r(end[0]), _r(end[1])))


def _exit(px: float, py: float, ux: float, uy: float, box) -> float:
    """How far from (px, py), inside ``box``, a ray along (ux, uy) goes before it leaves the box."""
    x, y, w, h = box
    limits = []
    if ux > 1e-12:
        limits.append((x + w - px) / ux)
    elif ux < -1e-12:
        limits.append((x - px) / ux)
    if uy > 1e-12:
        limits.append((y + h - py) / uy)
    elif uy < -1e-12:
        limits.append((y - py) / uy)
    return max(0.0, min(limits)) if limits else 0.0


def _legend(title: str, span: tuple[float, float], dusty_width: float):
    """The title, and a key: the shades from the lowest to the highest value drawn, the arrow, the dusty border."""
    y = MARGIN + 16
    texts = [Text(MARGIN, y, title, 15.0, bold=True)]
    ly = y + 24
    swatches = []
    x = MARGIN
    texts.append(Text(x, ly, "best normalized Q:", 11.0))
    x += 11 * CHAR_WIDTH * len("best normalized Q:") + 6
    texts.append(Text(_r(x), ly, value_text(span[0]), 11.0))
    x += 11 * CHAR_WIDTH * 4 + 4
    for step in range(6):
        swatches.append(Swatch(_r(x), ly - 10, 14.0, 12.0, shade(step / 5), WALL, 0.75))
        x += 14
    texts.append(Text(_r(x + 4), ly, value_text(span[1]), 11.0))
    x += 11 * CHAR_WIDTH * 4 + 24
    arrow = ((_r(x), ly - 4), (_r(x + 30), ly - 4))
    x += 40
    texts.append(Text(_r(x), ly, "best move", 11.0))
    x += 11 * CHAR_WIDTH * len("best move") + 18
    swatches.append(Swatch(_r(x), ly - 10, 20.0, 12.0, "#ffffff", DUST, dusty_width / 1.5))
    texts.append(Text(_r(x + 26), ly, "dusty room", 11.0))
    return tuple(texts), tuple(swatches), arrow


def _header_width(title: str) -> float:
    legend = MARGIN + 11 * CHAR_WIDTH * 40 + 270
    return max(MARGIN * 2 + len(title) * 15 * CHAR_WIDTH, legend)


def _shorten(name: str, limit: int) -> str:
    return name if len(name) <= limit else name[: max(1, limit - 1)] + "…"


def _r(value: float) -> float:
    """Rounded to 2 decimals, and never -0.0."""
    return round(float(value), 2) + 0.0
