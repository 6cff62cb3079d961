"""Reading a map file into pixels: a Valetudo map (JSON), a ROS map_server map (YAML and its image),
or a plain floor-plan image (PNG or PGM). The format is recognised from the content.

Every read is bounded (``reading.files.read_bounded``) and an image's size is checked from its header
before its pixels are decoded, so a huge or hostile file is refused with one line. The result keeps only
the part of the map around its known pixels (``x0``, ``y0`` say where it sits in the source map).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dusty_cli.maps.needs import MapError, pillow
from dusty_cli.names import nfc, printable
from dusty_cli.reading.files import TooBig, read_bounded, reason

MAX_PIXELS = 16_777_216
"""The most pixels (4096 x 4096) a map may cover: about 200 x 200 m at 5 cm, far more than a home."""
MAX_JSON_BYTES = 32 * 1024 * 1024
MAX_IMAGE_BYTES = 64 * 1024 * 1024
MAX_YAML_BYTES = 1024 * 1024
MIN_RESOLUTION, MAX_RESOLUTION = 0.001, 10.0
"""Metres per pixel dusty accepts: from a millimetre to ten metres."""
FREE_LEVEL = 205
"""A plain image's pixel is floor when its grey value (of 255) is above this: ROS's free threshold, so
map_saver's grey 205 for 'unknown' is a wall, and only light pixels are floor."""


@dataclass(frozen=True, eq=False)
class MapGrid:
    """The pixels of one map: what is free floor, what is wall, and the robot's own rooms if it has them."""

    format: str
    """``valetudo``, ``ros`` or ``image``."""
    path: str
    width: int
    """The source map's whole size in pixels (the arrays below hold only the part around its known pixels)."""
    height: int
    resolution: float
    """Metres per pixel."""
    x0: int
    """The source-map pixel column of the arrays' first column."""
    y0: int
    """The source-map pixel row (from the top) of the arrays' first row."""
    free: np.ndarray
    """bool, (rows, columns): floor the robot may drive on. Unknown pixels are not free."""
    walls: np.ndarray
    """bool: pixels the map marks as walls or obstacles (drawn dark); unknown pixels are neither."""
    segments: np.ndarray | None = None
    """int32 labels 1..k of the map's own rooms (Valetudo segments), 0 elsewhere; None without any."""
    segment_names: tuple[str | None, ...] = ()
    """Each segment's name as the owner typed it (None: none), in label order."""
    segment_ids: tuple[str, ...] = ()
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """A ROS map's origin ``[x, y, yaw]``: the pose of its lower-left pixel in the map frame."""
    pixel_size_cm: float = 0.0
    """A Valetudo map's ``pixelSize`` (centimetres per pixel)."""

    def pixel_of(self, x: float, y: float) -> tuple[int, int]:
        """The (column, row) in the arrays of a point in the map's own coordinates (see ``coordinates``)."""
        if self.format == "valetudo":
            column, row = math.floor(x / self.pixel_size_cm), math.floor(y / self.pixel_size_cm)
        elif self.format == "ros":
            ox, oy, yaw = self.origin
            dx, dy = x - ox, y - oy
            c, s = math.cos(-yaw), math.sin(-yaw)
            mx, my = c * dx - s * dy, s * dx + c * dy
            column = math.floor(mx / self.resolution)
            row = self.height - 1 - math.floor(my / self.resolution)
        else:
            column, row = math.floor(x / self.resolution), math.floor(y / self.resolution)
        return column - self.x0, row - self.y0

    @property
    def coordinates(self) -> str:
        """What ``--dust-at X,Y`` means for this map, in words."""
        if self.format == "valetudo":
            return "centimetres, y downward, as in Valetudo's entities"
        if self.format == "ros":
            return "metres in the map frame, y upward"
        return "metres from the image's top-left corner, y downward"


