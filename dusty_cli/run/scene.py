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
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dusty_cli.errors import ApartmentError
from dusty_cli.learning.values import room_max
from dusty_cli.model.layout import MAX_AUTO_ROOMS, auto_layout, grid_cells, place, snap_to_cells
from dusty_cli.run.bends import Point, bends, between, curve, rounded

if TYPE_CHECKING:
    from dusty_cli.learning.policy import Policy
    from dusty_cli.model.apartment import Apartment

Span = tuple[float, float]
Cells = Sequence[tuple[int, int]]
Legend = tuple[tuple["Text", ...], tuple["Swatch", ...], tuple[Point, Point]]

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
    points: tuple[Point, ...]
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
class Step:
    """A numbered label on a move of a drawn tour (``dusty draw --tour-from``): the steps that take that door."""

    a: int
    b: int
    x: float
    y: float
    text: str
    """The step numbers, e.g. '2' or '2, 6'."""
    size: float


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
    legend_arrow: tuple[Point, Point]
    arrow_width: float
    outlines: tuple[tuple[tuple[tuple[float, float], ...], ...], ...] = ()
    """A map drawing's rooms as their real shapes: per room, its rings of points (``run.mapscene``)."""
    anchors: tuple[tuple[float, float], ...] = ()
    """A map drawing's label point of each room, well inside its shape."""
    walls: tuple[tuple[tuple[float, float], ...], ...] = ()
    """A map drawing's walls: rings of points around the map's wall pixels."""
    steps: tuple[Step, ...] = ()
    """With ``--tour-from``: the tour's step numbers on its moves, drawn last."""


def build_scene(
    apartment: Apartment,
    policy: Policy,
    values_from: str,
    arrows: Sequence[tuple[int, ...]] | None = None,
    title: str | None = None,
) -> Scene:
    """The drawing of ``apartment`` shaded and arrowed by ``policy``; ``values_from`` says whose values they are.

    Only moves through the apartment's doors are drawn: a policy trained before a door was taken
    out (a stale one) has no arrow through the wall. ``arrows`` (per room, the rooms to draw a move
    to) replaces the best moves (``run.tour_scene`` draws a tour so), ``title`` the title.
    With ``clean: all`` a dusty room has moves too (its start state's) and gets its arrows.
    """
    if tuple(policy.rooms) != tuple(apartment.rooms):
        raise ValueError("the policy's rooms are not the apartment's rooms")
    n = len(apartment.rooms)
    values = _room_values(policy, n)
    known = [v for v in values if v is not None]
    span = (min(known), max(known)) if known else (0.0, 1.0)
    dusty = set(apartment.dusty)
    doors = {*apartment.doors, *((b, a) for a, b in apartment.doors)}
    ends = dusty if policy.tour is None else set()
    chosen = arrows if arrows is not None else [() if room in ends else policy.best_moves(room) for room in range(n)]
    best = [through_doors(doors, room, chosen[room]) for room in range(n)]
    cells = grid_cells(apartment.positions, apartment.doors) if apartment.positions else None
    title = title or f"{apartment.name}: values from {values_from}"
    if cells is None and apartment.map is not None and apartment.map.mode == "rooms":
        from dusty_cli.run.mapscene import map_scene  # the real shapes, from the map the apartment was imported from

        legend = _legend(title, span, dusty_width=3.0)
        return map_scene(apartment, values, span, dusty, best, title, legend, _header_width(title))
    if cells is not None:
        return _grid_scene(apartment, cells, values, span, dusty, best, title)
    return _plan_scene(apartment, values, span, dusty, best, title)


def through_doors(doors: set[tuple[int, int]], room: int, moves: Sequence[int]) -> tuple[int, ...]:
    """The ``moves`` from ``room`` that go through one of the ``doors`` (each pair in both directions)."""
    return tuple(b for b in moves if (room, b) in doors)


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


