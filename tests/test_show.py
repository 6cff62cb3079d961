"""`dusty show`: what dusty understood of an apartment file, as text (snapshots) and as JSON."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from conftest import APARTMENTS, copy_apartment, unwrapped
from rich.console import Console

from dusty_cli.cli import app
from dusty_cli.model.apartment import load_apartment, parse_apartment
from dusty_cli.model.settings import Settings
from dusty_cli.run import ShowReport
from dusty_cli.run.limits import MAX_MATRIX_ROOMS
from dusty_cli.text.show import (
    apartment_json,
    apartment_json_text,
    print_apartment,
)

BUNDLED = ["five_rooms", "seven_rooms"]


def shown(apartment):
    return ShowReport(apartment, Settings())


def rendered(apartment, width=100) -> str:
    console = Console(file=io.StringIO(), width=width, color_system=None, highlight=False)
    print_apartment(console, ShowReport(apartment, Settings()))
    return console.file.getvalue()


@pytest.mark.parametrize("name", BUNDLED)
def test_show_text(runner, workdir, snapshot, name):
    result = runner.invoke(app, ["show", copy_apartment(workdir, name)])
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    assert result.stdout == snapshot
    assert not (workdir / ".dusty").exists()  # show trains and saves nothing


@pytest.mark.parametrize("name", BUNDLED)
def test_show_json(runner, workdir, snapshot, name):
    result = runner.invoke(app, ["show", copy_apartment(workdir, name), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert list(data) == ["name", "source", "rooms", "dusty", "stay", "doors", "R", "positions", "training", "warnings"]
    assert result.stdout == snapshot


def test_json_text_is_the_json_data_with_one_line_per_row_of_R():
    for name in BUNDLED:
        apartment = load_apartment(APARTMENTS / f"{name}.yaml")
        text = apartment_json_text(shown(apartment))
        assert json.loads(text) == apartment_json(shown(apartment))
        rows = [line.strip().rstrip(",") for line in text.splitlines() if line.startswith("    [")]
        assert [json.loads(row) for row in rows] == apartment_json(shown(apartment))["R"]
    odd = parse_apartment('rooms: ["[1, 2]", "-1"]\ndoors: [["[1, 2]", "-1"]]\ndusty: ["-1"]\n')
    assert json.loads(apartment_json_text(shown(odd)))["rooms"] == ["[1, 2]", "-1"]


def test_json_R_is_the_compiled_matrix_and_the_articles_first_one(runner, workdir, article):
    data = json.loads(runner.invoke(app, ["show", copy_apartment(workdir, "five_rooms"), "--json"]).stdout)
    assert data["R"] == article["five_rooms"]["R"]
    apartment = load_apartment(APARTMENTS / "five_rooms.yaml")
    assert np.array_equal(np.array(data["R"]), apartment.rewards.dense())
    assert all(isinstance(cell, int) for row in data["R"] for cell in row)


def test_json_doors_go_both_ways_and_follow_room_order(runner, workdir):
    data = json.loads(runner.invoke(app, ["show", copy_apartment(workdir, "seven_rooms"), "--json"]).stdout)
    assert list(data["doors"]) == data["rooms"]
    for room, others in data["doors"].items():
        assert others == sorted(others, key=data["rooms"].index)
        assert all(room in data["doors"][other] for other in others)
    assert data["doors"]["living room"] == ["hallway", "bedroom", "kitchen", "study"]
    assert data["dusty"] == ["children's room"] and data["stay"] is False and data["warnings"] == []


def test_dusty_rooms_are_in_room_order_in_show_train_solve_json_and_the_api(runner, workdir):
    (workdir / "two.yaml").write_text(
        "rooms: [a, b, c, d]\ndoors: [[a, b], [b, c], [c, d]]\ndusty: [d, b]\n", encoding="utf-8"
    )
    printed = {
        command: json.loads(runner.invoke(app, [command, "two.yaml", "--json", *extra]).stdout)["dusty"]
        for command, extra in [("show", []), ("train", ["--episodes", "20", "--no-save"]), ("solve", [])]
    }
    assert printed == {"show": ["b", "d"], "train": ["b", "d"], "solve": ["b", "d"]}
    shown = runner.invoke(app, ["show", "two.yaml"]).stdout
    assert "dust in b, d," in shown.splitlines()[0]
    apartment = load_apartment(workdir / "two.yaml")
    assert apartment.dusty == (1, 3) and apartment.by_name.dusty == ("b", "d")


def test_the_text_marks_dusty_rooms_and_labels_the_matrix():
    text = rendered(load_apartment(APARTMENTS / "seven_rooms.yaml"))
    lines = unwrapped(text).splitlines()
    assert lines[0] == (
        "Seven-room test apartment (" + str(APARTMENTS / "seven_rooms.yaml") + "): 7 rooms, 8 doors, "
        "dust in children's room, stay: false"
    )
    children = next(line for line in lines if line.split()[:3] == ["5", "children's", "room"])
    assert children.split()[3:] == ["dusty", "3,", "0.5", "bedroom,", "study"]
    header = next(line for line in lines if line.lstrip().startswith("from \\ to"))
    assert header.split()[3:6] == ["hallway", "bathroom", "bedroom"]
    study = next(line for line in lines if line.strip().startswith("study") and "-1" in line)
    assert study.split()[1:] == ["-1", "-1", "-1", "-1", "0", "1", "-1"]


def matrix_blocks(text: str) -> list[list[str]]:
    """The blocks of R as printed: each its head line and one line per room (rules and blanks left out)."""
    lines, blocks = text.splitlines(), []
    for start, line in enumerate(lines):
        if line.lstrip().startswith("from \\ to"):
            end = next(i for i in range(start, len(lines)) if not lines[i].strip())
            blocks.append([row for row in lines[start:end] if "─" not in row])
    return blocks


def test_a_narrow_console_splits_the_matrix_into_column_blocks_that_keep_every_cell():
    text = rendered(load_apartment(APARTMENTS / "seven_rooms.yaml"), width=40)
    blocks = matrix_blocks(text)
    assert len(blocks) > 1
    study_cells = [cell for block in blocks for cell in block[-1].split()[1:]]
    assert study_cells == ["-1", "-1", "-1", "-1", "0", "1", "-1"]  # every column, in order, once
    assert "Reward matrix R, columns 1–" in text
    assert all(len(line) <= 40 or " " not in line.strip() for line in text.splitlines()) and "…" not in text


def test_below_the_narrowest_width_a_line_says_what_was_left_out():
    text = rendered(load_apartment(APARTMENTS / "seven_rooms.yaml"), width=16)
    assert "Reward matrix R: 7 of 7 columns do not fit 16 columns; widen the terminal or use --json" in unwrapped(text)


def test_a_matrix_of_more_than_thirty_rooms_points_to_json():
    rooms = [f"room {i}" for i in range(40)]
    doors = "".join(f"  - [room {i}, room {i + 1}]\n" for i in range(39))
    apartment = parse_apartment(f"rooms: [{', '.join(rooms)}]\ndoors:\n{doors}dusty: [room 0]\n", source="long.yaml")
    text = rendered(apartment, width=80)
    assert "  40 x 40 cells are more than a terminal shows; 'dusty show --json' gives R as a list of rows" in unwrapped(
        text
    )
    assert len(apartment_json(shown(apartment))["R"]) == 40


def test_beyond_the_cap_json_leaves_out_R_and_the_rooms_are_plain_lines():
    n = MAX_MATRIX_ROOMS + 1
    doors = "".join(f"  - [r{i}, r{i + 1}]\n" for i in range(n - 1))
    apartment = parse_apartment(f"rooms: [{', '.join(f'r{i}' for i in range(n))}]\ndoors:\n{doors}dusty: [r0]\n")
    data = apartment_json(shown(apartment))
    assert data["R"] is None and len(data["doors"]) == n and data["doors"]["r1"] == ["r0", "r2"]
    lines = rendered(apartment).splitlines()
    assert lines[2:5] == ["Rooms and doors (# room [dusty]: doors to)", "     0 r0 [dusty]: r1", "     1 r1: r0, r2"]
    assert lines[2 + n] == "  1000 r1000: r999"
    assert "  1001 x 1001 cells are more than a terminal shows; the doors above give it" in lines


def test_show_lists_the_warnings_and_rooms_without_doors(runner, workdir):
    (workdir / "flat.yaml").write_text("rooms: [a, b, c, d]\ndoors: [[a, b]]\ndusty: [a]\nstay: true\n")
    result = runner.invoke(app, ["show", "flat.yaml"])
    assert result.exit_code == 0 and result.stderr == ""
    lines = result.stdout.splitlines()
    warnings = lines[lines.index("Warnings") + 1 :]
    assert warnings == ["  'c', 'd' have no door; add doors or remove the room"]
    assert any(line.split()[:4] == ["2", "c", "no", "door"] for line in lines)
    assert any(line.split()[:4] == ["0", "a", "dusty,", "may"] for line in lines)
    data = json.loads(runner.invoke(app, ["show", "flat.yaml", "--json"]).stdout)
    assert data["doors"] == {"a": ["b"], "b": ["a"], "c": [], "d": []}
    assert data["R"][0][0] == 1 and data["stay"] is True


def test_show_refuses_a_bad_file_like_train(runner, workdir):
    (workdir / "flat.yaml").write_text("rooms: [a, b]\ndoor: []\ndusty: [a]\n")
    result = runner.invoke(app, ["show", "flat.yaml", "--json"])
    assert result.exit_code == 1 and result.stdout == ""
    assert result.stderr == (
        "dusty: error: flat.yaml:2:1: unknown key 'door' in the apartment file; did you mean 'doors'? "
        "(the keys are 'name', 'rooms', 'doors', 'dusty', 'stay', 'clean', 'slip', 'training', 'positions', 'grid', 'map')\n"
    )


def test_same_file_same_bytes(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    first = runner.invoke(app, ["show", path]).stdout
    assert runner.invoke(app, ["show", path]).stdout == first
