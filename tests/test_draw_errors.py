"""Every new bad input of drawing gets one exact line: positions in the file, --out, --policy, --plot, PNG."""

from __future__ import annotations

import shutil
import sys

import pytest
from conftest import APARTMENTS, copy_apartment

from dusty_cli.cli import app
from dusty_cli.errors import ApartmentError
from dusty_cli.model.apartment import parse_apartment

BASE = "rooms: [hallway, kitchen, bedroom]\ndoors:\n  - [hallway, kitchen]\n  - [hallway, bedroom]\ndusty: [kitchen]\n"

POSITION_CASES = [
    (
        "partial",
        "positions:\n  hallway: [0, 0]\n  kitchen: [1, 0]\n",
        "flat.yaml:6:1: 'positions' gives no position for 'bedroom'; list every room or remove 'positions'",
    ),
    (
        "partial-many",
        "positions: {hallway: [0, 0]}\n",
        "flat.yaml:6:1: 'positions' gives no position for 'kitchen', 'bedroom'; list every room or remove 'positions'",
    ),
    (
        "unknown-room",
        "positions:\n  hallway: [0, 0]\n  kitchen: [1, 0]\n  bedrom: [0, 1]\n",
        "flat.yaml:9:3: unknown room 'bedrom' in 'positions'; did you mean 'bedroom'? "
        "(the rooms are 'hallway', 'kitchen', 'bedroom')",
    ),
    (
        "not-a-number",
        "positions:\n  hallway: [0, 0]\n  kitchen: [1, x]\n  bedroom: [0, 1]\n",
        "flat.yaml:8:16: the position of 'kitchen' must be two finite numbers [x, y]; 'x' is not one",
    ),
    (
        "quoted-number",
        "positions:\n  hallway: [0, 0]\n  kitchen: [1, '2']\n  bedroom: [0, 1]\n",
        "flat.yaml:8:16: the position of 'kitchen' must be two finite numbers [x, y]; the quoted text '2' is not one",
    ),
    (
        "a-boolean",
        "positions:\n  hallway: [0, 0]\n  kitchen: [true, 2]\n  bedroom: [0, 1]\n",
        "flat.yaml:8:13: the position of 'kitchen' must be two finite numbers [x, y]; 'true' is not one",
    ),
    (
        "infinite",
        "positions:\n  hallway: [0, 0]\n  kitchen: [1, .inf]\n  bedroom: [0, 1]\n",
        "flat.yaml:8:16: the position of 'kitchen' must be two finite numbers [x, y]; '.inf' is not one",
    ),
    (
        "too-big",
        "positions:\n  hallway: [0, 0]\n  kitchen: [1, 1e999]\n  bedroom: [0, 1]\n",
        "flat.yaml:8:16: the position of 'kitchen' must be two finite numbers [x, y]; '1e999' is not one",
    ),
    (
        "nan",
        "positions:\n  hallway: [0, 0]\n  kitchen: [.nan, 1]\n  bedroom: [0, 1]\n",
        "flat.yaml:8:13: the position of 'kitchen' must be two finite numbers [x, y]; '.nan' is not one",
    ),
    (
        "same-point",
        "positions:\n  hallway: [0, 0]\n  kitchen: [1, 1]\n  bedroom: [1.0, 1]\n",
        "flat.yaml:9:12: 'bedroom' is on the same point as 'kitchen' (line 8); give each room its own position",
    ),
    (
        "same-point-negative-zero",
        "positions:\n  hallway: [0, 0]\n  kitchen: [-0.0, 0]\n  bedroom: [0, 1]\n",
        "flat.yaml:8:12: 'kitchen' is on the same point as 'hallway' (line 7); give each room its own position",
    ),
    (
        "room-twice",
        "positions:\n  hallway: [0, 0]\n  Hallway: [1, 0]\n  kitchen: [2, 0]\n  bedroom: [0, 1]\n",
        "flat.yaml:8:3: 'hallway' has two positions (first on line 7); give it one",
    ),
    (
        "one-number",
        "positions:\n  hallway: [0, 0]\n  kitchen: [1]\n  bedroom: [0, 1]\n",
        "flat.yaml:8:12: the position of 'kitchen' must be [x, y], two numbers, not a list of 1 item",
    ),
    (
        "three-numbers",
        "positions:\n  hallway: [0, 0, 0]\n  kitchen: [1, 0]\n  bedroom: [0, 1]\n",
        "flat.yaml:7:12: the position of 'hallway' must be [x, y], two numbers, not a list of 3 items",
    ),
    (
        "a-mapping-per-room",
        "positions:\n  hallway: {x: 0, y: 0}\n  kitchen: [1, 0]\n  bedroom: [0, 1]\n",
        "flat.yaml:7:12: the position of 'hallway' must be [x, y], two numbers, not a mapping",
    ),
    (
        "a-list",
        "positions: [[0, 0], [1, 0], [0, 1]]\n",
        "flat.yaml:6:12: 'positions' must be a mapping of rooms to [x, y], like positions: {hallway: [0, 0]}, not a list",
    ),
    (
        "no-value",
        "positions:\n",
        "flat.yaml:6:11: 'positions' must be a mapping of rooms to [x, y], like positions: {hallway: [0, 0]}, not empty",
    ),
]


