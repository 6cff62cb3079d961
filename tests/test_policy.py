import dataclasses
import json
import os
from pathlib import Path

import numpy as np
import pytest
from conftest import APARTMENTS
from plans import rewards_from_matrix

from dusty_cli.errors import PolicyError
from dusty_cli.learning.policy import Policy
from dusty_cli.learning.policy_file import (
    MAX_POLICY_BYTES,
    MAX_POLICY_VALUES,
    PolicyNotFound,
    load_policy,
    save_policy,
)
from dusty_cli.learning.trainer import train
from dusty_cli.model.apartment import MAX_FILE_BYTES, load_apartment, parse_apartment
from dusty_cli.model.settings import Settings


def make_policy(matrix, q_matrix, dusty, rooms=None):
    """A policy with hand-written values: q_matrix[s][a] for every move of the reward matrix."""
    rewards = rewards_from_matrix(matrix)
    q = np.asarray(q_matrix, dtype=float)[rewards.source(), rewards.target]
    rooms = rooms or tuple("abcdefgh"[: rewards.n_rooms])
    return Policy(
        apartment="test",
        rooms=tuple(rooms),
        dusty=tuple(dusty),
        indptr=rewards.indptr,
        target=rewards.target,
        q=q,
        settings=Settings(),
        steps=0,
        episodes=0,
    )


def dense(policy):
    """The normalized N x N table, NaN where there is no move (what the tests compare by hand)."""
    table = np.full((policy.n_rooms, policy.n_rooms), np.nan)
    source = np.repeat(np.arange(policy.n_rooms), np.diff(policy.indptr))
    table[source, policy.target] = policy.normalized()
    return table


LINE = [[-1, 0, -1, -1], [0, -1, 0, -1], [-1, 0, -1, 1], [-1, -1, 0, -1]]  # a - b - c - d, dust in d


def test_normalized_divides_by_the_largest_value():
    policy = make_policy(LINE, [[0, 2, 0, 0], [1, 0, 4, 0], [0, 2, 0, 8], [0, 0, 0, 0]], dusty=[3])
    assert policy.normalized().max() == 1.0
    assert policy.row(1) == {0: 0.125, 2: 0.5}
    assert np.isnan(dense(policy)[0, 0]) and dense(policy)[2, 3] == 1.0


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
    assert data["format"] == "dusty-policy" and data["format_version"] == 2
    assert data["apartment"]["sha256"] == apartment.digest and data["dusty_version"]
    assert data["apartment"]["path"] == str((APARTMENTS / "seven_rooms.yaml").resolve())
    assert data["apartment"]["source"] == str(APARTMENTS / "seven_rooms.yaml")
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


# ----------------------------------------------------------------------------
# Format versions, the stale check by absolute path, and what is never read


def trained_on(source) -> Policy:
    apartment = load_apartment(source)
    return Policy.from_training(apartment, train(apartment.rewards, Settings(episodes=5)), Settings(episodes=5))


def test_a_version_1_policy_still_loads_and_checks_staleness_by_the_path_as_typed(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("flat.yaml").write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n")
    data = trained_on("flat.yaml").to_json()
    data["format_version"] = 1
    del data["apartment"]["path"]
    Path("p.json").write_text(json.dumps(data))
    old = load_policy("p.json")
    assert old.apartment_path == str(tmp_path / "flat.yaml") and old.source == "flat.yaml" and not old.is_stale()
    assert np.array_equal(old.q, np.asarray(data["q"]))
    Path("flat.yaml").write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [a]\n")
    assert old.is_stale()


def test_the_stale_check_finds_the_apartment_from_any_directory(tmp_path, monkeypatch):
    (tmp_path / "home").mkdir()
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "home")
    Path("flat.yaml").write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n")
    save_policy(trained_on("flat.yaml"), "p.json")
    monkeypatch.chdir(tmp_path / "elsewhere")
    (tmp_path / "elsewhere" / "flat.yaml").write_text(
        "rooms: [x]\ndoors: []\ndusty: [x]\n"
    )  # a different file, same name
    policy = load_policy(tmp_path / "home" / "p.json")
    assert not policy.is_stale()  # the file it was trained on is unchanged
    (tmp_path / "home" / "flat.yaml").write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [a]\n")
    assert policy.is_stale()  # and a change to it is seen from here


def test_an_apartment_read_from_a_pipe_has_no_stale_check():
    apartment = parse_apartment("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n", source="/dev/stdin")
    policy = Policy.from_values(apartment, np.zeros(apartment.rewards.n_moves), Settings())
    assert policy.apartment_path is None and policy.to_json()["apartment"]["path"] is None


@pytest.mark.parametrize("where", ["/dev/zero", "/dev/null", "fifo"])
def test_the_stale_check_never_reads_what_is_not_a_regular_file(tmp_path, where):
    if where == "fifo":
        where = str(tmp_path / "fifo")
        os.mkfifo(where)  # reading it would wait for a writer forever
    elif not Path(where).exists():
        pytest.skip(f"needs {where}")
    policy = trained_on(APARTMENTS / "five_rooms.yaml")
    for field in ({"apartment_path": where}, {"apartment_path": None, "source": where}):
        assert not dataclasses.replace(policy, **field).is_stale()


