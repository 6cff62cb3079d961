"""A short way for the long lists of a generated apartment file: one item per line, read in bulk.

``dusty generate`` (and most hand-written files) write ``rooms``, ``doors`` and ``positions``
as block lists of one plain item per line::

    rooms:
      - r1c1
    doors:
      - [r1c1, r1c2]
    positions:
      r1c1: [0, 0]

Reading them as YAML costs four or five parser events per item. ``prescan`` finds such a
section (the key alone on its line at column 0, then only lines of exactly that shape, one
indentation, up to the next line at column 0), splits out the items of all its lines at once
with string methods (checking that each line holds them in exactly that shape), and blanks
its lines in the text handed to the YAML parser (so every other line keeps its number).
The items are plain names of letters, digits and single spaces and plain decimal numbers,
which YAML reads as the text written, so the result is the same apartment. The reader then
checks the items of a section together (with numpy where it pays) as it would check them
one by one.

The short way only ever accepts: the reader uses a section only where the parser confirms
its key at that line at the top of the document with nothing after it (``Listed.line``),
and it checks each item as the event reader would. Anything else (an error anywhere, a
section the parser does not confirm) raises ``Retry``, and the file is read again the
usual way, which gives the usual message.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from dusty_cli.model.apartment_rooms import RoomsReader
from dusty_cli.model.limits import MAX_DOORS, MAX_ROOMS
from dusty_cli.model.positions import MAX_COORDINATE, MIN_SPREAD, too_close

_NUMBER = re.compile(r"-?(?:0|[1-9][0-9]{0,15})(?:\.[0-9]{1,17})?")
"""A plain decimal number, as YAML reads it (matched whole)."""
_DIGIT_BYTES = b"0123456789\n"
"""The characters of whole numbers joined by line breaks."""
_NAME_BYTES = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789 \n"
"""The characters of plain names joined by line breaks."""
_LEADING_ZERO = re.compile(r"\n0[0-9]")
_INDENT = re.compile(" *")
_SHAPES = {
    "rooms": ("- ", (), ""),
    "doors": ("- [", (", ",), "]"),
    "positions": ("", (": [", ", "), "]"),
}
"""Each section's line: what comes after the indentation, between the items and at the end."""
_ITEMS = {"rooms": ("name",), "doors": ("name", "name"), "positions": ("name", "number", "number")}
"""What each item of a section's line is."""
_KEY = re.compile(r"(rooms|doors|positions):(?=\n)")
_LINE_AT_0 = re.compile(r"\n[^ \n]")
"""A line that starts at column 0 (found from the line break before it)."""


class Retry(Exception):
    """The short way does not apply to this file: read it the usual way."""


@dataclass(frozen=True)
class Listed:
    """A section read in bulk: the key's line (from 0) and its items by column, one item a line in each:
    the rooms; a door's two rooms; the room, x and y of a position."""

    line: int
    columns: list[list[str]]


def prescan(text: str) -> tuple[str, dict[str, Listed]]:
    """The text with the sections of one item per line blanked, and those sections' items by key."""
    found: dict[str, Listed] = {}
    blanks: list[tuple[int, int, int]] = []
    for name, line, start, end, breaks in _sections(text):
        if name in found or end == start:
            continue
        columns = _columns(text, start, end, name, breaks)
        if columns is None:
            continue  # some line is not of the short shape: read this section the usual way
        found[name] = Listed(line, columns)
        blanks.append((start, end, breaks))
    if not found:
        return text, {}
    parts, at = [], 0
    for start, end, breaks in blanks:
        parts.append(text[at:start])
        parts.append("\n" * breaks)
        at = end
    parts.append(text[at:])
    return "".join(parts), found


def _sections(text: str) -> Iterable[tuple[str, int, int, int, int]]:
    """Each line ``rooms:``, ``doors:`` or ``positions:``: its key, its line (from 0), where the lines after it
    start and end (at the next line at column 0) and how many line breaks they hold."""
    at, line = 0, 0  # where a line at column 0 (or the text) starts, and its line
    while True:
        after = _LINE_AT_0.search(text, at)
        end = after.start() + 1 if after else len(text)
        breaks = text.count("\n", at, end)
        key = _KEY.match(text, at)
        if key:
            yield key.group(1), line, key.end() + 1, end, breaks - 1
        if after is None:
            return
        at, line = end, line + breaks


