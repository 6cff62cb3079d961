"""What ``dusty import`` shows: a short summary (text) or everything it found (``--json``)."""

from __future__ import annotations

from typing import Any

from rich.console import Console
from rich.text import Text

from dusty_cli.maps.plan import pixel_runs
from dusty_cli.maps.writing import FORMATS, number
from dusty_cli.names import listing, printable
from dusty_cli.reading.jsontext import json_text
from dusty_cli.run.importmap import ImportReport

MODES = {"segments": "the map's segments", "found": "rooms found in the free space", "cells": "cells"}


def print_import(console: Console, report: ImportReport) -> None:
    """The summary after the file was written (without ``--out`` the file itself is printed instead)."""
    plan = report.plan
    grid = plan.grid
    rooms = plan.names
    lines = [
        f"Imported {report.map_path} ({FORMATS[grid.format]}, {number(grid.resolution)} m pixels): "
        f"{len(rooms):,} rooms from {MODES[plan.mode]}, {len(plan.doors):,} doors, "
        f"{plan.dropped:,} unreachable pixels dropped.",
        f"Wrote {report.out}: dust in {listing([rooms[d] for d in report.dusty])}. "
        f"Next: dusty show {report.out}, dusty train {report.out}, dusty draw {report.out} --out plan.svg",
    ]
    for line in lines:
        console.print(Text(printable(line)), soft_wrap=True)


def import_json(report: ImportReport) -> dict[str, Any]:
    """What ``--json`` prints: the map, and per room its area, centre, doors and pixels."""
    plan = report.plan
    grid = plan.grid
    rooms = plan.names
    doors: list[list[dict[str, Any]]] = [[] for _ in rooms]
    for (a, b), width in zip(plan.doors.tolist(), plan.door_widths.tolist()):
        doors[a].append({"to": rooms[b], "width": round(width, 4)})
        doors[b].append({"to": rooms[a], "width": round(width, 4)})
    runs = pixel_runs(plan)
    positions = plan.positions().tolist()
    areas = plan.areas.tolist()
    dusty = set(report.dusty)
    return {
        "map": {
            "path": report.map_path,
            "format": grid.format,
            "width": grid.width,
            "height": grid.height,
            "pixel_size": grid.resolution,
            "mode": plan.mode,
            "door_width": plan.door_width if plan.mode != "cells" else None,
            "cell_size": plan.cell_size,
            "dropped_pixels": plan.dropped,
        },
        "apartment": report.out,
        "name": report.name,
        "rooms": [
            {
                "name": room,
                "area": round(areas[i], 4),
                "centre": positions[i],
                "dusty": i in dusty,
                "doors": doors[i],
                "pixels": runs[i].tolist(),
            }
            for i, room in enumerate(rooms)
        ],
    }


def import_json_text(report: ImportReport) -> str:
    """``import_json`` as JSON text, each run and each centre on one line."""
    return json_text(
        import_json(report), one_line=lambda value: bool(value) and all(type(v) in (int, float) for v in value)
    )
