"""The learners (q, sarsa, expected-sarsa, double-q) and slippery floors, each checked bit for bit against a
plain re-implementation of its documented rule (dense matrix, one draw at a time), and shown to converge to
the table it is documented to converge to."""

import numpy as np
import pytest
from conftest import dense
from plans import rewards_from_matrix

from dusty_cli.errors import ApartmentError, SettingsError
from dusty_cli.learning.solver import reference, solve
from dusty_cli.learning.trainer import train
from dusty_cli.learning.values import greedy_slots, max_error, normalize
from dusty_cli.model.apartment import parse_apartment
from dusty_cli.model.settings import LEARNERS, Settings, check_setting


def reference_run(matrix, s: Settings, slip=()):
    """The trainer's documented rules, written plainly: returns (the reported table as N x N, moves, return)."""
    R = np.asarray(matrix, dtype=float)
    n = len(R)
    doors = [[a for a in range(n) if R[room, a] != -1] for room in range(n)]
    Q, A, B = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    bits = np.random.PCG64(s.seed)

    def draw():
        return int(bits.random_raw())

    def pick(k):
        return ((draw() >> 32) * k) >> 32

    def uniform():
        return (draw() >> 11) * 2.0**-53

    def value(start, floor, decay, e):
        if decay == "none" or s.episodes == 1:
            return start
        f = e / (s.episodes - 1)
        return start + (floor - start) * f if decay == "linear" else start * (floor / start) ** f

    def behaviour(room, door):
        return A[room, door] + B[room, door] if s.learner == "double-q" else Q[room, door]

    def choose(room, epsilon):
        if epsilon >= 1 or uniform() < epsilon:
            return doors[room][pick(len(doors[room]))]
        top = max(behaviour(room, d) for d in doors[room])
        tied = [d for d in doors[room] if behaviour(room, d) == top]
        return tied[0] if len(tied) == 1 else tied[pick(len(tied))]

    steps, earned = 0, 0.0
    for e in range(s.episodes):
        alpha = value(s.alpha, s.alpha_min, s.alpha_decay, e)
        epsilon = value(s.epsilon, s.epsilon_min, s.epsilon_decay, e)
        room = pick(n)
        chosen = None  # SARSA's next move
        for t in range(s.max_steps):
            if not doors[room]:
                break
            a = choose(room, epsilon) if chosen is None else chosen
            chosen = None
            made = a
            if slip and slip[room] > 0 and uniform() < slip[room]:
                made = doors[room][pick(len(doors[room]))]
            r, ahead_doors = R[room, made], doors[made]
            if s.learner == "double-q":
                own, other = (A, B) if pick(2) == 0 else (B, A)
                ahead = 0.0
                if ahead_doors:
                    best = max(ahead_doors, key=lambda d: (own[made, d], -d))  # the first of the largest
                    ahead = other[made, best]
                own[room, a] = (1.0 - alpha) * own[room, a] + alpha * (r + s.gamma * ahead)
            else:
                ahead = 0.0
                if ahead_doors and s.learner == "q":
                    ahead = max(Q[made, d] for d in ahead_doors)
                elif ahead_doors and s.learner == "sarsa":
                    chosen = choose(made, epsilon)
                    ahead = Q[made, chosen]
                elif ahead_doors:
                    mean = sum(Q[made, d] for d in ahead_doors) / len(ahead_doors)
                    ahead = (1.0 - epsilon) * max(Q[made, d] for d in ahead_doors) + epsilon * mean
                Q[room, a] = (1.0 - alpha) * Q[room, a] + alpha * (r + s.gamma * ahead)
            steps += 1
            if r >= 1:
                earned += s.gamma ** float(t)
                break
            room = made
    return ((A + B) / 2 if s.learner == "double-q" else Q), steps, earned


