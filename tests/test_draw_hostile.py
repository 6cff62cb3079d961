"""Drawings under hostile input (issue 22): bounded memory and time, odd positions, odd names, stale policies.

The memory cases run in a subprocess under ``resource.setrlimit(RLIMIT_AS, ...)``, so that a
regression fails with a MemoryError instead of swapping the machine.
"""

from __future__ import annotations

import dataclasses
import os
import re
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest
from conftest import ROOT
from svgcheck import read_drawing

from dusty_cli.cli import app
from dusty_cli.drawing.dot import scene_dot
from dusty_cli.drawing.svg import scene_svg
from dusty_cli.model.apartment import Apartment, parse_apartment
from dusty_cli.model.layout import closest_apart, fit_scale, place
from dusty_cli.run import solve
from dusty_cli.run.bends import BEND_LINES_UP_TO, BoxIndex, bends
from dusty_cli.run.scene import build_scene

try:
    import matplotlib  # noqa: F401

    HAS_PNG = True
except ImportError:
    HAS_PNG = False
needs_png = pytest.mark.skipif(not HAS_PNG, reason="needs the png extra (matplotlib)")

if sys.platform == "win32":  # pragma: no cover - resource is POSIX only
    pytest.skip("memory caps need the resource module", allow_module_level=True)


def run_capped(code: str, megabytes: int) -> subprocess.CompletedProcess[str]:
    """Run ``code`` in a new Python whose address space is capped at ``megabytes``."""
    prelude = f"import resource\nresource.setrlimit(resource.RLIMIT_AS, ({megabytes} << 20, {megabytes} << 20))\n"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code)],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
        check=False,
    )


def three_rooms(positions: str) -> str:
    return f"rooms: [a, b, c]\ndoors: [[a, b], [b, c]]\ndusty: [c]\npositions: {positions}\n"


def placed(points: list[tuple[float, float]]) -> Apartment:
    """Three rooms at these points, whether or not the loader would take them (the drawing must cope)."""
    plain = parse_apartment("rooms: [a, b, c]\ndoors: [[a, b], [b, c]]\ndusty: [c]\n", source="odd.yaml")
    return dataclasses.replace(plain, positions=tuple(points))


# ----------------------------------------------------------------------------
# Bounded memory and time


