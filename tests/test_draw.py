"""dusty draw: the SVG conventions, moves that agree with the policy, snapshots, determinism, README pictures.

Every SVG here goes through ``svgcheck.read_drawing``, which parses it as XML and checks the
conventions the README documents (rooms, doors, moves from box to box, no transform, no
overlapping boxes, texts inside their boxes).
"""

from __future__ import annotations

import dataclasses
import json
import re
import shutil
from pathlib import Path

import pytest
from conftest import APARTMENTS, ROOT, copy_apartment
from plans import building, grid, random_floorplan
from svgcheck import inside, read_drawing

from dusty_cli.cli import app
from dusty_cli.drawing.dot import scene_dot
from dusty_cli.drawing.svg import scene_svg
from dusty_cli.model.apartment import load_apartment, parse_apartment
from dusty_cli.model.layout import grid_cells
from dusty_cli.run import solve
from dusty_cli.run.scene import build_scene

DOCS = ROOT / "docs"


def exact_svg(apartment) -> str:
    return scene_svg(build_scene(apartment, solve(apartment).policy, "the exact solution"))


def check_moves_follow(drawing, apartment, policy) -> None:
    """Every room that is not dusty has an arrow for each of its best moves, and only those."""
    rooms = apartment.rooms
    drawn: dict[str, set[str]] = {}
    for source, target, _, _ in drawing.moves:
        drawn.setdefault(source, set()).add(target)
    expected = {
        rooms[r]: {rooms[m] for m in policy.best_moves(r)}
        for r in range(len(rooms))
        if r not in apartment.dusty and policy.best_moves(r)
    }
    assert drawn == expected


PLANS = {
    "seven rooms": lambda: load_apartment(APARTMENTS / "seven_rooms.yaml"),
    "five rooms": lambda: load_apartment(APARTMENTS / "five_rooms.yaml"),
    "grid 5x5": lambda: parse_apartment(grid(5, 5, seed=3), source="grid.yaml"),
    "grid 12x3 with 2 dusty": lambda: parse_apartment(grid(12, 3, dusty=2), source="grid.yaml"),
    "building": lambda: parse_apartment(building(3, 6), source="building.yaml"),
    "random 40": lambda: parse_apartment(random_floorplan(40, 10, seed=2), source="random.yaml"),
    "random 40 laid out automatically": lambda: dataclasses.replace(
        parse_apartment(random_floorplan(40, 10, seed=2), source="random.yaml"), positions=None
    ),
}


@pytest.mark.parametrize("make", PLANS.values(), ids=PLANS.keys())
def test_exact_drawings_follow_the_svg_conventions_and_the_exact_best_moves(make):
    apartment = make()
    policy = solve(apartment).policy
    svg = scene_svg(build_scene(apartment, policy, "the exact solution"))
    check_moves_follow(read_drawing(svg, apartment), apartment, policy)


