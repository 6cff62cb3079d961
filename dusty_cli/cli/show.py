"""``dusty show``: what dusty understood of an apartment file; nothing is trained."""

from pathlib import Path
from typing import Annotated

import typer

from dusty_cli.cli.options import apartment_argument, command, json_option
from dusty_cli.cli.output import console


def show_command(
    apartment: Annotated[Path, apartment_argument("The apartment YAML file to check.")],
    as_json: Annotated[bool, json_option("Print the same facts as JSON instead of text.")] = False,
) -> None:
    """Check APARTMENT and print what dusty understood: rooms, doors, the reward matrix R, warnings.

    Nothing is trained or saved. Run it while writing an apartment file.
    """
    from dusty_cli.run import showing
    from dusty_cli.text import show as render_show

    report = showing.show(apartment)
    if as_json:
        typer.echo(render_show.apartment_json_text(report))
    else:
        render_show.print_apartment(console(), report)


def register(app: typer.Typer) -> None:
    command(app, "show", "dusty show apartments/seven_rooms.yaml", "dusty show apartments/seven_rooms.yaml --json")(
        show_command
    )
