"""`dusty solve`, the convergence report, early stopping, exploration and --seeds, as a user runs them."""

import json

import numpy as np
import pytest
from conftest import copy_apartment, unwrapped

from dusty_cli.cli import app


@pytest.mark.parametrize("name", ["five_rooms", "seven_rooms"])
def test_solve_text_and_json(runner, workdir, snapshot, name):
    path = copy_apartment(workdir, name)
    text = runner.invoke(app, ["solve", path])
    as_json = runner.invoke(app, ["solve", path, "--json"])
    assert (text.exit_code, as_json.exit_code) == (0, 0)
    assert {"text": text.stdout, "json": as_json.stdout} == snapshot
    data = json.loads(as_json.stdout)
    assert {"rooms", "q", "routes", "iterations", "converged"} <= set(data)
    assert data["converged"] is True and data["iterations"] > 100


def test_solve_names_every_optimal_move(runner, workdir):
    result = runner.invoke(app, ["solve", copy_apartment(workdir, "seven_rooms"), "--json"])
    data = json.loads(result.stdout)
    # From the living room, the bedroom and the study both lead to the children's room in two moves.
    assert data["optimal_next"]["living room"] == ["bedroom", "study"]
    assert data["q"]["living room"]["bedroom"] == data["q"]["living room"]["study"]


