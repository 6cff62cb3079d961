"""The rooms, doors and dusty sections of an apartment file, read event by event.

Rooms and doors are kept compactly (names, indices in arrays), never as YAML
nodes, and their counts are capped at ``MAX_ROOMS`` and ``MAX_DOORS``, so a file
of millions of tiny nodes costs no more than its first wrong one.
"""

from __future__ import annotations

from array import array
from typing import Any, TypeVar

import yaml

from dusty_cli.errors import ApartmentError
from dusty_cli.model.limits import MAX_DOORS, MAX_ROOMS
from dusty_cli.names import describe_character, invisible, listing, nfc, normalize_name, plural, suggestion
from dusty_cli.reading.yamlread import SPECIAL_WORDS, TAG, EventReader, kind, line, lines, shown

T = TypeVar("T")


def simple(event: Any, flow: bool) -> bool:
    """True for the common room name that needs no check: ASCII, printable, trimmed, one line, no special word."""
    value = event.value
    return bool(
        value
        and value.isascii()
        and value.isprintable()
        and value[0] != " "
        and value[-1] != " "
        and not (event.implicit[0] and value in SPECIAL_WORDS)
        and (flow or event.start_mark.line == event.end_mark.line)
    )


def door_key(a: int, b: int) -> int:
    """One integer for the door between rooms ``a`` and ``b``, whichever way it is written."""
    return (min(a, b) << 21) | max(a, b)


