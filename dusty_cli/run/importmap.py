"""``dusty import``: a robot's map becomes an apartment file (rooms, doors, positions, the dust, the map)."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from dusty_cli.errors import DustyError, UsageError
from dusty_cli.maps.plan import DOOR_WIDTH, Plan, build_plan
from dusty_cli.maps.source import read_map
from dusty_cli.maps.writing import apartment_text
from dusty_cli.model.template import schema_line
from dusty_cli.names import find_room, listing, printable, suggestion
from dusty_cli.reading.files import NotARegularFile, reason, write_atomic

MAX_DOOR_WIDTH = 10.0


@dataclass(frozen=True, eq=False)
class ImportReport:
    """What an import found and wrote."""

    plan: Plan
    map_path: str
    name: str
    dusty: tuple[int, ...]
    out: str | None
    """The apartment file written, or None (the text is then ``text``)."""
    text: str | None


def import_map(
    map_path: str | Path,
    *,
    out: str | Path | None = None,
    dust: Sequence[str] = (),
    dust_at: Sequence[tuple[float, float]] = (),
    cells: float | None = None,
    resolution: float | None = None,
    door_width: float = DOOR_WIDTH,
) -> ImportReport:
    """Read the map at ``map_path``, make its plan and the apartment file (written to ``out``, else kept as text)."""
    _check_flags(dust, dust_at, cells, door_width, resolution)
    grid = read_map(map_path, resolution)
    if resolution is not None and grid.format != "image":
        raise UsageError(
            f"--resolution is for plain images; {printable(str(map_path))} gives its own pixel size "
            f"({grid.resolution:g} m)"
        )
    plan = build_plan(grid, door_width=door_width, cells=cells)
    dusty = _dusty_rooms(plan, dust, dust_at)
    name = Path(map_path).stem or "imported map"
    where = Path(out) if out is not None else Path("apartment.yaml")
    relative = os.path.relpath(Path(map_path).resolve(), where.resolve().parent)
    header = [line] if (line := schema_line(where)) is not None else []
    pieces = apartment_text(
        plan,
        name=name,
        dusty=dusty,
        map_file=Path(relative).as_posix(),
        map_shown=str(map_path),
        header=header,
        resolution_given=resolution is not None,
    )
    if out is None:
        return ImportReport(plan, str(map_path), name, dusty, None, "".join(pieces))
    try:
        write_atomic(out, pieces)
    except NotARegularFile as error:
        raise DustyError(f"{printable(str(out))}: {error.strerror}; choose another name for the apartment") from None
    except OSError as error:
        raise DustyError(
            f"{printable(str(out))}: cannot write the apartment file ({reason(error)}); check the path"
        ) from None
    return ImportReport(plan, str(map_path), name, dusty, str(out), None)


def _check_flags(
    dust: Sequence[str],
    dust_at: Sequence[tuple[float, float]],
    cells: float | None,
    door_width: float,
    resolution: float | None,
) -> None:
    if not (math.isfinite(door_width) and 0 < door_width <= MAX_DOOR_WIDTH):
        raise UsageError(f"--door-width must be a number of metres in (0, {MAX_DOOR_WIDTH:g}], not {door_width:g}")
    if cells is not None and not (math.isfinite(cells) and 0 < cells <= 100):
        raise UsageError(f"--cells must be a size in metres in (0, 100], not {cells:g}")
    if resolution is not None and not (math.isfinite(resolution) and 0.001 <= resolution <= 10):
        raise UsageError(f"--resolution must be metres per pixel between 0.001 and 10, not {resolution:g}")


def _dusty_rooms(plan: Plan, dust: Sequence[str], dust_at: Sequence[tuple[float, float]]) -> tuple[int, ...]:
    """The rooms of ``--dust`` (by name, loosely) and ``--dust-at`` (the room holding the point), each once."""
    chosen: list[int] = []
    rooms = plan.names
    if not dust and not dust_at:
        quoted = [f"'{printable(r)}'" for r in rooms]
        raise UsageError(
            f"say where the dust is with --dust ROOM or --dust-at X,Y; the rooms are {listing(quoted, 12)}"
        )
    for query in dust:
        index = find_room(rooms, query)
        if index is None:
            raise UsageError(f"--dust names an unknown room '{printable(query)}'; {suggestion(query, rooms)}")
        if index not in chosen:
            chosen.append(index)
    for x, y in dust_at:
        column, row = plan.grid.pixel_of(x, y)
        index = plan.room_at(column, row)
        if index is None:
            quoted = [f"'{printable(r)}'" for r in rooms]
            raise UsageError(
                f"--dust-at {x:g},{y:g} ({plan.grid.coordinates}) is on no room's floor; "
                f"the rooms are {listing(quoted, 12)}"
            )
        if index not in chosen:
            chosen.append(index)
    return tuple(chosen)
