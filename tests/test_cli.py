"""The command line as a user meets it: exact output (snapshots), exit codes, help."""

import json

import pytest
from conftest import copy_apartment

from dusty_cli.cli import app

BUNDLED = ["five_rooms", "seven_rooms"]


@pytest.mark.parametrize("name", BUNDLED)
def test_train_text(runner, workdir, snapshot, name):
    result = runner.invoke(app, ["train", copy_apartment(workdir, name)])
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    assert result.stdout == snapshot
    assert (workdir / ".dusty" / "policy.json").exists()


@pytest.mark.parametrize("name", BUNDLED)
def test_train_json(runner, workdir, snapshot, name):
    result = runner.invoke(app, ["train", copy_apartment(workdir, name), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert list(data) == [
        "apartment",
        "rooms",
        "dusty",
        "settings",
        "steps",
        "q",
        "next",
        "routes",
        "convergence",
        "curve",
        "advice",
        "saved_to",
    ]
    # What the snapshot must hold, whatever it is: the file's rooms, a table whose best value is 1,
    # greedy next rooms through doors, routes that end in dust, and the save where --out says.
    rooms, dusty = data["rooms"], set(data["dusty"])
    assert set(data["q"]) == set(data["next"]) == set(data["routes"]) == set(rooms) and dusty <= set(rooms)
    assert max(value for row in data["q"].values() for value in row.values()) == 1.0
    for room, following in data["next"].items():
        assert following in data["q"][room] or (room in dusty and following == room)
    for room, route in data["routes"].items():
        assert route[0] == room and route[-1] in dusty
    assert data["convergence"]["optimal_rooms"] == data["convergence"]["rooms"] == len(rooms)
    assert data["curve"][-1][0] == data["convergence"]["episodes_run"] == data["settings"]["episodes"]
    assert data["saved_to"] == ".dusty/policy.json"
    assert result.stdout == snapshot


@pytest.mark.parametrize("name", BUNDLED)
def test_route_text_and_json_from_the_saved_policy(runner, workdir, snapshot, name):
    path = copy_apartment(workdir, name)
    assert runner.invoke(app, ["train", path]).exit_code == 0
    (workdir / path).unlink()  # route needs only the policy
    every = runner.invoke(app, ["route"])
    one = runner.invoke(app, ["route", "--from", "Kitchen"])
    as_json = runner.invoke(app, ["route", "--from", "kitchen", "--json"])
    assert (every.exit_code, one.exit_code, as_json.exit_code) == (0, 0, 0)
    assert {"every": every.stdout, "one": one.stdout, "json": as_json.stdout} == snapshot


def test_route_json_shape(runner, workdir):
    assert runner.invoke(app, ["train", copy_apartment(workdir, "seven_rooms")]).exit_code == 0
    result = runner.invoke(app, ["route", "--from", "kitchen", "--json"])
    data = json.loads(result.stdout)
    assert data["from"] == "kitchen" and data["route"][0] == "kitchen" and data["route"][-1] == "children's room"
    assert data["moves"] == len(data["route"]) - 1


@pytest.mark.parametrize("spelling", ["Living-Room", "living_room", "LIVING   room", "living room"])
def test_room_names_match_loosely(runner, workdir, spelling):
    assert runner.invoke(app, ["train", copy_apartment(workdir, "seven_rooms")]).exit_code == 0
    result = runner.invoke(app, ["route", "--from", spelling])
    assert result.exit_code == 0 and result.stdout.startswith("living room → ")


def test_unknown_room_lists_the_rooms_and_the_closest(runner, workdir):
    assert runner.invoke(app, ["train", copy_apartment(workdir, "seven_rooms")]).exit_code == 0
    result = runner.invoke(app, ["route", "--from", "kichen"])
    assert result.exit_code == 2
    assert result.stderr == (
        "dusty: error: unknown room 'kichen' for --from; did you mean 'kitchen'? (the rooms are 'hallway', "
        "'bathroom', 'bedroom', 'kitchen', 'living room', 'children's room', 'study')\n"
    )


def test_route_without_a_policy_says_which_train_command_to_run(runner, workdir):
    copy_apartment(workdir, "seven_rooms")
    result = runner.invoke(app, ["route", "--from", "kitchen"])
    assert result.exit_code == 1
    assert result.stderr == (
        "dusty: error: .dusty/policy.json: no saved policy here; train one first with "
        "'dusty train apartments/seven_rooms.yaml'\n"
    )


def test_route_can_train_on_the_fly_without_saving(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    result = runner.invoke(app, ["route", path, "--from", "bedroom"])
    assert result.exit_code == 0 and result.stdout == "bedroom → children's room (1 move)\n"
    assert not (workdir / ".dusty").exists()


def test_flags_override_the_file_and_out_moves_the_policy(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    result = runner.invoke(
        app,
        [
            "train",
            path,
            "--episodes",
            "50",
            "--seed",
            "3",
            "--alpha",
            "0.5",
            "--gamma",
            "0.9",
            "--max-steps",
            "20",
            "--out",
            "p/q.json",
            "--json",
        ],
    )
    assert result.exit_code == 0
    settings = json.loads(result.stdout)["settings"]
    assert {k: settings[k] for k in ("alpha", "gamma", "episodes", "max_steps", "seed")} == {
        "alpha": 0.5,
        "gamma": 0.9,
        "episodes": 50,
        "max_steps": 20,
        "seed": 3,
    }
    assert settings["epsilon"] == 1.0 and settings["until_converged"] is False
    saved = json.loads((workdir / "p" / "q.json").read_text())
    assert saved["settings"]["seed"] == 3
    routed = runner.invoke(app, ["route", "--policy", "p/q.json", "--from", "study", "--json"])
    assert json.loads(routed.stdout)["from"] == "study"


def test_same_command_same_bytes(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    first = runner.invoke(app, ["train", path, "--seed", "11"]).stdout
    assert runner.invoke(app, ["train", path, "--seed", "11"]).stdout == first
    assert runner.invoke(app, ["train", path, "--seed", "12"]).stdout != first


def test_stale_policy_warns_and_names_the_retrain_command(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    assert runner.invoke(app, ["train", path]).exit_code == 0
    (workdir / path).write_text((workdir / path).read_text().replace("seed: 0", "seed: 1"))
    result = runner.invoke(app, ["route", "--from", "kitchen"])
    assert result.exit_code == 0
    assert result.stderr == (
        "dusty: warning: the policy is stale: apartments/seven_rooms.yaml changed since training; "
        "retrain with 'dusty train apartments/seven_rooms.yaml'\n"
    )


def test_bad_apartment_is_one_line_and_exit_1(runner, workdir):
    (workdir / "flat.yaml").write_text("rooms: [a, b]\ndoors: [[a, c]]\ndusty: [b]\n")
    result = runner.invoke(app, ["train", "flat.yaml"])
    assert result.exit_code == 1
    assert result.stderr == "dusty: error: flat.yaml:2:13: unknown room 'c' in a door; the rooms are 'a', 'b'\n"
    assert not (workdir / ".dusty").exists()


def all_commands():
    group = __import__("typer.main", fromlist=["get_command"]).get_command(app)
    return sorted(group.commands)


@pytest.mark.parametrize("command", all_commands())
def test_every_command_has_help(runner, command):
    result = runner.invoke(app, [command, "--help"])
    assert result.exit_code == 0
    assert "Usage: dusty " + command in result.stdout
    group = __import__("typer.main", fromlist=["get_command"]).get_command(app)
    assert group.commands[command].help, f"{command} has no help text"


def test_python_dash_m_works():
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "dusty_cli", "--help"], capture_output=True, text=True, check=False)
    assert done.returncode == 0 and "train" in done.stdout and "route" in done.stdout
