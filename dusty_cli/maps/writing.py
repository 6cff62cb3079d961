"""The apartment file of an imported map, commented like ``dusty init``'s, written in pieces."""

from __future__ import annotations

import json
import re
from collections.abc import Iterator, Sequence

import numpy as np

from dusty_cli.maps.plan import Plan
from dusty_cli.maps.segment import CORE_AREA, HOLE_AREA, MIN_ROOM_AREA

_PLAIN = re.compile(r"[^\s\-?:,\[\]{}#&*!|>'\"%@`0-9+.~][^:#,\[\]{}\n]*")
_WORDS = re.compile(r"(?i)(y|n|yes|no|true|false|on|off|null|nan|inf)")
FORMATS = {"valetudo": "a Valetudo map", "ros": "a ROS map_server map", "image": "a floor-plan image"}


def scalar(text: str) -> str:
    """``text`` as a YAML scalar: plain where YAML reads it back as the same text, else double-quoted."""
    if _PLAIN.fullmatch(text) and text == text.strip() and not _WORDS.fullmatch(text) and ": " not in text:
        return text
    return json.dumps(text, ensure_ascii=False)


def number(value: float) -> str:
    """A number as short decimal text (no exponent, no trailing zeros)."""
    text = f"{value:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def apartment_text(
    plan: Plan,
    *,
    name: str,
    dusty: Sequence[int],
    map_file: str,
    map_shown: str,
    header: Sequence[str] = (),
    resolution_given: bool = False,
) -> Iterator[str]:
    """The file's text, line by line: ``map_file`` is the map's path relative to the file (``map_shown`` as
    the user gave it, for the comment), ``header`` lines come first (a schema line, say)."""
    grid = plan.grid
    rooms = plan.names
    for line in header:
        yield line + "\n"
    size = f"{grid.free.shape[1]:,} x {grid.free.shape[0]:,}"
    yield f"# Imported by 'dusty import' from {FORMATS[grid.format]}: {map_shown}\n"
    yield (
        f"# The map: {grid.width:,} x {grid.height:,} pixels of {number(grid.resolution)} m, "
        f"{size} of them around the floor; unknown pixels count as walls.\n"
    )
    reached = int(plan.pixels.sum())
    yield (
        f"# {reached:,} floor pixels ({number(reached * grid.resolution**2)} m²) are in rooms; "
        f"{plan.dropped:,} pixels the robot cannot reach from the largest free area were dropped.\n"
    )
    yield from _mode_lines(plan)
    yield "# Check it with 'dusty show FILE', train with 'dusty train FILE', draw it with 'dusty draw FILE'.\n"
    yield f"name: {scalar(name)}\n\n"
    if as_text_map(plan):
        yield from _text_map(plan, dusty)
    else:
        yield from _rooms(plan)
        yield from _doors(plan)
        yield "\n# Entering a dusty room earns reward 1.\n"
        yield "dusty: [" + ", ".join(scalar(rooms[d]) for d in dusty) + "]\n\n"
        yield from _positions(plan)
    yield "\n# The map this file was made from, relative to this file; 'dusty draw' draws the rooms' real shapes from it.\n"
    yield "map:\n"
    yield f"  file: {scalar(map_file)}\n"
    if plan.cell_size is not None:
        yield "  mode: cells\n"
        yield f"  cells: {number(plan.cell_size)}\n"
    else:
        yield "  mode: rooms\n"
        yield f"  door_width: {number(plan.door_width)}\n"
    if resolution_given:
        yield f"  resolution: {number(grid.resolution)}\n"


