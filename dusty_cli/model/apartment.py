"""Apartment files: YAML text -> a validated, immutable ``Apartment`` -> rewards.

The loader never constructs Python objects from YAML tags. It reads the parser's
events one at a time and checks each as it arrives: any anchor, alias or tag is
refused where it appears (so an alias bomb is stopped at its first anchor), and
so is a value of the wrong shape, before its contents are read. Rooms and doors
are kept as names and indices, never as YAML nodes, so memory stays bounded by
what the format can hold. Every value is read from the text it was written as:
a room called ``no`` stays the text ``no``, and every error can point at
``file:line:column``.
"""

from __future__ import annotations

import errno
import gc
import hashlib
import math
import os
import re
from array import array
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml

from dusty_cli.errors import ApartmentError, SettingsError
from dusty_cli.maps.reference import MapReference
from dusty_cli.model.mapkey import MapSection, map_reference
from dusty_cli.model.rewards import Rewards
from dusty_cli.model.settings import SETTING_NAMES, check_setting, describe, maximum, upper_bound
from dusty_cli.names import describe_character, invisible, listing, nfc, normalize_name, printable, suggestion
from dusty_cli.reading.files import NotARegularFile, TooBig, read_bounded, reason

MAX_FILE_BYTES = 32 * 1024 * 1024
"""Apartment files larger than this (32 MiB) are refused before parsing."""

MAX_ROOMS = 1_000_000
"""The most rooms an apartment file may list (what ``dusty generate`` writes at most)."""

MAX_DOORS = 2_000_000
"""The most doors an apartment file may list."""

TOP_KEYS = ("name", "rooms", "doors", "dusty", "stay", "slip", "training", "positions", "map")
REQUIRED_KEYS = ("rooms", "doors", "dusty")

_YAML = "tag:yaml.org,2002:"
_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@dataclass(frozen=True, eq=False)
class Apartment:
    """A validated apartment.

    Rooms:    ``rooms`` in file order; that order is the order of every matrix.
    Doors:    ``doors`` as pairs of room indices; each door goes both ways.
    Dust:     ``dusty`` room indices; entering one earns reward 1.
    Stay:     with ``stay``, the robot may also stay in a dusty room (reward 1).
    Slip:     ``slip`` is the chance in [0, 1) that a move goes through a random
              door of its room instead of the chosen one: one number for every
              room, or a tuple with one per room (in room order).
    Training: ``training`` holds the checked values of the file's section, each
              alone; ``training_places`` says where each was written
              (``file:line:col``), so a combination found invalid later can
              point at the file. Settings are resolved in ``settings.resolve``.
    Places:   ``positions`` gives each room's ``(x, y)`` (x to the right, y
              downward), in room order, or is None when the file has none.
    Names:    ``by_name`` gives rooms, dusty rooms, doors and positions by room
              name (for the Python API); the fields above stay index-based.
    """

    name: str
    rooms: tuple[str, ...]
    doors: tuple[tuple[int, int], ...]
    dusty: tuple[int, ...]
    stay: bool = False
    slip: float | tuple[float, ...] = 0.0
    training: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    training_places: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    positions: tuple[tuple[float, float], ...] | None = None
    source: str = "<apartment>"
    digest: str = ""
    path: str | None = None
    """The file's absolute path when it was read from a regular file (None from a pipe or a device)."""
    warnings: tuple[str, ...] = ()
    map: MapReference | None = None
    """The map the apartment was imported from (``dusty import``), or None."""

    @cached_property
    def rewards(self) -> Rewards:
        """Compile the reward graph: 0 into a clean room, 1 into a dusty one."""
        import numpy as np

        n = len(self.rooms)
        pairs = np.asarray(self.doors, dtype=np.int64).reshape(-1, 2)
        source = np.concatenate([pairs[:, 0], pairs[:, 1]])
        target = np.concatenate([pairs[:, 1], pairs[:, 0]])
        is_dusty = np.zeros(n, dtype=bool)
        is_dusty[list(self.dusty)] = True
        reward = is_dusty[target].astype(np.float64)
        if self.stay:
            stays = np.asarray(self.dusty, dtype=np.int64)
            source = np.concatenate([source, stays])
            target = np.concatenate([target, stays])
            reward = np.concatenate([reward, np.ones(len(stays))])
        return Rewards.from_edges(n, source, target, reward)

    def __deepcopy__(self, memo: dict) -> Apartment:
        return self  # immutable, so a copy is the apartment itself (Gymnasium deep-copies make's arguments)

    def __reduce__(self) -> tuple:
        """Pickle the fields, the read-only mappings as plain dicts (a mappingproxy does not pickle)."""
        values = {spec.name: getattr(self, spec.name) for spec in fields(self)}
        values["training"], values["training_places"] = dict(self.training), dict(self.training_places)
        return _unpickled, (values,)

    @cached_property
    def by_name(self) -> ByName:
        """The same apartment with rooms named instead of numbered (for scripts; see ``ByName``)."""
        return ByName.of(self)


def _unpickled(values: dict[str, Any]) -> Apartment:
    training, places = MappingProxyType(values.pop("training")), MappingProxyType(values.pop("training_places"))
    return Apartment(**values, training=training, training_places=places)


@dataclass(frozen=True)
class ByName:
    """An apartment's facts by room name: ``Apartment.by_name``.

    The fields of ``Apartment`` itself stay index-based (they are what the matrices use);
    this view names every room, for the Python API and for people.
    """

    rooms: tuple[str, ...]
    dusty: tuple[str, ...]
    """The dusty rooms, in the order the file lists them."""
    doors: tuple[tuple[str, str], ...]
    """Each door as the pair of rooms it joins, as the file writes it."""
    positions: Mapping[str, tuple[float, float]] | None
    """Each room's ``(x, y)`` by name, or None when the file gives no positions."""

    @classmethod
    def of(cls, apartment: Apartment) -> ByName:
        rooms = apartment.rooms
        places = apartment.positions
        return cls(
            rooms=rooms,
            dusty=tuple(rooms[i] for i in apartment.dusty),
            doors=tuple((rooms[a], rooms[b]) for a, b in apartment.doors),
            positions=MappingProxyType(dict(zip(rooms, places))) if places is not None else None,
        )


# ----------------------------------------------------------------------------
# Reading the file


