"""bench/bench.py cannot rot: its smoke mode runs in seconds and every table it prints is bit-identical."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_the_benchmark_smoke_run_works_and_its_tables_agree():
    done = subprocess.run(
        [sys.executable, str(ROOT / "bench" / "bench.py"), "--smoke"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr
    rows = [line for line in done.stdout.splitlines() if line.startswith("| ") and "---" not in line]
    trained = [row for row in rows if row.rstrip().endswith(("| yes |", "| **no** |", "| (itself) |"))]
    assert trained, done.stdout
    assert "**no**" not in done.stdout, done.stdout
    assert '| dusty `train(kernel="python")` |' in done.stdout
    learners = [
        row.split(" | ")[0]
        for row in rows
        if row.startswith(("| q |", "| sarsa |", "| expected-sarsa |", "| double-q |"))
    ]
    assert sorted(set(learners)) == ["| double-q", "| expected-sarsa", "| q", "| sarsa"], done.stdout


def test_the_start_up_parts_time_every_stage_of_one_train():
    # The start-up part wraps dusty's functions by name; a rename or a moved import must fail here, not mid-bench.
    import json

    done = subprocess.run(
        [sys.executable, str(ROOT / "bench" / "bench.py"), "--stages", "train", "apartments/seven_rooms.yaml"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr
    spent = json.loads(done.stdout)
    labels = [label for label in spent if label.startswith("dusty: ") and not label.startswith("dusty: import")]
    assert len(labels) == 6 and all(spent[label] > 0 for label in labels), spent
