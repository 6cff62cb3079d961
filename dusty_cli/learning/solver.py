"""The exact fixed point of the trainer's own rule, and how far a learned table is from it.

The trainer's update always adds the discounted best value of the room it
moved into, even after a move that ends the episode. Its fixed point is
therefore::

    Q*(s, a) = R(s, a) + gamma * max_b Q*(a, b)       (max over existing moves; 0 if none)

Value iteration computes it, vectorized over the moves (``np.maximum.reduceat``
over the CSR rows, or a max over a padded rooms x doors layout for large
apartments), so memory stays proportional to the doors.

On a slippery floor (slip p_s in room s, see ``trainer``) the move made is a
uniformly random door b of s with probability p_s, so::

    Q*(s, a) = (1 - p_s) * (R(s, a) + gamma * V(a)) + p_s * mean_b (R(s, b) + gamma * V(b))

with ``V(a) = max_b Q*(a, b)``. SARSA and Expected SARSA with a constant
epsilon converge to the same equation with the epsilon-greedy policy's value
``V(a) = (1 - epsilon) * max_b Q(a, b) + epsilon * mean_b Q(a, b)`` instead
(``solve(..., epsilon=...)``); ``reference`` says which table a learner converges to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dusty_cli.learning.values import greedy_slots, max_error, normalize, room_max
from dusty_cli.model.rewards import Rewards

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


PADDED_MIN_MOVES = 256
"""From this many moves on, ``solve`` sweeps the padded layout (``_solve_padded``) when it fits."""


def slip_per_room(slip, n_rooms: int) -> tuple[float, ...]:
    """The slip probability of each room, from None, one number or one per room; () when no room slips."""
    if slip is None:
        return ()
    rooms = (float(slip),) * n_rooms if np.isscalar(slip) else tuple(float(p) for p in slip)
    if len(rooms) != n_rooms or not all(0.0 <= p < 1.0 for p in rooms):
        raise ValueError(f"slip must be one probability in [0, 1) or one per room ({n_rooms})")
    return rooms if any(rooms) else ()


def solve(
    rewards: Rewards,
    gamma: float,
    tolerance: float = TOLERANCE,
    max_iterations: int = MAX_ITERATIONS,
    *,
    slip=None,
    epsilon: float = 0.0,
) -> Solution:
    """Value iteration from Q = 0 until the largest change is below ``tolerance``.

    ``slip`` (one probability or one per room) and ``epsilon`` (the value of a room is
    then the epsilon-greedy policy's) give the fixed points of the module doc; without
    them this is Q* of the deterministic rule, computed as below.

    From ``PADDED_MIN_MOVES`` moves on, when (most doors of a room) x rooms is at most 4 x the moves
    and each move's reward depends only on the room it leads into (true of every apartment), the
    sweeps run per room on a padded layout: the same values and iterations bit for bit, 3-6x faster.
    """
    slips = slip_per_room(slip, rewards.n_rooms)
    if slips or epsilon > 0:
        return _solve_expected(rewards, gamma, tolerance, max_iterations, slips, float(epsilon))
    if rewards.n_moves >= PADDED_MIN_MOVES:
        degree = np.diff(rewards.indptr)
        into = np.zeros(rewards.n_rooms + 1)
        into[rewards.target] = rewards.reward
        if rewards.n_rooms * int(degree.max()) <= 4 * rewards.n_moves and np.array_equal(
            into[rewards.target], rewards.reward
        ):
            return _solve_padded(rewards, gamma, tolerance, max_iterations, degree, into)
    return _solve_csr(rewards, gamma, tolerance, max_iterations)


def _solve_csr(rewards: Rewards, gamma: float, tolerance: float, max_iterations: int) -> Solution:
    """The sweeps on the CSR arrays, one value per move, the room max by ``np.maximum.reduceat``."""
    q = np.zeros(rewards.n_moves)
    updated = np.empty_like(q)
    change = np.empty_like(q)
    value = np.zeros(rewards.n_rooms)
    has_moves = rewards.indptr[:-1] < rewards.indptr[1:]
    starts = rewards.indptr[:-1][has_moves]
    if not q.size:
        return Solution(q=q, iterations=1, converged=True)
    for iteration in range(1, max_iterations + 1):
        np.take(value, rewards.target, out=updated, mode="clip")  # targets are rooms: clip only skips a copy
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


def _solve_expected(
    rewards: Rewards, gamma: float, tolerance: float, max_iterations: int, slips: tuple[float, ...], epsilon: float
) -> Solution:
    """The sweeps of the slippery and epsilon-greedy fixed points, on the CSR arrays (module doc)."""
    n, indptr = rewards.n_rooms, rewards.indptr
    q = np.zeros(rewards.n_moves)
    if not q.size:
        return Solution(q=q, iterations=1, converged=True)
    degree = np.diff(indptr)
    has_moves = degree > 0
    starts = indptr[:-1][has_moves]
    source = rewards.source()
    p = np.asarray(slips, dtype=np.float64)[source] if slips else np.zeros(rewards.n_moves)
    value = np.zeros(n)
    room_mean = np.zeros(n)
    for iteration in range(1, max_iterations + 1):
        made = rewards.reward + gamma * value[rewards.target]  # the value of making each move
        room_mean[has_moves] = np.add.reduceat(made, starts) / degree[has_moves]
        updated = (1.0 - p) * made + p * room_mean[source]
        largest = float(np.max(np.abs(updated - q)))
        q = updated
        value[:] = 0.0
        value[has_moves] = np.maximum.reduceat(q, starts)
        if epsilon > 0:
            value[has_moves] = (1.0 - epsilon) * value[has_moves] + epsilon * (
                np.add.reduceat(q, starts) / degree[has_moves]
            )
        if largest <= tolerance * max(1.0, float(np.max(q))):
            return Solution(q=q, iterations=iteration, converged=True)
    return Solution(q=q, iterations=max_iterations, converged=False)


def reference(rewards: Rewards, settings, slip=None, q_star: Solution | None = None) -> tuple[Solution, str]:
    """The table a run of ``settings.learner`` converges to, and its name for reports.

    Q-learning and Double Q-learning converge to Q*; SARSA and Expected SARSA to the
    fixed point of their epsilon-greedy policy at the epsilon they end with (``epsilon``,
    or ``epsilon_min`` when it decays), which is Q* when that epsilon is 0. ``q_star``,
    when given, is Q* already solved (returned as it is when it is the reference).
    """
    final = settings.epsilon if settings.epsilon_decay == "none" else settings.epsilon_min
    if settings.learner in ("sarsa", "expected-sarsa") and final > 0:
        return solve(
            rewards, settings.gamma, slip=slip, epsilon=final
        ), f"the epsilon-greedy fixed point (epsilon={final:g})"
    return (q_star if q_star is not None else solve(rewards, settings.gamma, slip=slip)), "Q*"


def _solve_padded(
    rewards: Rewards, gamma: float, tolerance: float, max_iterations: int, degree: np.ndarray, into: np.ndarray
) -> Solution:
    """``_solve_csr``'s sweeps with bit-identical results, for rewards that depend only on the room
    moved into (``into[t]``, with an extra room ``n`` at 0), computed per room instead of per move.

    In ``_solve_csr`` every move into room t gets gamma * value[t] + reward, the same two operations
    on the same numbers: here ``scaled[t]`` is that number, computed once. A move's change is then
    its target's change of ``scaled``, so the largest change is the largest over the rooms some move
    leads into. For the room max, ``scaled`` is gathered into slot (j, s), room s's j-th move: a room
    with fewer moves repeats its last one (a copy changes no max), and a room without moves gets
    slots into the extra room, whose ``scaled`` stays 0 as its value does in ``_solve_csr``. A max
    over axis 0 of that layout is much cheaper than ``reduceat``.
    """
    n, m, indptr, target = rewards.n_rooms, rewards.n_moves, rewards.indptr, rewards.target
    column = np.arange(int(degree.max()))[:, None]
    move = np.minimum(indptr[:-1] + np.minimum(column, np.maximum(degree - 1, 0)), m - 1)
    slot_target = np.where(degree > 0, target[move], n)
    slots = np.zeros(slot_target.shape)
    is_target = np.zeros(n + 1, dtype=bool)
    is_target[target] = True
    value = np.zeros(n + 1)  # value[n] is the extra room's, always 0
    scaled = np.zeros(n + 1)
    previous = np.zeros(n + 1)  # scaled of the sweep before: Q = 0 at the start
    change = np.empty(n + 1)
    iterations, converged = max_iterations, False
    for iteration in range(1, max_iterations + 1):
        np.multiply(value, gamma, out=scaled)
        scaled += into
        np.subtract(scaled, previous, out=change)
        np.abs(change, out=change)
        largest = float(np.max(change, where=is_target, initial=0.0))
        np.take(scaled, slot_target, out=slots, mode="clip")
        np.max(slots, axis=0, out=value[:n])
        previous, scaled = scaled, previous
        if largest <= tolerance * max(1.0, float(value.max())):
            iterations, converged = iteration, True
            break
    return Solution(q=np.take(previous, target), iterations=iterations, converged=converged)


@dataclass(frozen=True)
class Convergence:
    """How a learned table compares with the exact one.

    Rooms from which no dust can be reached are counted apart: no route from
    them can be right or wrong. A dusty room counts as optimal (the robot is
    already there).
    """

    max_error: float
    """Largest difference between the learned and the exact normalized values."""
    optimal: tuple[bool, ...]
    """Per room: is the learned greedy move one of the exact optimal moves (always True in a dusty room)?"""
    reachable: tuple[bool, ...]
    """Per room: can dust be reached from it at all (per the exact solution)?"""
    episodes_run: int

    @property
    def optimal_rooms(self) -> int:
        """Rooms that can reach dust and whose greedy move is optimal."""
        return sum(o and r for o, r in zip(self.optimal, self.reachable))

    @property
    def reaching_rooms(self) -> int:
        """Rooms that can reach dust (the ones a verdict counts)."""
        return sum(self.reachable)

    @property
    def cannot_reach(self) -> int:
        return len(self.reachable) - self.reaching_rooms

    @property
    def all_optimal(self) -> bool:
        return self.optimal_rooms == self.reaching_rooms

    def as_dict(self) -> dict[str, float | int]:
        return {
            "max_error": self.max_error,
            "optimal_rooms": self.optimal_rooms,
            "rooms": self.reaching_rooms,
            "cannot_reach": self.cannot_reach,
            "episodes_run": self.episodes_run,
        }


def compare(
    rewards: Rewards, learned: np.ndarray, exact: np.ndarray, episodes_run: int, dusty: tuple[int, ...] = ()
) -> Convergence:
    """Compare raw learned values with raw exact values, move by move.

    A room's greedy move is its largest learned value (the first in room order
    on an exact tie). A room whose learned row is all zero (never updated, or
    no dust reachable) counts as not optimal; a room in ``dusty`` as optimal.
    """
    learned_norm, exact_norm = normalize(learned), normalize(exact)
    exact_best = room_max(exact_norm, rewards.indptr)
    greedy = greedy_slots(learned, rewards.indptr)
    rooms_with_greedy = np.flatnonzero(greedy >= 0)
    optimal = np.zeros(rewards.n_rooms, dtype=bool)
    optimal[rooms_with_greedy] = (
        exact_norm[greedy[rooms_with_greedy]] >= exact_best[rooms_with_greedy] - OPTIMAL_TOLERANCE
    )
    reachable = exact_best > 0
    optimal[list(dusty)] = True
    reachable[list(dusty)] = True
    return Convergence(
        max_error=max_error(learned_norm, exact_norm),
        optimal=tuple(bool(o) for o in optimal),
        reachable=tuple(bool(r) for r in reachable),
        episodes_run=episodes_run,
    )
