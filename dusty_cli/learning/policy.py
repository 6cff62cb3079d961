"""Learned values and what follows from them: normalization, greedy routes, whose apartment they are.

A ``Policy`` keeps the raw Q value of every move (the reward graph's slots) with
the facts needed to use it later without the apartment file: room names, the
dusty rooms, the settings and where it came from. ``policy_file`` saves and loads it.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from dusty_cli import __version__
from dusty_cli.learning.values import greedy_slots, normalize
from dusty_cli.model.settings import Settings
from dusty_cli.reading.files import NotARegularFile, TooBig, read_bounded

if TYPE_CHECKING:
    from dusty_cli.learning.solver import Convergence
    from dusty_cli.learning.tours import TourRoute, TourValues
    from dusty_cli.learning.trainer import Training
    from dusty_cli.model.apartment import Apartment

DECIMALS = 4
"""Values are shown, and greedy ties are judged, at this many decimals."""

FORMAT = "dusty-policy"
FORMAT_VERSION = 2
"""Version 2 adds ``apartment.path``, the apartment file's absolute path; version 1 files still load."""
READABLE_VERSIONS = (1, 2)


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
    tour: TourValues | None = None
    """With ``clean: all``: every state's values; ``q`` then holds the start states' (``model.tour``)."""
    _norm: dict[str, Any] = field(default_factory=dict, repr=False)

    @classmethod
    def from_training(
        cls, apartment: Apartment, training: Training, settings: Settings, convergence: Convergence | None = None
    ) -> Policy:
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
        apartment: Apartment,
        q: np.ndarray,
        settings: Settings,
        *,
        steps: int = 0,
        episodes: int = 0,
        tie_tolerance: float | None = None,
        quality: Mapping[str, Any] | None = None,
        shortest: tuple[int, ...] | None = None,
    ) -> Policy:
        """A policy of the given per-move values (learned, exact, or zeros) on ``apartment``; with
        ``clean: all``, ``q`` holds every state's values and ``shortest`` the exact tour lengths."""
        rewards = apartment.rewards
        tour = None
        if apartment.clean == "all":
            from dusty_cli.learning.tours import TourValues

            tour = TourValues(apartment.tour, q, shortest)
            q = apartment.tour.start_values(q, rewards.indptr)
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
            tour=tour,
        )

    @property
    def n_rooms(self) -> int:
        return len(self.rooms)

    @property
    def doors(self) -> tuple[tuple[int, int], ...]:
        """The doors as room pairs ``(a, b)`` with ``a < b``, read from the moves (stay moves left out)."""
        pairs = self.door_array()
        return tuple(zip(pairs[:, 0].tolist(), pairs[:, 1].tolist()))

    def door_array(self) -> np.ndarray:
        """``doors`` as a ``(doors, 2)`` int64 array, in the same order."""
        source = np.repeat(np.arange(self.n_rooms), np.diff(self.indptr))
        forward = source < self.target
        return np.stack([source[forward], self.target[forward]], axis=1).astype(np.int64)

    def normalized(self) -> np.ndarray:
        """Q / max Q per move; all zeros while nothing has been learned."""
        if "q" not in self._norm:
            self._norm["q"] = normalize(self.q) if self.tour is None else self.tour.start_normalized(self.indptr)
        values: np.ndarray = self._norm["q"]
        return values

    def row(self, room: int) -> dict[int, float]:
        """Normalized value of each move out of ``room``, keyed by target room."""
        lo, hi = int(self.indptr[room]), int(self.indptr[room + 1])
        values = self.normalized()
        return {int(self.target[i]): float(values[i]) for i in range(lo, hi)}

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
        chosen_next: list[int] = self._norm["next"]
        return chosen_next

    def path(self, start: int) -> tuple[tuple[int, ...], str]:
        """The rooms of the greedy walk from ``start`` and its outcome (see ``Route``); O(its length)."""
        if self.tour is not None:
            walked = self.tour.route(start)
            return walked.rooms, walked.outcome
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

    def route(self, start: int) -> Route | TourRoute:
        """Follow the best move from ``start`` until dust, a loop or a dead end, noting ties
        (with ``clean: all``, the tour until everything is clean: a ``TourRoute``)."""
        if self.tour is not None:
            return self.tour.route(start)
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
        dusty: set[int] = self._norm["dusty"]
        return dusty

    def routes(self) -> list[Route | TourRoute]:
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
            **({"tour": self.tour_json()} if self.tour is not None else {}),
        }

    def tour_json(self) -> dict[str, Any]:
        """The policy file's ``tour`` (``clean: all``): every state's raw values and the exact tour lengths."""
        assert self.tour is not None
        shortest = self.tour.shortest
        return {
            "clean": "all",
            "q": self.tour.q.tolist(),
            **({"shortest": list(shortest)} if shortest is not None else {}),
        }

    def belongs_to(self, apartment: Apartment) -> bool:
        """Was this policy trained on ``apartment``? See ``trained_on``."""
        return trained_on(self.digest, self.apartment_path or self.source, apartment)

    def is_stale(self, apartment: Apartment | None = None) -> bool:
        """True when the apartment file it was trained on has changed since: ``apartment`` (of the
        same file) has other contents, or, without it, the file at its recorded path does.

        The file is found by its absolute path (for a version 1 policy, which has only the path as
        typed, from the current directory). Only a regular file is read, never more than the
        apartment limit, so a path that now names a FIFO, a device or a pipe neither hangs
        nor grows: an apartment read from a pipe has no stale check.
        """
        if apartment is not None:
            return self.digest != apartment.digest
        from dusty_cli.model.apartment import MAX_FILE_BYTES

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


def trained_on(digest: str | None, recorded_path: str | None, apartment: Apartment) -> bool:
    """The rule of whose a policy is: trained on ``apartment`` when it has the same file contents
    (``digest``), or is of the same file (its recorded absolute path; a version 1 policy's path as
    typed, from the current directory), changed since or not."""
    if digest and digest == apartment.digest:
        return True
    if not recorded_path:
        return False
    try:
        return Path(recorded_path).resolve() == Path(apartment.path or apartment.source).resolve()
    except (OSError, RuntimeError, ValueError):
        return False


SUMMARY_ROUTES = 5
"""How many routes a summary of a big apartment shows, from evenly spaced rooms."""


def summary_rooms(n_rooms: int, count: int = SUMMARY_ROUTES) -> list[int]:
    """``count`` evenly spaced rooms, first and last included: the start rooms of a summary's routes."""
    if n_rooms <= count:
        return list(range(n_rooms))
    return sorted({round(i * (n_rooms - 1) / (count - 1)) for i in range(count)})
