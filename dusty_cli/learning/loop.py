"""The training loop, written once: plain Python over lists, and compiled as it is by numba.

``learn`` is the whole learner: the Python kernel calls it on lists, and
``kernel_compiled`` hands this same function to ``numba.njit`` and calls it on
arrays (one compiled copy per learner and floor, ``loop_for``: the source is one). Both make the same draws and the same floating-point operations in the
same order, so they give bit-identical tables and step counts. The rules it
follows (update, exploration, slip, learners, the order of the draws) are
documented in ``dusty_cli.learning.trainer``.

The loop reads four small groups, so that it stays one readable function:

- ``graph`` = (indptr, target, reward, slip, starts): the reward graph (``Rewards``),
  the slip probability of each room (empty when no room slips) and the number of
  start rooms: an episode starts in one of the rooms ``0 .. starts - 1`` (every room
  with ``clean: first``; the start states of the augmented graph with ``clean: all``);
- ``table`` = (q, best, twin, tied, earned): the learned value of each move, each
  room's largest value (a cache), Double Q-learning's two tables one after the
  other (empty for the other learners), scratch room for the moves tied for a
  room's best value, and ``earned[0]``, the discounted return the episodes earned
  (``gamma ** (t - 1)`` for an episode that finds dust at its t-th move), kept
  when ``discounts`` is not empty;
- ``stream``: the draws ``y`` (see ``dusty_cli.learning.draws``);
- ``plan`` = (alphas, epsilons, gamma, max_steps, learner, discounts): one alpha
  and one epsilon per episode to run, the run's constants, and ``gamma ** t`` for
  the first few t (``discounts``, so that an episode's return rarely costs a
  power; empty when the returns are not wanted);

and keeps where it is in ``state`` (see the slots below), so that it can stop
when the stream runs short, even in the middle of an episode, and go on after
the caller fetched more draws: memory never depends on ``max_steps``.

Everything numba compiles lives in this file (numba's cache only notices a
change of the file that holds the function it compiles).
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the loop runs on lists (the Python kernel) and on arrays (the compiled one)
    from collections.abc import Callable
    from typing import Protocol, TypeAlias

    import numpy as np
    from numpy.typing import NDArray

    Ints: TypeAlias = list[int] | NDArray[np.int32] | NDArray[np.int64]
    Floats: TypeAlias = list[float] | NDArray[np.float64]
    Graph: TypeAlias = tuple[Ints, Ints, Floats, Floats, int]
    Table: TypeAlias = tuple[Floats, Floats, Floats, Ints, Floats]
    Plan: TypeAlias = tuple[Floats, Floats, float, int, int, Floats]
    Learn: TypeAlias = Callable[[Graph, Table, Ints, Ints, Plan], int]

    class Values(Protocol):
        """Values the helpers only read: a list, an array, or ``dusty trace``'s view of a table before a move."""

        def __getitem__(self, index: int, /) -> float: ...


UNIT = 2.0**-53
"""A draw ``y`` as a uniform number in [0, 1) is ``y * UNIT`` (see ``dusty_cli.learning.draws``)."""


def pick(y: int, k: int) -> int:
    """One of ``k`` choices (``0 <= pick < k``, for ``k < 2**31``) from the draw ``y``: the only
    draw-to-index rule, for the loop and the generators alike."""
    return ((y >> 21) * k) >> 32


Q_LEARNING, SARSA, EXPECTED_SARSA, DOUBLE_Q = 0, 1, 2, 3
"""The learners' numbers in ``plan`` (their names are ``settings.LEARNERS``, in this order)."""

MOST_DRAWS = 6
"""The most draws one move takes (choice 2, slip 2, SARSA's next choice 2 or Double Q's coin 1);
an episode's start takes one. ``learn`` only starts a move with this many draws in the stream."""

