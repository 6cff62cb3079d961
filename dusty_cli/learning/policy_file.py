"""The policy file: saving a ``Policy`` as JSON, and reading one back with every check.

``load_policy`` is the one reader of a whole policy file; ``policy_field`` reads one top-level
field from the file's beginning without checking the rest (whose policy a save replaces, the room
names shell completion offers).
"""

from __future__ import annotations

import errno
import json
import math
import os
import stat
from collections.abc import Callable
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from dusty_cli import __version__
from dusty_cli.errors import PolicyError, SettingsError
from dusty_cli.learning.policy import FORMAT, READABLE_VERSIONS, Policy
from dusty_cli.model.limits import MAX_DOORS, MAX_ROOMS
from dusty_cli.model.settings import SETTING_NAMES, Settings, check_setting
from dusty_cli.model.tour import MAX_TOUR_MOVES
from dusty_cli.names import printable
from dusty_cli.reading.files import (
    NotARegularFile,
    TooBig,
    cannot_write,
    kind_of,
    read_bounded,
    reason,
    same_file,
    write_atomic,
)
from dusty_cli.reading.jsontext import json_text

MAX_POLICY_BYTES = 256 * 1024 * 1024
"""Policy files larger than this (256 MiB) are refused before reading; the policy of the largest
apartment dusty reads (1,000,000 rooms, 2,000,000 doors) stays well below it."""
MAX_POLICY_VALUES = 7 * MAX_ROOMS + 4 * MAX_DOORS + MAX_TOUR_MOVES + MAX_ROOMS + 1_000
"""The most values (numbers and names) a policy of the largest apartment holds: per room its name, a
dusty mark, an ``indptr`` entry, a move to stay (target and value) and two coordinates; per door two
moves, each a target and a value; a ``clean: all`` tour's value per move of its states and shortest
length per room; and a few fields besides. A file with more is refused before it is decoded, so a
small file of tiny values cannot take many times its size to read."""
QUALITY_KEYS = frozenset({"max_error", "optimal_rooms", "rooms"})
"""What a policy's ``quality`` holds at least (what ``dusty route`` says of the policy)."""


class PolicyNotFound(PolicyError):
    """There is no policy file at the given path."""


def save_policy(policy: Policy, path: str | Path) -> None:
    """Write ``policy`` as JSON to ``path`` atomically (never over the apartment file it was trained on).

    ``path`` must be a regular file or not exist yet: a directory, a device, a FIFO or a socket
    there is refused and left alone. A symbolic link is written through (see ``write_atomic``).
    """
    where = printable(str(path))
    if str(path) == "":
        raise PolicyError("the policy path is empty; give a file name")
    if policy.source and same_file(policy.source, path):
        raise PolicyError(f"{where}: is the apartment file itself, not a place for the policy; choose another --out")
    try:
        write_atomic(path, policy_file_text(policy))
    except OSError as error:
        raise PolicyError(cannot_write(where, "the policy", error, "choose another place with --out")) from None
    except ValueError:
        raise PolicyError(
            f"{where}: cannot write the policy (the path holds a NUL character); choose another place with --out"
        ) from None


def policy_file_text(policy: Policy) -> str:
    """The whole policy file ``save_policy`` writes (for writing it together with other outputs)."""
    return policy_text(policy.to_json()) + "\n"


def policy_text(data: dict[str, Any]) -> str:
    """The policy as JSON text: one field per line, indented, and each list on one line."""
    return json_text(data, indent=1, one_line=lambda value: True)


