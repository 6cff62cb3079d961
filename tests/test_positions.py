"""Positions in the files dusty writes and ships: generated plans and the bundled apartments."""

from __future__ import annotations

import math

import pytest
from conftest import APARTMENTS
from plans import grid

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