SETTINGS = {
    "uniform": Settings(episodes=250, seed=2),
    "eps0.3": Settings(episodes=250, seed=2, epsilon=0.3),
    "greedy": Settings(episodes=250, seed=5, epsilon=0.0, max_steps=12),
    "decays": Settings(
        episodes=250,
        seed=1,
        epsilon_decay="linear",
        epsilon_min=0.0,
        alpha=0.9,
        alpha_decay="exponential",
        alpha_min=0.1,
    ),
}
SLIPS = {"none": None, "everywhere": 0.3, "per-room": "per-room"}


def slips_for(rewards, how):
    if how == "per-room":
        return tuple((0.5 if room % 2 else 0.0) for room in range(rewards.n_rooms))
    return how


@pytest.mark.parametrize("slip", SLIPS, ids=str)
@pytest.mark.parametrize("name", SETTINGS, ids=str)
@pytest.mark.parametrize("learner", LEARNERS)
@pytest.mark.parametrize("key", ["five_rooms", "seven_rooms"])
def test_each_learner_is_bit_identical_to_its_documented_rule(article, key, learner, name, slip):
    matrix = article[key]["R"]
    rewards = rewards_from_matrix(matrix)
    settings = Settings(**{**SETTINGS[name].as_dict(), "learner": learner})
    slips = slips_for(rewards, SLIPS[slip])
    per_room = () if slips is None else (slips,) * rewards.n_rooms if np.isscalar(slips) else slips
    expected, steps, earned = reference_run(matrix, settings, per_room)
    result = train(rewards, settings, slip=slips, kernel="python", returns=True)
    assert result.steps == steps and result.earned == earned
    assert train(rewards, settings, slip=slips, kernel="python").earned == 0.0
    assert np.array_equal(dense(rewards, result.q), expected)


@pytest.mark.parametrize("learner", LEARNERS)
def test_no_slip_draws_nothing_and_changes_nothing(article, learner):
    rewards = rewards_from_matrix(article["seven_rooms"]["R"])
    settings = Settings(episodes=300, epsilon=0.4, learner=learner)
    plain = train(rewards, settings)
    for slip in (0.0, (0.0,) * rewards.n_rooms):
        again = train(rewards, settings, slip=slip)
        assert again.steps == plain.steps and np.array_equal(again.q, plain.q)


@pytest.mark.parametrize("learner", LEARNERS)
def test_slip_takes_one_draw_per_move_and_one_more_when_it_slips(learner):
    # Two rooms with a door each way, every move earns 1: each episode is one move. Its draws: the start
    # room, the choice (epsilon 1: one pick), u, a door when u < p; Double Q's coin; SARSA's next choice.
    from dusty_cli.learning import loop
    from dusty_cli.learning.trainer import LEARNER_CODES

    p, episodes = 0.5, 600
    stream = [x >> 11 for x in np.random.PCG64(3).random_raw(5000).tolist()]
    extra = {"q": 0, "sarsa": 1, "expected-sarsa": 0, "double-q": 1}[learner]
    expected = 0
    for _ in range(episodes):
        slips = stream[expected + 2] * 2.0**-53 < p
        expected += 3 + slips + extra
    graph = ([0, 1, 2], [1, 0], [1.0, 1.0], [p, p], 2)
    table = ([0.0, 0.0], [0.0, 0.0], [0.0] * 4 if learner == "double-q" else [], [0], [0.0])
    state = loop.new_state()
    plan = ([0.8] * episodes, [1.0] * episodes, 0.95, 100, LEARNER_CODES[learner], [1.0])
    assert loop.learn(graph, table, stream, state, plan) == episodes
    assert state[loop.POS] == expected and state[loop.EPISODE] == episodes
    assert expected < episodes * (4 + extra)  # some moves did not slip


def test_double_q_reports_the_mean_of_its_two_tables(article):
    rewards = rewards_from_matrix(article["five_rooms"]["R"])
    settings = Settings(episodes=200, learner="double-q", epsilon=0.5)
    expected, _, _ = reference_run(article["five_rooms"]["R"], settings)
    result = train(rewards, settings)
    assert np.array_equal(dense(rewards, result.q), expected)
    # Its values differ from Q-learning's on the same stream: the tables really are two.
    assert not np.array_equal(result.q, train(rewards, Settings(episodes=200, epsilon=0.5)).q)


