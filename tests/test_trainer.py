import itertools

import numpy as np
import pytest
from conftest import dense, grid_rewards
from plans import rewards_from_matrix

from dusty_cli.learning import draws, trainer
from dusty_cli.learning.trainer import train
from dusty_cli.model.settings import Settings

SEEDS = range(5)  # every one of these must pass: no lucky seed


def normalized(rewards, result):
    table = dense(rewards, result.q)
    return table / table.max()


@pytest.mark.parametrize("seed", SEEDS)
def test_seven_rooms_matches_the_article_within_1e3_and_the_exact_table_to_rounding(article, seed):
    # The article prints 4 digits (its 0.9023 is 0.9025 exactly), so it is met within 1e-3 only. The
    # default 1000 episodes reach the exact fixed point up to rounding (measured: at most 1.2e-14).
    rewards = rewards_from_matrix(article["seven_rooms"]["R"])
    result = train(rewards, Settings(seed=seed))
    assert np.abs(normalized(rewards, result) - article["seven_rooms"]["article_normalized_Q"]).max() < 1e-3
    assert np.abs(normalized(rewards, result) - article["seven_rooms"]["exact_normalized_Q"]).max() < 1e-12


@pytest.mark.parametrize("seed", SEEDS)
# Measured errors: at most 0.025 after 1000 episodes and 6.3e-6 after 5000 (seeds 0-4).
@pytest.mark.parametrize("episodes, tolerance", [(1000, 5e-2), (5000, 1e-5)])
def test_five_rooms_matches_the_article(article, seed, episodes, tolerance):
    rewards = rewards_from_matrix(article["five_rooms"]["R"])
    result = train(rewards, Settings(seed=seed, episodes=episodes))
    assert np.abs(normalized(rewards, result) - article["five_rooms"]["article_normalized_Q"]).max() < tolerance


def test_one_move_follows_the_documented_stream_and_update_rule():
    # Room 0 has moves to 1 (reward 0) and 2 (reward 1); room 1 leads back to 0; room 2 has none.
    # Seed 8 starts in room 0 and its two-way pick takes the dusty room: the one update earns a reward.
    rewards = rewards_from_matrix([[-1, 0, 1], [0, -1, -1], [-1, -1, -1]])
    settings = Settings(alpha=0.5, gamma=0.9, episodes=1, max_steps=1, seed=8)
    raw = np.random.PCG64(8).random_raw(2).tolist()
    start = ((raw[0] >> 32) * 3) >> 32  # the start room: a pick among the 3 rooms
    pick = ((raw[1] >> 32) * 2) >> 32  # the move: a pick among room 0's 2 moves, in room order
    assert (start, pick) == (0, 1)  # the seed's stream, as documented: room 0, then its second move (into 2)
    result = train(rewards, settings)
    q = dense(rewards, result.q)
    assert result.steps == 1
    # (1 - alpha) * 0 + alpha * (reward 1 + gamma * 0: room 2 has no move)
    assert q[0, 2] == 0.5
    assert np.count_nonzero(q) == 1


def test_the_same_seed_gives_the_same_run_and_another_seed_another(article):
    rewards = rewards_from_matrix(article["seven_rooms"]["R"])
    first, again = train(rewards, Settings(seed=3)), train(rewards, Settings(seed=3))
    other = train(rewards, Settings(seed=4))
    assert np.array_equal(first.q, again.q) and first.steps == again.steps
    assert first.steps != other.steps or not np.array_equal(first.q, other.q)


