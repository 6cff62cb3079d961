"""The tours section of bench/bench.py: what ``clean: all`` costs (issue 21).

Run by ``bench.py`` (``--skip tours`` leaves it out), or alone: ``python bench/bench_tours.py [--quick]``.

- **Per move**: training on a 20 x 20 grid with 6 dusty rooms, ``clean: first`` against
  ``clean: all`` (the same loop on the augmented states), in nanoseconds per move made, the median
  of the repeats, with the kernel ``auto`` picks.
- **Exact tours**: compiling the augmented graph and value iteration on it, for 6, 10 and 12 dusty
  rooms on a 20 x 20 grid: states, moves, the graph's bytes, and the seconds of each (one run each:
  at 12 dusty rooms the graph has 1.6 million states).
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

SIDE = 20
PER_MOVE_DUSTY = 6
EXACT_DUSTY = (6, 10, 12)


def grid(dusty: int, clean: str):
    from dusty_cli.model.apartment import parse_apartment
    from dusty_cli.run.generate import grid_plan

    text = grid_plan(SIDE, SIDE, seed=1, dusty=dusty).to_yaml() + f"clean: {clean}\n"
    return parse_apartment(text, source=f"grid_{dusty}.yaml")


def per_move(repeats: int, episodes: int) -> list[str]:
    from dusty_cli.learning.trainer import train
    from dusty_cli.model.settings import Settings
    from dusty_cli.model.tour import task_of

    settings = Settings(episodes=episodes, max_steps=400, seed=0)
    lines = [
        f"Training on a {SIDE} x {SIDE} grid with {PER_MOVE_DUSTY} dusty rooms, {episodes:,} episodes "
        f"(max_steps 400), median of {repeats}:",
        "",
        "| rule | states | moves made | ns per move |",
        "| --- | ---: | ---: | ---: |",
    ]
    for clean in ("first", "all"):
        task = task_of(grid(PER_MOVE_DUSTY, clean))
        train(task.rewards, settings, slip=task.slip, starts=task.starts)  # the compiled kernel's first call
        costs, steps = [], 0
        for _ in range(repeats):
            start = time.perf_counter_ns()
            steps = train(task.rewards, settings, slip=task.slip, starts=task.starts).steps
            costs.append((time.perf_counter_ns() - start) / max(1, steps))
        lines.append(f"| `clean: {clean}` | {task.rewards.n_rooms:,} | {steps:,} | {statistics.median(costs):.1f} |")
    return lines


def peak_mib() -> float:
    """This process's peak resident memory so far (the sizes run from small to large, so the last row's is its own)."""
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def exact(sizes: tuple[int, ...]) -> list[str]:
    from dusty_cli.learning.solver import solve
    from dusty_cli.model.tour import compile_tour

    lines = [
        "",
        f"Exact tours on a {SIDE} x {SIDE} grid (gamma 0.95), one run each:",
        "",
        "| dusty rooms | states | moves | graph MiB | compile s | solve s | sweeps | peak MiB so far |",
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for k in sizes:
        apartment = grid(k, "all")
        start = time.perf_counter()
        tour = compile_tour(apartment)
        compiled = time.perf_counter() - start
        rewards = tour.rewards
        size = (rewards.indptr.nbytes + rewards.target.nbytes + rewards.reward.nbytes) / 2**20
        start = time.perf_counter()
        solution = solve(rewards, 0.95)
        solved = time.perf_counter() - start
        assert solution.converged
        lines.append(
            f"| {k} | {rewards.n_rooms:,} | {rewards.n_moves:,} | {size:.1f} | {compiled:.2f} | {solved:.2f} "
            f"| {solution.iterations:,} | {peak_mib():,.0f} |"
        )
    return lines


def tours_section(repeats: int, quick: bool, smoke: bool = False) -> list[str]:
    lines = ["", "### clean: all (tours)", ""]
    lines += per_move(1 if smoke else repeats, 200 if smoke else 2_000 if quick else 10_000)
    lines += exact((6,) if smoke else (6, 10) if quick else EXACT_DUSTY)
    return lines


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    quick = "--quick" in sys.argv
    print("\n".join(tours_section(2 if quick else 5, quick, smoke="--smoke" in sys.argv)))
