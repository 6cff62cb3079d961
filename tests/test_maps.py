"""dusty import on real maps: every map of tests/maps in both modes, checked against the map's own pixels.

The expectations are computed here from the map files themselves (plain JSON and PGM reading, a
flood fill, counting touching pixel edges), not with dusty's maps package. The maps are the copies
in ``tests/maps`` (see its README for their sources and licence), or those where ``DUSTY_MAPS``
points; without the maps extra these tests skip.
"""

from __future__ import annotations

import json
import os
from collections import deque
from pathlib import Path

import pytest

pytest.importorskip("scipy")
pytest.importorskip("skimage")

from dusty_cli.errors import UsageError
from dusty_cli.model.apartment import load_apartment
from dusty_cli.run.importmap import import_map
from dusty_cli.text.importmap import import_json

MAPS = Path(os.environ.get("DUSTY_MAPS") or Path(__file__).resolve().parent / "maps")
if not MAPS.is_dir():
    pytest.skip(f"no maps at {MAPS}", allow_module_level=True)

VALETUDO = sorted((MAPS / "valetudo").glob("*.json"))
ROS = sorted(MAPS.glob("ros/*/*.yaml"))
EVERY_MAP = VALETUDO + ROS
SEGMENTED = [p for p in VALETUDO if any(layer["type"] == "segment" for layer in json.loads(p.read_text())["layers"])]
UNSEGMENTED = [p for p in EVERY_MAP if p not in SEGMENTED]
DOOR = 0.6


# ----------------------------------------------------------------------------
# The maps read independently


def valetudo_layers(path: Path) -> tuple[float, list[tuple[str, dict, set[tuple[int, int]]]]]:
    """pixelSize (cm) and each layer's type, metadata and set of (x, y) pixels."""
    document = json.loads(path.read_text(encoding="utf-8"))
    layers = []
    for layer in document["layers"]:
        values = layer["compressedPixels"]
        pixels = set()
        for i in range(0, len(values), 3):
            x, y, count = values[i : i + 3]
            pixels.update((x + k, y) for k in range(count))
        layers.append((layer["type"], layer.get("metaData", {}), pixels))
    return document["pixelSize"], layers


