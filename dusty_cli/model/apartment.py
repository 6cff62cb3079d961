"""Apartments: a validated, immutable ``Apartment`` -> rewards, and reading one from a file.

``load_apartment`` and ``parse_apartment`` read the bytes (bounded), check the text
and hand it to the apartment file's reader (``apartment_file.ApartmentReader``, on
``reading.yamlread``), which checks every value as it arrives: any anchor, alias or
tag is refused where it appears, and so is a value of the wrong shape, before its
contents are read. Rooms and doors are kept as names and indices, never as YAML
nodes, so memory stays bounded by what the format can hold. Every value is read from
the text it was written as: a room called ``no`` stays the text ``no``, and every
error can point at ``file:line:column``.
"""

from __future__ import annotations

import errno
import gc
import hashlib
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from dusty_cli.errors import ApartmentError
from dusty_cli.model.limits import MAX_DOORS, MAX_ROOMS
from dusty_cli.model.rewards import Rewards
from dusty_cli.names import printable
from dusty_cli.reading.files import NotARegularFile, TooBig, read_bounded, reason
from dusty_cli.reading.yamlread import check_characters, check_tabs, position

if TYPE_CHECKING:
    from dusty_cli.maps.reference import MapReference
    from dusty_cli.model.tour import Tour

__all__ = ["MAX_DOORS", "MAX_FILE_BYTES", "MAX_ROOMS", "Apartment", "ByName", "load_apartment", "parse_apartment"]

MAX_FILE_BYTES = 32 * 1024 * 1024
"""Apartment files larger than this (32 MiB) are refused before parsing."""


