"""The Python API: the same results as the commands' --json, by room name, without printing."""

from __future__ import annotations

import dataclasses
import doctest
import json
import os
import re
import subprocess
import sys
import typing

import pytest
from conftest import APARTMENTS, ROOT, copy_apartment

import dusty_cli
from dusty_cli.cli import app
from dusty_cli.errors import ApartmentError, PolicyError, SettingsError, UsageError
from dusty_cli.learning.solver import exact_decimals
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
    assert result.next == {room: after for room, after in shown["next"].items() if after is not None}
    assert result.stuck == tuple(room for room, after in shown["next"].items() if after is None)
    assert {room: result.route(room) for room in result.rooms} == shown["routes"]
    assert result.convergence.as_dict() == shown["convergence"] == result.quality
    assert result.settings.as_dict() == shown["settings"]
    assert result.dusty == tuple(shown["dusty"])


def test_solve_gives_what_solve_json_prints(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    shown = cli_json(runner, "solve", path, "--gamma", "0.8")
    result = dusty_cli.solve(dusty_cli.load(path), gamma=0.8)
    decimals = exact_decimals(0.8)  # --json rounds to what the solver guarantees; the API keeps every digit
    rounded = {room: {to: round(value, decimals) for to, value in moves.items()} for room, moves in result.q.items()}
    assert (rounded, result.next, result.quality) == (shown["q"], shown["next"], None)
    assert not isinstance(result, dusty_cli.TrainResult) and not hasattr(result, "convergence")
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
    assert result.convergence.all_optimal and isinstance(result.convergence, dusty_cli.Convergence)
    assert result.convergence.episodes_run < 20_000
    assert result.report.training.stopped_early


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
    assert (loaded.q, loaded.next, loaded.quality) == (trained.q, trained.next, trained.convergence.as_dict())
    assert loaded.apartment == "Seven-room test apartment" and type(loaded) is dusty_cli.Result


def test_load_policy_raises_a_policy_error(tmp_path):
    with pytest.raises(PolicyError) as caught:
        dusty_cli.load_policy(tmp_path / "none.json")
    assert str(caught.value) == f"{tmp_path / 'none.json'}: no saved policy here"


# ----------------------------------------------------------------------------
# q and next by room name


SEVEN_ROOMS = "the rooms are 'hallway', 'bathroom', 'bedroom', 'kitchen', 'living room', 'children's room', 'study'"


def test_q_and_next_accept_room_names_as_route_does():
    result = dusty_cli.solve(SEVEN)
    assert result.next["Living Room"] == result.next["living_room"] == result.next["living room"] == "bedroom"
    assert result.q["LIVING-ROOM"]["Study"] == result.q["living room"]["study"] > 0
    assert "Living-Room" in result.next and "garage" not in result.q and 3 not in result.q
    assert result.next.get("garage") is None and result.q.get("Kitchen") == result.q["kitchen"]
    assert list(result.next) == list(result.q) == list(result.rooms) and result.stuck == ()


@pytest.mark.parametrize(
    "lookup", [lambda r: r.next["kitchn"], lambda r: r.q["kitchn"], lambda r: r.q["study"]["kitchn"]]
)
def test_an_unknown_room_in_q_or_next_is_an_unknown_room_with_the_suggestion(lookup):
    with pytest.raises(dusty_cli.UnknownRoom) as caught:
        lookup(dusty_cli.solve(SEVEN))
    assert str(caught.value) == f"unknown room 'kitchn'; did you mean 'kitchen'? ({SEVEN_ROOMS})"
    assert isinstance(caught.value, KeyError) and isinstance(caught.value, UsageError)


def test_a_room_that_cannot_reach_dust_is_stuck_not_in_next(tmp_path):
    path = tmp_path / "three.yaml"
    path.write_text("rooms: [a, b, shed]\ndoors: [[a, b]]\ndusty: [b]\n", encoding="utf-8")
    result = dusty_cli.solve(path)
    assert result.stuck == ("shed",) and dict(result.next) == {"a": "b", "b": "a"}
    assert result.next.get("Shed") is None and "shed" not in result.next
    with pytest.raises(KeyError) as caught:
        result.next["Shed"]
    assert str(caught.value) == (
        "'shed' has no best next room: no move from it has a positive value (no dust can be reached from it, or "
        "training has not valued its moves yet); Result.stuck lists such rooms"
    )
    assert isinstance(caught.value, dusty_cli.DustyError) and not isinstance(caught.value, dusty_cli.UnknownRoom)
    assert result.q["shed"] == {}
    with pytest.raises(dusty_cli.DustyError, match=r"^no door leads from 'shed' into 'a'; it has no doors$"):
        result.q["Shed"]["A"]


def test_a_move_without_a_door_is_not_in_q():
    with pytest.raises(KeyError) as caught:
        dusty_cli.solve(SEVEN).q["hallway"]["Study"]
    assert str(caught.value) == (
        "no door leads from 'hallway' into 'study'; the moves from it are to 'bathroom', 'bedroom', 'living room'"
    )
    assert isinstance(caught.value, UsageError)


# ----------------------------------------------------------------------------
# the API's own wording


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda: dusty_cli.train({"rooms": ["a"]}),  # type: ignore[arg-type]
            "train: apartment must be an Apartment (from dusty_cli.load) or an apartment file's path "
            "(str or pathlib.Path), not dict",
        ),
        (
            lambda: dusty_cli.solve(7),  # type: ignore[arg-type]
            "solve: apartment must be an Apartment (from dusty_cli.load) or an apartment file's path "
            "(str or pathlib.Path), not int",
        ),
        (lambda: dusty_cli.load(None), "load: path must be a file's path (str or pathlib.Path), not None"),
        (
            lambda: dusty_cli.load_policy(b"p.json"),
            "load_policy: path must be a file's path (str or pathlib.Path), not bytes",
        ),
        (
            lambda: dusty_cli.solve(SEVEN).save(1),
            "Result.save: path must be a file's path (str or pathlib.Path), not int",
        ),
        (lambda: dusty_cli.solve(SEVEN).route(None), "Result.route: room must be a room's name (str), not None"),
        (lambda: dusty_cli.solve(SEVEN).best(4), "Result.best: room must be a room's name (str), not int"),
    ],
)
def test_a_wrong_argument_type_is_a_dusty_error_naming_the_parameter(call, message):
    with pytest.raises(dusty_cli.DustyError) as caught:
        call()
    assert str(caught.value) == message
    assert isinstance(caught.value, TypeError)


