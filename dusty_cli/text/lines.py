"""The small pieces of every text output: a safe line, numbers, warnings, table marks (plurals: ``names.plural``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rich.console import Console
from rich.text import Text

from dusty_cli.names import printable

if TYPE_CHECKING:
    from dusty_cli.model.apartment import Apartment


def Line(text: str, style: str = "") -> Text:
    """A line of output for a terminal: control characters and escapes in names and paths shown escaped."""
    return Text(printable(text), style=style)


NO_DOOR = "·"
BEST = "*"
ARROW = " → "


def number(value: float) -> str:
    """A setting's value, short but never rounded into another value (0.9999999 is not 'gamma=1')."""
    text = f"{value:g}"
    return text if float(text) == value else repr(float(value))


def warn(console: Console, message: str) -> None:
    """One warning line (the console is normally stderr's)."""
    console.print(Line(f"dusty: warning: {message}", style="yellow"), soft_wrap=True)


def print_warnings(console: Console, apartment: Apartment) -> None:
    for warning in apartment.warnings:
        warn(console, f"{apartment.source}: {warning}")