class RoomsReader(EventReader[T]):
    """Rooms and dusty rooms: names checked as they arrive, kept as strings and indices."""

    def __init__(self, source: str) -> None:
        super().__init__(source)
        self.rooms: list[str] = []
        self.room_lines = array("l")
        self.index: dict[str, int] = {}
        self.rooms_read = False
        self.dusty_nodes: list[yaml.Node] = []
        self.dusty_node: yaml.Node | None = None
        self.index_pending = False
        """True while ``index`` is still to be made from ``rooms`` (rooms given all at once, as a grid)."""

    def set_rooms(self, rooms: list[str]) -> None:
        """All the rooms at once (checked names, each its own normalized name): ``index`` is made when needed."""
        self.rooms = rooms
        self.rooms_read = True
        self.index_pending = True

    def count_key(self, key: yaml.Node, count: int) -> None:
        """A mapping of the file has at most ``MAX_ROOMS`` keys, and once the rooms are read, at most one
        per room (its keys are rooms: slip, positions)."""
        if count >= MAX_ROOMS:
            raise self.fail(key, f"this mapping has more than {MAX_ROOMS:,} keys, more than an apartment needs")
        if self.rooms_read and count >= len(self.rooms):
            rooms = len(self.rooms)
            raise self.fail(
                key,
                f"this mapping has more keys than the {plural(rooms, 'room', thousands=True)} listed above; "
                "give each room at most one",
            )

    def text(self, node: yaml.Node, what: str, room: bool = False) -> str:
        """Plain one-line text; a ``room`` name also must look like what it is (NFC, nothing invisible)."""
        value = super().text(node, what)
        if (
            room
            and isinstance(node, yaml.ScalarNode)
            and node.style is None
            and node.start_mark.line != node.end_mark.line
            and not getattr(node, "flow", True)
        ):
            all_lines = lines(self.yaml_text)
            at = node.start_mark.line + 1
            column = len(all_lines[at]) - len(all_lines[at].lstrip(" ")) + 1 if at < len(all_lines) else 1
            raise ApartmentError(
                f"{self.where}:{at + 1}:{column}: this line continues '{shown(value)}' from the line above, because it is "
                "indented more than its siblings; indent it like them (or quote a value that spans lines)"
            )
        if room:
            hidden = invisible(value)
            if hidden is not None:
                raise self.fail(
                    node,
                    f"{what} '{shown(value)}' holds the invisible character {describe_character(hidden)}; "
                    "remove it, so that the name looks like what it is",
                )
            value = nfc(value)
        return value

    def room_item(self, event: yaml.Event, flow: bool) -> yaml.ScalarNode:
        """A room name's node from its event (in a ``flow`` list or not); a list or mapping there is refused at once."""
        if not isinstance(event, yaml.ScalarEvent):
            raise self.fail(self.stub(event), f"a room name must be plain text, not {kind(self.stub(event))}")
        node = self.scalar(event, resolve=False)
        vars(node)["flow"] = flow  # a plain name over two lines of a block list is an indentation mistake
        return node

    def read_rooms(self, event: yaml.Event) -> yaml.Node:
        if not isinstance(event, yaml.SequenceStartEvent):
            node = self.value(event)
            raise self.fail(node, f"'rooms' must be a list, like rooms: [hallway, kitchen], not {kind(node)}")
        start, flow = self.stub(event), bool(event.flow_style)
        rooms, index, room_lines = self.rooms, self.index, self.room_lines
        item: Any
        while not isinstance(event := self.next(), yaml.SequenceEndEvent):
            if event.__class__ is yaml.ScalarEvent and simple(event, flow):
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
                    item, f"room name '{shown(room)}' is nothing but '-', '_' and spaces; give it a real name"
                )
            first = index.get(key)
            if first is not None:
                if rooms[first] == room:
                    raise self.fail(
                        item,
                        f"room '{shown(room)}' is listed twice (first on line {room_lines[first]}); list each room once",
                    )
                raise self.fail(
                    item,
                    f"room '{shown(room)}' is the same name as '{shown(rooms[first])}' (line {room_lines[first]}) "
                    "once case, spaces, '-' and '_' are ignored; give each room its own name",
                )
            if len(rooms) >= MAX_ROOMS:
                raise self.fail(
                    item, f"more than {MAX_ROOMS:,} rooms; dusty reads apartments of at most {MAX_ROOMS:,} rooms"
                )
            index[key] = len(rooms)
            room_lines.append(item.start_mark.line + 1)
            rooms.append(room)
        if not rooms:
            raise self.fail(start, "'rooms' is empty; list at least one room")
        self.rooms_read = True
        return start

    def room(self, node: yaml.Node, what: str) -> int:
        """The index of the room ``node`` names (matched loosely); an unknown room is refused with a suggestion."""
        name = self.text(node, "a room name", room=True)
        if self.index_pending:
            self.index = {room: i for i, room in enumerate(self.rooms)}
            self.index_pending = False
        found = self.index.get(name)
        if found is None:
            found = self.index.get(normalize_name(name))
        if found is None:
            raise self.fail(node, f"unknown room '{shown(name)}' in {what}; {suggestion(name, self.rooms)}")
        return found

    def read_dusty(self, event: yaml.Event) -> yaml.Node:
        if isinstance(event, yaml.ScalarEvent):
            node = self.scalar(event)
            if node.tag != TAG + "null":
                self.dusty_nodes = [node]
                self.dusty_node = node
                return node
            raise self.fail(node, f"'dusty' must be a list, like dusty: [kitchen], not {kind(node)}")
        start = self.stub(event)
        if not isinstance(event, yaml.SequenceStartEvent):
            raise self.fail(start, f"'dusty' must be a list, like dusty: [kitchen], not {kind(start)}")
        seen: dict[str, int] = {}
        flow = bool(event.flow_style)
        while not isinstance(event := self.next(), yaml.SequenceEndEvent):
            item = self.room_item(event, flow)
            name = normalize_name(self.text(item, "a room name", room=True))
            if name in seen:  # known now, whatever the rooms are
                written = self.rooms[self.index[name]] if name in self.index else item.value.strip()
                raise self.fail(
                    item, f"'{shown(written)}' is listed twice under 'dusty' (first on line {seen[name]}); list it once"
                )
            if len(seen) >= MAX_ROOMS:
                raise self.fail(
                    item, f"more than {MAX_ROOMS:,} dusty rooms; an apartment has at most {MAX_ROOMS:,} rooms"
                )
            seen[name] = line(item)
            if self.rooms_read:
                self.room(item, "'dusty'")
            self.dusty_nodes.append(item)
        self.dusty_node = start
        return start

    def dusty(self) -> list[int]:
        """The dusty rooms' indices, in the order the file lists them."""
        if not self.dusty_nodes:
            raise self.fail(self.dusty_node, "no dusty room; list at least one room under 'dusty'")
        dusty: list[int] = []
        seen: dict[int, int] = {}
        for item in self.dusty_nodes:
            try:
                room = self.room(item, "'dusty'")
            except ApartmentError:
                if item is self.dusty_node and "," in item.value:
                    raise self.fail(item, _several_rooms(item.value)) from None
                raise
            if room in seen:
                raise self.fail(
                    item,
                    f"'{shown(self.rooms[room])}' is listed twice under 'dusty' (first on line {seen[room]}); list it once",
                )
            seen[room] = line(item)
            dusty.append(room)
        return dusty


def _several_rooms(text: str) -> str:
    parts = [part.strip() for part in text.split(",") if part.strip()]
    listed = ", ".join(parts)
    return f"unknown room '{shown(text.strip())}' in 'dusty'; to name several rooms, write a list: dusty: [{shown(listed)}]"


