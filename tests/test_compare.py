"""dusty compare, the learner and slip on the command line, and the run layer's comparison report."""

import json

import numpy as np
import pytest
from conftest import unwrapped
from rich.console import Console

from dusty_cli import run
from dusty_cli.cli import app
from dusty_cli.learning.solver import compare, reference, solve
from dusty_cli.learning.trainer import train
from dusty_cli.learning.values import max_error, normalize
from dusty_cli.model.apartment import parse_apartment
from dusty_cli.model.settings import Settings
from dusty_cli.text.compare import compare_json, print_compare

WET = "name: wet\nrooms: [a, b, c, d]\ndoors: [[a, b], [b, c], [c, d], [a, c]]\ndusty: [d]\nslip: 0.2\n"
FLAGS = {"episodes": 400, "epsilon": 0.3}


@pytest.fixture
def wet(workdir):
    (workdir / "wet.yaml").write_text(WET, encoding="utf-8")
    return "wet.yaml"


def test_compare_runs_every_learner_on_the_same_spawned_streams(workdir, wet):
    report = run.compare_learners(wet, FLAGS, ("q", "sarsa", "double-q"), 3)
    apartment = parse_apartment(WET)
    rewards = apartment.rewards
    q_star = solve(rewards, 0.95, slip=0.2)
    assert [runs.learner for runs in report.learners] == ["q", "sarsa", "double-q"]
    assert report.count == 3 and report.reaching_rooms == 4 and report.cannot_reach == 0
    for runs in report.learners:
        settings = Settings(learner=runs.learner, **FLAGS)
        own, name = reference(rewards, settings, 0.2)
        assert runs.reference == name
        for index, child in enumerate(np.random.SeedSequence(0).spawn(3)):
            training = train(rewards, settings, slip=0.2, seed=child, returns=True)
            judged = compare(rewards, training.q, q_star.q, training.episodes, apartment.dusty)
            assert runs.numbers(index) == {
                "max_error": max_error(normalize(training.q), normalize(own.q)),
                "max_error_q_star": max_error(normalize(training.q), normalize(q_star.q)),
                "optimal_rooms": judged.optimal_rooms,
                "episodes_run": training.episodes,
                "mean_return": training.earned / training.episodes,
            }
    assert report.learners[1].reference == "the epsilon-greedy fixed point (epsilon=0.3)"


def test_compare_text_names_every_learner_in_one_table(workdir, wet):
    report = run.compare_learners(wet, FLAGS, ("q", "sarsa", "expected-sarsa", "double-q"), 2)
    console = Console(width=100, no_color=True, record=True)
    print_compare(console, report)
    lines = unwrapped(console.export_text()).splitlines()
    assert lines[0] == (
        "wet: 4 rooms, 4 doors, dust in d | alpha=0.8 gamma=0.95 episodes=400 max_steps=100 seed=0 epsilon=0.3 slip=0.2"
    )
    assert lines[1] == "2 runs per learner, the same streams for each: SeedSequence(0).spawn(2); nothing saved."
    spread_at = lines.index("Spread over the runs (min – max)")
    names = ("q", "sarsa", "expected-sarsa", "double-q")
    medians = {
        line.split()[0]: line.split() for line in lines[3:spread_at] if line.split() and line.split()[0] in names
    }
    spreads = {line.split()[0]: line.split() for line in lines[spread_at:] if line.split() and line.split()[0] in names}
    assert list(medians) == list(spreads) == list(names)
    for runs in report.learners:
        low, middle, high = float(runs.max_error.min()), float(np.median(runs.max_error)), float(runs.max_error.max())
        assert medians[runs.learner][1:5] == [str(report.optimal_runs(runs)), "of", "2", f"{middle:.4f}"]
        assert spreads[runs.learner][1:4] == [f"{low:.4f}", "–", f"{high:.4f}"]
    assert "sarsa's own reference: the epsilon-greedy fixed point (epsilon=0.3)." in lines


def test_compare_command_text_and_json(runner, workdir, wet):
    text = runner.invoke(app, ["compare", wet, "--episodes", "300", "--seeds", "2", "--learners", "q,expected-sarsa"])
    assert text.exit_code == 0, text.output
    assert text.stderr == ""
    assert "expected-sarsa" in text.stdout and "double-q" not in text.stdout
    as_json = runner.invoke(
        app, ["compare", wet, "--episodes", "300", "--seeds", "2", "--learners", "q,expected-sarsa", "--json"]
    )
    data = json.loads(as_json.stdout)
    assert [entry["learner"] for entry in data["learners"]] == ["q", "expected-sarsa"]
    assert data["runs"] == 2 and data["slip"] == 0.2 and "learner" not in data["settings"]
    report = run.compare_learners(wet, {"episodes": 300}, ("q", "expected-sarsa"), 2)
    assert data == json.loads(json.dumps(compare_json(report)))
    assert [len(entry["per_run"]) for entry in data["learners"]] == [2, 2]