# ---------------------------------------------------------------------------
# Each learner converges to its documented reference


def converged_error(article, key, learner, slip=None, **changes):
    rewards = rewards_from_matrix(article[key]["R"])
    chosen = {"alpha": 0.5, "alpha_decay": "exponential", "alpha_min": 0.005, **changes}
    settings = Settings(episodes=20_000, learner=learner, **chosen)
    result = train(rewards, settings, slip=slip)
    wanted, name = reference(rewards, settings, slip)
    exact = solve(rewards, settings.gamma, slip=slip).q
    return result, rewards, max_error(normalize(result.q), normalize(wanted.q)), name, normalize(exact)


@pytest.mark.parametrize("slip", [None, 0.2])
@pytest.mark.parametrize("learner", ["q", "double-q"])
def test_q_learning_and_double_q_converge_to_q_star(article, learner, slip):
    _, _, error, name, _ = converged_error(article, "five_rooms", learner, slip)
    assert name == "Q*" and error < 0.015


@pytest.mark.parametrize("slip", [None, 0.2])
@pytest.mark.parametrize("epsilon", [1.0, 0.2])
@pytest.mark.parametrize("learner", ["sarsa", "expected-sarsa"])
def test_sarsa_with_a_constant_epsilon_converges_to_its_epsilon_greedy_fixed_point(article, learner, epsilon, slip):
    result, _, error, name, exact = converged_error(article, "five_rooms", learner, slip, epsilon=epsilon)
    assert name == f"the epsilon-greedy fixed point (epsilon={epsilon:g})" and error < 0.015
    # ... which is not Q*: the reference matters.
    assert max_error(normalize(result.q), exact) > 0.01


@pytest.mark.parametrize("learner", ["sarsa", "expected-sarsa"])
def test_sarsa_with_epsilon_decaying_to_0_converges_to_q_star_where_it_goes(article, learner):
    result, rewards, _, name, exact = converged_error(
        article,
        "five_rooms",
        learner,
        None,
        alpha=0.3,
        alpha_decay="none",
        epsilon_decay="exponential",
        epsilon_min=1e-4,
    )
    assert name == "the epsilon-greedy fixed point (epsilon=0.0001)"
    _, name_at_zero = reference(rewards, Settings(learner=learner, epsilon_decay="linear", epsilon_min=0.0))
    assert name_at_zero == "Q*"
    # Moves the greedy policy no longer takes are rarely updated once epsilon is small; its own moves are exact.
    greedy = greedy_slots(result.q, rewards.indptr)
    greedy = greedy[greedy >= 0]
    assert len(greedy) == rewards.n_rooms
    assert np.max(np.abs(normalize(result.q)[greedy] - exact[greedy])) < 1e-3


# ---------------------------------------------------------------------------
# The learner setting and its messages


def test_the_learner_setting_is_checked_with_its_exact_message():
    assert check_setting("learner", "expected-sarsa") == "expected-sarsa"
    with pytest.raises(SettingsError) as caught:
        check_setting("learner", "sarsa2")
    assert str(caught.value) == "learner must be one of q, sarsa, expected-sarsa, double-q, not 'sarsa2'"
    with pytest.raises(ApartmentError) as caught:
        parse_apartment("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\ntraining:\n  learner: dq\n", source="flat.yaml")
    assert str(caught.value) == (
        "flat.yaml:5:12: in 'training': learner must be one of q, sarsa, expected-sarsa, double-q, not 'dq'"
    )
    assert parse_apartment("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\ntraining:\n  learner: sarsa\n").training == {
        "learner": "sarsa"
    }


def test_settings_name_the_learner_only_when_it_is_not_q():
    assert "learner" not in Settings().as_dict()
    assert Settings(learner="double-q").as_dict()["learner"] == "double-q"
