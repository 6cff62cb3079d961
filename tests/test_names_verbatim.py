"""Room names are printed as written: never read as rich markup ("[storage]") or emoji codes (":bulb:")."""

from __future__ import annotations

import io
import re

import pytest
from rich.console import Console

from dusty_cli.cli import app
from dusty_cli.learning.policy import Policy
from dusty_cli.learning.trainer import train
from dusty_cli.model.apartment import load_apartment
from dusty_cli.model.settings import Settings
from dusty_cli.text.render import q_tables

NAMES = ["[storage]", "hall :bulb:", "[bold]x[/bold]"]
APARTMENT = """\
rooms: ["[storage]", "hall :bulb:", "[bold]x[/bold]"]
doors: [["[storage]", "hall :bulb:"], ["hall :bulb:", "[bold]x[/bold]"]]
dusty: ["[bold]x[/bold]"]
"""


@pytest.fixture
def odd_names(workdir):
    (workdir / "odd.yaml").write_text(APARTMENT, encoding="utf-8")
    return "odd.yaml"


def table_lines(text: str) -> list[str]:
    """The lines of the first table: its column heads and one row per room."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if "from \\ to" in line)
    return lines[start : start + 2 + len(NAMES)]


def test_train_table_shows_every_name_in_its_header_and_row(runner, odd_names):
    result = runner.invoke(app, ["train", odd_names])
    assert result.exit_code == 0, result.output
    head, _rule, *rows = table_lines(result.stdout)
    for name in NAMES:
        assert name in head
    for name, row in zip(NAMES, rows):
        assert row.strip().startswith(name)
    assert "💡" not in result.stdout


def test_solve_and_show_tables_show_names_verbatim(runner, odd_names):
    for command in ("solve", "show"):
        result = runner.invoke(app, [command, odd_names])
        assert result.exit_code == 0, result.output
        for name in NAMES:
            assert result.stdout.count(name) >= 2, (command, name)  # a column head and a row at least
        assert "💡" not in result.stdout


def test_route_from_one_room_prints_names_verbatim(runner, odd_names):
    assert runner.invoke(app, ["train", odd_names]).exit_code == 0
    result = runner.invoke(app, ["route", "--from", "[storage]"])
    assert result.exit_code == 0, result.output
    assert result.stdout == "[storage] → hall :bulb: → [bold]x[/bold] (2 moves)\n"


def test_q_table_on_a_colour_terminal_keeps_the_names(workdir, odd_names):
    apartment = load_apartment(odd_names)
    settings = Settings(episodes=200)
    policy = Policy.from_training(apartment, train(apartment.rewards, settings), settings)
    console = Console(file=io.StringIO(), width=100, force_terminal=True, color_system="truecolor", highlight=False)
    console.print(*q_tables(console, policy, "Q")[0])
    plain = Console(file=io.StringIO(), width=100, color_system=None, highlight=False)
    plain.print(*q_tables(plain, policy, "Q")[0])
    text = plain.file.getvalue()
    coloured = console.file.getvalue()
    stripped = re.sub("\x1b\\[[0-9;]*m", "", coloured)
    for name in NAMES:
        assert text.count(name) == 2 and stripped.count(name) == 2  # its column head and its row
    shades = set(re.findall("\x1b\\[[0-9;]*48;2;([0-9;]+)m", coloured))
    assert len(shades) >= 3  # cells are shaded by value: several background colours, not one