def test_solve_gamma_flag_changes_the_table(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    low = json.loads(runner.invoke(app, ["solve", path, "--gamma", "0.5", "--json"]).stdout)
    assert low["settings"] == {"gamma": 0.5}
    assert low["q"]["hallway"]["bedroom"] == pytest.approx(0.5)


def test_train_reports_convergence_honestly(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    short = json.loads(runner.invoke(app, ["train", path, "--episodes", "3", "--json"]).stdout)
    assert short["convergence"]["optimal_rooms"] < short["convergence"]["rooms"] == 7
    text = runner.invoke(app, ["train", path, "--episodes", "3"]).stdout
    assert (
        "✗ " in text
        and f"Convergence: greedy route optimal from {short['convergence']['optimal_rooms']} of 7 rooms" in text
    )
    full = json.loads(runner.invoke(app, ["train", path, "--json"]).stdout)
    assert full["convergence"]["optimal_rooms"] == 7 and full["convergence"]["episodes_run"] == 1000
    # max_error is the largest gap between the printed q and the exact normalized table
    exact = json.loads(runner.invoke(app, ["solve", path, "--json"]).stdout)["q"]
    gap = max(abs(full["q"][a][b] - exact[a][b]) for a in exact for b in exact[a])
    # (solve --json rounds to 10 decimals at gamma 0.95, what its stopping rule guarantees)
    assert full["convergence"]["max_error"] == pytest.approx(gap, abs=1e-10)
    assert full["curve"][-1] == [1000, full["convergence"]["max_error"]]
    assert [point[0] for point in full["curve"]] == list(range(100, 1001, 100))


def test_text_output_has_a_one_line_learning_curve(runner, workdir):
    text = runner.invoke(app, ["train", copy_apartment(workdir, "seven_rooms")]).stdout
    lines = [line for line in text.splitlines() if line.startswith("Learning curve")]
    assert len(lines) == 1 and "episodes 100–1000" in lines[0]
    bars = lines[0].split("): ", 1)[1].split(" ")[0]
    assert len(bars) == 10 and set(bars) <= set("▁▂▃▄▅▆▇█")


def test_until_converged_stops_early_and_says_so(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    result = runner.invoke(app, ["train", path, "--until-converged", "--episodes", "100000", "--json"])
    data = json.loads(result.stdout)
    assert data["convergence"]["episodes_run"] < 10_000 and data["convergence"]["max_error"] < 1e-3
    text = runner.invoke(
        app, ["train", path, "--until-converged", "--episodes", "100000", "--tol", "0.001", "--check-every", "50"]
    ).stdout
    assert "until converged (tol=0.001, check every 50)" in unwrapped(text).splitlines()[0]
    assert "stopped early, the table changed by less than 0.001 over the last 50 episodes (cap 100000)" in unwrapped(
        text
    )


@pytest.mark.parametrize("extra", [["--seeds", "2"], ["--check-every", "50"]])
def test_seeds_and_report_headers_name_the_check_window(runner, workdir, extra):
    # train --seeds and report's page said "check every None": the header names the window used.
    path = copy_apartment(workdir, "seven_rooms")
    window = "50" if "--check-every" in extra else "100"
    text = runner.invoke(app, ["train", path, "--until-converged", "--no-save", *extra]).stdout
    assert f"until converged (tol=0.0001, check every {window})" in unwrapped(text).splitlines()[0]
    page = workdir / "run.html"
    result = runner.invoke(app, ["report", path, "--until-converged", "--no-save", "--out", str(page), *extra])
    assert result.exit_code == 0, result.output
    html = page.read_text(encoding="utf-8")
    assert f"check every {window})" in html and "check every None" not in html


def test_exploration_flags_show_in_the_settings_line_and_change_the_run(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    text = runner.invoke(
        app,
        [
            "train",
            path,
            "--epsilon",
            "0.9",
            "--epsilon-decay",
            "linear",
            "--epsilon-min",
            "0.1",
            "--alpha-decay",
            "exponential",
            "--alpha-min",
            "0.2",
        ],
    ).stdout
    assert (
        unwrapped(text)
        .splitlines()[0]
        .endswith("alpha=0.8→0.2 exponential gamma=0.95 episodes=1000 max_steps=100 seed=0 epsilon=0.9→0.1 linear")
    )
    file = workdir / path
    file.write_text(file.read_text(encoding="utf-8") + "  epsilon: 0.5\n", encoding="utf-8")
    from_file = json.loads(runner.invoke(app, ["train", path, "--json", "--no-save"]).stdout)
    uniform = json.loads(runner.invoke(app, ["train", path, "--json", "--no-save", "--epsilon", "1"]).stdout)
    greedy = json.loads(runner.invoke(app, ["train", path, "--json", "--no-save", "--epsilon", "0.2"]).stdout)
    from dusty_cli import run
    from dusty_cli.text.render import training_json

    assert from_file["settings"]["epsilon"] == 0.5 and uniform["settings"]["epsilon"] == 1.0
    assert uniform["q"] == training_json(run.train(file, {"epsilon": 1.0}))["q"] != from_file["q"]
    assert greedy["q"] == training_json(run.train(file, {"epsilon": 0.2}))["q"]
    assert len({from_file["steps"], uniform["steps"], greedy["steps"]}) == 3


def test_exploration_settings_can_come_from_the_file(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    file = workdir / path
    file.write_text(file.read_text() + "  epsilon: 0.5\n  epsilon_decay: exponential\n  until_converged: true\n")
    result = runner.invoke(app, ["train", path, "--json"])
    assert result.exit_code == 0, result.stderr
    settings = json.loads(result.stdout)["settings"]
    assert (settings["epsilon"], settings["epsilon_decay"], settings["until_converged"]) == (0.5, "exponential", True)


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--epsilon", "1.5"], "epsilon must be a number in [0, 1], not 1.5"),
        (["--epsilon", "nan"], "epsilon must be a number in [0, 1], not nan"),
        (["--epsilon-decay", "cubic"], "epsilon_decay must be one of none, linear, exponential, not 'cubic'"),
        (["--tol", "0"], "tol must be a number in (0, 1), not 0"),
        (["--tol", "x"], "tol must be a number in (0, 1), not 'x'"),
        (["--check-every", "0"], "check_every must be a whole number of at least 1, not 0"),
    ],
)
def test_bad_exploration_flags_exit_2_naming_the_range(runner, workdir, flags, message):
    result = runner.invoke(app, ["train", copy_apartment(workdir, "seven_rooms"), *flags])
    assert result.exit_code == 2
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_inconsistent_schedule_flags_exit_2(runner, workdir):
    result = runner.invoke(
        app, ["train", copy_apartment(workdir, "seven_rooms"), "--epsilon", "0.01", "--epsilon-decay", "linear"]
    )
    assert result.exit_code == 2
    assert result.stderr == "dusty: error: epsilon_min (0.05) must not exceed epsilon (0.01) when epsilon decays\n"


def test_seeds_reports_how_many_runs_are_optimal_and_the_spread(runner, workdir):
    from dusty_cli.learning.solver import compare, solve
    from dusty_cli.learning.trainer import train
    from dusty_cli.model.apartment import load_apartment
    from dusty_cli.model.settings import Settings

    path = copy_apartment(workdir, "seven_rooms")
    result = runner.invoke(app, ["train", path, "--seeds", "4", "--episodes", "60", "--json"])
    assert result.exit_code == 0
    data = json.loads(result.stdout)["seeds"]
    assert data["runs"] == 4 and data["spawned_from"] == 0
    apartment = load_apartment(workdir / path)
    exact = solve(apartment.rewards, 0.95).q
    expected = [
        compare(apartment.rewards, train(apartment.rewards, Settings(episodes=60), seed=child).q, exact, 60)
        for child in np.random.SeedSequence(0).spawn(4)
    ]
    assert [run["max_error"] for run in data["per_run"]] == [run.max_error for run in expected]
    assert data["optimal_runs"] == sum(run.optimal_rooms == 7 for run in expected)
    assert data["max_error"]["min"] == min(run.max_error for run in expected)
    assert not (workdir / ".dusty").exists()
    text = runner.invoke(app, ["train", path, "--seeds", "4", "--episodes", "60"]).stdout
    assert "4 runs, streams from SeedSequence(0).spawn(4); nothing saved." in text
    assert f"Optimal from every room in {data['optimal_runs']} of 4 runs." in text
