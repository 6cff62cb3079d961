"""The terminal map of grid plans (textmap.map_lines) against the policy's greedy moves."""

from __future__ import annotations

import json

import pytest
from conftest import copy_apartment
from plans import grid

from dusty_cli.cli import app
from dusty_cli.learning.policy_file import load_policy
from dusty_cli.model.apartment import load_apartment, parse_apartment
from dusty_cli.run import solve
from dusty_cli.text.textmap import map_lines

STEP = {"←": (-1, 0), "→": (1, 0), "↑": (0, -1), "↓": (0, 1)}


def test_each_cell_is_the_move_train_json_names(runner, workdir):
    (workdir / "g.yaml").write_text(grid(6, 4, seed=2, dusty=2), encoding="utf-8")
    result = runner.invoke(app, ["train", "g.yaml", "--episodes", "400", "--json"])
    following = json.loads(result.stdout)["next"]
    apartment = load_apartment(workdir / "g.yaml")
    lines = map_lines(load_policy(workdir / ".dusty/policy.json"), 80)
    assert len(lines) == 4
    for row, line in enumerate(lines):
        cells = line.split(" ")
        assert len(cells) == 6
        for column, mark in enumerate(cells):
            room = f"r{row + 1}c{column + 1}"
            if apartment.rooms.index(room) in apartment.dusty:
                assert mark == "D"
            elif following[room] is None:
                assert mark == "·"
            else:
                dx, dy = STEP[mark]
                assert following[room] == f"r{row + 1 + dy}c{column + 1 + dx}"


def test_the_exact_map_of_a_small_grid():
    apartment = parse_apartment(grid(4, 3, dusty_rooms=["r2c2"]))
    assert map_lines(solve(apartment).policy, 80) == [
        "→ ↓ ← ←",
        "→ D ← ←",
        "↑ ↑ ↑ ↑",  # a tie goes to the first room in room order: here the one above
    ]


def test_no_learned_move_is_a_dot_and_an_empty_cell_is_blank():
    text = (
        "rooms: [a, b, c, far]\ndoors: [[a, b], [b, c]]\ndusty: [c]\n"
        "positions: {a: [0, 0], b: [1, 0], c: [1, 1], far: [3, 1]}\n"
    )
    apartment = parse_apartment(text)
    assert map_lines(solve(apartment).policy, 80) == ["→ ↓", "  D   ·"]


def test_a_map_too_wide_or_too_tall_is_cut_and_says_so():
    apartment = parse_apartment(grid(30, 12))
    policy = solve(apartment).policy
    lines = map_lines(policy, 20, height=6)
    assert lines[-1] == "(cut to fit the terminal: 20 of 30 columns and 7 of 12 rows not shown)"
    assert len(lines) == 6 and all(len(line) <= 20 for line in lines[:-1])
    assert map_lines(policy, 59)[-1] == map_lines(policy, 200)[-1]  # 30 cells fit in 59


@pytest.mark.parametrize("name", ["seven_rooms", "five_rooms"])
def test_plans_that_are_not_grids_have_no_map(name, workdir):
    apartment = load_apartment(workdir / copy_apartment(workdir, name))
    assert map_lines(solve(apartment).policy, 80) == []


def test_train_solve_and_route_print_the_map_of_a_grid_plan_and_json_never_does(runner, workdir):
    from dusty_cli.cli import app
    from dusty_cli.run.generate import grid_plan

    (workdir / "grid.yaml").write_text(grid_plan(4, 3, dusty_rooms=["r2c3"]).to_yaml(), encoding="utf-8")
    trained = runner.invoke(app, ["train", "grid.yaml"])
    policy = load_policy(workdir / ".dusty/policy.json")
    expected = "\nMap\n" + "\n".join(map_lines(policy, 100)) + "\n\n"
    assert expected in trained.stdout
    assert trained.stdout.index("* best move") < trained.stdout.index("\nMap\n") < trained.stdout.index("Greedy routes")
    assert expected in runner.invoke(app, ["route"]).stdout
    assert "\nMap\n" not in runner.invoke(app, ["route", "--from", "r1c1"]).stdout
    assert "\nMap\n" in runner.invoke(app, ["solve", "grid.yaml"]).stdout
    assert "Map" not in runner.invoke(app, ["train", "grid.yaml", "--json", "--no-save"]).stdout
    next_rooms = json.loads(runner.invoke(app, ["train", "grid.yaml", "--json", "--no-save"]).stdout)["next"]
    assert next_rooms["r2c2"] == "r2c3" and map_lines(policy, 100)[1].split()[1] == "→"


def test_no_map_for_a_plan_that_is_not_a_grid(runner, workdir):
    from conftest import copy_apartment

    from dusty_cli.cli import app

    assert "\nMap\n" not in runner.invoke(app, ["train", copy_apartment(workdir, "seven_rooms")]).stdout
