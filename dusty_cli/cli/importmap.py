"""``dusty import``: a robot's map (Valetudo, ROS map_server, a floor-plan image) becomes an apartment file."""

import math
from pathlib import Path
from typing import Annotated

import typer

from dusty_cli.cli.options import command, json_option
from dusty_cli.cli.output import console
from dusty_cli.errors import UsageError
from dusty_cli.reading.outputs import Output, check_outputs


def point(text: str) -> tuple[float, float]:
    """``--dust-at X,Y``: two finite numbers separated by a comma."""
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        x, y = float(parts[0]), float(parts[1])
    except ValueError:
        raise UsageError(
            f"--dust-at {text!r}: give X,Y, two numbers separated by a comma (the map's own coordinates)"
        ) from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise UsageError(f"--dust-at {text!r}: X and Y must be finite numbers")
    return x, y


def import_command(
    map_path: Annotated[
        Path,
        typer.Argument(
            metavar="MAP",
            show_default=False,
            help="A Valetudo map (JSON), a ROS map (YAML, its image beside it) or a floor-plan image (PNG, PGM).",
        ),
    ],
    out: Annotated[
        str | None,
        typer.Option(
            "--out",
            show_default=False,
            help="Write the apartment here (default, or '-': print it).",
        ),
    ] = None,
    dust: Annotated[
        list[str] | None,
        typer.Option("--dust", show_default=False, help="A dusty room, by name (repeat for more)."),
    ] = None,
    dust_at: Annotated[
        list[str] | None,
        typer.Option(
            "--dust-at",
            show_default=False,
            help="The room holding this point is dusty: Valetudo centimetres, ROS map-frame metres, image metres.",
        ),
    ] = None,
    rooms: Annotated[
        bool, typer.Option("--rooms", help="Rooms mode (the default): the map's rooms, or rooms found.")
    ] = False,
    cells: Annotated[
        float | None,
        typer.Option(
            "--cells",
            show_default=False,
            help="Cells mode: every free square of SIZE metres is a room.",
        ),
    ] = None,
    resolution: Annotated[
        float | None,
        typer.Option("--resolution", show_default="0.05", help="Metres per pixel of a plain image."),
    ] = None,
    door_width: Annotated[
        float,
        typer.Option("--door-width", help="Rooms share a door where they touch along this many metres."),
    ] = 0.6,
    as_json: Annotated[bool, json_option("Print what the import found as JSON (rooms, areas, doors, pixels).")] = False,
) -> None:
    """Import MAP as an apartment: rooms, doors, positions, the dust, and the map to draw the real shapes.

    Rooms mode takes the map's own rooms (Valetudo segments) or finds them in the free space; cells mode
    makes a grid plan. At least one --dust or --dust-at is needed.
    """
    from dusty_cli.run import importmap
    from dusty_cli.text import importmap as render_import

    if rooms and cells is not None:
        raise UsageError("give either --rooms or --cells SIZE, not both")
    points = [point(text) for text in dust_at or ()]
    if out == "-":  # the file is printed, as without --out
        out = None
    check_outputs([Output(out, "the apartment", "--out")] if out is not None else [], [(map_path, "map")])
    report = importmap.import_map(
        map_path,
        out=out,
        dust=dust or (),
        dust_at=points,
        cells=cells,
        resolution=resolution,
        door_width=door_width,
    )
    if as_json:
        typer.echo(render_import.import_json_text(report))
    elif report.text is not None:
        typer.echo(report.text, nl=False)
    else:
        render_import.print_import(console(), report)


def register(app: typer.Typer) -> None:
    command(
        app,
        "import",
        "dusty import valetudo_map.json --dust Kitchen --out flat.yaml",
        "dusty import map.yaml --dust-at 1.5,-0.5 --out slam.yaml",
        "dusty import plan.png --resolution 0.02 --cells 0.25 --dust r3c4 --json",
    )(import_command)
