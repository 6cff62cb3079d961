"""Tabular Q-learning on a reward graph, as the article's text describes it.

Update rule, applied after every move s -> a that earns reward r::

    Q(s, a) <- (1 - alpha) * Q(s, a) + alpha * (r + gamma * max_b Q(a, b))

where the max runs over the moves out of room a (0 when a has none).

Episodes:
    Q starts at zero. Each episode starts in a uniformly random room. Each move
    is drawn uniformly among the current room's moves, and the robot goes into
    the room it chose. The episode ends after a move that earns 1 or more (it
    found dust), after ``max_steps`` moves, or in a room with no move at all.

    The article's code listing keeps the start room for the whole episode
    instead of moving the robot; both versions reach the same fixed point.

Random draws:
    Every draw is one raw 64-bit output ``x`` of numpy's PCG64 bit generator
    seeded with ``seed``; numpy keeps that raw stream stable across versions.
    A draw picks one of ``k`` choices as ``((x >> 32) * k) >> 32``, the high
    32 bits scaled to ``[0, k)``. An episode takes one draw for its start room
    (``k`` = number of rooms), then one per move (``k`` = the room's moves, in
    room order). Draws are fetched in chunks, consumed in this fixed order, so
    the chunk size never changes a result.

Cost:
    One move costs O(1) plus, rarely, O(moves of the room): the best value of
    each room is cached and rescanned only when its maximum decreases.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dusty_cli.rewards import Rewards
from dusty_cli.settings import Settings

CHUNK = 1 << 16
"""Raw draws fetched from the bit generator at a time."""


@dataclass(frozen=True, eq=False)
class Training:
    """The outcome of one run: raw learned values, one per move, and counts."""

    q: np.ndarray
    """Learned Q value of each move, aligned with ``Rewards.target``."""
    steps: int
    """Moves made (Q updates) over the whole run."""
    episodes: int
    """Episodes run."""


class Draws:
    """The run's raw PCG64 stream, handed out in chunks."""

    def __init__(self, seed: int, chunk: int | None = None) -> None:
        self._bits = np.random.PCG64(seed)
        self._chunk = chunk or CHUNK
        self.buffer: list[int] = []
        self.pos = 0

    def ensure(self, needed: int) -> None:
        """Make at least ``needed`` unread draws available in ``buffer`` from ``pos``."""
        if len(self.buffer) - self.pos >= needed:
            return
        rest = self.buffer[self.pos :]
        size = max(self._chunk, needed)
        self.buffer = rest + self._bits.random_raw(size).tolist()
        self.pos = 0


def train(rewards: Rewards, settings: Settings = Settings()) -> Training:
    """Run Q-learning on ``rewards`` with ``settings``; pure and deterministic in the seed."""
    q = [0.0] * rewards.n_moves
    best = [0.0] * rewards.n_rooms
    draws = Draws(settings.seed)
    steps = _run_python(rewards, q, best, draws, settings.episodes, settings)
    return Training(q=np.array(q, dtype=np.float64), steps=steps, episodes=settings.episodes)


def _run_python(rewards: Rewards, q: list[float], best: list[float], draws: Draws, episodes: int, s: Settings) -> int:
    """Run ``episodes`` episodes, updating ``q`` and ``best`` in place; return the moves made."""
    indptr = rewards.indptr.tolist()
    target = rewards.target.tolist()
    reward = rewards.reward.tolist()
    n_rooms = rewards.n_rooms
    alpha, keep, gamma, max_steps = s.alpha, 1.0 - s.alpha, s.gamma, s.max_steps
    steps = 0
    for _ in range(episodes):
        draws.ensure(max_steps + 1)
        buffer, pos = draws.buffer, draws.pos
        room = ((buffer[pos] >> 32) * n_rooms) >> 32
        pos += 1
        for _ in range(max_steps):
            lo = indptr[room]
            k = indptr[room + 1] - lo
            if k == 0:
                break
            move = lo + (((buffer[pos] >> 32) * k) >> 32)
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
