"""The maps section of bench/bench.py: how well rooms are found in a robot's map, and how fast imports are.

Run by ``bench.py`` (``--skip maps`` leaves it out), or alone: ``python bench/bench_maps.py [--quick]``.
The maps are the real ones in ``tests/maps`` (or those in ``DUSTY_MAPS``).

- **Finding rooms**: for every segmented map, its segments are joined into one floor, rooms are
  found in it, and each original room is matched to the found room overlapping it most: the
  area-weighted mean intersection-over-union, per map and over all of them.
- **Import speed**: rooms mode on every real map and on a synthetic 100 m² flat at 5 cm (about
  40,000 free pixels); cells mode at 0.05 m on the largest real map and on a synthetic
  2000 x 2000-pixel floor (1 cm pixels, about 10^5 squares), with the file's size, loading it and
  training on it.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MAPS = Path(os.environ.get("DUSTY_MAPS") or ROOT / "tests" / "maps")


def maps_section(repeats: int, quick: bool, smoke: bool = False) -> list[str]:
    lines = ["", "### dusty import (real maps)", ""]
    try:
        import scipy  # noqa: F401
        import skimage  # noqa: F401
    except ImportError:
        return [*lines, "skipped: the maps extra is not installed (pip install 'dusty[maps]')"]
    if not MAPS.is_dir():
        return [*lines, f"skipped: no maps at {MAPS}"]
    lines += segmentation_quality()
    if smoke:
        return lines
    lines += import_speed(repeats)
    lines += cells_speed(repeats, quick)
    return lines


# ----------------------------------------------------------------------------
# Finding rooms


def joined(path: Path, folder: Path) -> Path:
    """The map with its segments (and floor) joined into one floor layer."""
    document = json.loads(path.read_text(encoding="utf-8"))
    runs: list[int] = []
    for layer in document["layers"]:
        if layer["type"] in ("segment", "floor"):
            runs.extend(layer["compressedPixels"])
    others = [layer for layer in document["layers"] if layer["type"] not in ("segment", "floor")]
    document["layers"] = [*others, {"type": "floor", "metaData": {}, "compressedPixels": runs}]
    out = folder / path.name
    out.write_text(json.dumps(document), encoding="utf-8")
    return out


def weighted_iou(truth, found) -> float:
    """Area-weighted mean over the rooms of ``truth`` (label arrays, 0 = none) of the IoU with the found room
    that overlaps each most."""
    import numpy as np

    total = score = 0.0
    for label in np.unique(truth[truth > 0]):
        room = truth == label
        inside = found[room]
        inside = inside[inside > 0]
        if not len(inside):
            continue
        best = found == np.bincount(inside).argmax()
        score += room.sum() * (room & best).sum() / (room | best).sum()
        total += room.sum()
    return score / total


def segmentation_quality() -> list[str]:
    import numpy as np

    from dusty_cli.maps.plan import build_plan
    from dusty_cli.maps.source import read_map

    rows, weighted, area = [], 0.0, 0
    with tempfile.TemporaryDirectory(prefix="dusty-bench-maps-") as folder:
        for path in sorted((MAPS / "valetudo").glob("*.json")):
            original = read_map(path)
            if original.segments is None:
                continue
            truth_plan = build_plan(original)
            union = read_map(joined(path, Path(folder)))
            found_plan = build_plan(union)
            # the two maps share the source's pixel coordinates: align the arrays on them
            truth = np.zeros(found_plan.labels.shape, dtype=np.int32)
            dy, dx = truth_plan.grid.y0 - union.y0, truth_plan.grid.x0 - union.x0
            h, w = truth_plan.labels.shape
            truth[dy : dy + h, dx : dx + w] = truth_plan.labels
            truth[found_plan.labels == 0] = 0
            score = weighted_iou(truth, found_plan.labels)
            pixels = int((truth > 0).sum())
            weighted += score * pixels
            area += pixels
            rows.append(f"| {path.name} | {len(truth_plan.names)} | {len(found_plan.names)} | {score:.3f} |")
    return [
        "Finding rooms: each segmented map's segments joined into one floor, rooms found in it, each original",
        "room matched to the found room overlapping it most (area-weighted mean intersection-over-union).",
        "",
        "| map | segments | rooms found | IoU |",
        "| --- | ---: | ---: | ---: |",
        *rows,
        f"| all, weighted by area | | | {weighted / max(area, 1):.3f} |",
        "",
    ]


# ----------------------------------------------------------------------------
# Speed


def synthetic_flat(path: Path, side: int, resolution: float, rooms_across: int) -> None:
    """A floor plan image of ``side`` x ``side`` pixels: a corridor 1.2 m wide across the middle, ``rooms_across``
    rooms above it and as many below, each with a door 0.8 m wide into the corridor, walls 0.1 m thick, and a
    table in every room."""
    import numpy as np
    from PIL import Image

    wall, door, corridor = max(1, round(0.1 / resolution)), round(0.8 / resolution), round(1.2 / resolution)
    image = np.full((side, side), 255, dtype=np.uint8)
    image[:wall, :], image[-wall:, :], image[:, :wall], image[:, -wall:] = 0, 0, 0, 0
    top = (side - corridor) // 2
    bottom = top + corridor
    image[top - wall : top, :] = 0
    image[bottom : bottom + wall, :] = 0
    step = side // rooms_across
    for k in range(1, rooms_across):
        image[:top, k * step : k * step + wall] = 0
        image[bottom:, k * step : k * step + wall] = 0
    table = round(0.8 / resolution)
    for k in range(rooms_across):
        middle = k * step + step // 2
        image[top - wall : top, middle - door // 2 : middle + door // 2] = 255
        image[bottom : bottom + wall, middle - door // 2 : middle + door // 2] = 255
        image[top // 3 : top // 3 + table, middle - table // 2 : middle + table // 2] = 0
    Image.fromarray(image).save(path)


def measured(argv: list[str], cwd: str) -> tuple[float, float]:
    """Wall seconds and peak RSS (MiB) of a command, run in a child."""
    script = (
        "import resource, subprocess, sys, time\n"
        "start = time.perf_counter()\n"
        "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)\n"
        "print(time.perf_counter() - start, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)\n"
    )
    done = subprocess.run([sys.executable, "-c", script, *argv], capture_output=True, text=True, check=True, cwd=cwd)
    seconds, rss = done.stdout.split()
    return float(seconds), float(rss)


def dusty() -> list[str]:
    return [sys.executable, "-m", "dusty_cli"]


def import_speed(repeats: int) -> list[str]:
    from dusty_cli.run.importmap import import_map

    lines = [
        "Rooms mode: `import_map` in process (reading, rooms, doors, the file's text; median of "
        f"{repeats}), and `dusty import … --out` end to end.",
        "",
        "| map | free pixels | rooms | doors | import s | `dusty import` s | MiB RSS |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    with tempfile.TemporaryDirectory(prefix="dusty-bench-import-") as folder:
        flat = Path(folder) / "flat_100m2.png"
        synthetic_flat(flat, 200, 0.05, 4)  # 10 x 10 m at 5 cm: about 40,000 free pixels
        cases = [*sorted((MAPS / "valetudo").glob("*.json")), *sorted(MAPS.glob("ros/*/*.yaml")), flat]
        for path in cases:
            times, report = [], None
            for _ in range(repeats):
                start = time.perf_counter()
                report = import_map(path, dust=[_first(path)])
                times.append(time.perf_counter() - start)
            assert report is not None
            out = Path(folder) / "out.yaml"
            wall, rss = measured(
                [*dusty(), "import", str(path), "--dust", report.plan.names[0], "--out", str(out)], folder
            )
            name = "synthetic 100 m² flat at 5 cm (image)" if path == flat else path.name
            lines.append(
                f"| {name} | {int(report.plan.pixels.sum()):,} | {len(report.plan.names)} | {len(report.plan.doors)} | "
                f"{statistics.median(times):.2f} | {wall:.2f} | {rss:.0f} |"
            )
    return [*lines, ""]


def _first(path: Path, cells: float | None = None) -> str:
    """The map's first room, from the message that asks for the dust (it lists the rooms)."""
    from dusty_cli.errors import UsageError
    from dusty_cli.run.importmap import import_map

    try:
        import_map(path, cells=cells)
    except UsageError as error:
        return str(error).split("the rooms are '", 1)[1].split("'", 1)[0]
    raise AssertionError("an import without dust is refused")


