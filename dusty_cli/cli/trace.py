"""``dusty trace``: the first episodes of training move by move, each update written out with its numbers."""

from typing import Annotated, Any

import typer

from dusty_cli.cli.options import (
    TRAINING_SETTINGS,
    ApartmentArg,
    CleanOpt,
    JsonOpt,
    checked,
    clean_rule,
    command,
    with_settings,
)
from dusty_cli.cli.output import console, print_json
from dusty_cli.errors import UsageError


def walk_rooms(text: str | None) -> list[str] | None:
    """The rooms of ``--walk a,b,c``; an empty name is a usage error."""
    if text is None:
        return None
    names = [name.strip() for name in text.split(",")]
    if any(not name for name in names):
        raise UsageError(f"--walk {text!r}: a room name is empty; give rooms separated by single commas")
    return names


@with_settings(*(name for name in TRAINING_SETTINGS if name != "episodes"))
def trace_command(
    apartment: ApartmentArg,
    flags: dict[str, Any],
    episodes: Annotated[
        int | None,
        typer.Option(
            "--episodes",
            parser=checked("episodes"),
            show_default="2",
            help="Episodes to trace, at most 10,000.",
        ),
    ] = None,
    moves: Annotated[
        int | None,
        typer.Option("--moves", min=0, show_default="every move", help="Show at most N moves."),
    ] = None,
    walk: Annotated[
        str | None,
        typer.Option(
            "--walk",
            show_default=False,
            help="Replay this walk, rooms separated by commas (each step through a door), instead of training's "
            "random moves.",
        ),
    ] = None,
    repeat: Annotated[
        int | None,
        typer.Option("--repeat", min=1, show_default="1", help="With --walk: replay it N times."),
    ] = None,
    clean: CleanOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Print the first episodes of training on APARTMENT move by move, each update with its numbers.

    A trace is training, shown: the same seed, settings and draws as 'dusty train', so its table after
    N episodes is 'dusty train --episodes N''s, bit for bit. Nothing is saved.
    """
    from dusty_cli.run import trace
    from dusty_cli.text import lines
    from dusty_cli.text import trace as text

    rooms = walk_rooms(walk)
    if repeat is not None and rooms is None:
        raise UsageError("--repeat replays a walk; give the walk too, e.g. --walk hallway,bedroom --repeat 2")
    if rooms is not None and episodes is not None:
        raise UsageError("--episodes counts training's episodes; a --walk is replayed --repeat N times instead")
    given = {**flags, "episodes": episodes if episodes is not None else 2}
    report = trace.trace(apartment, given, moves=moves, walk=rooms, repeat=repeat or 1, clean=clean_rule(clean))
    lines.print_warnings(console(stderr=True), report.apartment)
    if as_json:
        print_json(text.trace_json(report))
    else:
        text.print_trace(console(), report)


def register(app: typer.Typer) -> None:
    command(
        app,
        "trace",
        "dusty trace apartments/five_rooms.yaml",
        'dusty trace apartments/five_rooms.yaml --alpha 1 --walk hallway,bedroom,"living room" --repeat 2',
        "dusty trace apartments/seven_rooms.yaml --episodes 5 --moves 20 --learner sarsa --json",
    )(trace_command)
