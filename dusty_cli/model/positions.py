"""The positions section of an apartment file: each room's ``(x, y)``."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, TypeVar

import yaml

from dusty_cli.model.apartment_rooms import DoorsReader, quoted_names
from dusty_cli.model.limits import MAX_ROOMS
from dusty_cli.names import plural
from dusty_cli.reading.yamlread import PLAIN_DECIMAL, SHORT_LIST, TAG, Surprise, kind, line, number, shown

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

T = TypeVar("T")

Point = tuple[float, float]

MAX_COORDINATE = 1e12
"""The largest size of a coordinate of ``positions`` (any unit: a plan this large is in the wrong one)."""

MIN_SPREAD = 1e-12
"""The smallest spread (width or height) of a plan with positions of more than one point."""

CLOSEST = 1e-6
"""Two rooms must be at least this fraction of the plan's spread apart along x or along y."""


class PositionsReader(DoorsReader[T]):
    """Reads ``positions`` as nodes (with a short way for plain numbers) and checks them once the rooms are known."""

    def read_positions(self, event: yaml.Event) -> yaml.Node:
        """The section as nodes, like the generic reader builds them, with a short way for the usual
        ``room: [x, y]`` of plain decimal numbers (no tag resolution for them; a file of 100,000
        positions reads in a fraction of the time). ``positions`` checks it once the rooms are known."""
        if not isinstance(event, yaml.MappingStartEvent):
            return self.node(event, 3)
        node = self.stub(event)
        while not isinstance(event := self.next(), yaml.MappingEndEvent):
            key = self.node(event, 0)
            count = len(node.value)
            if self.rooms_read and len(self.rooms) <= count < MAX_ROOMS:  # refused at once, like ``node`` does,
                self.position_keys([k for k, _ in node.value] + [key])  # naming the room given twice, or unknown
            self.count_key(key, count)
            value = self.next()
            if not isinstance(value, yaml.SequenceStartEvent):
                node.value.append((key, self.node(value, 2)))
                continue
            pair = self.stub(value)
            item: Any
            while not isinstance(item := self.next(), yaml.SequenceEndEvent):
                if len(pair.value) >= SHORT_LIST:  # counted, not kept
                    if not isinstance(item, yaml.ScalarEvent):
                        self.skip()
                    pair.value.append(pair.value[-1])
                elif item.__class__ is yaml.ScalarEvent and item.implicit[0] and PLAIN_DECIMAL.match(item.value):
                    tag = TAG + ("int" if item.value.lstrip("-").isdigit() else "float")
                    start: Any = item.start_mark  # (PyYAML's stubs type marks as optional)
                    end: Any = item.end_mark
                    pair.value.append(yaml.ScalarNode(tag, item.value, start, end, None))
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
                    f"'{shown(self.rooms[room])}' has two positions (first on line {lines[room]}); give it one",
                )
            lines[room] = line(name_node)
        return lines

    def positions(self, key: yaml.Node, node: yaml.Node) -> tuple[Point, ...] | None:
        """Each room's ``(x, y)`` in room order: every room listed, or none (``{}``), each on its own point.

        The section is read as nodes (``node``, built by ``read_positions``), after the rooms are known.
        """
        rooms = self.rooms
        if not isinstance(node, yaml.MappingNode):
            raise self.fail(
                node,
                "'positions' must be a mapping of rooms to [x, y], like positions: {hallway: [0, 0]}, "
                f"not {kind(node)}",
            )
        if not node.value:
            return None
        places: dict[int, Point] = {}
        lines = self.position_keys([name_node for name_node, _ in node.value])
        taken: dict[Point, int] = {}
        for name_node, value in node.value:
            room = self.index.get(self.text(name_node, "a room name", room=True))
            if room is None:
                room = self.room(name_node, "'positions'")
            where = self.point(rooms[room], value)
            if where in taken:
                other = taken[where]
                raise self.fail(
                    value,
                    f"'{shown(rooms[room])}' is on the same point as '{shown(rooms[other])}' "
                    f"(line {lines[other]}); give each room its own position",
                )
            taken[where] = room
            places[room] = where
        if len(places) < len(rooms):
            missing = [rooms[i] for i in range(len(rooms)) if i not in places]
            raise self.fail(
                key,
                f"'positions' gives no position for {quoted_names(missing, 3)}; list every room or remove 'positions'",
            )
        spread = _spread(list(places.values()))
        if 0 < spread < MIN_SPREAD:
            raise self.fail(
                node,
                f"the positions span only {spread:.3g}, less than 1e-12; write them in a smaller unit "
                "(any unit will do)",
            )
        close = too_close(list(places.values()))
        if close is not None:
            order = list(places)
            first, second, spread = order[close[0]], order[close[1]], close[2]
            value = node.value[close[1]][1]
            gap = max(abs(places[first][0] - places[second][0]), abs(places[first][1] - places[second][1]))
            raise self.fail(
                value,
                f"'{shown(rooms[second])}' is {gap:.3g} from '{shown(rooms[first])}' (line {lines[first]}), closer "
                f"than a millionth of the plan's size ({spread:.3g}); move them apart or remove 'positions'",
            )
        return tuple(places[i] for i in range(len(rooms)))

    def point(self, name: str, value: yaml.Node) -> Point:
        """One room's ``[x, y]``: two finite numbers."""
        pair = value.value if isinstance(value, yaml.SequenceNode) else None
        if pair is None or len(pair) != 2:
            said = f"a list of {plural(len(pair), 'item')}" if pair is not None else kind(value)
            raise self.fail(value, f"the position of '{shown(name)}' must be [x, y], two numbers, not {said}")
        point = []
        for item in pair:
            written = number(item)
            if isinstance(written, Surprise):
                raise self.fail(
                    item, f"the position of '{shown(name)}' is written {shown(item.value)}, {written.advice}"
                )
            if isinstance(written, (int, float)) and not isinstance(written, bool):
                try:
                    written = float(written)
                except OverflowError:
                    written = math.inf
            if not isinstance(written, float) or not math.isfinite(written):
                raise self.fail(
                    item, f"the position of '{shown(name)}' must be two finite numbers [x, y]; {kind(item)} is not one"
                )
            if abs(written) > MAX_COORDINATE:
                raise self.fail(
                    item,
                    f"the position of '{shown(name)}' holds {shown(item.value)}, more than 1e12 from 0; "
                    "write the positions in a larger unit (any unit will do)",
                )
            point.append(written + 0.0)  # -0.0 is the point 0.0
        return (point[0], point[1])


