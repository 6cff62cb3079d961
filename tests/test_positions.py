"""Positions in the files dusty writes and ships: generated plans and the bundled apartments."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import APARTMENTS
from plans import grid

from dusty_cli.errors import ApartmentError
from dusty_cli.model.apartment import load_apartment, parse_apartment
from dusty_cli.model.layout import MAX_AUTO_ROOMS, grid_cells
from dusty_cli.run.generate import building_plan, random_plan


def test_a_generated_grid_puts_each_room_at_its_column_and_row():
    apartment = parse_apartment(grid(4, 3))
    for name, (x, y) in zip(apartment.rooms, apartment.positions):
        row, column = map(int, name[1:].split("c"))
        assert (x, y) == (column - 1, row - 1)
    assert grid_cells(apartment.positions, apartment.doors) is not None  # drawn as a heat map


def test_a_building_stacks_its_floors_with_the_top_floor_on_top():
    plan = building_plan(3, 4)
    apartment = parse_apartment(plan.to_yaml())
    where = dict(zip(apartment.rooms, apartment.positions))
    for floor in (1, 2, 3):
        rooms_y = {where[f"floor {floor} room {n}"][1] for n in range(1, 5)}
        assert len(rooms_y) == 1  # a floor's rooms in one row
        assert where[f"floor {floor} hallway"][1] > rooms_y.pop()  # the hallway below them
        assert where[f"stairs {floor}"][0] < min(where[f"floor {floor} room {n}"][0] for n in range(1, 5))
    assert where["floor 3 hallway"][1] < where["floor 2 room 1"][1] < where["floor 1 room 1"][1]
    assert grid_cells(apartment.positions, apartment.doors) is None  # boxes and lines, not a heat map


@pytest.mark.parametrize("rooms, extra", [(1, 0), (12, 5), (120, 60), (MAX_AUTO_ROOMS + 40, 30)])
def test_random_plans_are_laid_out_one_room_per_cell(rooms, extra):
    plan = random_plan(rooms, extra, seed=1)
    apartment = parse_apartment(plan.to_yaml())  # the loader checks: every room, distinct points
    assert len(apartment.positions) == rooms
    assert all(x == int(x) and y * 2 == int(y * 2) for x, y in apartment.positions)


def test_generated_positions_are_the_same_bytes_every_time():
    assert random_plan(80, 30, seed=3).to_yaml() == random_plan(80, 30, seed=3).to_yaml()


@pytest.mark.parametrize("path", sorted(APARTMENTS.glob("*.yaml")), ids=lambda p: p.name)
def test_the_bundled_apartments_are_floor_plans_where_rooms_with_a_door_are_neighbours(path):
    apartment = load_apartment(path)
    assert apartment.positions is not None
    for a, b in apartment.doors:
        (ax, ay), (bx, by) = apartment.positions[a], apartment.positions[b]
        assert math.hypot(ax - bx, ay - by) <= 1.5, (apartment.rooms[a], apartment.rooms[b])
    for i in range(len(apartment.rooms)):
        for j in range(i):
            (ax, ay), (bx, by) = apartment.positions[i], apartment.positions[j]
            assert math.hypot(ax - bx, ay - by) >= 1 - 1e-9  # a room's width apart at least


# ----------------------------------------------------------------------------
# Positions a drawing could not show (issue 22): refused in the model, at their place


def three_rooms(positions: str) -> str:
    return f"rooms: [a, b, c]\ndoors: [[a, b], [b, c]]\ndusty: [c]\npositions: {positions}\n"


@pytest.mark.parametrize(
    ("positions", "message"),
    [
        (
            "{a: [0, 0], b: [5e-324, 0], c: [1, 0]}",
            "p.yaml:4:27: 'b' is 4.94e-324 from 'a' (line 4), closer than a millionth of the plan's size (1); "
            "move them apart or remove 'positions'",
        ),
        (
            "{a: [-1e308, -1e308], b: [1e308, 1e308], c: [0, 0]}",
            "p.yaml:4:17: the position of 'a' holds -1e308, more than 1e12 from 0; write the positions in a larger "
            "unit (any unit will do)",
        ),
        (
            "{a: [0, 0], b: [1, 0], c: [0, 1e13]}",
            "p.yaml:4:42: the position of 'c' holds 1e13, more than 1e12 from 0; write the positions in a larger "
            "unit (any unit will do)",
        ),
        (
            "{a: [0, 0], b: [5e-324, 0], c: [0, 5e-324]}",
            "p.yaml:4:12: the positions span only 4.94e-324, less than 1e-12; write them in a smaller unit "
            "(any unit will do)",
        ),
        (
            "{a: [0, 0], b: [1000000, 0], c: [999999.9999, 0.0000001]}",
            "p.yaml:4:44: 'c' is 0.0001 from 'b' (line 4), closer than a millionth of the plan's size (1e+06); "
            "move them apart or remove 'positions'",
        ),
    ],
)
def test_positions_no_drawing_could_show_are_refused_at_their_place(positions, message):
    with pytest.raises(ApartmentError) as caught:
        parse_apartment(three_rooms(positions), source="p.yaml")
    assert str(caught.value) == message


@pytest.mark.parametrize(
    "positions",
    [
        "{a: [0, 0], b: [1e-6, 0], c: [1, 0]}",  # exactly a millionth apart along x: allowed
        "{a: [0, 0], b: [0.5, 1e-9], c: [1, 1]}",  # close along y only: allowed
        "{a: [-1e12, 1e12], b: [0, 0], c: [1e12, -1e12]}",
        "{a: [0, 0], b: [1e-12, 0], c: [0, 1e-12]}",
    ],
)
def test_positions_a_drawing_can_show_are_kept(positions):
    apartment = parse_apartment(three_rooms(positions), source="p.yaml")
    assert len(apartment.positions) == 3


def test_too_close_finds_the_first_close_pair_among_many_in_linear_memory():
    from dusty_cli.model.positions import too_close

    rng = np.random.default_rng(5)
    points = [(float(x), float(y)) for x, y in rng.permutation(200_000)[:100_000].reshape(-1, 2) * 1.0]
    points = list(dict.fromkeys(points))
    assert too_close(points) is None
    x, y = points[10]
    points.append((x + 1e-3, y))
    assert too_close(points)[:2] == (10, len(points) - 1)
    # all on one line, spaced 1 apart, with one pair closer than a millionth of the spread
    line = [(float(i), 0.0) for i in range(50_000)] + [(7.00001, 0.0)]
    assert too_close(line)[:2] == (7, 50_000)
