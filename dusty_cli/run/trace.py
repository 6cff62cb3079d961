"""``dusty trace``: the first episodes of training, move by move (training, shown).

The trace runs the one training loop (``dusty_cli.learning.loop.learn``) itself, on the
trainer's own graph and tables (``trainer.Learning``) and the seed's own stream, one
move per call: each call gets a window of exactly ``loop.MOST_DRAWS`` draws, which
is what the loop needs to start one move, so it stops after it. Between calls the
trace keeps what the loop read and wrote: the draws it consumed, the move it chose
and the move it made (``loop.MOVE`` and ``loop.TAKEN``), and the tables before and
after. Every number of a step comes from there; the choice's draws are told apart
with the loop's own ``choose`` and ``pick``, and checked against what the loop did.
So the table after N episodes is ``train --episodes N``'s, bit for bit.

``--walk`` replays a walk the user chose: the same loop, given draws that make
its choices the walk's moves (and never slip); Double Q's coin and SARSA's last
choice come from the seed's stream.

With ``clean: all`` the loop runs on the augmented graph (``model.tour``): a step's
``room``, ``move`` and ``taken`` are then states and their moves, which ``TraceReport.tour``
turns back into rooms and dirty sets.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from dusty_cli.errors import UnknownRoom, UsageError
from dusty_cli.learning import loop
from dusty_cli.learning.draws import Draws
from dusty_cli.learning.solver import slip_per_room
from dusty_cli.learning.trainer import Learning, schedule
from dusty_cli.model.apartment import Apartment
from dusty_cli.model.settings import Settings
from dusty_cli.model.tour import Tour, task_of, with_clean
from dusty_cli.names import listing, plural, room_index
from dusty_cli.run.common import apartment_of, settings_for

MAX_TRACE_EPISODES = 10_000
"""A trace runs at most this many episodes (it keeps every step it shows)."""


@dataclass(frozen=True)
class TraceStep:
    """One move of a traced run and its update, every number as the loop read or wrote it."""

    episode: int
    """1-based."""
    step: int
    """1-based, within the episode."""
    room: int
    move: int
    """The chosen move (an index of ``Rewards.target``): the one updated."""
    taken: int
    """The move made: the chosen one unless the floor slipped."""
    choice: str
    """'explore', 'greedy' or 'walk'."""
    draw: float | None
    """The ε draw ``u`` (explore when ``u < ε``), or None when none was drawn (ε = 1, or a walk)."""
    tied: int
    """Moves tied for the room's best value, for a greedy choice (a draw breaks a tie); else 0."""
    alpha: float
    epsilon: float
    slip: float
    """The room's slip probability (0 when it does not slip)."""
    slip_draw: float | None
    """The slip draw ``u`` (slips when ``u < slip``), or None."""
    reward: float
    old: float
    """The updated table's value before the update (Double Q: the updated one of its two tables)."""
    new: float
    """The same after it."""
    value: float
    """The reported table's value of the move after the update (Double Q: the mean of the two)."""
    ahead_moves: tuple[int, ...]
    """The moves out of the room reached whose values the target reads, in room order."""
    ahead_values: tuple[float, ...]
    """Their values when the target read them (Double Q: the other table's)."""
    ahead: float
    """The bootstrapped value: the max (Q), the next move's value (SARSA), the ε-greedy mean
    (Expected SARSA), the other table's value of the own table's best move (Double Q)."""
    next_move: int
    """SARSA's next move, or Double Q's best move of the updating table; -1 otherwise."""
    table: str
    """Double Q's table updated, 'A' or 'B'; '' for the other learners."""
    ended: str
    """'dust' ('clean' with ``clean: all``: the last dusty room cleaned), 'max steps', 'no door' when the
    episode ends with this move, else ''."""

    @property
    def slipped(self) -> bool:
        return self.slip_draw is not None and self.slip_draw < self.slip


@dataclass(frozen=True, eq=False)
class TraceReport:
    """A traced run: its steps (the first ``moves`` of them), start rooms and final table."""

    apartment: Apartment
    settings: Settings
    steps: tuple[TraceStep, ...]
    starts: tuple[int, ...]
    """The start room of each episode run."""
    moves: int
    """Moves made in all (``len(steps)`` unless ``--moves`` capped the steps kept)."""
    q: np.ndarray
    """The table after the last episode, aligned with ``Rewards.target``: ``train``'s, bit for bit."""
    walk: tuple[int, ...] | None = None
    """The walk replayed (rooms), or None for training's own moves."""
    tour: Tour | None = None
    """With ``clean: all``: the augmented graph whose states the steps' rooms and moves are."""

    @property
    def left_out(self) -> int:
        return self.moves - len(self.steps)

    @property
    def table(self) -> np.ndarray:
        """The final table by the apartment's own moves: ``q``, or with ``clean: all`` the start states' values."""
        return self.q if self.tour is None else self.tour.start_values(self.q, self.apartment.rewards.indptr)


