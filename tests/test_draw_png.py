"""PNG drawings and RGB pixels (the png extra): they render, carry the drawing, and repeat byte for byte."""

from __future__ import annotations

import pytest

pytest.importorskip("matplotlib")

import numpy as np
from conftest import APARTMENTS, copy_apartment
from plans import grid

from dusty_cli.cli import app
from dusty_cli.drawing.chart import curve_svg
from dusty_cli.drawing.png import render_rgb
from dusty_cli.drawing.svg import scene_svg
from dusty_cli.model.apartment import load_apartment, parse_apartment
from dusty_cli.run import solve
from dusty_cli.run.scene import MOVE, build_scene


def scene_of(apartment):
    return build_scene(apartment, solve(apartment).policy, "the exact solution")


def test_rgb_pixels_have_the_drawing_s_size_and_its_colours():
    scene = scene_of(load_apartment(APARTMENTS / "seven_rooms.yaml"))
    pixels = render_rgb(scene)
    assert pixels.dtype == np.uint8 and pixels.shape == (round(scene.height), round(scene.width), 3)
    red = np.array([int(MOVE[i : i + 2], 16) for i in (1, 3, 5)])
    assert (np.abs(pixels.astype(int) - red).sum(axis=2) < 40).sum() > 200  # the arrows are there
    assert (pixels == 255).all(axis=2).mean() > 0.3  # a white page around the rooms
    room = scene.rooms[0]
    middle = pixels[round(room.y + 4), round(room.x + 4)]  # inside the first box, away from its text
    assert np.abs(middle.astype(int) - [int(room.fill[i : i + 2], 16) for i in (1, 3, 5)]).max() <= 2


def test_svg_text_and_the_scene_give_the_same_pixels():
    scene = scene_of(parse_apartment(grid(4, 4)))
    assert np.array_equal(render_rgb(scene), render_rgb(scene_svg(scene)))


def test_png_bytes_repeat_and_start_like_a_png(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    for name in ("a.png", "b.png"):
        result = runner.invoke(app, ["draw", path, "--out", name])
        assert result.exit_code == 0, result.stderr
    data = (workdir / "a.png").read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n") and data == (workdir / "b.png").read_bytes()


def test_names_beyond_ascii_render_without_system_fonts():
    scene = scene_of(parse_apartment("rooms: [Küche, Спальня]\ndoors: [[Küche, Спальня]]\ndusty: [Küche]\n"))
    assert render_rgb(scene).shape[2] == 3  # matplotlib's own DejaVu Sans has the glyphs


def test_the_learning_curve_renders_too():
    pixels = render_rgb(curve_svg([[(100, 0.5), (200, 0.01)], [(100, 0.2), (200, 0.001)]], "two runs"))
    assert pixels.shape == (420, 720, 3)


def test_a_glyph_the_font_lacks_gives_no_warning_on_stderr(runner, workdir):
    (workdir / "flat.yaml").write_text("rooms: [書斎, hall]\ndoors: [[書斎, hall]]\ndusty: [書斎]\n", encoding="utf-8")
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = runner.invoke(app, ["draw", "flat.yaml", "--out", "flat.png"])
    assert [str(w.message) for w in caught] == []  # matplotlib would warn of the missing glyphs
    assert result.exit_code == 0
    assert result.stderr == (
        "dusty draw: drew flat.yaml with the values of the exact solution (no saved policy) to flat.png\n"
    )
