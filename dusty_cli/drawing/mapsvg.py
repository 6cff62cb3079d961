"""The SVG of a map drawing's rooms and walls (``run.mapscene``), for ``svg.scene_svg``.

Each room is ``<g class="room" data-room="NAME">`` holding one ``<path>`` of its real shape (absolute
``M``, ``L`` and ``Z`` only, holes as further rings, ``fill-rule="evenodd"``), its title and its texts
at a point well inside it; the walls are one dark ``<path>`` over the rooms.
"""

from __future__ import annotations

from collections.abc import Sequence
from xml.sax.saxutils import escape

from dusty_cli.drawing.numbers import number_text as number
from dusty_cli.run.scene import DUST, INK, WALL, Scene, value_text

ROOM_EDGE = "#ffffff"


def rings_path(rings: Sequence[Sequence[tuple[float, float]]]) -> str:
    """The ``d`` of a path of closed rings: ``M x y L x y … Z`` for each."""
    parts = []
    for ring in rings:
        points = " L ".join(f"{number(x)} {number(y)}" for x, y in ring)
        parts.append(f"M {points} Z")
    return " ".join(parts)


def text(value: str) -> str:
    """``value`` as SVG character data."""
    return escape(value)


def attribute(value: str) -> str:
    """``value`` as a quoted SVG attribute."""
    return '"' + escape(value, {'"': "&quot;"}) + '"'


def map_rooms(scene: Scene) -> list[str]:
    """One ``<g class="room">`` per room: its title, its real shape as one path, its name and value."""
    lines = []
    for room, rings, (ax, ay) in zip(scene.rooms, scene.outlines, scene.anchors):
        kind = "room dusty" if room.dusty else "room"
        stroke = DUST if room.dusty else ROOM_EDGE
        lines.append(f'<g class="{kind}" data-room={attribute(room.name)}>')
        about = value_text(room.value) + (", dusty" if room.dusty else "")
        lines.append(f"<title>{text(room.name)}: {text(about)}</title>")
        lines.append(
            f'<path d="{rings_path(rings)}" fill="{room.fill}" fill-rule="evenodd" stroke="{stroke}" '
            f'stroke-width="{number(room.stroke_width)}" stroke-linejoin="round"/>'
        )
        if room.label:
            lines.append(
                f'<text x="{number(ax)}" y="{number(ay - 2)}" font-size="{number(room.font_size)}" '
                f'text-anchor="middle" fill="{INK}">{text(room.label)}</text>'
            )
            lines.append(
                f'<text x="{number(ax)}" y="{number(ay + room.font_size)}" font-size="{number(room.font_size - 2)}" '
                f'text-anchor="middle" fill="{INK}">{text(room.note)}</text>'
            )
        lines.append("</g>")
    return lines


def map_walls(scene: Scene) -> list[str]:
    """The walls of the map as one dark path of rings (none for a map without walls)."""
    if not scene.walls:
        return []
    return [f'<path d="{rings_path(scene.walls)}" fill="{WALL}" fill-rule="evenodd" stroke="none"/>']
