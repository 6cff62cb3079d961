"""Every file a command writes is planned and checked before any work, and written all together or
not at all (reading/outputs.py): issue 22's "data lost or replaced" repros for train, draw,
compare, init and report."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from conftest import copy_apartment

from dusty_cli.cli import app

LONG = "a" * 300


@pytest.fixture
def flat(workdir) -> str:
    return copy_apartment(workdir, "five_rooms")


@pytest.fixture
def trained(runner, flat) -> bytes:
    """The default policy, saved; its bytes."""
    assert runner.invoke(app, ["train", flat, "--episodes", "5"]).exit_code == 0
    return Path(".dusty/policy.json").read_bytes()


def test_out_equal_to_plot_is_refused_before_training(runner, flat):
    result = runner.invoke(app, ["train", flat, "--episodes", "5", "--out", "x.svg", "--plot", "./x.svg"])
    assert (result.exit_code, result.stderr) == (
        2,
        "dusty: error: --plot x.svg: is the same file as --out x.svg; give each output its own name\n",
    )
    assert not Path("x.svg").exists()


def test_an_output_through_a_link_to_another_output_is_the_same_file(runner, flat):
    os.symlink("chart.svg", "link.svg")
    result = runner.invoke(app, ["train", flat, "--episodes", "5", "--out", "link.svg", "--plot", "chart.svg"])
    assert result.exit_code == 2
    assert "is the same file as --out link.svg" in result.stderr
    assert not Path("chart.svg").exists()


def test_a_plot_that_is_a_directory_leaves_the_policy_as_it_was(runner, flat, trained):
    Path("adir.svg").mkdir()
    result = runner.invoke(app, ["train", flat, "--episodes", "7", "--plot", "adir.svg"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: adir.svg: cannot write the chart (it is a directory, not a regular file); "
        "choose another place with --plot\n",
    )
    assert Path(".dusty/policy.json").read_bytes() == trained


def test_a_chart_that_fails_while_written_leaves_the_policy_as_it_was(runner, flat, trained, monkeypatch):
    import dusty_cli.reading.outputs as outputs

    real = outputs.stage

    def full_for_the_chart(path, text):
        if str(path).endswith(".svg"):
            raise OSError(28, "No space left on device")
        return real(path, text)

    monkeypatch.setattr(outputs, "stage", full_for_the_chart)
    result = runner.invoke(app, ["train", flat, "--episodes", "7", "--plot", "curve.svg"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: curve.svg: cannot write the chart (No space left on device); choose another place with --plot\n",
    )
    assert Path(".dusty/policy.json").read_bytes() == trained
    assert sorted(os.listdir(".dusty")) == ["policy.json"]  # no temp file left


def test_the_default_policy_is_never_written_through_a_symbolic_link(runner, flat, workdir):
    victim = workdir / "victim.txt"
    victim.write_text("precious\n")
    Path(".dusty").mkdir()
    os.symlink(victim, ".dusty/policy.json")
    result = runner.invoke(app, ["train", flat, "--episodes", "5"])
    assert (result.exit_code, result.stderr) == (
        1,
        f"dusty: error: .dusty/policy.json: is a symbolic link to {victim}; dusty does not write the policy "
        "through a link at its default place: pass --out .dusty/policy.json to write through it, or remove the link\n",
    )
    assert victim.read_text() == "precious\n"
    # typed, the same link is written through, as documented
    result = runner.invoke(app, ["train", flat, "--episodes", "5", "--out", ".dusty/policy.json"])
    assert result.exit_code == 0, result.stderr
    assert '"format": "dusty-policy"' in victim.read_text()
    assert Path(".dusty/policy.json").is_symlink()


def test_the_default_policy_folder_as_a_link_is_refused_too(runner, flat, workdir):
    (workdir / "elsewhere").mkdir()
    os.symlink(workdir / "elsewhere", ".dusty")
    for args in (["train", flat, "--episodes", "5"], ["report", flat, "--episodes", "5"]):
        result = runner.invoke(app, args)
        assert result.exit_code == 1
        assert result.stderr.startswith(f"dusty: error: .dusty: is a symbolic link to {workdir / 'elsewhere'}; ")
    assert list((workdir / "elsewhere").iterdir()) == []
    assert not Path("run.html").exists()


def test_draw_checks_its_output_before_building_the_picture(runner, flat, monkeypatch):
    from dusty_cli.run import picture

    def never(*args, **kwargs):
        raise AssertionError("the picture was built")

    monkeypatch.setattr(picture, "draw", never)
    Path("taken.svg").mkdir()
    result = runner.invoke(app, ["draw", flat, "--out", "taken.svg"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: taken.svg: cannot write the drawing (it is a directory, not a regular file); "
        "choose another place with --out\n",
    )


def test_draw_may_not_replace_the_policy_it_reads(runner, flat):
    assert runner.invoke(app, ["train", flat, "--episodes", "5", "--out", "p.svg"]).exit_code == 0
    before = Path("p.svg").read_bytes()
    result = runner.invoke(app, ["draw", flat, "--policy", "p.svg", "--out", "p.svg"])
    assert (result.exit_code, result.stderr) == (
        2,
        "dusty: error: --out p.svg: is the policy file itself; choose another name for the drawing\n",
    )
    assert Path("p.svg").read_bytes() == before


@pytest.mark.parametrize(
    "args, message",
    [
        (["draw", "FLAT", "--out", "x.svg/"], "--out x.svg/: ends in '/', which names a folder; give a file name"),
        (["train", "FLAT", "--out", "p.json/"], "--out p.json/: ends in '/', which names a folder; give a file name"),
        (["compare", "FLAT", "--seeds", "1", "--plot", ""], "--plot is empty; give a file name"),
        (["train", "FLAT", "--plot", " "], "--plot is empty; give a file name"),
        (["init", "new.yaml/"], "PATH new.yaml/: ends in '/', which names a folder; give a file name"),
    ],
)
def test_names_that_name_no_file_are_refused(runner, flat, args, message):
    args = [flat if arg == "FLAT" else arg for arg in args]
    result = runner.invoke(app, [*args, "--episodes", "5"] if args[0] in ("train", "compare") else args)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"dusty: error: {message}")
    assert sorted(os.listdir(".")) == ["apartments"]


@pytest.mark.parametrize(
    "args, what",
    [
        (["draw", "FLAT", "--out", LONG + ".svg"], "the drawing"),
        (["init", LONG + ".yaml"], "the file"),
        (["train", "FLAT", "--episodes", "5", "--out", LONG + ".json"], "the policy"),
        (["train", "FLAT", "--episodes", "5", "--plot", LONG + ".svg"], "the chart"),
    ],
)
def test_a_name_too_long_is_one_clear_line(runner, flat, args, what):
    args = [flat if arg == "FLAT" else arg for arg in args]
    result = runner.invoke(app, args)
    assert result.exit_code == 1
    name = next(arg for arg in args if arg.startswith(LONG))
    assert result.stderr == f"dusty: error: {name}: cannot write {what} (the name is too long); choose a shorter name\n"


def test_draw_escapes_the_file_name_it_drew_to(runner, flat):
    result = runner.invoke(app, ["draw", flat, "--exact", "--out", "\x1b]0;owned\x07\u202e.svg"])
    assert result.exit_code == 0
    assert result.stderr.endswith(" to \\x1b]0;owned\\x07\\u202e.svg\n")
    assert "\x1b" not in result.stderr and "\u202e" not in result.stderr


def test_report_refuses_its_page_as_the_policy(runner, flat):
    result = runner.invoke(app, ["report", flat, "--out", "r.html", "--policy", "r.html"])
    assert (result.exit_code, result.stderr) == (
        2,
        "dusty: error: --policy r.html: is the same file as --out r.html; give each output its own name\n",
    )
