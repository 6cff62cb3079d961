"""Apartment files: YAML text -> a validated, immutable ``Apartment`` -> rewards.

The loader never constructs Python objects from YAML tags. It composes the
document into YAML nodes (which keep their line and column), checks the nodes,
and reads every value from the text it was written as. So a room called ``no``
stays the text ``no``, and every error can point at ``file:line:column``.
"""

from __future__ import annotations

import gc
import hashlib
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
from dusty_cli.settings import SETTING_NAMES, check_setting

MAX_FILE_BYTES = 32 * 1024 * 1024
"""Apartment files larger than this (32 MiB) are refused before parsing."""

TOP_KEYS = ("name", "rooms", "doors", "dusty", "stay", "training")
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
    Training: ``training`` holds the checked defaults from the file's section.
    """

    name: str
    rooms: tuple[str, ...]
    doors: tuple[tuple[int, int], ...]
    dusty: tuple[int, ...]
    stay: bool = False
    training: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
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
    """Read, parse and validate the apartment file at ``path``."""
    path = Path(path)
    where = str(path)
    if not path.exists():
        raise ApartmentError(f"{where}: no such file; check the path (bundled examples are in apartments/)")
    if path.is_dir():
        raise ApartmentError(f"{where}: is a directory, not an apartment file; give the path of a .yaml file")
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ApartmentError(
                f"{where}: file is {size / 2**20:.1f} MiB, larger than the {MAX_FILE_BYTES // 2**20} MiB "
                "limit for apartment files; split the apartment or check that this is the right file"
            )
        data = path.read_bytes()
    except PermissionError:
        raise ApartmentError(f"{where}: permission denied; make the file readable") from None
    except OSError as error:
        raise ApartmentError(f"{where}: cannot read the file ({error.strerror}); check the path") from None
    return parse_apartment(data, source=where)


def parse_apartment(data: bytes | str, source: str = "<apartment>") -> Apartment:
    """Parse and validate apartment YAML given as bytes or text."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    if len(raw) > MAX_FILE_BYTES:
        raise ApartmentError(f"{source}: larger than the {MAX_FILE_BYTES // 2**20} MiB limit for apartment files")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = raw[: error.start].count(b"\n") + 1
        raise ApartmentError(
            f"{source}:{line}: the file is not UTF-8 text (byte {error.start}); save it as UTF-8"
        ) from None
    if not text.strip():
        raise ApartmentError(f"{source}: the file is empty; an apartment needs rooms, doors and dusty")
    _check_tabs(text, source)
    root = _compose(text, source)
    if root is None:
        raise ApartmentError(f"{source}: the file holds only comments; an apartment needs rooms, doors and dusty")
    _check_nodes(root, source)
    return _Reader(source, hashlib.sha256(raw).hexdigest()).apartment(root)


def _check_tabs(text: str, source: str) -> None:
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
        return yaml.compose(text, Loader=_Loader)
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        place = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
        problem = error.problem or error.context or "invalid YAML"
        raise ApartmentError(f"{place}: YAML syntax error: {problem}; fix the YAML at that place") from None
    except yaml.YAMLError as error:
        raise ApartmentError(f"{source}: YAML error: {error}; fix the YAML") from None
    finally:
        if collecting:
            gc.enable()


def _place(source: str, node: yaml.Node) -> str:
    mark = node.start_mark
    return f"{source}:{mark.line + 1}:{mark.column + 1}"


def _line(node: yaml.Node) -> int:
    return node.start_mark.line + 1


def _check_nodes(root: yaml.Node, source: str) -> None:
    """Refuse anchors, aliases and tags anywhere in the document, before reading it."""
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
        if node.tag not in _PLAIN_TAGS:
            tag = node.tag.replace(_YAML, "!!")
            raise ApartmentError(
                f"{_place(source, node)}: the YAML tag '{tag}' is not allowed (dusty reads plain values only); "
                "remove the tag"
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
    return f"'{node.value}'"


# ----------------------------------------------------------------------------
# Checking the structure


class _Reader:
    """Turns the checked YAML nodes into an Apartment, one section at a time."""

    def __init__(self, source: str, digest: str) -> None:
        self.source = source
        self.digest = digest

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
                raise self.fail(key, f"unknown key '{name}' in {what}; {suggestion(name, allowed)}")
            entries[name] = (key, value)
        return entries

    def text(self, node: yaml.Node, what: str) -> str:
        if not isinstance(node, yaml.ScalarNode):
            raise self.fail(node, f"{what} must be a name, not {_kind(node)}")
        value = node.value.strip()
        if not value:
            raise self.fail(node, f"{what} is empty; give it a name")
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
        training = self.training(top["training"][1]) if "training" in top else {}
        return Apartment(
            name=name,
            rooms=tuple(rooms),
            doors=tuple(doors),
            dusty=tuple(dusty),
            stay=stay,
            training=MappingProxyType(training),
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
                raise self.fail(item, f"room name '{room}' has no letters or digits; give it a real name")
            if key in index:
                first, first_node = index[key]
                same = "is listed twice" if rooms[first] == room else f"is the same name as '{rooms[first]}'"
                raise self.fail(
                    item,
                    f"room '{room}' {same} (line {_line(first_node)}) once case, spaces, '-' and '_' "
                    "are ignored; give each room its own name",
                )
            index[key] = (len(rooms), item)
            rooms.append(room)
        return rooms, index

    def room(self, node: yaml.Node, rooms: list[str], index: dict, what: str) -> int:
        name = self.text(node, "a room name")
        found = index.get(normalize_name(name))
        if found is None:
            raise self.fail(node, f"unknown room '{name}' in {what}; {suggestion(name, rooms)}")
        return found[0]

    def doors(self, node: yaml.Node, rooms: list[str], index: dict) -> list[tuple[int, int]]:
        doors: list[tuple[int, int]] = []
        seen: dict[tuple[int, int], int] = {}
        for item in self.sequence(node, "doors", "[[hallway, kitchen]]"):
            if not isinstance(item, yaml.SequenceNode) or len(item.value) != 2:
                count = f"has {len(item.value)} items" if isinstance(item, yaml.SequenceNode) else f"is {_kind(item)}"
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

    def training(self, node: yaml.Node) -> dict[str, Any]:
        entries = self.mapping(node, "'training'", SETTING_NAMES)
        checked: dict[str, Any] = {}
        for name, (_, value) in entries.items():
            try:
                checked[name] = check_setting(name, self.number(value))
            except SettingsError as error:
                raise self.fail(value, f"in 'training': {error}") from None
        return checked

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