def load_apartment(path: str | Path) -> Apartment:
    """Read, parse and validate the apartment file at ``path``.

    At most ``MAX_FILE_BYTES`` (plus one) bytes are ever read, so a huge file,
    a device or a pipe that never ends is refused without filling the memory.
    A regular file's absolute path is kept (``Apartment.path``) for the stale
    check of policies; something read from a pipe or a device has none.
    """
    source = str(path)
    where = printable(source)
    try:
        data, regular = read_bounded(path, MAX_FILE_BYTES)
    except TooBig as error:
        raise ApartmentError(_too_big(where, error.size)) from None
    except NotARegularFile:  # read_bounded refuses only directories here
        raise ApartmentError(f"{where}: is a directory, not an apartment file; give the path of a .yaml file") from None
    except OSError as error:
        raise ApartmentError(_cannot_read(where, path, error)) from None
    except ValueError:  # a NUL character, which no path can hold
        raise ApartmentError(f"{where}: the path holds a NUL character; check the path") from None
    absolute = os.path.abspath(source) if regular else None
    return parse_apartment(data, source=source, path=absolute)


def _cannot_read(where: str, path: str | Path, error: OSError) -> str:
    code = error.errno
    if code == errno.ENOENT:
        return f"{where}: no such file; check the path (bundled examples are in apartments/)"
    if code in (errno.EACCES, errno.EPERM):
        if _folder_blocks(path):
            return f"{where}: permission denied on a folder of the path; make the folders readable or copy the file"
        return f"{where}: permission denied; make the file readable"
    if code == errno.ELOOP:
        return f"{where}: is a symbolic link loop (or too many links); point the link at the file"
    if code == errno.ENOTDIR:
        return f"{where}: a part of the path is a file, not a folder; check the path"
    return f"{where}: cannot read the file ({reason(error)}); check the path"


def _folder_blocks(path: str | Path) -> bool:
    """True when a folder of ``path`` (not the file itself) refuses access."""
    folder = os.path.dirname(os.path.abspath(str(path))) or "/"
    return not os.access(folder, os.X_OK)


def _too_big(where: str, size: int | None) -> str:
    how_big = f"is {size:,} bytes, " if size is not None else "is "
    return (
        f"{where}: the file {how_big}larger than the limit for apartment files "
        f"({MAX_FILE_BYTES // 2**20} MiB, {MAX_FILE_BYTES:,} bytes); check that this is the right file"
    )


def parse_apartment(data: bytes | str, source: str = "<apartment>", path: str | None = None) -> Apartment:
    """Parse and validate apartment YAML given as bytes or text (``path``: its file's absolute path)."""
    raw = data.encode("utf-8", "surrogatepass") if isinstance(data, str) else data
    where = printable(source)
    if len(raw) > MAX_FILE_BYTES:
        raise ApartmentError(_too_big(where, len(raw)))
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line, column = _position(
            raw.decode("utf-8", errors="replace"), len(raw[: error.start].decode("utf-8", "replace"))
        )
        raise ApartmentError(
            f"{where}:{line}:{column}: the file is not UTF-8 text (the byte 0x{raw[error.start]:02x} here); "
            "save it as UTF-8"
        ) from None
    if not text.strip():
        raise ApartmentError(f"{where}: the file is empty; an apartment needs rooms, doors and dusty")
    _check_characters(text, where)
    _check_tabs(text, where)
    collecting = gc.isenabled()
    gc.disable()  # reading builds many small objects the cyclic collector would scan in vain
    try:
        return _Reader(source, hashlib.sha256(raw).hexdigest(), path).read(text)
    finally:
        if collecting:
            gc.enable()


# The characters a YAML stream may not hold (YAML 1.1, section 5.1), as PyYAML checks them.
_NOT_PRINTABLE = re.compile("[^\x09\x0a\x0d\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")
# What YAML counts as a line break: a Windows, a Unix or an old Mac line end, NEL, LS and PS.
_BREAK = re.compile("\r\n|[\r\n\x85\u2028\u2029]")


def _position(text: str, index: int) -> tuple[int, int]:
    """The 1-based line and column of character ``index`` in ``text``, counting every YAML line break."""
    line, start = 1, 0
    for found in _BREAK.finditer(text, 0, index):
        line, start = line + 1, found.end()
    if index > 0 and text[index - 1] == "\r" and text[index : index + 1] == "\n":  # inside a CR LF
        line, start = line - 1, text.rfind("\n", 0, index - 1) + 1
    return line, index - start + 1


def _lines(text: str) -> list[str]:
    return _BREAK.split(text)


def _check_characters(text: str, where: str) -> None:
    found = _NOT_PRINTABLE.search(text)
    if found:
        line, column = _position(text, found.start())
        code = ord(found.group())
        what = "control character" if code < 0x20 or 0x7F <= code < 0xA0 else "character"
        raise ApartmentError(f"{where}:{line}:{column}: the {what} U+{code:04X} is not allowed in YAML; remove it")


def _check_tabs(text: str, where: str) -> None:
    if "\t" not in text:
        return
    for number, line in enumerate(_lines(text), start=1):
        indent = line[: len(line) - len(line.lstrip(" \t"))]
        if "\t" in indent:
            column = indent.index("\t") + 1
            raise ApartmentError(
                f"{where}:{number}:{column}: a tab is used for indentation; YAML allows spaces only, "
                "so replace the tab with spaces"
            )


