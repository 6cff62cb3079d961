"""Learned values and what follows from them: normalization, greedy routes, save and load.

A ``Policy`` keeps the raw Q value of every move (the reward graph's slots) with
the facts needed to use it later without the apartment file: room names, the
dusty rooms, the settings and where it came from.
"""

from __future__ import annotations

import errno
import hashlib
import json
import math
import os
import stat
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from dusty_cli import __version__
from dusty_cli.errors import PolicyError, SettingsError
from dusty_cli.learning.values import greedy_slots, normalize
from dusty_cli.model.settings import SETTING_NAMES, Settings, check_setting
from dusty_cli.names import printable
from dusty_cli.reading.files import NotARegularFile, TooBig, kind_of, read_bounded, reason, write_atomic
from dusty_cli.reading.jsontext import json_text

DECIMALS = 4
"""Values are shown, and greedy ties are judged, at this many decimals."""

FORMAT = "dusty-policy"
FORMAT_VERSION = 2
"""Version 2 adds ``apartment.path``, the apartment file's absolute path; version 1 files still load."""
READABLE_VERSIONS = (1, 2)

MAX_POLICY_BYTES = 256 * 1024 * 1024
"""Policy files larger than this (256 MiB) are refused before reading; the policy of the largest
apartment dusty reads (1,000,000 rooms, 2,000,000 doors) stays well below it."""


class PolicyNotFound(PolicyError):
    """There is no policy file at the given path."""


@dataclass(frozen=True)
class Route:
    """The greedy walk from one room.

    ``outcome`` is ``"dust"`` (it reaches a dusty room), ``"already there"``
    (it starts in one), ``"loop"`` (it comes back to a room it visited) or
    ``"no path"`` (a room on the way has no move with a positive value).
    ``ties`` lists, for each room where several moves are equally good at
    ``DECIMALS`` decimals, that room and all of those moves' target rooms.
    """

    rooms: tuple[int, ...]
    outcome: str
    ties: tuple[tuple[int, tuple[int, ...]], ...] = ()

    @property
    def moves(self) -> int:
        return len(self.rooms) - 1