def load_policy(path: str | Path) -> Policy:
    """Read a policy written by ``save_policy``; any problem is a PolicyError.

    Only a regular file is read (a directory, a device, a FIFO or a pipe is refused without
    reading it), and one over ``MAX_POLICY_BYTES`` is refused before reading.
    """
    where = printable(str(path))
    try:
        data, _ = read_bounded(path, MAX_POLICY_BYTES, regular_only=True)
    except FileNotFoundError:
        raise PolicyNotFound(f"{where}: no saved policy here") from None
    except NotARegularFile as error:
        what = kind_of(error.mode)
        raise PolicyError(f"{where}: is {what}, not a policy file; pass the policy's JSON file with --policy") from None
    except TooBig as error:
        raise PolicyError(
            f"{where}: the file is {error.size:,} bytes, larger than the limit for policy files "
            f"({MAX_POLICY_BYTES // 2**20} MiB); pass the policy's JSON file with --policy"
        ) from None
    except OSError as error:
        if error.errno in (errno.EACCES, errno.EPERM):
            raise PolicyError(f"{where}: permission denied; make the policy file readable") from None
        if error.errno == errno.ELOOP:
            raise PolicyError(
                f"{where}: is a symbolic link loop (or too many links); point the link at the policy"
            ) from None
        raise PolicyError(f"{where}: cannot read the policy ({reason(error)}); check the path") from None
    except ValueError:
        raise PolicyError(f"{where}: the path holds a NUL character; check the path") from None
    values = data.count(b",") + 1  # at least as many commas as values less one (a name may hold more)
    if values > MAX_POLICY_VALUES:
        raise PolicyError(
            f"{where}: not a dusty policy: it holds {values:,} values, more than a policy of the largest "
            f"apartment dusty reads can hold ({MAX_POLICY_VALUES:,}); retrain to replace it"
        )
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise PolicyError(f"{where}: not a dusty policy (not UTF-8 text); retrain to replace it") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise PolicyError(
            f"{where}:{error.lineno}:{error.colno}: the policy is not valid JSON ({error.msg}), "
            "perhaps truncated; retrain to replace it"
        ) from None
    except (ValueError, RecursionError):  # a number too long to read, or arrays nested too deeply
        raise PolicyError(
            f"{where}: not a dusty policy file (JSON that dusty cannot read); retrain to replace it"
        ) from None
    return _parse_policy(data, where)


