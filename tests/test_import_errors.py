"""dusty import refuses bad maps and bad flags with one line each (the messages of docs/errors.md#maps).

Each map here is made in the test, small; the 10⁸-pixel images are headers (and a PNG of a
hundred kilobytes) that must be refused before any pixel is decoded, with bounded memory.
"""

from __future__ import annotations

import io
import json
import subprocess
import sys

import pytest

pytest.importorskip("scipy")
pytest.importorskip("skimage")

from conftest import ROOT

from dusty_cli.cli import app


def valetudo(layers: list[dict], size: int = 5) -> str:
    return json.dumps({"__class": "ValetudoMap", "pixelSize": size, "layers": layers})


def floor(runs: list[int], kind: str = "floor", **meta) -> dict:
    return {"type": kind, "metaData": meta, "compressedPixels": runs}


def pgm(width: int, height: int, body: bytes) -> bytes:
    return f"P5\n{width} {height}\n255\n".encode() + body


ROS = "image: {image}\nresolution: {resolution}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"

BAD_MAPS = [
    (
        "not-json",
        "flat.json",
        b'{"layers": [',
        "flat.json:1:13: not valid JSON (Expecting value); export the map from Valetudo again",
    ),
    (
        "json-not-valetudo",
        "flat.json",
        b'{"a": 1}',
        "flat.json: JSON, but not a Valetudo map: it needs 'layers' and 'pixelSize'",
    ),
    (
        "no-free-space",
        "flat.json",
        valetudo([floor([1, 1, 3], "wall")]).encode(),
        "flat.json: the map has no free space (no floor or segment pixels); it needs a floor or segment layer",
    ),
    (
        "bad-runs",
        "flat.json",
        valetudo([floor([1, 1])]).encode(),
        "flat.json: layer 1: 'compressedPixels' must be a flat list of whole numbers in groups of 3",
    ),
    (
        "negative-run",
        "flat.json",
        valetudo([floor([1, 1, 0])]).encode(),
        "flat.json: layer 1: its pixels must be runs x, y, count of whole numbers (x, y >= 0, count >= 1)",
    ),
    (
        "absurd-pixel-size",
        "flat.json",
        valetudo([floor([1, 1, 3])], size=0).encode(),
        "flat.json: 'pixelSize' must be a positive number of centimetres, not 0",
    ),
    (
        "huge-valetudo",
        "flat.json",
        valetudo([floor([1, 1, 9_000_000])]).encode(),
        "flat.json: the map is 9,000,002 x 3 pixels, more than the 16,777,216 dusty reads; crop it to the home or give "
        "it at a coarser resolution",
    ),
    (
        "overlapping-runs",
        "flat.json",
        valetudo([floor([1, 1, 3] * 10)]).encode(),
        "flat.json: layer 1 has more pixels than its map holds (its runs overlap)",
    ),
    (
        "not-an-image",
        "plan.png",
        b"\x89PNG\r\n\x1a\nrubbish",
        "plan.png: not a readable image (no image format dusty reads); give a PNG or PGM",
    ),
    (
        "pgm-cut-short",
        "plan.pgm",
        pgm(4, 4, b"\xff" * 5),
        "plan.pgm: not a readable image (the PGM is cut short: 5 of 16 bytes of pixels); save it again",
    ),
    (
        "black-image",
        "plan.pgm",
        pgm(3, 3, bytes(9)),
        "plan.pgm: the map has no free space (no pixel is floor); floor must be light (grey above 205 of 255), walls dark",
    ),
    (
        "huge-pgm",
        "plan.pgm",
        pgm(10_000, 10_000, bytes(3)),
        "plan.pgm: the map is 10,000 x 10,000 pixels, more than the 16,777,216 dusty reads; crop it to the home or give "
        "it at a coarser resolution",
    ),
    (
        "not-a-map",
        "notes.txt",
        b"hello world\n",
        "notes.txt: not a map dusty reads; give a Valetudo map (JSON), a ROS map (YAML naming its image) or a "
        "floor-plan image (PNG or PGM)",
    ),
    ("empty", "flat.json", b"", "flat.json: the map file is empty"),
    (
        "yaml-missing-image",
        "map.yaml",
        ROS.format(image="gone.pgm", resolution=0.05).encode(),
        "map.yaml: its image 'gone.pgm' cannot be read (no such file); it is found beside the YAML file",
    ),
    (
        "yaml-absurd-resolution",
        "map.yaml",
        ROS.format(image="map.pgm", resolution=0).encode(),
        "map.yaml: a resolution of 0 m per pixel is not a map's; give metres per pixel between 0.001 and 10",
    ),
    (
        "yaml-huge-resolution",
        "map.yaml",
        ROS.format(image="map.pgm", resolution=1e6).encode(),
        "map.yaml: a resolution of 1e+06 m per pixel is not a map's; give metres per pixel between 0.001 and 10",
    ),
]


