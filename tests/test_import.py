"""dusty import end to end: the command, --dust-at in each format's coordinates, names, cells, show, draw.

Small maps are made here (a Valetudo JSON, a ROS YAML with its PGM, plain images); the real maps of
``tests/maps`` (or ``DUSTY_MAPS``) are used where the test says so.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

pytest.importorskip("scipy")
pytest.importorskip("skimage")

from conftest import ROOT
from svgcheck import in_shape, read_drawing

from dusty_cli.cli import app
from dusty_cli.drawing.svg import scene_svg
from dusty_cli.model.apartment import load_apartment
from dusty_cli.run.importmap import import_map
from dusty_cli.text.importmap import import_json

MAPS = Path(os.environ.get("DUSTY_MAPS") or ROOT / "tests" / "maps")
Z10 = MAPS / "valetudo" / "z10_1056_paths.json"
needs_maps = pytest.mark.skipif(not Z10.is_file(), reason=f"no maps at {MAPS}")


def two_rooms(width: int = 80, height: int = 40, door: int = 16) -> list[list[bool]]:
    """Two rooms side by side (x < 40 and x > 40), a wall at x = 40 with a door of ``door`` pixels, walls around."""
    rows = []
    for y in range(height):
        row = []
        for x in range(width):
            edge = x in (0, width - 1) or y in (0, height - 1)
            wall = x == width // 2 and not (height // 2 - door // 2 <= y < height // 2 + door // 2)
            row.append(not edge and not wall)
        rows.append(row)
    return rows


def write_pgm(path: Path, free: list[list[bool]]) -> None:
    height, width = len(free), len(free[0])
    body = bytes(254 if cell else 0 for row in free for cell in row)
    path.write_bytes(f"P5\n{width} {height}\n255\n".encode() + body)


def write_valetudo(path: Path, segments: list[tuple[str | None, list[tuple[int, int, int]]]], x0: int = 100) -> None:
    layers = []
    for number, (name, runs) in enumerate(segments, start=1):
        meta = {"segmentId": str(number), "area": 25 * sum(r[2] for r in runs)}
        if name is not None:
            meta["name"] = name
        flat = [v for x, y, c in runs for v in (x + x0, y + x0, c)]
        layers.append({"type": "segment", "metaData": meta, "compressedPixels": flat})
    path.write_text(json.dumps({"__class": "ValetudoMap", "pixelSize": 5, "layers": layers}), encoding="utf-8")


def test_repeated_and_missing_names_get_the_documented_suffixes(tmp_path):
    block = lambda left: [(left, y, 10) for y in range(10)]  # noqa: E731  a 10 x 10 segment
    write_valetudo(
        tmp_path / "m.json",
        [("Flur", block(0)), (" Flur ", block(10)), (None, block(20)), ("", block(30)), ("Room 3", block(40))],
    )
    report = import_json(import_map(tmp_path / "m.json", dust=["flur 2"]))
    assert [r["name"] for r in report["rooms"]] == ["Flur", "Flur 2", "room 3", "room 4", "Room 3 2"]
    assert [r["dusty"] for r in report["rooms"]] == [False, True, False, False, False]
    # 10 pixel edges of 5 cm is 0.5 m, under the default door width; with --door-width 0.5 they are doors
    wide = import_json(import_map(tmp_path / "m.json", dust=["flur"], door_width=0.5))
    assert wide["rooms"][0]["doors"] == [{"to": "Flur 2", "width": 0.5}]
    assert report["rooms"][0]["doors"] == []


def test_dust_at_uses_each_format_s_own_coordinates(tmp_path):
    free = two_rooms()
    write_pgm(tmp_path / "plan.pgm", free)
    # a plain image: metres from the top-left corner, y downward; x = 0.3 m is column 6, in the left room
    left = import_json(import_map(tmp_path / "plan.pgm", dust_at=[(0.3, 0.5)]))
    right = import_json(import_map(tmp_path / "plan.pgm", dust_at=[(3.5, 0.5)]))
    assert [r["dusty"] for r in left["rooms"]] == [True, False]
    assert [r["dusty"] for r in right["rooms"]] == [False, True]
    # a ROS map: metres in the map frame from origin, y upward (row 0 is the top of the image)
    (tmp_path / "map.pgm").write_bytes((tmp_path / "plan.pgm").read_bytes())
    (tmp_path / "map.yaml").write_text(
        "image: map.pgm\nresolution: 0.05\norigin: [-1.0, -0.5, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    ros = import_json(import_map(tmp_path / "map.yaml", dust_at=[(-0.7, 0.98)]))  # column 6, row 40 - 1 - 29
    assert ros["map"]["format"] == "ros" and [r["dusty"] for r in ros["rooms"]] == [True, False]
    ros_right = import_json(import_map(tmp_path / "map.yaml", dust_at=[(2.5, 0.98)]))
    assert [r["dusty"] for r in ros_right["rooms"]] == [False, True]
    # Valetudo: centimetres, pixel x pixelSize, y downward
    write_valetudo(
        tmp_path / "v.json", [("A", [(0, y, 10) for y in range(20)]), ("B", [(10, y, 10) for y in range(20)])]
    )
    valetudo = import_json(import_map(tmp_path / "v.json", dust_at=[(5 * 115, 5 * 105)]))
    assert [r["dusty"] for r in valetudo["rooms"]] == [False, True]


def test_a_ros_map_is_read_with_y_upward_and_its_pixels_are_image_rows(tmp_path):
    free = [[False] * 12 for _ in range(8)]
    for y in range(1, 4):  # a room in the image's upper half only
        for x in range(1, 11):
            free[y][x] = True
    write_pgm(tmp_path / "map.pgm", free)
    (tmp_path / "map.yaml").write_text("image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\n")
    report = import_json(import_map(tmp_path / "map.yaml", dust_at=[(0.5, 0.6)]))  # 0.6 m up: row 8 - 1 - 6 = 1
    room = report["rooms"][0]
    assert room["dusty"] and room["pixels"] == [[1, y, 10] for y in range(1, 4)]
    with pytest.raises(Exception, match="is on no room's floor"):
        import_map(tmp_path / "map.yaml", dust_at=[(0.5, 0.1)])  # the lower half is wall


def test_an_image_s_grey_205_is_unknown_so_a_wall_as_map_saver_writes_it(tmp_path):
    # a map_saver PGM read as a plain image: 254 free, 205 unknown, 0 occupied
    rows = [[254] * 10 + [205] * 10 + [0] * 2 + [206] * 3 for _ in range(8)]
    (tmp_path / "saved.pgm").write_bytes(b"P5\n25 8\n255\n" + bytes(v for row in rows for v in row))
    report = import_json(import_map(tmp_path / "saved.pgm", dust=["room 1"]))
    assert [room["area"] for room in report["rooms"]] == [pytest.approx(8 * 10 * 0.05**2)]


def test_the_format_is_recognised_from_the_content_not_the_name(tmp_path):
    write_pgm(tmp_path / "plan.dat", two_rooms())
    write_valetudo(tmp_path / "map.txt", [("A", [(0, y, 10) for y in range(20)])])
    assert import_json(import_map(tmp_path / "plan.dat", dust=["room 1"]))["map"]["format"] == "image"
    assert import_json(import_map(tmp_path / "map.txt", dust=["a"]))["map"]["format"] == "valetudo"


def test_a_png_with_a_resolution_and_its_pixels_as_runs(tmp_path):
    Image = pytest.importorskip("PIL.Image")
    free = two_rooms()
    image = Image.new("L", (len(free[0]), len(free)))
    image.putdata([255 if cell else 0 for row in free for cell in row])
    image.save(tmp_path / "plan.png")
    report = import_json(import_map(tmp_path / "plan.png", dust=["room 2"], resolution=0.1))
    assert report["map"] == {
        "path": str(tmp_path / "plan.png"),
        "format": "image",
        "width": 80,
        "height": 40,
        "pixel_size": 0.1,
        "mode": "found",
        "door_width": 0.6,
        "cell_size": None,
        "dropped_pixels": 0,
    }
    pixels = {(x + k, y) for room in report["rooms"] for x, y, count in room["pixels"] for k in range(count)}
    assert pixels == {(x, y) for y, row in enumerate(free) for x, cell in enumerate(row) if cell}
    assert [r["name"] for r in report["rooms"]] == ["room 1", "room 2"]
    assert report["rooms"][0]["doors"] == [{"to": "room 2", "width": pytest.approx(1.6)}]
    assert sum(r["area"] for r in report["rooms"]) == pytest.approx(len(pixels) * 0.01)


def test_unreachable_pixels_are_dropped_and_counted_in_the_file(runner, workdir):
    free = two_rooms()
    for y in range(10, 15):  # a closed box of floor inside the right room: 9 pixels nobody reaches
        for x in range(50, 55):
            free[y][x] = (10 < y < 14) and (50 < x < 54)
    write_pgm(workdir / "plan.pgm", free)
    result = runner.invoke(app, ["import", "plan.pgm", "--dust", "room 1", "--out", "flat.yaml"])
    assert result.exit_code == 0, result.stderr
    assert (
        "9 pixels the robot cannot reach from the largest free area were dropped" in (workdir / "flat.yaml").read_text()
    )
    assert result.stdout.startswith("Imported plan.pgm (a floor-plan image, 0.05 m pixels): 2 rooms from rooms found")


def test_without_out_the_file_is_printed_and_with_json_and_out_both_happen(runner, workdir):
    write_pgm(workdir / "plan.pgm", two_rooms())
    printed = runner.invoke(app, ["import", "plan.pgm", "--dust", "room 1"])
    assert printed.exit_code == 0 and printed.stdout.startswith("# yaml-language-server: $schema=")
    assert "\nmap:\n  file: plan.pgm\n  mode: rooms\n  door_width: 0.6\n" in printed.stdout
    both = runner.invoke(app, ["import", "plan.pgm", "--dust", "room 1", "--out", "flat.yaml", "--json"])
    assert both.exit_code == 0 and json.loads(both.stdout)["apartment"] == "flat.yaml"
    assert (workdir / "flat.yaml").read_text() == printed.stdout
    again = runner.invoke(app, ["import", "plan.pgm", "--dust", "room 1"])
    assert again.stdout == printed.stdout  # same map, same bytes


def test_show_lists_each_room_s_area_in_square_metres(runner, workdir):
    write_pgm(workdir / "plan.pgm", two_rooms())
    assert runner.invoke(app, ["import", "plan.pgm", "--dust", "room 1", "--out", "flat.yaml"]).exit_code == 0
    shown = runner.invoke(app, ["show", "flat.yaml"])
    assert shown.exit_code == 0, shown.stderr
    lines = shown.stdout.splitlines()
    header = next(line for line in lines if " m² " in line)
    assert header.split() == ["#", "room", "dust", "m²", "x,", "y", "doors", "to"]
    rows = [line.split() for line in lines if line.strip().startswith(("0 ", "1 "))]
    report = import_json(import_map(workdir / "plan.pgm", dust=["room 1"]))
    assert rows[0][:4] == ["0", "room", "1", "dusty"] and rows[0][4] == f"{report['rooms'][0]['area']:.2f}"
    assert rows[1][:3] == ["1", "room", "2"] and rows[1][3] == f"{report['rooms'][1]['area']:.2f}"
    floor = 78 * 38 - 38 + 16  # inside the outer wall, less the wall between the rooms, plus its door
    assert float(rows[0][4]) + float(rows[1][3]) == pytest.approx(floor * 0.0025, abs=0.01)


def test_cells_are_a_grid_text_map_when_every_two_neighbours_are_joined_else_listed(runner, workdir):
    write_pgm(workdir / "plan.pgm", two_rooms())
    for size, out in (("0.05", "pixels.yaml"), ("0.25", "squares.yaml")):
        result = runner.invoke(app, ["import", "plan.pgm", "--cells", size, "--dust", "r2c3", "--out", out])
        assert result.exit_code == 0, result.stderr
    # at the pixel size every two floor pixels side by side touch: the file is the format's text map
    pixels = (workdir / "pixels.yaml").read_text(encoding="utf-8")
    assert "\ngrid: |\n" in pixels and "\nrooms:" not in pixels and "\ndoors:" not in pixels
    rows = pixels.split("\ngrid: |\n")[1].split("\n\n")[0].splitlines()
    assert rows[1] == "  .." + "D" + "." * 36 + "#" + "." * 38 and len(rows) == 38  # the wall at x = 40
    apartment = load_apartment(workdir / "pixels.yaml")
    assert len(apartment.rooms) == 78 * 38 - 38 + 16 and [apartment.rooms[d] for d in apartment.dusty] == ["r2c3"]
    # squares of 5 pixels end at the wall (x = 36..40 holds it): neighbours across it are not joined,
    # which a text map cannot say, so the file lists rooms and doors
    squares = (workdir / "squares.yaml").read_text(encoding="utf-8")
    assert "\ngrid:" not in squares and "\nrooms:\n" in squares and "which a grid text map cannot say" in squares
    apartment = load_apartment(workdir / "squares.yaml")
    doors = {frozenset((apartment.rooms[a], apartment.rooms[b])) for a, b in apartment.doors}
    assert frozenset(("r1c8", "r1c9")) not in doors and frozenset(("r4c8", "r4c9")) in doors  # the door: y 12..27


def test_cells_mode_is_drawn_as_the_heat_map(runner, workdir):
    write_pgm(workdir / "plan.pgm", two_rooms())
    result = runner.invoke(app, ["import", "plan.pgm", "--cells", "0.25", "--dust", "r1c1", "--out", "cells.yaml"])
    assert result.exit_code == 0, result.stderr
    apartment = load_apartment(workdir / "cells.yaml")
    # 4 m x 2 m at 5 cm, squares of 5 x 5 pixels from the first floor pixel (1, 1): the last column and row
    # hold 3 floor pixels of 5 before the outer wall (15 of 25, at least half), the corner 9 (dropped), and
    # the bottom square holding the wall between the rooms 4 x 3 = 12 (dropped)
    expected = {f"r{r}c{c}" for r in range(1, 9) for c in range(1, 17)} - {"r8c16", "r8c8"}
    assert set(apartment.rooms) == expected
    drawn = runner.invoke(app, ["draw", "cells.yaml", "--exact", "--out", "-"])
    assert drawn.exit_code == 0, drawn.stderr
    assert 'class="dusty-grid"' in drawn.stdout
    read_drawing(drawn.stdout, apartment)


# ----------------------------------------------------------------------------
# Drawing a real flat


@needs_maps
def test_the_drawing_of_a_real_flat_keeps_the_svg_conventions_and_follows_train(runner, workdir):
    assert runner.invoke(app, ["import", str(Z10), "--dust", "Küche", "--out", "flat.yaml"]).exit_code == 0
    trained = runner.invoke(app, ["train", "flat.yaml", "--episodes", "3000", "--json"])
    assert trained.exit_code == 0, trained.stderr
    following = json.loads(trained.stdout)["next"]
    drawn = runner.invoke(app, ["draw", "flat.yaml", "--out", "-"])
    assert drawn.exit_code == 0, drawn.stderr
    apartment = load_apartment(workdir / "flat.yaml")
    drawing = read_drawing(drawn.stdout, apartment)
    assert 'class="dusty-map"' in drawn.stdout
    moves = {(a, b) for a, b, _, _ in drawing.moves}
    expected = {
        (room, target) for room, target in following.items() if target is not None and room not in drawing.dusty
    }
    assert moves == expected
    for name, shape in drawing.shapes.items():  # one path per room, at most a few hundred points
        assert sum(len(ring) for ring in shape) <= 300, name
    walls = drawing.root.findall(".//{http://www.w3.org/2000/svg}g[@class='walls']/{http://www.w3.org/2000/svg}path")
    assert len(walls) == 1 and walls[0].get("fill") == "#37474f"
    # each room's label point (its centre) is inside its shape
    for element in drawing.root.iter("{http://www.w3.org/2000/svg}g"):
        if "room" in (element.get("class") or "").split():
            texts = element.findall("{http://www.w3.org/2000/svg}text")
            if texts:
                point = (float(texts[0].get("x")), float(texts[0].get("y")) + 2)
                assert in_shape(point, drawing.shapes[element.get("data-room")])
    # each arrow starts clear of its room's name and value (a narrow estimate of the text's extent)
    labels = {}
    for element in drawing.root.iter("{http://www.w3.org/2000/svg}g"):
        texts = element.findall("{http://www.w3.org/2000/svg}text")
        if "room" in (element.get("class") or "").split() and len(texts) == 2:
            (name, note), size = texts, float(texts[0].get("font-size"))
            half = max(len(name.text), len(note.text)) * size * 0.5 / 2
            top, bottom = float(name.get("y")) - 0.7 * size, float(note.get("y")) + 0.2 * size
            labels[element.get("data-room")] = (float(name.get("x")) - half, top, float(name.get("x")) + half, bottom)
    assert set(labels) == set(apartment.rooms)
    for source, _, (x, y), _ in drawing.moves:
        left, top, right, bottom = labels[source]
        assert not (left <= x <= right and top <= y <= bottom), source


@needs_maps
def test_the_png_of_a_real_flat_has_its_walls_rooms_and_arrows(workdir):
    pytest.importorskip("matplotlib")

    from dusty_cli.drawing.png import render_rgb
    from dusty_cli.run import picture

    import_map(Z10, dust=["Küche"], out=workdir / "flat.yaml")
    svg = scene_svg(picture.draw(workdir / "flat.yaml", exact=True).scene)
    pixels = render_rgb(svg)
    colours = {tuple(c) for c in pixels.reshape(-1, 3)[::97].tolist()}
    assert (0x37, 0x47, 0x4F) in colours  # walls
    assert (0xC6, 0x28, 0x28) in colours or any(r > 180 and g < 80 and b < 80 for r, g, b in colours)  # arrows
    assert len(colours) > 20
    assert pixels.shape[0] > 400 and pixels.shape[1] > 600


@needs_maps
def test_the_readme_s_real_flat_is_what_dusty_draws_today(workdir):
    import_map(Z10, dust=["Küche"], out=workdir / "flat.yaml")
    from dusty_cli.run import picture

    svg = scene_svg(picture.draw(workdir / "flat.yaml", exact=True).scene)
    assert svg == (ROOT / "docs" / "z10_flat.svg").read_text(encoding="utf-8")


@needs_maps
def test_a_renamed_room_is_still_drawn_from_its_position(workdir):
    import_map(Z10, dust=["Küche"], out=workdir / "flat.yaml")
    text = (workdir / "flat.yaml").read_text(encoding="utf-8").replace("Schlafzimmer", "bedroom")
    (workdir / "flat.yaml").write_text(text, encoding="utf-8")
    from dusty_cli.run import picture

    svg = scene_svg(picture.draw(workdir / "flat.yaml", exact=True).scene)
    assert 'data-room="bedroom"' in svg
