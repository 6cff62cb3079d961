"""Check an SVG drawing by dusty against the conventions the README promises to scripts.

``read_drawing(svg, apartment)`` parses the text as XML and asserts, independently of dusty's
drawing code: one ``class="room"`` element per room with ``data-room`` and one ``<rect>`` of
numeric ``x``, ``y``, ``width``, ``height`` (``dusty`` in the class exactly for dusty rooms);
one ``class="door"`` element per door with ``data-from``/``data-to``; each ``class="move"``
element holds exactly one ``<line>`` or ``<path>`` whose first point is in or on the box of
``data-from`` and whose last point is in or on the box of ``data-to``, ending in an arrowhead
marker defined in the document; no ``transform`` anywhere; no two room boxes overlap, and no
room's texts stick out of its box. It returns what it read.

A map drawing (root class ``dusty-map``) draws each room as its real shape: one ``<path>`` of
closed rings (``M … L … Z``) instead of the ``<rect>``; its box is the shape's bounding box (boxes
of neighbouring shapes may overlap), and a move's first and last points lie inside the shapes of
``data-from`` and ``data-to`` themselves (even-odd rule), not only in their boxes.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

NS = "{http://www.w3.org/2000/svg}"
EPS = 0.011  # coordinates are written with 2 decimals
CHAR = 0.62  # a generous average character width, in font sizes


@dataclass
class Drawing:
    boxes: dict[str, tuple[float, float, float, float]]
    shapes: dict[str, list[list[tuple[float, float]]]]
    dusty: set[str]
    doors: set[frozenset[str]]
    moves: list[tuple[str, str, tuple[float, float], tuple[float, float]]]
    root: ET.Element


def classes(element: ET.Element) -> list[str]:
    return (element.get("class") or "").split()


def inside(point: tuple[float, float], box: tuple[float, float, float, float]) -> bool:
    x, y, w, h = box
    return x - EPS <= point[0] <= x + w + EPS and y - EPS <= point[1] <= y + h + EPS


def overlap(a, b) -> bool:
    """Interiors overlap (touching edges, as grid tiles do, is not overlapping)."""
    return (
        a[0] < b[0] + b[2] - EPS and b[0] < a[0] + a[2] - EPS and a[1] < b[1] + b[3] - EPS and b[1] < a[1] + a[3] - EPS
    )


def path_points(d: str) -> list[tuple[float, float]]:
    assert re.fullmatch(r"[MLCQ0-9.\s,-]+", d), f"only absolute M, L, C, Q commands: {d!r}"
    numbers = [float(n) for n in re.findall(r"-?\d+(?:\.\d+)?", d)]
    return list(zip(numbers[0::2], numbers[1::2]))


def read_drawing(svg: str, apartment) -> Drawing:
    root = ET.fromstring(svg)
    assert root.tag == NS + "svg"
    for element in root.iter():
        assert "transform" not in element.attrib, f"transform on {element.tag}"
    markers = {m.get("id") for m in root.iter(NS + "marker")}
    is_map = "dusty-map" in classes(root)
    boxes, outlines, dusty, doors, moves = {}, {}, set(), set(), []
    for element in root.iter():
        kinds = classes(element)
        if "room" in kinds:
            name = element.get("data-room")
            assert name is not None and name not in boxes
            if is_map:
                paths = element.findall(NS + "path")
                assert len(paths) == 1 and not element.findall(NS + "rect"), name
                outlines[name] = rings(paths[0].get("d"))
                xs = [x for ring in outlines[name] for x, _ in ring]
                ys = [y for ring in outlines[name] for _, y in ring]
                box = (min(xs), min(ys), max(xs) - min(xs), max(ys) - min(ys))
            else:
                rects = element.findall(NS + "rect")
                assert len(rects) == 1, name
                box = tuple(float(rects[0].get(k)) for k in ("x", "y", "width", "height"))
            boxes[name] = box
            if "dusty" in kinds:
                dusty.add(name)
            for text in element.iter(NS + "text"):
                size, x = float(text.get("font-size")), float(text.get("x"))
                width = len(text.text or "") * size * CHAR
                left = x - width / 2 if text.get("text-anchor") == "middle" else x
                assert box[0] - EPS <= left and left + width <= box[0] + box[2] + EPS, f"text sticks out: {text.text}"
                assert (
                    box[1] - EPS <= float(text.get("y")) - size * 0.8 and float(text.get("y")) <= box[1] + box[3] + EPS
                )
        elif "door" in kinds:
            doors.add(frozenset((element.get("data-from"), element.get("data-to"))))
        elif "move" in kinds:
            shapes = [child for child in element if child.tag in (NS + "line", NS + "path")]
            assert len(shapes) == 1
            shape = shapes[0]
            if shape.tag == NS + "line":
                points = [
                    (float(shape.get("x1")), float(shape.get("y1"))),
                    (float(shape.get("x2")), float(shape.get("y2"))),
                ]
            else:
                points = path_points(shape.get("d"))
            marker = re.fullmatch(r"url\(#(.+)\)", shape.get("marker-end") or "")
            assert marker and marker.group(1) in markers, "an arrowhead marker at the end"
            moves.append((element.get("data-from"), element.get("data-to"), points[0], points[-1]))
    rooms = list(apartment.rooms)
    assert sorted(boxes) == sorted(rooms)
    assert dusty == {rooms[d] for d in apartment.dusty}
    assert doors == {frozenset((rooms[a], rooms[b])) for a, b in apartment.doors}
    for source, target, first, last in moves:
        assert inside(first, boxes[source]), (source, target, first)
        assert inside(last, boxes[target]), (source, target, last)
        if is_map:
            assert in_shape(first, outlines[source]), (source, target, first)
            assert in_shape(last, outlines[target]), (source, target, last)
    if not is_map:
        _no_overlaps(boxes)
    return Drawing(boxes, outlines, dusty, doors, moves, root)


def rings(d: str) -> list[list[tuple[float, float]]]:
    """The closed rings of a shape's path: absolute M, L and Z only."""
    assert re.fullmatch(r"[MLZ0-9.\s-]+", d), f"a shape is M, L and Z only: {d[:80]!r}"
    out = []
    for part in d.split("Z"):
        if part.strip():
            assert part.strip().startswith("M"), part[:40]
            numbers = [float(n) for n in re.findall(r"-?\d+(?:\.\d+)?", part)]
            out.append(list(zip(numbers[0::2], numbers[1::2])))
    return out


