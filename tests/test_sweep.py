"""dusty sweep: the runs are train --seeds' runs, the results file is the same bytes whatever ran it, and it resumes.

Tiny apartments and few episodes keep every sweep here well under a second. The process-pool
and Dask cases compare their results file byte for byte with a sequential (one job) run.
"""

from __future__ import annotations

import json
import random
import shutil
import statistics
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest
from conftest import ROOT

from dusty_cli import run
from dusty_cli import sweeps as sweeps
from dusty_cli.cli import app
from dusty_cli.errors import UsageError
from dusty_cli.model.apartment import parse_apartment
from dusty_cli.sweeps import local
from dusty_cli.sweeps import results as results_module

TRIANGLE = "name: triangle\nrooms: [a, b, c]\ndoors: [[a, b], [b, c]]\ndusty: [c]\n"
SQUARE = (
    "name: square\nrooms: [a, b, c, d]\ndoors: [[a, b], [b, c], [c, d], [d, a]]\ndusty: [a]\ntraining:\n  gamma: 0.8\n"
)
SWEEP = """\
apartments:
  - flats/*.yaml
  - {generate: grid, width: 2, height: 2, seed: 1}
settings:
  alpha: [0.5, 0.9]
  episodes: 30
seeds: 3
"""
RUNS = 3 * 2 * 3


def make_sweep(folder: Path, text: str = SWEEP) -> Path:
    (folder / "flats").mkdir(exist_ok=True)
    (folder / "flats" / "triangle.yaml").write_text(TRIANGLE, encoding="utf-8")
    (folder / "flats" / "square.yaml").write_text(SQUARE, encoding="utf-8")
    path = folder / "sweep.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture
def sweep_file(tmp_path) -> Path:
    return make_sweep(tmp_path)


@pytest.fixture(scope="module")
def sequential(tmp_path_factory) -> bytes:
    """The results file of the sweep run in this process, one job."""
    path = make_sweep(tmp_path_factory.mktemp("sequential"))
    report = sweeps.sweep(path, jobs=1)
    assert (report.ran, report.skipped) == (RUNS, 0)
    return Path(report.results).read_bytes()


