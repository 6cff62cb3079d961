"""dusty from Python: load an apartment, train or solve it, and read the result by room name.

A thin layer on the run layer (``dusty_cli.run``): ``train`` and ``solve`` call the
same functions as ``dusty train`` and ``dusty solve``, with the settings as keyword
arguments where the commands take flags, so a script gets what a command computes.
``Result`` reads the policy the way ``--json`` shows it (the same helpers build both).
Nothing here prints or exits; every problem is a ``DustyError`` subclass.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypedDict, Unpack

from dusty_cli import run
from dusty_cli.errors import SettingsError
from dusty_cli.learning import policy as _policy
from dusty_cli.learning.kernels import Kernel
from dusty_cli.model.apartment import Apartment, ByName
from dusty_cli.model.settings import SETTING_NAMES, Settings, check_setting
from dusty_cli.names import find_room, suggestion
from dusty_cli.text import render


class TrainSettings(TypedDict, total=False):
    """The settings ``train`` takes as keyword arguments: the flags of ``dusty train``, by their Python names.

    Each one given (and not None) overrides the apartment file's ``training`` section, which
    overrides the defaults, as flags do. ``epsilon_decay`` and ``alpha_decay`` are
    ``"none"``, ``"linear"`` or ``"exponential"``; ``learner`` is ``"q"`` (the default), ``"sarsa"``,
    ``"expected-sarsa"`` or ``"double-q"``.
    """

    alpha: float
    gamma: float
    episodes: int
    max_steps: int
    seed: int
    epsilon: float
    epsilon_decay: str
    epsilon_min: float
    alpha_decay: str
    alpha_min: float
    until_converged: bool
    tol: float
    check_every: int | None
    learner: str


@dataclass(frozen=True)
class Convergence:
    """How a trained table compared with the exact one: the fields of ``convergence`` in ``train --json``."""

    max_error: float
    """Largest difference between the learned and the exact normalized values."""
    optimal_rooms: int
    """Rooms that can reach dust and whose greedy move is optimal."""
    rooms: int
    """Rooms that can reach dust."""
    cannot_reach: int
    """Rooms from which no dust can be reached (counted apart)."""
    episodes_run: int

    @property
    def reaching_rooms(self) -> int:
        """``rooms`` by the solver's name for it (a count, where ``Result.rooms`` holds names)."""
        return self.rooms

    @property
    def all_optimal(self) -> bool:
        return self.optimal_rooms == self.rooms

    @classmethod
    def of(cls, fields: Mapping[str, Any]) -> Convergence:
        """From ``Convergence.as_dict()`` of the solver, or the ``quality`` saved in a policy file."""
        return cls(
            max_error=float(fields["max_error"]),
            optimal_rooms=int(fields["optimal_rooms"]),
            rooms=int(fields["rooms"]),
            cannot_reach=int(fields["cannot_reach"]),
            episodes_run=int(fields["episodes_run"]),
        )


@dataclass(frozen=True, eq=False)
class Result:
    """A trained, solved or loaded policy, read by room name.

    ``q``, ``next`` and ``route`` give exactly what ``--json`` prints under ``q``, ``next``
    and ``routes``.
    """

    policy: _policy.Policy
    """The underlying index-based policy (what ``save`` writes)."""
    convergence: Convergence | None = None
    """How training compared with the exact table (None for ``solve``, or a policy trained without it)."""
    report: run.TrainReport | None = None
    """The run layer's report of a training (None for ``solve`` and ``load_policy``)."""

    def __repr__(self) -> str:
        return f"<dusty Result: {self.apartment!r}, {self.policy.n_rooms} rooms>"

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
    def q(self) -> dict[str, dict[str, float]]:
        """``{from_room: {to_room: normalized value}}`` for every move, as ``train --json``'s ``q``."""
        return render.table_json(self.policy)

    @property
    def next(self) -> dict[str, str | None]:
        """Each room's best next room (None where no move has a positive value), as ``--json``'s ``next``."""
        return render.next_json(self.policy)

    def route(self, room: str) -> list[str]:
        """The greedy route from ``room`` (matched loosely), starting with it, as in ``--json``'s ``routes``."""
        return render.route_names(self.policy, self.policy.route(self._index(room)))

    def best(self, room: str) -> list[str]:
        """Every best next room from ``room``: the best move and those tied with it, in room order."""
        return [self.policy.rooms[i] for i in self.policy.best_moves(self._index(room))]

    def save(self, path: str | Path) -> None:
        """Write the policy file ``dusty route`` reads (atomically)."""
        _policy.save_policy(self.policy, path)

    def _index(self, room: str) -> int:
        index = find_room(self.policy.rooms, room)
        if index is None:
            raise run.UnknownRoom(room, suggestion(room, self.policy.rooms))
        return index


def load(path: str | Path) -> Apartment:
    """Read and check the apartment file at ``path`` with every check of the command line.

    Room names by name are in ``apartment.by_name`` (``rooms``, ``dusty``, ``doors``,
    ``positions``); the fields of ``Apartment`` itself are index-based. Raises
    ``ApartmentError`` (a ``DustyError``) for a file that cannot be used.
    """
    return run.apartment_of(Path(path))


def train(apartment: Apartment | str | Path, *, kernel: Kernel = "auto", **settings: Unpack[TrainSettings]) -> Result:
    """Train on ``apartment`` as ``dusty train`` does, compared with the exact table; nothing is saved.

    ``settings`` are the flags of ``dusty train`` as keyword arguments (``alpha=0.5``,
    ``until_converged=True``, ...); a setting left out or None comes from the file's
    ``training`` section, then the defaults. An unknown or invalid one raises ``SettingsError``.
    """
    report = run.train(apartment, _checked(settings), kernel=kernel)
    convergence = Convergence.of(report.convergence.as_dict()) if report.convergence is not None else None
    return Result(report.policy, convergence, report)


def solve(apartment: Apartment | str | Path, gamma: float | None = None) -> Result:
    """The exact table ``dusty solve`` computes; ``gamma`` None takes the file's, else 0.95."""
    report = run.solve(apartment, _checked({"gamma": gamma}))
    return Result(report.policy)


def load_policy(path: str | Path) -> Result:
    """Read a policy file written by ``dusty train`` or ``Result.save``; raises ``PolicyError``."""
    policy = _policy.load_policy(path)
    quality = policy.quality
    return Result(policy, Convergence.of(quality) if quality is not None else None)


def _checked(settings: Mapping[str, Any]) -> dict[str, Any]:
    """Each given setting checked alone, as a flag is; unknown names refused with the closest one."""
    checked: dict[str, Any] = {}
    for name, value in settings.items():
        if name not in SETTING_NAMES:
            hint = suggestion(name, SETTING_NAMES, noun="settings", limit=len(SETTING_NAMES))
            raise SettingsError(f"unknown setting '{name}'; {hint}", (name,))
        checked[name] = None if value is None else check_setting(name, value)
    return checked


__all__ = ["ByName", "Convergence", "Kernel", "Result", "TrainSettings", "load", "load_policy", "solve", "train"]
