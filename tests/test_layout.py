"""Automatic layout and box placement: no two boxes overlap, the same input gives the same drawing."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from plans import building, grid, random_floorplan
from svgcheck import overlap, read_drawing

from dusty_cli.drawing.svg import scene_svg
from dusty_cli.errors import ApartmentError
from dusty_cli.model.apartment import parse_apartment
from dusty_cli.model.layout import MAX_AUTO_ROOMS, auto_layout, fit_scale, grid_cells, snap_to_cells
from dusty_cli.run import solve
from dusty_cli.run.scene import build_scene


def without_positions(apartment):
    return dataclasses.replace(apartment, positions=None)


def boxes_apart(scene) -> None:
    boxes = [(r.x, r.y, r.width, r.height) for r in scene.rooms]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            assert not overlap(a, b)


@pytest.mark.parametrize(
    "text",
    [
        grid(7, 4),
        building(4, 5),
        random_floorplan(60, 30, seed=1),
        random_floorplan(25, 0, seed=9),
        random_floorplan(30, 200, seed=2),
    ],
    ids=["grid", "building", "random", "tree", "dense"],
)
def test_generated_plans_laid_out_automatically_have_no_overlapping_boxes(text):
    apartment = without_positions(parse_apartment(text, source="plan.yaml"))
    scene = build_scene(apartment, solve(apartment).policy, "the exact solution")
    read_drawing(scene_svg(scene), apartment)  # conventions, no overlaps, texts inside boxes


def test_two_hundred_rooms_lay_out_with_boxes_apart():
    apartment = without_positions(parse_apartment(random_floorplan(200, 100), source="big.yaml"))
    scene = build_scene(apartment, solve(apartment).policy, "the exact solution")
    read_drawing(scene_svg(scene), apartment)


@settings(max_examples=25)
@given(st.integers(1, 40), st.data())
def test_random_door_sets_lay_out_with_distinct_cells(n, data):
    pairs = [(a, b) for b in range(n) for a in range(b)]
    doors = data.draw(st.lists(st.sampled_from(pairs), unique=True, max_size=min(len(pairs), 3 * n))) if pairs else []
    points = auto_layout(n, doors)
    assert points.shape == (n, 2) and np.all(np.isfinite(points))
    cells = snap_to_cells(points, 150.0, 80.0)
    assert len({tuple(c) for c in cells.tolist()}) == n
    assert cells.min() == 0


def test_the_layout_is_the_same_every_time():
    doors = [(a, b) for a, b in parse_apartment(random_floorplan(80, 40, seed=5)).doors]
    first, second = auto_layout(80, doors), auto_layout(80, doors)
    assert first.tobytes() == second.tobytes()


def test_rooms_without_doors_and_separate_parts_are_set_side_by_side():
    points = auto_layout(6, [(0, 1), (2, 3), (3, 4)])
    cells = snap_to_cells(points, 2.0, 1.0)
    assert len({tuple(c) for c in cells.tolist()}) == 6


def test_neighbours_through_a_door_end_up_close():
    apartment = parse_apartment(random_floorplan(50, 10, seed=3))
    points = auto_layout(50, apartment.doors)
    door = np.mean([np.hypot(*(points[a] - points[b])) for a, b in apartment.doors])
    others = np.mean([np.hypot(*(points[a] - points[b])) for a in range(50) for b in range(a)])
    assert door < others / 2


def test_above_the_limit_positions_are_asked_for():
    apartment = without_positions(parse_apartment(grid(MAX_AUTO_ROOMS + 1, 1), source="long.yaml"))
    with pytest.raises(ApartmentError) as caught:
        build_scene(apartment, solve(apartment).policy, "the exact solution")
    assert str(caught.value) == (
        f"long.yaml: {MAX_AUTO_ROOMS + 1} rooms are more than the {MAX_AUTO_ROOMS} that dusty lays out "
        "automatically; give every room a position under 'positions' to draw it"
    )


def test_grid_cells_need_whole_numbers_and_doors_between_neighbours():
    assert grid_cells([(2, 5), (3, 5), (2, 6)], [(0, 1), (0, 2)]) == [(0, 0), (1, 0), (0, 1)]
    assert grid_cells([(0, 0), (1, 0), (0, 1)], [(1, 2)]) is None  # a diagonal door
    assert grid_cells([(0, 0), (1.5, 0)], [(0, 1)]) is None
    assert grid_cells([(0, 0), (2, 0)], [(0, 1)]) is None  # a door across a gap
    assert grid_cells([(0, 0), (5, 5)], []) == [(0, 0), (5, 5)]
    assert grid_cells([(0, 0), (10**6, 0)], []) is None  # mostly empty: boxes, not a million tiles
    assert grid_cells(None) is None


def test_given_positions_are_scaled_until_boxes_are_apart_and_keep_their_shape():
    points = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 3.0], [7.0, 2.0]])
    factor = fit_scale(points, 100.0, 40.0)
    assert factor == pytest.approx(1000.0)  # the two rooms 0.1 apart get one box width between centres
    scaled = points * factor
    for i in range(4):
        for j in range(i):
            dx, dy = np.abs(scaled[i] - scaled[j])
            assert dx >= 100 - 1e-9 or dy >= 40 - 1e-9


def test_a_plan_with_positions_is_drawn_at_them():
    text = "rooms: [a, b, c]\ndoors: [[a, b], [b, c]]\ndusty: [c]\npositions: {a: [0, 0], b: [2, 0], c: [2, 1.5]}\n"
    apartment = parse_apartment(text)
    drawing = read_drawing(scene_svg(build_scene(apartment, solve(apartment).policy, "x")), apartment)
    (ax, ay, _w, _h), (bx, by, _, _), (cx, cy, _, _) = (drawing.boxes[n] for n in "abc")
    assert ay == by and bx == cx and bx > ax and cy > by
    assert (bx - ax) / (cy - by) == pytest.approx(2 / 1.5, abs=0.01)


def test_lines_that_would_cross_a_room_are_bent_around_it_and_still_run_box_to_box():
    apartment = parse_apartment(random_floorplan(40, 10, seed=2), source="random.yaml")
    svg = scene_svg(build_scene(apartment, solve(apartment).policy, "the exact solution"))
    drawing = read_drawing(svg, apartment)  # the first and last points of each curve are in or on their boxes
    curves = [path for path in drawing.root.iter("{http://www.w3.org/2000/svg}path") if " Q " in path.get("d", "")]
    assert curves, "a plan this tangled needs a few curves"
    width, height = float(drawing.root.get("width")), float(drawing.root.get("height"))
    for path in curves:
        numbers = [float(v) for v in path.get("d").replace("M", " ").replace("Q", " ").split()]
        (x0, y0), (cx, cy), (x2, y2) = zip(numbers[0::2], numbers[1::2])
        for t in (i / 20 for i in range(21)):  # the curve stays on the page
            x = (1 - t) ** 2 * x0 + 2 * (1 - t) * t * cx + t * t * x2
            y = (1 - t) ** 2 * y0 + 2 * (1 - t) * t * cy + t * t * y2
            assert 0 <= x <= width and 0 <= y <= height
