"""The ``dusty`` command line: parse, call the run layer, render its report, map errors to exit codes.

Each command is one module here (``train``, ``solve``, ...): a few lines that
hand what typer parsed to one function of ``dusty_cli.run`` and the report it
gets back to a renderer of ``dusty_cli.text``. Commands import those modules
when they run, so ``dusty --help`` stays quick. ``options`` holds what several
commands share, ``output`` where their output goes, ``process`` the exit
codes, signals and streams. Adding a command is one module with a
``register(app)`` function and its name in ``COMMANDS`` below.
"""

import importlib

import typer

from dusty_cli.cli.options import examples_epilog, plain_metavars
from dusty_cli.cli.process import DustyGroup, no_click_file_checks, root_options

COMMANDS = (
    "train",
    "trace",
    "solve",
    "route",
    "show",
    "init",
    "generate",
    "importmap",
    "compare",
    "draw",
    "report",
    "sweep",
)
"""The command modules of this package, each with ``register(app)``, in the order ``dusty --help`` lists them
(click lists a group of commands, like ``generate``, after the commands)."""

app = typer.Typer(
    cls=DustyGroup,
    name="dusty",
    help="Calibrate the Dusty3000 vacuum robot: train tabular Q-learning on an apartment and read its routes.",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    epilog=examples_epilog(
        "dusty init flat.yaml",
        "dusty show apartments/seven_rooms.yaml",
        "dusty train apartments/seven_rooms.yaml",
        "dusty route --from kitchen",
        "dusty COMMAND --help",
    ),
)


def register_commands(group: typer.Typer) -> None:
    """Add every command of ``COMMANDS`` to ``group``, and leave the files they take to dusty's checks."""
    group.callback()(root_options)
    for command in COMMANDS:
        importlib.import_module(f"{__name__}.{command}").register(group)
    no_click_file_checks(group)
    plain_metavars(group)


register_commands(app)


def main() -> None:
    """Run the ``dusty`` command line (``dusty_cli.__main__`` calls it, catching Ctrl-C while importing)."""
    app()


__all__ = ["COMMANDS", "app", "main", "register_commands"]