def _mode_lines(plan: Plan) -> Iterator[str]:
    count = len(plan.names)
    per_room = int(plan.pixels.sum()) / max(count, 1)
    if plan.mode == "segments":
        yield (
            f"# Rooms mode: the map's {count} segments are the rooms, named as the owner named them "
            f"(about {per_room:,.0f} pixels a room).\n"
        )
    elif plan.mode == "found":
        yield (
            f"# Rooms mode: {count} rooms found by a distance transform and a watershed (about "
            f"{per_room:,.0f} pixels a room): obstacles under {number(HOLE_AREA)} m² ignored, seeds of at least "
            f"{number(CORE_AREA)} m², rooms of at least {number(MIN_ROOM_AREA)} m².\n"
        )
    else:
        side = plan.cell_size / plan.grid.resolution if plan.cell_size else 1.0
        yield (
            f"# Cells mode: {count:,} squares of {number(plan.cell_size or 0)} m ({number(side)} x {number(side)} "
            "pixels) that are at least half floor; positions are their [column, row].\n"
        )
    if plan.mode != "cells":
        yield f"# A door joins two rooms that touch along at least {number(plan.door_width)} m; its width is beside it.\n"
    elif as_text_map(plan):
        yield "# A door joins two squares side by side or one above the other whose floor touches: here every such pair.\n"
    else:
        yield (
            "# A door joins two squares side by side or one above the other whose floor touches; some such pairs\n"
            "# are walled off, which a grid text map cannot say, so the rooms and doors are listed.\n"
        )


def _square_table(plan: Plan) -> np.ndarray:
    """bool (rows, columns): which squares of a cells-mode plan are rooms."""
    assert plan.cells is not None, "a cells-mode plan has squares"
    columns, rows = plan.cells.max(axis=0) + 1 if len(plan.cells) else (0, 0)
    table = np.zeros((int(rows), int(columns)), dtype=bool)
    table[plan.cells[:, 1], plan.cells[:, 0]] = True
    return table


def as_text_map(plan: Plan) -> bool:
    """Whether a plan is written as a ``grid:`` text map: in cells mode, when its doors are exactly the text
    map's (every two squares side by side or one above the other are joined, as always at the pixel size)."""
    if plan.mode != "cells" or plan.cells is None:
        return False
    table = _square_table(plan)
    neighbours = int((table[:, :-1] & table[:, 1:]).sum() + (table[:-1, :] & table[1:, :]).sum())
    return neighbours == len(plan.doors)


def _text_map(plan: Plan, dusty: Sequence[int]) -> Iterator[str]:
    """The squares as a ``grid:`` block: '.' a room, 'D' a dusty one, '#' no room (the format's text map)."""
    assert plan.cells is not None, "a cells-mode plan has squares"
    table = np.where(_square_table(plan), ord("."), ord("#")).astype(np.uint8)
    marked = plan.cells[list(dusty)]
    table[marked[:, 1], marked[:, 0]] = ord("D")
    yield (
        "# The squares as a text map, row by row: '.' a room, 'D' a dusty room (entering it earns reward 1),\n"
        "# '#' no room; room rNcM is row N, column M from the top left, at position [M - 1, N - 1].\n"
    )
    yield "grid: |\n"
    for row in table:
        yield "  " + row.tobytes().decode("ascii") + "\n"


def _rooms(plan: Plan) -> Iterator[str]:
    if plan.mode == "cells":
        yield "# Every square, row by row.\nrooms:\n"
        for start in range(0, len(plan.names), 12):
            yield "  - " + "\n  - ".join(plan.names[start : start + 12]) + "\n"
        return
    yield "# Every room, with its floor area.\nrooms:\n"
    areas = plan.areas
    for index, room in enumerate(plan.names):
        yield f"  - {scalar(room)}  # {number(round(float(areas[index]), 2))} m², {int(plan.pixels[index]):,} pixels\n"


def _doors(plan: Plan) -> Iterator[str]:
    rooms = plan.names
    if not len(plan.doors):
        yield "\ndoors: []\n"
        return
    yield "\n# Each door joins two rooms and goes both ways.\ndoors:\n"
    cells = plan.mode == "cells"
    for (a, b), width in zip(plan.doors.tolist(), plan.door_widths.tolist()):
        note = "" if cells else f"  # {number(round(width, 2))} m wide"
        yield f"  - [{scalar(rooms[a])}, {scalar(rooms[b])}]{note}\n"


def _positions(plan: Plan) -> Iterator[str]:
    if plan.mode == "cells":
        yield "# Each square's [column, row], for 'dusty draw' and the terminal map.\npositions:\n"
    else:
        yield "# Each room's centre in metres from the map's top-left corner, y downward.\npositions:\n"
    for room, (x, y) in zip(plan.names, plan.positions().tolist()):
        yield f"  {scalar(room)}: [{number(x)}, {number(y)}]\n"
