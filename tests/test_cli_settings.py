"""Settings are resolved once: a flag, else the file's training section, else the default; checked as a whole."""

import json

import pytest
from conftest import unwrapped

from dusty_cli.cli import app

FILE = """\
rooms: [a, b]
doors: [[a, b]]
dusty: [b]
training:
  alpha: 0.5
  alpha_min: 0.9
  alpha_decay: linear
"""
MESSAGE = (
    "dusty: error: flat.yaml:6:14: in 'training': alpha_min (0.9) must not exceed alpha (0.5) when alpha decays; "
    "change the file's training section\n"
)


@pytest.fixture
def flat(workdir):
    (workdir / "flat.yaml").write_text(FILE, encoding="utf-8")
    return "flat.yaml"


@pytest.mark.parametrize(
    "command", [["show"], ["train"], ["solve"], ["train", "--seeds", "2"], ["train", "--alpha", "0.7"]]
)
def test_an_invalid_combination_in_the_file_is_the_files_error_everywhere(runner, flat, command):
    result = runner.invoke(app, [command[0], flat, *command[1:]])
    assert (result.exit_code, result.stderr, result.stdout) == (1, MESSAGE, "")


def test_a_flag_that_makes_the_combination_valid_is_accepted(runner, flat):
    result = runner.invoke(app, ["train", flat, "--alpha", "0.95", "--json", "--no-save"])
    assert result.exit_code == 0, result.output
    settings = json.loads(result.stdout)["settings"]
    assert (settings["alpha"], settings["alpha_min"], settings["alpha_decay"]) == (0.95, 0.9, "linear")


def test_a_flag_that_makes_a_valid_file_invalid_is_a_command_line_error(runner, workdir):
    (workdir / "ok.yaml").write_text(FILE.replace("alpha_min: 0.9", "alpha_min: 0.1"), encoding="utf-8")
    result = runner.invoke(app, ["train", "ok.yaml", "--alpha-min", "0.9"])
    assert result.exit_code == 2
    assert result.stderr == ("dusty: error: alpha_min (0.9) must not exceed alpha (0.5) when alpha decays\n")


def test_no_save_saves_nothing_and_json_says_where_it_saved(runner, flat, workdir):
    assert runner.invoke(app, ["train", flat, "--alpha", "0.95", "--no-save"]).exit_code == 0
    assert not (workdir / ".dusty").exists()
    result = runner.invoke(app, ["train", flat, "--alpha", "0.95", "--json"])
    assert json.loads(result.stdout)["saved_to"] == ".dusty/policy.json"


def test_replacing_another_apartments_policy_says_which_one(runner, flat, workdir):
    (workdir / "other.yaml").write_text(
        "name: Other flat\nrooms: [x, y]\ndoors: [[x, y]]\ndusty: [y]\n", encoding="utf-8"
    )
    assert runner.invoke(app, ["train", "other.yaml"]).exit_code == 0
    result = runner.invoke(app, ["train", flat, "--alpha", "0.95"])
    assert unwrapped(result.stdout).splitlines()[-1] == (
        "Saved the policy to .dusty/policy.json (it replaced the policy of Other flat); "
        "'dusty route --from ROOM' reads it."
    )
    again = runner.invoke(app, ["train", flat, "--alpha", "0.95"])
    assert "replaced" not in again.stdout
    (workdir / flat).write_text(FILE.replace("dusty: [b]", "dusty: [a]"), encoding="utf-8")  # edited, same file
    edited = runner.invoke(app, ["train", flat, "--alpha", "0.95"])
    assert edited.exit_code == 0 and "replaced" not in edited.stdout


def test_version(runner):
    from dusty_cli import __version__

    for flag in ("--version", "-V"):
        result = runner.invoke(app, [flag])
        assert (result.exit_code, result.stdout) == (0, f"dusty {__version__}\n")


@pytest.mark.parametrize(
    "command",
    [["train"], ["solve"], ["route"], ["show"], ["generate", "grid"], ["generate", "building"], ["generate", "random"]],
)
def test_every_help_ends_with_examples_and_reads_plainly(runner, command):
    result = runner.invoke(app, [*command, "--help"])
    assert result.exit_code == 0
    text = result.stdout
    examples = text.rsplit("Examples:", 1)[1].strip().splitlines()
    assert 2 <= len(examples) <= 3 and all(line.strip().startswith("dusty " + command[0]) for line in examples)
    usage = text.splitlines()[0]
    assert "{" not in usage and "<bool>" not in text
    assert "[default: (" not in text and "(default" not in text.lower()  # every default shown one way


def test_help_text_keeps_brackets(runner):
    assert "dusty[fast]" in runner.invoke(app, ["train", "--help"]).stdout


def test_peek_reads_only_the_apartment_field_of_a_policy(runner, flat, workdir):
    from dusty_cli.learning.policy_file import peek_apartment

    assert runner.invoke(app, ["train", flat, "--alpha", "0.95"]).exit_code == 0
    peeked = peek_apartment(workdir / ".dusty/policy.json")
    assert peeked["name"] == "flat" and peeked["source"] == "flat.yaml" and len(peeked["sha256"]) == 64
    (workdir / "junk.json").write_text("not json", encoding="utf-8")
    assert peek_apartment(workdir / "junk.json") is None and peek_apartment(workdir / "missing.json") is None
    assert peek_apartment(workdir) is None  # a directory


def test_peek_never_waits_on_a_fifo(workdir):
    import os

    from dusty_cli.learning.policy_file import peek_apartment

    os.mkfifo(workdir / "pipe")
    assert peek_apartment(workdir / "pipe") is None


def test_the_kernel_choices_are_the_learning_stages_names(runner, workdir):
    from dusty_cli.learning.kernel_names import KERNEL_NAMES
    from dusty_cli.learning.trainer import KERNELS

    assert KERNELS == KERNEL_NAMES == ("auto", "python", "compiled")
    (workdir / "flat.yaml").write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n", encoding="utf-8")
    for kernel in ("auto", "python"):
        result = runner.invoke(app, ["train", "flat.yaml", "--no-save", "--episodes", "3", "--kernel", kernel])
        assert result.exit_code == 0, result.output
    wrong = runner.invoke(app, ["train", "flat.yaml", "--kernel", "fast"])
    assert wrong.exit_code == 2 and "'auto', 'python', 'compiled'" in wrong.stderr
