import numpy as np
import pytest

from conftest import dense
from dusty_cli import trainer
from dusty_cli.rewards import Rewards
from dusty_cli.settings import Settings
from dusty_cli.trainer import train

SEEDS = range(5)  # every one of these must pass: no lucky seed


def normalized(rewards, result):
    table = dense(rewards, result.q)
    return table / table.max()


@pytest.mark.parametrize("seed", SEEDS)
def test_seven_rooms_matches_the_article_within_1e3(article, seed):
    rewards = Rewards.from_matrix(article["seven_rooms"]["R"])
    result = train(rewards, Settings(seed=seed))
    assert np.abs(normalized(rewards, result) - article["seven_rooms"]["article_normalized_Q"]).max() < 1e-3


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("episodes, tolerance", [(1000, 5e-2), (5000, 1e-3)])
def test_five_rooms_matches_the_article(article, seed, episodes, tolerance):
    rewards = Rewards.from_matrix(article["five_rooms"]["R"])
    result = train(rewards, Settings(seed=seed, episodes=episodes))
    assert np.abs(normalized(rewards, result) - article["five_rooms"]["article_normalized_Q"]).max() < tolerance


def test_one_move_follows_the_documented_stream_and_update_rule():
    # Room 0 has moves to 1 (reward 0) and 2 (reward 1); room 1 leads back to 0.
    rewards = Rewards.from_matrix([[-1, 0, 1], [0, -1, -1], [-1, -1, -1]])
    settings = Settings(alpha=0.5, gamma=0.9, episodes=1, max_steps=1, seed=7)
    raw = np.random.PCG64(7).random_raw(2).tolist()
    start = ((raw[0] >> 32) * 3) >> 32
    result = train(rewards, settings)
    q = dense(rewards, result.q)
    if start == 2:  # a room without moves: nothing to do
        assert result.steps == 0 and not q.any()
        return
    k = 2 if start == 0 else 1
    pick = ((raw[1] >> 32) * k) >> 32
    target = rewards.target[rewards.indptr[start] + pick]
    expected = 0.5 * (rewards.dense()[start, target] + 0.9 * 0.0)
    assert result.steps == 1
    assert q[start, target] == expected
    assert np.count_nonzero(q) == (1 if expected else 0)


def test_the_same_seed_gives_the_same_run_and_another_seed_another(article):
    rewards = Rewards.from_matrix(article["seven_rooms"]["R"])
    first, again = train(rewards, Settings(seed=3)), train(rewards, Settings(seed=3))
    other = train(rewards, Settings(seed=4))
    assert np.array_equal(first.q, again.q) and first.steps == again.steps
    assert first.steps != other.steps or not np.array_equal(first.q, other.q)


@pytest.mark.parametrize("chunk", [1, 7, 101, 1 << 20])
def test_chunk_size_never_changes_a_result(article, monkeypatch, chunk):
    rewards = Rewards.from_matrix(article["seven_rooms"]["R"])
    reference = train(rewards, Settings(episodes=200))
    monkeypatch.setattr(trainer, "CHUNK", chunk)
    result = train(rewards, Settings(episodes=200))
    assert np.array_equal(result.q, reference.q) and result.steps == reference.steps


def test_global_random_state_plays_no_part(article):
    rewards = Rewards.from_matrix(article["seven_rooms"]["R"])
    np.random.seed(1)
    first = train(rewards, Settings(episodes=50))
    np.random.seed(2)
    assert np.array_equal(train(rewards, Settings(episodes=50)).q, first.q)


def test_episode_length_is_capped_and_dust_ends_an_episode():
    # Two rooms, a door between them and no dust reachable: every episode runs max_steps moves.
    rewards = Rewards.from_matrix([[-1, 0, -1], [0, -1, -1], [-1, -1, -1]])
    result = train(rewards, Settings(episodes=30, max_steps=4))
    starts_in_lonely_room = 30 - result.steps // 4
    assert result.steps % 4 == 0 and 0 <= starts_in_lonely_room <= 30
    # Dust one move away from everywhere: no episode makes more than one move.
    rewards = Rewards.from_matrix([[-1, 1], [1, -1]])
    assert train(rewards, Settings(episodes=40)).steps == 40


def test_values_never_go_negative_or_exceed_the_bound(article):
    rewards = Rewards.from_matrix(article["five_rooms"]["R"])
    result = train(rewards, Settings(episodes=3000))
    assert result.q.min() >= 0 and result.q.max() <= 1 / (1 - 0.95) + 1e-9
