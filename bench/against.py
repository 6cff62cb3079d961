"""This tree against an earlier revision, side by side (a script, not a test).

``python bench/against.py REV`` checks REV out into a temporary git worktree, then runs the same
``dusty`` commands with this Python on both trees in interleaved rounds (REV, then this tree, then
REV again…), so that a noisy machine weighs on both alike. The first round of each command is a
warm-up (numba's cache, the file cache) and is not counted. It prints one markdown row per command:
the median wall clock of each tree and their ratio (this tree / REV; below 1 is faster).

The apartments are generated in the rooms/doors form (``--rooms-and-doors``), which every revision
reads. Use it to show that a change leaves the figures no worse, e.g. ``python bench/against.py
60b8d59`` (the end of the second round). ``--rounds N`` sets the counted rounds (default 7).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CASES: list[tuple[str, list[str]]] = [
    ("`dusty train seven_rooms.yaml` (start-up and a run)", ["train", "seven_rooms.yaml", "--no-save"]),
    (
        "`train` seven_rooms, Python kernel, 20,000 episodes",
        ["train", "seven_rooms.yaml", "--no-save", "--kernel", "python", "--episodes", "20000"],
    ),
    (
        "`train` seven_rooms, compiled kernel, 200,000 episodes",
        ["train", "seven_rooms.yaml", "--no-save", "--kernel", "compiled", "--episodes", "200000"],
    ),
    (
        "`train` 100 x 100 grid, compiled kernel, 3,000 episodes",
        ["train", "g100.yaml", "--no-save", "--kernel", "compiled", "--episodes", "3000"],
    ),
    ("`show` 300 x 300 grid (loading 90,000 rooms)", ["show", "g300.yaml"]),
    ("`solve` 300 x 300 grid", ["solve", "g300.yaml"]),
]


def dusty(tree: Path, args: list[str], cwd: Path) -> float:
    """Seconds of one ``dusty ARGS`` run with the package of ``tree``; stops the script if it fails."""
    env = dict(os.environ, PYTHONPATH=str(tree), COLUMNS="100")
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "dusty_cli", *args], env=env, cwd=cwd, capture_output=True)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"{tree}: dusty {' '.join(args)} failed: {done.stderr.decode(errors='replace')[-400:]}")
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rev", help="the git revision to compare with (a commit, tag or branch)")
    parser.add_argument("--rounds", type=int, default=7, help="counted rounds per command (default 7)")
    options = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="dusty-against-") as scratch:
        work = Path(scratch)
        old = work / "old"
        subprocess.run(["git", "worktree", "add", "--detach", str(old), options.rev], cwd=ROOT, check=True)
        try:
            (work / "seven_rooms.yaml").write_bytes((ROOT / "apartments" / "seven_rooms.yaml").read_bytes())
            for side, name in ((100, "g100.yaml"), (300, "g300.yaml")):
                grid = ["generate", "grid", str(side), str(side), "--rooms-and-doors", "--out", name]
                dusty(ROOT, grid, work)
            trees = {options.rev: old, "this tree": ROOT}
            print(f"| command | {options.rev} ms | this tree ms | ratio |")
            print("| --- | ---: | ---: | ---: |")
            for name, args in CASES:
                times: dict[str, list[float]] = {label: [] for label in trees}
                for round_ in range(options.rounds + 1):
                    for label, tree in trees.items():
                        seconds = dusty(tree, args, work)
                        if round_:
                            times[label].append(seconds)
                before, after = (statistics.median(times[label]) for label in trees)
                print(f"| {name} | {before * 1000:.0f} | {after * 1000:.0f} | {after / before:.2f}x |", flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(old)], cwd=ROOT, check=False)


if __name__ == "__main__":
    main()
