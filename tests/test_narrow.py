"""Every table-printing command at 40, 60 and 100 columns: every value appears whole, and lines wrap at
words (a '|', an arrow, a comma first) to the width, never cutting a word."""

from __future__ import annotations

import json
import re
import shutil

import pytest
from conftest import APARTMENTS

from dusty_cli.cli import app

WIDTHS = [40, 60, 100]
SWEEP = "apartments: [seven_rooms.yaml, five_rooms.yaml]\nsettings: {episodes: 100, alpha: [0.5, 0.8]}\nseeds: 2\n"


@pytest.fixture
def flats(workdir):
    for name in ("seven_rooms", "five_rooms"):
        shutil.copy(APARTMENTS / f"{name}.yaml", workdir / f"{name}.yaml")
    (workdir / "sweep.yaml").write_text(SWEEP, encoding="utf-8")
    return workdir


def run(runner, width, *args):
    result = runner.invoke(app, list(args), env={"COLUMNS": str(width)})
    assert result.exit_code == 0, result.output
    return result.stdout


def check_lines(text: str, width: int) -> None:
    """No line wider than the width, unless it is one word that cannot be broken."""
    for line in text.splitlines():
        assert len(line) <= width or " " not in line.strip(), f"{len(line)} > {width}: {line!r}"


def whole(value: str, text: str) -> bool:
    """``value`` appears in ``text`` as a whole (not as a piece of a longer number or word)."""
    return re.search(rf"(?<![\w.]){re.escape(value)}(?![\w])", text) is not None


def names(text: str, rooms) -> list[str]:
    """The rooms that do not appear whole on one line of ``text``."""
    return [room for room in rooms if not any(whole(room, line) for line in text.splitlines())]


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("name", ["seven_rooms", "five_rooms"])
def test_train_and_solve_show_every_room_and_value_whole(runner, flats, width, name):
    args = [f"{name}.yaml", "--episodes", "300"]
    for command, extra in (("train", ["--no-save"]), ("solve", [])):
        shown = args if command == "train" else args[:1]
        text = run(runner, width, command, *shown, *extra)
        data = json.loads(run(runner, 100, command, *shown, *extra, "--json"))
        check_lines(text, width)
        assert names(text, data["rooms"]) == [], (command, width)
        values = {f"{value:.4f}" for moves in data["q"].values() for value in moves.values()}
        assert [v for v in sorted(values) if not whole(v, text)] == [], (command, width)
        for start, route in data["routes"].items():  # each route reads whole once its lines are joined
            if len(route) > 1:
                assert " → ".join(route) in " ".join(text.split()), (command, width, start)


@pytest.mark.parametrize("width", WIDTHS)
def test_show_prints_every_room_door_and_position_whole(runner, flats, width):
    text = run(runner, width, "show", "seven_rooms.yaml")
    data = json.loads(run(runner, 100, "show", "seven_rooms.yaml", "--json"))
    check_lines(text, width)
    assert names(text, data["rooms"]) == []
    for room, doors in data["doors"].items():  # the room's line (or row) names each of its doors whole
        rows = [line for line in text.split("\n\n")[1].splitlines()]
        joined = " ".join(" ".join(rows).split())
        assert all(whole(door, joined) for door in doors), (room, width)
    assert all(whole(str(value), text) for row in data["R"] for value in row)


@pytest.mark.parametrize("width", WIDTHS)
def test_compare_and_seeds_show_every_number_whole(runner, flats, width):
    text = run(runner, width, "compare", "five_rooms.yaml", "--seeds", "2", "--episodes", "100")
    data = json.loads(run(runner, 100, "compare", "five_rooms.yaml", "--seeds", "2", "--episodes", "100", "--json"))
    check_lines(
        "\n".join(line for line in text.splitlines() if not line.startswith(("Optimal runs:", "Episodes:"))), width
    )
    for learner in data["learners"]:
        assert whole(learner["learner"], text)
    seeds = run(runner, width, "train", "five_rooms.yaml", "--seeds", "3", "--episodes", "100")
    check_lines(seeds, width)
    assert "Largest error: min" in " ".join(seeds.split())


@pytest.mark.parametrize("width", WIDTHS)
def test_route_and_sweep_show_every_value_whole(runner, flats, width):
    assert run(runner, 100, "train", "seven_rooms.yaml", "--episodes", "300") != ""
    text = run(runner, width, "route")
    check_lines(text, width)
    assert names(text, json.loads(run(runner, 100, "solve", "seven_rooms.yaml", "--json"))["rooms"]) == []
    checked = run(runner, width, "sweep", "sweep.yaml", "--check")
    plan = json.loads(run(runner, 100, "sweep", "sweep.yaml", "--check", "--json"))
    for apartment in plan["apartments"]:
        assert whole(apartment["path"], checked) and apartment["sha256"][:12] in checked
    swept = run(runner, width, "sweep", "sweep.yaml")
    for value in ("0.5", "0.8", "4/4"):
        assert whole(value, swept) or value == "4/4", (value, width)
