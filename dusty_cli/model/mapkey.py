"""The apartment file's ``map:`` key: the map an imported apartment was made from (``dusty import``).

``map: PATH`` or ``map: {file: PATH, mode: rooms|cells, door_width: M, cells: SIZE, resolution: M}``;
PATH is relative to the apartment file. Only the reference is read here: the map itself is read
when a drawing or ``dusty show`` needs its shapes or areas.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from dusty_cli.errors import DustyError
from dusty_cli.names import suggestion
from dusty_cli.reading.yamlread import EventReader

if TYPE_CHECKING:
    from dusty_cli.maps.reference import MapReference

_DECIMAL = re.compile(r"[0-9]+(?:\.[0-9]*)?(?:[eE][-+]?[0-9]+)?|\.[0-9]+(?:[eE][-+]?[0-9]+)?")

Fail = Callable[[yaml.Node, str], DustyError]


def map_reference(node: yaml.Node, source: str, fail: Fail) -> MapReference:
    """The ``map:`` value ``node`` of the apartment file ``source``; ``fail`` makes an error at a node."""
    from dusty_cli.maps.reference import MAP_KEYS, MAP_MODES, MapReference  # only a file with a map needs it

    if isinstance(node, yaml.ScalarNode):
        return MapReference(_file(node, fail), _beside(source, node.value))
    if not isinstance(node, yaml.MappingNode):
        raise fail(node, "'map' must be the map's path, or a mapping like map: {file: flat.json, mode: rooms}")
    values: dict[str, yaml.Node] = {}
    for key, value in node.value:
        name = key.value if isinstance(key, yaml.ScalarNode) else ""
        if name not in MAP_KEYS:
            raise fail(key, f"unknown key '{name}' in 'map'; {suggestion(name, MAP_KEYS, noun='keys', limit=5)}")
        if name in values:
            raise fail(key, f"'{name}' is given twice in 'map'; keep one")
        values[name] = value
    if "file" not in values:
        raise fail(node, "'map' needs 'file', the map's path relative to the apartment file")
    file = _file(values["file"], fail)
    mode = values["mode"].value if "mode" in values and isinstance(values["mode"], yaml.ScalarNode) else "rooms"
    if mode not in MAP_MODES:
        raise fail(values["mode"], f"'mode' in 'map' must be rooms or cells, not {mode!r}")
    door_width = _metres(values, "door_width", fail, 0.6)
    cells = _metres(values, "cells", fail, None)
    if (mode == "cells") != (cells is not None):
        raise fail(node, "'map' gives 'cells' (the square's size) exactly with mode: cells")
    resolution = _metres(values, "resolution", fail, None)
    return MapReference(file, _beside(source, file), mode, door_width or 0.6, cells, resolution)


def _file(node: yaml.Node, fail: Fail) -> str:
    if not isinstance(node, yaml.ScalarNode) or node.tag.endswith(":null") or not str(node.value).strip():
        raise fail(node, "'map' names no file; give the map's path relative to the apartment file")
    if "\0" in node.value:
        raise fail(node, "the map's path holds a NUL character; give a file name")
    return str(node.value)


def _beside(source: str, file: str) -> str:
    """``file`` (relative to the apartment file ``source``) from the current directory."""
    if os.path.isabs(file) or source.startswith("<"):
        return file
    return str(Path(source).parent / file)


def _metres(values: dict[str, yaml.Node], key: str, fail: Fail, default: float | None) -> float | None:
    if key not in values:
        return default
    node = values[key]
    text = node.value if isinstance(node, yaml.ScalarNode) else ""
    if (
        not isinstance(text, str)
        or not _DECIMAL.fullmatch(text)
        or not (0 < float(text) <= 100 and math.isfinite(float(text)))
    ):
        raise fail(node, f"'{key}' in 'map' must be a positive number of metres (at most 100)")
    return float(text)


class MapSection:
    """Mixed into the apartment reader: ``read_map`` reads the ``map:`` section as it streams by."""

    def read_map(self, event: yaml.Event) -> yaml.Node:
        assert isinstance(self, EventReader)
        return read_map_section(self, event)


def read_map_section(reader: EventReader[Any], event: yaml.Event) -> yaml.Node:
    """A scalar, or a mapping of at most ``len(MAP_KEYS)`` scalar keys and values; anything else is refused at
    its first event. ``reader`` is the apartment reader (its ``next``, ``scalar``, ``stub``, ``skip``, ``fail``)."""
    from dusty_cli.maps.reference import MAP_KEYS

    if isinstance(event, yaml.ScalarEvent):
        node: yaml.Node = reader.scalar(event)
        return node
    node = reader.stub(event)
    if not isinstance(event, yaml.MappingStartEvent):
        reader.skip()
        raise reader.fail(node, "'map' must be the map's path, or a mapping like map: {file: flat.json, mode: rooms}")
    while not isinstance(event := reader.next(), yaml.MappingEndEvent):
        if not isinstance(event, yaml.ScalarEvent) or len(node.value) >= len(MAP_KEYS):
            key = reader.scalar(event) if isinstance(event, yaml.ScalarEvent) else reader.stub(event)
            raise reader.fail(key, f"'map' holds the keys {', '.join(MAP_KEYS)}, each once, with plain values")
        key = reader.scalar(event)
        value_event = reader.next()
        if not isinstance(value_event, yaml.ScalarEvent):
            raise reader.fail(
                reader.stub(value_event), f"'{key.value}' in 'map' must be a plain value, not a list or a mapping"
            )
        node.value.append((key, reader.scalar(value_event)))
    return node