def ros_free(path: Path) -> tuple[float, tuple[float, float], int, set[tuple[int, int]]]:
    """A trinary map_server map's resolution, origin, height and free pixels (column, row from the top)."""
    meta = {}
    for line in path.read_text().splitlines():
        key, _, value = line.partition(":")
        meta[key.strip()] = value.strip()
    data = (path.parent / meta["image"]).read_bytes()
    header = b"\n".join(line for line in data.split(b"\n", 4)[:4] if not line.startswith(b"#"))
    magic, width, height, _top = header.split()[:4]
    assert magic == b"P5"
    pixels = data[len(data) - int(width) * int(height) :]
    width, height = int(width), int(height)
    free_thresh = float(meta["free_thresh"])
    free = {
        (i % width, i // width) for i, value in enumerate(pixels[: width * height]) if (255 - value) / 255 < free_thresh
    }
    origin = tuple(float(v) for v in meta["origin"].strip("[]").split(",")[:2])
    return float(meta["resolution"]), origin, height, free


def largest_area(free: set[tuple[int, int]]) -> set[tuple[int, int]]:
    """The largest 4-connected part of ``free``."""
    left, best = set(free), set()
    while left:
        start = min(left)
        part, todo = {start}, deque([start])
        left.discard(start)
        while todo:
            x, y = todo.popleft()
            for near in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                if near in left:
                    left.discard(near)
                    part.add(near)
                    todo.append(near)
        if len(part) > len(best):
            best = part
    return best


def touching_edges(a: set[tuple[int, int]], b: set[tuple[int, int]]) -> int:
    """Pixel edges between a pixel of ``a`` and a pixel of ``b`` (left, right, above, below)."""
    return (
        sum((x + 1, y) in b for x, y in a)
        + sum((x - 1, y) in b for x, y in a)
        + sum((x, y + 1) in b for x, y in a)
        + sum((x, y - 1) in b for x, y in a)
    )


def room_pixels(report: dict) -> dict[str, set[tuple[int, int]]]:
    """Each room's pixels from the --json runs (x, y, count going in +x)."""
    out = {}
    for room in report["rooms"]:
        pixels = set()
        for x, y, count in room["pixels"]:
            assert count >= 1
            pixels.update((x + k, y) for k in range(count))
        assert len(pixels) == sum(c for _, _, c in room["pixels"]), f"runs of {room['name']} overlap"
        out[room["name"]] = pixels
    return out


def imported(path: Path, tmp_path: Path, *extra, cells: float | None = None, **options) -> tuple[dict, object]:
    """Import ``path`` (dust in its first room), write the apartment, load it back; the --json report and it."""
    out = tmp_path / (path.stem + (".cells" if cells else "") + ".yaml")
    report = import_map(path, out=out, dust=[first_room(path, cells)], cells=cells, **options)
    return import_json(report), load_apartment(out)


def first_room(path: Path, cells: float | None = None) -> str:
    """The map's first room, from the message that asks for the dust (it lists the rooms)."""
    with pytest.raises(UsageError) as asked:
        import_map(path, cells=cells)
    return str(asked.value).split("the rooms are '", 1)[1].split("'", 1)[0]


# ----------------------------------------------------------------------------
# Every map, both modes


@pytest.mark.parametrize("path", EVERY_MAP, ids=lambda p: p.name)
def test_every_map_imports_in_rooms_mode_into_an_apartment_that_loads(path, tmp_path):
    report, apartment = imported(path, tmp_path)
    names = [room["name"] for room in report["rooms"]]
    assert list(apartment.rooms) == names
    assert len(apartment.dusty) == 1 and names[apartment.dusty[0]] == names[0]
    assert apartment.positions is not None and len(apartment.positions) == len(names)
    text = (tmp_path / (path.stem + ".yaml")).read_text(encoding="utf-8")
    assert "\nmap:\n  file: " in text and "  mode: rooms\n" in text
    file = text.split("\nmap:\n  file: ", 1)[1].split("\n", 1)[0].strip('"')
    assert (tmp_path / file).resolve() == path.resolve()  # the map's path, relative to the apartment file
    assert "pixels the robot cannot reach from the largest free area were dropped" in text
    assert report["map"]["pixel_size"] == pytest.approx(0.05)
    for room, (x, y) in zip(report["rooms"], apartment.positions):
        assert room["centre"] == [x, y]
        assert room["area"] == pytest.approx(sum(c for _, _, c in room["pixels"]) * 0.05**2)


@pytest.mark.parametrize("path", EVERY_MAP, ids=lambda p: p.name)
def test_every_map_imports_in_cells_mode_as_a_grid_of_squares(path, tmp_path):
    report, apartment = imported(path, tmp_path, cells=0.25)
    cells = {}
    for name, (column, row) in zip(apartment.rooms, apartment.positions):
        assert column == int(column) and row == int(row)
        assert name == f"r{int(row) + 1}c{int(column) + 1}"
        cells[name] = (int(column), int(row))
    for a, b in apartment.doors:
        (ca, ra), (cb, rb) = cells[apartment.rooms[a]], cells[apartment.rooms[b]]
        assert abs(ca - cb) + abs(ra - rb) == 1  # four neighbours only
    pixels = room_pixels(report)
    for room in report["rooms"]:  # each square holds its own pixels: 5 x 5 of 5 cm at most, at least half of them
        assert 13 <= len(pixels[room["name"]]) <= 25
    assert report["map"]["mode"] == "cells" and report["map"]["cell_size"] == 0.25
    assert _connected(len(apartment.rooms), apartment.doors)


def _connected(n: int, doors) -> bool:
    near: dict[int, list[int]] = {i: [] for i in range(n)}
    for a, b in doors:
        near[a].append(b)
        near[b].append(a)
    seen, todo = {0}, [0]
    while todo:
        for other in near[todo.pop()]:
            if other not in seen:
                seen.add(other)
                todo.append(other)
    return len(seen) == n


# ----------------------------------------------------------------------------
# Segmented maps: the rooms are the segments


def expected_names(layers) -> list[str]:
    """The naming rule, written out: trimmed names; none is 'room ID'; a repeat gets ' 2', ' 3', …"""
    out: list[str] = []
    segments = sorted((m for kind, m, _ in layers if kind == "segment"), key=lambda m: int(m["segmentId"]))
    for meta in segments:
        base = (meta.get("name") or "").strip() or f"room {meta['segmentId']}"
        name, k = base, 1
        while name.casefold() in {o.casefold() for o in out}:
            k += 1
            name = f"{base} {k}"
        out.append(name)
    return out


@pytest.mark.parametrize("path", SEGMENTED, ids=lambda p: p.name)
def test_a_segmented_map_s_rooms_are_exactly_its_segments(path, tmp_path):
    report, apartment = imported(path, tmp_path)
    size, layers = valetudo_layers(path)
    segments = sorted(
        ((m, pixels) for kind, m, pixels in layers if kind == "segment"), key=lambda s: int(s[0]["segmentId"])
    )
    assert [room["name"] for room in report["rooms"]] == expected_names(layers)
    assert report["map"]["mode"] == "segments"
    found = room_pixels(report)
    for room, (meta, pixels) in zip(report["rooms"], segments):
        row = len({x for x, _ in pixels})  # one pixel row of the segment
        assert abs(room["area"] - meta["area"] / 10_000) <= row * (size / 100) ** 2
        assert found[room["name"]] == pixels
    # doors: exactly the pairs of segments touching along at least the door width
    expected = set()
    for i in range(len(segments)):
        for j in range(i + 1, len(segments)):
            if touching_edges(segments[i][1], segments[j][1]) * size / 100 >= DOOR - 1e-9:
                expected.add(frozenset((report["rooms"][i]["name"], report["rooms"][j]["name"])))
    rooms = apartment.rooms
    assert {frozenset((rooms[a], rooms[b])) for a, b in apartment.doors} == expected
    for room in report["rooms"]:
        for door in room["doors"]:
            other = found[door["to"]]
            assert door["width"] == pytest.approx(touching_edges(found[room["name"]], other) * size / 100)


def test_the_named_flat_keeps_its_owner_s_names():
    path = MAPS / "valetudo" / "z10_1056_paths.json"
    report = import_json(import_map(path, dust=["Küche"]))
    assert [r["name"] for r in report["rooms"]] == [
        "Bad",
        "Schlafzimmer",
        "Küche",
        "Flur",
        "Wohnzimmer",
        "Essbereich",
        "Schreibtisch",
    ]
    partly = import_json(import_map(MAPS / "valetudo" / "d9_1058_with_custom_named_segments.json", dust=["bad"]))
    assert [r["name"] for r in partly["rooms"]] == ["room 1", "Bad", "Flur", "room 4", "room 5", "room 6"]


# ----------------------------------------------------------------------------
# Maps without rooms: rooms found in the free space


def free_pixels(path: Path) -> set[tuple[int, int]]:
    if path.suffix == ".json":
        _, layers = valetudo_layers(path)
        return set().union(*(pixels for kind, _, pixels in layers if kind in ("floor", "segment")))
    return ros_free(path)[3]


@pytest.mark.parametrize("path", UNSEGMENTED, ids=lambda p: p.name)
def test_found_rooms_cover_the_reachable_floor_never_overlap_and_are_joined_by_doors(path, tmp_path):
    report, apartment = imported(path, tmp_path)
    assert report["map"]["mode"] == "found"
    reachable = largest_area(free_pixels(path))
    found = room_pixels(report)
    union: set[tuple[int, int]] = set()
    for pixels in found.values():
        assert not union & pixels  # never overlapping
        union |= pixels
    assert union == reachable
    assert report["map"]["dropped_pixels"] == len(free_pixels(path)) - len(reachable)
    assert _connected(len(apartment.rooms), apartment.doors)
    for room in report["rooms"]:
        assert room["area"] >= 1.0 or len(report["rooms"]) == 1  # the documented minimum room area


# ----------------------------------------------------------------------------
# Joined segments, found again


def joined(path: Path, tmp_path: Path) -> Path:
    """The map with its segments joined into one floor layer (no rooms left)."""
    document = json.loads(path.read_text(encoding="utf-8"))
    runs = []
    for layer in document["layers"]:
        if layer["type"] in ("segment", "floor"):
            runs.extend(layer["compressedPixels"])
    others = [layer for layer in document["layers"] if layer["type"] not in ("segment", "floor")]
    document["layers"] = [*others, {"type": "floor", "metaData": {}, "compressedPixels": runs}]
    out = tmp_path / ("joined_" + path.name)
    out.write_text(json.dumps(document), encoding="utf-8")
    return out


def weighted_iou(truth: dict[str, set], found: dict[str, set]) -> float:
    total = score = 0.0
    for pixels in truth.values():
        best = max(found.values(), key=lambda other: len(pixels & other))
        score += len(pixels) * len(pixels & best) / len(pixels | best)
        total += len(pixels)
    return score / total


@pytest.mark.parametrize("path", SEGMENTED, ids=lambda p: p.name)
def test_joined_segments_are_found_again_as_rooms_much_like_them(path, tmp_path):
    original = room_pixels(import_json(import_map(path, dust=[first_room(path)])))
    report = import_json(import_map(joined(path, tmp_path), dust=["room 1"]))
    found = room_pixels(report)
    reachable = set().union(*found.values())
    truth = {name: pixels & reachable for name, pixels in original.items() if pixels & reachable}
    assert weighted_iou(truth, found) >= 0.7  # the bench prints each map's score (docs/performance.md)
