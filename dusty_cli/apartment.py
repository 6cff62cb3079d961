"""Apartment files: YAML text -> a validated, immutable ``Apartment`` -> rewards.

The loader never constructs Python objects from YAML tags. It first reads the
parser's events and refuses any anchor, alias or tag where it appears (so an
alias bomb is stopped at its first anchor), then composes the document into
YAML nodes (which keep their line and column), checks them, and reads every
value from the text it was written as. So a room called ``no`` stays the text
``no``, and every error can point at ``file:line:column``.
"""

from __future__ import annotations

import gc
import hashlib
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

import yaml

from dusty_cli.errors import ApartmentError, SettingsError
from dusty_cli.names import normalize_name, suggestion
from dusty_cli.rewards import Rewards
from dusty_cli.settings import SETTING_NAMES, check_setting, describe

MAX_FILE_BYTES = 32 * 1024 * 1024
"""Apartment files larger than this (32 MiB) are refused before parsing."""

TOP_KEYS = ("name", "rooms", "doors", "dusty", "stay", "training", "positions")
REQUIRED_KEYS = ("rooms", "doors", "dusty")

_YAML = "tag:yaml.org,2002:"
_PLAIN_TAGS = {_YAML + t for t in ("str", "int", "float", "bool", "null", "timestamp", "seq", "map")}
_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_constructor = yaml.constructor.SafeConstructor()


@dataclass(frozen=True, eq=False)
class Apartment:
    """A validated apartment.

    Rooms:    ``rooms`` in file order; that order is the order of every matrix.
    Doors:    ``doors`` as pairs of room indices; each door goes both ways.
    Dust:     ``dusty`` room indices; entering one earns reward 1.
    Stay:     with ``stay``, the robot may also stay in a dusty room (reward 1).
    Training: ``training`` holds the checked values of the file's section, each
              alone; ``training_places`` says where each was written
              (``file:line:col``), so a combination found invalid later can
              point at the file. Settings are resolved in ``settings.resolve``.
    Places:   ``positions`` gives each room's ``(x, y)`` (x to the right, y
              downward), in room order, or is None when the file has none.
    """

    name: str
    rooms: tuple[str, ...]
    doors: tuple[tuple[int, int], ...]
    dusty: tuple[int, ...]
    stay: bool = False
    training: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    training_places: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    positions: tuple[tuple[float, float], ...] | None = None
    source: str = "<apartment>"
    digest: str = ""
    warnings: tuple[str, ...] = ()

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

    def doors_of(self, room: int) -> list[int]:
        """The rooms one door away from ``room``, in room order."""
        return sorted(b if a == room else a for a, b in self.doors if room in (a, b))


# ----------------------------------------------------------------------------
# Reading the file


def load_apartment(path: str | Path) -> Apartment:
    """Read, parse and validate the apartment file at ``path``.

    At most ``MAX_FILE_BYTES`` (plus one) bytes are ever read, so a huge file,
    a device or a pipe that never ends is refused without filling the memory.
    """
    path = Path(path)
    where = str(path)
    try:
        if not path.exists():
            raise ApartmentError(f"{where}: no such file; check the path (bundled examples are in apartments/)")
        if path.is_dir():
            raise ApartmentError(f"{where}: is a directory, not an apartment file; give the path of a .yaml file")
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ApartmentError(_too_big(where, size))
        with path.open("rb") as handle:
            data = handle.read(MAX_FILE_BYTES + 1)
        if len(data) > MAX_FILE_BYTES:  # not a regular file (a device, a pipe) and still too long
            raise ApartmentError(_too_big(where, None))
    except PermissionError:
        raise ApartmentError(f"{where}: permission denied; make the file readable") from None
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise ApartmentError(f"{where}: cannot read the file ({reason}); check the path") from None
    return parse_apartment(data, source=where)


def _too_big(where: str, size: int | None) -> str:
    how_big = f"is {size / 2**20:.1f} MiB, " if size is not None else "is "
    return (
        f"{where}: the file {how_big}larger than the {MAX_FILE_BYTES // 2**20} MiB limit for apartment files; "
        "check that this is the right file"
    )