def _syntax_error(error: yaml.MarkedYAMLError, text: str, where: str) -> ApartmentError:
    """A YAML syntax error in plain words, on the line where the mistake most likely is."""
    mark = error.problem_mark or error.context_mark
    lines = _lines(text)
    line = lines[mark.line] if mark and mark.line < len(lines) else ""
    if mark and line[mark.column : mark.column + 1] == "\t":
        return ApartmentError(
            f"{where}:{mark.line + 1}:{mark.column + 1}: a tab is used here, where YAML allows only spaces; "
            "replace the tab with spaces"
        )
    problem, context = error.problem or "", error.context or ""
    at = error.context_mark
    if "quoted scalar" in context and at is not None:
        quote = lines[at.line][at.column : at.column + 1] if at.line < len(lines) else '"'
        return ApartmentError(
            f"{where}:{at.line + 1}:{at.column + 1}: the quote {quote} here is never closed; "
            f"end the text with {quote} on the same line"
        )
    if "flow sequence" in context or "flow mapping" in context:
        opening, closing, what = ("[", "]", "list") if "sequence" in context else ("{", "}", "mapping")
        block = "each item on its own '- ' line" if what == "list" else "each key: value on its own line"
        if at is not None and mark is not None and at.line != mark.line:
            return ApartmentError(
                f"{where}:{at.line + 1}:{at.column + 1}: the '{opening}' here is never closed; "
                f"end the {what} with '{closing}' on this line (or put {block})"
            )
        return ApartmentError(
            f"{where}:{mark.line + 1}:{mark.column + 1}: a ',' or '{closing}' is missing before this; "
            f"separate the items of a {what} with ', ' and end it with '{closing}'"
        )
    if "simple key" in context and at is not None:
        return ApartmentError(
            f"{where}:{at.line + 1}:{at.column + 1}: this line has no ':' after its key; write it as key: value"
        )
    if mark is not None and (
        problem.startswith("did not find expected key")
        or problem.startswith("did not find expected '-'")
        or problem.startswith("expected <block end>")
        or problem.startswith("mapping values are not allowed")
    ):
        previous = next(
            (i for i in range(mark.line - 1, -1, -1) if lines[i].strip() and not lines[i].lstrip().startswith("#")),
            None,
        )
        if previous is not None:
            mine = len(line) - len(line.lstrip(" "))
            theirs = len(lines[previous]) - len(lines[previous].lstrip(" "))
            if problem.startswith("mapping values") and ":" not in lines[previous].split("#")[0] and mine == theirs:
                return ApartmentError(
                    f"{where}:{previous + 1}:{theirs + 1}: this line has no ':' after its key; write it as key: value"
                )
            if mine != theirs and not (problem.startswith("mapping values") and mark.line == previous):
                how = "more" if mine > theirs else "less"
                return ApartmentError(
                    f"{where}:{mark.line + 1}:{mine + 1}: this line is indented {how} than line {previous + 1} above "
                    "it; indent the items of one list or mapping alike (nested ones further, always with spaces)"
                )
        if problem.startswith("mapping values"):
            return ApartmentError(
                f"{where}:{mark.line + 1}:{mark.column + 1}: a second ':' on this line; write one key: value per "
                "line, and put a value that holds ': ' in quotes"
            )
    place = f"{where}:{mark.line + 1}:{mark.column + 1}" if mark else where
    problem = " ".join((problem or context or "invalid YAML").split())
    if error.problem and error.context and at is not None and at is not mark:
        problem += f" ({context.strip()} at {at.line + 1}:{at.column + 1})"
    return ApartmentError(f"{place}: YAML syntax error: {problem}; fix the YAML at that place")


def _mark(source: str, mark: yaml.Mark) -> str:
    return f"{source}:{mark.line + 1}:{mark.column + 1}"


def _place(source: str, node: yaml.Node) -> str:
    return _mark(source, node.start_mark)


def _line(node: yaml.Node) -> int:
    return node.start_mark.line + 1


def _shown(text: str, limit: int = 60) -> str:
    """``text`` for a message: escaped (see ``printable``) and shortened when it is long."""
    text = printable(text)
    return text if len(text) <= limit else f"{text[: limit - 20]}… ({len(text):,} characters)"


def _kind(node: yaml.Node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if node.tag == _YAML + "null":
        return "empty"
    if node.style in ("'", '"'):
        return f"the quoted text '{_shown(node.value)}'"
    return f"'{_shown(node.value)}'"


# ----------------------------------------------------------------------------
# Reading the parser's events


_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f]")
_NULLS = {"", "~", "null", "Null", "NULL"}
_PLAIN_EVENTS = (
    yaml.SequenceEndEvent,
    yaml.MappingEndEvent,
    yaml.DocumentStartEvent,
    yaml.DocumentEndEvent,
    yaml.StreamStartEvent,
    yaml.StreamEndEvent,
)
_VALUE_EVENTS = (yaml.ScalarEvent, yaml.SequenceStartEvent, yaml.MappingStartEvent)
_SPECIAL_WORDS = ("<<", "=")


def _simple(event: yaml.ScalarEvent, flow: bool) -> bool:
    """True for the common room name that needs no check: ASCII, printable, trimmed, one line, no special word."""
    value = event.value
    return bool(
        value
        and value.isascii()
        and value.isprintable()
        and value[0] != " "
        and value[-1] != " "
        and not (event.implicit[0] and value in _SPECIAL_WORDS)
        and (flow or event.start_mark.line == event.end_mark.line)
    )


_SCALARS_IN_A_SHORT_LIST = 3
"""A list inside a small section (name, stay, training, positions, ...) keeps this many items
as nodes; the rest are only counted. No key of the format needs more."""


