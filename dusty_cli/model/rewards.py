"""The reward graph: what the trainer and the solver read.

An apartment compiles once into three plain arrays, one entry per *move* (a
door seen from one side, or the "stay" move of a dusty room):

- ``indptr`` (``n + 1`` ints): the moves out of room ``s`` are the slots
  ``indptr[s]:indptr[s + 1]``, ordered by target room;
- ``target`` (one int per move): the room the move leads into;
- ``reward`` (one float per move): the reward the move earns, 0 or 1.

This is the article's reward matrix R without its ``-1`` cells: ``R[s][a]`` is
``reward`` at the slot of move ``s -> a``, and ``-1`` where no such slot exists.
Storing moves instead of an N x N matrix keeps memory proportional to the doors.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

NO_DOOR = -1.0
"""The value the article's matrix uses for a move that does not exist."""


@dataclass(frozen=True, eq=False)
class Rewards:
    """Moves and their rewards in compressed sparse row form (see the module doc)."""

    indptr: np.ndarray
    target: np.ndarray
    reward: np.ndarray

    @property
    def n_rooms(self) -> int:
        return len(self.indptr) - 1

    @property
    def n_moves(self) -> int:
        return len(self.target)

    @functools.cached_property
    def most_moves(self) -> int:
        """The most moves out of one room (0 without rooms); worked out once."""
        return int(np.diff(self.indptr).max()) if self.n_rooms else 0

    def moves(self, room: int) -> slice:
        """The slots of the moves out of ``room``."""
        return slice(int(self.indptr[room]), int(self.indptr[room + 1]))

    def exits(self, room: int) -> list[tuple[int, int]]:
        """The moves out of ``room`` in room order, each as (its slot, the room it leads into)."""
        lo, hi = int(self.indptr[room]), int(self.indptr[room + 1])
        return list(zip(range(lo, hi), self.target[lo:hi].tolist()))

    def pairs(self) -> list[tuple[int, int]]:
        """Every move as (the room it leaves, the room it leads into), in slot order."""
        return list(zip(self.source().tolist(), self.target.tolist()))

    def source(self) -> np.ndarray:
        """The room each move starts from (one int per move)."""
        return np.repeat(np.arange(self.n_rooms), np.diff(self.indptr))

    def dense(self) -> np.ndarray:
        """The N x N reward matrix, ``-1`` where there is no move. For small apartments."""
        matrix = np.full((self.n_rooms, self.n_rooms), NO_DOOR)
        matrix[self.source(), self.target] = self.reward
        return matrix

    @classmethod
    def from_edges(cls, n_rooms: int, source: ArrayLike, target: ArrayLike, reward: ArrayLike) -> Rewards:
        """Build from parallel arrays of moves, in any order (duplicates are not allowed)."""
        sources = np.asarray(source, dtype=np.int64)
        targets = np.asarray(target, dtype=np.int64)
        rewards = np.asarray(reward, dtype=np.float64)
        order = np.lexsort((targets, sources))
        counts = np.bincount(sources, minlength=n_rooms)
        indptr = np.zeros(n_rooms + 1, dtype=np.int64)
        np.cumsum(counts, out=indptr[1:])
        return cls._frozen(indptr, targets[order], rewards[order])

    @classmethod
    def _frozen(cls, indptr: np.ndarray, target: np.ndarray, reward: np.ndarray) -> Rewards:
        for array in (indptr, target, reward):
            array.setflags(write=False)
        return cls(indptr=indptr, target=target, reward=reward)
