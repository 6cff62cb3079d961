"""``dusty show``: what dusty understood of an apartment file, as text and as JSON."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from rich import box
from rich.console import Console
from rich.table import Table
from rich.text import Text

from dusty_cli.model.tour import tour_states
from dusty_cli.names import printable
from dusty_cli.reading.jsontext import json_text

if TYPE_CHECKING:
    from dusty_cli.model.apartment import Apartment
    from dusty_cli.run import ShowReport
from dusty_cli.names import plural
from dusty_cli.run.limits import MAX_MATRIX_ROOMS
from dusty_cli.text.lines import Line, number, print_wrapped
from dusty_cli.text.render import TABLE_ROOMS
from dusty_cli.text.summary import slip_text
from dusty_cli.text.tables import fits_width, matrix_tables, print_matrix

REWARD_TITLE = "Reward matrix R"


def apartment_text(apartment: Apartment) -> str:
    """One line: the apartment's name, its file and what it holds."""
    dusty = ", ".join(apartment.rooms[i] for i in apartment.dusty)
    rooms, doors = plural(len(apartment.rooms), "room"), plural(len(apartment.doors), "door")
    return (
        (
            f"{apartment.name} ({apartment.source}): {rooms}, {doors}, "
            f"dust in {dusty}, stay: {'true' if apartment.stay else 'false'}"
        )
        + (f", {slip_text(apartment.slip, ': ')}" if apartment.slip else "")
        + tour_text(apartment)
    )


def tour_text(apartment: Apartment) -> str:
    """With ``clean: all``: the rule and how many states it makes (room x dirty set); else nothing."""
    if apartment.clean != "all":
        return ""
    return f", clean: all ({plural(tour_states(apartment), 'state')}: rooms x 2^{len(apartment.dusty)} dirty sets)"


def rooms_table(report: ShowReport) -> Table:
    """A row per room, in file order: its number, its name, whether it is dusty, its floor area (of a map's
    apartment), its position and its doors."""
    apartment = report.apartment
    areas = report.areas
    table = Table(
        title="Rooms and doors", title_justify="left", header_style="bold", box=box.SIMPLE_HEAD, pad_edge=False
    )
    table.add_column("#", justify="right", no_wrap=True)
    table.add_column("room", overflow="fold")  # fold, never cut: every name is shown whole
    table.add_column("dust")
    if areas is not None:
        table.add_column("m²", justify="right", no_wrap=True)
    if apartment.positions is not None:
        table.add_column("x, y", justify="right", no_wrap=True)
    table.add_column("doors to", overflow="fold")
    dusty = set(apartment.dusty)
    for room, others in enumerate(report.doors):
        mark = ("dusty, may stay" if apartment.stay else "dusty") if room in dusty else ""
        doors = Text(", ".join(apartment.rooms[i] for i in others)) if others else Text("no door", style="dim")
        where = [_point(apartment.positions[room])] if apartment.positions is not None else []
        area = [f"{areas[room]:.2f}"] if areas is not None else []
        table.add_row(
            str(room), Text(apartment.rooms[room]), mark, *area, *where, doors
        )  # Text: a name is never markup
    return table


def _point(point: tuple[float, float]) -> str:
    return ", ".join(number(value) for value in point)


def room_lines(report: ShowReport, places: bool = False) -> list[str]:
    """A line per room: its number, name, dust mark and doors; with ``places``, also its floor area and
    position, as the table shows them (``  0 hallway (12.50 m² x=1 y=0): kitchen``)."""
    apartment = report.apartment
    dusty, width = set(apartment.dusty), len(str(len(apartment.rooms) - 1))
    lines = []
    for room, others in enumerate(report.doors):
        mark = (" [dusty, may stay]" if apartment.stay else " [dusty]") if room in dusty else ""
        doors = ", ".join(apartment.rooms[i] for i in others) if others else "no door"
        where = []
        if places and report.areas is not None:
            where.append(f"{report.areas[room]:.2f} m²")
        if places and apartment.positions is not None:
            x, y = apartment.positions[room]
            where.append(f"x={number(x)} y={number(y)}")
        place = f" ({' '.join(where)})" if where else ""
        lines.append(f"  {room:>{width}} {apartment.rooms[room]}{mark}{place}: {doors}")
    return lines