def trace(
    apartment: Apartment | str | Path,
    flags: Mapping[str, Any] | None = None,
    *,
    moves: int | None = None,
    walk: Sequence[str] | None = None,
    repeat: int = 1,
    first: int | None = None,
    clean: str | None = None,
) -> TraceReport:
    """Trace the ``flags['episodes']`` episodes (2 when not given), or ``repeat`` replays of ``walk``.

    ``first`` traces only the first episodes of that run (its decay schedules are the whole run's):
    what ``dusty report``'s episode player shows. ``clean`` (``first`` or ``all``) replaces the file's rule.
    """
    apartment = with_clean(apartment_of(apartment), clean)
    given = dict(flags or {})
    if walk is not None:
        given["episodes"] = repeat
    elif given.get("episodes") is None and first is None:
        given["episodes"] = 2
    settings = settings_for(apartment, given)
    settings = replace(settings, until_converged=False)  # a trace shows the episodes asked for, all of them
    if first is None and settings.episodes > MAX_TRACE_EPISODES:
        raise UsageError(f"--episodes {settings.episodes}: a trace shows at most {MAX_TRACE_EPISODES:,} episodes")
    if moves is not None and moves < 0:
        raise UsageError(f"--moves {moves}: give 0 or more moves to show")
    rooms = walk_rooms(apartment, walk) if walk is not None else None
    tracer = Tracer(apartment, settings, moves, settings.episodes if first is None else min(first, settings.episodes))
    if rooms is None:
        tracer.train()
    else:
        tracer.replay(rooms)
    return TraceReport(
        apartment,
        settings,
        tuple(tracer.steps),
        tuple(tracer.starts),
        tracer.made,
        tracer.kernel.values(),
        rooms,
        apartment.tour if apartment.clean == "all" else None,
    )


def walk_rooms(apartment: Apartment, walk: Sequence[str]) -> tuple[int, ...]:
    """The walk's rooms by index; each step must go through a door (UsageError otherwise)."""
    names = [name.strip() for name in walk]
    if len(names) < 2:
        raise UsageError("--walk: give at least two rooms, separated by commas, e.g. --walk hallway,bedroom")
    rooms = []
    for name in names:
        try:
            rooms.append(room_index(apartment.rooms, name))
        except UnknownRoom as error:
            raise UsageError(f"--walk: {error}") from None
    rewards = apartment.rewards
    for a, b in itertools.pairwise(rooms):
        if b not in rewards.target[rewards.moves(a)].tolist():
            doors = [apartment.rooms[t] for t in rewards.target[rewards.moves(a)].tolist()]
            reach = f"its doors lead to {listing(doors, limit=6)}" if doors else "it has no door"
            raise UsageError(f"--walk: no door from {apartment.rooms[a]} to {apartment.rooms[b]}; {reach}")
    return tuple(rooms)