def _parse_policy(data: Any, where: str) -> Policy:
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise PolicyError(
            f'{where}: not a dusty policy file (it lacks "format": "{FORMAT}"); pass a file written by \'dusty train\''
        )
    version = data.get("format_version")
    if version not in READABLE_VERSIONS or isinstance(version, bool):
        shown = repr(version) if len(repr(version)) <= 40 else repr(version)[:40] + "…"
        raise PolicyError(
            f"{where}: policy format version {printable(shown)} is not supported; dusty {__version__} reads versions "
            f"{READABLE_VERSIONS[0]} to {READABLE_VERSIONS[-1]}, so retrain with this dusty"
        )

    def bad(what: str) -> PolicyError:
        return PolicyError(f"{where}: damaged policy: {what}; retrain to replace it")

    try:
        rooms = data["rooms"]
        if not isinstance(rooms, list) or not rooms or not all(isinstance(r, str) for r in rooms):
            raise bad("'rooms' must be a non-empty list of names")
        if any(not (room.isascii() and room.isprintable()) and printable(room) != room for room in rooms):
            raise bad("a room name holds a control or invisible character, which dusty never writes")
        index = {name: i for i, name in enumerate(rooms)}
        dusty = data["dusty"]
        if not isinstance(dusty, list) or not all(isinstance(d, str) and d in index for d in dusty):
            raise bad("'dusty' must list room names")
        moves = data["moves"]
        indptr = _int_array(moves["indptr"], bad, "'moves.indptr'")
        target = _int_array(moves["target"], bad, "'moves.target'")
        q = data["q"]
        if not isinstance(q, list) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in q):
            raise bad("'q' must be a list of numbers")
        q = np.asarray(q, dtype=np.float64)
        n = len(rooms)
        if len(indptr) != n + 1 or indptr[0] != 0 or np.any(np.diff(indptr) < 0):
            raise bad(f"'moves.indptr' must rise from 0 in {n + 1} entries for {n} rooms, it has {len(indptr)}")
        if len(target) != indptr[-1] or len(q) != indptr[-1]:
            raise bad(f"Q has {len(q)} values and {len(target)} targets, but the rooms' moves need {indptr[-1]}")
        if len(target) and (target.min() < 0 or target.max() >= n):
            raise bad("a move leads to a room that does not exist")
        sources = np.repeat(np.arange(n), np.diff(indptr))
        if not set(sources[target == sources].tolist()) <= {index[d] for d in dusty}:
            raise bad("a room that is not dusty has a move back into itself (only a dusty room may stay)")
        if not np.all(np.isfinite(q)):
            raise bad("Q holds a value that is not a finite number")
        raw_settings = data["settings"]
        if not isinstance(raw_settings, dict):
            raise bad("'settings' must be a mapping")
        for key in ("alpha", "gamma", "episodes", "max_steps", "seed"):
            raw_settings[key]  # these five are in every policy file; the rest have defaults
        settings = Settings(**{k: check_setting(k, raw_settings[k]) for k in SETTING_NAMES if k in raw_settings})
        apartment = data["apartment"]
        if not isinstance(apartment, dict):
            raise bad("'apartment' must be a mapping")
        name = apartment["name"]
        if not isinstance(name, str):
            raise bad("'apartment.name' must be text")
        for key in ("source", "path", "sha256"):
            value = apartment.get(key)
            if value is not None and (not isinstance(value, str) or "\0" in value or not value):
                raise bad(f"'apartment.{key}' must be text without NUL characters, or null")
        if version >= 2 and apartment.get("path") is not None and not os.path.isabs(apartment["path"]):
            raise bad("'apartment.path' must be an absolute path, or null")
        steps, episodes = data["steps"], data["episodes"]
        quality = data.get("quality")
        if quality is not None and not (
            isinstance(quality, dict)
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in quality.values())
        ):
            raise bad("'quality' must be a mapping of numbers")
        if quality is not None and not QUALITY_KEYS <= quality.keys():
            raise bad(f"'quality' must hold {', '.join(sorted(QUALITY_KEYS))}")
        positions = _positions(data.get("positions"), len(rooms), bad)
        tour = _tour(data.get("tour"), indptr, target, sorted(index[d] for d in dusty), bad)
        if any(not isinstance(v, int) or isinstance(v, bool) or not 0 <= v < 2**63 for v in (steps, episodes)):
            raise bad("'steps' and 'episodes' must be whole numbers from 0 to below 2**63")
        for array in (indptr, target, q):
            array.setflags(write=False)
        return Policy(
            apartment=name,
            rooms=tuple(rooms),
            dusty=tuple(sorted(index[d] for d in dusty)),
            indptr=indptr,
            target=target,
            q=q,
            settings=settings,
            steps=steps,
            episodes=episodes,
            source=apartment.get("source"),
            digest=apartment.get("sha256"),
            apartment_path=apartment.get("path") if version >= 2 else _as_typed(apartment.get("source")),
            version=str(data.get("dusty_version", "?")),
            positions=positions,
            quality=MappingProxyType(quality) if quality is not None else None,
            tour=tour,
        )
    except KeyError as error:
        raise bad(f"the key {error} is missing") from None
    except SettingsError as error:
        raise bad(f"in 'settings': {error}") from None
    except (TypeError, AttributeError):
        raise bad("a field has the wrong type") from None
    except (OverflowError, ValueError):
        raise bad("a number is out of range") from None


def _as_typed(source: str | None) -> str | None:
    """A version 1 policy's apartment path, as typed, taken from the current directory."""
    return os.path.abspath(source) if source else None


def _int_array(value: Any, bad: Callable[[str], PolicyError], what: str) -> np.ndarray:
    if not isinstance(value, list) or not all(isinstance(v, int) and not isinstance(v, bool) for v in value):
        raise bad(f"{what} must be a list of whole numbers")
    return np.asarray(value, dtype=np.int64)


