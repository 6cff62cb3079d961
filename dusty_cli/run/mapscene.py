"""The drawing of an apartment imported from a map: each room as its real shape.

The map (the apartment's ``map:`` key) is read again and its plan made again as ``dusty import`` made
it; each room's pixels are traced into an outline (``maps.outline``) and shaded by the room's value,
the map's walls are drawn dark over them, each door is a light line where its two rooms touch, and
each best move an arrow from beside the room's name through the door's middle to just inside the next
room. Like the other scenes, nothing is decided here: values and moves come from the policy.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from dusty_cli.maps.needs import MapError, ndimage
from dusty_cli.maps.outline import outline
from dusty_cli.maps.plan import Plan, matching, plan_of
from dusty_cli.run.scene import CHAR_WIDTH, HEADER, MARGIN, Door, Move, Room, Scene, Swatch, Text, shade, value_text

if TYPE_CHECKING:
    from dusty_cli.model.apartment import Apartment

PAGE = 960.0
"""The longer side of the map on the page, in pixels (at most 8 page pixels per map pixel)."""
FONT = 11.0
DOOR_COLOUR = "#fff8e1"
ENTRY = 0.4
"""Metres past a door's middle where a move's arrow ends, inside the next room."""
HOLE = 6.0
"""Pixels: holes in a room smaller than this are not cut out of its shape (the walls drawn over it show them)."""


Point = tuple[float, float]
Lines = dict[tuple[int, int], tuple[float, ...]]


def map_scene(
    apartment: Apartment,
    values: list[float | None],
    span: tuple[float, float],
    dusty: set[int],
    best: list[tuple[int, ...]],
    title: str,
    legend: tuple[tuple[Text, ...], tuple[Swatch, ...], tuple[Point, Point]],
    header_width: float,
) -> Scene:
    """The scene of ``apartment`` (with a rooms-mode ``map``), its rooms shaded by ``values``."""
    assert apartment.map is not None, "a map scene is drawn for an apartment with a map"
    try:
        plan = plan_of(apartment.map)
    except MapError as error:
        raise MapError(f"{apartment.source}: cannot draw the rooms' real shapes: {error}") from None
    match = matching(plan, apartment.rooms, apartment.positions, apartment.source)
    height, width = plan.labels.shape
    scale = _r(min(8.0, max(0.25, PAGE / max(width, height))))
    left, top = MARGIN, MARGIN + HEADER

    def page(x: float, y: float) -> tuple[float, float]:
        return (_r(left + x * scale), _r(top + y * scale))

    rooms, outlines, anchors = [], [], []
    for index, name in enumerate(apartment.rooms):
        label = match[index] + 1
        rings = tuple(tuple(page(x, y) for x, y in ring) for ring in outline(plan.labels == label, smallest=HOLE))
        xs = [x for ring in rings for x, _ in ring]
        ys = [y for ring in rings for _, y in ring]
        box = (min(xs), min(ys), _r(max(xs) - min(xs)), _r(max(ys) - min(ys)))
        anchor = page(*plan.centres[match[index]])
        note = value_text(values[index]) + (" · dusty" if index in dusty else "")
        shown, font = _label(name, note, anchor, box)
        rooms.append(
            Room(
                index,
                name,
                *box,
                shade(values[index], *span),
                values[index],
                index in dusty,
                shown,
                note if shown else "",
                font,
                3.0 if index in dusty else 1.0,
            )
        )
        outlines.append(rings)
        anchors.append(anchor)
    walls = tuple(tuple(page(x, y) for x, y in ring) for ring in outline(plan.grid.walls, limit=20_000))
    lines = _door_lines(plan)
    doors = []
    for a, b in apartment.doors:
        key = (min(match[a], match[b]), max(match[a], match[b]))
        if key in lines:
            x1, y1, x2, y2 = lines[key]
            (x1, y1), (x2, y2) = page(x1, y1), page(x2, y2)
        else:  # a door the file adds that the map does not have: drawn between the rooms' centres
            (x1, y1), (x2, y2) = anchors[a], anchors[b]
        doors.append(Door(a, b, x1, y1, x2, y2, _r(max(2.0, scale * 0.8)), DOOR_COLOUR))
    arrows = _Arrows(plan, match, page, scale, lines)
    moves = [
        Move(a, b, _clear_of_label(arrows.points(a, b, anchors), rooms[a]), _r(max(1.5, min(3.0, scale * 0.6))))
        for a in range(len(rooms))
        for b in best[a]
    ]
    texts, swatches, legend_arrow = legend
    page_width = max(2 * MARGIN + width * scale, header_width)
    page_height = top + height * scale + MARGIN
    return Scene(
        float(math.ceil(page_width)),
        float(math.ceil(page_height)),
        "map",
        title,
        tuple(rooms),
        tuple(doors),
        tuple(moves),
        texts,
        swatches,
        legend_arrow,
        _r(max(1.5, min(3.0, scale * 0.6))),
        tuple(outlines),
        tuple(anchors),
        walls,
    )


def _label(
    name: str, note: str, anchor: tuple[float, float], box: tuple[float, float, float, float]
) -> tuple[str, float]:
    """The name as it fits centred on ``anchor`` inside ``box`` (shortened, or empty), and its font size."""
    room = min(anchor[0] - box[0], box[0] + box[2] - anchor[0]) * 2 - 4
    rows = min(anchor[1] - box[1], box[1] + box[3] - anchor[1])
    if rows < FONT * 1.2:
        return "", FONT
    fits = int(room / (FONT * CHAR_WIDTH))
    if fits < min(4, len(name)) or fits < len(note):
        return "", FONT
    return (name if len(name) <= fits else name[: max(1, fits - 1)] + "…"), FONT


def _clear_of_label(points: tuple[Point, ...], room: Room) -> tuple[Point, ...]:
    """The arrow ``points`` with its start moved from the room's label point, along its first leg, to just
    outside the name and value written there (at most 60% of the way to its next point)."""
    if not room.label:
        return points
    (x0, y0), (x1, y1) = points[0], points[1]
    length = math.hypot(x1 - x0, y1 - y0)
    if length == 0:
        return points
    dx, dy = (x1 - x0) / length, (y1 - y0) / length
    font = room.font_size
    half = max(len(room.label) * font, len(room.note) * (font - 2)) * CHAR_WIDTH / 2 + 3
    above, below = 2 + 0.8 * font + 3, font + 0.3 * (font - 2) + 3  # the name's top, the value's bottom
    reach = [half / abs(dx)] if dx else []
    reach += [(above if dy < 0 else below) / abs(dy)] if dy else []
    step = min(min(reach), 0.6 * length)
    return ((_r(x0 + dx * step), _r(y0 + dy * step)), *points[1:])


def _door_lines(plan: Plan) -> Lines:
    return {(int(a), int(b)): tuple(line) for (a, b), line in zip(plan.doors.tolist(), plan.door_lines.tolist())}


class _Arrows:
    """Where each move's arrow runs: from the room's centre, bent through the door's middle, to a point
    just inside the next room (the pixel nearest a point ``ENTRY`` metres past the door, well inside)."""

    def __init__(
        self, plan: Plan, match: list[int], page: Callable[[float, float], Point], scale: float, lines: Lines
    ) -> None:
        self.plan, self.match, self.page, self.scale, self.lines = plan, match, page, scale, lines
        self.inside: dict[int, np.ndarray] = {}

    def points(self, a: int, b: int, anchors: list[tuple[float, float]]) -> tuple[tuple[float, float], ...]:
        pa, pb = self.match[a], self.match[b]
        line = self.lines.get((min(pa, pb), max(pa, pb)))
        if line is None:
            return (anchors[a], anchors[b])
        mx, my = (line[0] + line[2]) / 2, (line[1] + line[3]) / 2
        sx, sy = self.plan.centres[pa]
        length = math.hypot(mx - sx, my - sy) or 1.0
        past = max(3.0, ENTRY / self.plan.grid.resolution)
        tx, ty = mx + (mx - sx) / length * past, my + (my - sy) / length * past
        ex, ey = self._nearest_inside(pb, tx, ty)
        return (anchors[a], self.page(mx, my), self.page(ex, ey))

    def _nearest_inside(self, room: int, x: float, y: float) -> tuple[float, float]:
        if room not in self.inside:
            mask = self.plan.labels == room + 1
            depth = ndimage().distance_transform_edt(np.pad(mask, 1))[1:-1, 1:-1]
            deep = depth >= min(2.5, float(depth.max()))
            ys, xs = np.nonzero(deep)
            self.inside[room] = np.column_stack([xs + 0.5, ys + 0.5])
        points = self.inside[room]
        nearest = int(np.argmin((points[:, 0] - x) ** 2 + (points[:, 1] - y) ** 2))
        return float(points[nearest, 0]), float(points[nearest, 1])


def _r(value: float) -> float:
    return round(float(value), 2) + 0.0