class _Reader(MapSection):
    """Turns the parser's event stream into an Apartment, checking each value as it arrives.

    Nothing is built for what the format cannot hold: a list where a name belongs, a
    mapping where a list belongs, a key that does not exist is refused at its first
    event, so a file of millions of tiny nodes costs no more than its first wrong one.
    Rooms and doors are kept compactly (names, indices), never as YAML nodes, and their
    counts are capped at ``MAX_ROOMS`` and ``MAX_DOORS``.
    """

    def __init__(self, source: str, digest: str, path: str | None = None) -> None:
        self.source = source
        self.where = printable(source)
        self.digest = digest
        self.path = path
        self.rooms: list[str] = []
        self.room_lines = array("l")
        self.index: dict[str, int] = {}
        self.rooms_read = False
        self.door_a, self.door_b, self.door_lines = array("l"), array("l"), array("l")
        self.door_keys: set[int] = set()
        self.pending_doors: list[tuple[yaml.Node, yaml.Node, yaml.Node]] = []
        self.pending_keys: dict[tuple[str, str], int] = {}
        self.dusty_nodes: list[yaml.Node] = []
        self.dusty_node: yaml.Node | None = None

    # --- events

    def next(self) -> yaml.Event:
        """The next event; refuses the first anchor, alias or explicit tag as the parser meets it
        (so an alias bomb ends at its first anchor, and no tag ever reaches a constructor)."""
        event = self.loader.get_event()
        kind = event.__class__
        if kind in _PLAIN_EVENTS or (kind in _VALUE_EVENTS and event.anchor is None and event.tag is None):
            return event
        return self.check(event)

    def check(self, event: yaml.Event) -> yaml.Event:
        if isinstance(event, yaml.AliasEvent):
            raise ApartmentError(
                f"{_mark(self.where, event.start_mark)}: the alias '*{_shown(event.anchor)}' is not supported "
                "(dusty reads no anchors or aliases); write the value out in full"
            )
        if getattr(event, "anchor", None) is not None:
            raise ApartmentError(
                f"{_mark(self.where, event.start_mark)}: the anchor '&{_shown(event.anchor)}' is not supported "
                "(dusty reads no anchors or aliases); remove it and write values out in full"
            )
        tag = getattr(event, "tag", None)
        if tag is not None:
            raise ApartmentError(
                f"{_mark(self.where, event.start_mark)}: the YAML tag '{_shown(tag.replace(_YAML, '!!'))}' is not "
                "allowed (dusty reads plain values only); remove the tag"
            )
        return event

    def scalar(self, event: yaml.ScalarEvent, resolve: bool = True) -> yaml.ScalarNode:
        """A node for a scalar event; refuses words YAML gives a special meaning (``<<``, ``=``)."""
        value, plain = event.value, event.implicit[0]
        if not plain:
            tag = _YAML + "str"
        elif value == "<<":
            raise ApartmentError(
                f"{_mark(self.where, event.start_mark)}: '<<' (a YAML merge key) is not supported; "
                "write the keys out in full"
            )
        elif value == "=":
            raise ApartmentError(
                f"{_mark(self.where, event.start_mark)}: '=' has a special meaning in YAML (!!value); put it in quotes"
            )
        elif resolve:
            tag = self.loader.resolve(yaml.ScalarNode, value, event.implicit)
        else:
            tag = _YAML + ("null" if value in _NULLS else "str")
        return yaml.ScalarNode(tag, value, event.start_mark, event.end_mark, event.style or None)

    def stub(self, event: yaml.Event) -> yaml.Node:
        """An empty node standing for a collection whose contents are not read (yet)."""
        kind = yaml.SequenceNode if isinstance(event, yaml.SequenceStartEvent) else yaml.MappingNode
        return kind(_YAML + ("seq" if kind is yaml.SequenceNode else "map"), [], event.start_mark, event.start_mark)

    def skip(self) -> None:
        """Consume the rest of the collection just started (checking its events), building nothing."""
        depth = 1
        while depth:
            event = self.next()
            if isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
                depth += 1
            elif isinstance(event, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
                depth -= 1

    def node(self, event: yaml.Event, depth: int) -> yaml.Node:
        """A node for a small section, at most ``depth`` collections deep (deeper ones are stubs)."""
        if isinstance(event, yaml.ScalarEvent):
            return self.scalar(event)
        node = self.stub(event)
        if depth <= 0:
            self.skip()
            return node
        if isinstance(node, yaml.SequenceNode):
            while not isinstance(event := self.next(), yaml.SequenceEndEvent):
                if len(node.value) < _SCALARS_IN_A_SHORT_LIST:
                    node.value.append(self.node(event, depth - 1))
                else:  # counted, not kept: no key of the format needs a long list here
                    if not isinstance(event, yaml.ScalarEvent):
                        self.skip()
                    node.value.append(node.value[-1])
            return node
        while not isinstance(event := self.next(), yaml.MappingEndEvent):
            key = self.node(event, 0)
            if len(node.value) >= MAX_ROOMS:
                raise self.fail(key, f"this mapping has more than {MAX_ROOMS:,} keys, more than an apartment needs")
            if self.rooms_read and len(node.value) >= len(self.rooms):  # its keys are rooms (slip, positions)
                rooms = len(self.rooms)
                raise self.fail(
                    key,
                    f"this mapping has more keys than the {rooms:,} room{'s' * (rooms != 1)} listed above; "
                    "give each room at most one",
                )
            node.value.append((key, self.node(self.next(), depth - 1)))
        return node

    def fail(self, node: yaml.Node | None, message: str) -> ApartmentError:
        """The error for ``node``; while reading, a syntax error, anchor or tag right after it comes first."""
        if self.streaming:
            self.streaming = False
            try:
                self.check(self.loader.peek_event())
            except yaml.MarkedYAMLError as error:
                return _syntax_error(error, self.yaml_text, self.where)
            except ApartmentError as error:
                return error
        place = _place(self.where, node) if node is not None else self.where
        return ApartmentError(f"{place}: {message}")

    # --- the document

    def read(self, text: str) -> Apartment:
        self.loader = _Loader(text)
        self.yaml_text = text
        self.streaming = True
        try:
            return self.document()
        except yaml.MarkedYAMLError as error:
            raise _syntax_error(error, text, self.where) from None
        except yaml.YAMLError as error:
            raise ApartmentError(f"{self.where}: YAML error: {' '.join(str(error).split())}; fix the YAML") from None
        finally:
            self.loader.dispose()

    def document(self) -> Apartment:
        self.next()  # the stream starts
        if isinstance(self.next(), yaml.StreamEndEvent):
            raise ApartmentError(
                f"{self.where}: the file holds only comments; an apartment needs rooms, doors and dusty"
            )
        event = self.next()
        if not isinstance(event, yaml.MappingStartEvent):
            node = self.scalar(event) if isinstance(event, yaml.ScalarEvent) else self.stub(event)
            raise self.fail(node, f"the apartment file must be a mapping of keys to values, not {_kind(node)}")
        top: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        while not isinstance(event := self.next(), yaml.MappingEndEvent):
            key = self.key(event, "the apartment file", TOP_KEYS, top)
            value = self.next()
            section = getattr(self, f"read_{key.value}", None)
            top[key.value] = (key, section(value) if section else self.node(value, 3))
        self.next()  # the document ends
        event = self.next()
        self.streaming = False
        if isinstance(event, yaml.DocumentStartEvent):
            raise ApartmentError(
                f"{_mark(self.where, event.start_mark)}: a second YAML document starts here; an apartment file "
                "holds one, so remove the '---' line and what follows (or move it to a file of its own)"
            )
        return self.apartment(top)

    def key(self, event: yaml.Event, what: str, allowed: tuple[str, ...], seen: dict) -> yaml.ScalarNode:
        """Check a mapping's key as it arrives: a plain word, known, not seen before."""
        if not isinstance(event, yaml.ScalarEvent):
            raise self.fail(self.stub(event), f"keys of {what} must be plain words, not {_kind(self.stub(event))}")
        key = self.scalar(event)
        name = key.value
        if name in seen:
            raise self.fail(
                key, f"duplicate key '{_shown(name)}' (first on line {_line(seen[name][0])}); keep only one of them"
            )
        if name not in allowed:
            hint = suggestion(name, allowed, noun="keys", limit=len(allowed))
            raise self.fail(key, f"unknown key '{_shown(name)}' in {what}; {hint}")
        return key

    def apartment(self, top: dict[str, tuple[yaml.Node, yaml.Node]]) -> Apartment:
        for key in REQUIRED_KEYS:
            if key not in top:
                raise ApartmentError(f"{self.where}: missing key '{key}'; {_HOW_TO[key]}")
        for door in self.pending_doors:  # doors listed before the rooms
            self.add_door(*door)
        self.pending_doors = []
        self.door_keys = set()
        dusty = self.dusty()
        name = self.text(top["name"][1], "'name'") if "name" in top else Path(self.source).stem
        stay = self.flag(top["stay"][1], "stay") if "stay" in top else False
        slip = self.slip(top["slip"][1]) if "slip" in top else 0.0
        training, training_places = self.training(top["training"][1]) if "training" in top else ({}, {})
        positions = self.positions(*top["positions"]) if "positions" in top else None
        rooms = self.rooms
        doors = list(zip(self.door_a, self.door_b))
        return Apartment(
            name=name,
            rooms=tuple(rooms),
            doors=tuple(doors),
            dusty=tuple(dusty),
            stay=stay,
            slip=slip,
            training=MappingProxyType(training),
            training_places=MappingProxyType(training_places),
            positions=positions,
            source=self.source,
            digest=self.digest,
            path=self.path,
            warnings=tuple(_reachability_warnings(rooms, doors, dusty)),
            map=map_reference(top["map"][1], self.source, self.fail) if "map" in top else None,
        )

    # --- values

    def text(self, node: yaml.Node, what: str, room: bool = False) -> str:
        if not isinstance(node, yaml.ScalarNode):
            raise self.fail(node, f"{what} must be plain text, not {_kind(node)}")
        value = node.value.strip()
        if not value:
            raise self.fail(node, f"{what} is empty; give it a name")
        if _CONTROL.search(node.value):
            raise self.fail(
                node, f"{what} '{_shown(node.value)}' holds a line break or control character; write it on one line"
            )
        if (
            room
            and node.style is None
            and node.start_mark.line != node.end_mark.line
            and not getattr(node, "flow", True)
        ):
            lines = _lines(self.yaml_text)
            line = node.start_mark.line + 1
            column = len(lines[line]) - len(lines[line].lstrip(" ")) + 1 if line < len(lines) else 1
            raise ApartmentError(
                f"{self.where}:{line + 1}:{column}: this line continues '{_shown(value)}' from the line above, because it is "
                "indented more than its siblings; indent it like them (or quote a value that spans lines)"
            )
        if room:
            hidden = invisible(value)
            if hidden is not None:
                raise self.fail(
                    node,
                    f"{what} '{_shown(value)}' holds the invisible character {describe_character(hidden)}; "
                    "remove it, so that the name looks like what it is",
                )
            value = nfc(value)
        return value

    def room_item(self, event: yaml.Event, flow: bool) -> yaml.ScalarNode:
        """A room name's node from its event (in a ``flow`` list or not); a list or mapping there is refused at once."""
        if not isinstance(event, yaml.ScalarEvent):
            raise self.fail(self.stub(event), f"a room name must be plain text, not {_kind(self.stub(event))}")
        node = self.scalar(event, resolve=False)
        node.flow = flow  # a plain name over two lines of a block list is an indentation mistake
        return node

    def read_rooms(self, event: yaml.Event) -> yaml.Node:
        if not isinstance(event, yaml.SequenceStartEvent):
            node = self.scalar(event) if isinstance(event, yaml.ScalarEvent) else self.stub(event)
            raise self.fail(node, f"'rooms' must be a list, like rooms: [hallway, kitchen], not {_kind(node)}")
        start, flow = self.stub(event), bool(event.flow_style)
        rooms, index, lines = self.rooms, self.index, self.room_lines
        while not isinstance(event := self.next(), yaml.SequenceEndEvent):
            if event.__class__ is yaml.ScalarEvent and _simple(event, flow):
                item, room = event, event.value
                key = room if room.isalnum() and room.lower() == room else normalize_name(room)
            else:
                item = self.room_item(event, flow)
                room = self.text(item, "a room name", room=True)
                key = normalize_name(room)
            if key == room:
                key = room  # one string for both
            if not key:
                raise self.fail(
                    item, f"room name '{_shown(room)}' is nothing but '-', '_' and spaces; give it a real name"
                )
            first = index.get(key)
            if first is not None:
                if rooms[first] == room:
                    raise self.fail(
                        item,
                        f"room '{_shown(room)}' is listed twice (first on line {lines[first]}); list each room once",
                    )
                raise self.fail(
                    item,
                    f"room '{_shown(room)}' is the same name as '{_shown(rooms[first])}' (line {lines[first]}) once case, "
                    "spaces, '-' and '_' are ignored; give each room its own name",
                )
            if len(rooms) >= MAX_ROOMS:
                raise self.fail(
                    item, f"more than {MAX_ROOMS:,} rooms; dusty reads apartments of at most {MAX_ROOMS:,} rooms"
                )
            index[key] = len(rooms)
            lines.append(_line(item))
            rooms.append(room)
        if not rooms:
            raise self.fail(start, "'rooms' is empty; list at least one room")
        self.rooms_read = True
        return start

    def room(self, node: yaml.Node, what: str) -> int:
        name = self.text(node, "a room name", room=True)
        found = self.index.get(name)
        if found is None:
            found = self.index.get(normalize_name(name))
        if found is None:
            raise self.fail(node, f"unknown room '{_shown(name)}' in {what}; {suggestion(name, self.rooms)}")
        return found

    def read_doors(self, event: yaml.Event) -> yaml.Node:
        if not isinstance(event, yaml.SequenceStartEvent):
            node = self.scalar(event) if isinstance(event, yaml.ScalarEvent) else self.stub(event)
            raise self.fail(node, f"'doors' must be a list, like doors: [[hallway, kitchen]], not {_kind(node)}")
        start = self.stub(event)
        count = 0
        index, keys, step = self.index, self.door_keys, self.next
        while not isinstance(event := step(), yaml.SequenceEndEvent):
            if event.__class__ is not yaml.SequenceStartEvent:
                door = self.stub(event) if not isinstance(event, yaml.ScalarEvent) else self.scalar(event)
                raise self.fail(
                    door, f"a door must be a pair of two room names, like [hallway, kitchen]; this one is {_kind(door)}"
                )
            door, items, size, flow = event, [], 0, bool(event.flow_style)
            if self.rooms_read and count < MAX_DOORS:  # the common door: two known rooms, a new pair
                first = step()
                if first.__class__ is yaml.ScalarEvent:
                    second = step()
                    if second.__class__ is yaml.ScalarEvent:
                        a, b = index.get(first.value), index.get(second.value)
                        end = step()
                        if (
                            end.__class__ is yaml.SequenceEndEvent
                            and a is not None
                            and b is not None
                            and a != b
                            and _simple(first, flow)
                            and _simple(second, flow)
                            and ((min(a, b) << 21) | max(a, b)) not in keys
                        ):
                            keys.add((min(a, b) << 21) | max(a, b))
                            self.door_a.append(a)
                            self.door_b.append(b)
                            self.door_lines.append(door.start_mark.line + 1)
                            count += 1
                            continue
                        pending = [first, second, end]
                    else:
                        pending = [first, second]
                else:
                    pending = [first]
            else:
                pending = []
            while pending or not isinstance(event := step(), yaml.SequenceEndEvent):
                if pending:
                    event = pending.pop(0)
                    if isinstance(event, yaml.SequenceEndEvent):
                        break
                size += 1
                if size > 2:  # refused at once: a door of a million names costs no more than one of three
                    raise self.fail(
                        self.stub(door),
                        "a door must be a pair of two room names, like [hallway, kitchen]; this one has more than two",
                    )
                if isinstance(event, yaml.ScalarEvent):
                    item = self.room_item(event, flow)
                else:
                    item = self.stub(event)
                    self.skip()
                if size <= 2:
                    items.append(item)
            if size != 2:
                raise self.fail(
                    self.stub(door),
                    f"a door must be a pair of two room names, like [hallway, kitchen]; "
                    f"this one has {size} item{'s' * (size != 1)}",
                )
            count += 1
            if count > MAX_DOORS:
                raise self.fail(
                    door, f"more than {MAX_DOORS:,} doors; dusty reads apartments of at most {MAX_DOORS:,} doors"
                )
            if self.rooms_read:
                self.add_door(items[0], items[1], door)
            else:  # the rooms come later in the file: keep the door, but refuse a repeat at once
                self.pending_door(items[0], items[1], door)
        return start

    def pending_door(self, a: yaml.Node, b: yaml.Node, door: yaml.Node) -> None:
        names = [
            normalize_name(self.text(a, "a room name", room=True)),
            normalize_name(self.text(b, "a room name", room=True)),
        ]
        key = (min(names), max(names))
        if key in self.pending_keys:
            raise self.fail(
                door,
                f"duplicate door between '{_shown(a.value.strip())}' and '{_shown(b.value.strip())}' (first on "
                f"line {self.pending_keys[key]}); doors go both ways, so list each one once",
            )
        self.pending_keys[key] = _line(door)
        self.pending_doors.append((a, b, door))

    def add_door(self, a_node: yaml.Node, b_node: yaml.Node, door: yaml.Node) -> None:
        a = self.room(a_node, "a door")
        b = self.room(b_node, "a door")
        rooms = self.rooms
        if a == b:
            raise self.fail(
                door,
                f"door from '{_shown(rooms[a])}' to itself; remove it (with stay: true the robot may stay in a dusty room)",
            )
        key = (min(a, b) << 21) | max(a, b)
        if key in self.door_keys:
            first = next(
                self.door_lines[i] for i in range(len(self.door_a)) if {self.door_a[i], self.door_b[i]} == {a, b}
            )
            raise self.fail(
                door,
                f"duplicate door between '{_shown(rooms[a])}' and '{_shown(rooms[b])}' (first on line {first}); "
                "doors go both ways, so list each one once",
            )
        self.door_keys.add(key)
        self.door_a.append(a)
        self.door_b.append(b)
        self.door_lines.append(_line(door))

    def read_dusty(self, event: yaml.Event) -> yaml.Node:
        if isinstance(event, yaml.ScalarEvent):
            node = self.scalar(event)
            if node.tag != _YAML + "null":
                self.dusty_nodes = [node]
                self.dusty_node = node
                return node
            raise self.fail(node, f"'dusty' must be a list, like dusty: [kitchen], not {_kind(node)}")
        start = self.stub(event)
        if not isinstance(event, yaml.SequenceStartEvent):
            raise self.fail(start, f"'dusty' must be a list, like dusty: [kitchen], not {_kind(start)}")
        seen: dict[str, int] = {}
        flow = bool(event.flow_style)
        while not isinstance(event := self.next(), yaml.SequenceEndEvent):
            item = self.room_item(event, flow)
            name = normalize_name(self.text(item, "a room name", room=True))
            if name in seen:  # known now, whatever the rooms are
                shown = self.rooms[self.index[name]] if name in self.index else item.value.strip()
                raise self.fail(
                    item, f"'{_shown(shown)}' is listed twice under 'dusty' (first on line {seen[name]}); list it once"
                )
            if len(seen) >= MAX_ROOMS:
                raise self.fail(
                    item, f"more than {MAX_ROOMS:,} dusty rooms; an apartment has at most {MAX_ROOMS:,} rooms"
                )
            seen[name] = _line(item)
            if self.rooms_read:
                self.room(item, "'dusty'")
            self.dusty_nodes.append(item)
        self.dusty_node = start
        return start

    def dusty(self) -> list[int]:
        if not self.dusty_nodes:
            raise self.fail(self.dusty_node, "no dusty room; list at least one room under 'dusty'")
        dusty: list[int] = []
        lines: dict[int, int] = {}
        for item in self.dusty_nodes:
            try:
                room = self.room(item, "'dusty'")
            except ApartmentError:
                if item is self.dusty_node and "," in item.value:
                    raise self.fail(item, _several_rooms(item.value, self)) from None
                raise
            if room in lines:
                raise self.fail(
                    item,
                    f"'{_shown(self.rooms[room])}' is listed twice under 'dusty' (first on line {lines[room]}); list it once",
                )
            lines[room] = _line(item)
            dusty.append(room)
        return dusty

    def read_name(self, event: yaml.Event) -> yaml.Node:
        node = self.scalar(event) if isinstance(event, yaml.ScalarEvent) else self.stub(event)
        self.text(node, "'name'")  # a list or a mapping is refused before its contents are read
        return node

    def read_stay(self, event: yaml.Event) -> yaml.Node:
        node = self.scalar(event) if isinstance(event, yaml.ScalarEvent) else self.stub(event)
        self.flag(node, "stay")
        return node

    def flag(self, node: yaml.Node, what: str) -> bool:
        if isinstance(node, yaml.ScalarNode) and node.tag == _YAML + "bool":
            return node.value.lower() in ("true", "yes", "on", "y")
        raise self.fail(node, f"'{what}' must be true or false, not {_kind(node)}")

    def read_slip(self, event: yaml.Event) -> yaml.Node:
        if isinstance(event, yaml.MappingStartEvent):
            return self.node(event, 1)  # room -> probability; deeper values stay stubs and are refused later
        node = self.scalar(event) if isinstance(event, yaml.ScalarEvent) else self.stub(event)
        if not isinstance(node, yaml.ScalarNode):  # a list is refused before its contents are read
            self.probability(node, "'slip'")
        return node

    def slip(self, node: yaml.Node) -> float | tuple[float, ...]:
        """One probability for every room, or a mapping of rooms (matched loosely) to probabilities."""
        if not isinstance(node, yaml.MappingNode):
            return self.probability(node, "'slip'")
        per_room = [0.0] * len(self.rooms)
        lines: dict[int, int] = {}
        for key, value in node.value:
            room = self.room(key, "'slip'")
            if room in lines:
                raise self.fail(
                    key,
                    f"'{_shown(self.rooms[room])}' is listed twice under 'slip' (first on line {lines[room]}); list it once",
                )
            lines[room] = _line(key)
            per_room[room] = self.probability(value, f"'slip' of '{_shown(self.rooms[room])}'")
        return tuple(per_room)

    def probability(self, node: yaml.Node, what: str) -> float:
        number = _number(node)
        if isinstance(number, _Surprise):
            raise self.fail(node, f"{what} is written {_shown(node.value)}, {number.advice}")
        if isinstance(number, bool) or not isinstance(number, (int, float)) or not 0 <= number < 1:
            numeric = isinstance(number, (int, float, _Digits)) and not isinstance(number, bool)
            shown = _digits_shown(node.value) if numeric else _kind(node)
            raise self.fail(node, f"{what} must be a probability in [0, 1) (0: the floor never slips), not {shown}")
        return float(number)

    def read_training(self, event: yaml.Event) -> yaml.Node:
        if not isinstance(event, yaml.MappingStartEvent):
            node = self.scalar(event) if isinstance(event, yaml.ScalarEvent) else self.stub(event)
            raise self.fail(node, f"'training' must be a mapping of keys to values, not {_kind(node)}")
        node = self.stub(event)
        seen: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        while not isinstance(event := self.next(), yaml.MappingEndEvent):
            key = self.key(event, "'training'", SETTING_NAMES, seen)
            value_event = self.next()
            value = self.scalar(value_event) if isinstance(value_event, yaml.ScalarEvent) else self.stub(value_event)
            seen[key.value] = (key, value)
            self.setting(key.value, value)  # a list or a mapping is refused before its contents are read
            node.value.append((key, value))
        return node

    def training(self, node: yaml.Node) -> tuple[dict[str, Any], dict[str, str]]:
        """The section's values, each checked alone, and where each was written."""
        checked: dict[str, Any] = {}
        places: dict[str, str] = {}
        for key, value in node.value:
            places[key.value] = _place(self.where, value)
            checked[key.value] = self.setting(key.value, value)
        return checked, places

    def setting(self, name: str, value: yaml.Node) -> Any:
        if value.tag == _YAML + "null":
            raise self.fail(value, f"in 'training': {name} has no value; give {describe(name)} or remove the line")
        number = _number(value)
        if isinstance(number, _Surprise):
            raise self.fail(value, f"in 'training': {name} is written {_shown(value.value)}, {number.advice}")
        try:
            return check_setting(name, number)
        except SettingsError:  # said with the value as written, not as Python read it
            numeric = (isinstance(number, (int, float)) and not isinstance(number, bool)) or isinstance(number, _Digits)
            shown = _digits_shown(value.value) if numeric else _kind(value)
            rule = describe(name)
            limit = maximum(name)
            if (
                limit
                and isinstance(number, (int, _Digits))
                and not isinstance(number, bool)
                and _too_large(number, name)
            ):
                rule += f" and {limit}"
            raise self.fail(value, f"in 'training': {name} must be {rule}, not {shown}") from None

    def read_positions(self, event: yaml.Event) -> yaml.Node:
        """The section as nodes, like the generic reader builds them, with a short way for the usual
        ``room: [x, y]`` of plain decimal numbers (no tag resolution for them; a file of 100,000
        positions reads in a fraction of the time). ``positions`` checks it once the rooms are known."""
        if not isinstance(event, yaml.MappingStartEvent):
            return self.node(event, 3)
        node = self.stub(event)
        while not isinstance(event := self.next(), yaml.MappingEndEvent):
            key = self.node(event, 0)
            if len(node.value) >= MAX_ROOMS:
                raise self.fail(key, f"this mapping has more than {MAX_ROOMS:,} keys, more than an apartment needs")
            if self.rooms_read and len(node.value) >= len(self.rooms):  # refused at once, like the generic reader
                self.position_keys([k for k, _ in node.value] + [key])  # names the room given twice, or unknown
            value = self.next()
            if not isinstance(value, yaml.SequenceStartEvent):
                node.value.append((key, self.node(value, 2)))
                continue
            pair = self.stub(value)
            while not isinstance(item := self.next(), yaml.SequenceEndEvent):
                if len(pair.value) >= _SCALARS_IN_A_SHORT_LIST:  # counted, not kept
                    if not isinstance(item, yaml.ScalarEvent):
                        self.skip()
                    pair.value.append(pair.value[-1])
                elif item.__class__ is yaml.ScalarEvent and item.implicit[0] and _PLAIN_DECIMAL.match(item.value):
                    tag = _YAML + ("int" if item.value.lstrip("-").isdigit() else "float")
                    pair.value.append(yaml.ScalarNode(tag, item.value, item.start_mark, item.end_mark, None))
                else:
                    pair.value.append(self.node(item, 1))
            node.value.append((key, pair))
        return node

    def position_keys(self, keys: list[yaml.Node]) -> dict[int, int]:
        """The room of each key of 'positions' and the line it is on; an unknown room or one given twice is refused."""
        lines: dict[int, int] = {}
        for name_node in keys:
            room = self.room(name_node, "'positions'")
            if room in lines:
                raise self.fail(
                    name_node,
                    f"'{_shown(self.rooms[room])}' has two positions (first on line {lines[room]}); give it one",
                )
            lines[room] = _line(name_node)
        return lines

    def positions(self, key: yaml.Node, node: yaml.Node) -> tuple[tuple[float, float], ...] | None:
        """Each room's ``(x, y)`` in room order: every room listed, or none (``{}``), each on its own point.

        The section is read as nodes (``node``, built by the generic reader), after the rooms are known.
        """
        rooms = self.rooms
        if not isinstance(node, yaml.MappingNode):
            raise self.fail(
                node,
                "'positions' must be a mapping of rooms to [x, y], like positions: {hallway: [0, 0]}, "
                f"not {_kind(node)}",
            )
        if not node.value:
            return None
        places: dict[int, tuple[float, float]] = {}
        lines = self.position_keys([name_node for name_node, _ in node.value])
        taken: dict[tuple[float, float], int] = {}
        for name_node, value in node.value:
            room = self.index.get(self.text(name_node, "a room name", room=True))
            if room is None:
                room = self.room(name_node, "'positions'")
            pair = value.value if isinstance(value, yaml.SequenceNode) else None
            if pair is None or len(pair) != 2:
                shown = f"a list of {len(pair)} item{'s' * (len(pair) != 1)}" if pair is not None else _kind(value)
                raise self.fail(
                    value, f"the position of '{_shown(rooms[room])}' must be [x, y], two numbers, not {shown}"
                )
            point = []
            for item in pair:
                number = _number(item)
                if isinstance(number, _Surprise):
                    raise self.fail(
                        item,
                        f"the position of '{_shown(rooms[room])}' is written {_shown(item.value)}, {number.advice}",
                    )
                if isinstance(number, (int, float)) and not isinstance(number, bool):
                    try:
                        number = float(number)
                    except OverflowError:
                        number = math.inf
                if not isinstance(number, float) or not math.isfinite(number):
                    raise self.fail(
                        item,
                        f"the position of '{_shown(rooms[room])}' must be two finite numbers [x, y]; "
                        f"{_kind(item)} is not one",
                    )
                point.append(number + 0.0)  # -0.0 is the point 0.0
            where = (point[0], point[1])
            if where in taken:
                other = taken[where]
                raise self.fail(
                    value,
                    f"'{_shown(rooms[room])}' is on the same point as '{_shown(rooms[other])}' "
                    f"(line {lines[other]}); give each room its own position",
                )
            taken[where] = room
            places[room] = where
        if len(places) < len(rooms):
            missing = [rooms[i] for i in range(len(rooms)) if i not in places]
            raise self.fail(
                key, f"'positions' gives no position for {_names(missing, 3)}; list every room or remove 'positions'"
            )
        return tuple(places[i] for i in range(len(rooms)))


def _several_rooms(text: str, reader: _Reader) -> str:
    parts = [part.strip() for part in text.split(",") if part.strip()]
    listed = ", ".join(parts)
    return f"unknown room '{_shown(text.strip())}' in 'dusty'; to name several rooms, write a list: dusty: [{_shown(listed)}]"


# ----------------------------------------------------------------------------
# Numbers as written

_DECIMAL = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?\Z")
_INTEGER = re.compile(r"[-+]?[0-9]+\Z")
_SPECIAL_FLOATS = {".inf": math.inf, "+.inf": math.inf, "-.inf": -math.inf, ".nan": math.nan}
_PLAIN_DECIMAL = re.compile(r"-?(?:0|[1-9][0-9]{0,15})(?:\.[0-9]{1,17})?\Z")
"""A number as ``positions`` usually holds it, read without YAML's resolution (what it resolves to anyway)."""


class _Surprise:
    """A number YAML 1.1 would read other than most people expect; ``advice`` says how to write it."""

    def __init__(self, advice: str) -> None:
        self.advice = advice


class _Digits(str):
    """An integer written with more digits than any setting allows (never converted)."""


def _number(node: yaml.Node) -> Any:
    """The value of a setting as written: a number in decimal or exponent form, a bool, or the text.

    YAML 1.1 reads ``017`` as 15 (octal), ``1:30`` as 90 (base 60), ``0x1F``, ``1_000``; those
    come back as a ``_Surprise`` saying how to write the number. ``1e-3`` is a number here,
    though YAML 1.1 reads it as text. An integer of more than 40 digits (beyond every range)
    comes back as ``_Digits`` and is never converted.
    """
    if isinstance(node, yaml.SequenceNode):
        return []
    if isinstance(node, yaml.MappingNode):
        return {}
    text = node.value
    if node.style is not None:
        return text  # quoted: text, whatever it spells
    if node.tag == _YAML + "bool":
        return text.lower() in ("true", "yes", "on", "y")
    lower = text.lower()
    if lower in _SPECIAL_FLOATS:
        return _SPECIAL_FLOATS[lower]
    if node.tag not in (_YAML + "int", _YAML + "float") and not _DECIMAL.match(text):
        if re.match(r"[-+]?0[oO][0-7]+\Z", text):
            return _Surprise(f"an octal number; write it in decimal, like {int(text.replace('0o', '0o').lower(), 8)}")
        return text
    bare = text.lstrip("+-")
    sign = "-" if text.startswith("-") else ""
    if "_" in bare:
        return _Surprise(
            f"with '_' between digits, which YAML 1.1 drops; write it without them, like {sign}{bare.replace('_', '')}"
        )
    if bare[:2].lower() in ("0x", "0b", "0o"):
        base = {"0x": (16, "a hexadecimal"), "0b": (2, "a binary"), "0o": (8, "an octal")}[bare[:2].lower()]
        value = int(bare[2:], base[0])
        return _Surprise(f"{base[1]} number; write it in decimal, like {sign}{value}")
    if ":" in bare:
        return _Surprise(
            f"which YAML 1.1 reads as a base-60 number ({sign}{_sexagesimal(bare)}); write the number in decimal"
        )
    if re.match(r"0[0-9]", bare):
        plain = bare.lstrip("0") or "0"
        plain = "0" + plain if plain.startswith(".") else plain
        octal = "" if any(c in bare for c in ".eE") else ", which YAML 1.1 reads as an octal number"
        return _Surprise(f"with a leading zero{octal}; write it without, like {sign}{plain}")
    if _INTEGER.match(text):
        return _Digits(text) if len(bare) > 40 else int(text)
    return float(text)


def _sexagesimal(text: str) -> str:
    value = 0.0 if "." in text else 0
    for part in text.split(":"):
        value = value * 60 + (float(part) if "." in part else int(part or 0))
    return f"{value:g}" if isinstance(value, float) else str(value)


def _digits_shown(text: str) -> str:
    bare = text.lstrip("+-")
    if _INTEGER.match(text) and len(bare) > 40:
        return f"a number of {len(bare):,} digits"
    return _shown(text)


def _too_large(number: Any, name: str) -> bool:
    if isinstance(number, _Digits):
        return not number.startswith("-")
    bound = upper_bound(name)
    return bound is not None and number >= bound


_HOW_TO = {
    "rooms": "add the list of rooms, like rooms: [hallway, kitchen]",
    "doors": "add the list of doors, like doors: [[hallway, kitchen]] (doors: [] for none)",
    "dusty": "add the dusty rooms, like dusty: [kitchen]",
}


def _reachability_warnings(rooms: list[str], doors: list[tuple[int, int]], dusty: list[int]) -> Iterator[str]:
    """Warn about rooms without doors and rooms from which no dusty room can be reached."""
    n = len(rooms)
    neighbours: list[list[int]] = [[] for _ in range(n)]
    for a, b in doors:
        neighbours[a].append(b)
        neighbours[b].append(a)
    lonely = [rooms[i] for i in range(n) if not neighbours[i]]
    if lonely:
        yield f"{_names(lonely)} {'has' if len(lonely) == 1 else 'have'} no door; add doors or remove the room"
    reached = [False] * n
    stack = list(dusty)
    for room in stack:
        reached[room] = True
    while stack:
        room = stack.pop()
        for other in neighbours[room]:
            if not reached[other]:
                reached[other] = True
                stack.append(other)
    stranded = [rooms[i] for i in range(n) if not reached[i] and neighbours[i]]
    if stranded:
        yield f"no dusty room can be reached from {_names(stranded)}; their routes say 'no path'"


def _names(names: list[str], limit: int = 8) -> str:
    return listing([f"'{n}'" for n in names[:limit]], limit, len(names))