@pytest.mark.parametrize(
    ("learners", "message"),
    [
        (
            "q,foo",
            "dusty: error: --learners names an unknown learner 'foo'; use some of q,sarsa,expected-sarsa,double-q\n",
        ),
        ("q,sarsa,q", "dusty: error: --learners names 'q' twice; name each learner once\n"),
        (" , ", "dusty: error: --learners names no learner; give some of q,sarsa,expected-sarsa,double-q\n"),
    ],
)
def test_compare_refuses_a_bad_learner_list(runner, workdir, wet, learners, message):
    result = runner.invoke(app, ["compare", wet, "--learners", learners])
    assert (result.exit_code, result.stderr, result.stdout) == (2, message, "")


def test_an_unknown_learner_flag_is_a_usage_error(runner, workdir, wet):
    result = runner.invoke(app, ["train", wet, "--learner", "sarsa2"])
    assert result.exit_code == 2
    assert result.stderr == (
        "dusty train: error: Invalid value for '--learner': learner must be one of q, sarsa, expected-sarsa, double-q, "
        "not 'sarsa2' (see 'dusty train --help')\n"
    )


def test_train_names_the_learner_and_the_slip_on_its_first_line(runner, workdir, wet):
    result = runner.invoke(app, ["train", wet, "--learner", "sarsa", "--episodes", "300", "--no-save"])
    assert result.exit_code == 0, result.output
    lines = unwrapped(result.stdout).splitlines()
    assert lines[0] == (
        "wet: 4 rooms, 4 doors, dust in d | alpha=0.8 gamma=0.95 episodes=300 max_steps=100 seed=0 "
        "epsilon=1 learner=sarsa slip=0.2"
    )
    assert (
        "The errors are measured against the epsilon-greedy fixed point (epsilon=1), the table sarsa converges "
        "to; the routes are marked against Q*."
    ) in lines
    (workdir / "dry.yaml").write_text(WET.replace("slip: 0.2\n", ""), encoding="utf-8")
    plain = runner.invoke(app, ["train", "dry.yaml", "--episodes", "300", "--no-save"])
    assert unwrapped(plain.stdout).splitlines()[0].endswith("seed=0 epsilon=1")
    assert "measured against" not in plain.stdout


def test_a_per_room_slip_is_summed_up_on_the_first_line(runner, workdir):
    (workdir / "flat.yaml").write_text(WET.replace("slip: 0.2", "slip: {A: 0.3, c: 0.1}"), encoding="utf-8")
    result = runner.invoke(app, ["train", "flat.yaml", "--episodes", "50", "--no-save"])
    assert unwrapped(result.stdout).splitlines()[0].endswith("epsilon=1 slip=up to 0.3 in 2 rooms")


def test_solve_and_train_use_the_slippery_floor(runner, workdir, wet):
    rewards = parse_apartment(WET).rewards
    solved = json.loads(runner.invoke(app, ["solve", wet, "--json"]).stdout)
    expected = normalize(solve(rewards, 0.95, slip=0.2).q)
    table = solved["q"]
    source = rewards.source()
    names = ["a", "b", "c", "d"]
    assert np.allclose(
        [table[names[s]][names[t]] for s, t in zip(source, rewards.target)], expected, rtol=0, atol=1e-10
    )  # solve --json rounds to the 10 decimals its stopping rule guarantees at gamma 0.95
    assert not np.allclose(expected, normalize(solve(rewards, 0.95).q), rtol=0, atol=1e-3)
    trained = json.loads(runner.invoke(app, ["train", wet, "--episodes", "200", "--json", "--no-save"]).stdout)
    assert trained["steps"] == train(rewards, Settings(episodes=200), slip=0.2).steps


def test_show_tells_the_slip(runner, workdir, wet):
    text = runner.invoke(app, ["show", wet])
    assert (
        unwrapped(text.stdout).splitlines()[0] == "wet (wet.yaml): 4 rooms, 4 doors, dust in d, stay: false, slip: 0.2"
    )
    (workdir / "rooms.yaml").write_text(WET.replace("slip: 0.2", "slip: {B: 0.3}"), encoding="utf-8")
    data = json.loads(runner.invoke(app, ["show", "rooms.yaml", "--json"]).stdout)
    assert data["slip"] == {"b": 0.3}
    (workdir / "dry.yaml").write_text(WET.replace("slip: 0.2\n", ""), encoding="utf-8")
    assert "slip" not in json.loads(runner.invoke(app, ["show", "dry.yaml", "--json"]).stdout)


def test_on_a_slippery_floor_the_advice_recommends_a_decaying_alpha(runner, workdir, wet):
    result = runner.invoke(app, ["train", wet, "--episodes", "300", "--until-converged", "--no-save"])
    lines = unwrapped(result.stdout).splitlines()
    assert "Trained" in lines[1] and lines[1].endswith("reached the cap before the table settled (tol 0.0001).")
    advice = [line for line in lines if line.startswith("Advice: ")]
    assert advice == [
        "Advice: The table had not settled when the episode cap was reached; try --episodes 600 --max-steps 100 "
        "--alpha-decay exponential (on a slippery floor a constant alpha keeps the table moving for ever)."
    ]
    decaying = runner.invoke(
        app, ["train", wet, "--episodes", "300", "--until-converged", "--no-save", "--alpha-decay", "linear"]
    )
    assert "--alpha-decay exponential" not in decaying.stdout