def read_map(path: str | Path, resolution: float | None = None) -> MapGrid:
    """The map at ``path``; ``resolution`` (metres per pixel) is for a plain image (default 0.05)."""
    where = printable(str(path))
    data = _read(path, MAX_IMAGE_BYTES, where)
    head = data[:16]
    if head.startswith(b"\x89PNG") or re.match(rb"P[25]\s", head):
        return _image_map(data, where, str(path), 0.05 if resolution is None else resolution)
    text = data.lstrip(b"\xef\xbb\xbf \t\r\n")
    if text.startswith((b"{", b"[")):
        if len(data) > MAX_JSON_BYTES:
            raise MapError(f"{where}: the map is {len(data):,} bytes, more than the {MAX_JSON_BYTES:,} dusty reads")
        return _valetudo(data, where, str(path))
    if len(data) <= MAX_YAML_BYTES and re.search(rb"(?m)^\s*image\s*:", data):
        return _ros(data, where, Path(path))
    raise MapError(
        f"{where}: not a map dusty reads; give a Valetudo map (JSON), a ROS map (YAML naming its image) "
        "or a floor-plan image (PNG or PGM)"
    )


def _read(path: str | Path, limit: int, where: str) -> bytes:
    try:
        data, _ = read_bounded(path, limit, regular_only=True)
    except TooBig as error:
        size = f"{error.size:,} bytes, " if error.size is not None else ""
        raise MapError(f"{where}: the map file is {size}more than the {limit:,} bytes dusty reads") from None
    except OSError as error:
        raise MapError(f"{where}: cannot read the map ({reason(error)})") from None
    if not data:
        raise MapError(f"{where}: the map file is empty")
    return data


def check_resolution(value: float, where: str) -> float:
    """``value`` metres per pixel, or the one-line refusal of an absurd one."""
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise MapError(f"{where}: the resolution must be a number of metres per pixel, not {printable(repr(value))}")
    if not MIN_RESOLUTION <= value <= MAX_RESOLUTION:
        raise MapError(
            f"{where}: a resolution of {value:g} m per pixel is not a map's; "
            f"give metres per pixel between {MIN_RESOLUTION:g} and {MAX_RESOLUTION:g}"
        )
    return float(value)


def _check_size(width: int, height: int, where: str) -> None:
    if width < 1 or height < 1:
        raise MapError(f"{where}: the image has no pixels ({width} x {height})")
    if width * height > MAX_PIXELS:
        raise MapError(
            f"{where}: the map is {width:,} x {height:,} pixels, more than the {MAX_PIXELS:,} dusty reads; "
            "crop it to the home or give it at a coarser resolution"
        )


# ----------------------------------------------------------------------------
# Images: PGM with numpy, PNG with Pillow