@dataclass(frozen=True, eq=False)
class Policy:
    """Raw learned values per move, with the apartment facts needed to use them."""

    apartment: str
    rooms: tuple[str, ...]
    dusty: tuple[int, ...]
    indptr: np.ndarray
    target: np.ndarray
    q: np.ndarray
    settings: Settings
    steps: int
    episodes: int
    source: str | None = None
    digest: str | None = None
    apartment_path: str | None = None
    """The apartment file's absolute path, for the stale check; None when it came from a pipe or a device."""
    version: str = __version__
    tie_tolerance: float | None = None
    """Moves within this of the best normalized value tie; None: equal at ``DECIMALS`` decimals."""
    positions: tuple[tuple[float, float], ...] | None = None
    """Each room's ``(x, y)`` from the apartment file, if it gave them (for the map of a grid plan)."""
    quality: Mapping[str, Any] | None = None
    """How the table compared with the exact one when it was trained (``Convergence.as_dict``), if it was."""
    _norm: dict = field(default_factory=dict, repr=False)

    @classmethod
    def from_training(cls, apartment, training, settings: Settings, convergence=None) -> Policy:
        """The policy a training run learned; ``convergence`` (if the run was compared) is kept as its quality."""
        return cls.from_values(
            apartment,
            training.q,
            settings,
            steps=training.steps,
            episodes=training.episodes,
            quality=MappingProxyType(convergence.as_dict()) if convergence is not None else None,
        )

    @classmethod
    def from_values(
        cls,
        apartment,
        q: np.ndarray,
        settings: Settings,
        *,
        steps: int = 0,
        episodes: int = 0,
        tie_tolerance: float | None = None,
        quality: Mapping[str, Any] | None = None,
    ) -> Policy:
        """A policy of the given per-move values (learned, exact, or zeros) on ``apartment``."""
        rewards = apartment.rewards
        return cls(
            apartment=apartment.name,
            rooms=apartment.rooms,
            dusty=tuple(sorted(apartment.dusty)),
            indptr=rewards.indptr,
            target=rewards.target,
            q=q,
            settings=settings,
            steps=steps,
            episodes=episodes,
            source=apartment.source,
            digest=apartment.digest,
            apartment_path=apartment.path,
            tie_tolerance=tie_tolerance,
            positions=apartment.positions,
            quality=quality,
        )

    @property
    def n_rooms(self) -> int:
        return len(self.rooms)

    @property
    def doors(self) -> tuple[tuple[int, int], ...]:
        """The doors as room pairs ``(a, b)`` with ``a < b``, read from the moves (stay moves left out)."""
        source = np.repeat(np.arange(self.n_rooms), np.diff(self.indptr))
        forward = source < self.target
        return tuple(zip(source[forward].tolist(), self.target[forward].tolist()))

    def normalized(self) -> np.ndarray:
        """Q / max Q per move; all zeros while nothing has been learned."""
        if "q" not in self._norm:
            self._norm["q"] = normalize(self.q)
        return self._norm["q"]

    def row(self, room: int) -> dict[int, float]:
        """Normalized value of each move out of ``room``, keyed by target room."""
        lo, hi = int(self.indptr[room]), int(self.indptr[room + 1])
        values = self.normalized()
        return {int(self.target[i]): float(values[i]) for i in range(lo, hi)}

    def dense(self) -> np.ndarray:
        """The normalized N x N table, NaN where there is no move. For small apartments."""
        table = np.full((self.n_rooms, self.n_rooms), np.nan)
        source = np.repeat(np.arange(self.n_rooms), np.diff(self.indptr))
        table[source, self.target] = self.normalized()
        return table

    def best_moves(self, room: int) -> tuple[int, ...]:
        """The greedy next rooms from ``room``: the best and any tied with it (see ``tie_tolerance``),
        in room order, so learned and exact tables list a tie alike. Empty when no move has a positive value."""
        lo, hi = int(self.indptr[room]), int(self.indptr[room + 1])
        if lo == hi:
            return ()
        raw = self.q[lo:hi]
        best = int(np.argmax(raw))
        if raw[best] <= 0:
            return ()
        values = self.normalized()[lo:hi]
        if self.tie_tolerance is None:
            values = np.round(values, DECIMALS)
            close = values == values[best]
        else:
            close = values >= values[best] - self.tie_tolerance
        return tuple(int(self.target[lo + i]) for i in np.flatnonzero(close))

    def greedy_next(self) -> list[int]:
        """For every room, the room its best move leads into (-1 when no move has a positive value).

        The best move is the largest raw value, the first in room order on an exact tie.
        """
        if "next" not in self._norm:
            slots = greedy_slots(self.q, self.indptr)
            chosen = slots >= 0
            following = np.full(self.n_rooms, -1, dtype=np.int64)
            following[chosen] = self.target[slots[chosen]]
            self._norm["next"] = following.tolist()
        return self._norm["next"]

    def path(self, start: int) -> tuple[tuple[int, ...], str]:
        """The rooms of the greedy walk from ``start`` and its outcome (see ``Route``); O(its length)."""
        dusty = self._dusty_set()
        if start in dusty:
            return (start,), "already there"
        following = self.greedy_next()
        path, seen, room = [start], {start}, start
        while True:
            room = following[room]
            if room < 0:
                return tuple(path), "no path"
            path.append(room)
            if room in dusty:
                return tuple(path), "dust"
            if room in seen:
                return tuple(path), "loop"
            seen.add(room)

    def route(self, start: int) -> Route:
        """Follow the best move from ``start`` until dust, a loop or a dead end, noting ties."""
        rooms, outcome = self.path(start)
        ties = []
        for room in rooms[:-1]:  # the last room is dust, a repeat, or has no move
            choices = self.best_moves(room)
            if len(choices) > 1:
                ties.append((room, choices))
        return Route(rooms, outcome, tuple(ties))

    def _dusty_set(self) -> set[int]:
        if "dusty" not in self._norm:
            self._norm["dusty"] = set(self.dusty)
        return self._norm["dusty"]

    def routes(self) -> list[Route]:
        return [self.route(room) for room in range(self.n_rooms)]

    # ------------------------------------------------------------------
    # The file format

    def to_json(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "dusty_version": self.version,
            "apartment": {
                "name": self.apartment,
                "source": self.source,
                "path": self.apartment_path,
                "sha256": self.digest,
            },
            "rooms": list(self.rooms),
            "dusty": [self.rooms[i] for i in self.dusty],
            "settings": self.settings.as_dict(),
            "steps": self.steps,
            "episodes": self.episodes,
            "moves": {"indptr": self.indptr.tolist(), "target": self.target.tolist()},
            "q": self.q.tolist(),
            **({"quality": dict(self.quality)} if self.quality is not None else {}),
            **({"positions": [list(point) for point in self.positions]} if self.positions is not None else {}),
        }

    def is_stale(self) -> bool:
        """True when the apartment file it was trained on exists and has changed since.

        The file is found by its absolute path (for a version 1 policy, which has only the path as
        typed, from the current directory). Only a regular file is read, never more than the
        apartment limit, so a path that now names a FIFO, a device or a pipe neither hangs
        nor grows: an apartment read from a pipe has no stale check.
        """
        from dusty_cli.model.apartment import MAX_FILE_BYTES
        from dusty_cli.reading.files import NotARegularFile, TooBig, read_bounded

        where = self.apartment_path
        if not where or not self.digest:
            return False
        try:
            data, _ = read_bounded(where, MAX_FILE_BYTES, regular_only=True)
        except TooBig:
            return True  # it was at most the limit when it was trained on
        except (OSError, ValueError, NotARegularFile):
            return False
        return hashlib.sha256(data).hexdigest() != self.digest


