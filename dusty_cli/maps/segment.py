"""Finding rooms in free space that has none: a distance transform and a watershed on it.

1. Obstacles inside the floor up to ``HOLE_AREA`` (furniture, a bin) are filled, so
   they do not split a room; the distance of every free pixel to the nearest wall is computed
   (``scipy.ndimage.distance_transform_edt``).
2. Seeds: the floor is flooded from its widest places down, half a pixel of distance at a time.
   Where two parts that are each at least ``CORE_AREA`` large meet at a narrowing (a door, an
   opening) at most ``NARROWING`` times as wide as each part's widest place, both become seeds of
   their own rooms; other parts join the part they meet.
3. A compact watershed (``skimage.segmentation.watershed``) on the negated distance grows the
   seeds over all the free pixels.
4. A room smaller than the minimum room area (``MIN_ROOM_AREA``), or one that touches no other
   room along at least the door width, joins the neighbour it touches along the longest contact,
   smallest first, until none is left; so every room has a door when the floor is connected.
"""

from __future__ import annotations

import numpy as np

from dusty_cli.maps.contacts import contacts
from dusty_cli.maps.needs import ndimage, skimage

HOLE_AREA = 1.0
"""m²: obstacles inside the floor up to this size (a table, a bin) are ignored when finding rooms (their pixels
stay walls)."""
CORE_AREA = 0.05
"""m²: a part of the floor this large, wider than the narrowing where it meets another, is a room's seed."""
MIN_ROOM_AREA = 1.5
"""m²: a smaller room found joins its neighbour (a small WC is about this size)."""
COMPACTNESS = 0.01
"""The watershed's compactness: a little, so that rooms in open spaces are split by straight lines."""
STEP = 0.5
"""Pixels of distance per flooding level."""
NARROWING = 0.9
"""A narrowing splits two parts when it is at most this fraction of each part's widest place (its distance
to the walls), so a corridor's bulges at its doors do not split it."""


def find_rooms(free: np.ndarray, resolution: float, door_width: float) -> np.ndarray:
    """Labels 1..k of the rooms of ``free`` (one connected floor), numbered in reading order of their
    first pixel (top to bottom, left to right); 0 off the floor."""
    ndi = ndimage()
    segmentation = skimage("segmentation")
    pixel = resolution * resolution
    filled = fill_holes(free, HOLE_AREA / pixel, ndi)
    distance = ndi.distance_transform_edt(filled)
    seeds = _seeds(distance, CORE_AREA / pixel, ndi)
    labels = segmentation.watershed(-distance, seeds, mask=free, compactness=COMPACTNESS)
    labels = _merge(labels, MIN_ROOM_AREA / pixel, door_width / resolution)
    return in_reading_order(labels)


def fill_holes(free: np.ndarray, largest: float, ndi: object) -> np.ndarray:
    """``free`` with every enclosed non-free part of at most ``largest`` pixels made free."""
    holes, count = ndi.label(~free)  # type: ignore[attr-defined]
    if not count:
        return free
    sizes = np.bincount(holes.ravel(), minlength=count + 1)
    border = np.unique(np.concatenate([holes[0], holes[-1], holes[:, 0], holes[:, -1]]))
    small = sizes <= largest
    small[0] = False
    small[border] = False
    filled: np.ndarray = free | small[holes]
    return filled


def _seeds(distance: np.ndarray, core: float, ndi: object) -> np.ndarray:
    """Seed labels: the parts of the floor that stay apart while it is flooded from its widest places down.

    A seed is known by one pixel of it (its widest point), so which part of a level holds it is one
    lookup; a seed that stops growing is painted as the part it was one level up."""
    seeds = np.zeros(distance.shape, dtype=np.int32)
    where: list[int] = []  # each seed's pixel (a flat index), -1 once it is dropped
    growing: list[bool] = []
    area: list[int] = []
    previous = np.zeros(distance.shape, dtype=np.int32)
    level = float(distance.max()) - STEP
    while level > 0:
        parts, count = ndi.label(distance > level)  # type: ignore[attr-defined]
        sizes = np.bincount(parts.ravel(), minlength=count + 1)
        holding: dict[int, list[int]] = {}
        for seed, pixel in enumerate(where):
            if pixel >= 0 and growing[seed]:
                holding.setdefault(int(parts.flat[pixel]), []).append(seed)
            elif pixel >= 0:
                holding.setdefault(int(parts.flat[pixel]), [])
                holding[int(parts.flat[pixel])].append(seed)
        new = [part for part in range(1, count + 1) if part not in holding]
        if new:
            for part, (row, column) in zip(new, ndi.maximum_position(distance, parts, new)):  # type: ignore[attr-defined]
                holding[part] = [len(where)]
                where.append(int(row) * distance.shape[1] + int(column))
                growing.append(True)
                area.append(0)
        for part, found in holding.items():
            active = [s for s in found if growing[s]]
            if not active:
                continue
            frozen = len(found) - len(active)
            large = [s for s in active if area[s] >= core and level <= NARROWING * distance.flat[where[s]]]
            if len(large) + frozen >= 2 or (frozen and not large):
                for s in large:  # a narrowing: the large parts become rooms' seeds, as they were one level up
                    growing[s] = False
                    seeds[previous == previous.flat[where[s]]] = s + 1
                for s in active:
                    if s not in large:
                        where[s] = -1
            else:
                keep = large[0] if large else max(active, key=lambda s: (area[s], -s))
                for s in active:
                    if s != keep:
                        where[s] = -1
                area[keep] = int(sizes[part])
        previous = parts
        level -= STEP
    for seed, pixel in enumerate(where):
        if pixel >= 0 and growing[seed]:
            seeds[previous == previous.flat[pixel]] = seed + 1
    return seeds


def _merge(labels: np.ndarray, min_area: float, door_edges: float) -> np.ndarray:
    """Small rooms and rooms without a door join the neighbour they touch most, smallest first."""
    top = int(labels.max(initial=0))
    area = np.bincount(labels.ravel(), minlength=top + 1).astype(np.int64)
    touch: dict[int, dict[int, int]] = {i: {} for i in range(1, top + 1)}
    found = contacts(labels)
    for (a, b), edges in zip(found.pairs.tolist(), found.edges.tolist()):
        touch[a][b] = edges
        touch[b][a] = edges
    into = np.arange(top + 1)
    while True:
        candidates = [
            (0 if area[i] < min_area else 1, int(area[i]), i)
            for i, near in touch.items()
            if near and (area[i] < min_area or max(near.values()) < door_edges)
        ]
        if not candidates:
            break
        _, _, room = min(candidates)
        near = touch.pop(room)
        target = max(near, key=lambda other: (near[other], -other))
        into[into == room] = target
        area[target] += area[room]
        for other, edges in near.items():
            del touch[other][room]
            if other != target:
                touch[target][other] = touch[target].get(other, 0) + edges
                touch[other][target] = touch[other].get(target, 0) + edges
    merged: np.ndarray = into[labels]
    return merged


def in_reading_order(labels: np.ndarray) -> np.ndarray:
    """The same rooms numbered 1..k by their first pixel in reading order."""
    flat = labels.ravel()
    present = np.flatnonzero(flat)
    values = flat[present]
    unique, first = np.unique(values, return_index=True)
    order = unique[np.argsort(first, kind="stable")]
    renumber = np.zeros(int(labels.max(initial=0)) + 1, dtype=np.int32)
    renumber[order] = np.arange(1, len(order) + 1, dtype=np.int32)
    ordered: np.ndarray = renumber[labels]
    return ordered
