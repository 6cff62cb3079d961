"""The apartment file's sections, read on ``yamlread.EventReader``: YAML events -> a checked ``Apartment``.

Rooms, doors and dusty are read in ``apartment_rooms``, positions in ``positions``; this
module reads the rest (name, stay, slip, training), checks what needs every section
(``build``) and warns about rooms without doors or without a way to dust.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml

from dusty_cli.errors import SettingsError
from dusty_cli.model.apartment import Apartment
from dusty_cli.model.apartment_rooms import quoted_names
from dusty_cli.model.graph import adjacency, reached
from dusty_cli.model.mapkey import MapSection, map_reference
from dusty_cli.model.positions import PositionsReader
from dusty_cli.model.settings import SETTING_NAMES, check_setting, describe, maximum, upper_bound
from dusty_cli.reading.yamlread import (
    TAG,
    Digits,
    Pair,
    Surprise,
    digits_shown,
    is_numeric,
    kind,
    line,
    number,
    place,
    shown,
)

TOP_KEYS = ("name", "rooms", "doors", "dusty", "stay", "slip", "training", "positions", "map")
"""The keys of an apartment file."""
REQUIRED_KEYS = ("rooms", "doors", "dusty")
"""The keys every apartment file has."""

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

    def __init__(self, source: str, digest: str, path: str | None = None) -> None:
        super().__init__(source)
        self.digest = digest
        self.path = path

    def section(self, key: yaml.ScalarNode, event: yaml.Event) -> yaml.Node:
        read = getattr(self, f"read_{key.value}", None)
        return read(event) if read else self.node(event, 3)

    def build(self, top: dict[str, Pair]) -> Apartment:
        for key in REQUIRED_KEYS:
            if key not in top:
                raise self.error(f"{self.where}: missing key '{key}'; {_HOW_TO[key]}")
        self.add_pending_doors()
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
            warnings=tuple(reachability_warnings(rooms, doors, dusty)),
            map=map_reference(top["map"][1], self.source, self.fail) if "map" in top else None,
        )

    # --- name and stay

    def read_name(self, event: yaml.Event) -> yaml.Node:
        node = self.value(event)
        self.text(node, "'name'")  # a list or a mapping is refused before its contents are read
        return node

    def read_stay(self, event: yaml.Event) -> yaml.Node:
        node = self.value(event)
        self.flag(node, "stay")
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


def reachability_warnings(rooms: list[str], doors: list[tuple[int, int]], dusty: list[int]) -> Iterator[str]:
    """Warn about rooms without doors and rooms from which no dusty room can be reached."""
    n = len(rooms)
    indptr, targets = adjacency(n, doors)
    lonely = [rooms[i] for i in range(n) if indptr[i] == indptr[i + 1]]
    if lonely:
        yield f"{quoted_names(lonely)} {'has' if len(lonely) == 1 else 'have'} no door; add doors or remove the room"
    found = reached(indptr, targets, dusty)
    stranded = [rooms[i] for i in range(n) if not found[i] and indptr[i] != indptr[i + 1]]
    if stranded:
        yield f"no dusty room can be reached from {quoted_names(stranded)}; their routes say 'no path'"