# Slots of ``state``: where the run is.
POS = 0
"""The next unread draw of ``stream``."""
EPISODE = 1
"""The episode being run, an index into the plan's alphas and epsilons."""
ROOM = 2
"""The robot's room, or -1 between episodes."""
STEP = 3
"""Moves made in this episode."""
CHOSEN = 4
"""SARSA's move chosen for the next step, or -1 (none yet)."""
MOVE = 5
"""The last move chosen in this call (the one updated), or -1 when the call made no move; written
once, on return, so that it costs nothing per move (``dusty trace`` runs one move per call)."""
TAKEN = 6
"""The last move actually made in this call (the chosen one, unless the floor slipped), or -1."""


def new_state() -> list[int]:
    """The state before the first episode of a plan (the caller sets ``POS``)."""
    return [0, 0, -1, 0, -1, -1, -1]


def choose(stream, pos, q, best, tied, room, lo, k, epsilon):  # type: (Ints, int, Values, Values, Ints, int, int, int, float) -> tuple[int, int]
    """An epsilon-greedy choice among the moves ``lo .. lo + k - 1`` of ``room``; returns (move, pos).

    While epsilon is 1, one pick among the moves. Otherwise one ``u`` (explore when
    ``u < epsilon``), then a pick among the moves when exploring, or, when greedy and
    several moves tie for the room's largest value, a pick among the tied moves.

    Its types are a comment for mypy, not annotations: numba reads a helper's return annotation, and
    ``tuple[int, int]`` made the compiled loop twice as slow wherever it calls ``choose``.
    """
    if epsilon >= 1.0:
        return lo + pick(stream[pos], k), pos + 1
    if stream[pos] * UNIT < epsilon:
        return lo + pick(stream[pos + 1], k), pos + 2
    top = best[room]
    count = 0
    for i in range(lo, lo + k):
        if q[i] == top:
            tied[count] = i
            count += 1
    if count == 1:
        return tied[0], pos + 1
    return tied[pick(stream[pos + 1], count)], pos + 2


def room_max(values: Values, lo: int, k: int) -> float:
    """The largest of ``values[lo : lo + k]`` (``k`` >= 1), scanning in room order."""
    top = values[lo]
    for i in range(lo + 1, lo + k):
        if values[i] > top:
            top = values[i]
    return top


def first_argmax(values: Values, lo: int, k: int) -> int:
    """The first slot of ``lo .. lo + k - 1`` holding their largest value (``k`` >= 1)."""
    found = lo
    for i in range(lo + 1, lo + k):
        if values[i] > values[found]:
            found = i
    return found


def learn(graph: Graph, table: Table, stream: Ints, state: Ints, plan: Plan) -> int:
    """Run the plan's episodes from ``state`` until they end or the stream runs short; return the moves made.

    On return ``state`` says where to go on: ``state[EPISODE] == len(alphas)`` when every
    episode ran, else the caller makes ``MOST_DRAWS`` more draws available and calls again.
    It runs ``loop_for`` the plan's learner and the graph's floor.
    """
    return loop_for(plan[4], len(graph[3]) > 0)(graph, table, stream, state, plan)