def cells_speed(repeats: int, quick: bool) -> list[str]:
    lines = [
        "Cells mode at 0.05 m: `dusty import --cells 0.05` (wall, peak RSS), the file, `dusty show` loading it, and "
        "`dusty train --episodes 2000 --no-save` on it (as the 10^5-room grid of the main table).",
        "",
        "| map | squares | doors | import s | import MiB | file MiB | show s | train s | train MiB |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    with tempfile.TemporaryDirectory(prefix="dusty-bench-cells-") as folder:
        largest = max(sorted((MAPS / "valetudo").glob("*.json")), key=lambda p: p.stat().st_size)
        floor = Path(folder) / "floor_2000.png"
        synthetic_flat(floor, 2000, 0.01, 5)
        cases = [(largest, [], largest.name)]
        if not quick:
            cases.append((floor, ["--resolution", "0.01"], "synthetic 2000 x 2000 floor at 1 cm"))
        for path, extra, name in cases:
            out = Path(folder) / "cells.yaml"
            first = "r1c1" if path == floor else _first(path, cells=0.05)  # the synthetic floor starts with floor
            argv = [*dusty(), "import", str(path), *extra, "--cells", "0.05", "--dust", first, "--out", str(out)]
            wall, rss = measured(argv, folder)
            from dusty_cli.model.apartment import load_apartment

            apartment = load_apartment(out)
            show, _ = measured([*dusty(), "show", str(out)], folder)
            train, train_rss = measured([*dusty(), "train", str(out), "--episodes", "2000", "--no-save"], folder)
            lines.append(
                f"| {name} | {len(apartment.rooms):,} | {len(apartment.doors):,} | {wall:.2f} | {rss:.0f} | "
                f"{out.stat().st_size / 2**20:.1f} | {show:.2f} | {train:.2f} | {train_rss:.0f} |"
            )
    return [*lines, ""]


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    print("\n".join(maps_section(2 if "--quick" in sys.argv else 3, "--quick" in sys.argv, "--smoke" in sys.argv)))