@pytest.mark.parametrize("width", [44, 60, 80])
def test_compare_tables_fit_narrow_terminals_without_cutting_a_number(workdir, wet, width):
    report = run.compare_learners(wet, FLAGS, ("q", "sarsa", "expected-sarsa", "double-q"), 2)
    console = Console(width=width, no_color=True, record=True)
    print_compare(console, report)
    text = console.export_text()
    table_lines = text.split("Optimal runs:")[0].splitlines()
    assert all(len(line) <= width or " " not in line.strip() for line in table_lines) and "…" not in text
    for runs in report.learners:  # every median is printed whole, somewhere
        assert f"{float(np.median(runs.max_error_q_star)):.4f}" in text
        assert f"{float(np.median(runs.mean_return)):.4f}" in text


def test_compare_plot_draws_each_learners_median_curve_against_its_own_reference(runner, workdir, wet):
    import xml.etree.ElementTree as ET

    from dusty_cli.drawing.chart import median_curve

    args = ["compare", wet, "--episodes", "400", "--seeds", "3", "--learners", "q,sarsa", "--plot", "c.svg"]
    assert runner.invoke(app, args).exit_code == 0
    first = (workdir / "c.svg").read_bytes()
    assert runner.invoke(app, args).exit_code == 0 and (workdir / "c.svg").read_bytes() == first  # same bytes
    paths = {p.get("data-name"): p for p in ET.fromstring(first).iter("{http://www.w3.org/2000/svg}path")}
    assert set(paths) == {"q", "sarsa"}
    report = run.compare_learners(wet, {"episodes": 400}, ("q", "sarsa"), 3, keep_curves=True)
    for runs in report.learners:
        assert len(runs.curves) == 3 and all(len(curve) == 4 for curve in runs.curves)  # 400 episodes / 100
        points = paths[runs.learner].get("d").count(" L ") + 1
        assert points == len(median_curve(runs.curves))
    legend = [t.text for t in ET.fromstring(first).iter("{http://www.w3.org/2000/svg}text")]
    assert "q" in legend and "sarsa" in legend


def test_compare_plot_must_be_svg_or_png(runner, workdir, wet):
    result = runner.invoke(app, ["compare", wet, "--plot", "c.gif"])
    assert (result.exit_code, result.stderr) == (
        2,
        "dusty: error: --plot c.gif: the learning curve is written as SVG or PNG; end the name with .svg or .png\n",
    )


def same_runs(first, second) -> bool:
    arrays = ("max_error", "max_error_q_star", "optimal_rooms", "episodes_run", "mean_return")
    return (first.learner, first.reference, first.curves) == (second.learner, second.reference, second.curves) and all(
        np.array_equal(getattr(first, name), getattr(second, name)) for name in arrays
    )


@pytest.mark.parametrize("keep_curves", [False, True])
def test_compare_gives_the_same_report_in_two_processes_as_in_one(workdir, wet, keep_curves):
    learners = ("sarsa", "q", "expected-sarsa", "double-q")
    one = run.compare_learners(wet, FLAGS, learners, 5, keep_curves=keep_curves, jobs=1)
    two = run.compare_learners(wet, FLAGS, learners, 5, keep_curves=keep_curves, jobs=2)
    assert [r.learner for r in two.learners] == list(learners)
    assert all(same_runs(a, b) for a, b in zip(one.learners, two.learners, strict=True))
    assert (one.reaching_rooms, one.cannot_reach, one.window) == (two.reaching_rooms, two.cannot_reach, two.window)
    assert (one.learners[0].curves is not None) == keep_curves
    assert len({float(e) for r in one.learners for e in r.max_error}) > 1  # the runs differ, so the order is checked


@pytest.mark.parametrize("keep_curves", [False, True])
def test_compare_solves_each_fixed_point_once(workdir, wet, monkeypatch, keep_curves):
    from dusty_cli.run import comparing

    solved = []

    def counted(rewards, gamma, **options):
        solved.append(options.get("epsilon", 0.0))
        return solve(rewards, gamma, **options)

    monkeypatch.setattr(comparing, "exact_solution", counted)
    learners = ("q", "sarsa", "expected-sarsa", "double-q")
    report = run.compare_learners(wet, FLAGS, learners, 2, keep_curves=keep_curves, jobs=1)
    assert sorted(solved) == [0.0, 0.3]  # Q*, and the epsilon-greedy point SARSA and Expected SARSA share
    assert [r.reference for r in report.learners] == ["Q*", *["the epsilon-greedy fixed point (epsilon=0.3)"] * 2, "Q*"]
