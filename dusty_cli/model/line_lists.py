"""A short way for the long lists of a generated apartment file: one item per line, read by patterns.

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
indentation, up to the next line at column 0), reads its items with one regular expression
and blanks its lines in the text handed to the YAML parser (so every other line keeps its
number). The items are plain names of letters, digits and single spaces and plain decimal
numbers, which YAML reads as the text written, so the result is the same apartment.

The short way only ever accepts: the reader uses a section only where the parser confirms
its key at that line at the top of the document with nothing after it (``Listed.line``),
and it checks each item as the event reader would. Anything else (an error anywhere, a
section the parser does not confirm) raises ``Retry``, and the file is read again the
usual way, which gives the usual message.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from dusty_cli.model.apartment_rooms import RoomsReader
from dusty_cli.model.limits import MAX_DOORS, MAX_ROOMS
from dusty_cli.model.positions import MAX_COORDINATE, MIN_SPREAD, too_close
from dusty_cli.names import normalize_name

_NAME = r"[A-Za-z0-9]+(?: [A-Za-z0-9]+)*"
_NUMBER = r"-?(?:0|[1-9][0-9]{0,15})(?:\.[0-9]{1,17})?"
_ITEMS = {
    "rooms": re.compile(rf"^( +)- ({_NAME})$", re.M),
    "doors": re.compile(rf"^( +)- \[({_NAME}), ({_NAME})\]$", re.M),
    "positions": re.compile(rf"^( +)({_NAME}): \[({_NUMBER}), ({_NUMBER})\]$", re.M),
}
_KEY = re.compile(r"^(rooms|doors|positions):\n", re.M)


class Retry(Exception):
    """The short way does not apply to this file: read it the usual way."""


@dataclass(frozen=True)
class Listed:
    """A section read by its pattern: the key's line (from 0) and the items' fields, one tuple per line."""

    line: int
    items: list[tuple[str, ...]]


def prescan(text: str) -> tuple[str, dict[str, Listed]]:
    """The text with the sections of one item per line blanked, and those sections' items by key."""
    found: dict[str, Listed] = {}
    blanks: list[tuple[int, int]] = []
    for key in _KEY.finditer(text):
        name = key.group(1)
        start = key.end()
        after = re.compile(r"^[^ \n]", re.M).search(text, start)
        end = after.start() if after else len(text)
        body = text[start:end]
        if name in found or not body:
            continue
        pattern = _ITEMS[name]
        items = pattern.findall(body)
        if len(items) != body.count("\n") + (not body.endswith("\n")) or len({i[0] for i in items}) != 1:
            continue  # some line is not of the short shape: read this section the usual way
        found[name] = Listed(text.count("\n", 0, key.start()), [item[1:] for item in items])
        blanks.append((start, end))
    if not found:
        return text, {}
    parts, at = [], 0
    for start, end in blanks:
        parts.append(text[at:start])
        parts.append("\n" * text.count("\n", start, end))
        at = end
    parts.append(text[at:])
    return "".join(parts), found


# ----------------------------------------------------------------------------
# The sections' items, checked as the event reader checks them (any doubt: Retry)


def take_rooms(reader: RoomsReader[Any], listed: Listed) -> None:
    """The rooms, as ``read_rooms`` reads plain names."""
    rooms, index, room_lines = reader.rooms, reader.index, reader.room_lines
    line = listed.line + 2
    for (room,) in listed.items:
        key = room if room.isalnum() and room.lower() == room else normalize_name(room)
        if key == room:
            key = room
        if not key or key in index or len(rooms) >= MAX_ROOMS:
            raise Retry
        index[key] = len(rooms)
        room_lines.append(line)
        rooms.append(room)
        line += 1
    reader.rooms_read = True


def door_arrays(reader: RoomsReader[Any], listed: Listed) -> tuple[np.ndarray, np.ndarray]:
    """The doors as two arrays of room indices, in file order, once the rooms are known."""
    if len(listed.items) > MAX_DOORS:
        raise Retry
    names = [name for pair in listed.items for name in pair]
    found = [reader.index.get(name) for name in names]
    if None in found:
        found = [_room(reader, name) for name in names]
    pairs = np.asarray(found, dtype=np.int64).reshape(-1, 2)
    a, b = pairs[:, 0], pairs[:, 1]
    keys = (np.minimum(a, b) << 21) | np.maximum(a, b)
    if bool(np.any(a == b)) or np.unique(keys).size != keys.size:
        raise Retry
    return a, b


def positions_of(reader: RoomsReader[Any], listed: Listed) -> tuple[tuple[float, float], ...]:
    """Each room's point in room order, as ``positions`` checks them."""
    places: dict[int, tuple[float, float]] = {}
    for name, x, y in listed.items:
        room = reader.index.get(name)
        if room is None:
            room = _room(reader, name)
        point = (float(x) + 0.0, float(y) + 0.0)
        if room in places or abs(point[0]) > MAX_COORDINATE or abs(point[1]) > MAX_COORDINATE:
            raise Retry
        places[room] = point
    points = list(places.values())
    if len(places) != len(reader.rooms) or len(set(points)) != len(points):
        raise Retry
    xs, ys = [x for x, _ in points], [y for _, y in points]
    spread = max(max(xs) - min(xs), max(ys) - min(ys))
    if 0 < spread < MIN_SPREAD or too_close(points) is not None:
        raise Retry
    return tuple(places[i] for i in range(len(reader.rooms)))


def _room(reader: RoomsReader[Any], name: str) -> int:
    found = reader.index.get(normalize_name(name))
    if found is None:
        raise Retry
    return found
