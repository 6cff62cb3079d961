"""The Python API: the same results as the commands' --json, by room name, without printing."""

from __future__ import annotations

import dataclasses
import doctest
import json
import re
import subprocess
import sys
import typing

import pytest
from conftest import APARTMENTS, ROOT, copy_apartment

import dusty_cli
from dusty_cli.cli import app
from dusty_cli.errors import ApartmentError, PolicyError, SettingsError, UsageError
from dusty_cli.model.settings import SETTING_NAMES

SEVEN = APARTMENTS / "seven_rooms.yaml"


def cli_json(runner, *args: str) -> dict:
    result = runner.invoke(app, [*args, "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


# ----------------------------------------------------------------------------
# load


def test_load_gives_the_apartment_and_its_facts_by_name():
    apartment = dusty_cli.load(SEVEN)
    assert isinstance(apartment, dusty_cli.Apartment)
    named = apartment.by_name
    assert named.rooms == apartment.rooms
    assert named.dusty == ("children's room",)
    assert named.doors[0] == ("hallway", "bathroom") and len(named.doors) == 8
    assert named.positions["children's room"] == (3.0, 0.5) and named.positions["bathroom"] == (0.0, 0.0)
    assert apartment.dusty == (5,) and apartment.positions[5] == (3.0, 0.5)  # the index-based fields stay


def test_an_apartment_without_positions_has_none_by_name(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n", encoding="utf-8")
    assert dusty_cli.load(path).by_name.positions is None


def test_positions_by_name_follow_the_rooms():
    apartment = dataclasses.replace(dusty_cli.load(SEVEN), positions=tuple((float(i), 0.5) for i in range(7)))
    assert apartment.by_name.positions["kitchen"] == (3.0, 0.5)
    assert list(apartment.by_name.positions) == list(apartment.rooms)


def test_load_raises_the_loaders_error_and_prints_nothing(tmp_path, capsys):
    missing = tmp_path / "nowhere.yaml"
    with pytest.raises(ApartmentError) as caught:
        dusty_cli.load(missing)
    assert str(caught.value) == f"{missing}: no such file; check the path (bundled examples are in apartments/)"
    bad = tmp_path / "bad.yaml"
    bad.write_text("rooms: [a, b]\ndoors: [[a, c]]\ndusty: [b]\n", encoding="utf-8")
    with pytest.raises(ApartmentError) as caught:
        dusty_cli.load(str(bad))
    assert str(caught.value) == f"{bad}:2:13: unknown room 'c' in a door; the rooms are 'a', 'b'"
    assert capsys.readouterr() == ("", "")


# ----------------------------------------------------------------------------
# train and solve, against --json


def test_train_gives_what_train_json_prints(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    shown = cli_json(runner, "train", path, "--episodes", "200", "--alpha", "0.5", "--no-save")
    result = dusty_cli.train(path, episodes=200, alpha=0.5)
    assert result.q == shown["q"]
    assert result.next == shown["next"]
    assert {room: result.route(room) for room in result.rooms} == shown["routes"]
    assert dataclasses.asdict(result.convergence) == shown["convergence"]
    assert result.settings.as_dict() == shown["settings"]
    assert result.dusty == tuple(shown["dusty"])


def test_solve_gives_what_solve_json_prints(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    shown = cli_json(runner, "solve", path, "--gamma", "0.8")
    result = dusty_cli.solve(dusty_cli.load(path), gamma=0.8)
    assert (result.q, result.next, result.convergence) == (shown["q"], shown["next"], None)
    assert {room: result.best(room) for room in result.rooms} == shown["optimal_next"]


def test_keyword_settings_override_the_files_training_section_as_flags_do(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text(
        "rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\ntraining: {episodes: 7, gamma: 0.5}\n", encoding="utf-8"
    )
    apartment = dusty_cli.load(path)
    assert dusty_cli.train(apartment).settings.episodes == 7
    assert dusty_cli.train(apartment, episodes=9).settings.episodes == 9
    assert dusty_cli.train(apartment, episodes=None, seed=3).settings.episodes == 7  # None: not given
    assert dusty_cli.solve(apartment).settings.gamma == 0.5
    assert dusty_cli.solve(apartment, gamma=0.9).settings.gamma == 0.9


def test_train_until_converged_stops_early_and_reports_it():
    result = dusty_cli.train(SEVEN, until_converged=True, episodes=20_000, epsilon_decay="linear")
    assert result.convergence is not None and result.convergence.all_optimal
    assert result.convergence.episodes_run < 20_000
    assert result.report is not None and result.report.training.stopped_early


def test_an_unknown_setting_is_refused_with_the_closest_name():
    with pytest.raises(SettingsError) as caught:
        dusty_cli.train(SEVEN, alpah=0.5)  # type: ignore[call-arg]
    assert str(caught.value) == (
        "unknown setting 'alpah'; did you mean 'alpha'? (the settings are 'alpha', 'gamma', 'episodes', "
        "'max_steps', 'seed', 'epsilon', 'epsilon_decay', 'epsilon_min', 'alpha_decay', 'alpha_min', "
        "'until_converged', 'tol', 'check_every', 'learner')"
    )
    assert isinstance(caught.value, UsageError)


@pytest.mark.parametrize(
    ("given", "message"),
    [
        ({"alpha": "fast"}, "alpha must be a number in (0, 1], not 'fast'"),
        ({"episodes": 2.5}, "episodes must be a whole number of at least 1, not 2.5"),
        ({"until_converged": 1}, "until_converged must be true or false, not 1"),
        ({"epsilon_decay": "slow"}, "epsilon_decay must be one of none, linear, exponential, not 'slow'"),
        (
            {"epsilon": 0.1, "epsilon_min": 0.5, "epsilon_decay": "linear"},
            "epsilon_min (0.5) must not exceed epsilon (0.1) when epsilon decays",
        ),
    ],
)
def test_a_bad_setting_value_is_refused_as_a_flag_is(given, message):
    with pytest.raises(SettingsError) as caught:
        dusty_cli.train(SEVEN, **given)
    assert str(caught.value) == message


def test_train_settings_name_every_setting():
    assert tuple(typing.get_type_hints(dusty_cli.TrainSettings)) == SETTING_NAMES


def test_train_prints_nothing_and_saves_nothing(workdir, capsys):
    dusty_cli.train(copy_apartment(workdir, "five_rooms"), episodes=50)
    assert capsys.readouterr() == ("", "")
    assert not (workdir / ".dusty").exists()


# ----------------------------------------------------------------------------
# routes, saving and loading


def test_route_matches_rooms_loosely_and_starts_with_the_room():
    result = dusty_cli.solve(SEVEN)
    assert result.route("Living_Room") == ["living room", "bedroom", "children's room"]
    assert result.route("children's room") == ["children's room"]


def test_an_unknown_room_is_refused_with_the_rooms():
    with pytest.raises(UsageError) as caught:
        dusty_cli.solve(SEVEN).route("atic")
    assert str(caught.value) == (
        "unknown room 'atic'; the rooms are 'hallway', 'bathroom', 'bedroom', 'kitchen', 'living room', "
        "'children's room', 'study'"
    )


def test_save_writes_the_policy_route_reads_and_load_policy_reads_it_back(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    trained = dusty_cli.train(path, episodes=300)
    trained.save(workdir / "p.json")
    shown = cli_json(runner, "route", "--policy", "p.json", "--from", "kitchen")
    assert shown["route"] == trained.route("kitchen")
    loaded = dusty_cli.load_policy(workdir / "p.json")
    assert (loaded.q, loaded.next, loaded.convergence) == (trained.q, trained.next, trained.convergence)
    assert loaded.apartment == "Seven-room test apartment" and loaded.report is None


def test_load_policy_raises_a_policy_error(tmp_path):
    with pytest.raises(PolicyError) as caught:
        dusty_cli.load_policy(tmp_path / "none.json")
    assert str(caught.value) == f"{tmp_path / 'none.json'}: no saved policy here"


# ----------------------------------------------------------------------------
# the package


def test_importing_the_package_stays_light_and_exports_on_first_use():
    check = (
        "import sys, dusty_cli; assert 'numpy' not in sys.modules and 'dusty_cli.api' not in sys.modules; "
        "from dusty_cli import train; assert 'dusty_cli.api' in sys.modules; print(train.__module__)"
    )
    result = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "dusty_cli.api\n"


def test_every_export_resolves_and_an_unknown_name_is_an_attribute_error():
    assert set(dusty_cli.__all__) == {"__version__", *dusty_cli._EXPORTS}
    for name in dusty_cli.__all__:
        assert getattr(dusty_cli, name) is not None
    assert set(dusty_cli.__all__) <= set(dir(dusty_cli))
    with pytest.raises(AttributeError, match="has no attribute 'trian'"):
        dusty_cli.trian  # noqa: B018


# ----------------------------------------------------------------------------
# the README's examples


def readme_python_blocks() -> list[str]:
    """The python blocks of the README's section "Use from Python", in order."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("\n## Use from Python\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, re.S)


def run_doctest(text: str, monkeypatch) -> None:
    """Run ``text`` as a doctest from the repository's root (its paths are relative to it)."""
    monkeypatch.chdir(ROOT)
    test = doctest.DocTestParser().get_doctest(text, {}, "README: Use from Python", "README.md", 0)
    output: list[str] = []
    runner = doctest.DocTestRunner(optionflags=doctest.DONT_ACCEPT_TRUE_FOR_1)
    result = runner.run(test, out=output.append)
    assert result.attempted > 0
    assert result.failed == 0, "".join(output)


def test_the_readme_api_example_runs_as_shown(monkeypatch):
    blocks = readme_python_blocks()
    assert len(blocks) == 2  # the API, then the Gymnasium agent (tests/test_gym.py runs both)
    run_doctest(blocks[0], monkeypatch)


def test_an_apartment_copies_as_itself_and_pickles_whole():
    import copy
    import pickle

    apartment = dusty_cli.load(SEVEN)
    assert copy.deepcopy(apartment) is apartment
    back = pickle.loads(pickle.dumps(apartment))
    assert (back.rooms, back.doors, back.dusty, dict(back.training)) == (
        apartment.rooms,
        apartment.doors,
        apartment.dusty,
        dict(apartment.training),
    )
    assert back.training_places == apartment.training_places and back.by_name == apartment.by_name
    assert dusty_cli.solve(back).q == dusty_cli.solve(apartment).q