@pytest.mark.parametrize("text, message", [c[1:] for c in POSITION_CASES], ids=[c[0] for c in POSITION_CASES])
def test_bad_positions_name_the_place(text, message):
    with pytest.raises(ApartmentError) as caught:
        parse_apartment(BASE + text, source="flat.yaml")
    assert str(caught.value) == message


def test_good_positions_are_read_in_room_order_and_an_empty_mapping_is_none():
    apartment = parse_apartment(BASE + "positions:\n  Bedroom: [0, 2.5]\n  hallway: [0, 0]\n  KITCHEN: [-1, 1000]\n")
    assert apartment.positions == ((0.0, 0.0), (-1.0, 1000.0), (0.0, 2.5))
    written = parse_apartment(BASE + "positions:\n  hallway: [1.50, -0]\n  kitchen: [1e1, .5]\n  bedroom: [+2, 3.0]\n")
    assert written.positions == ((1.5, 0.0), (10.0, 0.5), (2.0, 3.0))  # the short way and YAML's agree
    assert parse_apartment(BASE + "positions: {}\n").positions is None
    assert parse_apartment(BASE).positions is None


def test_a_bad_position_through_the_cli_is_one_line(runner, workdir):
    (workdir / "flat.yaml").write_text(BASE + "positions: {hallway: [0, 0]}\n", encoding="utf-8")
    for command in (["show", "flat.yaml"], ["draw", "flat.yaml"]):
        result = runner.invoke(app, command)
        assert result.exit_code == 1
        assert result.stderr == (
            "dusty: error: flat.yaml:6:1: 'positions' gives no position for 'kitchen', 'bedroom'; "
            "list every room or remove 'positions'\n"
        )
    assert not (workdir / "flat.svg").exists()


OUT_CASES = [
    (
        ["--out", "plan.jpg"],
        "dusty: error: --out plan.jpg: '.jpg' is not a drawing format dusty writes; end the name with .svg, .dot or .png "
        "(or give - for SVG on stdout)",
    ),
    (
        ["--out", "plan"],
        "dusty: error: --out plan: no suffix is not a drawing format dusty writes; end the name with .svg, .dot or .png "
        "(or give - for SVG on stdout)",
    ),
    (
        ["--out", " "],
        "dusty: error: --out is empty; give a file name ending in .svg, .dot or .png, or - for SVG on stdout",
    ),
    (
        ["--out", "apartments/seven_rooms.yaml.svg", "--policy", "missing.json"],
        "dusty: error: missing.json: no saved policy here; train one first with "
        "'dusty train apartments/seven_rooms.yaml --out missing.json'",
    ),
    (["--exact", "--policy", "p.json"], "dusty: error: give either --policy PATH or --exact, not both"),
]


@pytest.mark.parametrize("args, message", OUT_CASES)
def test_bad_out_and_policy_flags_exit_2_or_1_with_one_line(runner, workdir, args, message):
    path = copy_apartment(workdir, "seven_rooms")
    result = runner.invoke(app, ["draw", path, *args])
    assert result.exit_code == (1 if "no saved policy" in message else 2)
    assert result.stderr == message + "\n"
    assert result.stdout == ""