def save_policy(policy: Policy, path: str | Path) -> None:
    """Write ``policy`` as JSON to ``path`` atomically (never over the apartment file it was trained on).

    ``path`` must be a regular file or not exist yet: a directory, a device, a FIFO or a socket
    there is refused and left alone. A symbolic link is written through (see ``write_atomic``).
    """
    where = printable(str(path))
    if str(path) == "":
        raise PolicyError("the policy path is empty; give a file name")
    try:
        same = policy.source and Path(policy.source).resolve() == Path(path).resolve()
    except (OSError, RuntimeError, ValueError):  # a symbolic link loop: write_atomic says so
        same = False
    if same:
        raise PolicyError(f"{where}: is the apartment file itself, not a place for the policy; choose another --out")
    text = policy_text(policy.to_json())
    try:
        write_atomic(path, text + "\n")
    except (OSError, ValueError) as error:
        cause = reason(error) if isinstance(error, OSError) else "the path holds a NUL character"
        raise PolicyError(f"{where}: cannot write the policy ({cause}); choose another place with --out") from None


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
        positions = _positions(data.get("positions"), len(rooms), bad)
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


def _int_array(value: Any, bad, what: str) -> np.ndarray:
    if not isinstance(value, list) or not all(isinstance(v, int) and not isinstance(v, bool) for v in value):
        raise bad(f"{what} must be a list of whole numbers")
    return np.asarray(value, dtype=np.int64)


SUMMARY_ROUTES = 5
"""How many routes a summary of a big apartment shows, from evenly spaced rooms."""


def summary_rooms(n_rooms: int, count: int = SUMMARY_ROUTES) -> list[int]:
    """``count`` evenly spaced rooms, first and last included: the start rooms of a summary's routes."""
    if n_rooms <= count:
        return list(range(n_rooms))
    return sorted({round(i * (n_rooms - 1) / (count - 1)) for i in range(count)})


def _positions(value: Any, n_rooms: int, bad) -> tuple[tuple[float, float], ...] | None:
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


def peek_apartment(path: str | Path) -> dict[str, Any] | None:
    """The ``apartment`` field of the policy file at ``path`` (name, source, path, sha256), read from the
    file's first ``HEADER_BYTES`` only; None when there is no such regular file or no such field there.

    For telling whose policy a save replaces without reading (and checking) a file of any size.
    """
    try:
        # Without blocking: a FIFO at ``path`` must not wait for a writer (it is refused just below).
        handle = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(handle).st_mode):
            return None
        head = os.read(handle, HEADER_BYTES).decode("utf-8", errors="replace")
    except OSError:
        return None
    finally:
        os.close(handle)
    start = head.find('"apartment":')
    if start < 0:
        return None
    try:
        value, _ = json.JSONDecoder().raw_decode(head, start + len('"apartment":') + 1)
    except ValueError:
        return None
    return value if isinstance(value, dict) else None