def run_key(digest: str, settings, seed_index: int) -> str:
    """A run's key as docs/sweeps.md defines it: SHA-256 of the apartment's digest, the settings, the seed index."""
    import hashlib

    text = json.dumps({"apartment": digest, "settings": settings.as_dict()}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(f"{text}|{seed_index}".encode()).hexdigest()[:32]


def lines(data: bytes) -> list[dict]:
    return [json.loads(line) for line in data.decode("utf-8").splitlines()]


def test_the_plan_is_the_product_of_apartments_settings_and_seeds(sweep_file):
    plan = sweeps.load_sweep(sweep_file)
    assert [place.apartment.name for place in plan.apartments] == ["square", "triangle", "2 x 2 grid"]
    assert [place.path for place in plan.apartments] == ["flats/square.yaml", "flats/triangle.yaml", None]
    assert plan.apartments[2].generated == "dusty generate grid 2 2 --seed 1 --dusty 1"
    assert list(plan.combinations) == [{"alpha": 0.5, "episodes": 30}, {"alpha": 0.9, "episodes": 30}]
    assert plan.runs == RUNS == len(list(plan.specs())) == len({spec.key for spec in plan.specs()})
    # the apartment file's training section applies under the sweep's settings
    assert [plan.settings_of(0, c).gamma for c in range(2)] == [0.8, 0.8]
    settings = [plan.settings_of(1, c) for c in range(2)]
    assert [(s.alpha, s.gamma, s.episodes) for s in settings] == [(0.5, 0.95, 30), (0.9, 0.95, 30)]


def test_each_run_is_the_run_of_train_seeds(sequential, sweep_file):
    plan = sweeps.load_sweep(sweep_file)
    found = {}
    for line in lines(sequential):
        found[(line["apartment"]["sha256"], line["settings"]["alpha"], line["seed_index"])] = line
    assert len(found) == RUNS
    for place in plan.apartments:
        for alpha in (0.5, 0.9):
            seeds = run.train_seeds(place.apartment, {"alpha": alpha, "episodes": 30}, 3)
            for index in range(seeds.count):
                line, expected = found[(place.apartment.digest, alpha, index)], seeds.numbers(index)
                assert line["max_error"] == expected["max_error"]
                assert line["optimal_rooms"] == expected["optimal_rooms"]
                assert line["rooms"] == expected["rooms"] and line["cannot_reach"] == expected["cannot_reach"]
                assert line["episodes_run"] == expected["episodes_run"] == 30


def test_a_run_is_the_same_whatever_the_number_of_seeds(sweep_file):
    apartment = sweeps.load_sweep(sweep_file).apartments[1].apartment
    one = run.sweep_run(apartment, {"episodes": 30}, 2, 3)
    assert one == run.sweep_run(apartment, {"episodes": 30}, 2, 50)
    assert one.max_error == run.train_seeds(apartment, {"episodes": 30}, 3).numbers(2)["max_error"]
    with pytest.raises(UsageError, match=r"^seed index 3 is not one of the 3 runs \(0 to 2\)$"):
        run.sweep_run(apartment, {"episodes": 30}, 3, 3)


def test_spawned_child_is_the_spawned_stream():
    import numpy as np

    children = np.random.SeedSequence(7).spawn(5)
    for index, child in enumerate(children):
        mine = run.spawned_child(7, index)
        assert mine.generate_state(4).tolist() == child.generate_state(4).tolist()


def test_the_results_file_holds_only_run_lines_sorted_by_key(sequential):
    found = lines(sequential)
    keys = [line["key"] for line in found]
    assert keys == sorted(keys) and len(set(keys)) == RUNS
    assert sequential.decode().splitlines() == sorted(sequential.decode().splitlines())
    first = found[0]
    assert list(first) == [
        "key",
        "apartment",
        "settings",
        "seed_index",
        "steps",
        "episodes_run",
        "stopped_early",
        "max_error",
        "max_error_q_star",
        "optimal_rooms",
        "rooms",
        "cannot_reach",
        "all_optimal",
    ]
    assert set(first["apartment"]) >= {"name", "path", "sha256"}
    assert not any("seconds" in line or "worker" in line for line in found)


def test_the_key_is_a_hash_of_apartment_settings_and_seed_index(sequential, sweep_file):
    plan = sweeps.load_sweep(sweep_file)
    for line in lines(sequential):
        place = next(p for p in plan.apartments if p.digest == line["apartment"]["sha256"])
        settings = run.settings_for(place.apartment, {"alpha": line["settings"]["alpha"], "episodes": 30})
        assert line["key"] == run_key(place.digest, settings, line["seed_index"])


def test_timings_go_to_the_side_file(sweep_file):
    report = sweeps.sweep(sweep_file, jobs=1)
    assert report.times == str(sweep_file.with_name("sweep.results.times.jsonl"))
    times = lines(Path(report.times).read_bytes())
    assert len(times) == RUNS and all(t["seconds"] >= 0 for t in times)
    assert {t["key"] for t in times} == {line["key"] for line in lines(Path(report.results).read_bytes())}


def test_two_local_jobs_write_the_same_bytes(sequential, sweep_file, tmp_path):
    report = sweeps.sweep(sweep_file, jobs=2, out=tmp_path / "two.jsonl")
    assert report.ran == RUNS
    assert (tmp_path / "two.jsonl").read_bytes() == sequential


def test_a_dask_cluster_writes_the_same_bytes(sequential, sweep_file, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        by_address = sweeps.sweep(sweep_file, scheduler=cluster.scheduler_address, out=tmp_path / "dask.jsonl")
        with distributed.Client(cluster, set_as_default=False) as client:
            by_client = sweeps.sweep(sweep_file, scheduler=client, out=tmp_path / "client.jsonl")
    assert by_address.ran == by_client.ran == RUNS
    assert (tmp_path / "dask.jsonl").read_bytes() == sequential
    assert (tmp_path / "client.jsonl").read_bytes() == sequential
    assert by_address.summary == sweeps.sweep(sweep_file, jobs=1, out=tmp_path / "dask.jsonl").summary


def test_the_order_runs_finish_in_changes_nothing(sequential, tmp_path, monkeypatch):
    shuffled = sequential.decode().splitlines(keepends=True)
    random.Random(3).shuffle(shuffled)
    results = tmp_path / "shuffled.jsonl"
    results.write_text("".join(shuffled + shuffled[:4]), encoding="utf-8")  # and a run written twice
    monkeypatch.setattr(results_module, "SORT_CHUNK_LINES", 5)  # the external sort: four chunks merged
    sweeps.finish(results)
    assert results.read_bytes() == sequential


def test_a_rerun_skips_every_run_in_the_file(sequential, sweep_file):
    results = sweep_file.with_name("sweep.results.jsonl")
    results.write_bytes(sequential)
    report = sweeps.sweep(sweep_file, jobs=1)
    assert (report.ran, report.skipped) == (0, RUNS)
    assert results.read_bytes() == sequential


def test_resume_after_a_crash_drops_the_torn_line_and_runs_the_rest(sequential, sweep_file):
    kept = sequential.decode().splitlines(keepends=True)
    random.Random(1).shuffle(kept)  # a crash leaves lines in the order they finished, the last one torn
    results = sweep_file.with_name("sweep.results.jsonl")
    results.write_text("".join(kept[:7]) + kept[7][:50], encoding="utf-8")
    report = sweeps.sweep(sweep_file, jobs=1)
    assert (report.ran, report.skipped) == (RUNS - 7, 7)
    assert results.read_bytes() == sequential


def test_ctrl_c_keeps_the_finished_runs_and_the_rerun_completes_them(sequential, sweep_file):
    calls = []

    def progress(total):
        def told(done):
            calls.append((total, done))
            if len(calls) == 2:
                raise KeyboardInterrupt

        return told

    with pytest.raises(KeyboardInterrupt):
        sweeps.sweep(sweep_file, jobs=1, progress=progress)
    results = sweep_file.with_name("sweep.results.jsonl")
    partial = results.read_bytes().decode().splitlines(keepends=True)
    assert len(partial) == calls[1][1] < RUNS  # every finished batch is in the file, sorted, whole lines
    assert set(partial) <= set(sequential.decode().splitlines(keepends=True)) and partial == sorted(partial)
    report = sweeps.sweep(sweep_file, jobs=1)
    assert (report.ran, report.skipped) == (RUNS - len(partial), len(partial))
    assert results.read_bytes() == sequential


def test_progress_counts_runs(sweep_file):
    told = []
    sweeps.sweep(sweep_file, jobs=1, progress=lambda total: lambda done: told.append((total, done)))
    assert told[-1] == (RUNS, RUNS) and [done for _, done in told] == sorted(done for _, done in told)


def test_more_seeds_reuse_the_runs_done(sequential, sweep_file):
    sweep_file.with_name("sweep.results.jsonl").write_bytes(sequential)
    sweep_file.write_text(SWEEP.replace("seeds: 3", "seeds: 4"), encoding="utf-8")
    report = sweeps.sweep(sweep_file, jobs=1)
    assert (report.ran, report.skipped) == (6, RUNS)


def test_the_summary_per_combination(sequential, sweep_file):
    sweep_file.with_name("sweep.results.jsonl").write_bytes(sequential)
    report = sweeps.sweep(sweep_file, jobs=1)
    for summary in report.summary:
        mine = [line for line in lines(sequential) if line["settings"]["alpha"] == summary.settings["alpha"]]
        errors = [line["max_error"] for line in mine]
        assert summary.runs == 9
        assert summary.optimal_runs == sum(line["all_optimal"] for line in mine)
        assert summary.max_error_median == statistics.median(errors)
        assert (summary.max_error_min, summary.max_error_max) == (min(errors), max(errors))
        assert summary.episodes_median == 30


def _peak(call) -> int:
    tracemalloc.start()
    try:
        call()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_memory_stays_flat_in_the_number_of_runs(tmp_path, monkeypatch):
    """Running and summarizing hold no run's result; the final sort is measured apart (below).

    What is measured is the sweep's machinery (plan, batches, engine, results file, summary), so each
    run hands back one real run's outcome instead of training again: 2,000 runs take a moment.
    """
    triangle = parse_apartment(TRIANGLE)
    outcome = sweeps.outcome_of(run.sweep_run(triangle, {"episodes": 2}, 0, 1))
    # each run says it took 1 ms, so batches get BATCH_SECONDS / 1 ms runs in both sweeps: what is in
    # flight is one batch, whatever the number of runs
    monkeypatch.setattr(
        local, "run_batch", lambda payload, batch, seeds, kernel: [(key, outcome, 0.001, "here") for key, *_ in batch]
    )
    monkeypatch.setattr(results_module, "finish", lambda results: None)

    def peaks(seeds: int, name: str = "measured") -> tuple[int, int]:
        folder = tmp_path / f"{name}-{seeds}"
        folder.mkdir()
        path = make_sweep(folder, f"apartments: [flats/triangle.yaml]\nsettings: {{episodes: 2}}\nseeds: {seeds}\n")
        plan, results = sweeps.load_sweep(path), folder / "results.jsonl"
        running = _peak(lambda: sweeps.execute(plan, results, engine=sweeps.LocalEngine(1)))
        summary = []
        summarizing = _peak(lambda: summary.extend(sweeps.summarize(plan, results)))
        assert summary[0].runs == seeds and len(results.read_text().splitlines()) == seeds
        return running, summarizing

    peaks(2000, "warm")  # warm: imports, caches and the interpreter's free lists are then not what is measured
    (run_small, sum_small), (run_large, sum_large) = peaks(200), peaks(2000)
    # 1,800 runs more: holding their lines would take 1 MB (parsed, 5 MB)
    assert run_large - run_small < 40_000, (run_small, run_large)
    # the summary keeps two numbers a run (16 bytes, and as much again while a median is taken)
    assert sum_large - sum_small < 1800 * 40, (sum_small, sum_large)


def test_the_final_sort_holds_one_chunk_and_a_few_kb_per_chunk_file(tmp_path, monkeypatch):
    monkeypatch.setattr(results_module, "SORT_CHUNK_LINES", 100)
    results = tmp_path / "results.jsonl"
    rows = [json.dumps({"key": f"{(i * 7919) % 2000:032x}", "pad": "x" * 500}) + "\n" for i in range(2000)]
    results.write_text("".join(rows), encoding="utf-8")
    used = _peak(lambda: sweeps.finish(results))
    assert results.read_text(encoding="utf-8") == "".join(sorted(rows))
    # 1 MB in 20 chunks: one chunk is 50 kB; the file itself would be 1 MB
    assert used < 250_000, used


# ----------------------------------------------------------------------------
# The command


def test_the_command_prints_the_summary_table(runner, sweep_file):
    result = runner.invoke(app, ["sweep", str(sweep_file), "--jobs", "1"])
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert out.startswith(
        f"Sweep {sweep_file}: 3 apartments x 2 combinations x 3 seeds = 18 runs.\n"
        "Ran 18 runs; 0 were in the results file already.\n"
        "In every combination: episodes=30.\n"
    )
    header = next(line for line in out.splitlines() if line.startswith("┃"))
    assert [cell.strip() for cell in header.strip("┃").split("┃")] == [
        "alpha",
        "optimal",
        "max error",
        "min-max",
        "episodes",
    ]
    rows = [[cell.strip() for cell in line.strip("│").split("│")] for line in out.splitlines() if line.startswith("│")]
    results = lines(sweep_file.with_name("sweep.results.jsonl").read_bytes())
    for row, alpha in zip(rows, (0.5, 0.9), strict=True):
        mine = [line for line in results if line["settings"]["alpha"] == alpha]
        errors = [line["max_error"] for line in mine]
        assert row == [
            str(alpha),
            f"{sum(line['all_optimal'] for line in mine)}/9",
            f"{statistics.median(errors):.4f}",
            f"{min(errors):.4f}-{max(errors):.4f}",
            "30",
        ]
    assert out.rstrip().endswith(
        f"Results: {sweep_file.with_name('sweep.results.jsonl')} "
        f"(timings: {sweep_file.with_name('sweep.results.times.jsonl')})."
    )


def test_json_prints_the_summary_and_the_same_bytes_on_a_rerun(runner, sweep_file, sequential):
    first = runner.invoke(app, ["sweep", str(sweep_file), "--jobs", "1", "--json"])
    assert first.exit_code == 0, first.output
    data = json.loads(first.stdout)
    assert (data["runs"], data["ran"], data["skipped"], data["combinations"], data["seeds"]) == (RUNS, RUNS, 0, 2, 3)
    assert [row["settings"] for row in data["summary"]] == [
        {"alpha": 0.5, "episodes": 30},
        {"alpha": 0.9, "episodes": 30},
    ]
    again = json.loads(runner.invoke(app, ["sweep", str(sweep_file), "--json", "--jobs", "2"]).stdout)
    assert again["summary"] == data["summary"] and (again["ran"], again["skipped"]) == (0, RUNS)
    assert sweep_file.with_name("sweep.results.jsonl").read_bytes() == sequential


def test_check_runs_nothing_and_says_what_it_understood(runner, sweep_file):
    result = runner.invoke(app, ["sweep", str(sweep_file), "--check"])
    assert result.exit_code == 0, result.output
    assert "3 apartments x 2 combinations x 3 seeds = 18 runs." in result.stdout
    assert "  alpha: 0.5, 0.9\n  episodes: 30\n" in result.stdout
    assert result.stdout.rstrip().endswith("holds 0 of the 18 runs; nothing was run.")
    assert not sweep_file.with_name("sweep.results.jsonl").exists()
    data = json.loads(runner.invoke(app, ["sweep", str(sweep_file), "--check", "--json"]).stdout)
    assert data["done"] == 0 and data["apartments"][2]["generated"].startswith("dusty generate grid 2 2")


def test_the_out_option_and_its_times_file(runner, sweep_file, tmp_path, sequential):
    out = tmp_path / "elsewhere" / "r.jsonl"
    result = runner.invoke(app, ["sweep", str(sweep_file), "--jobs", "1", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes() == sequential and (tmp_path / "elsewhere" / "r.times.jsonl").exists()


def test_help_ends_with_examples_and_imports_nothing_heavy():
    code = (
        "import sys; sys.argv = ['dusty', 'sweep', '--help']\nfrom dusty_cli.cli import main\n"
        "try:\n    main()\nexcept SystemExit:\n    pass\n"
        "print('heavy:' + ','.join(m for m in ('numpy', 'yaml', 'dusty_cli.sweeps') if m in sys.modules))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    assert "Examples:" in result.stdout and "dusty sweep sweeps/calibrate.yaml --check" in result.stdout
    assert result.stdout.splitlines()[-1] == "heavy:"


def test_the_bundled_example_sweep_checks(runner):
    example = ROOT / "sweeps" / "calibrate.yaml"
    result = runner.invoke(app, ["sweep", str(example), "--check", "--json", "--out", "/nonexistent/never.jsonl"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["runs"] > 0


def test_sweep_files_beside_apartments_do_not_glob_themselves(tmp_path):
    shutil.copy(ROOT / "apartments" / "five_rooms.yaml", tmp_path)
    (tmp_path / "all.yaml").write_text("apartments: ['*.yaml']\n", encoding="utf-8")
    assert [p.path for p in sweeps.load_sweep(tmp_path / "all.yaml").apartments] == ["five_rooms.yaml"]


def test_long_lists_are_read_whole(tmp_path):
    path = make_sweep(
        tmp_path,
        "apartments: [flats/triangle.yaml]\nsettings:\n  alpha: [0.2, 0.4, 0.6, 0.8, 1.0]\n"
        "  gamma:\n    - 0.5\n    - 0.6\n    - 0.7\n    - 0.8\n",
    )
    plan = sweeps.load_sweep(path)
    assert [c["alpha"] for c in plan.combinations[::4]] == [0.2, 0.4, 0.6, 0.8, 1.0]
    assert [c["gamma"] for c in plan.combinations[:4]] == [0.5, 0.6, 0.7, 0.8] and plan.runs == 20


def test_the_learner_is_a_setting_like_the_others(tmp_path):
    path = make_sweep(
        tmp_path,
        "apartments: [flats/triangle.yaml]\nsettings:\n  learner: [q, sarsa]\n"
        "  epsilon: 0.3\n  episodes: 40\nseeds: 2\n",
    )
    report = sweeps.sweep(path, jobs=1)
    assert [summary.settings["learner"] for summary in report.summary] == ["q", "sarsa"]
    apartment = sweeps.load_sweep(path).apartments[0].apartment
    found = lines(Path(report.results).read_bytes())
    assert sorted(line["settings"].get("learner", "q") for line in found) == ["q", "q", "sarsa", "sarsa"]
    for line in found:  # like policy files and --json, a line names the learner when it is not q
        learner = line["settings"].get("learner", "q")
        expected = run.train_seeds(apartment, {"learner": learner, "epsilon": 0.3, "episodes": 40}, 2)
        assert line["max_error"] == expected.numbers(line["seed_index"])["max_error"]


def test_apartment_warnings_go_to_stderr(runner, tmp_path):
    (tmp_path / "lonely.yaml").write_text("rooms: [a, b, c]\ndoors: [[a, b]]\ndusty: [b]\n", encoding="utf-8")
    (tmp_path / "sweep.yaml").write_text("apartments: [lonely.yaml]\nsettings: {episodes: 5}\n", encoding="utf-8")
    for extra in (["--check"], ["--jobs", "1"]):
        result = runner.invoke(app, ["sweep", str(tmp_path / "sweep.yaml"), *extra])
        assert result.exit_code == 0, result.output
        assert (
            result.stderr
            == f"dusty: warning: {tmp_path / 'lonely.yaml'}: 'c' has no door; add doors or remove the room\n"
        )


def test_batches_hold_about_a_tenth_of_a_second_and_shrink_at_the_end():
    sizes = sweeps.BatchSizes(1000, workers=2)
    assert sizes.next() == 1  # nothing timed yet
    sizes.record(1, 0.002)
    assert sizes.next() == 50  # 0.1 s of 2 ms runs
    sizes.record(50, 0.1)
    slow = sweeps.BatchSizes(10, workers=2)
    slow.record(1, 0.5)
    assert [slow.next() for _ in range(5)] == [1, 1, 1, 1, 1]  # long runs: one at a time
    tiny = sweeps.BatchSizes(2000, workers=2)
    tiny.record(10, 0.0001)
    handed = [tiny.next() for _ in range(40)]
    assert handed[0] == sweeps.MAX_BATCH and handed == sorted(handed, reverse=True)
    assert handed[-1] == 1 and sum(handed) >= 2000  # the last batches are small: the workers end together


def test_names_and_paths_cannot_drive_the_terminal(runner, tmp_path):
    (tmp_path / "x\x1b[31m.yaml").write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n", encoding="utf-8")
    (tmp_path / "sweep.yaml").write_text("apartments: ['*.yaml']\nsettings: {episodes: 5}\n", encoding="utf-8")
    result = runner.invoke(app, ["sweep", str(tmp_path / "sweep.yaml"), "--check"])
    assert result.exit_code == 0, result.output
    assert "\x1b" not in result.stdout and "x\\x1b[31m.yaml" in result.stdout
    assert "1 apartment x 1 combination x 1 seed = 1 run.\n" in result.stdout


def test_plot_draws_the_summary_as_svg_the_same_whatever_ran_it(runner, sweep_file, tmp_path):
    import xml.etree.ElementTree as ElementTree

    one = runner.invoke(app, ["sweep", str(sweep_file), "--jobs", "1", "--plot", str(tmp_path / "one.svg")])
    two = runner.invoke(
        app,
        [
            "sweep",
            str(sweep_file),
            "--jobs",
            "2",
            "--out",
            str(tmp_path / "r.jsonl"),
            "--plot",
            str(tmp_path / "two.svg"),
        ],
    )
    assert one.exit_code == two.exit_code == 0, one.output + two.output
    assert (tmp_path / "one.svg").read_bytes() == (tmp_path / "two.svg").read_bytes()
    svg = ElementTree.parse(tmp_path / "one.svg").getroot()
    ns = {"svg": "http://www.w3.org/2000/svg"}
    rows = svg.findall(".//svg:g[@class='combination']", ns)
    assert [row.get("data-runs") for row in rows] == ["9", "9"]
    assert [row.find("svg:text", ns).text for row in rows] == ["alpha=0.5", "alpha=0.9"]
    assert all(row.find("svg:circle", ns) is not None for row in rows)  # the median of each


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            ["--plot", "chart.pdf"],
            "--plot chart.pdf: the summary chart is written as SVG or PNG; end the name with .svg or .png",
        ),
        (
            ["--plot", "chart.svg", "--check"],
            "--plot draws the results of a sweep, and --check runs none; leave one of them out",
        ),
    ],
)
def test_plot_refuses_what_it_cannot_draw(runner, sweep_file, extra, message):
    result = runner.invoke(app, ["sweep", str(sweep_file), "--jobs", "1", *extra])
    assert (result.exit_code, result.stderr) == (2, f"dusty: error: {message}\n")
    assert not sweep_file.with_name("sweep.results.jsonl").exists()  # refused before anything ran


WIDE_SWEEP = """\
apartments:
  - flats/*.yaml
  - {generate: building, floors: 2, rooms_per_floor: 3, seed: 1, name: a building of two floors}
settings:
  alpha: [0.5, 0.9]
  epsilon_decay: [none, exponential]
  epsilon_min: [0.01, 0.05]
  episodes: 30
seeds: 2
"""


@pytest.mark.parametrize("columns", [40, 50, 60, 100])
def test_the_tables_never_cut_or_lose_a_value_at_any_width(runner, tmp_path, monkeypatch, columns):
    monkeypatch.chdir(tmp_path)
    make_sweep(tmp_path, WIDE_SWEEP)
    env = {"COLUMNS": str(columns)}
    ran = runner.invoke(app, ["sweep", "sweep.yaml", "--jobs", "1"], env=env)
    checked = runner.invoke(app, ["sweep", "sweep.yaml", "--check"], env=env)
    assert ran.exit_code == checked.exit_code == 0, ran.output + checked.output
    report = sweeps.sweep("sweep.yaml", jobs=1)
    assert all(len(line) <= columns for line in ran.stdout.splitlines() if line[:1] in "┏┃┡│└")
    assert all(len(line) <= columns for line in checked.stdout.splitlines() if line[:1] in "┏┃┡│└")
    shown = " ".join(ran.stdout.split())  # a value wrapped at a space reads whole again
    assert "…" not in ran.stdout + checked.stdout
    for summary in report.summary:
        spread = f"{summary.max_error_min:.4f}-{summary.max_error_max:.4f}"
        values = [f"{summary.optimal_runs}/{summary.runs}", f"{summary.max_error_median:.4f}", spread]
        values += [str(value) for name, value in summary.settings.items() if name != "episodes"]
        assert all(value in shown for value in values), values
    for head in ("alpha", "epsilon_decay", "epsilon_min", "optimal", "max error", "min-max", "episodes"):
        assert head in shown
    listed = " ".join(checked.stdout.split())
    for place in report.plan.apartments:
        for value in (place.name, place.path or place.generated, str(place.rooms), place.digest[:12]):
            assert value in listed, value


def test_plot_says_where_the_chart_went(runner, sweep_file, tmp_path):
    result = runner.invoke(app, ["sweep", str(sweep_file), "--jobs", "1", "--plot", str(tmp_path / "chart.svg")])
    assert result.exit_code == 0
    assert result.stderr == f"dusty sweep: drew the summary of {sweep_file} to {tmp_path / 'chart.svg'}\n"
