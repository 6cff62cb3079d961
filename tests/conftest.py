"""Shared fixtures: the article's numbers, the bundled apartments, a CLI runner at fixed width."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings as hypothesis_settings
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parent.parent
APARTMENTS = ROOT / "apartments"
DATA = Path(__file__).resolve().parent / "data"

hypothesis_settings.register_profile("dusty", derandomize=True, deadline=None, print_blob=True)
hypothesis_settings.load_profile("dusty")

# Output must not depend on the terminal: fixed width, no colour, nothing forced.
CLI_ENV = {
    "COLUMNS": "100",
    "LINES": "50",
    "NO_COLOR": "1",
    "TERM": "dumb",
    "FORCE_COLOR": None,
    "TTY_COMPATIBLE": None,
    "TTY_INTERACTIVE": None,
    "DUSTY_DEBUG": None,
}


@pytest.fixture(scope="session")
def article() -> dict:
    return json.loads((DATA / "article_numbers.json").read_text(encoding="utf-8"))


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner(env=CLI_ENV)


@pytest.fixture
def workdir(tmp_path, monkeypatch) -> Path:
    """An empty current directory, so the default policy path lands in it."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def dense(rewards, values) -> np.ndarray:
    """Per-move values laid out as an N x N matrix, 0 where there is no move."""
    table = np.zeros((rewards.n_rooms, rewards.n_rooms))
    table[rewards.source(), rewards.target] = values
    return table


def copy_apartment(workdir: Path, name: str) -> str:
    """Copy a bundled apartment into ``workdir``/apartments; return the relative path, stable in output."""
    target = workdir / "apartments" / f"{name}.yaml"
    target.parent.mkdir(exist_ok=True)
    shutil.copy(APARTMENTS / f"{name}.yaml", target)
    return f"apartments/{name}.yaml"


def grid_rewards(width: int, height: int, dusty: int):
    """The reward graph of a width x height grid of rooms with one dusty room (numbered row by row)."""
    from dusty_cli.model.rewards import Rewards

    source, target = [], []
    for row in range(height):
        for col in range(width):
            room = row * width + col
            for other in ([room + 1] if col + 1 < width else []) + ([room + width] if row + 1 < height else []):
                source += [room, other]
                target += [other, room]
    return Rewards.from_edges(width * height, source, target, [1.0 if t == dusty else 0.0 for t in target])


TOUR_FLAT = """\
rooms: [hallway, kitchen, bathroom, bedroom, living room]
doors:
  - [hallway, kitchen]
  - [hallway, bathroom]
  - [hallway, bedroom]
  - [bedroom, living room]
dusty: [kitchen, bathroom, living room]
"""
"""A hallway with three dusty rooms around it: from the hallway, the shortest tour takes 6 moves."""


def neighbours(apartment, room: int) -> list[int]:
    """The rooms one door away from ``room``, in room order (read from the doors themselves)."""
    return sorted(b if a == room else a for a, b in apartment.doors if room in (a, b))


def unwrapped(text: str) -> str:
    """Text output with every line dusty wrapped to the width joined back into one (a continued line
    starts with four spaces and goes on after a space)."""
    import re

    return re.sub(r"\n    (?=\S)", " ", text)
