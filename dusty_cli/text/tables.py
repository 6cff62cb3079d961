"""Labelled matrices (the Q table and R), split into column blocks that fit the terminal."""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from rich import box
from rich.cells import cell_len
from rich.color import Color
from rich.console import Console
from rich.measure import Measurement
from rich.style import Style
from rich.table import Table
from rich.text import Text

if TYPE_CHECKING:
    pass
from dusty_cli.text.lines import print_wrapped

NARROWEST = 40
"""Tables are split into column blocks down to this width; below it, a line says what was left out."""


LOW = Color.from_rgb(40, 40, 40)
HIGH = Color.from_rgb(0, 110, 60)


def shade(value: float) -> Style:
    blend = Color.from_rgb(*(int(lo + (hi - lo) * value) for lo, hi in zip(LOW.get_truecolor(), HIGH.get_truecolor())))
    return Style(bgcolor=blend)


def column_blocks(
    console: Console, title: str, n: int, make: Callable[[str, int, int], Table]
) -> tuple[list[Table], str | None]:
    """Tables of consecutive column blocks that each fit ``console``, the columns shared out evenly.

    ``make(title, start, stop)`` builds the table of columns ``start:stop`` (its first, label column
    is in every block). Returns the tables and, when even one column per block does not fit (a
    console narrower than ``NARROWEST`` or a name too long), a line saying what was left out.
    """

    def fits(start: int, stop: int) -> bool:
        return fits_width(console, make(title, start, stop))

    whole = make(title, 0, n)
    if fits_width(console, whole):  # the usual case, measured once
        return [whole], None
    blocks: list[tuple[int, int]] = []
    start = 0
    while start < n:
        stop = start + 1
        while stop < n and fits(start, stop + 1):
            stop += 1
        if not fits(start, stop):
            shown = blocks[-1][1] if blocks else 0
            return [make(block_title(title, a, b, n), a, b) for a, b in blocks], (
                f"{title}: {n - shown} of {n} columns do not fit {console.width} columns; "
                "widen the terminal or use --json"
            )
        blocks.append((start, stop))
        start = stop
    blocks = balanced(blocks, n, fits)
    return [make(block_title(title, a, b, n) if len(blocks) > 1 else title, a, b) for a, b in blocks], None


def matrix_tables(
    console: Console,
    title: str,
    labels: Sequence[str],
    cell: Callable[[int, int], Text],
    cell_width: int,
) -> tuple[list[Table], str | None]:
    """A labelled N x N matrix as tables of column blocks, each fitting ``console``, one after the other.

    ``cell(row, column)`` gives each cell; ``cell_width`` is the widest a cell's text is. Column heads
    are room names (wrapped at spaces).
    """
    return column_blocks(
        console, title, len(labels), lambda name, start, stop: matrix(name, labels, cell, cell_width, start, stop)
    )


def balanced(blocks: list[tuple[int, int]], n: int, fits: Callable[[int, int], bool]) -> list[tuple[int, int]]:
    """The same number of blocks with the columns shared out evenly, when each block still fits."""
    count = len(blocks)
    if count < 2:
        return blocks
    edges = [round(i * n / count) for i in range(count + 1)]
    even = list(itertools.pairwise(edges))
    return even if all(fits(a, b) for a, b in even) else blocks


def block_title(title: str, start: int, stop: int, n: int) -> str:
    return f"{title}, columns {start + 1}–{stop} of {n}" if stop - start > 1 else f"{title}, column {start + 1} of {n}"


def fits_width(console: Console, table: Table) -> bool:
    unbounded = console.options.update_width(10**6)  # measure the table's own width, not the console's
    return Measurement.get(console, unbounded, table).maximum <= console.width


def matrix(
    title: str, labels: Sequence[str], cell: Callable[[int, int], Text], cell_width: int, start: int, stop: int
) -> Table:
    """The table of columns ``start:stop``, each column as wide as its widest text (``widest``), so that rich
    need not measure its cells: a table is printed only where it fits whole (``column_blocks``)."""
    table = Table(header_style="bold", box=box.SIMPLE_HEAD, pad_edge=False, padding=0)
    table.title = title  # printed above the table by print_matrix, wrapped at the console's width
    heads = [Text(label) for label in labels]
    rows = [[cell(row, column) for column in range(start, stop)] for row in range(len(labels))]
    corner = Text("from \\ to")
    table.add_column(corner, style="bold", no_wrap=True, width=widest([corner, *heads]))
    for at, column in enumerate(range(start, stop)):
        width = max(cell_width, *(len(word) for word in labels[column].split()))
        shown = widest([heads[column], *(row[at] for row in rows)])
        table.add_column(heads[column], justify="right", min_width=width, width=max(width, shown))
    for label, row_cells in zip(labels, rows, strict=True):
        table.add_row(Text(label), *row_cells)
    return table


def widest(texts: Sequence[Text]) -> int:
    """The widest line of ``texts`` in cells: what rich measures as a column's natural width (at least 1)."""
    return max(1, max((cell_len(line) for text in texts for line in text.plain.splitlines()), default=0))


def print_matrix(console: Console, tables: list[Table], left_out: str | None) -> None:
    """Each block under its title, a blank line between blocks, then what was left out, if anything."""
    for index, table in enumerate(tables):
        if index:
            console.print()
        title, table.title = table.title, None
        print_wrapped(console, str(title), "bold")
        console.print(table)
        table.title = title
    if left_out is not None:
        print_wrapped(console, left_out)
