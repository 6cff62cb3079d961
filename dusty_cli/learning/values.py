"""Helpers on per-move values (learned or exact), laid out like the reward graph's moves.

A table of values is one float per move, aligned with ``Rewards.target``; a
room's moves are the slots ``indptr[room]:indptr[room + 1]``. The trainer, the
solver, the policy and the comparison between them all read values through
these few functions, so "best", "greedy" and "normalized" mean one thing.
"""

from __future__ import annotations

import numpy as np


def room_max(values: np.ndarray, indptr: np.ndarray) -> np.ndarray:
    """The largest value of each room's moves; 0 for a room without moves."""
    n_rooms = len(indptr) - 1
    result = np.zeros(n_rooms)
    has_moves = indptr[:-1] < indptr[1:]
    if values.size:
        result[has_moves] = np.maximum.reduceat(values, indptr[:-1][has_moves])
    return result


def greedy_slots(values: np.ndarray, indptr: np.ndarray) -> np.ndarray:
    """For each room, the slot of its greedy move: the largest value, the first in room order on an
    exact tie; -1 for a room whose moves are all 0 or below (or that has none)."""
    n_rooms = len(indptr) - 1
    source = np.repeat(np.arange(n_rooms), np.diff(indptr))
    at_max = np.flatnonzero((values == room_max(values, indptr)[source]) & (values > 0))
    rooms, first = np.unique(source[at_max], return_index=True)
    slots = np.full(n_rooms, -1, dtype=np.int64)
    slots[rooms] = at_max[first]
    return slots


def normalize(q: np.ndarray) -> np.ndarray:
    """Q / max Q, or zeros when nothing is positive."""
    top = float(q.max()) if q.size else 0.0
    return q / top if top > 0 else np.zeros_like(q)


def max_error(learned_normalized: np.ndarray, exact_normalized: np.ndarray) -> float:
    """The largest difference between two tables of the same moves (0 for an apartment without moves)."""
    return float(np.max(np.abs(learned_normalized - exact_normalized))) if learned_normalized.size else 0.0
