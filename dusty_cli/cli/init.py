"""``dusty init``: write a commented apartment file to start from."""

from pathlib import Path
from typing import Annotated

import typer

from dusty_cli.cli.options import command, output_name


def init_command(
    path: Annotated[
        Path,
        typer.Argument(
            help="Where to write the new apartment file.",
            metavar="[PATH]",
            show_default=False,
            parser=output_name("PATH"),
        ),
    ] = Path("apartment.yaml"),
) -> None:
    """Write a commented apartment file to start from (apartment.yaml by default); never overwrites a file."""
    from dusty_cli.names import printable
    from dusty_cli.run import new_file
    from dusty_cli.text.messages import wrote_apartment_text

    report = new_file.init(path)
    typer.echo(printable(wrote_apartment_text(report.path, report.apartment)))


def register(app: typer.Typer) -> None:
    command(app, "init", "dusty init", "dusty init apartments/my_flat.yaml")(init_command)