def parse_apartment(data: bytes | str, source: str = "<apartment>") -> Apartment:
    """Parse and validate apartment YAML given as bytes or text."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    if len(raw) > MAX_FILE_BYTES:
        raise ApartmentError(_too_big(source, len(raw)))
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        start = raw.rfind(b"\n", 0, error.start) + 1
        line = raw[:start].count(b"\n") + 1
        column = len(raw[start : error.start].decode("utf-8", errors="replace")) + 1
        raise ApartmentError(
            f"{source}:{line}:{column}: the file is not UTF-8 text (the byte 0x{raw[error.start]:02x} here); "
            "save it as UTF-8"
        ) from None
    if not text.strip():
        raise ApartmentError(f"{source}: the file is empty; an apartment needs rooms, doors and dusty")
    _check_characters(text, source)
    _check_tabs(text, source)
    collecting = gc.isenabled()
    gc.disable()
    try:
        root = _compose(text, source)
        if root is None:
            raise ApartmentError(f"{source}: the file holds only comments; an apartment needs rooms, doors and dusty")
        _check_nodes(root, source)
        return _Reader(source, hashlib.sha256(raw).hexdigest()).apartment(root)
    finally:
        if collecting:
            gc.enable()


# The characters a YAML stream may not hold (YAML 1.1, section 5.1), as PyYAML checks them.
_NOT_PRINTABLE = re.compile("[^\x09\x0a\x0d\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _position(text: str, index: int) -> tuple[int, int]:
    """The 1-based line and column of character ``index`` in ``text``."""
    start = text.rfind("\n", 0, index) + 1
    return text.count("\n", 0, start) + 1, index - start + 1


def _check_characters(text: str, source: str) -> None:
    found = _NOT_PRINTABLE.search(text)
    if found:
        line, column = _position(text, found.start())
        code = ord(found.group())
        what = "control character" if code < 0x20 or 0x7F <= code < 0xA0 else "character"
        raise ApartmentError(f"{source}:{line}:{column}: the {what} U+{code:04X} is not allowed in YAML; remove it")


def _check_tabs(text: str, source: str) -> None:
    if "\t" not in text:
        return
    for number, line in enumerate(text.split("\n"), start=1):
        indent = line[: len(line) - len(line.lstrip(" \t"))]
        if "\t" in indent:
            column = indent.index("\t") + 1
            raise ApartmentError(
                f"{source}:{number}:{column}: a tab is used for indentation; YAML allows spaces only, "
                "so replace the tab with spaces"
            )


def _compose(text: str, source: str) -> yaml.Node | None:
    # Composing builds many small objects; the cyclic collector would scan them
    # again and again without ever finding garbage, so it is paused meanwhile.
    collecting = gc.isenabled()
    gc.disable()
    try:
        _refuse_anchors_and_tags(text, source)
        return yaml.compose(text, Loader=_Loader)
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        place = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
        line = text.split("\n", mark.line + 1)[mark.line] if mark and text.count("\n") >= mark.line else ""
        if mark and line[mark.column : mark.column + 1] == "\t":
            raise ApartmentError(
                f"{place}: a tab is used here, where YAML allows only spaces; replace the tab with spaces"
            ) from None
        problem = " ".join((error.problem or error.context or "invalid YAML").split())
        if error.problem and error.context and error.context_mark and error.context_mark is not mark:
            context = error.context_mark
            problem += f" ({error.context.strip()} at {context.line + 1}:{context.column + 1})"
        raise ApartmentError(f"{place}: YAML syntax error: {problem}; fix the YAML at that place") from None
    except yaml.YAMLError as error:
        problem = " ".join(str(error).split())
        raise ApartmentError(f"{source}: YAML error: {problem}; fix the YAML") from None
    except RecursionError:
        raise ApartmentError(
            f"{source}: lists and mappings are nested too deeply to read; an apartment needs only a few levels"
        ) from None
    finally:
        if collecting:
            gc.enable()


def _refuse_anchors_and_tags(text: str, source: str) -> None:
    """Refuse the first anchor, alias or explicit tag, as the parser meets it.

    This runs on the event stream, before any node is built: an alias bomb
    ends at its first anchor, and no tag (``!!python/object``, ``!!str``, ``!x``)
    ever reaches a constructor.
    """
    if not _INDICATORS.search(text):
        return
    for event in yaml.parse(text, Loader=_Loader):
        if isinstance(event, yaml.AliasEvent):
            raise ApartmentError(
                f"{_mark(source, event.start_mark)}: the alias '*{event.anchor}' is not supported "
                "(dusty reads no anchors or aliases); write the value out in full"
            )
        if getattr(event, "anchor", None) is not None:
            raise ApartmentError(
                f"{_mark(source, event.start_mark)}: the anchor '&{event.anchor}' is not supported "
                "(dusty reads no anchors or aliases); remove it and write values out in full"
            )
        tag = getattr(event, "tag", None)
        if tag is not None:
            raise ApartmentError(
                f"{_mark(source, event.start_mark)}: the YAML tag '{tag.replace(_YAML, '!!')}' is not allowed "
                "(dusty reads plain values only); remove the tag"
            )


_INDICATORS = re.compile("[&*!]")


def _mark(source: str, mark: yaml.Mark) -> str:
    return f"{source}:{mark.line + 1}:{mark.column + 1}"


def _place(source: str, node: yaml.Node) -> str:
    return _mark(source, node.start_mark)


def _line(node: yaml.Node) -> int:
    return node.start_mark.line + 1


def _check_nodes(root: yaml.Node, source: str) -> None:
    """Second guard, on the composed nodes: no shared node, and no value YAML gives a special meaning.

    Explicit tags and aliases were refused on the event stream already; what is
    left are plain words PyYAML resolves to special tags, like the merge key ``<<``.
    """
    seen: set[int] = set()
    stack = [root]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            raise ApartmentError(
                f"{_place(source, node)}: anchors and aliases (&name, *name) are not supported; "
                "write the value out in full"
            )
        seen.add(id(node))
        if node.tag == _YAML + "merge":
            raise ApartmentError(
                f"{_place(source, node)}: '<<' (a YAML merge key) is not supported; write the keys out in full"
            )
        if node.tag not in _PLAIN_TAGS:
            tag = node.tag.replace(_YAML, "!!")
            raise ApartmentError(
                f"{_place(source, node)}: '{node.value}' has a special meaning in YAML ({tag}); put it in quotes"
            )
        if isinstance(node, yaml.SequenceNode):
            stack.extend(node.value)
        elif isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                stack.append(key)
                stack.append(value)


def _kind(node: yaml.Node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if node.tag == _YAML + "null":
        return "empty"
    if node.style in ("'", '"'):
        return f"the quoted text '{node.value}'"
    return f"'{node.value}'"


# ----------------------------------------------------------------------------
# Checking the structure


_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f]")


class _Reader:
    """Turns the checked YAML nodes into an Apartment, one section at a time."""

    def __init__(self, source: str, digest: str) -> None:
        self.source = source
        self.digest = digest
        self.exact: dict[str, int] = {}

    def fail(self, node: yaml.Node | None, message: str) -> ApartmentError:
        place = _place(self.source, node) if node is not None else self.source
        return ApartmentError(f"{place}: {message}")

    def mapping(self, node: yaml.Node, what: str, allowed: tuple[str, ...]) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        if not isinstance(node, yaml.MappingNode):
            raise self.fail(node, f"{what} must be a mapping of keys to values, not {_kind(node)}")
        entries: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        for key, value in node.value:
            if not isinstance(key, yaml.ScalarNode):
                raise self.fail(key, f"keys of {what} must be plain words, not {_kind(key)}")
            name = key.value
            if name in entries:
                first = _line(entries[name][0])
                raise self.fail(key, f"duplicate key '{name}' (first on line {first}); keep only one of them")
            if name not in allowed:
                hint = suggestion(name, allowed, noun="keys", limit=len(allowed))
                raise self.fail(key, f"unknown key '{name}' in {what}; {hint}")
            entries[name] = (key, value)
        return entries

    def text(self, node: yaml.Node, what: str) -> str:
        if not isinstance(node, yaml.ScalarNode):
            raise self.fail(node, f"{what} must be plain text, not {_kind(node)}")
        value = node.value.strip()
        if not value:
            raise self.fail(node, f"{what} is empty; give it a name")
        if _CONTROL.search(node.value):
            raise self.fail(node, f"{what} {node.value!r} holds a line break or control character; write it on one line")
        return value

    def sequence(self, node: yaml.Node, what: str, example: str) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            raise self.fail(node, f"'{what}' must be a list, like {what}: {example}, not {_kind(node)}")
        return node.value

    def apartment(self, root: yaml.Node) -> Apartment:
        top = self.mapping(root, "the apartment file", TOP_KEYS)
        for key in REQUIRED_KEYS:
            if key not in top:
                raise ApartmentError(f"{self.source}: missing key '{key}'; {_HOW_TO[key]}")
        name = self.text(top["name"][1], "'name'") if "name" in top else Path(self.source).stem
        rooms, index = self.rooms(top["rooms"][1])
        doors = self.doors(top["doors"][1], rooms, index)
        dusty = self.dusty(top["dusty"][1], rooms, index)
        stay = self.flag(top["stay"][1], "stay") if "stay" in top else False
        training, training_places = self.training(top["training"][1]) if "training" in top else ({}, {})
        positions = self.positions(*top["positions"], rooms, index) if "positions" in top else None
        return Apartment(
            name=name,
            rooms=tuple(rooms),
            doors=tuple(doors),
            dusty=tuple(dusty),
            stay=stay,
            training=MappingProxyType(training),
            training_places=MappingProxyType(training_places),
            positions=positions,
            source=self.source,
            digest=self.digest,
            warnings=tuple(_reachability_warnings(rooms, doors, dusty)),
        )

    def rooms(self, node: yaml.Node) -> tuple[list[str], dict[str, tuple[int, yaml.Node]]]:
        items = self.sequence(node, "rooms", "[hallway, kitchen]")
        if not items:
            raise self.fail(node, "'rooms' is empty; list at least one room")
        rooms: list[str] = []
        index: dict[str, tuple[int, yaml.Node]] = {}
        for item in items:
            room = self.text(item, "a room name")
            key = normalize_name(room)
            if not key:
                raise self.fail(item, f"room name '{room}' is nothing but '-', '_' and spaces; give it a real name")
            if key in index:
                first, first_node = index[key]
                if rooms[first] == room:
                    raise self.fail(
                        item, f"room '{room}' is listed twice (first on line {_line(first_node)}); list each room once"
                    )
                raise self.fail(
                    item,
                    f"room '{room}' is the same name as '{rooms[first]}' (line {_line(first_node)}) once case, "
                    "spaces, '-' and '_' are ignored; give each room its own name",
                )
            index[key] = (len(rooms), item)
            self.exact[room] = len(rooms)
            rooms.append(room)
        return rooms, index

    def room(self, node: yaml.Node, rooms: list[str], index: dict, what: str) -> int:
        name = self.text(node, "a room name")
        exact = self.exact.get(name)
        if exact is not None:
            return exact
        found = index.get(normalize_name(name))
        if found is None:
            raise self.fail(node, f"unknown room '{name}' in {what}; {suggestion(name, rooms)}")
        return found[0]

    def doors(self, node: yaml.Node, rooms: list[str], index: dict) -> list[tuple[int, int]]:
        doors: list[tuple[int, int]] = []
        seen: dict[tuple[int, int], int] = {}
        for item in self.sequence(node, "doors", "[[hallway, kitchen]]"):
            if not isinstance(item, yaml.SequenceNode) or len(item.value) != 2:
                size = len(item.value) if isinstance(item, yaml.SequenceNode) else 0
                count = f"has {size} item{'s' * (size != 1)}" if isinstance(item, yaml.SequenceNode) else f"is {_kind(item)}"
                raise self.fail(item, f"a door must be a pair of two room names, like [hallway, kitchen]; this one {count}")
            a = self.room(item.value[0], rooms, index, "a door")
            b = self.room(item.value[1], rooms, index, "a door")
            if a == b:
                raise self.fail(
                    item,
                    f"door from '{rooms[a]}' to itself; remove it (with stay: true the robot may stay in a dusty room)",
                )
            pair = (min(a, b), max(a, b))
            if pair in seen:
                raise self.fail(
                    item,
                    f"duplicate door between '{rooms[a]}' and '{rooms[b]}' (first on line {seen[pair]}); "
                    "doors go both ways, so list each one once",
                )
            seen[pair] = _line(item)
            doors.append((a, b))
        return doors

    def dusty(self, node: yaml.Node, rooms: list[str], index: dict) -> list[int]:
        items = [node] if isinstance(node, yaml.ScalarNode) and node.tag != _YAML + "null" else None
        if items is None:
            items = self.sequence(node, "dusty", "[kitchen]")
        if not items:
            raise self.fail(node, "no dusty room; list at least one room under 'dusty'")
        dusty: list[int] = []
        lines: dict[int, int] = {}
        for item in items:
            room = self.room(item, rooms, index, "'dusty'")
            if room in lines:
                raise self.fail(
                    item, f"'{rooms[room]}' is listed twice under 'dusty' (first on line {lines[room]}); list it once"
                )
            lines[room] = _line(item)
            dusty.append(room)
        return dusty

    def flag(self, node: yaml.Node, what: str) -> bool:
        if isinstance(node, yaml.ScalarNode) and node.tag == _YAML + "bool":
            return node.value.lower() in ("true", "yes", "on", "y")
        raise self.fail(node, f"'{what}' must be true or false, not {_kind(node)}")

    def training(self, node: yaml.Node) -> tuple[dict[str, Any], dict[str, str]]:
        """The section's values, each checked alone, and where each was written."""
        entries = self.mapping(node, "'training'", SETTING_NAMES)
        checked: dict[str, Any] = {}
        places: dict[str, str] = {}
        for name, (_, value) in entries.items():
            places[name] = _place(self.source, value)
            if value.tag == _YAML + "null":
                raise self.fail(value, f"in 'training': {name} has no value; give {describe(name)} or remove the line")
            try:
                checked[name] = check_setting(name, self.number(value))
            except SettingsError:  # said with the value as written, not as Python read it
                number = value.tag in (_YAML + "int", _YAML + "float")
                shown = value.value if number else _kind(value)
                raise self.fail(value, f"in 'training': {name} must be {describe(name)}, not {shown}") from None
        return checked, places

    def positions(
        self, key: yaml.Node, node: yaml.Node, rooms: list[str], index: dict
    ) -> tuple[tuple[float, float], ...] | None:
        """Each room's ``(x, y)`` in room order: every room listed, or none (``{}``), each on its own point."""
        if not isinstance(node, yaml.MappingNode):
            raise self.fail(
                node, f"'positions' must be a mapping of rooms to [x, y], like positions: {{hallway: [0, 0]}}, "
                f"not {_kind(node)}",
            )
        if not node.value:
            return None
        places: dict[int, tuple[float, float]] = {}
        lines: dict[int, int] = {}
        taken: dict[tuple[float, float], int] = {}
        for name_node, value in node.value:
            room = self.room(name_node, rooms, index, "'positions'")
            if room in lines:
                raise self.fail(
                    name_node, f"'{rooms[room]}' has two positions (first on line {lines[room]}); give it one"
                )
            lines[room] = _line(name_node)
            pair = value.value if isinstance(value, yaml.SequenceNode) else None
            if pair is None or len(pair) != 2:
                shown = f"a list of {len(pair)} item{'s' * (len(pair) != 1)}" if pair is not None else _kind(value)
                raise self.fail(value, f"the position of '{rooms[room]}' must be [x, y], two numbers, not {shown}")
            point = []
            for item in pair:
                number = self.number(item) if item.tag in (_YAML + "int", _YAML + "float") else None
                try:
                    number = float(number) if number is not None else None
                except OverflowError:
                    number = None
                if number is None or not math.isfinite(number):
                    raise self.fail(
                        item, f"the position of '{rooms[room]}' must be two finite numbers [x, y]; {_kind(item)} is not one"
                    )
                point.append(number + 0.0)  # -0.0 is the point 0.0
            where = (point[0], point[1])
            if where in taken:
                other = taken[where]
                raise self.fail(
                    value, f"'{rooms[room]}' is on the same point as '{rooms[other]}' (line {lines[other]}); "
                    "give each room its own position",
                )
            taken[where] = room
            places[room] = where
        if len(places) < len(rooms):
            missing = [rooms[i] for i in range(len(rooms)) if i not in places]
            raise self.fail(
                key, f"'positions' gives no position for {_names(missing, 3)}; list every room or remove 'positions'"
            )
        return tuple(places[i] for i in range(len(rooms)))

    def number(self, node: yaml.Node) -> Any:
        if isinstance(node, yaml.ScalarNode):
            if node.tag == _YAML + "int":
                return _constructor.construct_yaml_int(node)
            if node.tag == _YAML + "float":
                return _constructor.construct_yaml_float(node)
            return node.value if node.tag != _YAML + "bool" else node.value.lower() in ("true", "yes", "on", "y")
        return [] if isinstance(node, yaml.SequenceNode) else {}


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
    shown = ", ".join(f"'{n}'" for n in names[:limit])
    return shown + (f" and {len(names) - limit} more" if len(names) > limit else "")
