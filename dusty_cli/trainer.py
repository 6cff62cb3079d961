"""Tabular Q-learning on a reward graph, as the article's text describes it.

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
    Every draw is one raw 64-bit output ``x`` of numpy's PCG64 bit generator
    seeded with ``seed``; numpy keeps that raw stream stable across versions.
    A draw picks one of ``k`` choices as ``((x >> 32) * k) >> 32``, the high
    32 bits scaled to ``[0, k)``, and is a uniform number ``u`` in [0, 1) as
    ``(x >> 11) * 2**-53``. An episode takes one draw for its start room (``k``
    = number of rooms). Then each move takes, while epsilon is below 1, one
    ``u`` (explore when ``u < epsilon``); then, when exploring, one draw for the
    move (``k`` = the room's moves, in room order), or, when greedy and several
    moves tie for the largest Q, one draw among the tied moves (in room order).
    While epsilon is 1 no ``u`` is drawn, so each move takes exactly one draw.
    Draws are fetched in chunks and consumed in this fixed order, so the chunk
    size never changes a result.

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
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from dusty_cli.errors import DustyError
from dusty_cli.rewards import Rewards
from dusty_cli.settings import Settings
from dusty_cli.solver import max_error, normalize

CHUNK = 1 << 13
"""Raw draws fetched from the bit generator at a time, at most: 64 KiB, small enough for the
allocator to reuse memory instead of mapping fresh pages for every chunk."""
FIRST_CHUNK = 1 << 12
"""The first fetch is this small (a short run needs few draws); each next one doubles, up to CHUNK."""

UNIT = 2.0**-53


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
    """(episodes run, largest error against the reference) at each check, when a reference was given."""
    stopped_early: bool = False


class Draws:
    """The run's raw PCG64 stream, handed out in chunks."""

    def __init__(self, seed: int | np.random.SeedSequence, chunk: int | None = None) -> None:
        self._bits = np.random.PCG64(seed)
        self._chunk = chunk or CHUNK
        self._next = min(FIRST_CHUNK, self._chunk)
        self.buffer: list[int] = []
        self.pos = 0

    def _fetch(self, needed: int) -> np.ndarray:
        size = max(self._next, needed)
        self._next = min(2 * self._next, self._chunk)
        return self._bits.random_raw(size)

    def ensure(self, needed: int) -> None:
        """Make at least ``needed`` unread draws available in ``buffer`` from ``pos``."""
        if len(self.buffer) - self.pos >= needed:
            return
        rest = self.buffer[self.pos :]
        self.buffer = rest + self._fetch(needed).tolist()
        self.pos = 0

    def array(self, needed: int) -> tuple[np.ndarray, int]:
        """Like ``ensure``, for the compiled kernel: the buffer as a uint64 array, and ``pos``."""
        if not isinstance(self.buffer, np.ndarray):
            self.buffer = np.asarray(self.buffer, dtype=np.uint64)
        if len(self.buffer) - self.pos < needed:
            self.buffer = np.concatenate([self.buffer[self.pos :], self._fetch(needed)])
            self.pos = 0
        return self.buffer, self.pos


KERNELS = ("auto", "python", "compiled")

AUTO_COMPILED_MOVES = 4_000_000
"""With ``kernel="auto"``, the compiled kernel is used when numba is installed and
``episodes * max_steps`` (a bound on the moves) reaches this; below it, numba's
import and cached-compile load cost more than they save."""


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


def make_kernel(kernel: str, rewards: Rewards):
    if kernel == "compiled":
        from dusty_cli.kernel_compiled import CompiledKernel

        return CompiledKernel(rewards)
    return PythonKernel(rewards)


