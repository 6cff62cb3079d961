"""dusty from Python: load an apartment, train or solve it, and read the result by room name.

A thin layer on the run layer (``dusty_cli.run``): ``train`` and ``solve`` call the
same functions as ``dusty train`` and ``dusty solve``, with the settings as keyword
arguments where the commands take flags, so a script gets what a command computes.
``Result`` reads the policy by room name the way ``--json`` shows it (the learning
stage's ``by_name`` functions build both). Nothing here prints or exits; every problem
is a ``DustyError`` subclass whose message names this API's arguments, not flags.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property, partial
from pathlib import Path
from typing import Any, Literal, TypedDict, TypeVar, Unpack

from dusty_cli import run
from dusty_cli.errors import (
    ArgumentTypeError,
    NoBestMove,
    NoDoor,
    PolicyError,
    SettingsError,
    UnknownRoom,
    UsageError,
)
from dusty_cli.learning import policy as policies
from dusty_cli.learning import policy_file
from dusty_cli.learning.by_name import next_by_name, q_by_name, route_names, tour_by_name
from dusty_cli.learning.kernel_names import Kernel
from dusty_cli.learning.solver import Convergence
from dusty_cli.learning.tours import TourRoute
from dusty_cli.model.apartment import Apartment, ByName
from dusty_cli.model.settings import SETTING_NAMES, Decay, Learner, Settings, check_setting
from dusty_cli.names import listing, printable, room_index, suggestion

DecayName = Literal["none", "linear", "exponential"]
"""The values of ``epsilon_decay`` and ``alpha_decay`` (``model.settings.Decay``'s)."""
LearnerName = Literal["q", "sarsa", "expected-sarsa", "double-q"]
"""The values of ``learner`` (``model.settings.Learner``'s)."""
CleanRule = Literal["first", "all"]
"""When an episode ends: at the first dust (``first``) or once every dusty room is clean (``all``, a tour)."""


class TrainSettings(TypedDict, total=False):
    """The settings ``train`` takes as keyword arguments: the flags of ``dusty train``, by their Python names.

    Each one given (and not None) overrides the apartment file's ``training`` section, which
    overrides the defaults, as flags do. ``epsilon_decay`` and ``alpha_decay`` are
    ``"none"``, ``"linear"`` or ``"exponential"``; ``learner`` is ``"q"`` (the default), ``"sarsa"``,
    ``"expected-sarsa"`` or ``"double-q"``.
    """

    alpha: float | None
    gamma: float | None
    episodes: int | None
    max_steps: int | None
    seed: int | None
    epsilon: float | None
    epsilon_decay: DecayName | Decay | None
    epsilon_min: float | None
    alpha_decay: DecayName | Decay | None
    alpha_min: float | None
    until_converged: bool | None
    tol: float | None
    check_every: int | None
    learner: LearnerName | Learner | None


V = TypeVar("V")


class RoomMap(Mapping[str, V]):
    """A read-only mapping by room name that matches names as ``Result.route`` does.

    ``"Living-Room"`` finds ``"living room"``; a name that is no room raises ``UnknownRoom``
    (a ``DustyError`` and a ``KeyError``) with the closest room. A room that is known but has
    no entry raises what ``missing`` makes of its name (a ``KeyError`` too).
    Iteration, ``len`` and ``==`` are those of the plain dict of its entries.
    """

    def __init__(
        self, rooms: tuple[str, ...], entries: dict[str, V], missing: Callable[[str], KeyError] = KeyError
    ) -> None:
        self._rooms, self._entries, self._missing = rooms, entries, missing

    def __getitem__(self, room: str) -> V:
        if room in self._entries:
            return self._entries[room]
        if not isinstance(room, str):
            raise room_error(room, self._rooms)
        name = self._rooms[room_index(self._rooms, room)]
        if name not in self._entries:
            raise self._missing(name)
        return self._entries[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return repr(self._entries)


def no_door(origin: str, row: Mapping[str, float], to: str) -> KeyError:
    """What ``q[origin][to]`` raises where no door leads from ``origin`` into ``to``."""
    moves = f"the moves from it are to {listing([repr_name(room) for room in row], 12)}" if row else "it has no doors"
    return NoDoor(f"no door leads from {repr_name(origin)} into {repr_name(to)}; {moves}")


def repr_name(room: str) -> str:
    """A room's name as a message quotes it: ``'kitchen'``, control characters escaped."""
    return f"'{printable(room)}'"


def no_best_move(room: str) -> KeyError:
    """What ``next[room]`` raises for a room in ``Result.stuck``."""
    return NoBestMove(
        f"{repr_name(room)} has no best next room: no move from it has a positive value (no dust can be "
        "reached from it, or training has not valued its moves yet); Result.stuck lists such rooms"
    )


def room_error(room: object, rooms: tuple[str, ...]) -> KeyError:
    """What looking up something that is not a room's name raises: ``UnknownRoom``, naming the type."""
    return UnknownRoom(
        printable(repr(room)), f"rooms are named by text (str), not {type(room).__name__}; {suggestion('', rooms)}"
    )


@dataclass(frozen=True, eq=False)
class Result:
    """A solved or loaded policy, read by room name (``train`` gives a ``TrainResult``).

    ``q``, ``next`` and ``route`` give what ``--json`` prints under ``q``, ``next`` and
    ``routes``, and accept room names as loosely as the command line does.
    """

    policy: policies.Policy
    """The underlying index-based policy (what ``save`` writes)."""

    def __repr__(self) -> str:
        return f"<dusty {type(self).__name__}: {self.apartment!r}, {self.policy.n_rooms} rooms>"

    @property
    def apartment(self) -> str:
        """The name of the apartment the policy belongs to."""
        return self.policy.apartment

    @property
    def rooms(self) -> tuple[str, ...]:
        return self.policy.rooms

    @property
    def dusty(self) -> tuple[str, ...]:
        return tuple(self.policy.rooms[i] for i in self.policy.dusty)

    @property
    def settings(self) -> Settings:
        """The settings the policy was made with (for ``solve``, gamma is the one that counts)."""
        return self.policy.settings

    @property
    def quality(self) -> Mapping[str, float] | None:
        """How the table compared with the exact one when it was trained, as saved in the policy file
        (``Convergence.as_dict()``: max_error, optimal_rooms, rooms, cannot_reach, episodes_run), or None."""
        return self.policy.quality

    @cached_property
    def q(self) -> Mapping[str, Mapping[str, float]]:
        """``{from_room: {to_room: normalized value}}`` for every move, as ``train --json``'s ``q``."""
        rows, rooms = q_by_name(self.policy), self.rooms
        return RoomMap(rooms, {room: RoomMap(rooms, row, partial(no_door, room, row)) for room, row in rows.items()})

    @cached_property
    def next(self) -> Mapping[str, str]:
        """Each room's best next room, as ``--json``'s ``next``; the rooms without one are ``stuck``.

        ``next[room]`` of a stuck room raises ``NoBestMove`` (a ``KeyError``); ``next.get(room)`` is None.
        """
        entries = {room: after for room, after in self._next_or_none.items() if after is not None}
        return RoomMap(self.rooms, entries, no_best_move)

    @property
    def stuck(self) -> tuple[str, ...]:
        """The rooms without a best next room (None in ``--json``'s ``next``): no move from them has a positive
        value, because no dust can be reached from them or training has not valued their moves."""
        return tuple(room for room, after in self._next_or_none.items() if after is None)

    @cached_property
    def _next_or_none(self) -> dict[str, str | None]:
        return next_by_name(self.policy)

    def route(self, room: str) -> list[str]:
        """The greedy route from ``room`` (matched loosely), starting with it, as in ``--json``'s ``routes``
        (with ``clean: all``, the tour's rooms until everything is clean)."""
        return route_names(self.policy, self.policy.route(self._index(room, "route")))

    @property
    def clean(self) -> CleanRule:
        """The rule the policy was made with: ``"all"`` (tours) or ``"first"``."""
        return "all" if self.policy.tour is not None else "first"

    def tour(self, room: str) -> dict[str, Any]:
        """With ``clean: all``: the greedy tour from ``room`` as ``--json``'s ``tours`` give it (``route``,
        ``cleaned``, ``moves``, ``outcome``, ``shortest``, ``is_shortest``)."""
        start = self._index(room, "tour")
        route = self.policy.route(start)
        if not isinstance(route, TourRoute):
            raise UsageError(
                "Result.tour: this policy ends at the first dust (clean='first'); train or solve with clean='all'"
            )
        return tour_by_name(self.policy, route)

    def best(self, room: str) -> list[str]:
        """Every best next room from ``room``: the best move and those tied with it, in room order."""
        return [self.policy.rooms[i] for i in self.policy.best_moves(self._index(room, "best"))]

    def save(self, path: str | Path) -> None:
        """Write the policy file ``dusty route`` reads (atomically)."""
        try:
            policy_file.save_policy(self.policy, _path(path, "Result.save", "path"))
        except PolicyError as error:
            raise reworded(error, SAVE_REMEDIES) from None

    def _index(self, room: object, method: str) -> int:
        if not isinstance(room, str):
            raise ArgumentTypeError(f"Result.{method}: room must be a room's name (str), not {kind(room)}")
        return room_index(self.rooms, room)


@dataclass(frozen=True, eq=False, repr=False)
class TrainResult(Result):
    """A trained policy, with how it compared with the exact table (``train`` always compares)."""

    convergence: Convergence
    """The solver's comparison: ``max_error``, ``optimal_rooms``, ``reaching_rooms``, ``all_optimal``, per-room ``optimal``."""
    report: run.TrainReport
    """The run layer's report of the training, as ``dusty train`` renders it."""


def load(path: str | Path) -> Apartment:
    """Read and check the apartment file at ``path`` with every check of the command line.

    Room names by name are in ``apartment.by_name`` (``rooms``, ``dusty``, ``doors``,
    ``positions``); the fields of ``Apartment`` itself are index-based. Raises
    ``ApartmentError`` (a ``DustyError``) for a file that cannot be used.
    """
    return run.apartment_of(_path(path, "load", "path"))


def train(
    apartment: Apartment | str | Path,
    *,
    kernel: Kernel = "auto",
    clean: CleanRule | None = None,
    **settings: Unpack[TrainSettings],
) -> TrainResult:
    """Train on ``apartment`` as ``dusty train`` does, compared with the exact table; nothing is saved.

    ``settings`` are the flags of ``dusty train`` as keyword arguments (``alpha=0.5``,
    ``until_converged=True``, ...); a setting left out or None comes from the file's
    ``training`` section, then the defaults. An unknown or invalid one raises ``SettingsError``.
    ``clean`` (``"first"`` or ``"all"``) replaces the file's ``clean``, as ``--clean`` does.
    """
    checked = _apartment(apartment, "train")
    rule = _clean(clean, "train")
    with _clean_said("train"):
        report = run.train(checked, _checked(settings), kernel=kernel, clean=rule)
    assert report.convergence is not None  # compare_exact is run.train's default
    return TrainResult(report.policy, report.convergence, report)


def solve(apartment: Apartment | str | Path, gamma: float | None = None, clean: CleanRule | None = None) -> Result:
    """The exact table ``dusty solve`` computes; ``gamma`` None takes the file's, else 0.95; ``clean`` as for ``train``."""
    checked, rule = _apartment(apartment, "solve"), _clean(clean, "solve")
    with _clean_said("solve"):
        report = run.solve(checked, _checked({"gamma": gamma}), clean=rule)
    return Result(report.policy)


@contextmanager
def _clean_said(function: str) -> Iterator[None]:
    """The run layer's ``--clean all: …`` refusals, worded for the API's ``clean='all'``."""
    try:
        yield
    except UsageError as error:
        text = str(error)
        if not text.startswith("--clean all: "):
            raise
        text = text.removeprefix("--clean all: ").replace("leave out --clean all", "pass clean=None")
        raise UsageError(f"{function}: clean='all': {text}") from None


def _clean(value: object, function: str) -> str | None:
    if value is None or (isinstance(value, str) and value in ("first", "all")):
        return value
    raise UsageError(f"{function}: clean must be 'first' or 'all' (or None for the file's), not {value!r}")


def load_policy(path: str | Path) -> Result:
    """Read a policy file written by ``dusty train`` or ``Result.save``; raises ``PolicyError``."""
    checked = _path(path, "load_policy", "path")
    try:
        return Result(policy_file.load_policy(checked))
    except PolicyError as error:
        apartment_like = Path(checked).suffix.lower() in (".yaml", ".yml")
        raise reworded(error, LOAD_REMEDIES, " (dusty_cli.load reads apartment files)" * apartment_like) from None


# The remedies the policy file's reader and writer give on the command line, and the API's for them.
_WRITTEN_BY = "pass a policy file written by Result.save or 'dusty train'"
SAVE_REMEDIES = {
    "choose another --out": "pass Result.save another path",
    "choose another place with --out": "pass Result.save another path",
}
LOAD_REMEDIES = {
    "pass the policy's JSON file with --policy": "pass load_policy the policy's JSON file",
    "retrain to replace it": _WRITTEN_BY,
    "pass a file written by 'dusty train'": _WRITTEN_BY,
}


def reworded(error: PolicyError, remedies: Mapping[str, str], note: str = "") -> PolicyError:
    """``error`` with the command line's remedy at the end of its message replaced by the API's (same class)."""
    message = str(error)
    for cli, api in sorted(remedies.items(), key=lambda item: -len(item[0])):  # the longest ending first
        if message.endswith(cli):
            return type(error)(message[: -len(cli)] + api + note)
    return error


def kind(value: object) -> str:
    """The type of ``value`` as a message names it: ``None``, ``dict``, ``int``."""
    return "None" if value is None else type(value).__name__


def _path(value: object, function: str, parameter: str) -> str | Path:
    if isinstance(value, str):
        return value
    if isinstance(value, os.PathLike):
        return Path(value)
    raise ArgumentTypeError(f"{function}: {parameter} must be a file's path (str or pathlib.Path), not {kind(value)}")


def _apartment(value: object, function: str) -> Apartment | str | Path:
    if isinstance(value, Apartment):
        return value
    if isinstance(value, (str, os.PathLike)):
        return _path(value, function, "apartment")
    raise ArgumentTypeError(
        f"{function}: apartment must be an Apartment (from dusty_cli.load) or an apartment file's path "
        f"(str or pathlib.Path), not {kind(value)}"
    )


def _checked(settings: Mapping[str, object]) -> dict[str, object]:
    """Each given setting checked alone, as a flag is; unknown names refused with the closest one."""
    checked: dict[str, object] = {}
    for name, value in settings.items():
        if name not in SETTING_NAMES:
            hint = suggestion(name, SETTING_NAMES, noun="settings", limit=len(SETTING_NAMES))
            raise SettingsError(f"unknown setting '{name}'; {hint}", (name,))
        checked[name] = None if value is None else check_setting(name, value)
    return checked


__all__ = [
    "ByName",
    "Convergence",
    "DecayName",
    "Kernel",
    "LearnerName",
    "Result",
    "RoomMap",
    "TrainResult",
    "TrainSettings",
    "load",
    "load_policy",
    "solve",
    "train",
]
