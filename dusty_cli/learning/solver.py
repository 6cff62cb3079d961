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

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dusty_cli.learning.values import greedy_slots, max_error, normalize, room_max
from dusty_cli.model.rewards import Rewards

if TYPE_CHECKING:
    from typing import TypeAlias

    from numpy.typing import NDArray

    Floats: TypeAlias = NDArray[np.float64]
    Slots: TypeAlias = NDArray[np.int32] | NDArray[np.int64]
    Flags: TypeAlias = NDArray[np.bool_]

    from dusty_cli.model.settings import Settings

    Slip: TypeAlias = float | Sequence[float] | None
    """The apartment's slip: none, one probability for every room, or one per room."""

TOLERANCE = 1e-12
"""Value iteration stops once no value changes by more than this (times max(1, max |Q|))."""


def exact_decimals(gamma: float) -> int:
    """How many decimals of an exact normalized value the stopping rule guarantees at ``gamma``: value
    iteration that changes nothing by more than ``TOLERANCE`` is within ``TOLERANCE * gamma / (1 - gamma)``
    of Q* (a contraction by gamma), so that many decimals are right: 10 at the article's 0.95 (a bound
    of 1.9e-11), 9 at 0.999, 12 up to gamma 0.5."""
    bound = TOLERANCE * max(1.0, gamma / (1.0 - gamma))
    return max(0, math.floor(-math.log10(bound)))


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


def slip_per_room(slip: Slip, n_rooms: int) -> tuple[float, ...]:
    """The slip probability of each room, from None, one number or one per room; () when no room slips."""
    if slip is None or (isinstance(slip, (int, float, np.number)) and slip == 0):
        return ()
    rooms = (float(slip),) * n_rooms if isinstance(slip, (int, float, np.number)) else tuple(float(p) for p in slip)
    if len(rooms) != n_rooms or not all(0.0 <= p < 1.0 for p in rooms):
        raise ValueError(f"slip must be one probability in [0, 1) or one per room ({n_rooms})")
    return rooms if any(rooms) else ()