def test_a_path_like_object_is_a_path(tmp_path):
    class Where(os.PathLike):
        def __fspath__(self) -> str:
            return str(SEVEN)

    assert dusty_cli.load(Where()).rooms == dusty_cli.load(SEVEN).rooms


def test_save_and_load_policy_name_the_apis_arguments_not_flags(tmp_path):
    apartment = tmp_path / "flat.yaml"
    apartment.write_text(SEVEN.read_text(encoding="utf-8"), encoding="utf-8")
    result = dusty_cli.solve(apartment)
    messages = []
    for call in (
        lambda: result.save(apartment),
        lambda: result.save(tmp_path),
        lambda: dusty_cli.load_policy(apartment),
        lambda: dusty_cli.load_policy(tmp_path),
    ):
        with pytest.raises(PolicyError) as caught:
            call()
        messages.append(str(caught.value))
    assert messages == [
        f"{apartment}: is the apartment file itself, not a place for the policy; pass Result.save another path",
        f"{tmp_path}: cannot write the policy (it is a directory, not a regular file); pass Result.save another path",
        f"{apartment}:1:1: the policy is not valid JSON (Expecting value), perhaps truncated; pass a policy file "
        "written by Result.save or 'dusty train' (dusty_cli.load reads apartment files)",
        f"{tmp_path}: is a directory, not a policy file; pass load_policy the policy's JSON file",
    ]
    damaged = tmp_path / "damaged.json"
    damaged.write_text('{"format": "elsewhere"}', encoding="utf-8")
    with pytest.raises(PolicyError) as caught:
        dusty_cli.load_policy(damaged)
    assert str(caught.value).endswith("; pass a policy file written by Result.save or 'dusty train'")


def test_the_command_lines_wording_stays_the_command_lines(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    result = runner.invoke(app, ["train", path, "--out", path])
    assert result.exit_code == 2
    assert (
        result.stderr.strip()
        == f"dusty: error: --out {path}: is the apartment file itself; choose another name for the policy"
    )


def test_the_decay_and_learner_literals_are_the_settings_values():
    from dusty_cli.model.settings import DECAYS, LEARNERS

    assert typing.get_args(dusty_cli.api.DecayName) == DECAYS
    assert typing.get_args(dusty_cli.api.LearnerName) == LEARNERS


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


def test_training_from_python_never_imports_rich():
    check = (
        "import sys, dusty_cli; r = dusty_cli.train('apartments/seven_rooms.yaml', episodes=20); "
        "r.q, r.next, r.route('kitchen'), r.best('kitchen'), dusty_cli.solve('apartments/seven_rooms.yaml').q; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('rich', 'typer', 'click')))"
    )
    result = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "[]\n"


def test_every_export_resolves_and_an_unknown_name_is_an_attribute_error():
    assert set(dusty_cli.__all__) == {"__version__", *dusty_cli._EXPORTS}  # private: the lazy table __all__ must match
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