def grey_pixels(data: bytes, where: str) -> np.ndarray:
    """The image in ``data`` as uint8 grey values (rows from the top), transparent pixels as 0 (wall)."""
    if re.match(rb"P[25]\s", data[:3]):
        return _pgm(data, where)
    if data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) >= 24 and data[12:16] == b"IHDR":
        _check_size(int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big"), where)  # before Pillow
    Image = pillow()
    import io
    import warnings

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # Pillow's decompression-bomb warning: the size is checked here
            image = Image.open(io.BytesIO(data))
            _check_size(int(image.size[0]), int(image.size[1]), where)
            image.load()
    except MapError:
        raise
    except Image.UnidentifiedImageError:
        raise MapError(f"{where}: not a readable image (no image format dusty reads); give a PNG or PGM") from None
    except Exception:  # Pillow raises many kinds for a damaged file
        raise MapError(f"{where}: not a readable image (it is damaged or cut short); save it again") from None
    if image.mode in ("I;16", "I;16B", "I", "F"):
        values = np.asarray(image, dtype=np.float64)
        top = 65535.0 if image.mode.startswith("I;16") or values.max(initial=0) > 255 else 255.0
        return np.clip(values / top * 255.0 + 0.5, 0, 255).astype(np.uint8)
    alpha = None
    if "A" in image.getbands() or "transparency" in image.info:
        image = image.convert("RGBA")
        alpha = np.asarray(image)[:, :, 3]
    grey = np.asarray(image.convert("RGB"), dtype=np.uint16).sum(axis=2) // 3  # map_server averages the channels
    grey = np.asarray(grey, dtype=np.uint8)
    if alpha is not None:
        grey[alpha < 128] = 0
    out: np.ndarray = grey
    return out


def _pgm(data: bytes, where: str) -> np.ndarray:
    """A binary (P5) or text (P2) PGM, 8 or 16 bits, with numpy alone."""
    fields: list[bytes] = []
    position = 2
    while len(fields) < 3:
        match = re.compile(rb"(?:\s+|#[^\n]*\n?)*([0-9]+)").match(data, position)
        if match is None:
            raise MapError(
                f"{where}: not a readable image (a PGM header without its width, height and maximum); save it again"
            )
        fields.append(match.group(1))
        position = match.end()
    width, height, top = (int(f) for f in fields)
    _check_size(width, height, where)
    if not 0 < top < 65536:
        raise MapError(f"{where}: not a readable image (a PGM maximum of {top}); save it again")
    if data[:2] == b"P5":
        body = data[position + 1 :]
        size = 2 if top > 255 else 1
        if len(body) < width * height * size:
            raise MapError(
                f"{where}: not a readable image (the PGM is cut short: {len(body):,} of "
                f"{width * height * size:,} bytes of pixels); save it again"
            )
        values = np.frombuffer(body, dtype=">u2" if size == 2 else np.uint8, count=width * height)
    else:
        numbers = data[position:].split()
        if len(numbers) < width * height:
            raise MapError(
                f"{where}: not a readable image (the PGM has {len(numbers):,} of {width * height:,} values); save it again"
            )
        try:
            values = np.array([int(v) for v in numbers[: width * height]], dtype=np.int64)
        except ValueError:
            raise MapError(f"{where}: not a readable image (a PGM value that is not a number); save it again") from None
    values = values.reshape(height, width).astype(np.float64)
    grey: np.ndarray = np.clip(values / top * 255.0 + 0.5, 0, 255).astype(np.uint8)
    return grey


def _image_map(data: bytes, where: str, path: str, resolution: float) -> MapGrid:
    grey = grey_pixels(data, where)
    check_resolution(resolution, where)
    free = grey > FREE_LEVEL
    return _cropped("image", path, where, free, ~free, resolution)


def _cropped(
    kind: str,
    path: str,
    where: str,
    free: np.ndarray,
    walls: np.ndarray,
    resolution: float,
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> MapGrid:
    """The map cut to its free pixels and one pixel of wall around them."""
    height, width = free.shape
    rows, columns = np.flatnonzero(free.any(axis=1)), np.flatnonzero(free.any(axis=0))
    if not len(rows):
        raise MapError(f"{where}: the map has no free space (no pixel is floor); {_FREE_HINT[kind]}")
    y0, y1 = max(0, int(rows[0]) - 1), min(height, int(rows[-1]) + 2)
    x0, x1 = max(0, int(columns[0]) - 1), min(width, int(columns[-1]) + 2)
    return MapGrid(
        kind,
        path,
        width,
        height,
        resolution,
        x0,
        y0,
        np.ascontiguousarray(free[y0:y1, x0:x1]),
        np.ascontiguousarray(walls[y0:y1, x0:x1]),
        origin=origin,
    )


_FREE_HINT = {
    "image": f"floor must be light (grey above {FREE_LEVEL} of 255), walls dark",
    "ros": "free pixels are those below free_thresh",
    "valetudo": "it needs a floor or segment layer",
}


# ----------------------------------------------------------------------------
# ROS map_server


def _ros(data: bytes, where: str, path: Path) -> MapGrid:
    import yaml

    try:
        meta = yaml.safe_load(data.decode("utf-8"))
    except (UnicodeDecodeError, yaml.YAMLError) as error:
        first = printable(str(error).splitlines()[0]) if str(error) else type(error).__name__
        raise MapError(f"{where}: not a ROS map (its YAML cannot be read: {first})") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("image"), str) or not meta["image"].strip():
        raise MapError(f"{where}: not a ROS map: it needs 'image' naming its PGM or PNG, and 'resolution'")
    resolution = check_resolution(_number(meta, "resolution", where, None), where)
    origin = meta.get("origin", [0.0, 0.0, 0.0])
    if (
        not isinstance(origin, list)
        or len(origin) != 3
        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in origin)
    ):
        raise MapError(f"{where}: 'origin' must be three numbers [x, y, yaw], not {printable(repr(origin))[:60]}")
    negate = meta.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise MapError(f"{where}: 'negate' must be 0 or 1, not {printable(repr(negate))[:40]}")
    occupied = _number(meta, "occupied_thresh", where, 0.65)
    free_level = _number(meta, "free_thresh", where, 0.196)
    if not 0 <= free_level <= occupied <= 1:
        raise MapError(f"{where}: 'free_thresh' and 'occupied_thresh' must lie in [0, 1], free_thresh the smaller")
    mode = meta.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise MapError(f"{where}: 'mode' must be trinary, scale or raw, not {printable(repr(mode))[:40]}")
    image = path.parent / meta["image"]
    shown = printable(meta["image"])
    try:
        image_data, _ = read_bounded(image, MAX_IMAGE_BYTES, regular_only=True)
    except TooBig:
        raise MapError(f"{where}: its image '{shown}' is more than the {MAX_IMAGE_BYTES:,} bytes dusty reads") from None
    except OSError as error:
        raise MapError(
            f"{where}: its image '{shown}' cannot be read ({reason(error)}); it is found beside the YAML file"
        ) from None
    grey = grey_pixels(image_data, f"{where}: its image '{shown}'").astype(np.float64)
    if mode == "raw":
        occupancy = np.where(grey > 100, np.nan, grey / 100.0)
    else:
        occupancy = grey / 255.0 if negate else (255.0 - grey) / 255.0
    with np.errstate(invalid="ignore"):
        free = occupancy < free_level
        walls = occupancy > occupied
    return _cropped(
        "ros", str(path), where, free, walls, resolution, (float(origin[0]), float(origin[1]), float(origin[2]))
    )