def reward_tables(console: Console, report: ShowReport) -> tuple[list[Table], str | None]:
    """The article's reward matrix R, labelled like the Q table: -1 no door, 0 into a clean room, 1 into dust."""
    matrix = report.matrix
    assert matrix is not None  # drawn up to TABLE_ROOMS rooms only

    def cell(room: int, other: int) -> Text:
        value = matrix[room][other]
        return Text(str(value), style="dim" if value < 0 else "bold" if value > 0 else "")

    return matrix_tables(console, REWARD_TITLE, report.apartment.rooms, cell, 2)


def reward_legend(apartment: Apartment) -> str:
    stay = "R[d][d] = 1 (stay: true)" if apartment.stay else "R[d][d] = -1 (stay: false)"
    return f"-1 no door   0 door into a clean room   1 door into a dusty room   {stay}"


def print_apartment(console: Console, report: ShowReport) -> None:
    """The text output of ``dusty show``."""
    apartment = report.apartment
    print_wrapped(console, apartment_text(apartment))
    console.print()
    n = len(apartment.rooms)
    table = rooms_table(report) if n <= MAX_MATRIX_ROOMS else None
    if table is not None and fits_width(console, table):
        console.print(table)
        if report.map_problem is not None:
            print_wrapped(console, f"No areas: {report.map_problem}", "yellow")
    elif table is not None:  # too wide for the terminal: a line per room, wrapped at its commas, no name cut
        shown = [word for word, there in (("m²", report.areas), ("x y", apartment.positions)) if there is not None]
        extra = f" ({' '.join(shown)})" if shown else ""
        print_wrapped(console, f"Rooms and doors (# room [dusty]{extra}: doors to)", "bold")
        for line in room_lines(report, places=True):
            print_wrapped(console, line)
    else:  # one plain line per room: a table of this size would take rich seconds to lay out
        console.print(Line("Rooms and doors (# room [dusty]: doors to)", style="bold"))
        console.print(Text("\n".join(printable(line) for line in room_lines(report))), soft_wrap=True)
    console.print()
    if n > TABLE_ROOMS:
        where = "'dusty show --json' gives R as a list of rows" if n <= MAX_MATRIX_ROOMS else "the doors above give it"
        print_wrapped(console, REWARD_TITLE, "bold")
        print_wrapped(console, f"  {n} x {n} cells are more than a terminal shows; {where}")
    else:
        print_matrix(console, *reward_tables(console, report))
        print_wrapped(console, reward_legend(apartment), "dim")
        if apartment.clean == "all":
            print_wrapped(
                console,
                "clean: all: entering a dirty dusty room cleans it; only the move that cleans the last one "
                "earns 1 (and ends the episode), every other door 0",
                "dim",
            )
    console.print()
    if apartment.warnings:
        console.print(Line("Warnings", style="bold"))
        for warning in apartment.warnings:
            print_wrapped(console, f"  {warning}", "yellow")
    else:
        console.print(Line("No warnings: every room has a door and a way to dust."))


def apartment_json(report: ShowReport) -> dict[str, Any]:
    """The object ``dusty show --json`` prints: the same facts as the text, R as a list of rows."""
    apartment = report.apartment
    rooms = apartment.rooms
    return {
        "name": apartment.name,
        "source": apartment.source,
        "rooms": list(rooms),
        "dusty": [rooms[i] for i in apartment.dusty],
        "stay": apartment.stay,
        **({"clean": "all", "states": tour_states(apartment)} if apartment.clean == "all" else {}),
        **(
            {
                "slip": apartment.slip
                if isinstance(apartment.slip, float)
                else {rooms[i]: p for i, p in enumerate(apartment.slip) if p}
            }
            if apartment.slip
            else {}
        ),
        "doors": {rooms[room]: [rooms[i] for i in others] for room, others in enumerate(report.doors)},
        "R": [list(row) for row in report.matrix] if report.matrix is not None else None,
        "positions": (
            {rooms[i]: list(point) for i, point in enumerate(apartment.positions)}
            if apartment.positions is not None
            else None
        ),
        "training": dict(apartment.training),
        "warnings": list(apartment.warnings),
    }


def apartment_json_text(report: ShowReport) -> str:
    """``apartment_json`` as indented JSON text, each row of R (and each position) on one line."""
    return json_text(apartment_json(report), one_line=_is_numbers)


def _is_numbers(value: list[Any]) -> bool:
    """A row of R or an [x, y] position: a list of numbers, written on one line."""
    return bool(value) and all(type(cell) in (int, float) for cell in value)
