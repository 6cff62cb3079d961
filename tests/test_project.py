"""The project's front door: the README's commands, what CI runs, and the output the docs show."""

import re

from conftest import ROOT


def quick_start_commands() -> list[str]:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Quick start", 1)[1]
    block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    return [line for line in block.splitlines() if line.strip()]


def test_quick_start_is_two_commands_train_then_test():
    commands = quick_start_commands()
    assert len(commands) == 2
    assert commands[0].endswith("dusty train apartments/seven_rooms.yaml")
    assert "[test," in commands[1] and commands[1].endswith("pytest")


def test_ci_runs_exactly_the_readme_test_command():
    script = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert quick_start_commands()[1] in script


def test_ci_installs_chromium_for_the_browser_tests_before_the_tests_run():
    script = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    install = script.index("command -v chromium || (apt-get update && apt-get install -y chromium)")
    assert install < script.index(quick_start_commands()[1])


def test_the_docs_show_the_real_output_of_the_quick_start(runner, workdir):
    import shutil

    from dusty_cli.cli import app

    page = (ROOT / "docs" / "output.md").read_text(encoding="utf-8")
    section = page.split("## Reading the output", 1)[1]
    shown = re.search(r"```text\n(.*?)```", section, re.S).group(1)
    (workdir / "apartments").mkdir()
    shutil.copy(ROOT / "apartments" / "seven_rooms.yaml", workdir / "apartments")
    result = runner.invoke(app, ["train", "apartments/seven_rooms.yaml"])
    printed = "\n".join(line.rstrip() for line in result.stdout.splitlines()) + "\n"
    assert printed == shown
