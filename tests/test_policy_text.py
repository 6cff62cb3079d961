"""The policy file's text: valid JSON, one field per line, every list on one line, read back exactly."""

from __future__ import annotations

import json

import numpy as np
from plans import grid

from dusty_cli.learning.policy import Policy
from dusty_cli.learning.policy_file import load_policy, policy_text, save_policy
from dusty_cli.learning.trainer import train
from dusty_cli.model.apartment import parse_apartment
from dusty_cli.model.settings import Settings

ODD = """\
name: 'A "quoted" name \\ with ünïcode'
rooms: ["[storage]", 'say "hi"', "back\\\\slash", "Küche"]
doors: [["[storage]", 'say "hi"'], ['say "hi"', "back\\\\slash"], ["back\\\\slash", "Küche"]]
dusty: ["Küche"]
"""


def trained(text: str, source: str, episodes: int = 200) -> Policy:
    apartment = parse_apartment(text, source)
    settings = Settings(episodes=episodes, seed=3)
    return Policy.from_training(apartment, train(apartment.rewards, settings), settings)


def test_the_text_is_the_policy_as_json_with_each_list_on_one_line():
    policy = trained(ODD, "odd.yaml")
    data = policy.to_json()
    text = policy_text(data)
    assert json.loads(text) == data
    lines = text.splitlines()
    for key in ("rooms", "dusty", "q"):
        (line,) = [line for line in lines if line.startswith(f' "{key}": ')]
        assert json.loads(line.split(": ", 1)[1].rstrip(",")) == data[key]
    for key in ("indptr", "target"):
        (line,) = [line for line in lines if line.startswith(f'  "{key}": ')]
        assert json.loads(line.split(": ", 1)[1].rstrip(",")) == data["moves"][key]
    assert ' "settings": {' in lines and '  "seed": 3,' in lines  # the small fields stay one per line
    assert "Küche" in text and "ünïcode" in text  # written as UTF-8, not escaped


def test_a_big_policy_is_written_and_read_back_bit_for_bit(tmp_path):
    policy = trained(grid(60, 50, seed=1), "grid.yaml", episodes=300)
    path = tmp_path / "policy.json"
    save_policy(policy, path)
    text = path.read_text(encoding="utf-8")
    assert text.endswith("}\n") and len(text.splitlines()) < 40  # no line per value
    loaded = load_policy(path)
    assert loaded.q.tobytes() == policy.q.tobytes()
    assert np.array_equal(loaded.indptr, policy.indptr) and np.array_equal(loaded.target, policy.target)
    assert loaded.rooms == policy.rooms and loaded.dusty == policy.dusty and loaded.steps == policy.steps


def test_names_with_quotes_and_backslashes_survive_the_round_trip(tmp_path):
    policy = trained(ODD, "odd.yaml")
    path = tmp_path / "policy.json"
    save_policy(policy, path)
    loaded = load_policy(path)
    assert loaded.rooms == ("[storage]", 'say "hi"', "back\\slash", "Küche")
    assert loaded.apartment == 'A "quoted" name \\ with ünïcode'
    assert [r.rooms for r in loaded.routes()] == [r.rooms for r in policy.routes()]
