"""Finding rooms in free space that has none: a distance transform and a watershed on it.

1. Obstacles inside the floor smaller than ``HOLE_AREA`` (furniture legs, a bin) are filled, so
   they do not split a room; the distance of every free pixel to the nearest wall is computed
   (``scipy.ndimage.distance_transform_edt``).
2. Seeds: the floor is flooded from its widest places down, half a pixel of distance at a time.
   Where two parts that are each at least ``CORE_AREA`` large meet at a narrowing (a door, an
   opening), both become seeds of their own rooms; smaller parts join the part they meet.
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

HOLE_AREA = 0.5
"""m²: obstacles inside the floor up to this size are ignored when finding rooms (their pixels stay walls)."""
CORE_AREA = 0.05
"""m²: a part of the floor this large, wider than the narrowing where it meets another, is a room's seed."""
MIN_ROOM_AREA = 1.0
"""m²: a smaller room found joins its neighbour."""
COMPACTNESS = 0.01
"""The watershed's compactness: a little, so that rooms in open spaces are split by straight lines."""
STEP = 0.5
"""Pixels of distance per flooding level."""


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
    """Seed labels: the parts of the floor that stay apart while it is flooded from its widest places down."""
    seeds = np.zeros(distance.shape, dtype=np.int32)
    active: dict[int, bool] = {}
    following = 1
    level = float(distance.max()) - STEP
    while level > 0:
        parts, count = ndi.label(distance > level)  # type: ignore[attr-defined]
        if count:
            seeded = seeds > 0
            inside: dict[int, list[int]] = {}
            if seeded.any():
                pairs = np.unique(np.stack([parts[seeded], seeds[seeded]], axis=1), axis=0)
                for part, seed in pairs.tolist():
                    inside.setdefault(part, []).append(seed)
            areas = np.bincount(seeds.ravel(), minlength=following)
            for part in range(1, count + 1):
                found = inside.get(part, [])
                if not found:
                    seeds[parts == part] = following
                    active[following] = True
                    following += 1
                    continue
                growing = [s for s in found if active[s]]
                frozen = [s for s in found if not active[s]]
                large = [s for s in growing if areas[s] >= core]
                small = [s for s in growing if areas[s] < core]
                if len(large) + len(frozen) >= 2 or (frozen and not large):
                    for s in large:
                        active[s] = False
                    for s in small:
                        seeds[seeds == s] = 0
                        del active[s]
                else:
                    keep = large[0] if large else small[0]
                    for s in small:
                        if s != keep:
                            seeds[seeds == s] = 0
                            del active[s]
                    seeds[parts == part] = keep
        level -= STEP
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
