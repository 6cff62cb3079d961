"""The scene as SVG text that scripts can read and style sheets can restyle.

Conventions (documented in the README, checked by the tests):

- every room is ``<g class="room" data-room="NAME">`` (``class="room dusty"`` for a dusty
  room) holding one ``<rect>`` with numeric ``x``, ``y``, ``width``, ``height``, its texts
  and a ``<title>``;
- every door is ``<line class="door" data-from="A" data-to="B">`` (a ``<path>`` when bent);
- every drawn best move is ``<g class="move" data-from="A" data-to="B">`` holding one
  ``<line>``, or one ``<path>`` (``M x y Q cx cy x y``) where a straight line would cross another
  room, from the box of A to the box of B, with the arrowhead marker at its end;
- a drawn tour (``dusty draw --tour-from``) adds ``<g class="steps">`` last, holding one
  ``<g class="step" data-from="A" data-to="B">`` per arrow of the tour: a ``<rect>`` and a
  ``<text>`` with the numbers of the steps through that door;
- no ``transform`` anywhere, so coordinates are what they say; names are escaped.
"""

from __future__ import annotations

from xml.sax.saxutils import escape

from dusty_cli.drawing.mapsvg import map_rooms, map_walls
from dusty_cli.drawing.numbers import number_text as _n
from dusty_cli.run.scene import DOOR, DUST, INK, MOVE, WALL, Scene, value_text

FONT_FAMILY = "DejaVu Sans, Verdana, Arial, sans-serif"


def scene_svg(scene: Scene) -> str:
    """The SVG document of ``scene``: same scene, same bytes."""
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{_n(scene.width)}" height="{_n(scene.height)}" '
        f'viewBox="0 0 {_n(scene.width)} {_n(scene.height)}" font-family="{FONT_FAMILY}" class="dusty-{scene.kind}">',
        f"<title>{_t(scene.title)}</title>",
        "<defs>",
        '<marker id="arrowhead" viewBox="0 0 10 10" refX="7" refY="5" markerWidth="4" markerHeight="4" '
        f'orient="auto"><path d="M 0 0 L 10 5 L 0 10 z" fill="{MOVE}"/></marker>',
        "</defs>",
        f'<rect class="background" x="0" y="0" width="{_n(scene.width)}" height="{_n(scene.height)}" fill="#ffffff"/>',
        '<g class="legend">',
    ]
    for text in scene.texts:
        weight = ' font-weight="bold"' if text.bold else ""
        out.append(
            f'<text x="{_n(text.x)}" y="{_n(text.y)}" font-size="{_n(text.size)}"{weight} fill="{INK}">'
            f"{_t(text.text)}</text>"
        )
    for s in scene.swatches:
        out.append(
            f'<rect x="{_n(s.x)}" y="{_n(s.y)}" width="{_n(s.width)}" height="{_n(s.height)}" fill="{s.fill}" '
            f'stroke="{s.stroke}" stroke-width="{_n(s.stroke_width)}"/>'
        )
    (x1, y1), (x2, y2) = scene.legend_arrow
    out.append(
        f'<line x1="{_n(x1)}" y1="{_n(y1)}" x2="{_n(x2)}" y2="{_n(y2)}" stroke="{MOVE}" '
        f'stroke-width="{_n(scene.arrow_width)}" marker-end="url(#arrowhead)"/>'
    )
    out.append("</g>")
    layers = {"doors": _doors(scene), "moves": _moves(scene), "rooms": _rooms(scene)}
    order: tuple[str, ...] = ("doors", "moves", "rooms") if scene.kind == "plan" else ("rooms", "doors", "moves")
    if scene.kind == "map":  # real shapes: the walls over the rooms, then doors and moves (see mapsvg)
        layers = {**layers, "rooms": map_rooms(scene), "walls": map_walls(scene)}
        order = ("rooms", "walls", "doors", "moves")
    for name in order:
        out.append(f'<g class="{name}">')
        out.extend(layers[name])
        out.append("</g>")
    if scene.steps:
        out.append('<g class="steps">')
        out.extend(_steps(scene))
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _rooms(scene: Scene) -> list[str]:
    lines = []
    for room in scene.rooms:
        kind = "room dusty" if room.dusty else "room"
        stroke = DUST if room.dusty else WALL
        lines.append(f'<g class="{kind}" data-room={_a(room.name)}>')
        about = value_text(room.value) + (", dusty" if room.dusty else "")
        lines.append(f"<title>{_t(room.name)}: {_t(about)}</title>")
        lines.append(
            f'<rect x="{_n(room.x)}" y="{_n(room.y)}" width="{_n(room.width)}" height="{_n(room.height)}" '
            f'fill="{room.fill}" stroke="{stroke}" stroke-width="{_n(room.stroke_width)}"'
            + (' rx="4"' if scene.kind == "plan" else "")
            + "/>"
        )
        if room.label and scene.kind == "plan":
            cx, cy = room.x + room.width / 2, room.y + room.height / 2
            lines.append(
                f'<text x="{_n(cx)}" y="{_n(cy - 3)}" font-size="{_n(room.font_size)}" text-anchor="middle" '
                f'fill="{INK}">{_t(room.label)}</text>'
            )
            lines.append(
                f'<text x="{_n(cx)}" y="{_n(cy + 13)}" font-size="{_n(room.font_size - 2)}" '
                f'text-anchor="middle" fill="{INK}">{_t(room.note)}</text>'
            )
        elif room.label:
            lines.append(
                f'<text x="{_n(room.x + 4)}" y="{_n(room.y + room.font_size + 2)}" '
                f'font-size="{_n(room.font_size)}" fill="{INK}">{_t(room.label)}</text>'
            )
            lines.append(
                f'<text x="{_n(room.x + 4)}" y="{_n(room.y + room.height - 5)}" '
                f'font-size="{_n(room.font_size - 1)}" fill="{INK}">{_t(room.note)}</text>'
            )
        lines.append("</g>")
    return lines