def _plan_scene(
    apartment: Apartment,
    values: list[float | None],
    span: Span,
    dusty: set[int],
    best: list[tuple[int, ...]],
    title: str,
) -> Scene:
    n = len(apartment.rooms)
    labels = [_shorten(name, MAX_LABEL) for name in apartment.rooms]
    longest = max(len(label) for label in [*labels, "dusty · 0.00"])
    box_w = rounded(max(96.0, longest * FONT_SIZE * CHAR_WIDTH + 20))
    box_h = 42.0
    cell_w, cell_h = box_w + 56, box_h + 46
    if apartment.positions is not None:
        centres = place(np.asarray(apartment.positions, dtype=np.float64), cell_w, cell_h)
    else:
        if n > MAX_AUTO_ROOMS:
            raise ApartmentError(
                f"{apartment.source}: {n} rooms are more than the {MAX_AUTO_ROOMS} that dusty lays out "
                "automatically; give every room a position under 'positions' to draw it"
            )
        laid = snap_to_cells(auto_layout(n, apartment.doors), cell_w, cell_h)
        centres = laid.astype(np.float64) * np.array([cell_w, cell_h])
    left, top = MARGIN + box_w / 2, MARGIN + HEADER + box_h / 2  # where the first row's and column's centres are
    rooms = []
    boxes = []
    for i, name in enumerate(apartment.rooms):
        cx, cy = float(centres[i, 0]) + left, float(centres[i, 1]) + top
        x, y = rounded(cx - box_w / 2), rounded(cy - box_h / 2)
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
    bent = bends(boxes, [(a, b) for a, b in apartment.doors] + [(a, b) for a in range(n) for b in best[a]], page)
    doors = []
    for a, b in apartment.doors:
        bend = bent.get((min(a, b), max(a, b)))
        doors.append(
            Door(
                a,
                b,
                rounded(centre[a][0]),
                rounded(centre[a][1]),
                rounded(centre[b][0]),
                rounded(centre[b][1]),
                2.0,
                DOOR,
                None if bend is None else (rounded(bend[0]), rounded(bend[1])),
            )
        )
    moves = []
    for a in range(n):
        for b in best[a]:
            shift = 4.0 if a in best[b] else 0.0
            bend = bent.get((min(a, b), max(a, b)))
            points = between(boxes[a], boxes[b], shift) if bend is None else curve(boxes[a], boxes[b], bend, shift)
            moves.append(Move(a, b, points, 2.5))
    texts, swatches, arrow = _legend(title, span, dusty_width=4.0)
    return Scene(
        float(math.ceil(width)),
        float(math.ceil(height)),
        "plan",
        title,
        tuple(rooms),
        tuple(doors),
        tuple(moves),
        texts,
        swatches,
        arrow,
        2.5,
    )


def _grid_scene(
    apartment: Apartment,
    cells: Cells,
    values: list[float | None],
    span: Span,
    dusty: set[int],
    best: list[tuple[int, ...]],
    title: str,
) -> Scene:
    n = len(apartment.rooms)
    columns = max(c for c, _ in cells) + 1
    rows = max(r for _, r in cells) + 1
    tile = float(min(72, max(8, math.floor(1400 / max(columns, rows)))))
    labelled = tile >= 48
    font = 11.0 if labelled else 0.0
    line = max(0.75, min(2.5, tile / 28))
    top = MARGIN + HEADER
    boxes = [(rounded(MARGIN + c * tile), rounded(top + r * tile), tile, tile) for c, r in cells]
    rooms = []
    for i, name in enumerate(apartment.rooms):
        x, y, w, h = boxes[i]
        label = _shorten(name, max(1, int((tile - 8) / (font * CHAR_WIDTH)))) if labelled else ""
        note = (("dust " if i in dusty and tile >= 64 else "") + value_text(values[i])) if labelled else ""
        wall = max(2.5, tile / 12) if i in dusty else max(0.5, tile / 48)
        rooms.append(
            Room(i, name, x, y, w, h, shade(values[i], *span), values[i], i in dusty, label, note, font, rounded(wall))
        )
    doors = [_grid_door(a, b, cells, tile, top) for a, b in apartment.doors]
    moves = []
    for a in range(n):
        x, y, w, h = boxes[a]
        cx, cy = x + w / 2, y + h / 2
        for b in best[a]:
            dx, dy = cells[b][0] - cells[a][0], cells[b][1] - cells[a][1]
            start = (rounded(cx), rounded(cy))  # from the middle: tied moves fan out from one point
            end = (rounded(cx + dx * w / 2), rounded(cy + dy * h / 2))
            moves.append(Move(a, b, (start, end), rounded(line)))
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
        rounded(line),
    )


