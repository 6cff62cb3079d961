"""The apartment file's sections, read on ``yamlread.EventReader``: YAML events -> a checked ``Apartment``.

Rooms, doors and dusty are read in ``apartment_rooms``, positions in ``positions``; this
module reads the rest (name, stay, clean, slip, training), checks what needs every section
(``build``) and warns about rooms without doors or without a way to dust.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from dusty_cli.errors import SettingsError
from dusty_cli.model.apartment import Apartment
from dusty_cli.model.apartment_rooms import quoted_names
from dusty_cli.model.graph import labels
from dusty_cli.model.line_lists import Listed, Retry, door_arrays, positions_of, take_rooms
from dusty_cli.model.mapkey import MapSection, map_reference
from dusty_cli.model.positions import PositionsReader
from dusty_cli.model.settings import SETTING_NAMES, check_setting, describe, maximum, upper_bound
from dusty_cli.model.tour import CLEAN_RULES, too_big
from dusty_cli.reading.yamlread import (
    TAG,
    Digits,
    Pair,
    Surprise,
    digits_shown,
    is_numeric,
    kind,
    line,
    lines,
    number,
    place,
    shown,
)

if TYPE_CHECKING:
    from dusty_cli.model.grid import GridRooms

TOP_KEYS = ("name", "rooms", "doors", "dusty", "stay", "clean", "slip", "training", "positions", "grid", "map")
"""The keys of an apartment file."""
REQUIRED_KEYS = ("rooms", "doors", "dusty")
"""The keys every apartment file has, unless it has a ``grid`` (which stands for all three)."""
_NOT_WITH_GRID = {
    "rooms": "a grid's cells are its rooms, so remove one of them",
    "doors": "a grid's doors join the cells side by side, so remove one of them",
    "positions": "a grid places each room at its row and column, so remove 'positions'",
}

_HOW_TO = {
    "rooms": "add the list of rooms, like rooms: [hallway, kitchen]",
    "doors": "add the list of doors, like doors: [[hallway, kitchen]] (doors: [] for none)",
    "dusty": "add the dusty rooms, like dusty: [kitchen]",
}


class ApartmentReader(MapSection, PositionsReader[Apartment]):
    """Turns the parser's event stream into an Apartment, checking each value as it arrives.

    Nothing is built for what the format cannot hold: a list where a name belongs, a
    mapping where a list belongs, a key that does not exist is refused at its first
    event. ``read_KEY`` reads a section as it streams by; ``build`` checks the whole.
    """

    file_kind = "the apartment file"
    needs = "an apartment needs rooms, doors and dusty"
    one_document = (
        "an apartment file holds one, so remove the '---' line and what follows (or move it to a file of its own)"
    )
    top_keys = TOP_KEYS

    def __init__(
        self, source: str, digest: str, path: str | None = None, listed: dict[str, Listed] | None = None
    ) -> None:
        super().__init__(source)
        self.digest = digest
        self.path = path
        self.keys_seen: set[str] = set()
        self.grid: GridRooms | None = None
        self.listed = dict(listed or {})
        """Sections read by ``line_lists.prescan``, by key, until the parser confirms them."""
        self.taken: dict[str, Listed] = {}

    def section(self, key: yaml.ScalarNode, event: yaml.Event) -> yaml.Node:
        name = key.value
        other = next((k for k in _NOT_WITH_GRID if k in self.keys_seen), None) if name == "grid" else "grid"
        if (name == "grid" and other is not None) or (name in _NOT_WITH_GRID and "grid" in self.keys_seen):
            clash = other if name == "grid" else name
            raise self.fail(key, f"'grid' and '{clash}' cannot both be given; {_NOT_WITH_GRID[str(clash)]}")
        self.keys_seen.add(name)
        if name in self.listed:
            return self.take(key, event, self.listed.pop(name))
        read = getattr(self, f"read_{name}", None)
        return read(event) if read else self.node(event, 3)

    def take(self, key: yaml.ScalarNode, event: yaml.Event, listed: Listed) -> yaml.Node:
        """A section ``prescan`` read, where the parser confirms its key alone on its line at the top."""
        if not (
            key.start_mark.line == listed.line
            and key.start_mark.column == 0
            and isinstance(event, yaml.ScalarEvent)
            and event.value == ""
            and not event.style
            and event.implicit[0]
        ):
            raise Retry
        if key.value == "rooms":
            take_rooms(self, listed)
        self.taken[key.value] = listed
        return self.stub(yaml.SequenceStartEvent(None, None, True, key.start_mark, key.end_mark))

    def build(self, top: dict[str, Pair]) -> Apartment:
        if self.listed:
            raise Retry  # a section the parser did not confirm
        for key in REQUIRED_KEYS if "grid" not in top else ():
            if key not in top:
                raise self.error(f"{self.where}: missing key '{key}'; {_HOW_TO[key]}")
        pairs = None
        if self.grid is not None:
            dusty = self.grid_dust(self.grid, top["grid"][1])
            door_a, door_b = self.grid.door_a, self.grid.door_b
        elif "doors" in self.taken:
            door_a, door_b, pairs = door_arrays(self, self.taken["doors"])
            dusty = self.dusty()
        else:
            self.add_pending_doors()
            dusty = self.dusty()
            door_a, door_b = np.asarray(self.door_a, dtype=np.int64), np.asarray(self.door_b, dtype=np.int64)
        name = self.text(top["name"][1], "'name'") if "name" in top else Path(self.source).stem
        stay = self.flag(top["stay"][1], "stay") if "stay" in top else False
        clean = (
            clean_of(self, top["clean"][1], stay, len(self.rooms), door_a.size, len(dusty))
            if "clean" in top
            else "first"
        )
        slip = self.slip(top["slip"][1]) if "slip" in top else 0.0
        training, training_places = self.training(top["training"][1]) if "training" in top else ({}, {})
        positions: tuple[tuple[float, float], ...] | None
        if "positions" in self.taken:
            positions = positions_of(self, self.taken["positions"])
        else:
            positions = self.positions(*top["positions"]) if "positions" in top else None
        if self.grid is not None:
            positions = self.grid.positions
        rooms = self.rooms
        return Apartment(
            name=name,
            rooms=tuple(rooms),
            doors=pairs if pairs is not None else tuple(zip(door_a.tolist(), door_b.tolist())),
            dusty=tuple(dusty),
            stay=stay,
            clean=clean,
            slip=slip,
            training=MappingProxyType(training),
            training_places=MappingProxyType(training_places),
            positions=positions,
            source=self.source,
            digest=self.digest,
            path=self.path,
            warnings=tuple(reachability_warnings(rooms, np.stack([door_a, door_b], axis=1), dusty)),
            map=map_reference(top["map"][1], self.source, self.fail) if "map" in top else None,
        )

    # --- grid

    def read_grid(self, event: yaml.Event) -> yaml.Node:
        """The text map: a literal block of rows, read at once (see ``grid``)."""
        from dusty_cli.model.grid import CELLS_SAID, grid_rooms  # only a text map needs it

        node = self.value(event)
        if not isinstance(node, yaml.ScalarNode) or node.style != "|":
            raise self.fail(
                node,
                f"'grid' must be a block of rows after 'grid: |', one character per cell ({CELLS_SAID}), "
                f"not {kind(node)}",
            )
        text: str = node.value
        start = node.start_mark.line + 1  # the rows start on the line after the '|'

        def place_of(row: int, column: int) -> str:
            all_lines = lines(self.yaml_text)
            at = start + row
            written = all_lines[at] if at < len(all_lines) else ""
            cells = text.split("\n")[row] if row < text.count("\n") + 1 else ""
            indent = len(written) - len(cells) if written.endswith(cells) else len(written) - len(written.lstrip(" "))
            return f"{self.where}:{at + 1}:{indent + column + 1}"

        self.grid = grid_rooms(text, place_of)
        self.set_rooms(self.grid.rooms)
        return node

    def grid_dust(self, grid: GridRooms, node: yaml.Node) -> list[int]:
        """The rooms marked 'D', then those listed under 'dusty' (each once)."""
        dust: list[int] = grid.dust.tolist()
        listed = self.dusty() if self.dusty_nodes else []
        marked = set(dust)
        for item, room in zip(self.dusty_nodes, listed):
            if room in marked:
                raise self.fail(
                    item,
                    f"'{shown(self.rooms[room])}' is marked 'D' in 'grid' and listed under 'dusty'; give it once",
                )
        if not dust and not listed:
            raise self.fail(
                node, "'grid' marks no dusty room; mark at least one cell 'D' (or list rooms under 'dusty')"
            )
        return dust + listed

    # --- name and stay

    def read_name(self, event: yaml.Event) -> yaml.Node:
        node = self.value(event)
        self.text(node, "'name'")  # a list or a mapping is refused before its contents are read
        return node

    def read_stay(self, event: yaml.Event) -> yaml.Node:
        node = self.value(event)
        self.flag(node, "stay")
        return node

    def read_clean(self, event: yaml.Event) -> yaml.Node:
        node = self.value(event)
        clean_rule(self, node)
        return node

    # --- slip

    def read_slip(self, event: yaml.Event) -> yaml.Node:
        if isinstance(event, yaml.MappingStartEvent):
            return self.node(event, 1)  # room -> probability; deeper values stay stubs and are refused later
        node = self.value(event)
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
                    f"'{shown(self.rooms[room])}' is listed twice under 'slip' (first on line {lines[room]}); list it once",
                )
            lines[room] = line(key)
            per_room[room] = self.probability(value, f"'slip' of '{shown(self.rooms[room])}'")
        return tuple(per_room)

    def probability(self, node: yaml.Node, what: str) -> float:
        written = number(node)
        if isinstance(written, Surprise):
            raise self.fail(node, f"{what} is written {shown(node.value)}, {written.advice}")
        if isinstance(written, bool) or not isinstance(written, (int, float)) or not 0 <= written < 1:
            said = digits_shown(node.value) if is_numeric(written) else kind(node)
            raise self.fail(node, f"{what} must be a probability in [0, 1) (0: the floor never slips), not {said}")
        return float(written)

    # --- training

    def read_training(self, event: yaml.Event) -> yaml.Node:
        if not isinstance(event, yaml.MappingStartEvent):
            node = self.value(event)
            raise self.fail(node, f"'training' must be a mapping of keys to values, not {kind(node)}")
        node = self.stub(event)
        seen: dict[str, Pair] = {}
        while not isinstance(event := self.next(), yaml.MappingEndEvent):
            key = self.key(event, "'training'", SETTING_NAMES, seen)
            value = self.value(self.next())
            seen[key.value] = (key, value)
            self.setting(key.value, value)  # a list or a mapping is refused before its contents are read
            node.value.append((key, value))
        return node

    def training(self, node: yaml.Node) -> tuple[dict[str, Any], dict[str, str]]:
        """The section's values, each checked alone, and where each was written."""
        checked: dict[str, Any] = {}
        places: dict[str, str] = {}
        for key, value in node.value:
            places[key.value] = place(self.where, value)
            checked[key.value] = self.setting(key.value, value)
        return checked, places

    def setting(self, name: str, value: yaml.Node) -> Any:
        if value.tag == TAG + "null":
            raise self.fail(value, f"in 'training': {name} has no value; give {describe(name)} or remove the line")
        written = number(value)
        if isinstance(written, Surprise):
            raise self.fail(value, f"in 'training': {name} is written {shown(value.value)}, {written.advice}")
        try:
            return check_setting(name, written)
        except SettingsError:  # said with the value as written, not as Python read it
            said = digits_shown(value.value) if is_numeric(written) else kind(value)
            rule = describe(name)
            limit = maximum(name)
            if (
                limit
                and isinstance(written, (int, Digits))
                and not isinstance(written, bool)
                and _too_large(written, name)
            ):
                rule += f" and {limit}"
            raise self.fail(value, f"in 'training': {name} must be {rule}, not {said}") from None


