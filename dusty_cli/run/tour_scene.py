"""``dusty draw --tour-from ROOM``: the drawing of one tour (``clean: all``), its moves numbered in order.

The tour is the policy's (``Policy.route``): nothing is decided here. The scene is ``dusty draw``'s
(``run.scene.build_scene``) with the tour's doors as its only arrows, and one label per arrow with
the numbers of the steps that go through it (``2, 6`` when the tour takes a door twice the same way).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING

from dusty_cli.run.bends import rounded
from dusty_cli.run.scene import Move, Scene, Step, build_scene

if TYPE_CHECKING:
    from dusty_cli.learning.policy import Policy
    from dusty_cli.learning.tours import TourRoute
    from dusty_cli.model.apartment import Apartment

LABEL_OFFSET = 11.0
"""How far a plan's step label sits to the right of its arrow (opposite arrows keep their labels apart)."""
TOUR_KEY = "tour move"
"""What the legend calls the arrow in a drawn tour (``best move`` elsewhere; as long, so the key keeps its places)."""
GRID_PART = 0.4
"""Where along a grid arrow (from the tile's middle to its edge) its label sits: off the tile's texts."""


def tour_scene(apartment: Apartment, policy: Policy, values_from: str, route: TourRoute) -> Scene:
    """The drawing of ``route`` (a tour of ``policy``) on ``apartment``, each move labelled with its steps."""
    n = len(apartment.rooms)
    taken: dict[tuple[int, int], list[int]] = {}
    for step, (a, b) in enumerate(zip(route.rooms, route.rooms[1:]), start=1):
        taken.setdefault((a, b), []).append(step)
    arrows = [tuple(sorted(b for a, b in taken if a == room)) for room in range(n)]
    start = apartment.rooms[route.rooms[0]]
    title = f"{apartment.name}: the tour from {start} ({route.moves} moves), values from {values_from}"
    scene = build_scene(apartment, policy, values_from, arrows=arrows, title=title)
    size = 11.0 if scene.kind == "plan" else max(8.0, min(11.0, scene.arrow_width * 5))
    steps = tuple(
        _label(move, ", ".join(str(s) for s in taken[(move.a, move.b)]), size, scene.kind)
        for move in scene.moves
        if (move.a, move.b) in taken
    )
    texts = tuple(replace(text, text=TOUR_KEY) if text.text == "best move" else text for text in scene.texts)
    return replace(scene, steps=steps, texts=texts)


def _label(move: Move, text: str, size: float, kind: str) -> Step:
    """The label of ``move``: halfway along a plan's arrow and moved to its right, or ``GRID_PART`` along a tile's."""
    points = move.points
    if len(points) == 3:
        (x0, y0), (cx, cy), (x2, y2) = points
        x, y = 0.25 * x0 + 0.5 * cx + 0.25 * x2, 0.25 * y0 + 0.5 * cy + 0.25 * y2
    else:
        (x0, y0), (x2, y2) = points
        part = 0.5 if kind == "plan" else GRID_PART
        x, y = x0 + (x2 - x0) * part, y0 + (y2 - y0) * part
    if kind == "plan":
        dx, dy = x2 - x0, y2 - y0
        length = math.hypot(dx, dy) or 1.0
        x, y = x - dy / length * LABEL_OFFSET, y + dx / length * LABEL_OFFSET
    return Step(move.a, move.b, rounded(x), rounded(y), text, size)