def test_the_drawn_moves_agree_with_train_json_next(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    trained = runner.invoke(app, ["train", path, "--episodes", "300", "--json"])
    assert trained.exit_code == 0, trained.stderr
    following = json.loads(trained.stdout)["next"]
    drawn = runner.invoke(app, ["draw", path, "--out", "-"])
    assert drawn.exit_code == 0, drawn.stderr
    apartment = load_apartment(path)
    drawing = read_drawing(drawn.stdout, apartment)
    moves = {(a, b) for a, b, _, _ in drawing.moves}
    for room, target in following.items():
        if room in drawing.dusty or target is None:
            assert not any(a == room for a, _ in moves)
        else:
            assert (room, target) in moves
    assert drawn.stderr == (
        "dusty draw: drew apartments/seven_rooms.yaml with the values of the saved policy .dusty/policy.json "
        "to stdout\n"
    )


def test_a_grid_plan_is_a_heat_map_with_arrows_from_inside_a_tile_to_the_shared_edge():
    apartment = parse_apartment(grid(4, 3, seed=5), source="grid.yaml")
    svg = exact_svg(apartment)
    assert 'class="dusty-grid"' in svg
    drawing = read_drawing(svg, apartment)
    cells = grid_cells(apartment.positions, apartment.doors)
    names = list(apartment.rooms)
    assert drawing.moves
    for source, target, first, last in drawing.moves:
        box, other = drawing.boxes[source], drawing.boxes[target]
        x, y, w, h = box
        assert x < first[0] < x + w and y < first[1] < y + h  # strictly inside the tile it leaves
        (c1, r1), (c2, r2) = cells[names.index(source)], cells[names.index(target)]
        assert abs(c1 - c2) + abs(r1 - r2) == 1
        assert inside(last, box) and inside(last, other)  # on the edge both tiles share
    widths = {box[2] for box in drawing.boxes.values()}
    assert len(widths) == 1  # tiles of one size, side by side
    tile = widths.pop()
    for name, (x, y, _, _) in drawing.boxes.items():
        column, row = cells[names.index(name)]
        assert (x - column * tile, y - row * tile) == pytest.approx(next(iter(drawing.boxes.values()))[:2])


def test_ties_are_drawn_as_one_arrow_per_tied_move():
    apartment = load_apartment(APARTMENTS / "seven_rooms.yaml")
    drawing = read_drawing(exact_svg(apartment), apartment)
    from_living_room = sorted(b for a, b, _, _ in drawing.moves if a == "living room")
    assert from_living_room == ["bedroom", "study"]  # equally short ways to the children's room


def test_names_are_escaped_and_read_back_as_written():
    text = (
        "rooms: ['<hall> & \"co\"', \"kid's room\", 'a]]>b']\n"
        "doors: [['<hall> & \"co\"', \"kid's room\"], [\"kid's room\", 'a]]>b']]\ndusty: ['a]]>b']\n"
    )
    apartment = parse_apartment(text, source="odd.yaml")
    svg = exact_svg(apartment)
    assert "<hall>" not in svg and "&lt;hall&gt; &amp; &quot;co&quot;" in svg
    drawing = read_drawing(svg, apartment)
    assert set(drawing.boxes) == {'<hall> & "co"', "kid's room", "a]]>b"}
    dot = scene_dot(build_scene(apartment, solve(apartment).policy, "the exact solution"))
    assert '"<hall> & \\"co\\""' in dot


def test_the_seven_room_svg_and_dot(snapshot):
    apartment = load_apartment(APARTMENTS / "seven_rooms.yaml")
    policy = solve(apartment).policy
    scene = build_scene(apartment, policy, "the exact solution")
    svg, dot = scene_svg(scene), scene_dot(scene, "seven_rooms")
    # What the snapshot must hold, whatever it is: every room once, the dusty one marked, every door,
    # and the best moves of the exact solution as arrows, in both formats.
    rooms = apartment.rooms
    drawing = read_drawing(svg, apartment)
    assert set(drawing.boxes) == set(rooms) and drawing.dusty == {rooms[i] for i in apartment.dusty}
    assert drawing.doors == {frozenset((rooms[a], rooms[b])) for a, b in apartment.doors}
    best = {(rooms[a], rooms[b]) for a in range(len(rooms)) if a not in apartment.dusty for b in policy.best_moves(a)}
    assert {(start, end) for start, end, _, _ in drawing.moves} == best
    assert re.findall(r'^  "(.*)" \[label="', dot, re.M) == list(rooms)
    assert set(re.findall(r'^  "(.*)" -> "(.*)" \[class=move\];$', dot, re.M)) == best
    assert {"svg": svg, "dot": dot} == snapshot


def test_the_same_command_writes_the_same_bytes(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    runner.invoke(app, ["train", path])
    outputs = []
    for _ in range(2):
        for suffix in ("svg", "dot"):
            result = runner.invoke(app, ["draw", path, "--out", f"plan.{suffix}"])
            assert result.exit_code == 0, result.stderr
        outputs.append(((workdir / "plan.svg").read_bytes(), (workdir / "plan.dot").read_bytes()))
    assert outputs[0] == outputs[1]


def test_the_default_out_is_the_apartment_stem_in_the_current_directory(runner, workdir):
    path = copy_apartment(workdir, "five_rooms")
    result = runner.invoke(app, ["draw", path])
    assert result.exit_code == 0, result.stderr
    assert result.stdout == ""
    assert result.stderr == (
        "dusty draw: drew apartments/five_rooms.yaml with the values of the exact solution (no saved policy) "
        "to five_rooms.svg\n"
    )
    read_drawing((workdir / "five_rooms.svg").read_text(encoding="utf-8"), load_apartment(path))


def test_exact_draws_the_exact_values_even_with_a_saved_policy(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    runner.invoke(app, ["train", path, "--episodes", "3"])
    saved = runner.invoke(app, ["draw", path, "--out", "saved.svg"])
    exact = runner.invoke(app, ["draw", path, "--exact", "--out", "exact.svg"])
    assert "values of the saved policy .dusty/policy.json" in saved.stderr
    assert (
        exact.stderr
        == "dusty draw: drew apartments/seven_rooms.yaml with the values of the exact solution to exact.svg\n"
    )
    assert (workdir / "exact.svg").read_bytes() == exact_svg(load_apartment(path)).encode("utf-8")
    assert (workdir / "saved.svg").read_bytes() != (workdir / "exact.svg").read_bytes()


def test_a_saved_policy_of_another_apartment_is_not_drawn_by_default(runner, workdir):
    five, seven = copy_apartment(workdir, "five_rooms"), copy_apartment(workdir, "seven_rooms")
    runner.invoke(app, ["train", five])
    result = runner.invoke(app, ["draw", seven, "--out", "seven.svg"])
    assert result.exit_code == 0
    assert result.stderr == (
        "dusty draw: drew apartments/seven_rooms.yaml with the values of the exact solution "
        "(the saved policy is of Five-room test apartment) to seven.svg\n"
    )


def test_a_policy_belongs_to_the_same_file_even_when_it_was_changed_since_and_says_so(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    runner.invoke(app, ["train", path, "--out", "p.json"])
    with open(workdir / path, "a", encoding="utf-8") as handle:
        handle.write("# edited\n")
    result = runner.invoke(app, ["draw", path, "--policy", "p.json", "--out", "d.svg"])
    assert result.exit_code == 0
    assert result.stderr == (
        f"dusty: warning: the policy is stale: {path} changed since training; retrain with 'dusty train {path}'\n"
        f"dusty draw: drew {path} with the values of the saved policy p.json to d.svg\n"
    )


def test_a_policy_belongs_to_a_copy_with_the_same_contents(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    runner.invoke(app, ["train", path, "--out", "p.json"])
    shutil.copy(workdir / path, workdir / "copy.yaml")
    result = runner.invoke(app, ["draw", "copy.yaml", "--policy", "p.json", "--out", "copy.svg"])
    assert result.exit_code == 0, result.stderr
    assert "values of the saved policy p.json" in result.stderr


def test_help_ends_with_examples(runner):
    result = runner.invoke(app, ["draw", "--help"])
    assert result.exit_code == 0
    examples = result.stdout.rsplit("Examples:", 1)[1].strip().splitlines()
    assert len(examples) == 4 and all(line.strip().startswith("dusty draw ") for line in examples)


# ----------------------------------------------------------------------------
# The README's pictures


def readme_pictures(workdir: Path, runner) -> dict[str, bytes]:
    """Draw the README's pictures as docs/drawings.md says they are made."""
    shutil.copy(APARTMENTS / "seven_rooms.yaml", workdir / "seven_rooms.yaml")
    grid_file = workdir / "grid_6x5.yaml"
    grid_file.write_text(grid(6, 5, seed=4), encoding="utf-8")
    made = {}
    for source, out in (("seven_rooms.yaml", "seven_rooms.svg"), ("grid_6x5.yaml", "grid_heatmap.svg")):
        result = runner.invoke(app, ["draw", source, "--exact", "--out", out])
        assert result.exit_code == 0, result.stderr
        made[out] = (workdir / out).read_bytes()
    return made


def test_the_readme_pictures_are_what_dusty_draws_today(runner, workdir):
    made = readme_pictures(workdir, runner)
    for name, data in made.items():
        committed = DOCS / name
        assert committed.exists(), f"docs/{name} is missing; redraw it with the commands in docs/drawings.md"
        assert committed.read_bytes() == data, (
            f"docs/{name} is not what dusty draws today; redraw it (docs/drawings.md)"
        )
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "(docs/seven_rooms.svg)" in readme and "(docs/grid_heatmap.svg)" in readme
    drawings = (DOCS / "drawings.md").read_text(encoding="utf-8")
    assert "dusty generate grid 6 5 --seed 4 --out grid_6x5.yaml" in drawings


def test_a_copy_with_the_same_contents_is_not_stale_when_the_original_changed(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    runner.invoke(app, ["train", path, "--out", "p.json"])
    shutil.copy(workdir / path, workdir / "copy.yaml")
    with open(workdir / path, "a", encoding="utf-8") as handle:
        handle.write("# edited\n")
    result = runner.invoke(app, ["draw", "copy.yaml", "--policy", "p.json", "--out", "copy.svg"])
    assert result.stderr == "dusty draw: drew copy.yaml with the values of the saved policy p.json to copy.svg\n"


def test_a_policy_belongs_to_its_file_by_the_absolute_path_it_records(runner, workdir, monkeypatch):
    path = copy_apartment(workdir, "seven_rooms")
    runner.invoke(app, ["train", path, "--out", "p.json"])
    with open(workdir / path, "a", encoding="utf-8") as handle:
        handle.write("# edited\n")
    (workdir / "elsewhere").mkdir()
    monkeypatch.chdir(workdir / "elsewhere")  # the path as typed no longer names the file from here
    result = runner.invoke(app, ["draw", str(workdir / path), "--policy", "../p.json", "--out", "d.svg"])
    assert result.exit_code == 0, result.stderr
    assert "the values of the saved policy ../p.json" in result.stderr and "is stale" in result.stderr