def test_out_may_not_be_the_apartment_file_a_directory_or_unwritable(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    (workdir / "drawings.svg").mkdir()
    (workdir / "taken").write_text("a file, not a directory", encoding="utf-8")
    before = (workdir / path).read_bytes()
    cases = [
        (["--out", path.replace(".yaml", ".svg")], None),
        (
            ["--out", "drawings.svg"],
            "dusty: error: drawings.svg: cannot write the drawing (it is a directory, not a regular file); "
            "choose another place with --out",
        ),
        (
            ["--out", "taken/plan.svg"],
            "dusty: error: taken/plan.svg: cannot write the drawing (taken is a file, not a folder); "
            "choose another place with --out",
        ),
    ]
    for args, message in cases:
        result = runner.invoke(app, ["draw", path, *args])
        if message is None:
            assert result.exit_code == 0
            continue
        assert (result.exit_code, result.stderr) == (1, message + "\n")
    (workdir / "same.svg").write_bytes(before)
    result = runner.invoke(app, ["draw", "same.svg", "--out", "same.svg"])
    assert result.exit_code == 2
    assert (
        result.stderr
        == "dusty: error: --out same.svg: is the apartment file itself; choose another name for the drawing\n"
    )
    assert (workdir / "same.svg").read_bytes() == before


def test_a_policy_of_another_apartment_is_an_error(runner, workdir):
    five, seven = copy_apartment(workdir, "five_rooms"), copy_apartment(workdir, "seven_rooms")
    runner.invoke(app, ["train", five])
    runner.invoke(app, ["train", five, "--out", "five.json"])
    result = runner.invoke(app, ["draw", seven, "--policy", ".dusty/policy.json"])
    assert result.exit_code == 2
    assert result.stderr == (
        "dusty: error: .dusty/policy.json: it is the policy of Five-room test apartment (apartments/five_rooms.yaml), "
        "not of apartments/seven_rooms.yaml; train it with 'dusty train apartments/seven_rooms.yaml', "
        "or draw the exact values with --exact\n"
    )
    result = runner.invoke(app, ["draw", seven, "--policy", "five.json"])
    assert result.stderr == (
        "dusty: error: five.json: it is the policy of Five-room test apartment (apartments/five_rooms.yaml), "
        "not of apartments/seven_rooms.yaml; train it with 'dusty train apartments/seven_rooms.yaml --out five.json', "
        "or draw the exact values with --exact\n"
    )
    assert not (workdir / "seven_rooms.svg").exists()


def test_a_stale_policy_whose_rooms_changed_is_an_error(runner, workdir):
    (workdir / "flat.yaml").write_text(BASE, encoding="utf-8")
    runner.invoke(app, ["train", "flat.yaml", "--out", "p.json"])
    (workdir / "flat.yaml").write_text(BASE.replace("bedroom", "study"), encoding="utf-8")
    result = runner.invoke(app, ["draw", "flat.yaml", "--policy", "p.json"])
    assert result.exit_code == 2
    assert result.stderr == (
        "dusty: error: p.json: its rooms are not the rooms of flat.yaml any more; train it with "
        "'dusty train flat.yaml --out p.json', or draw the exact values with --exact\n"
    )
    result = runner.invoke(app, ["draw", "flat.yaml", "--out", "-"], catch_exceptions=False)
    assert result.exit_code == 0  # without --policy the exact solution is drawn, and the line says why
    assert result.stderr.endswith("values of the exact solution (no saved policy) to stdout\n")


def test_a_damaged_policy_is_the_policy_error_with_policy_and_a_note_without(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    (workdir / ".dusty").mkdir()
    (workdir / ".dusty/policy.json").write_text('{"format": "dusty-policy", "format_version": 1', encoding="utf-8")
    result = runner.invoke(app, ["draw", path, "--policy", ".dusty/policy.json"])
    assert result.exit_code == 1
    assert result.stderr.startswith("dusty: error: .dusty/policy.json:1:")
    result = runner.invoke(app, ["draw", path, "--out", "d.svg"])
    assert result.exit_code == 0
    assert result.stderr == (
        f"dusty draw: drew {path} with the values of the exact solution (the saved policy cannot be read) to d.svg\n"
    )


def test_png_without_the_extra_says_how_to_install_it(runner, workdir, monkeypatch):
    path = copy_apartment(workdir, "seven_rooms")
    for name in ["matplotlib", *(name for name in sys.modules if name.startswith("matplotlib."))]:
        monkeypatch.setitem(sys.modules, name, None)  # importing any of matplotlib now raises ImportError
    result = runner.invoke(app, ["draw", path, "--out", "plan.png"])
    assert result.exit_code == 1
    assert result.stderr == "dusty: error: PNG drawings need the png extra; install it with pip install 'dusty[png]'\n"
    assert list(workdir.glob("*.png")) == []


PLOT_CASES = [
    (
        ["--plot", "curve.jpg"],
        "dusty: error: --plot curve.jpg: the learning curve is written as SVG or PNG; end the name with .svg or .png",
    ),
    (
        ["--plot", "apartments/seven_rooms.yaml"],
        "dusty: error: --plot apartments/seven_rooms.yaml: the learning curve is written as SVG or PNG; end the "
        "name with .svg or .png",
    ),
    (
        ["--plot", "taken/curve.svg"],
        "dusty: error: taken/curve.svg: cannot write the chart (taken is a file, not a folder); choose another place with --plot",
    ),
]


@pytest.mark.parametrize("args, message", PLOT_CASES)
def test_bad_plot_names_are_one_line(runner, workdir, args, message):
    path = copy_apartment(workdir, "seven_rooms")
    (workdir / "taken").write_text("a file", encoding="utf-8")
    result = runner.invoke(app, ["train", path, "--episodes", "50", *args])
    assert result.exit_code == (1 if "cannot write" in message else 2)
    assert result.stderr == message + "\n"
    assert not (workdir / ".dusty").exists()  # refused before training: nothing saved


PLOTTING = [
    (["train", "flat.yaml", "--episodes", "50", "--no-save"], "dusty train: drew the learning curve to {}"),
    (["train", "flat.yaml", "--episodes", "50", "--seeds", "2"], "dusty train: drew the learning curve to {}"),
    (
        ["compare", "flat.yaml", "--episodes", "50", "--seeds", "2"],
        "dusty compare: drew the learners' learning curves to {}",
    ),
    (["sweep", "sweep.yaml"], "dusty sweep: drew the summary of sweep.yaml to {}"),
]


@pytest.mark.parametrize("suffix", ["svg", "png"])
@pytest.mark.parametrize("args, said", PLOTTING, ids=[" ".join(args[:1] + args[-2:]) for args, _ in PLOTTING])
def test_every_plot_says_on_stderr_where_it_went_and_png_names_get_png(runner, workdir, args, said, suffix):
    if suffix == "png":
        pytest.importorskip("matplotlib")
    shutil.copy(APARTMENTS / "five_rooms.yaml", workdir / "flat.yaml")
    (workdir / "sweep.yaml").write_text(
        "apartments: [flat.yaml]\nsettings: {episodes: 50, alpha: [0.5, 0.8]}\nseeds: 2\n", encoding="utf-8"
    )
    target = f"charts/chart.{suffix}"
    (workdir / "charts").mkdir()
    result = runner.invoke(app, [*args, "--plot", target])
    assert result.exit_code == 0, result.output
    assert said.format(target) in result.stderr.splitlines()
    assert said.format(target) not in result.stdout
    data = (workdir / target).read_bytes()
    if suffix == "png":
        assert data.startswith(b"\x89PNG\r\n\x1a\n")
    else:
        assert b"<svg" in data[:100] and data.rstrip().endswith(b"</svg>")


def test_a_png_chart_without_the_extra_says_how_to_install_it_before_training(runner, workdir, monkeypatch):
    shutil.copy(APARTMENTS / "five_rooms.yaml", workdir / "flat.yaml")
    for name in ["matplotlib", *(name for name in sys.modules if name.startswith("matplotlib."))]:
        monkeypatch.setitem(sys.modules, name, None)
    result = runner.invoke(app, ["train", "flat.yaml", "--plot", "curve.png"])
    assert result.exit_code == 1
    assert result.stderr == "dusty: error: PNG drawings need the png extra; install it with pip install 'dusty[png]'\n"
    assert not (workdir / ".dusty").exists() and not (workdir / "curve.png").exists()


def test_compare_help_says_it_overlays_the_learners(runner):
    text = " ".join(runner.invoke(app, ["compare", "--help"], env={"COLUMNS": "200"}).stdout.split())
    assert "overlaid on one chart" in text and "side by side" not in text