@pytest.mark.parametrize(("name", "file", "content", "message"), BAD_MAPS, ids=[case[0] for case in BAD_MAPS])
def test_each_bad_map_has_its_exact_message(runner, workdir, name, file, content, message):
    (workdir / file).write_bytes(content)
    result = runner.invoke(app, ["import", file, "--dust", "kitchen", "--out", "flat.yaml"])
    assert (result.exit_code, result.stdout, result.stderr) == (1, "", f"dusty: error: {message}\n")
    assert not (workdir / "flat.yaml").exists()


def test_the_messages_are_in_errors_md():
    text = " ".join((ROOT / "docs" / "errors.md").read_text(encoding="utf-8").split())
    for *_, message in BAD_MAPS:
        assert message.split(": ", 1)[1] in text, message
    for _, message in FLAGS:
        assert message.split("plan.pgm: ", 1)[-1] in text, message


def tiny_floor(workdir) -> str:
    (workdir / "plan.pgm").write_bytes(pgm(40, 20, b"\xff" * 800))
    return "plan.pgm"


FLAGS = [
    (["--dust", "kitchn"], "--dust names an unknown room 'kitchn'; the rooms are 'room 1'"),
    ([], "say where the dust is with --dust ROOM or --dust-at X,Y; the rooms are 'room 1'"),
    (
        ["--dust-at", "5,5"],
        "--dust-at 5,5 (metres from the image's top-left corner, y downward) is on no room's floor; the rooms are 'room 1'",
    ),
    (["--dust-at", "1,a"], "--dust-at '1,a': give X,Y, two numbers separated by a comma (the map's own coordinates)"),
    (["--dust", "room 1", "--door-width", "0"], "--door-width must be a number of metres in (0, 10], not 0"),
    (["--dust", "room 1", "--resolution", "0"], "--resolution must be metres per pixel between 0.001 and 10, not 0"),
    (["--dust", "room 1", "--cells", "-1"], "--cells must be a size in metres in (0, 100], not -1"),
    (["--dust", "room 1", "--rooms", "--cells", "0.25"], "give either --rooms or --cells SIZE, not both"),
    (
        ["--dust", "room 1", "--resolution", "0.05", "--cells", "0.01"],
        "plan.pgm: cells of 0.01 m are smaller than the map's pixels (0.05 m) or larger than 100 m; give --cells at "
        "least the pixel size",
    ),
]


@pytest.mark.parametrize(("flags", "message"), FLAGS, ids=[" ".join(f) or "no dust" for f, _ in FLAGS])
def test_bad_flags_have_their_exact_message(runner, workdir, flags, message):
    result = runner.invoke(app, ["import", tiny_floor(workdir), *flags])
    code = 1 if message.startswith("plan.pgm") else 2
    assert (result.exit_code, result.stdout, result.stderr) == (code, "", f"dusty: error: {message}\n")


def test_resolution_is_refused_for_a_map_that_gives_its_own(runner, workdir):
    (workdir / "map.pgm").write_bytes(pgm(4, 4, b"\xfe" * 16))
    (workdir / "map.yaml").write_text(ROS.format(image="map.pgm", resolution=0.05))
    result = runner.invoke(app, ["import", "map.yaml", "--dust", "room 1", "--resolution", "0.1"])
    assert (result.exit_code, result.stderr) == (
        2,
        "dusty: error: --resolution is for plain images; map.yaml gives its own pixel size (0.05 m)\n",
    )


def test_a_map_that_is_the_out_file_is_refused(runner, workdir):
    tiny_floor(workdir)
    result = runner.invoke(app, ["import", "plan.pgm", "--dust", "room 1", "--out", "plan.pgm"])
    assert (result.exit_code, result.stderr) == (
        2,
        "dusty: error: --out plan.pgm: is the map file itself; choose another name for the apartment\n",
    )
    assert (workdir / "plan.pgm").read_bytes().startswith(b"P5")