def _columns(text: str, start: int, end: int, name: str, breaks: int) -> list[list[str]] | None:
    """The items of the lines of ``text[start:end]`` (``breaks`` line breaks) by column (every line's first
    item, then every line's second, ...), when every line has the section's short shape and each item is
    plain (``_names``, ``_numbers``); else None. (It slices the text as little as it can: a file can be big.)"""
    lead, between, close = _SHAPES[name]
    closed = text.endswith("\n", start, end)  # (not when the text ends without a line break)
    lines = breaks if closed else breaks + 1
    indent = _INDENT.match(text, start, end).end() - start  # type: ignore[union-attr]  # (it always matches)
    head, tail = " " * indent + lead, close + "\n"
    last = tail if closed else close  # how the last line ends
    first, stop = start + len(head), end - len(last)
    if not indent or stop < first or not text.startswith(head, start, end) or not text.endswith(last, start, end):
        return None
    gap = tail + head
    if text.count(gap, first, stop) != lines - 1:
        return None  # some line does not start or end as the shape says
    # Now every line break between ``first`` and ``stop`` is in a gap between two lines: what is left is
    # telling each line's items apart.
    if not between:
        columns = [text[first:stop].split(gap)]
    elif len(between) == 1:
        # The gaps become empty tokens. No item is empty (``_names``), so with the count of tokens right
        # every empty token is at a gap's place, every third: two items a line, one separator between.
        tokens = text[first:stop].replace(gap, "\n\n").replace(between[0], "\n").split("\n")
        if len(tokens) != 3 * lines - 1 or any(tokens[2::3]):
            return None
        columns = [tokens[0::3], tokens[1::3]]
    else:
        width = len(between) + 1
        joined = text[first:stop].replace(gap, "\n")
        for mark in between:
            joined = joined.replace(mark, "\n")
        fields = joined.split("\n")
        del joined
        if len(fields) != lines * width:
            return None
        columns = [fields[item::width] for item in range(width)]
        inside: Iterable[str] = columns[-1]  # each line's items written back, from the last
        for item in range(width - 2, -1, -1):
            inside = map(between[item].join, zip(columns[item], inside))
        written = gap.join(inside)
        if len(written) != stop - first or not text.startswith(written, first, stop):
            return None  # the separators were not in the order the shape puts them
    plain = {"name": _names, "number": _numbers}
    return columns if all(plain[kind](column) for kind, column in zip(_ITEMS[name], columns)) else None


def _names(names: list[str]) -> bool:
    """True when every name is plain: letters and digits, with single spaces between words."""
    joined = "\n".join(names)
    if not all(names) or not joined.isascii():
        return False
    raw = joined.encode("ascii")
    if raw.translate(None, _NAME_BYTES):
        return False
    if b" " in raw:
        return not (b"  " in raw or b" \n" in raw or b"\n " in raw or raw.startswith(b" ") or raw.endswith(b" "))
    return True


def _numbers(numbers: list[str]) -> bool:
    """True when every number is a plain decimal (``_NUMBER``); whole numbers are checked at once."""
    joined = "\n".join(numbers)
    if (
        all(numbers)
        and joined.isascii()
        and not joined.encode("ascii").translate(None, _DIGIT_BYTES)
        and max(map(len, numbers)) <= 16
        and not _LEADING_ZERO.search("\n" + joined)
    ):
        return True  # digits only, at most 16, no leading zero: each one matches _NUMBER
    return all(map(_NUMBER.fullmatch, numbers))


# ----------------------------------------------------------------------------
# The sections' items, checked as the event reader checks them (any doubt: Retry)