def test_closest_pair_of_many_points_takes_linear_memory():
    # x = 0, 1, 2, ... and y alternating 0 and 10^6: every point shares its square with all the others
    # under a first guess from x order, which compared 100,000 points all against all (74.5 GiB).
    result = run_capped(
        """
        import numpy as np
        from dusty_cli.model.layout import fit_scale
        n = 100_000
        points = np.stack([np.arange(n, dtype=float), (np.arange(n) % 2) * 1e6], axis=1)
        points[12_345, 0] += 0.25  # now 1.75 from 12,347 (the same y): the closest pair
        print(fit_scale(points, 1.0, 1.0))
        """,
        megabytes=1024,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert float(result.stdout) == pytest.approx(1 / 1.75)


@pytest.mark.parametrize("seed", range(6))
def test_the_closest_pair_is_the_one_all_against_all_finds(seed):
    random = np.random.default_rng(seed)
    n = int(random.integers(2, 400))
    points = np.round(random.normal(size=(n, 2)) * random.choice([1.0, 100.0]), int(random.integers(0, 3)))
    points = np.unique(points, axis=0)
    scaled = points / np.array([3.0, 1.0])  # in cells of 3 x 1, as drawn
    apart = np.abs(scaled[:, None, :] - scaled[None, :, :]).max(axis=2)
    apart[np.arange(len(points)), np.arange(len(points))] = np.inf
    assert closest_apart(points, 3.0, 1.0) == apart.min()


@needs_png
def test_a_png_of_rooms_far_apart_is_at_most_8000_pixels_a_side(workdir):
    # 230 cells apart: the drawing is 39,883 x 39,866 pixels, a 6.3 GB picture at full size.
    (workdir / "far.yaml").write_text(three_rooms("{a: [0, 0], b: [1, 0], c: [230, 230]}"), encoding="utf-8")
    result = run_capped(
        f"""
        import struct
        from dusty_cli.drawing.png import render_png, render_rgb
        from dusty_cli.model.apartment import load_apartment
        from dusty_cli.run import solve
        from dusty_cli.run.scene import build_scene
        apartment = load_apartment({str(workdir / "far.yaml")!r})
        scene = build_scene(apartment, solve(apartment).policy, "the exact solution")
        assert scene.width > 30_000 and scene.height > 30_000, (scene.width, scene.height)
        png = render_png(scene)
        print(*struct.unpack(">II", png[16:24]))
        print(*render_rgb(scene).shape)  # Gym's rgb_array frames
        """,
        megabytes=1536,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    (width, height), (rows, columns, depth) = (map(int, line.split()) for line in result.stdout.splitlines())
    assert max(width, height) == 8000 and min(width, height) > 7900
    assert max(rows, columns) == 8000 and depth == 3


def test_lines_are_not_bent_past_the_documented_number_of_lines():
    boxes = [(float(x * 150), float(y * 90), 96.0, 42.0) for y in range(15) for x in range(10)]
    page = (0.0, 0.0, 1500.0, 1350.0)
    crossing = [(0, 9)]  # along the top row: crosses eight boxes, so it is bent
    assert bends(boxes, crossing, page)
    many = crossing + [(a, b) for a in range(150) for b in range(a + 1, 150)][: BEND_LINES_UP_TO + 1]
    assert bends(boxes, many, page) == {}


def test_a_line_is_tested_only_against_the_boxes_near_it():
    boxes = [(float(x * 150), float(y * 90), 96.0, 42.0) for y in range(60) for x in range(60)]
    index = BoxIndex(boxes)
    short = index.near([(48.0, 21.0), (198.0, 21.0)])  # from box 0 to box 1
    assert {0, 1} <= set(short.tolist()) and len(short) <= 25
    rects = np.asarray(boxes)
    line = [(48.0 + 30 * t, 21.0 + 40 * t) for t in range(40)]  # a long diagonal polyline
    near = set(index.near(line).tolist())
    assert len(near) < len(boxes) / 5
    for x, y in line:  # every box within the margin of a corner of the line is among them
        close = np.flatnonzero(
            (rects[:, 0] - 3 <= x)
            & (x <= rects[:, 0] + rects[:, 2] + 3)
            & (rects[:, 1] - 3 <= y)
            & (y <= rects[:, 1] + rects[:, 3] + 3)
        )
        assert set(close.tolist()) <= near


# ----------------------------------------------------------------------------
# Positions from 5e-324 to 1e308

ODD_POSITIONS = {
    "subnormal": [(0, 0), (5e-324, 0), (1, 0)],
    "huge": [(-1e308, -1e308), (1e308, 1e308), (0, 1e308)],
    "huge and tiny": [(-1.7e308, 0), (1.7e308, 0), (0, 5e-324)],
    "all tiny": [(0, 0), (1e-320, 0), (2e-320, 1e-320)],
}


@pytest.mark.parametrize("positions", ODD_POSITIONS.values(), ids=ODD_POSITIONS.keys())
def test_odd_positions_draw_in_every_format_without_a_warning(positions):
    apartment = placed(positions)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's RuntimeWarnings (overflow, division by zero) included
        scene = build_scene(apartment, solve(apartment).policy, "the exact solution")
        drawing = read_drawing(scene_svg(scene), apartment)  # boxes apart, moves from box to box
        dot = scene_dot(scene)
        if HAS_PNG:
            from dusty_cli.drawing.png import render_png

            assert render_png(scene).startswith(b"\x89PNG")
    assert len(drawing.boxes) == 3 and scene.width < 2000 and scene.height < 2000
    assert "nan" not in dot and "inf" not in dot


def test_place_keeps_the_order_of_positions_too_close_for_floats():
    centres = place(np.array([[0.0, 0.0], [5e-324, 0.0], [1.0, 0.0]]), 150.0, 90.0)
    assert np.all(np.isfinite(centres)) and len({tuple(c) for c in centres.tolist()}) == 3
    assert centres[2, 0] > max(centres[0, 0], centres[1, 0])  # c stays right of a and b
    assert fit_scale(np.array([[0.0, 0.0], [5e-324, 0.0]]), 150.0, 90.0) == np.inf


@needs_png
def test_gym_frames_of_odd_positions_come_without_a_warning():
    gymnasium = pytest.importorskip("gymnasium")
    from dusty_cli.gym import ApartmentEnv

    for positions in ODD_POSITIONS.values():
        env = ApartmentEnv(placed(positions), render_mode="rgb_array")
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            env.reset(seed=0)
            frame = env.render()
        assert isinstance(frame, np.ndarray) and frame.ndim == 3
    assert gymnasium


# ----------------------------------------------------------------------------
# Names drawn as written


def dot_label(dot: str, node: str) -> list[str]:
    """The lines of a node's label as Graphviz reads them: ``\\\\`` a backslash, ``\\n`` a line break."""
    match = re.search(rf'^  "{re.escape(node)}" \[label="((?:[^"\\]|\\.)*)"', dot, flags=re.M)
    assert match, dot
    text = re.sub(r"\\(.)", lambda m: {"n": "\n", "\\": "\\", '"': '"'}.get(m.group(1), m.group(0)), match.group(1))
    return text.split("\n")


def test_a_backslash_n_in_a_name_stays_a_backslash_in_dot_labels():
    text = "rooms: ['a\\nb', 'c\\']\ndoors: [['a\\nb', 'c\\']]\ndusty: ['c\\']\n"
    apartment = parse_apartment(text, source="odd.yaml")
    assert apartment.rooms == ("a\\nb", "c\\")
    dot = scene_dot(build_scene(apartment, solve(apartment).policy, "the exact solution"))
    assert dot_label(dot, "a\\\\nb") == ["a\\nb", "1.00"]
    assert dot_label(dot, "c\\\\") == ["c\\", "0.95 · dusty"]


@needs_png
@pytest.mark.parametrize("name", ["$$", "$x^$", "Price $5 and $10"])
def test_names_with_dollars_draw_in_pngs(runner, workdir, name):
    (workdir / "money.yaml").write_text(f"rooms: ['{name}', b]\ndoors: [['{name}', b]]\ndusty: [b]\n", encoding="utf-8")
    result = runner.invoke(app, ["draw", "money.yaml", "--out", "money.png"])
    assert result.exit_code == 0, result.stderr
    assert (workdir / "money.png").read_bytes().startswith(b"\x89PNG")


def ink_columns(name: str) -> int:
    """How many pixel columns of the first room's label line hold ink, in the drawing of a room of this name."""
    from dusty_cli.drawing.png import render_rgb

    apartment = parse_apartment(f"rooms: ['{name}', b]\ndoors: [['{name}', b]]\ndusty: [b]\n")
    scene = build_scene(apartment, solve(apartment).policy, "x")
    room = scene.rooms[0]
    pixels = render_rgb(scene, scale=2.0).astype(int)
    top, bottom = round((room.y + 4) * 2), round((room.y + room.height / 2) * 2)
    band = pixels[top:bottom, round(room.x * 2) + 6 : round((room.x + room.width) * 2) - 6]
    return int((band.sum(axis=2) < 200).any(axis=0).sum())


@needs_png
def test_dollars_are_drawn_as_written_not_as_mathtext():
    # '$' and 'S' are about as wide in DejaVu Sans; mathtext would drop both dollars and set '5 and ' in italics.
    assert abs(ink_columns("Price $5 and $10") - ink_columns("Price S5 and S10")) <= 4


@needs_png
def test_gym_frames_draw_names_with_dollars():
    pytest.importorskip("gymnasium")
    from dusty_cli.gym import ApartmentEnv

    env = ApartmentEnv(
        parse_apartment("rooms: [$x^$, $$]\ndoors: [[$x^$, $$]]\ndusty: [$$]\n"), render_mode="rgb_array"
    )
    env.reset(seed=0)
    assert env.render().ndim == 3


# ----------------------------------------------------------------------------
# A stale policy


def test_a_stale_policy_has_no_arrow_through_a_door_that_is_gone(runner, workdir):
    path = workdir / "flat.yaml"
    path.write_text(
        "rooms: [a, b, c]\ndoors: [[a, b], [b, c], [a, c]]\ndusty: [c]\npositions: {a: [0, 0], b: [1, 0], c: [2, 0]}\n",
        encoding="utf-8",
    )
    trained = runner.invoke(app, ["train", "flat.yaml", "--out", "p.json", "--episodes", "300"])
    assert trained.exit_code == 0, trained.stderr
    before = runner.invoke(app, ["draw", "flat.yaml", "--policy", "p.json", "--out", "-"])
    assert 'data-from="a" data-to="c"' in before.stdout  # the way from a straight to the dust
    path.write_text(path.read_text(encoding="utf-8").replace(", [a, c]]", "]"), encoding="utf-8")
    result = runner.invoke(app, ["draw", "flat.yaml", "--policy", "p.json", "--out", "-"])
    assert result.exit_code == 0, result.stderr
    assert "is stale" in result.stderr
    drawing = read_drawing(result.stdout, parse_apartment(path.read_text(encoding="utf-8"), source="flat.yaml"))
    moves = {(a, b) for a, b, _, _ in drawing.moves}
    assert ("a", "c") not in moves  # the policy's best move from a, through the door taken out
    assert moves <= {("a", "b"), ("b", "a"), ("b", "c")}
