"""Tabular Q-learning on a reward graph, as the article's text describes it, and its relatives.

Update rule, applied after every move s -> a that earns reward r::

    Q(s, a) <- (1 - alpha) * Q(s, a) + alpha * (r + gamma * max_b Q(a, b))

where the max runs over the moves out of room a (0 when a has none).

Episodes:
    Q starts at zero. Each episode starts in a uniformly random room. Each move
    is chosen among the current room's moves (see Exploration), and the robot
    goes into the room it chose. The episode ends after a move that earns 1 or
    more (it found dust), after ``max_steps`` moves, or in a room with no move.

    The article's code listing keeps the start room for the whole episode
    instead of moving the robot; both versions reach the same fixed point.

Exploration:
    With probability epsilon the move is uniformly random; otherwise it is
    greedy: a move with the room's largest Q, ties broken by the random stream.
    epsilon = 1 (the default) is the article's uniform random exploration.
    epsilon and alpha may decay per episode (linear or exponential) from their
    start value to a floor reached at the last episode.

Random draws:
    Every draw comes from the seed's PCG64 stream (see ``dusty_cli.learning.draws``): a
    pick among ``k`` choices, or a uniform number ``u`` in [0, 1). An episode
    takes one pick for its start room (``k`` = number of rooms). Then each move
    takes, in this order:

    1. its choice: while epsilon is below 1, one ``u`` (explore when
       ``u < epsilon``); then, when exploring, one pick among the room's moves
       (in room order), or, when greedy and several moves tie for the largest
       value, one pick among the tied moves (in room order). While epsilon is 1
       no ``u`` is drawn, so the choice is exactly one pick.
    2. with a slippery room (slip p > 0), one ``u``: the floor slips when
       ``u < p``, and then one pick among the room's doors (possibly the chosen
       one) gives the move actually made. With p = 0 nothing is drawn.
    3. Double Q-learning only: one pick among 2, the table to update.
    4. SARSA only: the choice of the next move in the room reached (as in 1),
       also after the move that earns 1 and after the last move of an episode
       (its update bootstraps there too; that choice is then dropped). SARSA's
       first move of an episode is chosen right after the start room.

    Draws are fetched in chunks and consumed in this fixed order, so the chunk
    size never changes a result, and an episode may go on across chunks: memory
    never depends on ``max_steps`` or ``episodes``.

Slippery floors:
    With slip p in a room, the move actually made is the chosen one with
    probability 1 - p and a uniformly random door of the room otherwise. Its
    reward and room are those of the move made, the episode ends when that
    move earns 1, and the update is applied to the chosen move.

Learners (``learner``), each in the one loop of ``dusty_cli.learning.loop``:
    - ``q``: the update above (the article's, the default);
    - ``sarsa``: bootstraps on the value of the next move it chose (step 4)
      instead of the best one; 0 from a room without moves;
    - ``expected-sarsa``: bootstraps on the epsilon-greedy policy's mean,
      ``(1 - epsilon) * max_b Q(a, b) + epsilon * (sum_b Q(a, b) / doors)``
      (the sum in room order); it costs O(moves of the room reached) per move;
    - ``double-q``: two tables A and B, zero at the start; the behaviour is
      epsilon-greedy on A + B; the coin (step 3) picks the table to update, which
      bootstraps on the other table's value of its own best move in the room
      reached (the first in room order on a tie). The run reports (A + B) / 2.

Early stopping:
    With ``until_converged``, training checks every ``check_every`` episodes
    (by default max(100, 10 x rooms), so that every room is a start room about
    ten times per window) and stops once the normalized table (Q / max Q)
    changed by less than ``tol`` since the previous check, and every move from
    which the map lets the robot reach dust has a value above 0 (a move never
    valued means part of the table has not been explored yet). ``episodes``
    stays the cap. This is the learner's own criterion: it reads the reward
    map and its own table, never the exact solution.

Cost:
    One move costs O(1) plus, rarely, O(moves of the room): the best value of
    each room is cached and rescanned only when its maximum decreases.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from dusty_cli.errors import DustyError
from dusty_cli.learning import loop
from dusty_cli.learning.draws import Draws
from dusty_cli.learning.kernel_names import KERNEL_NAMES
from dusty_cli.learning.solver import slip_per_room
from dusty_cli.learning.values import max_error, normalize
from dusty_cli.model.graph import reached, reverse
from dusty_cli.model.rewards import Rewards
from dusty_cli.model.settings import LEARNERS, Settings

SCHEDULE_CHUNK = 1 << 12
KERNELS = KERNEL_NAMES  # the names choose_kernel accepts
"""Episodes whose alpha and epsilon are computed at a time, at most: memory never grows with ``episodes``."""

DISCOUNTS = 128
"""``gamma ** t`` is looked up for episodes that find dust within this many moves (a power costs more)."""

MAX_CURVE_POINTS = 10_000
"""The learning curve keeps at most this many points: past it, every second point goes and the
curve records every second check from then on (its last point is always the run's end)."""

LEARNER_CODES = dict(zip(LEARNERS, (loop.Q_LEARNING, loop.SARSA, loop.EXPECTED_SARSA, loop.DOUBLE_Q), strict=True))


@dataclass(frozen=True, eq=False)
class Training:
    """The outcome of one run: raw learned values, one per move, and how the run went."""

    q: np.ndarray
    """Learned Q value of each move, aligned with ``Rewards.target``."""
    steps: int
    """Moves made (Q updates) over the whole run."""
    episodes: int
    """Episodes run (fewer than ``settings.episodes`` when training stopped early)."""
    curve: tuple[tuple[int, float], ...] = ()
    """(episodes run, largest error against the reference) at checks, when a reference was given."""
    stopped_early: bool = False
    earned: float = 0.0
    """With ``train(returns=True)``, the discounted return of every episode, summed: ``gamma ** (t - 1)`` for
    an episode that found dust at its t-th move, 0 for one that did not (``earned / episodes`` is the mean
    return per episode); else 0."""


AUTO_COMPILED_MOVES = 4_000_000
"""With ``kernel="auto"``, the compiled kernel is used when numba is installed and
``episodes * max_steps`` (a bound on the moves) reaches this; below it, numba's
import and cached-compile load cost more than they save."""


PREFETCH_DRAWS = 1 << 17
"""Once a compiled run has read this many draws (a few milliseconds of work, against a tenth of one to
start the thread), the rest are made on a thread ahead of the loop (``Draws.prefetch``), where a second
core is free to make them: on seven_rooms' run of a million moves, 17.3 ns a move fell to 12.8."""


@functools.cache
def prefetch_pays() -> bool:
    """Can this process run on two cores or more? (Looked up once per process.)"""
    import os

    try:
        return len(os.sched_getaffinity(0)) > 1
    except AttributeError:  # not on Linux
        return (os.cpu_count() or 1) > 1


@functools.cache
def compiled_available() -> bool:
    """Is numba installed? (Looked up once per process.)"""
    import importlib.util

    return importlib.util.find_spec("numba") is not None


def choose_kernel(kernel: str, settings: Settings) -> str:
    """Resolve ``auto`` to ``python`` or ``compiled``; refuse ``compiled`` without numba."""
    if kernel not in KERNELS:
        raise DustyError(f"unknown kernel '{kernel}'; use one of {', '.join(KERNELS)}")
    if kernel == "compiled" and not compiled_available():
        raise DustyError("the compiled kernel needs numba; install it with: pip install 'dusty[fast]'")
    if kernel == "auto":
        big = settings.episodes * settings.max_steps >= AUTO_COMPILED_MOVES
        return "compiled" if big and compiled_available() else "python"
    return kernel


def schedule(
    start: float, floor: float, decay: str, episodes: int, first: int = 0, stop: int | None = None
) -> list[float]:
    """The value of a decaying setting at episodes ``first``..``stop - 1`` of ``episodes``.

    It is ``start`` at the first episode and ``floor`` at the last; linear moves
    by equal steps, exponential by equal factors. Plain Python floats, so the
    values never depend on numpy's vectorized math. The trainer asks for at most
    ``SCHEDULE_CHUNK`` episodes at a time.
    """
    stop = episodes if stop is None else stop
    if decay == "none" or episodes == 1:
        return [float(start)] * (stop - first)
    last = episodes - 1
    if decay == "linear":
        return [start + (floor - start) * (e / last) for e in range(first, stop)]
    ratio = floor / start
    return [start * ratio ** (e / last) for e in range(first, stop)]


def train(
    rewards: Rewards,
    settings: Settings = Settings(),
    *,
    slip: float | Sequence[float] | None = None,
    reference: np.ndarray | None = None,
    seed: int | np.random.SeedSequence | None = None,
    progress: Callable[[int], None] | None = None,
    kernel: str = "auto",
    returns: bool = False,
    starts: int | None = None,
) -> Training:
    """Run the settings' learner on ``rewards``; pure and deterministic in the seed.

    ``slip`` is the apartment's slip probability (one number, or one per room).
    ``reference`` (exact normalized values per move) makes the run record its
    learning curve. ``seed`` replaces ``settings.seed`` (for spawned streams).
    ``progress`` is told the number of episodes run after each check window.
    ``kernel`` is ``python``, ``compiled`` (numba) or ``auto``; all give identical results.
    ``returns`` makes the run add up the episodes' returns (``Training.earned``).
    ``starts``: episodes start in rooms ``0 .. starts - 1`` only (``clean: all``'s start states); None: any room.
    """
    learning = Learning(
        rewards, settings, slip_per_room(slip, rewards.n_rooms), choose_kernel(kernel, settings), returns, starts
    )
    draws = Draws(settings.seed if seed is None else seed)
    try:
        checking = settings.until_converged or reference is not None or progress is not None
        window = check_window(settings, rewards.n_rooms) if checking else settings.episodes
        must_learn = leads_to_reward(rewards) if settings.until_converged else None
        done = steps = 0
        previous = np.zeros(rewards.n_moves)
        curve = Curve()
        stopped_early = False
        while done < settings.episodes:
            end = min(done + window, settings.episodes)
            steps += learning.episodes(draws, settings, done, end)
            done = end
            if not checking:
                continue
            q = learning.values()
            normalized = normalize(q)
            if reference is not None:
                curve.add(done, max_error(normalized, reference))
            if progress is not None:
                progress(done)
            settled = bool(normalized.any()) and max_error(normalized, previous) < settings.tol
            if settings.until_converged and settled and bool(np.all(q[must_learn] > 0)):
                stopped_early = done < settings.episodes
                break
            previous = normalized
    finally:
        draws.close()
    return Training(
        q=learning.values(),
        steps=steps,
        episodes=done,
        curve=curve.points(),
        stopped_early=stopped_early,
        earned=float(learning.table[4][0]),
    )


class Curve:
    """The learning curve's points, thinned past ``MAX_CURVE_POINTS`` so that it never grows without bound."""

    def __init__(self) -> None:
        self._points: list[tuple[int, float]] = []
        self._stride = 1
        self._checks = 0
        self._last: tuple[int, float] | None = None

    def add(self, episodes: int, error: float) -> None:
        self._last = (episodes, error)
        if self._checks % self._stride == 0:
            self._points.append(self._last)
            if len(self._points) == MAX_CURVE_POINTS:
                del self._points[1::2]
                self._stride *= 2
        self._checks += 1

    def points(self) -> tuple[tuple[int, float], ...]:
        if self._last is not None and (not self._points or self._points[-1] != self._last):
            return (*self._points, self._last)
        return tuple(self._points)


def check_window(settings: Settings, n_rooms: int) -> int:
    """Episodes between two checks (early stopping, learning curve, progress)."""
    if settings.check_every is not None:
        return settings.check_every
    if settings.until_converged:
        return max(100, 10 * n_rooms)
    return max(100, settings.episodes // 100)


def leads_to_reward(rewards: Rewards) -> np.ndarray:
    """Per move: can a reward be earned by this move or by some walk after it? (From the map alone.)"""
    into, came_from = reverse(rewards.indptr, rewards.target)  # the map walked backwards
    rewarding = sorted(set(rewards.source()[rewards.reward > 0].tolist()))
    leads: np.ndarray = (rewards.reward > 0) | reached(into, came_from, rewarding)[rewards.target]
    return leads


class Learning:
    """One run's graph and tables, stepped by ``loop.learn``: as lists with the Python kernel, as arrays
    with the compiled one (``loop.learn`` compiled by numba). Both give bit-identical results."""

    def __init__(
        self,
        rewards: Rewards,
        settings: Settings,
        slip: tuple[float, ...],
        kernel: str,
        returns: bool,
        starts: int | None = None,
    ) -> None:
        if settings.learner not in LEARNER_CODES:
            raise DustyError(f"unknown learner '{settings.learner}'; use one of {', '.join(LEARNERS)}")
        self.learner = LEARNER_CODES[settings.learner]
        self.compiled = kernel == "compiled"
        discounts = discount_table(settings.gamma, settings.max_steps) if returns else []
        n_rooms, n_moves = rewards.n_rooms, rewards.n_moves
        twin = 2 * n_moves if self.learner == loop.DOUBLE_Q else 0
        indptr = rewards.indptr
        tied = max(1, rewards.most_moves)
        self.drawn = 0
        """Draws the loop read so far (with ``self.ended``, how the compiled kernel sizes its fetches)."""
        self.ended = 0
        """Episodes run so far."""
        self.graph: loop.Graph
        self.table: loop.Table
        self.discounts: loop.Floats
        if self.compiled:
            from dusty_cli.learning.kernel_compiled import compiled

            # 32-bit room and move numbers halve the memory the loop walks through (apartments stay far
            # below 2**31 moves); the values stay float64, so results are unchanged.
            self.graph = (
                np.ascontiguousarray(indptr, dtype=np.int32),
                np.ascontiguousarray(rewards.target, dtype=np.int32),
                np.ascontiguousarray(rewards.reward, dtype=np.float64),
                np.array(slip, dtype=np.float64),
                n_rooms if starts is None else starts,
            )
            self.table = (
                np.zeros(n_moves),
                np.zeros(n_rooms),
                np.zeros(twin),
                np.zeros(tied, dtype=np.int64),
                np.zeros(1),
            )
            self._learn: loop.Learn = compiled(self.learner, bool(slip))
            self.discounts = np.array(discounts, dtype=np.float64)
        else:
            self.graph = (
                indptr.tolist(),
                rewards.target.tolist(),
                rewards.reward.tolist(),
                list(slip),
                n_rooms if starts is None else starts,
            )
            self.table = ([0.0] * n_moves, [0.0] * n_rooms, [0.0] * twin, [0] * tied, [0.0])
            self._learn = loop.loop_for(self.learner, bool(slip))
            self.discounts = discounts

    def values(self) -> np.ndarray:
        q = np.array(self.table[0], dtype=np.float64)
        return q * 0.5 if self.learner == loop.DOUBLE_Q else q  # Double Q's table holds A + B

    def episodes(self, draws: Draws, s: Settings, first: int, stop: int) -> int:
        """Run episodes ``first``..``stop - 1`` of the settings' schedule; return the moves made."""
        moves = 0
        for start in range(first, stop, SCHEDULE_CHUNK):
            end = min(start + SCHEDULE_CHUNK, stop)
            alphas: loop.Floats
            epsilons: loop.Floats
            if self.compiled:
                alphas = schedule_array(s.alpha, s.alpha_min, s.alpha_decay, s.episodes, start, end)
                epsilons = schedule_array(s.epsilon, s.epsilon_min, s.epsilon_decay, s.episodes, start, end)
            else:
                alphas = schedule(s.alpha, s.alpha_min, s.alpha_decay, s.episodes, start, end)
                epsilons = schedule(s.epsilon, s.epsilon_min, s.epsilon_decay, s.episodes, start, end)
            plan = (alphas, epsilons, s.gamma, s.max_steps, self.learner, self.discounts)
            moves += self._plan_compiled(draws, plan) if self.compiled else self._plan_python(draws, plan)
        return moves

    def _plan_python(self, draws: Draws, plan: loop.Plan) -> int:
        """Every episode of ``plan``, fetching draws whenever the loop stops short of them."""
        state = loop.new_state()
        moves = 0
        while state[loop.EPISODE] < len(plan[0]):
            draws.ensure(loop.MOST_DRAWS)
            state[loop.POS] = draws.pos
            moves += self._learn(self.graph, self.table, draws.buffer, state, plan)
            draws.pos = state[loop.POS]
        return moves

    def _plan_compiled(self, draws: Draws, plan: loop.Plan) -> int:
        """``_plan_python`` for arrays. Each fetch asks for about the draws the plan's remaining episodes
        will read at the run's rate so far: a call of the compiled loop and a fetch cost microseconds
        each, a draw made and never read about 2 ns (the chunk size never changes a result)."""
        state = np.array(loop.new_state(), dtype=np.int64)
        episodes = len(plan[0])
        moves = 0
        while state[loop.EPISODE] < episodes:
            done = int(state[loop.EPISODE])
            wanted = 0
            if self.ended:
                wanted = (self.drawn * (episodes - done)) // self.ended + (self.drawn // self.ended + 1) * 8
            if self.drawn > PREFETCH_DRAWS and prefetch_pays():
                draws.prefetch()
            stream = draws.array(loop.MOST_DRAWS, wanted)
            state[loop.POS] = before = draws.pos
            moves += self._learn(self.graph, self.table, stream, state, plan)
            draws.pos = int(state[loop.POS])
            self.drawn += draws.pos - before
            self.ended += int(state[loop.EPISODE]) - done
        return moves


def discount_table(gamma: float, max_steps: int) -> list[float]:
    """``gamma ** t`` for the first ``DISCOUNTS`` moves of an episode (the loop's return lookup)."""
    return [gamma ** float(t) for t in range(min(max_steps, DISCOUNTS))]


def schedule_array(start: float, floor: float, decay: str, episodes: int, first: int, stop: int) -> np.ndarray:
    """``schedule`` as an array for the compiled kernel; a constant one without a Python list."""
    if decay == "none" or episodes == 1:
        return constant_array(stop - first, float(start))
    values = schedule(start, floor, decay, episodes, first, stop)
    if values and values[0] == values[-1]:  # equal ends of a monotone schedule: constant
        return constant_array(len(values), values[0])
    return np.asarray(values, dtype=np.float64)


def constant_array(size: int, value: float) -> np.ndarray:
    """``np.full(size, value)`` without its Python wrapper (a few microseconds of a short compiled run)."""
    values = np.empty(size)
    values.fill(value)
    return values