def take_rooms(reader: RoomsReader[Any], listed: Listed) -> None:
    """The rooms, as ``read_rooms`` reads plain names. A plain name's normalized name (``normalize_name``,
    the room's key in the index) is the name in lower case."""
    rooms, index, room_lines = reader.rooms, reader.index, reader.room_lines
    (names,) = listed.columns
    if rooms or index or len(names) > MAX_ROOMS:
        raise Retry
    keys = _lower(names)
    index.update(zip(keys, range(len(names))))
    if len(index) != len(names):
        raise Retry  # a room twice
    rooms.extend(names)
    first = listed.line + 2
    room_lines.frombytes(np.arange(first, first + len(names), dtype=room_lines.typecode).tobytes())
    reader.rooms_read = True


def door_arrays(reader: RoomsReader[Any], listed: Listed) -> tuple[np.ndarray, np.ndarray, tuple[tuple[int, int], ...]]:
    """The doors as two arrays of room indices and as pairs of them, in file order, once the rooms are known."""
    first, second = listed.columns
    if len(first) > MAX_DOORS:
        raise Retry
    ones, others = _indices(reader, first), _indices(reader, second)
    a, b = np.asarray(ones, dtype=np.int64), np.asarray(others, dtype=np.int64)
    keys = np.sort((np.minimum(a, b) << 21) | np.maximum(a, b))
    if bool(np.any(a == b)) or bool(np.any(keys[1:] == keys[:-1])):
        raise Retry  # a door to itself, or a door twice
    return a, b, tuple(zip(ones, others))


def positions_of(reader: RoomsReader[Any], listed: Listed) -> tuple[tuple[float, float], ...]:
    """Each room's point in room order, as ``positions`` checks them."""
    names, xs, ys = listed.columns
    count = len(reader.rooms)
    if len(names) != count or not count:
        raise Retry  # not one position per room
    if names == reader.rooms:  # in the rooms' order, as dusty writes them
        rooms = np.arange(count)
    else:
        rooms = np.asarray(_indices(reader, names), dtype=np.int64)
        if int(np.bincount(rooms, minlength=count).max()) > 1:
            raise Retry  # a room twice
    x = _floats(xs) + 0.0  # -0.0 is the point 0.0
    y = _floats(ys) + 0.0
    if float(np.abs(x).max()) > MAX_COORDINATE or float(np.abs(y).max()) > MAX_COORDINATE:
        raise Retry
    order = np.lexsort((y, x))
    if bool(np.any((np.diff(x[order]) == 0) & (np.diff(y[order]) == 0))):
        raise Retry  # two rooms on one point
    spread = max(float(x.max() - x.min()), float(y.max() - y.min()))
    if 0 < spread < MIN_SPREAD or too_close(np.stack([x, y], axis=1)) is not None:
        raise Retry
    by_room_x, by_room_y = np.empty(count), np.empty(count)
    by_room_x[rooms], by_room_y[rooms] = x, y
    return tuple(zip(by_room_x.tolist(), by_room_y.tolist()))


def _indices(reader: RoomsReader[Any], names: list[str]) -> list[int]:
    """The indices of the rooms ``names`` name, matched as the event reader matches them: as written, else by
    the normalized name, which for a plain name is the name in lower case (the index's own int objects)."""
    look_up: Callable[[str], int] = reader.index.__getitem__
    try:
        return list(map(look_up, names))
    except KeyError:
        pass
    try:
        return list(map(look_up, _lower(names)))
    except KeyError:
        raise Retry from None  # an unknown room


def _lower(names: list[str]) -> list[str]:
    """The plain ``names`` in lower case (the same list when they are)."""
    joined = "\n".join(names)
    lowered = joined.lower()
    return names if lowered == joined else lowered.split("\n")


def _floats(numbers: list[str]) -> np.ndarray:
    """The numbers (``_NUMBER``) as floats; whole ones (at most 16 digits) go through int, which is faster
    and gives the same float."""
    try:
        return np.fromiter(map(int, numbers), dtype=np.int64, count=len(numbers)).astype(np.float64)
    except ValueError:
        return np.fromiter(map(float, numbers), dtype=np.float64, count=len(numbers))
