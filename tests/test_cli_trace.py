"""dusty trace and dusty report on the command line: output, JSON, errors and exit codes."""

import json

import numpy as np
import pytest
from conftest import APARTMENTS, copy_apartment

from dusty_cli.cli import app
from dusty_cli.run.trace import trace

FIVE = str(APARTMENTS / "five_rooms.yaml")
SEVEN = str(APARTMENTS / "seven_rooms.yaml")


def test_the_articles_episode_replayed_twice(runner):
    result = runner.invoke(
        app, ["trace", FIVE, "--alpha", "1", "--walk", "hallway,bedroom,living room", "--repeat", "2"]
    )
    assert result.exit_code == 0, result.output
    out = result.output
    assert "Episode 1 starts in hallway." in out and "Episode 2 starts in hallway." in out
    first, second = out.split("Episode 2 starts")
    assert "Q(hallway, bedroom) = 1·(0 + 0.95·max[Q(bedroom, hallway), Q(bedroom, living room)])" in first
    assert "= 1·(0 + 0.95·0) = 0\n" in first
    assert "= 1·(0 + 0.95·1) = 0.95\n" in second
    assert "found dust: episode 2 ends after 2 moves" in second


def test_the_default_traces_two_episodes_of_trainings_own_moves(runner):
    result = runner.invoke(app, ["trace", SEVEN])
    assert result.exit_code == 0, result.output
    report = trace(SEVEN, {})
    assert f"Trace of 2 episodes: {report.moves} moves" in result.output
    assert result.output.count("explored (ε = 1)") == report.moves
    assert "Q after 2 episodes, raw values (train --episodes 2's table)" in result.output


def test_json_is_the_steps(runner):
    result = runner.invoke(app, ["trace", SEVEN, "--episodes", "3", "--epsilon", "0.5", "--learner", "sarsa", "--json"])
    assert result.exit_code == 0, result.output
    steps = json.loads(result.output)
    report = trace(SEVEN, {"episodes": 3, "epsilon": 0.5, "learner": "sarsa"})
    assert [s["new"] for s in steps] == [s.new for s in report.steps]
    assert {"room", "move", "explored", "reward", "old", "new", "terms"} <= set(steps[0])


def test_moves_caps_the_lines(runner):
    result = runner.invoke(app, ["trace", SEVEN, "--moves", "2"])
    assert result.exit_code == 0
    assert (
        "1.2 " in result.output and "1.3 " not in result.output and "more moves not shown (--moves 2)" in result.output
    )


def test_the_table_after_n_episodes_is_trains(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    traced = trace(path, {"episodes": 4, "seed": 7, "epsilon": 0.4})
    result = runner.invoke(app, ["train", path, "--episodes", "4", "--seed", "7", "--epsilon", "0.4", "--json"])
    assert result.exit_code == 0, result.output
    saved = json.loads((workdir / ".dusty" / "policy.json").read_text())
    assert np.array_equal(np.array(saved["q"]), traced.q)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--walk", "hallway,garage"], "--walk: unknown room 'garage'"),
        (["--walk", "hallway,kitchen"], "--walk: no door from hallway to kitchen"),
        (["--walk", "hallway,,bedroom"], "a room name is empty"),
        (["--walk", "hallway"], "at least two rooms"),
        (["--repeat", "2"], "--repeat replays a walk"),
        (["--walk", "hallway,bedroom", "--episodes", "3"], "a --walk is replayed --repeat N times"),
        (["--episodes", "20000"], "at most 10,000 episodes"),
        (["--walk", "bedroom,living room,kitchen"], "the episode ends in living room after 1 move"),
    ],
)
def test_a_bad_command_line_is_one_line_and_exit_2(runner, args, message):
    result = runner.invoke(app, ["trace", FIVE, *args])
    assert result.exit_code == 2
    assert message in result.output
    assert "Traceback" not in result.output and len(result.output.strip().splitlines()) == 1


def test_report_writes_a_page_and_saves_trains_policy(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    result = runner.invoke(app, ["report", path, "--out", "run.html", "--episodes", "300"])
    assert result.exit_code == 0, result.output
    assert "wrote run.html" in result.output
    html = (workdir / "run.html").read_text(encoding="utf-8")
    assert html.startswith("<!DOCTYPE html>") and "dusty report apartments/seven_rooms.yaml" in html
    saved = json.loads((workdir / ".dusty" / "policy.json").read_text())
    runner.invoke(app, ["train", path, "--episodes", "300", "--out", "trained.json"])
    assert saved["q"] == json.loads((workdir / "trained.json").read_text())["q"]


def test_report_no_save_keeps_the_policy(runner, workdir):
    path = copy_apartment(workdir, "five_rooms")
    result = runner.invoke(app, ["report", path, "--out", "five.html", "--no-save", "--seeds", "3"])
    assert result.exit_code == 0, result.output
    assert not (workdir / ".dusty").exists() and (workdir / "five.html").exists()


@pytest.mark.parametrize(
    ("out", "message", "code"),
    [
        ("run.svg", "end the name with .html", 2),
        ("apartments", "is a directory", 1),
    ],
)
def test_report_refuses_a_bad_out_before_training(runner, workdir, out, message, code):
    path = copy_apartment(workdir, "five_rooms")
    if out == "apartments":
        out = "apartments.html"
        (workdir / out).mkdir()
    result = runner.invoke(app, ["report", path, "--out", out])
    assert result.exit_code == code and message in result.output
    assert not (workdir / ".dusty").exists()


def test_convergence_md_shows_the_traces_real_output(runner):
    import re

    from conftest import ROOT

    page = (ROOT / "docs" / "convergence.md").read_text(encoding="utf-8")
    section = page.split("## Differences from the article", 1)[1]
    block = re.search(r"  ```text\n(.*?)  ```", section, re.S).group(1)
    shown = "".join(line[2:] if line.strip() else "\n" for line in block.splitlines(True))
    result = runner.invoke(
        app, ["trace", FIVE, "--alpha", "1", "--walk", "hallway,bedroom,living room", "--repeat", "2"]
    )
    printed = "\n".join(line.rstrip() for line in result.stdout.splitlines()) + "\n"
    assert shown in printed
    assert "= 1·(0 + 0.95·0) = 0\n" in shown and "= 1·(0 + 0.95·1) = 0.95\n" in shown


def test_a_terminal_that_cannot_encode_gets_the_trace_in_ascii():
    import os
    import subprocess
    import sys

    from conftest import ROOT

    env = {**os.environ, "PYTHONIOENCODING": "ascii", "COLUMNS": "120", "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-m", "dusty_cli", "trace", FIVE, "--walk", "hallway,bedroom"],
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    assert done.returncode == 0 and done.stderr == "" and done.stdout.isascii()
    assert "Q(hallway, bedroom) = (1 - 0.8).0 + 0.8.(0 + 0.95.max[Q(bedroom, hallway)" in done.stdout