def schedule(start: float, floor: float, decay: str, episodes: int, first: int = 0, stop: int | None = None) -> list[float]:
    """The value of a decaying setting at episodes ``first``..``stop - 1`` of ``episodes``.

    It is ``start`` at the first episode and ``floor`` at the last; linear moves
    by equal steps, exponential by equal factors. Plain Python floats, so the
    values never depend on numpy's vectorized math.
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
    reference: np.ndarray | None = None,
    seed: int | np.random.SeedSequence | None = None,
    progress: Callable[[int], None] | None = None,
    kernel: str = "auto",
) -> Training:
    """Run Q-learning on ``rewards`` with ``settings``; pure and deterministic in the seed.

    ``reference`` (exact normalized values per move) makes the run record its
    learning curve. ``seed`` replaces ``settings.seed`` (for spawned streams).
    ``progress`` is told the number of episodes run after each check window.
    ``kernel`` is ``python``, ``compiled`` (numba) or ``auto``; all give identical results.
    """
    kernel = make_kernel(choose_kernel(kernel, settings), rewards)
    draws = Draws(settings.seed if seed is None else seed)
    checking = settings.until_converged or reference is not None or progress is not None
    window = check_window(settings, rewards.n_rooms) if checking else settings.episodes
    must_learn = leads_to_reward(rewards) if settings.until_converged else None
    done = steps = 0
    previous = np.zeros(rewards.n_moves)
    curve: list[tuple[int, float]] = []
    stopped_early = False
    while done < settings.episodes:
        end = min(done + window, settings.episodes)
        alphas = schedule(settings.alpha, settings.alpha_min, settings.alpha_decay, settings.episodes, done, end)
        epsilons = schedule(settings.epsilon, settings.epsilon_min, settings.epsilon_decay, settings.episodes, done, end)
        steps += kernel.run(draws, alphas, epsilons, settings)
        done = end
        if not checking:
            continue
        q = kernel.values()
        normalized = normalize(q)
        if reference is not None:
            curve.append((done, max_error(normalized, reference)))
        if progress is not None:
            progress(done)
        settled = bool(normalized.any()) and max_error(normalized, previous) < settings.tol
        if settings.until_converged and settled and bool(np.all(q[must_learn] > 0)):
            stopped_early = done < settings.episodes
            break
        previous = normalized
    return Training(q=kernel.values(), steps=steps, episodes=done, curve=tuple(curve), stopped_early=stopped_early)


def check_window(settings: Settings, n_rooms: int) -> int:
    """Episodes between two checks (early stopping, learning curve, progress)."""
    if settings.check_every is not None:
        return settings.check_every
    if settings.until_converged:
        return max(100, 10 * n_rooms)
    return max(100, settings.episodes // 100)


def leads_to_reward(rewards: Rewards) -> np.ndarray:
    """Per move: can a reward be earned by this move or by some walk after it? (From the map alone.)"""
    source = rewards.source()
    # Moves grouped by the room they lead into, to walk the map backwards.
    order = np.argsort(rewards.target, kind="stable")
    into = np.zeros(rewards.n_rooms + 1, dtype=np.int64)
    np.cumsum(np.bincount(rewards.target, minlength=rewards.n_rooms), out=into[1:])
    came_from = source[order].tolist()
    into = into.tolist()
    reaches = [False] * rewards.n_rooms
    stack = sorted(set(source[rewards.reward > 0].tolist()))
    for room in stack:
        reaches[room] = True
    while stack:
        room = stack.pop()
        for previous in came_from[into[room] : into[room + 1]]:
            if not reaches[previous]:
                reaches[previous] = True
                stack.append(previous)
    return (rewards.reward > 0) | np.array(reaches, dtype=bool)[rewards.target]


class PythonKernel:
    """The reference kernel: plain Python over lists, one loop iteration per move."""

    def __init__(self, rewards: Rewards) -> None:
        self.indptr = rewards.indptr.tolist()
        self.target = rewards.target.tolist()
        self.reward = rewards.reward.tolist()
        self.n_rooms = rewards.n_rooms
        self.q = [0.0] * rewards.n_moves
        self.best = [0.0] * rewards.n_rooms

    def values(self) -> np.ndarray:
        return np.array(self.q, dtype=np.float64)

    def run(self, draws: Draws, alphas: list[float], epsilons: list[float], s: Settings) -> int:
        """Run one episode per entry of ``alphas``/``epsilons``; return the moves made."""
        indptr, target, reward, q, best = self.indptr, self.target, self.reward, self.q, self.best
        n_rooms, gamma, max_steps = self.n_rooms, s.gamma, s.max_steps
        steps = 0
        for alpha, epsilon in zip(alphas, epsilons):
            keep = 1.0 - alpha
            draws.ensure(1 + 2 * max_steps)
            buffer, pos = draws.buffer, draws.pos
            room = ((buffer[pos] >> 32) * n_rooms) >> 32
            pos += 1
            for _ in range(max_steps):
                lo = indptr[room]
                k = indptr[room + 1] - lo
                if k == 0:
                    break
                if epsilon >= 1.0 or (buffer[pos] >> 11) * UNIT < epsilon:
                    if epsilon < 1.0:
                        pos += 1
                    move = lo + (((buffer[pos] >> 32) * k) >> 32)
                    pos += 1
                else:
                    pos += 1
                    top = best[room]
                    tied = [i for i in range(lo, lo + k) if q[i] == top]
                    if len(tied) == 1:
                        move = tied[0]
                    else:
                        move = tied[((buffer[pos] >> 32) * len(tied)) >> 32]
                        pos += 1
                nxt = target[move]
                r = reward[move]
                old = q[move]
                new = keep * old + alpha * (r + gamma * best[nxt])
                q[move] = new
                if new > best[room]:
                    best[room] = new
                elif old == best[room] and new < old:
                    best[room] = max(q[lo : lo + k])
                steps += 1
                if r >= 1.0:
                    break
                room = nxt
            draws.pos = pos
        return steps