@dataclass(frozen=True, eq=False)
class Apartment:
    """A validated apartment.

    Rooms:    ``rooms`` in file order; that order is the order of every matrix.
    Doors:    ``doors`` as pairs of room indices; each door goes both ways.
    Dust:     ``dusty`` room indices, in room order (whatever order the file lists
              them in); entering one earns reward 1.
    Stay:     with ``stay``, the robot may also stay in a dusty room (reward 1).
    Clean:    ``clean`` is ``first`` (an episode ends at the first dust) or ``all``
              (it ends once every dusty room is clean: ``tour`` is its augmented graph).
    Slip:     ``slip`` is the chance in [0, 1) that a move goes through a random
              door of its room instead of the chosen one: one number for every
              room, or a tuple with one per room (in room order).
    Training: ``training`` holds the checked values of the file's section, each
              alone; ``training_places`` says where each was written
              (``file:line:col``), so a combination found invalid later can
              point at the file. Settings are resolved in ``settings.resolve``.
    Places:   ``positions`` gives each room's ``(x, y)`` (x to the right, y
              downward), in room order, or is None when the file has none.
    Names:    ``by_name`` gives rooms, dusty rooms, doors and positions by room
              name (for the Python API); the fields above stay index-based.
    """

    name: str
    rooms: tuple[str, ...]
    doors: tuple[tuple[int, int], ...]
    dusty: tuple[int, ...]
    stay: bool = False
    slip: float | tuple[float, ...] = 0.0
    training: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    training_places: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    positions: tuple[tuple[float, float], ...] | None = None
    source: str = "<apartment>"
    digest: str = ""
    path: str | None = None
    """The file's absolute path when it was read from a regular file (None from a pipe or a device)."""
    warnings: tuple[str, ...] = ()
    map: MapReference | None = None
    """The map the apartment was imported from (``dusty import``), or None."""
    clean: str = "first"

    @cached_property
    def tour(self) -> Tour:
        """The ``clean: all`` task compiled (``model.tour``); callers check ``tour.too_big`` first."""
        from dusty_cli.model.tour import compile_tour

        return compile_tour(self)

    def __post_init__(self) -> None:
        # one order of the dusty rooms everywhere (show, train, solve, policies): the rooms' own
        object.__setattr__(self, "dusty", tuple(sorted(self.dusty)))

    @cached_property
    def rewards(self) -> Rewards:
        """Compile the reward graph: 0 into a clean room, 1 into a dusty one."""
        import numpy as np

        n = len(self.rooms)
        pairs = np.asarray(self.doors, dtype=np.int64).reshape(-1, 2)
        source = np.concatenate([pairs[:, 0], pairs[:, 1]])
        target = np.concatenate([pairs[:, 1], pairs[:, 0]])
        is_dusty = np.zeros(n, dtype=bool)
        is_dusty[list(self.dusty)] = True
        reward = is_dusty[target].astype(np.float64)
        if self.stay:
            stays = np.asarray(self.dusty, dtype=np.int64)
            source = np.concatenate([source, stays])
            target = np.concatenate([target, stays])
            reward = np.concatenate([reward, np.ones(len(stays))])
        return Rewards.from_edges(n, source, target, reward)

    def __deepcopy__(self, memo: dict[int, Any]) -> Apartment:
        return self  # immutable, so a copy is the apartment itself (Gymnasium deep-copies make's arguments)

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle the fields, the read-only mappings as plain dicts (a mappingproxy does not pickle)."""
        values = {spec.name: getattr(self, spec.name) for spec in fields(self)}
        values["training"], values["training_places"] = dict(self.training), dict(self.training_places)
        return _unpickled, (values,)

    @cached_property
    def by_name(self) -> ByName:
        """The same apartment with rooms named instead of numbered (for scripts; see ``ByName``)."""
        return ByName.of(self)


def _unpickled(values: dict[str, Any]) -> Apartment:
    training, places = MappingProxyType(values.pop("training")), MappingProxyType(values.pop("training_places"))
    return Apartment(**values, training=training, training_places=places)


@dataclass(frozen=True)
class ByName:
    """An apartment's facts by room name: ``Apartment.by_name``.

    The fields of ``Apartment`` itself stay index-based (they are what the matrices use);
    this view names every room, for the Python API and for people.
    """

    rooms: tuple[str, ...]
    dusty: tuple[str, ...]
    """The dusty rooms, in room order."""
    doors: tuple[tuple[str, str], ...]
    """Each door as the pair of rooms it joins, as the file writes it."""
    positions: Mapping[str, tuple[float, float]] | None
    """Each room's ``(x, y)`` by name, or None when the file gives no positions."""

    @classmethod
    def of(cls, apartment: Apartment) -> ByName:
        rooms = apartment.rooms
        places = apartment.positions
        return cls(
            rooms=rooms,
            dusty=tuple(rooms[i] for i in apartment.dusty),
            doors=tuple((rooms[a], rooms[b]) for a, b in apartment.doors),
            positions=MappingProxyType(dict(zip(rooms, places))) if places is not None else None,
        )


# ----------------------------------------------------------------------------
# Reading the file


def load_apartment(path: str | Path) -> Apartment:
    """Read, parse and validate the apartment file at ``path``.

    At most ``MAX_FILE_BYTES`` (plus one) bytes are ever read, so a huge file,
    a device or a pipe that never ends is refused without filling the memory.
    A regular file's absolute path is kept (``Apartment.path``) for the stale
    check of policies; something read from a pipe or a device has none.
    """
    source = str(path)
    where = printable(source)
    try:
        data, regular = read_bounded(path, MAX_FILE_BYTES)
    except TooBig as error:
        raise ApartmentError(_too_big(where, error.size)) from None
    except NotARegularFile:  # read_bounded refuses only directories here
        raise ApartmentError(f"{where}: is a directory, not an apartment file; give the path of a .yaml file") from None
    except OSError as error:
        raise ApartmentError(_cannot_read(where, path, error)) from None
    except ValueError:  # a NUL character, which no path can hold
        raise ApartmentError(f"{where}: the path holds a NUL character; check the path") from None
    absolute = os.path.abspath(source) if regular else None
    return parse_apartment(data, source=source, path=absolute)