@pytest.mark.parametrize("chunk", [1, 7, 101, 1 << 20])
def test_chunk_size_never_changes_a_result(article, monkeypatch, chunk):
    rewards = rewards_from_matrix(article["seven_rooms"]["R"])
    reference = train(rewards, Settings(episodes=200))
    monkeypatch.setattr(draws, "CHUNK", chunk)
    monkeypatch.setattr(draws, "FIRST_CHUNK", max(1, chunk // 3))
    result = train(rewards, Settings(episodes=200))
    assert np.array_equal(result.q, reference.q) and result.steps == reference.steps


def test_global_random_state_plays_no_part(article):
    rewards = rewards_from_matrix(article["seven_rooms"]["R"])
    np.random.seed(1)
    first = train(rewards, Settings(episodes=50))
    np.random.seed(2)
    assert np.array_equal(train(rewards, Settings(episodes=50)).q, first.q)


LONELY = [[-1, 0, -1], [0, -1, -1], [-1, -1, -1]]
"""Rooms 0 and 1 share a door, room 2 has none, and no dust can be reached anywhere."""


def test_episode_length_is_capped_and_dust_ends_an_episode():
    # No dust reachable: an episode started in room 0 or 1 runs max_steps moves, one started in room 2
    # none. The step count is therefore 4 x (starts outside room 2), which the start-room draws decide.
    settings = Settings(episodes=30, max_steps=4)
    result = train(rewards_from_matrix(LONELY), settings)
    expected, steps = reference_run(LONELY, settings)
    assert result.steps == steps
    assert np.array_equal(dense(rewards_from_matrix(LONELY), result.q), expected)
    # The same count read off the stream by hand: a start pick, then 4 one-way picks unless in room 2.
    raw, outside = iter(np.random.PCG64(settings.seed).random_raw(30 * 5).tolist()), 0
    for _ in range(30):
        if ((next(raw) >> 32) * 3) >> 32 != 2:
            outside += 1
            for _ in range(4):
                next(raw)
    assert 0 < outside < 30 and steps == 4 * outside  # both kinds of start occur, and the cap holds
    # Dust one move away from everywhere: no episode makes more than one move.
    rewards = rewards_from_matrix([[-1, 1], [1, -1]])
    assert train(rewards, Settings(episodes=40)).steps == 40


def test_values_never_go_negative_or_exceed_the_bound(article):
    rewards = rewards_from_matrix(article["five_rooms"]["R"])
    result = train(rewards, Settings(episodes=3000))
    assert result.q.min() >= 0 and result.q.max() <= 1 / (1 - 0.95) + 1e-9


# ---------------------------------------------------------------------------
# Exploration, schedules and early stopping, checked against a plain re-implementation
# of the documented algorithm (dense matrix, one draw at a time).


def reference_run(matrix, s: Settings, start=None):
    """The documented algorithm on the dense matrix, from Q = 0 or from the N x N table ``start``."""
    R = np.asarray(matrix, dtype=float)
    n = len(R)
    doors = [[a for a in range(n) if R[room, a] != -1] for room in range(n)]
    Q = np.zeros((n, n)) if start is None else np.array(start, dtype=float)
    bits = np.random.PCG64(s.seed)

    def draw():
        return int(bits.random_raw())

    def pick(k):
        return ((draw() >> 32) * k) >> 32

    def value(start, floor, decay, e):
        if decay == "none" or s.episodes == 1:
            return start
        f = e / (s.episodes - 1)
        return start + (floor - start) * f if decay == "linear" else start * (floor / start) ** f

    steps = 0
    for e in range(s.episodes):
        alpha = value(s.alpha, s.alpha_min, s.alpha_decay, e)
        epsilon = value(s.epsilon, s.epsilon_min, s.epsilon_decay, e)
        room = pick(n)
        for _ in range(s.max_steps):
            if not doors[room]:
                break
            explore = True if epsilon >= 1 else (draw() >> 11) * 2.0**-53 < epsilon
            if explore:
                a = doors[room][pick(len(doors[room]))]
            else:
                top = max(Q[room, d] for d in doors[room])
                tied = [d for d in doors[room] if Q[room, d] == top]
                a = tied[0] if len(tied) == 1 else tied[pick(len(tied))]
            ahead = max((Q[a, d] for d in doors[a]), default=0.0)
            Q[room, a] = (1.0 - alpha) * Q[room, a] + alpha * (R[room, a] + s.gamma * ahead)
            steps += 1
            if R[room, a] >= 1:
                break
            room = a
    return Q, steps


@pytest.mark.parametrize(
    "settings",
    [
        Settings(episodes=300, seed=2),
        Settings(episodes=300, seed=2, epsilon=0.3),
        Settings(episodes=300, seed=5, epsilon=0.0),
        Settings(episodes=300, seed=1, epsilon=1.0, epsilon_decay="linear", epsilon_min=0.0),
        Settings(episodes=300, seed=1, epsilon=0.9, epsilon_decay="exponential", epsilon_min=0.01),
        Settings(episodes=300, seed=3, alpha=0.9, alpha_decay="linear", alpha_min=0.1, epsilon=0.5),
        Settings(episodes=300, seed=4, alpha_decay="exponential", alpha_min=0.2),
    ],
    ids=["uniform", "eps0.3", "greedy", "eps-linear", "eps-exp", "alpha-linear", "alpha-exp"],
)
@pytest.mark.parametrize("key", ["five_rooms", "seven_rooms"])
def test_trainer_is_bit_identical_to_the_documented_algorithm(article, key, settings):
    rewards = rewards_from_matrix(article[key]["R"])
    expected, steps = reference_run(article[key]["R"], settings)
    result = train(rewards, settings)
    assert result.steps == steps
    assert np.array_equal(dense(rewards, result.q), expected)


def test_greedy_ties_are_broken_by_the_stream_not_the_door_order():
    # A hub with four doors into dusty rooms. Greedy from the start (epsilon 0): the first move out of
    # the hub is a four-way tie, and the door it takes is the only one ever valued. Door order would
    # always pick the first door; the stream must spread the choice over the seeds.
    matrix = np.full((5, 5), -1.0)
    for leaf in range(1, 5):
        matrix[0, leaf] = 1
        matrix[leaf, 0] = 0
    rewards = rewards_from_matrix(matrix)
    favourites = set()
    for seed in range(40):
        result = train(rewards, Settings(epsilon=0.0, episodes=30, max_steps=1, seed=seed))
        hub = result.q[rewards.moves(0)]
        assert np.count_nonzero(hub) <= 1
        if hub.any():
            favourites.add(int(np.argmax(hub)))
    assert favourites == {0, 1, 2, 3}


def test_schedules_start_and_end_where_documented():
    from dusty_cli.learning.trainer import schedule

    assert schedule(0.8, 0.1, "none", 4) == [0.8] * 4
    linear = schedule(1.0, 0.2, "linear", 5)
    assert isinstance(linear, list)
    assert linear[0] == 1.0 and abs(linear[-1] - 0.2) < 1e-15 and all(a > b for a, b in itertools.pairwise(linear))
    exponential = schedule(1.0, 0.01, "exponential", 3)
    assert exponential[0] == 1.0 and abs(exponential[1] - 0.1) < 1e-12 and abs(exponential[-1] - 0.01) < 1e-15
    assert schedule(0.5, 0.1, "linear", 1) == [0.5]
    assert schedule(1.0, 0.2, "linear", 5, 2, 4) == linear[2:4]


class CountingDraws(draws.Draws):
    """The trainer's stream, counting the draws the run actually consumed (fetched minus unread)."""

    made: list["CountingDraws"] = []

    def __init__(self, seed) -> None:
        super().__init__(seed)
        self.fetched = 0
        CountingDraws.made.append(self)

    def _fetch(self, needed: int):
        raw = super()._fetch(needed)
        self.fetched += len(raw)
        return raw

    def consumed(self) -> int:
        return self.fetched - (len(self.buffer) - self.pos)


@pytest.mark.parametrize("key", ["five_rooms", "seven_rooms"])
def test_epsilon_one_spends_exactly_one_draw_per_move(article, monkeypatch, key):
    # epsilon 1 draws no u: an episode costs its start pick and one pick per move, nothing more.
    monkeypatch.setattr(CountingDraws, "made", [])
    monkeypatch.setattr(trainer, "Draws", CountingDraws)
    settings = Settings(episodes=100, epsilon=1.0, seed=3)
    rewards = rewards_from_matrix(article[key]["R"])
    result = train(rewards, settings)
    (stream,) = CountingDraws.made
    assert stream.consumed() == settings.episodes + result.steps
    expected, steps = reference_run(article[key]["R"], settings)
    assert result.steps == steps and np.array_equal(dense(rewards, result.q), expected)


@pytest.mark.parametrize("kernel", ["python", "compiled"])
@pytest.mark.parametrize("epsilon", [1.0, 0.3])
def test_a_falling_maximum_rescans_the_room_like_the_reference(article, kernel, epsilon):
    # From zero, Q-learning's values only grow, so a room's cached best value never has to fall. Started
    # above the fixed point every value falls towards it, and each update of a room's best move lowers
    # the room's maximum: the loop must rescan the room then, or bootstrap (and choose) on a stale best.
    if kernel == "compiled":
        pytest.importorskip("numba")
    from dusty_cli.learning.solver import solve
    from dusty_cli.learning.values import room_max

    matrix = article["seven_rooms"]["R"]
    rewards = rewards_from_matrix(matrix)
    settings = Settings(episodes=300, epsilon=epsilon, seed=6)
    above = solve(rewards, settings.gamma).q + np.random.default_rng(0).uniform(1.0, 5.0, rewards.n_moves)
    learning = trainer.Learning(rewards, settings, (), kernel, False)
    q, best = learning.table[0], learning.table[1]
    q[:] = above.tolist()
    best[:] = room_max(above, rewards.indptr).tolist()
    steps = learning.episodes(draws.Draws(settings.seed), settings, 0, settings.episodes)
    expected, expected_steps = reference_run(matrix, settings, start=dense(rewards, above))
    assert steps == expected_steps and np.array_equal(dense(rewards, learning.values()), expected)
    assert np.all(room_max(learning.values(), rewards.indptr) < room_max(above, rewards.indptr))  # every maximum fell


@pytest.mark.parametrize("key, cap", [("five_rooms", 100_000), ("seven_rooms", 100_000)])
def test_early_stopping_stops_well_before_a_generous_cap_with_a_small_error(article, key, cap):
    from dusty_cli.learning.solver import normalize, solve

    rewards = rewards_from_matrix(article[key]["R"])
    exact = normalize(solve(rewards, 0.95).q)
    result = train(rewards, Settings(episodes=cap, until_converged=True), reference=exact)
    assert result.stopped_early and result.episodes < cap // 10
    assert result.episodes % 100 == 0
    assert result.curve[-1][0] == result.episodes and result.curve[-1][1] < 1e-3


def test_early_stopping_never_stops_while_the_table_is_still_all_zero():
    # No dust reachable: the table stays zero, so two checks in a row always look "unchanged" and no
    # move must be valued. A table that never learned anything has not converged: run the whole cap.
    settings = Settings(episodes=5000, until_converged=True)
    result = train(rewards_from_matrix(LONELY), settings)
    assert not result.stopped_early and result.episodes == 5000
    assert not result.q.any()
    assert result.steps % 100 == 0 and result.steps > 100 * 3000  # whole episodes, about 2/3 of them moving


def test_early_stopping_never_consults_the_reference(article):
    from dusty_cli.learning.solver import normalize, solve

    rewards = rewards_from_matrix(article["seven_rooms"]["R"])
    settings = Settings(episodes=50_000, until_converged=True)
    with_reference = train(rewards, settings, reference=normalize(solve(rewards, 0.95).q))
    without = train(rewards, settings)
    assert with_reference.episodes == without.episodes and np.array_equal(with_reference.q, without.q)


def test_a_spawned_seed_sequence_gives_an_independent_reproducible_stream(article):
    rewards = rewards_from_matrix(article["seven_rooms"]["R"])
    children = np.random.SeedSequence(0).spawn(2)
    first = train(rewards, Settings(episodes=100), seed=children[0])
    again = train(rewards, Settings(episodes=100), seed=np.random.SeedSequence(0).spawn(2)[0])
    other = train(rewards, Settings(episodes=100), seed=children[1])
    assert np.array_equal(first.q, again.q) and first.steps != other.steps


def test_the_compiled_kernel_is_refused_clearly_without_numba(monkeypatch):
    from dusty_cli.errors import DustyError

    monkeypatch.setattr(trainer, "compiled_available", lambda: False)
    assert trainer.choose_kernel("auto", Settings(episodes=10**7)) == "python"
    with pytest.raises(DustyError, match=r"needs numba; install it with: pip install 'dusty\[fast\]'"):
        trainer.choose_kernel("compiled", Settings())


def test_the_check_window_scales_with_the_rooms_when_stopping_early():
    from dusty_cli.learning.trainer import check_window

    assert check_window(Settings(until_converged=True), 7) == 100
    assert check_window(Settings(until_converged=True), 400) == 4000
    assert check_window(Settings(until_converged=True, check_every=30), 400) == 30
    assert check_window(Settings(episodes=1000), 400) == 100
    assert check_window(Settings(episodes=10**6), 7) == 10**4


def test_leads_to_reward_reads_the_map_only():
    from dusty_cli.learning.trainer import leads_to_reward

    # 0 <-> 1 -> dust in 2; 3 <-> 4 cannot reach any reward.
    matrix = np.full((5, 5), -1.0)
    matrix[0, 1] = matrix[1, 0] = 0
    matrix[1, 2] = 1
    matrix[2, 1] = 0
    matrix[3, 4] = matrix[4, 3] = 0
    rewards = rewards_from_matrix(matrix)
    expected = {(0, 1): True, (1, 0): True, (1, 2): True, (2, 1): True, (3, 4): False, (4, 3): False}
    mask = leads_to_reward(rewards)
    assert {(int(s), int(t)): bool(m) for s, t, m in zip(rewards.source(), rewards.target, mask)} == expected


def test_early_stopping_waits_until_every_move_towards_dust_is_valued():
    # In a 10 x 10 grid the moves out of the dusty room are only valued after an episode starts there:
    # until then the rest of the table looks settled. Stopping must wait for them, and be accurate.
    from dusty_cli.learning.solver import compare, solve

    rewards = grid_rewards(10, 10, dusty=63)
    result = train(rewards, Settings(episodes=200_000, until_converged=True))
    assert result.stopped_early and result.episodes < 50_000
    assert np.all(result.q > 0)
    report = compare(rewards, result.q, solve(rewards, 0.95).q, result.episodes)
    assert report.optimal_rooms == 100 and report.max_error < 2e-3


def test_stranded_rooms_do_not_keep_early_stopping_from_stopping():
    # Rooms 2 and 3 have a door between them and no way to dust: their values stay 0 for ever.
    rewards = rewards_from_matrix([[-1, 1, -1, -1], [0, -1, -1, -1], [-1, -1, -1, 0], [-1, -1, 0, -1]])
    result = train(rewards, Settings(episodes=100_000, until_converged=True))
    assert result.stopped_early and result.episodes < 5_000
