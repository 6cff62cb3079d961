"""``dusty generate grid|building|random``: write a generated apartment file."""

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from dusty_cli.cli.options import command, examples_epilog
from dusty_cli.errors import DustyError, UsageError

if TYPE_CHECKING:
    from dusty_cli.run.generate import Floorplan

GenSeed = Annotated[int, typer.Option("--seed", help="Seed that picks the dusty rooms (and a random plan's doors).")]
GenDusty = Annotated[int | None, typer.Option("--dusty", help="How many dusty rooms the seed picks.", show_default="1")]
GenDustyRoom = Annotated[
    list[str] | None,
    typer.Option(
        "--dusty-room",
        help="A dusty room by name, instead of --dusty (repeat for more).",
        show_default=False,
    ),
]
GenName = Annotated[str | None, typer.Option("--name", help="The apartment's name.", show_default="describes the plan")]
GenOut = Annotated[
    Path | None,
    typer.Option("--out", help="Write the apartment file here (atomically).", show_default="print it"),
]


PLAN_FLAGS = {
    "seed": "--seed",
    "width": "grid width W",
    "height": "grid height H",
    "floors": "--floors",
    "rooms_per_floor": "--rooms-per-floor",
    "rooms": "--rooms",
    "extra_doors": "--extra-doors",
    "dusty": "--dusty",
    "dusty_rooms": "--dusty-room",
    "name": "--name",
}
"""How the generators' arguments are called on the command line."""


@contextlib.contextmanager
def plan_flags() -> Iterator[None]:
    """A generator's argument error, worded with the command line's flags."""
    from dusty_cli.run.generate import PlanError

    try:
        yield
    except PlanError as error:
        raise UsageError(error.worded(PLAN_FLAGS)) from None


def write_generated(plan: "Floorplan", out: Path | None, text_map: bool = False) -> None:
    """Print the plan's YAML (a grid's as a text map with ``text_map``), or write it to ``out`` and say so."""
    from dusty_cli.model.apartment import MAX_FILE_BYTES
    from dusty_cli.model.template import schema_line
    from dusty_cli.names import printable

    # the schema line is relative to the file's folder (printed: to the current one, where '>' writes)
    modeline = schema_line(out if out is not None else Path("generated.yaml"))
    text = plan.to_grid_yaml(modeline) if text_map else plan.to_yaml(modeline)
    size = len(text.encode("utf-8"))
    if size > MAX_FILE_BYTES:
        raise UsageError(
            f"the apartment file would be {size / 2**20:.1f} MiB, more than the {MAX_FILE_BYTES // 2**20} MiB "
            "dusty loads; ask for fewer rooms or doors"
        )
    if out is None:
        typer.echo(text, nl=False)
        return
    from dusty_cli.reading.files import cannot_write, write_atomic
    from dusty_cli.text.messages import generated_text

    try:
        write_atomic(out, text)
    except OSError as error:
        raise DustyError(cannot_write(out, "the apartment file", error, "check the path")) from None
    dust = [plan.rooms[d] for d in plan.dusty]
    typer.echo(printable(generated_text(str(out), len(plan.rooms), len(plan.doors), dust)))


def generate_grid_command(
    width: Annotated[int, typer.Argument(metavar="W", help="Rooms per row, at least 1.", show_default=False)],
    height: Annotated[int, typer.Argument(metavar="H", help="Rows, at least 1.", show_default=False)],
    seed: GenSeed = 0,
    dusty: GenDusty = None,
    dusty_room: GenDustyRoom = None,
    name: GenName = None,
    out: GenOut = None,
    rooms_and_doors: Annotated[
        bool,
        typer.Option("--rooms-and-doors", help="Write the rooms and doors as lists instead of a grid: text map."),
    ] = False,
) -> None:
    """A W x H grid of rooms r1c1 … rHcW, each with a door to its neighbours, written as a text map."""
    from dusty_cli.run.generate import grid_plan

    with plan_flags():
        plan = grid_plan(width, height, seed=seed, dusty=dusty, dusty_rooms=dusty_room or (), name=name)
    write_generated(plan, out, text_map=not rooms_and_doors)


def generate_building_command(
    floors: Annotated[int, typer.Option("--floors", help="Floors, at least 1.", show_default=False)],
    rooms_per_floor: Annotated[
        int, typer.Option("--rooms-per-floor", help="Rooms on each floor, at least 1.", show_default=False)
    ],
    seed: GenSeed = 0,
    dusty: GenDusty = None,
    dusty_room: GenDustyRoom = None,
    name: GenName = None,
    out: GenOut = None,
) -> None:
    """A building: on each floor a hallway with doors to the floor's rooms and to the stairs, which join the floors."""
    from dusty_cli.run.generate import building_plan

    with plan_flags():
        plan = building_plan(floors, rooms_per_floor, seed=seed, dusty=dusty, dusty_rooms=dusty_room or (), name=name)
    write_generated(plan, out)


def generate_random_command(
    rooms: Annotated[int, typer.Option("--rooms", help="Rooms, at least 1.", show_default=False)],
    extra_doors: Annotated[
        int, typer.Option("--extra-doors", help="Doors beyond the random tree that connects the rooms.")
    ] = 0,
    seed: GenSeed = 0,
    dusty: GenDusty = None,
    dusty_room: GenDustyRoom = None,
    name: GenName = None,
    out: GenOut = None,
) -> None:
    """A random connected floor plan: a random tree of doors between the rooms, plus extra random doors."""
    from dusty_cli.run.generate import random_plan

    with plan_flags():
        plan = random_plan(rooms, extra_doors, seed=seed, dusty=dusty, dusty_rooms=dusty_room or (), name=name)
    write_generated(plan, out)


def register(app: typer.Typer) -> None:
    generate_app = typer.Typer(
        name="generate",
        help="Write a generated apartment file: a grid, a building or a random floor plan.",
        no_args_is_help=True,
        rich_markup_mode=None,
        epilog=examples_epilog(
            "dusty generate grid 5 5 --out grid.yaml",
            "dusty generate building --floors 3 --rooms-per-floor 6 --out house.yaml",
            "dusty generate random --rooms 50 --extra-doors 20 --seed 1 --out random.yaml",
        ),
    )
    app.add_typer(generate_app, name="generate")
    command(
        generate_app, "grid", "dusty generate grid 5 5 --out grid.yaml", "dusty generate grid 20 10 --dusty 3 --seed 7"
    )(generate_grid_command)
    command(
        generate_app,
        "building",
        "dusty generate building --floors 3 --rooms-per-floor 6 --out house.yaml",
        "dusty generate building --floors 10 --rooms-per-floor 20 --dusty 4",
    )(generate_building_command)
    command(
        generate_app,
        "random",
        "dusty generate random --rooms 40 --extra-doors 10 --out plan.yaml",
        "dusty generate random --rooms 200 --seed 3 --dusty 2",
    )(generate_random_command)
