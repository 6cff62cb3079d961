"""The small pieces of every text output: a safe line, numbers, warnings, table marks (plurals: ``names.plural``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rich.cells import cell_len
from rich.console import Console
from rich.text import Text

from dusty_cli.names import printable

if TYPE_CHECKING:
    from dusty_cli.model.apartment import Apartment


def Line(text: str, style: str = "") -> Text:
    """A line of output for a terminal: control characters and escapes in names and paths shown escaped."""
    return Text(printable(text), style=style)


BREAKS = ("|", "→", ",")
"""A line is wrapped after these where it can (a '|' between facts, an arrow of a route, a comma),
else at any space."""

INDENT = "    "
"""The start of each continued line of a wrapped line."""


def wrapped(text: str, width: int, indent: str = INDENT) -> list[str]:
    """``text`` (already printable) as lines of at most ``width`` cells where it can be, broken at spaces,
    preferably after one of ``BREAKS`` when that leaves the line at least half full; each continued line
    indented. A word wider than the width stays whole (nothing is ever cut); a line that fits comes back
    as it is."""
    if cell_len(text) <= width:
        return [text]
    body = text.lstrip(" ")
    lines: list[str] = []
    line: list[str] = []
    start = text[: len(text) - len(body)]
    for word in body.split(" "):
        if line and cell_len(start + " ".join([*line, word])) > width:
            cut = _best_break(start, line, width)
            lines.append(start + " ".join(line[:cut]))
            line, start = line[cut:], indent
        line.append(word)
    lines.append(start + " ".join(line))
    return lines


def _best_break(start: str, words: list[str], width: int) -> int:
    """How many of ``words`` (a full line) to keep: up to the last one that ends with a preferred break
    when that fills at least half the line, else all of them."""
    for cut in range(len(words) - 1, 0, -1):
        if words[cut - 1].endswith(BREAKS) and cell_len(start + " ".join(words[:cut])) * 2 >= width:
            return cut
    return len(words)


def print_wrapped(console: Console, text: str, style: str = "", indent: str = INDENT) -> None:
    """Print ``text`` as a line wrapped to the console's width at ``BREAKS`` and spaces (see ``wrapped``)."""
    for line in wrapped(printable(text), console.width, indent):
        console.print(Text(line, style=style), soft_wrap=True)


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