def _cannot_read(where: str, path: str | Path, error: OSError) -> str:
    code = error.errno
    if code == errno.ENOENT:
        nearby = _nearby_apartment(str(path))
        if nearby is not None:
            return f"{where}: no such file; did you mean {printable(nearby)}?"
        return f"{where}: no such file; check the path (bundled examples are in apartments/)"
    if code in (errno.EACCES, errno.EPERM):
        if _folder_blocks(path):
            return f"{where}: permission denied on a folder of the path; make the folders readable or copy the file"
        return f"{where}: permission denied; make the file readable"
    if code == errno.ELOOP:
        return f"{where}: is a symbolic link loop (or too many links); point the link at the file"
    if code == errno.ENOTDIR:
        return f"{where}: a part of the path is a file, not a folder; check the path"
    return f"{where}: cannot read the file ({reason(error)}); check the path"


_NEARBY_SCAN = 2000
"""At most this many entries of a folder are looked at for a file a missing path may have meant."""


def _nearby_apartment(path: str) -> str | None:
    """The apartment file a missing ``path`` probably meant, spelled as the path was: the same name with
    the other suffix (``flat.yml`` for ``flat.yaml`` and back), else a close name among the folder's
    ``.yaml``/``.yml`` files; None when there is none."""
    import difflib
    import itertools

    folder, name = os.path.split(path)
    stem, suffix = os.path.splitext(name)
    if not stem or suffix.lower() not in (".yaml", ".yml", ""):
        return None
    try:
        with os.scandir(folder or ".") as entries:
            names = [
                entry.name
                for entry in itertools.islice(entries, _NEARBY_SCAN)
                if entry.name.lower().endswith((".yaml", ".yml")) and entry.is_file()
            ]
    except OSError:
        return None
    same_stem = sorted(other for other in names if os.path.splitext(other)[0] == stem)
    close = same_stem or difflib.get_close_matches(name, sorted(names), n=1, cutoff=0.8)
    return os.path.join(folder, close[0]) if close else None


def _folder_blocks(path: str | Path) -> bool:
    """True when a folder of ``path`` (not the file itself) refuses access."""
    folder = os.path.dirname(os.path.abspath(str(path))) or "/"
    return not os.access(folder, os.X_OK)


def _too_big(where: str, size: int | None) -> str:
    how_big = f"is {size:,} bytes, " if size is not None else "is "
    return (
        f"{where}: the file {how_big}larger than the limit for apartment files "
        f"({MAX_FILE_BYTES // 2**20} MiB, {MAX_FILE_BYTES:,} bytes); check that this is the right file"
    )


def parse_apartment(data: bytes | str, source: str = "<apartment>", path: str | None = None) -> Apartment:
    """Parse and validate apartment YAML given as bytes or text (``path``: its file's absolute path)."""
    raw = data.encode("utf-8", "surrogatepass") if isinstance(data, str) else data
    where = printable(source)
    if len(raw) > MAX_FILE_BYTES:
        raise ApartmentError(_too_big(where, len(raw)))
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line, column = position(
            raw.decode("utf-8", errors="replace"), len(raw[: error.start].decode("utf-8", "replace"))
        )
        raise ApartmentError(
            f"{where}:{line}:{column}: the file is not UTF-8 text (the byte 0x{raw[error.start]:02x} here); "
            "save it as UTF-8"
        ) from None
    if not text or text.isspace():  # (strip would copy the text)
        raise ApartmentError(f"{where}: the file is empty; an apartment needs rooms, doors and dusty")
    check_characters(text, where, data=raw)
    check_tabs(text, where)
    from dusty_cli.model.apartment_file import ApartmentReader
    from dusty_cli.model.line_lists import Retry, prescan

    digest = hashlib.sha256(raw).hexdigest()
    collecting = gc.isenabled()
    gc.disable()  # reading builds many small objects the cyclic collector would scan in vain
    try:
        blanked, listed = prescan(text)
        if listed:  # long lists of one item per line, read by patterns: any doubt reads the file the usual way
            try:
                return ApartmentReader(source, digest, path, listed).read(blanked)
            except (ApartmentError, Retry):
                pass
        return ApartmentReader(source, digest, path).read(text)
    finally:
        if collecting:
            gc.enable()