@pytest.mark.parametrize(
    ("out", "message"),
    [
        ("", "--out is empty; give a file name"),
        ("flat.yaml/", "--out flat.yaml/: ends in '/', which names a folder; give a file name (without the '/')"),
    ],
)
def test_an_out_that_names_no_file_is_refused_before_reading_the_map(runner, workdir, out, message):
    tiny_floor(workdir)
    result = runner.invoke(app, ["import", "plan.pgm", "--dust", "room 1", "--out", out])
    assert (result.exit_code, result.stderr) == (2, f"dusty: error: {message}\n")
    assert sorted(p.name for p in workdir.iterdir()) == ["plan.pgm"]


def test_out_dash_prints_the_file_as_without_out(runner, workdir):
    tiny_floor(workdir)
    printed = runner.invoke(app, ["import", "plan.pgm", "--dust", "room 1"])
    dashed = runner.invoke(app, ["import", "plan.pgm", "--dust", "room 1", "--out", "-"])
    assert dashed.exit_code == 0 and dashed.stdout == printed.stdout and "\nrooms:\n" in dashed.stdout
    assert sorted(p.name for p in workdir.iterdir()) == ["plan.pgm"]


def test_a_huge_png_is_refused_from_its_header_with_bounded_memory(tmp_path):
    Image = pytest.importorskip("PIL.Image")
    out = io.BytesIO()
    Image.new("L", (10_000, 10_000), 255).save(out, "PNG")  # 10⁸ pixels in about 100 kB
    (tmp_path / "huge.png").write_bytes(out.getvalue())
    script = (  # VmHWM: the peak of this process alone (ru_maxrss would keep the parent's across exec)
        "import sys\n"
        "from dusty_cli.maps.source import read_map\n"
        "from dusty_cli.maps.needs import MapError\n"
        "try:\n    read_map(sys.argv[1])\nexcept MapError as error:\n    print(error)\n"
        "print(next(int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmHWM')) // 1024)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script, str(tmp_path / "huge.png")], capture_output=True, text=True, check=True, cwd=ROOT
    )
    message, peak = done.stdout.splitlines()
    assert message.endswith(
        "the map is 10,000 x 10,000 pixels, more than the 16,777,216 dusty reads; crop it to the "
        "home or give it at a coarser resolution"
    )
    assert int(peak) < 250  # MiB: the pixels were never decoded


def _without(monkeypatch, *packages: str) -> None:
    """Importing any of ``packages`` (or their modules) now raises ImportError, as without the extra."""
    for name in [*packages, *(n for n in sys.modules if n.split(".")[0] in packages)]:
        monkeypatch.setitem(sys.modules, name, None)


EXTRA = "install it with pip install 'dusty[maps]'"


def test_without_the_maps_extra_import_and_draw_say_how_to_install_it(runner, workdir, monkeypatch):
    (workdir / "plan.pgm").write_bytes(pgm(40, 20, bytes([254]) * 800))
    assert runner.invoke(app, ["import", "plan.pgm", "--dust", "room 1", "--out", "flat.yaml"]).exit_code == 0
    with monkeypatch.context() as patch:
        _without(patch, "scipy", "skimage")
        result = runner.invoke(app, ["import", "plan.pgm", "--dust", "room 1", "--out", "again.yaml"])
        assert (result.exit_code, result.stderr) == (1, f"dusty: error: reading a map needs the maps extra; {EXTRA}\n")
        drawn = runner.invoke(app, ["draw", "flat.yaml", "--exact", "--out", "flat.svg"])
        assert (drawn.exit_code, drawn.stderr) == (1, f"dusty: error: reading a map needs the maps extra; {EXTRA}\n")
    assert not (workdir / "again.yaml").exists() and not (workdir / "flat.svg").exists()


def test_a_png_map_without_pillow_says_how_to_install_it(runner, workdir, monkeypatch):
    (workdir / "plan.png").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(64))
    _without(monkeypatch, "PIL")
    result = runner.invoke(app, ["import", "plan.png", "--dust", "room 1"])
    assert (result.exit_code, result.stderr) == (1, f"dusty: error: reading a PNG map needs the maps extra; {EXTRA}\n")
