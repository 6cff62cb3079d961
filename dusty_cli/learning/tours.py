"""Values of a ``clean: all`` task (``model.tour``): tours, their lengths, and how a learned table compares.

A ``TourValues`` keeps the raw value of every move of the augmented graph; the ``Policy`` that holds it
shows the start states' values in its table (``Tour.start_values``) and walks tours with it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dusty_cli.learning.solver import Convergence, compare
from dusty_cli.learning.values import max_error, normalize
from dusty_cli.model.tour import Tour

if TYPE_CHECKING:
    from dusty_cli.model.apartment import Apartment

NO_TOUR = -1
"""The length ``shortest`` gives a start room from which no tour cleans everything."""


@dataclass(frozen=True)
class TourRoute:
    """The greedy tour from one room: its rooms, where it cleaned, and how it ended."""

    rooms: tuple[int, ...]
    outcome: str
    """``clean`` (every dusty room cleaned), ``already clean`` (the start was the only dust),
    ``loop`` (a state came back) or ``no path`` (a state without a move of positive value)."""
    cleaned: tuple[int, ...]
    """The positions in ``rooms`` where a dusty room was cleaned (0 for a dusty start room)."""
    dirty: tuple[tuple[int, ...], ...]
    """The dirty set in each state of the walk (after the room is entered)."""
    shortest: int | None = None
    """The shortest tour from this room per the exact solution (``NO_TOUR`` when none), if known."""
    ties: tuple[tuple[int, tuple[int, ...]], ...] = ()

    @property
    def moves(self) -> int:
        return len(self.rooms) - 1

    @property
    def is_shortest(self) -> bool | None:
        if self.shortest is None:
            return None
        return self.outcome in ("clean", "already clean") and self.moves == self.shortest


@dataclass(frozen=True, eq=False)
class TourValues:
    """The raw values of every move of ``tour`` (aligned with ``tour.rewards``) and the exact tour lengths."""

    tour: Tour
    q: np.ndarray
    shortest: tuple[int, ...] | None = None
    """Per start room, the shortest tour's moves per the exact solution (``NO_TOUR``: none), if known."""

    def route(self, start: int) -> TourRoute:
        return tour_route(self.tour, self.q, start, self.shortest)

    def start_normalized(self, plain_indptr: np.ndarray) -> np.ndarray:
        """The start states' values over the largest value of every state, aligned with the plain moves."""
        return self.tour.start_values(normalize(self.q), plain_indptr)


def tour_route(tour: Tour, q: np.ndarray, start: int, shortest: tuple[int, ...] | None = None) -> TourRoute:
    """The greedy walk from ``start``'s start state (at most one visit per state), as rooms and cleanings."""
    states, outcome = tour.walk(q, start)
    rooms = tuple(tour.room_of(s) for s in states)
    dirty = tuple(tour.dirty(s) for s in states)
    everything = tuple(tour.dusty)
    cleaned = tuple(i for i in range(len(states)) if len(dirty[i]) < len((everything, *dirty)[i]))
    if outcome == "clean" and len(states) == 1:
        outcome = "already clean"
    return TourRoute(rooms, outcome, cleaned, dirty, shortest[start] if shortest is not None else None)


def shortest_tours(tour: Tour, exact: np.ndarray) -> tuple[int, ...]:
    """Per start room, the moves of the exact solution's greedy tour (every greedy tour of Q* is a
    shortest one: its value is gamma ** (moves - 1)); ``NO_TOUR`` where no tour cleans everything."""
    lengths = []
    for start in range(tour.n_rooms):
        states, outcome = tour.walk(exact, start)
        lengths.append(len(states) - 1 if outcome == "clean" else NO_TOUR)
    return tuple(lengths)


def compare_tours(tour: Tour, learned: np.ndarray, exact: np.ndarray, episodes_run: int) -> Convergence:
    """How a learned table compares with the exact one, per start room: is its greedy tour a shortest
    tour? Rooms from which no tour cleans everything are counted apart, as ``solver.compare`` does."""
    best = shortest_tours(tour, exact)
    optimal, reachable = [], []
    for start in range(tour.n_rooms):
        route = tour_route(tour, learned, start, best)
        reachable.append(best[start] != NO_TOUR)
        optimal.append(bool(route.is_shortest))
    return Convergence(
        max_error=max_error(normalize(learned), normalize(exact)),
        optimal=tuple(optimal),
        reachable=tuple(reachable),
        episodes_run=episodes_run,
    )


def judge(apartment: Apartment, learned: np.ndarray, exact: np.ndarray, episodes: int) -> Convergence:
    """How a learned table compares with the exact one: first moves (``clean: first``) or tours (``all``)."""
    if apartment.clean == "all":
        return compare_tours(apartment.tour, learned, exact, episodes)
    return compare(apartment.rewards, learned, exact, episodes, apartment.dusty)
