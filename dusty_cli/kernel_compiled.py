"""The optional compiled kernel (``pip install 'dusty[fast]'``): the Python kernel's loop, in numba.

It makes the same draws in the same order and the same floating-point
operations in the same order as ``trainer.PythonKernel``, so it gives
bit-identical tables and step counts. Importing this module imports numba;
the trainer only does so when numba is installed and the job is big enough.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from dusty_cli.rewards import Rewards

_32 = np.uint64(32)
_11 = np.uint64(11)
UNIT = 2.0**-53


@njit(cache=True, nogil=True)
def _pick(x, k):
    return np.int64(((x >> _32) * np.uint64(k)) >> _32)


@njit(cache=True, nogil=True)
def _episodes(indptr, target, reward, q, best, tied, buffer, pos, alphas, epsilons, gamma, max_steps, n_rooms):
    """Run episodes until the schedule ends or the buffer may run short; return (episodes, pos, steps).

    ``tied`` is scratch space for the moves tied for a room's best value (as long as the most moves of a room).
    """
    steps = 0
    done = 0
    need = 1 + 2 * max_steps
    for e in range(len(alphas)):
        if len(buffer) - pos < need:
            break
        alpha = alphas[e]
        epsilon = epsilons[e]
        keep = 1.0 - alpha
        room = _pick(buffer[pos], n_rooms)
        pos += 1
        for _ in range(max_steps):
            lo = indptr[room]
            k = indptr[room + 1] - lo
            if k == 0:
                break
            if epsilon >= 1.0 or float(buffer[pos] >> _11) * UNIT < epsilon:
                if epsilon < 1.0:
                    pos += 1
                move = lo + _pick(buffer[pos], k)
                pos += 1
            else:
                pos += 1
                top = best[room]
                count = 0
                for i in range(lo, lo + k):
                    if q[i] == top:
                        tied[count] = i
                        count += 1
                if count == 1:
                    move = tied[0]
                else:
                    move = tied[_pick(buffer[pos], count)]
                    pos += 1
            nxt = target[move]
            r = reward[move]
            old = q[move]
            new = keep * old + alpha * (r + gamma * best[nxt])
            q[move] = new
            if new > best[room]:
                best[room] = new
            elif old == best[room] and new < old:
                m = q[lo]
                for i in range(lo + 1, lo + k):
                    if q[i] > m:
                        m = q[i]
                best[room] = m
            steps += 1
            if r >= 1.0:
                break
            room = nxt
        done += 1
    return done, pos, steps


class CompiledKernel:
    """Same interface as ``trainer.PythonKernel``; state lives in numpy arrays."""

    def __init__(self, rewards: Rewards) -> None:
        # 32-bit room and move numbers halve the memory the loop walks through (apartments stay far
        # below 2**31 moves); the values stay float64, so results are unchanged.
        self.indptr = np.ascontiguousarray(rewards.indptr, dtype=np.int32)
        self.target = np.ascontiguousarray(rewards.target, dtype=np.int32)
        self.reward = np.ascontiguousarray(rewards.reward, dtype=np.float64)
        self.n_rooms = rewards.n_rooms
        self.q = np.zeros(rewards.n_moves)
        self.best = np.zeros(rewards.n_rooms)
        self.tied = np.empty(max(1, int(np.max(np.diff(rewards.indptr)))), dtype=np.int64)

    def values(self) -> np.ndarray:
        return self.q.copy()

    def run(self, draws, alphas: list[float], epsilons: list[float], s) -> int:
        alphas_left = _as_array(alphas)
        epsilons_left = _as_array(epsilons)
        steps = 0
        while len(alphas_left):
            buffer, pos = draws.array(1 + 2 * s.max_steps)
            done, pos, moved = _episodes(
                self.indptr, self.target, self.reward, self.q, self.best, self.tied, buffer, pos,
                alphas_left, epsilons_left, s.gamma, s.max_steps, self.n_rooms,
            )  # fmt: skip
            draws.pos = pos
            steps += moved
            alphas_left, epsilons_left = alphas_left[done:], epsilons_left[done:]
        return steps


def _as_array(values: list[float]) -> np.ndarray:
    """A schedule as an array; a constant one (equal ends of a monotone schedule) without a Python loop."""
    if values and values[0] == values[-1]:
        return np.full(len(values), values[0])
    return np.asarray(values, dtype=np.float64)
