"""``clean: all``: the task of cleaning every dusty room, compiled into an augmented reward graph.

With ``clean: all`` the robot's state is its room and the set of dusty rooms already cleaned.
For ``k`` dusty rooms (bit ``i`` is ``Apartment.dusty[i]``) and ``n`` rooms, state
``room + n * cleaned`` stands for (room, cleaned), so there are ``n * 2**k`` states and the
states ``0 .. n - 1`` are the episodes' starts: each room with every dusty room dirty.

The rule, in one place (``compile_tour``):

- the room the robot is in counts as cleaned: entering a dirty dusty room cleans it, and a
  dusty start room counts as cleaned at once (so with one dusty room, an episode that starts
  there is over before its first move);
- a state's moves are its room's doors, in the room's order (``Apartment.rewards``), each into
  (the door's room, cleaned plus that room when it is dusty);
- the move that cleans the last dirty room earns 1 and ends the episode; every other move 0;
  where there is no door there is no move (the article's -1), exactly as with ``clean: first``;
- a state where everything is clean has no moves, nor does a state no episode can reach (found
  by a breadth-first walk from the starts), so memory is O(2**k * doors) and every move in the
  graph is one an episode can make.

The trainer, every learner, slip (a state slips as its room does) and the exact solver read the
augmented ``Rewards`` unchanged; ``Tour`` turns states back into rooms and dirty sets.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dusty_cli.model.rewards import Rewards

if TYPE_CHECKING:
    from dusty_cli.model.apartment import Apartment

CLEAN_RULES = ("first", "all")
"""``first``: an episode ends at the first dust found (the article's rule, the default); ``all``: a tour."""

MAX_TOUR_DUSTY = 12
"""``clean: all`` takes at most this many dusty rooms (2**12 = 4,096 states per room)."""

MAX_TOUR_MOVES = 8_000_000
"""... and at most this many moves in the augmented graph (2**k x the moves of the apartment): solving
one of 8 million moves takes about 1 GiB (bench/bench_tours.py; a 20 x 20 grid with 12 dusty rooms has 6.2 million)."""


@dataclass(frozen=True, eq=False)
class Tour:
    """The augmented graph of an apartment's ``clean: all`` task (see the module doc)."""

    rewards: Rewards
    """One state per (room, cleaned set); states ``0 .. n_rooms - 1`` are the starts."""
    n_rooms: int
    dusty: tuple[int, ...]
    """The dusty rooms in room order; bit ``i`` of a cleaned set is ``dusty[i]``."""

    @property
    def k(self) -> int:
        return len(self.dusty)

    @property
    def n_states(self) -> int:
        return self.rewards.n_rooms

    @property
    def full(self) -> int:
        """The cleaned set with every dusty room in it."""
        return (1 << self.k) - 1

    def state(self, room: int, cleaned: int = 0) -> int:
        return room + self.n_rooms * cleaned

    def room_of(self, state: int) -> int:
        return state % self.n_rooms

    def cleaned_of(self, state: int) -> int:
        """The cleaned set of ``state``, with its own room counted (see the module doc)."""
        room = state % self.n_rooms
        cleaned = state // self.n_rooms
        if room in self.dusty:
            cleaned |= 1 << self.dusty.index(room)
        return cleaned

    def dirty(self, state: int) -> tuple[int, ...]:
        """The dusty rooms still dirty in ``state``, in the order of ``dusty``."""
        cleaned = self.cleaned_of(state)
        return tuple(room for i, room in enumerate(self.dusty) if not cleaned >> i & 1)

    def start_values(self, q: np.ndarray, plain_indptr: np.ndarray) -> np.ndarray:
        """The values of the start states' moves, aligned with the apartment's own moves (their CSR
        ``plain_indptr``): what the table shows. A start state without moves (everything clean at once)
        shows zeros."""
        shown = np.zeros(int(plain_indptr[-1]))
        indptr = self.rewards.indptr
        for room in range(self.n_rooms):
            lo, hi = int(indptr[room]), int(indptr[room + 1])
            if hi > lo:
                shown[int(plain_indptr[room]) : int(plain_indptr[room + 1])] = q[lo:hi]
        return shown

    def door_of(self, move: int, state: int, plain: Rewards) -> int:
        """The apartment's own move (of ``plain``, its reward graph) that ``move``, a move of ``state``, makes."""
        return int(plain.indptr[self.room_of(state)] + move - self.rewards.indptr[state])

    def walk(self, q: np.ndarray, start: int, limit: int | None = None) -> tuple[tuple[int, ...], str]:
        """The greedy states from ``start``'s start state: ``"clean"`` (everything cleaned), ``"loop"``
        (a state came back) or ``"no path"`` (a state without a move of positive value)."""
        indptr, target = self.rewards.indptr, self.rewards.target
        state, states, seen = start, [start], {start}
        while True:
            if self.cleaned_of(state) == self.full:
                return tuple(states), "clean"
            lo, hi = int(indptr[state]), int(indptr[state + 1])
            if hi == lo or q[lo:hi].max() <= 0:
                return tuple(states), "no path"
            state = int(target[lo + int(np.argmax(q[lo:hi]))])
            states.append(state)
            if state in seen or (limit is not None and len(states) > limit):
                return tuple(states), "loop"
            seen.add(state)


def tour_states(apartment: Apartment) -> int:
    """The states of ``apartment``'s ``clean: all`` task, rooms x 2**k, counted without compiling it."""
    return len(apartment.rooms) << len(apartment.dusty)


def tour_size(n_rooms: int, n_moves: int, k: int) -> tuple[int, int]:
    """The states and moves (at most) of the augmented graph for ``k`` dusty rooms."""
    return n_rooms << k, n_moves << k


def too_big(n_rooms: int, n_moves: int, k: int) -> str | None:
    """Why ``clean: all`` cannot be compiled for this apartment, or None when it can."""
    states, moves = tour_size(n_rooms, n_moves, k)
    if k > MAX_TOUR_DUSTY:
        return (
            f"'clean: all' takes at most {MAX_TOUR_DUSTY} dusty rooms and this apartment has {k} "
            f"({states:,} states, {moves:,} moves); mark fewer rooms dusty or use 'clean: first'"
        )
    if moves > MAX_TOUR_MOVES:
        return (
            f"'clean: all' with {k} dusty rooms would take {moves:,} moves, more than {MAX_TOUR_MOVES:,}; "
            "mark fewer rooms dusty or use 'clean: first'"
        )
    return None


def compile_tour(apartment: Apartment) -> Tour:
    """The augmented graph of ``apartment`` (checked by the caller: no ``stay``, ``too_big`` is None)."""
    return tour_of(apartment.rewards, apartment.dusty)


def tour_of(plain: Rewards, dusty: tuple[int, ...] | list[int]) -> Tour:
    """The augmented graph of the moves ``plain`` (doors only) with ``dusty`` rooms; bit i is the
    i-th dusty room in room order (so a saved policy's states mean the same after loading)."""
    dusty = tuple(sorted(int(room) for room in dusty))
    n, k = plain.n_rooms, len(dusty)
    masks = 1 << k
    bit = np.zeros(n, dtype=np.int64)
    bit[list(dusty)] = 1 << np.arange(k, dtype=np.int64)
    full = masks - 1
    degree = np.diff(plain.indptr)
    source_room = plain.source()
    cleaned = np.arange(masks, dtype=np.int64)[:, None]
    own = cleaned | bit[None, :]  # each state's cleaned set, its own room counted; (masks, n)
    # Every state's moves, mask-major like the states: row m holds the moves of states m * n .. m * n + n - 1.
    into_mask = own[:, source_room] | bit[plain.target][None, :]
    target = (plain.target[None, :] + n * into_mask).reshape(-1)
    indptr = np.zeros(n * masks + 1, dtype=np.int64)
    np.cumsum(np.tile(degree, masks), out=indptr[1:])
    live = (own != full).reshape(-1)  # everything clean: no moves
    reached = _reached(indptr, target, live, n)
    keep_state = live & reached
    keep_move = np.repeat(keep_state, np.tile(degree, masks))
    kept_degree = np.where(keep_state, np.tile(degree, masks), 0)
    new_indptr = np.zeros(n * masks + 1, dtype=np.int64)
    np.cumsum(kept_degree, out=new_indptr[1:])
    new_target = target[keep_move]
    reward = (new_target // n == full).astype(np.float64)
    for array in (new_indptr, new_target, reward):
        array.setflags(write=False)
    return Tour(rewards=Rewards(indptr=new_indptr, target=new_target, reward=reward), n_rooms=n, dusty=dusty)


def _reached(indptr: np.ndarray, target: np.ndarray, live: np.ndarray, n: int) -> np.ndarray:
    """Per state: can an episode get there from a start (``0 .. n - 1``), moving only out of live states?"""
    seen = np.zeros(len(indptr) - 1, dtype=bool)
    frontier = np.arange(n, dtype=np.int64)
    seen[frontier] = True
    while frontier.size:
        frontier = frontier[live[frontier]]
        lo = indptr[frontier]
        count = indptr[frontier + 1] - lo
        total = int(count.sum())
        if total == 0:
            break
        offsets = np.arange(total, dtype=np.int64) - np.repeat(np.cumsum(count) - count, count)
        following = np.unique(target[np.repeat(lo, count) + offsets])
        frontier = following[~seen[following]]
        seen[frontier] = True
    return seen


def with_clean(apartment: Apartment, clean: str | None) -> Apartment:
    """``apartment`` under the rule ``clean`` (``--clean``; None keeps the file's), checked as the file's is."""
    from dataclasses import replace

    from dusty_cli.errors import UsageError

    if clean is None or clean == apartment.clean:
        return apartment
    if clean not in CLEAN_RULES:
        raise UsageError(f"--clean {clean}: unknown rule; use first or all")
    if clean == "all":
        if apartment.stay:
            raise UsageError(
                f"--clean all: {apartment.source} has 'stay: true', which a tour cannot use "
                "(it ends once all is clean); remove 'stay' from the file or leave out --clean all"
            )
        why = too_big(len(apartment.rooms), 2 * len(apartment.doors), len(apartment.dusty))
        if why is not None:
            raise UsageError(f"--clean all: {apartment.source}: {why}")
    return replace(apartment, clean=clean)


@dataclass(frozen=True, eq=False)
class Task:
    """What training and the solver read for an apartment's rule: the graph, its slip, its start rooms."""

    rewards: Rewards
    slip: float | tuple[float, ...]
    starts: int | None
    """Episodes start in states ``0 .. starts - 1`` (None: in any room)."""


def task_of(apartment: Apartment) -> Task:
    """The plain graph for ``clean: first``, the augmented one for ``clean: all`` (each state slips as its room)."""
    if apartment.clean != "all":
        return Task(apartment.rewards, apartment.slip, None)
    tour = apartment.tour
    slip = apartment.slip
    if isinstance(slip, tuple):
        slip = slip * (1 << tour.k)
    return Task(tour.rewards, slip, tour.n_rooms)