def _doors(scene: Scene) -> list[str]:
    names = [room.name for room in scene.rooms]
    lines = []
    for d in scene.doors:
        ends = f"data-from={_a(names[d.a])} data-to={_a(names[d.b])}"
        paint = f'stroke="{d.colour if scene.kind != "plan" else DOOR}" stroke-width="{_n(d.width)}"'
        if d.bend is None:
            lines.append(
                f'<line class="door" {ends} x1="{_n(d.x1)}" y1="{_n(d.y1)}" x2="{_n(d.x2)}" y2="{_n(d.y2)}" {paint}/>'
            )
        else:
            lines.append(
                f'<path class="door" {ends} d="M {_n(d.x1)} {_n(d.y1)} Q {_n(d.bend[0])} {_n(d.bend[1])} '
                f'{_n(d.x2)} {_n(d.y2)}" fill="none" {paint}/>'
            )
    return lines


def _moves(scene: Scene) -> list[str]:
    names = [room.name for room in scene.rooms]
    lines = []
    for move in scene.moves:
        (x1, y1), (x2, y2) = move.points[0], move.points[-1]
        paint = f'stroke="{MOVE}" stroke-width="{_n(move.width)}" marker-end="url(#arrowhead)"'
        if len(move.points) == 2:
            shape = f'<line x1="{_n(x1)}" y1="{_n(y1)}" x2="{_n(x2)}" y2="{_n(y2)}" {paint}/>'
        else:
            cx, cy = move.points[1]
            shape = f'<path d="M {_n(x1)} {_n(y1)} Q {_n(cx)} {_n(cy)} {_n(x2)} {_n(y2)}" fill="none" {paint}/>'
        lines.append(
            f'<g class="move" data-from={_a(names[move.a])} data-to={_a(names[move.b])}>'
            f"<title>{_t(names[move.a])} → {_t(names[move.b])}</title>{shape}</g>"
        )
    return lines


def _steps(scene: Scene) -> list[str]:
    names = [room.name for room in scene.rooms]
    lines = []
    for step in scene.steps:
        width = len(step.text) * step.size * 0.62 + 6
        height = step.size + 4
        lines.append(
            f'<g class="step" data-from={_a(names[step.a])} data-to={_a(names[step.b])}>'
            f'<rect x="{_n(step.x - width / 2)}" y="{_n(step.y - height / 2)}" width="{_n(width)}" '
            f'height="{_n(height)}" fill="#ffffff" stroke="{MOVE}" stroke-width="1"/>'
            f'<text x="{_n(step.x)}" y="{_n(step.y + step.size * 0.36)}" font-size="{_n(step.size)}" '
            f'text-anchor="middle" font-weight="bold" fill="{MOVE}">{_t(step.text)}</text></g>'
        )
    return lines


def _t(text: str) -> str:
    return escape(text)


def _a(text: str) -> str:
    return '"' + escape(text, {'"': "&quot;"}) + '"'
