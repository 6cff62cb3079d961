"""One help style over every command: plain upper-case metavars, each argument named once, the same
option named the same way everywhere, settings last, and an Examples section at the end of every help."""

from __future__ import annotations

import re

import pytest
import typer

from dusty_cli.cli import app
from dusty_cli.cli.options import TRAINING_SETTINGS, flag


def commands(command, path=()):
    """Every (path, click command) of the command line, the root and the generate group included."""
    yield path, command
    for name, sub in sorted(getattr(command, "commands", {}).items()):
        yield from commands(sub, (*path, name))


COMMANDS = list(commands(typer.main.get_command(app)))
PATHS = [path for path, _ in COMMANDS]


def help_text(runner, path) -> str:
    result = runner.invoke(app, [*path, "--help"], env={"COLUMNS": "100"})
    assert result.exit_code == 0, result.output
    return result.stdout


def section(text: str, title: str) -> list[str]:
    """The entries of a help section: each line that starts a name column (two spaces, then a name)."""
    if f"\n{title}:\n" not in text:
        return []
    body = text.split(f"\n{title}:\n", 1)[1].split("\n\n", 1)[0]
    return [line for line in body.splitlines() if re.match(r"  \S", line)]


def name_column(line: str) -> str:
    """The first column of a help entry: '--out FILE' of '  --out FILE   Where to ...'."""
    return re.split(r"\s{2,}", line.strip(), maxsplit=1)[0]


def test_every_command_is_seen():
    names = {" ".join(path) for path in PATHS}
    assert {"", "train", "compare", "sweep", "generate", "generate grid", "route", "init"} <= names


@pytest.mark.parametrize("path", PATHS, ids=[" ".join(p) or "dusty" for p in PATHS])
def test_every_help_names_values_in_plain_upper_case_once_and_ends_with_examples(runner, path):
    text = help_text(runner, path)
    assert not re.search(r"<[a-z|_-]+>", text), text  # no typer-style <path>, <int>, <auto|all>
    for line in section(text, "Arguments"):
        name = name_column(line)
        assert re.fullmatch(r"[A-Z]+", name), line  # the argument once, not 'APARTMENT <path>'
    for line in section(text, "Options"):
        words = name_column(line).replace(",", "").split()
        if len(words) > 1 and not words[-1].startswith("-"):  # '--out FILE', '-j, --jobs N'
            assert re.fullmatch(r"[A-Z]+(,[A-Z]+)?", name_column(line).split()[-1]), line
    examples = text.rstrip("\n").split("\n  Examples:\n")
    assert len(examples) == 2, f"'dusty {' '.join(path)} --help' ends without examples"
    lines = [line.strip() for line in examples[1].splitlines() if line.strip()]
    assert lines and all(line.startswith(f"dusty {' '.join(path)}".rstrip()) for line in lines), lines


def test_every_option_that_takes_a_value_names_it_one_way_in_every_command():
    seen: dict[str, set[tuple[str, str]]] = {}
    for path, command in COMMANDS:
        for param in command.params:
            if param.param_type_name == "option" and not param.is_flag and not param.hidden:
                seen.setdefault(param.opts[0], set()).add((str(param.metavar), " ".join(path)))
    assert seen
    for option, uses in seen.items():
        metavars = {metavar for metavar, _ in uses}
        assert len(metavars) == 1, f"{option}: {sorted(uses)}"
        (metavar,) = metavars
        assert re.fullmatch(r"[A-Z]+(,[A-Z]+)?", metavar), f"{option} {metavar}"


@pytest.mark.parametrize("name", ["train", "compare", "trace", "report", "solve"])
def test_the_settings_come_last_in_every_command_that_takes_them(runner, name):
    (command,) = [command for path, command in COMMANDS if path == (name,)]
    options = [param.opts[0] for param in command.params if param.param_type_name == "option"]
    settings = {flag(setting) for setting in TRAINING_SETTINGS}
    if name == "trace":
        settings.discard("--episodes")  # trace's own: the episodes to trace
    taken = [option for option in options if option in settings]
    assert len(taken) >= (1 if name == "solve" else len(settings) - 1)  # compare: --learners, not --learner
    own = [option for option in options if option not in settings and option != "--help"]
    assert options.index(taken[0]) > max(options.index(option) for option in own), options
    text = help_text(runner, (name,))
    lines = [line.split()[0] for line in section(text, "Options")]
    assert lines[-1] == "--help" and set(lines[-1 - len(taken) : -1]) == set(taken)


def test_the_commands_page_names_each_options_value_as_the_help_does():
    from conftest import ROOT

    from dusty_cli.cli.options import METAVARS

    page = (ROOT / "docs" / "commands.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| `(--[a-z-]+) ([^`]+)`", page, re.M)
    assert len(rows) > 30
    wrong = [f"{option} {value}" for option, value in rows if option in METAVARS and value != METAVARS[option]]
    assert wrong == []
