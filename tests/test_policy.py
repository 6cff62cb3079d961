import json

import numpy as np
import pytest

from conftest import APARTMENTS
from dusty_cli.apartment import load_apartment
from dusty_cli.errors import PolicyError
from dusty_cli.policy import Policy, PolicyNotFound, load_policy, save_policy
from dusty_cli.rewards import Rewards
from dusty_cli.settings import Settings
from dusty_cli.trainer import train


def make_policy(matrix, q_matrix, dusty, rooms=None):
    """A policy with hand-written values: q_matrix[s][a] for every move of the reward matrix."""
    rewards = Rewards.from_matrix(matrix)
    q = np.asarray(q_matrix, dtype=float)[rewards.source(), rewards.target]
    rooms = rooms or tuple("abcdefgh"[: rewards.n_rooms])
    return Policy(
        apartment="test", rooms=tuple(rooms), dusty=tuple(dusty), indptr=rewards.indptr, target=rewards.target,
        q=q, settings=Settings(), steps=0, episodes=0,
    )


LINE = [[-1, 0, -1, -1], [0, -1, 0, -1], [-1, 0, -1, 1], [-1, -1, 0, -1]]  # a - b - c - d, dust in d


def test_normalized_divides_by_the_largest_value():
    policy = make_policy(LINE, [[0, 2, 0, 0], [1, 0, 4, 0], [0, 2, 0, 8], [0, 0, 0, 0]], dusty=[3])
    assert policy.normalized().max() == 1.0
    assert policy.row(1) == {0: 0.125, 2: 0.5}
    assert np.isnan(policy.dense()[0, 0]) and policy.dense()[2, 3] == 1.0


def test_nothing_learned_normalizes_to_zeros_and_routes_say_no_path():
    policy = make_policy(LINE, np.zeros((4, 4)), dusty=[3])
    assert not policy.normalized().any()
    assert policy.route(0).outcome == "no path" and policy.route(0).rooms == (0,)


def test_routes_follow_the_best_move_to_dust():
    policy = make_policy(LINE, [[0, 2, 0, 0], [1, 0, 4, 0], [0, 2, 0, 8], [0, 0, 0, 0]], dusty=[3])
    route = policy.route(0)
    assert route.rooms == (0, 1, 2, 3) and route.outcome == "dust" and route.moves == 3 and not route.ties
    assert policy.route(3).outcome == "already there" and policy.route(3).rooms == (3,)


def test_a_greedy_loop_is_reported_and_ends():
    policy = make_policy(LINE, [[0, 2, 0, 0], [5, 0, 4, 0], [0, 2, 0, 8], [0, 0, 0, 0]], dusty=[3])
    route = policy.route(0)
    assert route.rooms == (0, 1, 0) and route.outcome == "loop"


def test_ties_at_display_precision_name_every_alternative():
    star = [[-1, 0, 0, -1], [0, -1, -1, 1], [0, -1, -1, 1], [-1, 0, 0, -1]]  # a to d via b or c
    policy = make_policy(star, [[0, 0.95, 0.95000001, 0], [0, 0, 0, 1], [0, 0, 0, 1], [0, 0, 0, 0]], dusty=[3])
    route = policy.route(0)
    assert route.rooms == (0, 2, 3)  # the higher raw value leads
    assert route.ties == ((0, (1, 2)),)  # in room order, as the exact table lists them
    assert policy.best_moves(0) == (1, 2)


def test_save_and_load_round_trip(tmp_path):
    apartment = load_apartment(APARTMENTS / "seven_rooms.yaml")
    settings = Settings(episodes=300, seed=5)
    policy = Policy.from_training(apartment, train(apartment.rewards, settings), settings)
    path = tmp_path / "sub" / "policy.json"
    save_policy(policy, path)
    loaded = load_policy(path)
    assert np.array_equal(loaded.q, policy.q)
    assert loaded.rooms == policy.rooms and loaded.dusty == policy.dusty
    assert loaded.settings == settings and loaded.steps == policy.steps
    assert [r.rooms for r in loaded.routes()] == [r.rooms for r in policy.routes()]
    data = json.loads(path.read_text())
    assert data["format"] == "dusty-policy" and data["format_version"] == 1
    assert data["apartment"]["sha256"] == apartment.digest and data["dusty_version"]
    assert not loaded.is_stale()
    assert [p.name for p in path.parent.iterdir()] == ["policy.json"]  # no temp file left behind


def test_stale_when_the_apartment_file_changed(tmp_path):
    source = tmp_path / "flat.yaml"
    source.write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n")
    apartment = load_apartment(source)
    policy = Policy.from_training(apartment, train(apartment.rewards, Settings(episodes=5)), Settings(episodes=5))
    assert not policy.is_stale()
    source.write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [a]\n")
    assert policy.is_stale()


def test_missing_policy_is_its_own_error(tmp_path):
    with pytest.raises(PolicyNotFound):
        load_policy(tmp_path / "nope.json")


@pytest.mark.parametrize(
    "content, fragment",
    [
        ('{"format": "dusty-policy", "format_v', "not valid JSON"),
        ('{"hello": 1}', "not a dusty policy file"),
        ('{"format": "dusty-policy", "format_version": 99}', "format version 99 is not supported"),
    ],
)
def test_damaged_policies_are_refused(tmp_path, content, fragment):
    path = tmp_path / "p.json"
    path.write_text(content)
    with pytest.raises(PolicyError, match=fragment):
        load_policy(path)


def test_q_of_the_wrong_shape_is_refused(tmp_path):
    apartment = load_apartment(APARTMENTS / "five_rooms.yaml")
    policy = Policy.from_training(apartment, train(apartment.rewards, Settings(episodes=5)), Settings(episodes=5))
    data = policy.to_json()
    data["q"] = data["q"][:-1]
    path = tmp_path / "p.json"
    path.write_text(json.dumps(data))
    with pytest.raises(PolicyError, match="Q has 10 values and 11 targets, but the rooms' moves need 11"):
        load_policy(path)