def forced_pick(index: int, k: int) -> int:
    """A draw ``y`` that ``loop.pick(y, k)`` maps to ``index`` (the smallest such draw)."""
    y = (-(-(index << 32) // k)) << 21
    assert loop.pick(y, k) == index
    return y


NEVER_SLIPS = (1 << 53) - 1
"""The largest draw: ``u`` just below 1, never below a slip probability (which is below 1)."""


class Before:
    """A table as it was before one move: the current list, with the entries the move wrote put back."""

    def __init__(self, now: loop.Floats, saved: dict[int, float]) -> None:
        self.now, self.saved = now, saved

    def __getitem__(self, index: int) -> float:
        return self.saved.get(index, self.now[index])


class Tracer:
    """Runs the loop one move per call on a ``trainer.Learning``'s lists, keeping each move as a ``TraceStep``."""

    def __init__(self, apartment: Apartment, settings: Settings, keep: int | None, episodes: int) -> None:
        self.apartment, self.settings, self.keep = apartment, settings, keep
        task = task_of(apartment)
        self.rewards = task.rewards
        self.n_starts = len(apartment.rooms)
        self.slip = slip_per_room(task.slip, self.rewards.n_rooms)
        self.kernel = Learning(self.rewards, settings, self.slip, "python", False, task.starts)
        self.draws = Draws(settings.seed)
        s = settings
        self.alphas = schedule(s.alpha, s.alpha_min, s.alpha_decay, s.episodes, 0, episodes)
        self.epsilons = schedule(s.epsilon, s.epsilon_min, s.epsilon_decay, s.episodes, 0, episodes)
        self.plan: loop.Plan = (self.alphas, self.epsilons, s.gamma, s.max_steps, self.kernel.learner, [])
        self.state = loop.new_state()
        self.steps: list[TraceStep] = []
        self.starts: list[int] = []
        self.made = 0

    def train(self) -> None:
        """Training's own episodes (the first ones of the plan), from the seed's stream."""
        while self.state[loop.EPISODE] < len(self.alphas):
            self.draws.pos += self.call(self.stream(loop.MOST_DRAWS))

    def replay(self, rooms: tuple[int, ...]) -> None:
        """The walk, once per episode: its start room, then each of its moves, forced through the draws."""
        moves, states = [], [rooms[0]]
        for b in rooms[1:]:  # with clean: all, the walk's states follow from its rooms
            if self.rewards.indptr[states[-1]] == self.rewards.indptr[states[-1] + 1]:
                break  # all clean: the episode ends there (said below)
            moves.append(self.move_between(states[-1], b))
            states.append(int(self.rewards.target[moves[-1]]))
        for episode in range(len(self.alphas)):
            self.state = loop.new_state()
            self.state[loop.EPISODE] = episode
            epsilon = self.epsilons[episode]
            if epsilon <= 0.0:
                raise UsageError(
                    "--walk: the walk's moves are explorations, so it needs --epsilon above 0 (1 is the default)"
                )
            self.forced([forced_pick(rooms[0], self.n_starts)])
            for index, move in enumerate([*moves, -1][: len(rooms) - 1]):
                if self.state[loop.ROOM] < 0:
                    where = self.apartment.rooms[rooms[index]]
                    found = "it cleaned every dusty room" if self.apartment.clean == "all" else "it found dust"
                    why = f"--max-steps is {index}" if index == self.settings.max_steps else found
                    moves_made = plural(index, "move")
                    raise UsageError(
                        f"--walk: the episode ends in {where} after {moves_made} ({why}); end the walk there"
                    )
                room = states[index]
                prefix: list[int] = []
                if self.state[loop.CHOSEN] < 0:
                    prefix += self.choice_draws(room, move, epsilon)
                if self.slip and self.slip[room] > 0.0:
                    prefix.append(NEVER_SLIPS)
                if self.kernel.learner == loop.SARSA and index + 1 < len(moves):
                    prefix += self.choice_draws(states[index + 1], moves[index + 1], epsilon)
                self.forced(prefix)

    def move_between(self, a: int, b: int) -> int:
        """The move out of state ``a`` into room ``b`` (a state is its room with ``clean: first``)."""
        lo = int(self.rewards.indptr[a])
        n = len(self.apartment.rooms)
        return lo + [t % n for t in self.rewards.target[self.rewards.moves(a)].tolist()].index(b)

    def choice_draws(self, room: int, move: int, epsilon: float) -> list[int]:
        lo, k = int(self.rewards.indptr[room]), int(self.rewards.indptr[room + 1] - self.rewards.indptr[room])
        pick = forced_pick(move - lo, k)
        return [pick] if epsilon >= 1.0 else [0, pick]

    def forced(self, prefix: list[int]) -> None:
        """One call with the forced draws first, then the seed's stream (Double Q's coin, SARSA's last choice)."""
        # Exactly MOST_DRAWS in all: enough for one move (at most 5 forced, 2 from the stream), and
        # fewer than MOST_DRAWS left after it, so the loop stops after one move.
        window = prefix + self.stream(loop.MOST_DRAWS - len(prefix))
        consumed = self.call(window, walk=True)
        assert consumed >= len(prefix), "the loop left some of the walk's draws unread"
        self.draws.pos += consumed - len(prefix)

    def stream(self, count: int) -> list[int]:
        """The next ``count`` draws of the seed's stream (at most ``MOST_DRAWS``), left unread."""
        self.draws.ensure(loop.MOST_DRAWS)
        buffer = self.draws.buffer
        assert isinstance(buffer, list), "ensure keeps the draws of the Python kernel in a list"
        return buffer[self.draws.pos : self.draws.pos + count]

    def call(self, window: list[int], walk: bool = False) -> int:
        """One call of the loop on ``window``; keeps the move it made; returns the draws it consumed.

        A move writes only its own room's entries (its Q value, the room's best value, Double Q's
        two cells), so those are what is kept from before the call: O(doors of the room) a move.
        """
        q, best, twin, _, _ = self.kernel.table
        room = self.state[loop.ROOM]
        lo, hi = (self.kernel.graph[0][room], self.kernel.graph[0][room + 1]) if room >= 0 else (0, 0)
        half = len(twin) // 2
        before = (
            Before(q, {i: q[i] for i in range(lo, hi)}),
            Before(best, {room: best[room]} if room >= 0 else {}),
            Before(twin, {j: twin[j] for i in range(lo, hi) for j in (i, half + i)} if half else {}),
            list(self.state),
        )
        self.state[loop.POS] = 0
        made = loop.learn(self.kernel.graph, self.kernel.table, window, self.state, self.plan)
        consumed = self.state[loop.POS]
        if made == 0:
            if self.state[loop.ROOM] >= 0 and before[3][loop.ROOM] < 0:
                self.starts.append(self.state[loop.ROOM])
            return consumed
        assert made == 1
        self.made += 1
        if self.keep is None or len(self.steps) < self.keep:
            self.steps.append(self.step(before, window, walk))
        return consumed

    def step(self, before: tuple[Before, Before, Before, list[int]], window: list[int], walk: bool) -> TraceStep:
        q0, best0, twin0, state0 = before
        q, _, twin, _, _ = self.kernel.table
        state, rewards = self.state, self.rewards
        indptr, target, reward = self.kernel.graph[0], self.kernel.graph[1], self.kernel.graph[2]
        room, move, taken = state0[loop.ROOM], state[loop.MOVE], state[loop.TAKEN]
        episode = state0[loop.EPISODE]
        alpha, epsilon = self.alphas[episode], self.epsilons[episode]
        lo, k = indptr[room], indptr[room + 1] - indptr[room]
        pos, choice, draw, tied = 0, "walk" if walk else "explore", None, 0
        if state0[loop.CHOSEN] < 0:  # the loop chose this move now, with the loop's own rule
            chosen, pos = loop.choose(window, 0, q0, best0, [0] * k, room, lo, k, epsilon)
            assert chosen == move, "the trace's reading of the draws differs from the loop's choice"
            if epsilon < 1.0 and not walk:
                draw = window[0] * loop.UNIT
                if draw >= epsilon:
                    choice = "greedy"
                    tied = sum(1 for i in range(lo, lo + k) if q0[i] == best0[room])
        else:  # SARSA chose it at its previous move
            assert state0[loop.CHOSEN] == move
            choice = "walk" if walk else "chosen"
        p = self.slip[room] if self.slip else 0.0
        slip_draw = None
        if p > 0.0:
            slip_draw = window[pos] * loop.UNIT
            pos += 2 if slip_draw < p else 1
            assert (taken == move) if slip_draw >= p else taken == lo + loop.pick(window[pos - 1], k)
        nxt, r = target[taken], reward[taken]
        a_lo, a_k = indptr[nxt], indptr[nxt + 1] - indptr[nxt]
        ahead_moves = tuple(range(a_lo, a_lo + a_k))
        learner, next_move, table_name = self.kernel.learner, -1, ""
        n = rewards.n_moves
        if learner == loop.DOUBLE_Q:
            own = 0 if loop.pick(window[pos], 2) == 0 else n
            other = n - own
            table_name = "A" if own == 0 else "B"
            old, new = twin0[own + move], twin[own + move]
            assert twin[other + move] == twin0[other + move]
            ahead_values = tuple(twin0[other + i] for i in ahead_moves)
            ahead = 0.0
            if a_k > 0:
                next_move = loop.first_argmax(twin0, own + a_lo, a_k) - own
                ahead = twin0[other + next_move]
        else:
            old, new = q0[move], q[move]
            ahead_values = tuple(q0[i] for i in ahead_moves)
            if learner == loop.SARSA:
                next_move = state[loop.CHOSEN] if a_k > 0 else -1
                ahead = q0[next_move] if a_k > 0 else 0.0
            elif learner == loop.EXPECTED_SARSA:
                ahead = (1.0 - epsilon) * best0[nxt] + epsilon * (sum(ahead_values) / a_k) if a_k else 0.0
            else:
                ahead = best0[nxt] if a_k > 0 else 0.0
        ended = ""
        if state[loop.ROOM] < 0:
            ended = ("clean" if self.apartment.clean == "all" else "dust") if r >= 1.0 else "max steps"
        elif a_k == 0:
            ended = "no door"
        return TraceStep(
            episode=episode + 1,
            step=state0[loop.STEP] + 1,
            room=room,
            move=move,
            taken=taken,
            choice=choice,
            draw=draw,
            tied=tied,
            alpha=alpha,
            epsilon=epsilon,
            slip=p,
            slip_draw=slip_draw,
            reward=r,
            old=old,
            new=new,
            value=q[move] * 0.5 if learner == loop.DOUBLE_Q else q[move],  # as Learning.values() reports it
            ahead_moves=ahead_moves,
            ahead_values=ahead_values,
            ahead=ahead,
            next_move=next_move,
            table=table_name,
            ended=ended,
        )