def solve(
    rewards: Rewards,
    gamma: float,
    tolerance: float = TOLERANCE,
    max_iterations: int = MAX_ITERATIONS,
    *,
    slip: Slip = None,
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


def reference(
    rewards: Rewards, settings: Settings, slip: Slip = None, q_star: Solution | None = None
) -> tuple[Solution, str]:
    """The table a run of ``settings.learner`` converges to, and its name for reports.

    Q-learning and Double Q-learning converge to Q*; SARSA and Expected SARSA to the
    fixed point of their epsilon-greedy policy at the epsilon they end with (``epsilon``,
    or ``epsilon_min`` when it decays), which is Q* when that epsilon is 0. ``q_star``,
    when given, is Q* already solved (returned as it is when it is the reference).
    """
    epsilon = reference_epsilon(settings)
    if epsilon > 0 or q_star is None:
        return solve(rewards, settings.gamma, slip=slip, epsilon=epsilon), reference_name(epsilon)
    return q_star, reference_name(epsilon)


def reference_epsilon(settings: Settings) -> float:
    """The epsilon of the policy whose fixed point ``settings.learner`` converges to (0: Q*); see ``reference``."""
    final = settings.epsilon if settings.epsilon_decay == "none" else settings.epsilon_min
    return float(final) if settings.learner in ("sarsa", "expected-sarsa") and final > 0 else 0.0


def reference_name(epsilon: float) -> str:
    """The name reports give the fixed point at ``epsilon`` (``reference_epsilon``)."""
    return f"the epsilon-greedy fixed point (epsilon={epsilon:g})" if epsilon > 0 else "Q*"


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
    over axis 0 of that layout is much cheaper than ``reduceat``. From ``COMPILED_MIN_MOVES`` moves on,
    with numba installed, each sweep is ``sweep_padded`` compiled: the same operations, 10-30x faster.
    """
    n, m, indptr, target = rewards.n_rooms, rewards.n_moves, rewards.indptr, rewards.target
    column = np.arange(int(degree.max()))[:, None]
    move = np.minimum(indptr[:-1] + np.minimum(column, np.maximum(degree - 1, 0)), m - 1)
    slot_target = np.where(degree > 0, target[move], n)
    is_target = np.zeros(n + 1, dtype=bool)
    is_target[target] = True
    value = np.zeros(n + 1)  # value[n] is the extra room's, always 0
    scaled = np.zeros(n + 1)
    previous = np.zeros(n + 1)  # scaled of the sweep before: Q = 0 at the start
    iterations, converged = max_iterations, False
    sweep = compiled_sweep(m)
    if sweep is not None:
        slots_by_room = np.ascontiguousarray(slot_target[:, :].T, dtype=np.int32 if n < 2**31 else np.int64)
        source = rewards.source()
        reach_lo = np.full(n, n, dtype=np.int64)
        reach_hi = np.zeros(n, dtype=np.int64)
        np.minimum.at(reach_lo, target, source)
        np.maximum.at(reach_hi, target, source + 1)
        nonzero = np.flatnonzero(into[:n])
        window = (int(nonzero[0]), int(nonzero[-1]) + 1) if nonzero.size else (0, 0)
        for iteration in range(1, max_iterations + 1):
            largest, top, start, stop = sweep(
                value, previous, into, slots_by_room, is_target, reach_lo, reach_hi, window[0], window[1], gamma
            )
            window = (start, stop)
            if largest <= tolerance * max(1.0, top):
                iterations, converged = iteration, True
                break
        return Solution(q=np.take(previous, target), iterations=iterations, converged=converged)
    slots = np.zeros(slot_target.shape)
    change = np.empty(n + 1)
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


COMPILED_MIN_MOVES = 200_000
"""From this many moves on (about 50,000 rooms of a grid), ``solve`` runs its sweeps compiled when
numba is installed: below it, loading the compiled sweep costs more than it saves."""


def compiled_sweep(n_moves: int) -> Callable[..., tuple[float, float, int, int]] | None:
    """The compiled ``sweep_padded`` for a plan this big, or None (small plan, or no numba)."""
    if n_moves < COMPILED_MIN_MOVES:
        return None
    from dusty_cli.learning.trainer import compiled_available

    if not compiled_available():
        return None
    from dusty_cli.learning.kernel_compiled import sweep_padded as compiled

    return compiled


def sweep_padded(value, scaled, into, slots_by_room, is_target, reach_lo, reach_hi, start, stop, gamma):  # type: (Floats, Floats, Floats, Slots, Flags, Slots, Slots, int, int, float) -> tuple[float, float, int, int]
    """One sweep of ``_solve_padded``, as loops for numba (``kernel_compiled.sweep_padded``), computing
    only where a number can change. Returns the largest change of ``scaled`` over the rooms moved into,
    the largest value (``value.max()``) and the rooms ``start``..``stop - 1`` to sweep next.

    The same operations on the same numbers as the numpy lines, so the same values bit for bit, with
    two savings. ``scaled`` is updated in place, each room's old number read before it is replaced
    (the numpy lines keep the sweep before in a second array). And outside ``start``..``stop - 1``
    every value and every ``into`` is 0, so ``scaled`` stays 0 there and changes by 0: only that
    window is computed, and then the values of the rooms that move into it (``reach_lo[t]`` ..
    ``reach_hi[t] - 1`` holds every room with a move into t); every other value stays 0. The window
    grows to every room whose value became nonzero. On a big plan the values spread from the dust
    one door per sweep, so the first sweeps touch a few rooms, not the whole plan.
    Its types are a comment for mypy: numba reads annotations (see ``loop.choose``).
    """
    n = len(value) - 1
    largest = 0.0
    lo, hi = n, 0
    for t in range(start, stop):
        x = value[t] * gamma
        x = x + into[t]
        if is_target[t]:
            change = abs(x - scaled[t])
            if change > largest:
                largest = change
        scaled[t] = x
        if reach_lo[t] < lo:
            lo = reach_lo[t]
        if reach_hi[t] > hi:
            hi = reach_hi[t]
    width = slots_by_room.shape[1]
    top = value[n]
    first, last = start, stop
    for room in range(lo, hi):
        best = scaled[slots_by_room[room, 0]]
        for j in range(1, width):
            other = scaled[slots_by_room[room, j]]
            if other > best:
                best = other
        value[room] = best
        if best > top:
            top = best
        if best != 0.0:  # (a window wider than needed is harmless: its zeros stay zeros)
            if room < first:
                first = room
            if room >= last:
                last = room + 1
    for room in range(start, min(stop, lo)):  # values of the window that were not recomputed
        if value[room] > top:
            top = value[room]
    for room in range(max(start, hi), stop):
        if value[room] > top:
            top = value[room]
    return largest, top, first, last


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