def _number(meta: dict[str, Any], key: str, where: str, default: float | None) -> float:
    value = meta.get(key, default)
    if value is None:
        raise MapError(f"{where}: not a ROS map: it needs '{key}'")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise MapError(f"{where}: '{key}' must be a number, not {printable(repr(value))[:40]}")
    return float(value)


# ----------------------------------------------------------------------------
# Valetudo


def _valetudo(data: bytes, where: str, path: str) -> MapGrid:
    try:
        document = json.loads(data.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise MapError(f"{where}: not a Valetudo map (it is not UTF-8 text)") from None
    except json.JSONDecodeError as error:
        raise MapError(
            f"{where}:{error.lineno}:{error.colno}: not valid JSON ({error.msg}); export the map from Valetudo again"
        ) from None
    except RecursionError:
        raise MapError(f"{where}: not a Valetudo map (nested too deeply)") from None
    if not isinstance(document, dict) or not isinstance(document.get("layers"), list):
        raise MapError(f"{where}: JSON, but not a Valetudo map: it needs 'layers' and 'pixelSize'")
    size = document.get("pixelSize")
    if isinstance(size, bool) or not isinstance(size, (int, float)) or not math.isfinite(size) or size <= 0:
        raise MapError(
            f"{where}: 'pixelSize' must be a positive number of centimetres, not {printable(repr(size))[:40]}"
        )
    resolution = check_resolution(size / 100.0, where)
    layers = [_layer(layer, i, where) for i, layer in enumerate(document["layers"])]
    known = [runs for _, _, runs in layers if len(runs)]
    if not any(kind in ("floor", "segment") and len(runs) for kind, _, runs in layers):
        raise MapError(f"{where}: the map has no free space (no floor or segment pixels); {_FREE_HINT['valetudo']}")
    everything = np.concatenate(known)
    x0, y0 = int(everything[:, 0].min()) - 1, int(everything[:, 1].min()) - 1
    x1, y1 = int((everything[:, 0] + everything[:, 2]).max()) + 1, int(everything[:, 1].max()) + 2
    x0, y0 = max(x0, 0), max(y0, 0)
    _check_size(x1 - x0, y1 - y0, where)
    shape = (y1 - y0, x1 - x0)
    for index, (_, _, runs) in enumerate(layers):
        if len(runs) and int(runs[:, 2].sum()) > shape[0] * shape[1]:
            raise MapError(f"{where}: layer {index + 1} has more pixels than its map holds (its runs overlap)")
    free = np.zeros(shape, dtype=bool)
    walls = np.zeros(shape, dtype=bool)
    segments = np.zeros(shape, dtype=np.int32)
    names: list[str | None] = []
    ids: list[str] = []
    order = sorted(
        (i for i, (kind, _, _) in enumerate(layers) if kind == "segment"),
        key=lambda i: _id_order(layers[i][1].get("segmentId", i)),
    )
    for kind, _meta, runs in layers:
        target = walls if kind == "wall" else free if kind == "floor" else None
        if target is not None and len(runs):
            _paint(target, runs, x0, y0, True)
    for label, i in enumerate(order, start=1):
        _, meta, runs = layers[i]
        _paint(segments, runs, x0, y0, label)
        name = meta.get("name")
        names.append(name if isinstance(name, str) else None)
        ids.append(str(meta.get("segmentId", label)))
    free |= segments > 0
    walls &= ~free
    sized = document.get("size")
    size_doc: dict[str, Any] = sized if isinstance(sized, dict) else {}
    width = _whole(size_doc.get("x"), x1 * size) // size
    height = _whole(size_doc.get("y"), y1 * size) // size
    return MapGrid(
        "valetudo",
        path,
        int(max(width, x1)),
        int(max(height, y1)),
        resolution,
        x0,
        y0,
        free,
        walls,
        segments if order else None,
        tuple(names),
        tuple(ids),
        pixel_size_cm=float(size),
    )


def _whole(value: Any, default: float) -> int:
    return int(value) if isinstance(value, int) and not isinstance(value, bool) and 0 < value < 10**9 else int(default)


def _id_order(value: Any) -> tuple[int, float, str]:
    text = str(value)
    return (0, float(text), text) if re.fullmatch(r"[0-9]{1,15}", text) else (1, 0.0, text)


def _layer(layer: Any, index: int, where: str) -> tuple[str, dict[str, Any], np.ndarray]:
    """A layer's type, metadata and runs ``(x, y, count)``; old maps' plain ``pixels`` become runs of 1."""
    place = f"{where}: layer {index + 1}"
    if not isinstance(layer, dict):
        raise MapError(f"{place} is not an object; export the map from Valetudo again")
    kind = layer.get("type")
    if kind not in ("floor", "wall", "segment"):
        return ("other", {}, np.zeros((0, 3), dtype=np.int64))
    found = layer.get("metaData")
    meta: dict[str, Any] = found if isinstance(found, dict) else {}
    compressed = layer.get("compressedPixels")
    if isinstance(compressed, list) and compressed:
        runs = _integers(compressed, place, "compressedPixels", 3)
    elif isinstance(layer.get("pixels"), list) and layer["pixels"]:
        pairs = _integers(layer["pixels"], place, "pixels", 2)
        runs = np.column_stack([pairs, np.ones(len(pairs), dtype=np.int64)])
    else:
        runs = np.zeros((0, 3), dtype=np.int64)
    if len(runs) and (runs[:, :2].min() < 0 or runs[:, 2].min() < 1 or runs.max() > 10**7):
        raise MapError(f"{place}: its pixels must be runs x, y, count of whole numbers (x, y >= 0, count >= 1)")
    return (kind, meta, runs)


def _integers(values: list[Any], place: str, key: str, width: int) -> np.ndarray:
    if len(values) % width or not all(type(v) is int for v in values):
        raise MapError(f"{place}: '{key}' must be a flat list of whole numbers in groups of {width}")
    try:
        return np.asarray(values, dtype=np.int64).reshape(-1, width)
    except OverflowError:
        raise MapError(f"{place}: '{key}' holds a number too large for a map") from None


def _paint(target: np.ndarray, runs: np.ndarray, x0: int, y0: int, value: bool | int) -> None:
    """Set the pixels of ``runs`` (absolute x, y, count) in ``target`` (whose first pixel is x0, y0)."""
    counts = runs[:, 2]
    starts = (runs[:, 1] - y0) * target.shape[1] + (runs[:, 0] - x0)
    offsets = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    target.reshape(-1)[np.repeat(starts, counts) + offsets] = value


def clean_name(name: str | None) -> str:
    """A segment's name as a room name: NFC, trimmed, controls and invisible characters removed."""
    if name is None:
        return ""
    import unicodedata

    kept = "".join(
        " " if unicodedata.category(c) in ("Cc", "Zl", "Zp") else "" if unicodedata.category(c) == "Cf" else c
        for c in nfc(name)
    )
    return " ".join(kept.split())