class DoorsReader(RoomsReader[T]):
    """Doors: pairs of rooms, kept as two index arrays; doors listed before the rooms wait as nodes."""

    def __init__(self, source: str) -> None:
        super().__init__(source)
        self.door_a, self.door_b, self.door_lines = array("l"), array("l"), array("l")
        self.door_keys: set[int] = set()
        self.pending_doors: list[tuple[yaml.Node, yaml.Node, yaml.Node]] = []
        self.pending_keys: dict[tuple[str, str], int] = {}

    def read_doors(self, event: yaml.Event) -> yaml.Node:
        if not isinstance(event, yaml.SequenceStartEvent):
            node = self.value(event)
            raise self.fail(node, f"'doors' must be a list, like doors: [[hallway, kitchen]], not {kind(node)}")
        start = self.stub(event)
        count = 0
        step = self.next
        while not isinstance(event := step(), yaml.SequenceEndEvent):
            if event.__class__ is not yaml.SequenceStartEvent:
                door = self.value(event)
                raise self.fail(
                    door, f"a door must be a pair of two room names, like [hallway, kitchen]; this one is {kind(door)}"
                )
            pending: list[yaml.Event] = []
            if self.rooms_read and count < MAX_DOORS:
                pending = self.common_door(event)
                if not pending:
                    count += 1
                    continue
            count += 1
            self.door(event, pending, count)
        return start

    def common_door(self, door: yaml.SequenceStartEvent) -> list[yaml.Event]:
        """The usual door (two known rooms as plain names, a new pair) added at once; else the events read."""
        step, index, keys = self.next, self.index, self.door_keys
        first = step()
        if first.__class__ is not yaml.ScalarEvent:
            return [first]
        second = step()
        if second.__class__ is not yaml.ScalarEvent:
            return [first, second]
        a, b = index.get(first.value), index.get(second.value)
        end = step()
        flow = bool(door.flow_style)
        if (
            end.__class__ is yaml.SequenceEndEvent
            and a is not None
            and b is not None
            and a != b
            and simple(first, flow)
            and simple(second, flow)
            and door_key(a, b) not in keys
        ):
            keys.add(door_key(a, b))
            self.door_a.append(a)
            self.door_b.append(b)
            self.door_lines.append(line(door))
            return []
        return [first, second, end]

    def door(self, door: yaml.SequenceStartEvent, pending: list[yaml.Event], count: int) -> None:
        """Any other door, item by item: its size, its names, then added (or kept until the rooms are read)."""
        items: list[yaml.Node] = []
        size, flow = 0, bool(door.flow_style)
        while pending or not isinstance(event := self.next(), yaml.SequenceEndEvent):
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
                item: yaml.Node = self.room_item(event, flow)
            else:
                item = self.stub(event)
                self.skip()
            items.append(item)
        if size != 2:
            raise self.fail(
                self.stub(door),
                f"a door must be a pair of two room names, like [hallway, kitchen]; "
                f"this one has {plural(size, 'item')}",
            )
        if count > MAX_DOORS:
            raise self.fail(
                self.stub(door), f"more than {MAX_DOORS:,} doors; dusty reads apartments of at most {MAX_DOORS:,} doors"
            )
        if self.rooms_read:
            self.add_door(items[0], items[1], self.stub(door))
        else:  # the rooms come later in the file: keep the door, but refuse a repeat at once
            self.pending_door(items[0], items[1], self.stub(door))

    def pending_door(self, a: yaml.Node, b: yaml.Node, door: yaml.Node) -> None:
        names = [
            normalize_name(self.text(a, "a room name", room=True)),
            normalize_name(self.text(b, "a room name", room=True)),
        ]
        key = (min(names), max(names))
        if key in self.pending_keys:
            raise self.fail(
                door,
                f"duplicate door between '{shown(a.value.strip())}' and '{shown(b.value.strip())}' (first on "
                f"line {self.pending_keys[key]}); doors go both ways, so list each one once",
            )
        self.pending_keys[key] = line(door)
        self.pending_doors.append((a, b, door))

    def add_pending_doors(self) -> None:
        """Add the doors listed before the rooms, now that the rooms are known."""
        for door in self.pending_doors:
            self.add_door(*door)
        self.pending_doors = []
        self.door_keys = set()

    def add_door(self, a_node: yaml.Node, b_node: yaml.Node, door: yaml.Node) -> None:
        a = self.room(a_node, "a door")
        b = self.room(b_node, "a door")
        rooms = self.rooms
        if a == b:
            raise self.fail(
                door,
                f"door from '{shown(rooms[a])}' to itself; remove it (with stay: true the robot may stay in a dusty room)",
            )
        if door_key(a, b) in self.door_keys:
            first = next(
                self.door_lines[i] for i in range(len(self.door_a)) if {self.door_a[i], self.door_b[i]} == {a, b}
            )
            raise self.fail(
                door,
                f"duplicate door between '{shown(rooms[a])}' and '{shown(rooms[b])}' (first on line {first}); "
                "doors go both ways, so list each one once",
            )
        self.door_keys.add(door_key(a, b))
        self.door_a.append(a)
        self.door_b.append(b)
        self.door_lines.append(line(door))


def quoted_names(names: list[str], limit: int = 8) -> str:
    """Room names for a message, quoted, the first ``limit`` of them (then how many more)."""
    return listing([f"'{n}'" for n in names[:limit]], limit, len(names))