def test_a_changed_apartment_over_the_limit_is_stale_without_being_read(tmp_path, monkeypatch):
    source = tmp_path / "flat.yaml"
    source.write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n")
    policy = trained_on(source)
    with source.open("r+b") as out:
        out.truncate(MAX_FILE_BYTES + 1)
    import dusty_cli.reading.files as files

    monkeypatch.setattr(files.os, "open", lambda *a, **k: pytest.fail("a file over the limit must not be opened"))
    assert policy.is_stale()


@pytest.mark.parametrize("make", ["fifo", "device", "too-big"])
def test_a_policy_path_that_is_not_a_small_regular_file_is_refused_unread(tmp_path, make, monkeypatch):
    import dusty_cli.reading.files as files

    if make == "fifo":
        path = tmp_path / "p.json"
        os.mkfifo(path)
        message = f"{path}: is a FIFO (a named pipe), not a policy file; pass the policy's JSON file with --policy"
    elif make == "device":
        path = Path("/dev/zero")
        if not path.exists():
            pytest.skip("needs /dev/zero")
        message = "/dev/zero: is a character device, not a policy file; pass the policy's JSON file with --policy"
    else:
        path = tmp_path / "p.json"
        with path.open("wb") as out:
            out.truncate(MAX_POLICY_BYTES + 1)
        message = (
            f"{path}: the file is {MAX_POLICY_BYTES + 1:,} bytes, larger than the limit for policy files "
            "(256 MiB); pass the policy's JSON file with --policy"
        )
    real_read = files.os.read
    monkeypatch.setattr(
        files.os, "read", lambda *a: pytest.fail("nothing may be read") if make != "fifo" else real_read(*a)
    )
    with pytest.raises(PolicyError) as caught:
        load_policy(path)
    assert str(caught.value) == message


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d.update(quality={}), "'quality' must hold max_error, optimal_rooms, rooms"),
        (
            lambda d: (d["moves"]["target"].__setitem__(0, 0), d["q"].__setitem__(0, 99.0)),
            "a room that is not dusty has a move back into itself (only a dusty room may stay)",
        ),
        (lambda d: d["apartment"].update(source=12), "'apartment.source' must be text without NUL characters, or null"),
        (
            lambda d: d["apartment"].update(path="/tmp/a\0b"),
            "'apartment.path' must be text without NUL characters, or null",
        ),
        (lambda d: d["apartment"].update(path="relative.yaml"), "'apartment.path' must be an absolute path, or null"),
        (
            lambda d: d["apartment"].update(sha256=[1]),
            "'apartment.sha256' must be text without NUL characters, or null",
        ),
        (lambda d: d["apartment"].update(name=None), "'apartment.name' must be text"),
        (lambda d: d.update(apartment="flat"), "'apartment' must be a mapping"),
        (
            lambda d: d.update(rooms=["a\x1b[2J", *d["rooms"][1:]]),
            "a room name holds a control or invisible character, which dusty never writes",
        ),
        (lambda d: d.update(steps=2**70), "'steps' and 'episodes' must be whole numbers from 0 to below 2**63"),
        (
            lambda d: d["settings"].update(seed=2**128),
            "in 'settings': seed must be a whole number of at least 0 and below 2**128, not "
            "340282366920938463463374607431768211456",
        ),
    ],
    ids=[
        "quality-empty",
        "best-move-into-itself",
        "source-a-number",
        "path-with-nul",
        "path-relative",
        "digest-a-list",
        "name-null",
        "apartment-text",
        "room-escape",
        "steps-too-big",
        "seed-too-big",
    ],
)
def test_policy_fields_of_the_wrong_type_are_refused(tmp_path, change, message):
    data = trained_on(APARTMENTS / "five_rooms.yaml").to_json()
    change(data)
    path = tmp_path / "p.json"
    path.write_text(json.dumps(data))
    with pytest.raises(PolicyError) as caught:
        load_policy(path)
    assert str(caught.value) == f"{path}: damaged policy: {message}; retrain to replace it"


def test_a_big_policy_of_tiny_values_is_refused_by_its_shape_in_bounded_memory(tmp_path):
    """A file under the size limit with far more values than a policy of the largest apartment has is
    refused before it is decoded: 200 MB of zeros once took ten times that to decode."""
    import subprocess
    import sys

    from conftest import ROOT

    data = trained_on(APARTMENTS / "five_rooms.yaml").to_json()
    data["q"] = []
    head = json.dumps(data).replace('"q": []', '"q": [0')
    path = tmp_path / "big.json"
    with path.open("w", encoding="ascii") as out:
        out.write(head.split('"q": [0')[0] + '"q": [0')
        block = ",0" * (1 << 20)
        for _ in range(100):  # 100 M values, 200 MB
            out.write(block)
        out.write("]" + head.split('"q": [0')[1])
    assert path.stat().st_size < MAX_POLICY_BYTES
    cap = 1 << 30
    code = (
        f"import resource; resource.setrlimit(resource.RLIMIT_AS, ({cap}, {cap}))\n"
        "import sys\nfrom dusty_cli.errors import PolicyError\nfrom dusty_cli.learning.policy_file import load_policy\n"
        "try:\n    load_policy(sys.argv[1])\nexcept PolicyError as error:\n    print(error)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-c", code, str(path)], env=env, capture_output=True, timeout=120)
    assert (done.returncode, done.stderr.decode()[-500:]) == (0, "")
    values = head.count(",") + 100 * (1 << 20) + 1
    assert done.stdout.decode() == (
        f"{path}: not a dusty policy: it holds {values:,} values, more than a policy of the largest apartment "
        f"dusty reads can hold ({MAX_POLICY_VALUES:,}); retrain to replace it\n"
    )
