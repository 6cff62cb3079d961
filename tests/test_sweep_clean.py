"""dusty sweep --clean all|first, and clean in a sweep file's settings: the rule is part of each run's key.

The flat has three dusty rooms around a hallway, so a tour (``clean: all``) and the first dust
(``clean: first``) learn different tables; few episodes keep each sweep well under a second.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import TOUR_FLAT

from dusty_cli import run
from dusty_cli import sweeps as sweeps
from dusty_cli.cli import app

FLAT = "name: flat\n" + TOUR_FLAT
SWEEP = "apartments: [flat.yaml]\nsettings:\n  alpha: 0.5\n  episodes: 20\nseeds: 3\n"
FLAGS = {"alpha": 0.5, "episodes": 20}


@pytest.fixture
def folder(tmp_path, monkeypatch) -> Path:
    (tmp_path / "flat.yaml").write_text(FLAT, encoding="utf-8")
    (tmp_path / "tour.yaml").write_text(FLAT + "clean: all\n", encoding="utf-8")
    (tmp_path / "sweep.yaml").write_text(SWEEP, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def lines(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]


def sweep(runner, *args: str):
    return runner.invoke(app, ["sweep", "sweep.yaml", "--jobs", "1", *args])


def test_clean_all_runs_are_the_runs_of_train_seeds_clean_all(runner, folder):
    result = sweep(runner, "--clean", "all")
    assert result.exit_code == 0, result.output
    assert result.stdout.startswith(
        "Sweep sweep.yaml: 1 apartment x 1 combination x 3 seeds = 3 runs.\n"
        "Ran 3 runs; 0 were in the results file already.\n"
        "In every combination: alpha=0.5, episodes=20, clean=all.\n"
    )
    found = lines(folder / "sweep.results.jsonl")
    assert [line["clean"] for line in found] == ["all"] * 3
    assert list(found[0])[:5] == ["key", "apartment", "settings", "clean", "seed_index"]
    tours = run.train_seeds("flat.yaml", FLAGS, 3, clean="all")
    firsts = run.train_seeds("flat.yaml", FLAGS, 3)
    trained = runner.invoke(app, ["train", "flat.yaml", "--clean", "all", "--seeds", "3", "--json", *_flags()])
    assert trained.exit_code == 0, trained.output
    per_run = json.loads(trained.stdout)["seeds"]["per_run"]
    for line in found:
        index = line["seed_index"]
        assert line["max_error"] == tours.numbers(index)["max_error"] == per_run[index]["max_error"]
        assert line["optimal_rooms"] == per_run[index]["optimal_rooms"]
        assert line["max_error"] != firsts.numbers(index)["max_error"]  # the rule changed what was learned


def _flags() -> list[str]:
    return ["--alpha", "0.5", "--episodes", "20"]


def test_the_file_s_clean_all_gives_the_same_numbers_as_the_flag(runner, folder):
    assert sweep(runner, "--clean", "all").exit_code == 0
    (folder / "sweep.yaml").write_text(SWEEP.replace("flat.yaml", "tour.yaml"), encoding="utf-8")
    result = sweep(runner, "--out", "tour.jsonl")
    assert result.exit_code == 0, result.output
    by_flag, by_file = lines(folder / "sweep.results.jsonl"), lines(folder / "tour.jsonl")
    assert all("clean" not in line for line in by_file)  # the apartment file's own rule is not written
    numbers = sorted((line["seed_index"], line["max_error"], line["steps"]) for line in by_flag)
    assert numbers == sorted((line["seed_index"], line["max_error"], line["steps"]) for line in by_file)


def test_resuming_with_the_other_rule_runs_new_runs_and_never_mixes_them(runner, folder):
    plain = sweep(runner)
    assert plain.exit_code == 0, plain.output
    assert "clean" not in plain.stdout
    before = (folder / "sweep.results.jsonl").read_bytes()
    assert all("clean" not in line for line in lines(folder / "sweep.results.jsonl"))
    checked = sweep(runner, "--check", "--clean", "all")
    assert checked.exit_code == 0, checked.output
    assert "  clean: all\n" in checked.stdout
    assert checked.stdout.rstrip().endswith("Results: sweep.results.jsonl holds 0 of the 3 runs; nothing was run.")
    tours = sweep(runner, "--clean", "all", "--json")
    assert tours.exit_code == 0, tours.output
    data = json.loads(tours.stdout)
    assert (data["ran"], data["skipped"]) == (3, 0)
    assert [row["settings"] for row in data["summary"]] == [{"alpha": 0.5, "episodes": 20, "clean": "all"}]
    found = lines(folder / "sweep.results.jsonl")
    assert sorted(line.get("clean", "first") for line in found) == ["all"] * 3 + ["first"] * 3
    assert len({line["key"] for line in found}) == 6
    # the summary of each rule reads its own runs only: as a fresh sweep of that rule alone
    alone = sweep(runner, "--clean", "all", "--json", "--out", "alone.jsonl")
    assert json.loads(alone.stdout)["summary"] == data["summary"]
    first = sweep(runner, "--clean", "first", "--json")
    assert (json.loads(first.stdout)["ran"], json.loads(first.stdout)["skipped"]) == (0, 3)
    again = sweep(runner)
    assert again.stdout.splitlines()[1] == "Ran 0 runs; 3 were in the results file already."
    assert sweep(runner, "--check").stdout.rstrip().endswith("holds 3 of the 3 runs; nothing was run.")
    assert (
        sweep(runner, "--check", "--clean", "all").stdout.rstrip().endswith("holds 3 of the 3 runs; nothing was run.")
    )
    after = (folder / "sweep.results.jsonl").read_bytes().splitlines(keepends=True)
    assert set(before.splitlines(keepends=True)) <= set(after)  # the first-dust lines are kept as they were


def test_a_bad_rule_is_a_usage_error(runner, folder):
    result = sweep(runner, "--clean", "some")
    assert result.exit_code == 2
    assert "Invalid value for '--clean': 'some' is not one of 'first', 'all'." in result.stderr
    assert not (folder / "sweep.results.jsonl").exists()


def test_clean_all_on_an_apartment_that_stays_is_refused_before_anything_runs(runner, folder):
    (folder / "flat.yaml").write_text(FLAT.replace("name: flat\n", "name: flat\nstay: true\n"), encoding="utf-8")
    result = sweep(runner, "--clean", "all")
    assert result.exit_code == 2
    assert result.stderr == (
        "dusty: error: --clean all: flat.yaml has 'stay: true', which a tour cannot use (it ends once all is "
        "clean); remove 'stay' from the file or leave out --clean all\n"
    )
    assert not (folder / "sweep.results.jsonl").exists()


def test_the_flag_and_the_file_s_clean_do_not_go_together(runner, folder):
    swept = SWEEP.replace("  episodes: 20\n", "  episodes: 20\n  clean: [first, all]\n")
    (folder / "sweep.yaml").write_text(swept, encoding="utf-8")
    result = sweep(runner, "--clean", "first")
    assert result.exit_code == 2
    assert result.stderr == (
        "dusty: error: --clean first: sweep.yaml:5:10: the sweep file lists clean in its settings already; "
        "leave out --clean, or clean in the file\n"
    )


def test_clean_in_the_settings_sweeps_both_rules(runner, folder):
    assert sweep(runner).exit_code == 0  # the first-dust runs, written before the rule could be swept
    (folder / "sweep.yaml").write_text(
        SWEEP.replace("  episodes: 20\n", "  episodes: 20\n  clean: [first, all]\n"), encoding="utf-8"
    )
    result = sweep(runner)
    assert result.exit_code == 0, result.output
    out = result.stdout.splitlines()
    assert out[:3] == [
        "Sweep sweep.yaml: 1 apartment x 2 combinations x 3 seeds = 6 runs.",
        "Ran 3 runs; 3 were in the results file already.",
        "In every combination: alpha=0.5, episodes=20.",
    ]
    header = next(line for line in out if line.startswith("┃"))
    assert header.strip("┃").split("┃")[0].strip() == "clean"
    rows = [line.strip("│").split("│")[0].strip() for line in out if line.startswith("│")]
    assert rows == ["first", "all"]
    found = lines(folder / "sweep.results.jsonl")
    assert sorted(line.get("clean", "-") for line in found) == ["-"] * 3 + ["all"] * 3
    # on a file that says clean: all, the first-dust runs are the ones that name their rule
    (folder / "sweep.yaml").write_text(
        SWEEP.replace("flat.yaml", "tour.yaml").replace("  episodes: 20\n", "  episodes: 20\n  clean: [first, all]\n"),
        encoding="utf-8",
    )
    assert sweep(runner, "--out", "tour.jsonl").exit_code == 0
    on_tour = lines(folder / "tour.jsonl")
    assert sorted(line.get("clean", "-") for line in on_tour) == ["-"] * 3 + ["first"] * 3
    same = {(line.get("clean", "first"), line["seed_index"]): line["max_error"] for line in found}
    assert same == {(line.get("clean", "all"), line["seed_index"]): line["max_error"] for line in on_tour}


def test_a_dask_cluster_carries_the_rule(folder):
    distributed = pytest.importorskip("distributed")
    local = sweeps.sweep("sweep.yaml", jobs=1, clean="all", out="local.jsonl")
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        remote = sweeps.sweep("sweep.yaml", scheduler=cluster.scheduler_address, clean="all", out="dask.jsonl")
    assert remote.ran == local.ran == 3
    assert (folder / "dask.jsonl").read_bytes() == (folder / "local.jsonl").read_bytes()
    tours = run.train_seeds("flat.yaml", FLAGS, 3, clean="all")
    for line in lines(folder / "dask.jsonl"):
        assert line["clean"] == "all" and line["max_error"] == tours.numbers(line["seed_index"])["max_error"]
    assert remote.summary == local.summary


def test_clean_all_in_the_settings_on_an_apartment_that_stays_is_refused_at_its_place(folder):
    (folder / "flat.yaml").write_text(FLAT.replace("name: flat\n", "name: flat\nstay: true\n"), encoding="utf-8")
    (folder / "sweep.yaml").write_text(
        SWEEP.replace("  episodes: 20\n", "  episodes: 20\n  clean: [first, all]\n"), encoding="utf-8"
    )
    with pytest.raises(sweeps.SweepError) as raised:
        sweeps.load_sweep("sweep.yaml")
    assert str(raised.value) == (
        "sweep.yaml:5:10: in 'settings': clean all does not work on flat.yaml: it has 'stay: true', which a tour "
        "cannot use (it ends once all is clean); remove 'stay' from the file or sweep only clean: first"
    )
    (folder / "sweep.yaml").write_text(SWEEP.replace("  episodes: 20\n", "  episodes: 20\n  clean: first\n"))
    assert sweeps.load_sweep("sweep.yaml").runs == 3  # the first dust works with stay