def in_shape(point: tuple[float, float], shape: list[list[tuple[float, float]]]) -> bool:
    """Is ``point`` inside the rings (even-odd rule), or within EPS of one of their edges?"""
    x, y = point
    crossings = 0
    for ring in shape:
        for (x1, y1), (x2, y2) in zip(ring, ring[1:] + ring[:1]):
            if _near_segment(x, y, x1, y1, x2, y2):
                return True
            if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
                crossings += 1
    return crossings % 2 == 1


def _near_segment(x, y, x1, y1, x2, y2) -> bool:
    dx, dy = x2 - x1, y2 - y1
    length = dx * dx + dy * dy
    t = 0.0 if length == 0 else max(0.0, min(1.0, ((x - x1) * dx + (y - y1) * dy) / length))
    return (x - x1 - t * dx) ** 2 + (y - y1 - t * dy) ** 2 <= EPS * EPS


def _no_overlaps(boxes: dict) -> None:
    """No two boxes overlap: a sweep along x, so that it stays quick at 10,000 rooms."""
    items = sorted(boxes.items(), key=lambda item: item[1][0])
    for i, (name, box) in enumerate(items):
        for other, second in items[i + 1 :]:
            if second[0] >= box[0] + box[2] - EPS:
                break
            assert not overlap(box, second), f"{name} and {other} overlap"