def _tour(
    value: Any, indptr: np.ndarray, target: np.ndarray, dusty: list[int], bad: Callable[[str], PolicyError]
) -> Any:
    """A policy's optional 'tour' (``clean: all``): every state's values, rebuilt on the augmented graph of its moves."""
    if value is None:
        return None
    from dusty_cli.learning.tours import NO_TOUR, TourValues
    from dusty_cli.model.rewards import Rewards
    from dusty_cli.model.tour import too_big, tour_of

    if not isinstance(value, dict) or value.get("clean") != "all":
        raise bad('\'tour\' must be a mapping with "clean": "all"')
    n = len(indptr) - 1
    if too_big(n, len(target), len(dusty)) is not None or np.any(target == np.repeat(np.arange(n), np.diff(indptr))):
        raise bad("'tour' does not fit the policy's rooms and dusty rooms")
    tour = tour_of(Rewards(indptr=indptr, target=target, reward=np.zeros(len(target))), dusty)
    q = value["q"]
    if not isinstance(q, list) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in q):
        raise bad("'tour.q' must be a list of numbers")
    values = np.asarray(q, dtype=np.float64)
    if len(values) != tour.rewards.n_moves or not np.all(np.isfinite(values)):
        raise bad(f"'tour.q' must hold {tour.rewards.n_moves:,} finite numbers, one per move of the tour's states")
    shortest = value.get("shortest")
    if shortest is not None:
        shortest = _int_array(shortest, bad, "'tour.shortest'")
        if len(shortest) != n or np.any(shortest < NO_TOUR):
            raise bad(f"'tour.shortest' must give one length per room ({n})")
        shortest = tuple(int(v) for v in shortest)
    values.setflags(write=False)
    return TourValues(tour, values, shortest)


def _positions(value: Any, n_rooms: int, bad: Callable[[str], PolicyError]) -> tuple[tuple[float, float], ...] | None:
    """A policy's optional 'positions': one finite [x, y] per room."""
    if value is None:
        return None
    if not isinstance(value, list) or len(value) != n_rooms:
        raise bad(f"'positions' must list one [x, y] per room ({n_rooms})")
    points = []
    for point in value:
        if not (
            isinstance(point, list)
            and len(point) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in point)
        ):
            raise bad("'positions' must hold pairs of finite numbers")
        points.append((float(point[0]), float(point[1])))
    return tuple(points)


HEADER_BYTES = 1 << 16
"""How much of a policy file ``peek_apartment`` reads: its ``apartment`` field comes first."""


def policy_field(path: str | Path, key: str, limit: int = HEADER_BYTES) -> Any:
    """The top-level field ``key`` of the policy file at ``path``, read from the file's first ``limit``
    bytes only and not checked; None when there is no such regular file or no such field there.

    For what needs one field of a file of any size, quickly and without failing: whose policy a save
    replaces (``peek_apartment``), the room names shell completion offers.
    """
    try:
        # Without blocking: a FIFO at ``path`` must not wait for a writer (it is refused just below).
        handle = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except (OSError, ValueError):
        return None
    try:
        if not stat.S_ISREG(os.fstat(handle).st_mode):
            return None
        chunks, total = [], 0
        while total < limit:
            chunk = os.read(handle, min(1 << 20, limit - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        head = b"".join(chunks).decode("utf-8", errors="replace")
    except OSError:
        return None
    finally:
        os.close(handle)
    name = json.dumps(key) + ":"
    start = head.find(name)
    if start < 0:
        return None
    try:
        value, _ = json.JSONDecoder().raw_decode(head, start + len(name) + 1)
    except (ValueError, RecursionError):
        return None
    return value


def peek_apartment(path: str | Path) -> dict[str, Any] | None:
    """The ``apartment`` field of the policy file at ``path`` (name, source, path, sha256), read from the
    file's first ``HEADER_BYTES`` only; None when there is no such regular file or no such field there.

    For telling whose policy a save replaces without reading (and checking) a file of any size.
    """
    value = policy_field(path, "apartment")
    return value if isinstance(value, dict) else None