def _grid_door(a: int, b: int, cells: Cells, tile: float, top: float) -> Door:
    """The opening of a grid door: the middle 44% of the wall the two tiles share."""
    (ca, ra), (cb, rb) = cells[a], cells[b]
    width = rounded(max(1.0, tile / 14))
    if ra == rb:  # side by side: an opening in the vertical wall between them
        x = MARGIN + max(ca, cb) * tile
        y = top + ra * tile + tile / 2
        return Door(a, b, rounded(x), rounded(y - tile * 0.22), rounded(x), rounded(y + tile * 0.22), width, "#ffffff")
    y = top + max(ra, rb) * tile
    x = MARGIN + ca * tile + tile / 2
    return Door(a, b, rounded(x - tile * 0.22), rounded(y), rounded(x + tile * 0.22), rounded(y), width, "#ffffff")


# ----------------------------------------------------------------------------
# Shared steps


def _room_values(policy: Policy, n: int) -> list[float | None]:
    """Each room's best normalized Q, None for a room without moves."""
    indptr = np.asarray(policy.indptr)
    best = room_max(policy.normalized(), indptr)
    has = indptr[:-1] < indptr[1:]
    return [float(best[i]) if has[i] else None for i in range(n)]


def _legend(title: str, span: Span, dusty_width: float) -> Legend:
    """The title, and a key: the shades from the lowest to the highest value drawn, the arrow, the dusty border."""
    y = MARGIN + 16
    texts = [Text(MARGIN, y, title, 15.0, bold=True)]
    ly = y + 24
    swatches = []
    x = MARGIN
    texts.append(Text(x, ly, "best normalized Q:", 11.0))
    x += 11 * CHAR_WIDTH * len("best normalized Q:") + 6
    texts.append(Text(rounded(x), ly, value_text(span[0]), 11.0))
    x += 11 * CHAR_WIDTH * 4 + 4
    for step in range(6):
        swatches.append(Swatch(rounded(x), ly - 10, 14.0, 12.0, shade(step / 5), WALL, 0.75))
        x += 14
    texts.append(Text(rounded(x + 4), ly, value_text(span[1]), 11.0))
    x += 11 * CHAR_WIDTH * 4 + 24
    arrow = ((rounded(x), ly - 4), (rounded(x + 30), ly - 4))
    x += 40
    texts.append(Text(rounded(x), ly, "best move", 11.0))
    x += 11 * CHAR_WIDTH * len("best move") + 18
    swatches.append(Swatch(rounded(x), ly - 10, 20.0, 12.0, "#ffffff", DUST, dusty_width / 1.5))
    texts.append(Text(rounded(x + 26), ly, "dusty room", 11.0))
    return tuple(texts), tuple(swatches), arrow


def _header_width(title: str) -> float:
    legend = MARGIN + 11 * CHAR_WIDTH * 40 + 270
    return max(MARGIN * 2 + len(title) * 15 * CHAR_WIDTH, legend)


def _shorten(name: str, limit: int) -> str:
    return name if len(name) <= limit else name[: max(1, limit - 1)] + "…"