def _too_large(written: int | Digits, name: str) -> bool:
    if isinstance(written, Digits):
        return not written.startswith("-")
    bound = upper_bound(name)
    return bound is not None and written >= bound


def reachability_warnings(rooms: list[str], doors: np.ndarray, dusty: list[int]) -> Iterator[str]:
    """Warn about rooms without doors and rooms from which no dusty room can be reached (``doors``: pairs)."""
    has_door = np.bincount(doors.ravel(), minlength=len(rooms)) > 0
    lonely = [rooms[i] for i in np.flatnonzero(~has_door).tolist()]
    if lonely:
        yield f"{quoted_names(lonely)} {'has' if len(lonely) == 1 else 'have'} no door; add doors or remove the room"
    part = labels(len(rooms), doors[:, 0], doors[:, 1])
    found = np.isin(part, part[np.asarray(dusty, dtype=np.int64)])
    stranded = [rooms[i] for i in np.flatnonzero(~found & has_door).tolist()]
    if stranded:
        yield f"no dusty room can be reached from {quoted_names(stranded)}; their routes say 'no path'"


def clean_rule(reader: ApartmentReader, node: yaml.Node) -> str:
    """The file's ``clean``: ``first`` or ``all``."""
    if not isinstance(node, yaml.ScalarNode) or node.value not in CLEAN_RULES:
        shown_value = f"'{shown(node.value)}'" if isinstance(node, yaml.ScalarNode) else kind(node)
        raise reader.fail(node, f"'clean' must be first or all, not {shown_value}")
    return str(node.value)


def clean_of(reader: ApartmentReader, node: yaml.Node, stay: bool, n_rooms: int, n_doors: int, k: int) -> str:
    """``clean: first`` or ``clean: all``, checked against the rest of the file (see ``model.tour``)."""
    rule = clean_rule(reader, node)
    if rule == "all" and stay:
        raise reader.fail(
            node, "'clean: all' and 'stay: true' do not go together (a tour ends once all is clean); remove one"
        )
    why = too_big(n_rooms, 2 * n_doors, k) if rule == "all" else None
    if why is not None:
        raise reader.fail(node, why)
    return rule
