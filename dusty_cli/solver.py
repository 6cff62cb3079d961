"""The exact fixed point of the trainer's own rule, and how far a learned table is from it.

The trainer's update always adds the discounted best value of the room it
moved into, even after a move that ends the episode. Its fixed point is
therefore::

    Q*(s, a) = R(s, a) + gamma * max_b Q*(a, b)       (max over existing moves; 0 if none)

Value iteration computes it, vectorized over the moves (``np.maximum.reduceat``
over the CSR rows), so memory stays proportional to the doors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dusty_cli.rewards import Rewards

TOLERANCE = 1e-12
"""Value iteration stops once no value changes by more than this (times max(1, max |Q|))."""

MAX_ITERATIONS = 200_000
"""Value iteration gives up after this many sweeps and says it did not converge."""

OPTIMAL_TOLERANCE = 1e-9
"""A move is optimal when its exact normalized value is within this of its room's best."""


@dataclass(frozen=True, eq=False)
class Solution:
    """Exact Q* per move (aligned with ``Rewards.target``) and how it was reached."""

    q: np.ndarray
    iterations: int
    converged: bool


def room_max(values: np.ndarray, indptr: np.ndarray) -> np.ndarray:
    """The largest value of each room's moves; 0 for a room without moves."""
    n_rooms = len(indptr) - 1
    result = np.zeros(n_rooms)
    has_moves = indptr[:-1] < indptr[1:]
    if values.size:
        result[has_moves] = np.maximum.reduceat(values, indptr[:-1][has_moves])
    return result


def solve(rewards: Rewards, gamma: float, tolerance: float = TOLERANCE, max_iterations: int = MAX_ITERATIONS) -> Solution:
    """Value iteration from Q = 0 until the largest change is below ``tolerance``."""
    q = np.zeros(rewards.n_moves)
    updated = np.empty_like(q)
    change = np.empty_like(q)
    value = np.zeros(rewards.n_rooms)
    has_moves = rewards.indptr[:-1] < rewards.indptr[1:]
    starts = rewards.indptr[:-1][has_moves]
    if not q.size:
        return Solution(q=q, iterations=1, converged=True)
    for iteration in range(1, max_iterations + 1):
        np.take(value, rewards.target, out=updated)
        updated *= gamma
        updated += rewards.reward
        np.subtract(updated, q, out=change)
        np.abs(change, out=change)
        largest = float(change.max())
        q, updated = updated, q
        value[has_moves] = np.maximum.reduceat(q, starts)
        if largest <= tolerance * max(1.0, float(value.max())):
            return Solution(q=q, iterations=iteration, converged=True)
    return Solution(q=q, iterations=max_iterations, converged=False)


def normalize(q: np.ndarray) -> np.ndarray:
    """Q / max Q, or zeros when nothing is positive."""
    top = float(q.max()) if q.size else 0.0
    return q / top if top > 0 else np.zeros_like(q)


@dataclass(frozen=True)
class Convergence:
    """How a learned table compares with the exact one."""

    max_error: float
    """Largest difference between the learned and the exact normalized values."""
    optimal: tuple[bool, ...]
    """Per room: is the learned greedy move one of the exact optimal moves?"""
    episodes_run: int

    @property
    def optimal_rooms(self) -> int:
        return sum(self.optimal)

    @property
    def rooms(self) -> int:
        return len(self.optimal)

    def verdict(self) -> str:
        return (
            f"greedy route optimal from {self.optimal_rooms} of {self.rooms} rooms; "
            f"largest error {self.max_error:.4f}"
        )

    def as_dict(self) -> dict:
        return {
            "max_error": self.max_error,
            "optimal_rooms": self.optimal_rooms,
            "rooms": self.rooms,
            "episodes_run": self.episodes_run,
        }


def max_error(learned_normalized: np.ndarray, exact_normalized: np.ndarray) -> float:
    return float(np.max(np.abs(learned_normalized - exact_normalized))) if learned_normalized.size else 0.0


def compare(rewards: Rewards, learned: np.ndarray, exact: np.ndarray, episodes_run: int) -> Convergence:
    """Compare raw learned values with raw exact values, move by move.

    A room's greedy move is its largest learned value (the first in room order
    on an exact tie). A room whose learned row is all zero (never updated, or
    no dust reachable) counts as not optimal.
    """
    learned_norm, exact_norm = normalize(learned), normalize(exact)
    source = rewards.source()
    learned_best = room_max(learned, rewards.indptr)
    exact_best = room_max(exact_norm, rewards.indptr)
    # The first move of each room that holds the room's largest learned value.
    at_max = np.flatnonzero((learned == learned_best[source]) & (learned > 0))
    rooms_with_greedy, first = np.unique(source[at_max], return_index=True)
    greedy = at_max[first]
    optimal = np.zeros(rewards.n_rooms, dtype=bool)
    optimal[rooms_with_greedy] = exact_norm[greedy] >= exact_best[rooms_with_greedy] - OPTIMAL_TOLERANCE
    return Convergence(
        max_error=max_error(learned_norm, exact_norm),
        optimal=tuple(bool(o) for o in optimal),
        episodes_run=episodes_run,
    )