@functools.cache
def loop_for(learner: int, slippery: bool) -> Learn:
    """The one loop with its learner and its floor fixed: ``learn`` for plans of ``learner`` on graphs whose
    rooms slip (``slippery``: ``slip`` is not empty) or do not.

    The two are constants of the closure, so numba compiles each pair apart and drops the branches of
    the other learners and of slipping floors (a branch that is never taken still cost the compiled loop
    about a tenth of its time); in Python they are the same tests as before. Cached: one function a pair.
    """
    plain = learner == Q_LEARNING
    sarsa = learner == SARSA
    double = learner == DOUBLE_Q

    def learn(graph: Graph, table: Table, stream: Ints, state: Ints, plan: Plan) -> int:
        """``learn`` for this learner and floor (the plan's learner and the graph's slip are these)."""
        indptr, target, reward, slip, starts = graph
        q, best, twin, tied, earned = table
        alphas, epsilons, gamma, max_steps, _, discounts = plan
        n_moves = len(target)
        pos, episode, room, step, chosen = state[POS], state[EPISODE], state[ROOM], state[STEP], state[CHOSEN]
        moves = 0
        move = taken = -1
        while episode < len(alphas):
            if room < 0:  # a new episode: its start room
                if len(stream) - pos < MOST_DRAWS:
                    break
                room = pick(stream[pos], starts)
                pos += 1
                step = 0
                chosen = -1
            budget = (len(stream) - pos) // MOST_DRAWS
            if budget == 0:
                break
            if budget > max_steps - step:
                budget = max_steps - step
            alpha = alphas[episode]
            epsilon = epsilons[episode]
            keep = 1.0 - alpha
            made = 0
            ended = False
            for _ in range(budget):
                lo = indptr[room]
                k = indptr[room + 1] - lo
                if k == 0:
                    ended = True
                    break
                if not sarsa or chosen < 0:  # only SARSA chooses ahead
                    if epsilon >= 1.0:  # choose's first case and pick() spelled out: two calls a move cost Python 15%
                        move = lo + (((stream[pos] >> 21) * k) >> 32)
                        pos += 1
                    else:
                        move, pos = choose(stream, pos, q, best, tied, room, lo, k, epsilon)
                else:
                    move = chosen
                    chosen = -1
                taken = move  # the move actually made: the chosen one, unless the floor slips
                if slippery:
                    p = slip[room]
                    if p > 0.0:
                        if stream[pos] * UNIT < p:
                            taken = lo + pick(stream[pos + 1], k)
                            pos += 2
                        else:
                            pos += 1
                nxt = target[taken]
                r = reward[taken]
                old = q[move]
                if plain:
                    new = keep * old + alpha * (r + gamma * best[nxt])
                else:
                    ahead_lo = indptr[nxt]
                    ahead_k = indptr[nxt + 1] - ahead_lo
                    if double:
                        # One coin: 0 updates the first table, 1 the second; each bootstraps on the
                        # other table's value of its own best move (the first one in room order).
                        if pick(stream[pos], 2) == 0:
                            own, other = 0, n_moves
                        else:
                            own, other = n_moves, 0
                        pos += 1
                        ahead = 0.0
                        if ahead_k > 0:
                            ahead = twin[other + first_argmax(twin, own + ahead_lo, ahead_k) - own]
                        twin[own + move] = keep * twin[own + move] + alpha * (r + gamma * ahead)
                        new = twin[move] + twin[n_moves + move]
                    else:
                        ahead = 0.0
                        if ahead_k > 0:
                            if sarsa:
                                chosen, pos = choose(stream, pos, q, best, tied, nxt, ahead_lo, ahead_k, epsilon)
                                ahead = q[chosen]
                            else:  # Expected SARSA: the mean of the epsilon-greedy policy's values
                                total = 0.0
                                for i in range(ahead_lo, ahead_lo + ahead_k):
                                    total += q[i]
                                ahead = (1.0 - epsilon) * best[nxt] + epsilon * (total / ahead_k)
                        new = keep * old + alpha * (r + gamma * ahead)
                q[move] = new
                top = best[room]
                best[room] = new if new > top else top  # a store either way: numba makes it a select, not a branch
                if new < old and old == top:  # the room's best went down: look again
                    best[room] = room_max(q, lo, k)
                made += 1
                if r >= 1.0:
                    ended = True
                    if len(discounts) > 0:
                        t = step + made - 1
                        earned[0] += discounts[t] if t < len(discounts) else gamma ** float(t)
                    break
                room = nxt
            step += made
            moves += made
            if ended or step == max_steps:
                room = -1
                episode += 1
        state[POS] = pos
        state[EPISODE] = episode
        state[ROOM] = room
        state[STEP] = step
        state[CHOSEN] = chosen
        state[MOVE] = move
        state[TAKEN] = taken
        return moves

    return learn
