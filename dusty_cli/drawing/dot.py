"""The scene as Graphviz DOT text, for people who have Graphviz.

Rooms are boxes shaded like the SVG, each at its place in the scene (``pos``, in points,
y up as Graphviz wants it), so ``neato -n2`` draws dusty's own layout; ``dot`` or plain
``neato`` lay it out again their own way. Doors are edges without arrows, best moves
edges with arrows.
"""

from __future__ import annotations

from dusty_cli.drawing.numbers import number_text as _n
from dusty_cli.run.scene import DOOR, DUST, MOVE, WALL, Scene, value_text


def scene_dot(scene: Scene, source_name: str = "drawing") -> str:
    """The DOT text of ``scene``: same scene, same bytes."""
    names = [room.name for room in scene.rooms]
    out = [
        f"// {_comment(scene.title)}",
        f"// Draw it with dusty's layout: neato -n2 -Tsvg {_comment(source_name)}.dot -o {_comment(source_name)}.svg",
        "digraph dusty {",
        f'  graph [label={_q(scene.title)}, labelloc=t, fontname="DejaVu Sans", outputorder=edgesfirst, '
        "splines=false, overlap=false];",
        f'  node [shape=box, style=filled, fontname="DejaVu Sans", fontsize=11, color="{WALL}", fixedsize=true];',
    ]
    shrink = 0.7 if scene.kind == "grid" else 1.0  # grid tiles touch: smaller boxes leave room for the edges
    for room in scene.rooms:
        cx, cy = room.x + room.width / 2, scene.height - (room.y + room.height / 2)
        note = room.note if scene.kind == "plan" else value_text(room.value)  # a tile's border says dusty
        extra = f', color="{DUST}", penwidth=3' if room.dusty else ""
        out.append(
            f'  {_q(room.name)} [label={_label(room.name, note)}, fillcolor="{room.fill}", '
            f'pos="{_n(cx)},{_n(cy)}!", width={_n(room.width * shrink / 72, 3)}, height={_n(room.height * shrink / 72, 3)}{extra}];'
        )
    out.append(f'  edge [dir=none, color="{DOOR}", penwidth=1.5];')
    for door in scene.doors:
        out.append(f"  {_q(names[door.a])} -> {_q(names[door.b])} [class=door];")
    out.append(f'  edge [dir=forward, color="{MOVE}", penwidth=2, arrowsize=0.8, constraint=false];')
    steps = {(step.a, step.b): step.text for step in scene.steps}
    for move in scene.moves:
        label = f", label={_label(steps[(move.a, move.b)])}" if (move.a, move.b) in steps else ""
        out.append(f"  {_q(names[move.a])} -> {_q(names[move.b])} [class=move{label}];")
    out.append("}")
    return "\n".join(out) + "\n"


def _q(text: str) -> str:
    """A DOT quoted string, naming a node: backslashes and quotes escaped."""
    return '"' + _escape(text) + '"'


def _label(*lines: str) -> str:
    """A DOT label of these lines: each escaped (a name's backslash stays a backslash), joined by DOT's ``\\n``."""
    return '"' + "\\n".join(_escape(line) for line in lines) + '"'


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')


def _comment(text: str) -> str:
    return " ".join(text.split())