def _spread(points: list[Point]) -> float:
    xs, ys = [x for x, _ in points], [y for _, y in points]
    return max(max(xs) - min(xs), max(ys) - min(ys))


def too_close(points: list[Point] | NDArray[np.float64]) -> tuple[int, int, float] | None:
    """Two points (by index, the second listed later) closer than ``CLOSEST`` times the spread along both x
    and y, with the spread (the larger of the width and the height), or None. Linear memory, n log n time:
    the points are put in square cells of that size; two in one cell are too close, else each cell's
    neighbours are looked up in the sorted cells. ``points``: a list of ``(x, y)`` or an array of n rows of two."""
    import numpy as np

    if len(points) < 2:
        return None
    xy = np.asarray(points, dtype=np.float64)
    low = xy.min(axis=0)
    spread = float((xy.max(axis=0) - low).max())
    side = CLOSEST * spread
    cells = np.floor((xy - low) / side).astype(np.int64)  # at most 1e6 + 1 along each axis
    keys = (cells[:, 0] << 21) | cells[:, 1]
    order = np.argsort(keys, kind="stable")
    ranked = keys[order]
    pairs: list[tuple[int, int]] = []
    same = np.flatnonzero(ranked[1:] == ranked[:-1])
    if same.size:
        pairs.append((int(order[same[0]]), int(order[same[0] + 1])))
    for dx, dy in ((0, 1), (1, -1), (1, 0), (1, 1)):
        wanted = ((cells[:, 0] + dx) << 21) | (cells[:, 1] + dy)
        at = np.minimum(np.searchsorted(ranked, wanted), len(ranked) - 1)
        found = np.flatnonzero(ranked[at] == wanted)
        other = order[at[found]]
        gap = np.abs(xy[found] - xy[other]).max(axis=1)
        near = np.flatnonzero(gap < side)
        if near.size:
            pairs.append((int(found[near[0]]), int(other[near[0]])))
    if not pairs:
        return None
    first, second = min((min(a, b), max(a, b)) for a, b in pairs)
    return first, second, spread
