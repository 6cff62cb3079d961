"""The benchmark's parts about size (imported by bench.py): every command at 10^3 to 10^5 rooms, the exact
solver at a million rooms and against mdptoolbox-hiive, training until converged on a 316 x 316 grid, and
several seeds on two cores. Each part returns markdown lines.
"""

from __future__ import annotations

import itertools
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

COMMAND_SIZES = (1_000, 10_000, 100_000)
COMMAND_EPISODES = 2_000
GROWTH_TARGET = 12.0
"""The most time a command may take per 10 x more rooms (issue 18)."""


def grid_shape(rooms: int) -> tuple[int, int]:
    """The most nearly square W x H grid with exactly ``rooms`` rooms (a row when ``rooms`` is prime)."""
    height = max(h for h in range(1, int(rooms**0.5) + 1) if rooms % h == 0)
    return rooms // height, height


def grid_rewards(width: int, height: int, dusty: tuple[int, ...]) -> Any:
    """The reward graph ``load_apartment`` compiles from ``dusty generate grid`` (rooms in row order, doors
    to the four neighbours, 1 for a move into a dusty room), built with numpy instead of from a file."""
    import numpy as np

    from dusty_cli.model.rewards import Rewards

    room = np.arange(width * height).reshape(height, width)
    a = np.concatenate([room[:, :-1].ravel(), room[:-1, :].ravel()])
    b = np.concatenate([room[:, 1:].ravel(), room[1:, :].ravel()])
    source, target = np.concatenate([a, b]), np.concatenate([b, a])
    return Rewards.from_edges(width * height, source, target, np.isin(target, dusty).astype(np.float64))


def generated_dusty(width: int, height: int) -> tuple[int, ...]:
    """The dusty rooms ``dusty generate grid W H`` picks (seed 0), without building the plan's names."""
    from dusty_cli.run.generate import grid_plan

    return grid_plan(width, height, seed=0).dusty


def peak_mib() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")


# ----------------------------------------------------------------------------
# Every command at 10^3, 10^4 and 10^5 rooms


def command_lines(files: dict[int, Path]) -> dict[str, Callable[[Path, Path], list[str]]]:
    """Each command as it is timed: (apartment file, scratch folder) -> its arguments after ``dusty``."""

    def sweep_file(path: Path, folder: Path) -> list[str]:
        plan = path.with_name(f"{path.stem}.sweep.yaml")  # beside the apartment: the sweep names it relative to itself
        plan.write_text(
            f"apartments: [{path.name}]\nsettings: {{episodes: {COMMAND_EPISODES}}}\nseeds: 1\n", encoding="utf-8"
        )
        return ["sweep", str(plan), "--out", str(folder / f"{path.stem}.results.jsonl"), "--jobs", "1"]

    episodes = ["--episodes", str(COMMAND_EPISODES)]
    return {
        "`show`": lambda path, folder: ["show", str(path)],
        "`show --json`": lambda path, folder: ["show", str(path), "--json"],
        "`train`": lambda path, folder: ["train", str(path), *episodes, "--out", str(folder / "policy.json")],
        "`train --json`": lambda path, folder: [
            "train",
            str(path),
            *episodes,
            "--json",
            "--out",
            str(folder / "policy.json"),
        ],
        "`solve`": lambda path, folder: ["solve", str(path)],
        "`route` (the saved policy)": lambda path, folder: ["route", "--policy", str(folder / "policy.json")],
        "`draw` (SVG, the saved policy)": lambda path, folder: [
            "draw",
            str(path),
            "--policy",
            str(folder / "policy.json"),
            "--out",
            str(folder / "plan.svg"),
        ],
        "`sweep` of one run": sweep_file,
    }


def every_command(sizes: tuple[int, ...], repeats: int, measured: Callable[..., tuple[float, float]], dusty: list[str]):
    """``dusty COMMAND`` end to end on generated grids of each size; the time per 10 x more rooms."""
    results: dict[str, dict[int, tuple[float, float]]] = {}
    with tempfile.TemporaryDirectory(prefix="dusty-bench-commands-") as name:
        folder = Path(name)
        files = {}
        for size in sizes:
            width, height = grid_shape(size)
            path = folder / f"grid_{size}.yaml"
            subprocess.run(
                [*dusty, "generate", "grid", str(width), str(height), "--out", str(path)],
                check=True,
                capture_output=True,
            )
            files[size] = path
        lines = command_lines(files)
        measured([*dusty, "show", str(files[sizes[0]])], str(folder))  # fills the bytecode cache, not timed
        for size, path in files.items():
            scratch = folder / f"work_{size}"
            scratch.mkdir()
            for label, argv in lines.items():
                command = [*dusty, *argv(path, scratch)]
                runs = [measured(command, str(folder)) for _ in range(repeats)]
                results.setdefault(label, {})[size] = (
                    statistics.median(r[0] for r in runs),
                    statistics.median(r[1] for r in runs),
                )
    header = " | ".join(f"{size:,} rooms s" for size in sizes)
    out = [
        "### Every command at 10^3, 10^4 and 10^5 rooms",
        "",
        f"`dusty COMMAND` end to end on `dusty generate grid` files (medians of {repeats}; `train` runs "
        f"{COMMAND_EPISODES:,} episodes, `route` and `draw` read the policy `train` saved). *per 10x* is the "
        f"largest ratio between two neighbouring sizes (target: at most {GROWTH_TARGET:g}x).",
        "",
        f"| command | {header} | per 10x | peak RSS MiB at {sizes[-1]:,} |",
        "| --- | " + " | ".join("---:" for _ in sizes) + " | ---: | ---: |",
    ]
    for label, by_size in results.items():
        seconds = [by_size[size][0] for size in sizes]
        growth = max(later / earlier for earlier, later in itertools.pairwise(seconds)) if len(seconds) > 1 else 1.0
        flag = "" if growth <= GROWTH_TARGET else " **over**"
        out.append(
            f"| {label} | "
            + " | ".join(f"{s:.2f}" for s in seconds)
            + f" | {growth:.1f}x{flag} | {by_size[sizes[-1]][1]:,.0f} |"
        )
    out.append("")
    return out


# ----------------------------------------------------------------------------
# The exact solver: a million rooms, and mdptoolbox-hiive on the same MDP


def solve_child(width: int, height: int) -> None:
    """In a fresh process: solve a width x height grid built in memory; prints JSON."""
    import numpy as np

    from dusty_cli.learning import solver

    dusty = generated_dusty(width, height)
    rewards = grid_rewards(width, height, dusty)
    built = peak_mib()
    compiled = solver.compiled_sweep(rewards.n_moves) is not None  # imports numba when it will be used
    start = time.perf_counter()
    solution = solver.solve(rewards, 0.95)
    seconds = time.perf_counter() - start
    print(
        json.dumps(
            {
                "rooms": rewards.n_rooms,
                "moves": rewards.n_moves,
                "s": seconds,
                "iterations": solution.iterations,
                "converged": solution.converged,
                "compiled": compiled,
                "built_mib": built,
                "peak_mib": peak_mib(),
                "nonzero": int(np.count_nonzero(solution.q)),
            }
        )
    )


def exact_at_scale(
    measured: Callable[..., tuple[float, float]], dusty: list[str], width: int = 1000, height: int = 1000
) -> list[str]:
    """``dusty solve`` end to end on a width x height text-map grid, and ``solver.solve`` alone in a fresh process."""
    with tempfile.TemporaryDirectory(prefix="dusty-bench-solve-") as name:
        folder = Path(name)
        path = folder / "grid.yaml"
        subprocess.run(
            [*dusty, "generate", "grid", str(width), str(height), "--out", str(path)], check=True, capture_output=True
        )
        measured([*dusty, "show", str(path)], str(folder))  # fills the bytecode cache, not timed
        end_to_end = measured([*dusty, "solve", str(path)], str(folder))
        size = path.stat().st_size / 2**20
    out = subprocess.run(
        [sys.executable, str(Path(__file__).with_name("bench.py")), "--solve-child", str(width), str(height)],
        capture_output=True,
        text=True,
        check=True,
    )
    row = json.loads(out.stdout)
    how = "compiled sweeps (numba)" if row["compiled"] else "numpy sweeps"
    return [
        f"### The exact solution at {row['rooms']:,} rooms",
        "",
        f"`dusty solve grid.yaml` end to end on `dusty generate grid {width} {height}` (a text map, {size:.1f} MiB; "
        f"{row['rooms']:,} rooms, {row['moves']:,} moves): load, value iteration, printing. Then `solver.solve` "
        "alone, on the same plan built in memory in a fresh process.",
        "",
        "| what | sweeps | how | s | peak RSS MiB |",
        "| --- | ---: | --- | ---: | ---: |",
        f"| `dusty solve`, end to end | | | {end_to_end[0]:.2f} | {end_to_end[1]:,.0f} |",
        f"| `solver.solve` alone | {row['iterations']:,} | {how} | {row['s']:.2f} | {row['peak_mib']:,.0f} "
        f"(the plan alone {row['built_mib']:,.0f}) |",
        "",
    ]


def mdptoolbox_mdp(rewards: Any) -> tuple[list[Any], Any]:
    """The same MDP in mdptoolbox's form: action j of room s is its j-th door (a room with fewer doors
    repeats its last one), one sparse S x S transition matrix per action, and R[s, j] that door's reward."""
    import numpy as np
    from scipy.sparse import csc_matrix

    n, indptr = rewards.n_rooms, rewards.indptr
    degree = np.diff(indptr)
    actions = int(degree.max())
    rows = np.arange(n)
    transitions, reward = [], np.zeros((n, actions))
    for j in range(actions):
        move = indptr[:-1] + np.minimum(j, degree - 1)
        transitions.append(csc_matrix((np.ones(n), (rows, rewards.target[move])), shape=(n, n)))
        reward[:, j] = rewards.reward[move]
    return transitions, reward


def versus_mdptoolbox(sizes: tuple[int, ...] = (10_000, 40_000)) -> list[str]:
    """dusty's exact value iteration against mdptoolbox-hiive's ValueIteration, end to end from the reward graph."""
    try:
        from hiive.mdptoolbox.mdp import ValueIteration
    except ImportError:
        return [
            "The comparison with mdptoolbox-hiive was skipped: it is not installed "
            "(`pip install mdptoolbox-hiive`; the bench's own, not an extra of dusty).",
            "",
        ]
    import numpy as np

    from dusty_cli.learning.solver import solve
    from dusty_cli.learning.values import room_max

    out = [
        "### Exact value iteration against mdptoolbox-hiive",
        "",
        "The same sparse MDP (rooms as states, doors as actions) solved by `dusty_cli.learning.solver.solve` and by "
        "mdptoolbox-hiive's `ValueIteration` (epsilon 1e-12, so that it stops within 1e-9 of the fixed point), end "
        "to end from the reward graph: for mdptoolbox, building its transition matrices (one scipy CSC matrix per "
        "action) and rewards, its constructor and `run()`. Its constructor runs with `skip_check=True`: its check "
        "of the matrices compares each sparse matrix with 0 densely (S x S booleans), 2.8 s at 400 rooms on this "
        "machine and gigabytes at 40,000. *largest difference* is over the rooms' values, V(s) = max_a Q(s, a).",
        "",
        "| rooms | dusty s | mdptoolbox s (build / constructor / run) | dusty faster | largest difference |",
        "| ---: | ---: | ---: | ---: | ---: |",
    ]
    for size in sizes:
        width, height = grid_shape(size)
        rewards = grid_rewards(width, height, generated_dusty(width, height))
        start = time.perf_counter()
        ours = solve(rewards, 0.95)
        dusty_s = time.perf_counter() - start
        start = time.perf_counter()
        transitions, reward = mdptoolbox_mdp(rewards)
        built = time.perf_counter()
        toolbox = ValueIteration(transitions, reward, 0.95, epsilon=1e-12, max_iter=100_000, skip_check=True)
        made = time.perf_counter()
        toolbox.run()
        ran = time.perf_counter()
        gap = float(np.max(np.abs(np.asarray(toolbox.V) - room_max(ours.q, rewards.indptr))))
        theirs = ran - start
        out.append(
            f"| {size:,} | {dusty_s:.3f} | {theirs:.1f} ({built - start:.1f} / {made - built:.1f} / "
            f"{ran - made:.1f}) | {theirs / dusty_s:,.0f}x | {gap:.1e} |"
        )
    out.append("")
    return out


# ----------------------------------------------------------------------------
# Training until converged on a 316 x 316 grid; several seeds on two cores


def until_converged(
    measured: Callable[..., tuple[float, float]],
    dusty: list[str],
    side: int = 316,
    cap: int = 100_000_000,
    c_loop: Any = None,
) -> list[str]:
    """``dusty train --until-converged`` on a side x side grid, end to end, with its verdict; then, with
    ``c_loop`` (bench/c_loop.c), the same episodes in C on draws made beforehand: what the run's learning
    alone costs in plain C, without making the draws."""
    with tempfile.TemporaryDirectory(prefix="dusty-bench-converge-") as name:
        folder = Path(name)
        path = folder / "grid.yaml"
        subprocess.run(
            [*dusty, "generate", "grid", str(side), str(side), "--out", str(path)], check=True, capture_output=True
        )
        command = [*dusty, "train", str(path), "--until-converged", "--episodes", str(cap), "--json"]
        command += ["--out", str(folder / "policy.json")]
        out_file = folder / "out.json"
        start = time.perf_counter()
        with out_file.open("w", encoding="utf-8") as sink:
            subprocess.run(command, stdout=sink, check=True, env={**os.environ, "CI": "1"})
        seconds = time.perf_counter() - start
        report = json.loads(out_file.read_text(encoding="utf-8"))
    convergence = report.get("convergence", {})
    checks, check_s = check_cost(side, int(convergence.get("episodes_run", 0)))
    return [
        f"### Until converged: a {side} x {side} grid",
        "",
        f"`dusty train grid.yaml --until-converged --episodes {cap:,} --json` end to end (one run): "
        f"{seconds:.1f} s wall; it ran {convergence.get('episodes_run', '?'):,} episodes and is optimal from "
        f"{convergence.get('optimal_rooms', '?'):,} of {convergence.get('rooms', '?'):,} rooms. Its {checks:,} "
        f"checks (the learning curve and the stopping rule, once per window of 10 x rooms episodes) cost "
        f"{check_s * 1000:.1f} ms each, measured apart on tables of this size: {checks * check_s:.2f} s in all, "
        f"{100 * checks * check_s / seconds:.2f}% of the run (target: at most 5%).",
        "",
        *c_floor(c_loop, side, int(convergence.get("episodes_run", 0)), int(report.get("steps", -1))),
    ]


def c_floor(c_loop: Any, side: int, episodes: int, steps: int, window: int = 50_000) -> list[str]:
    """The C loop on the first ``episodes`` episodes of the run (default settings, seed 0), fed draws made
    beforehand, ``window`` episodes at a time; its own time only (the draws are made between the calls)."""
    import ctypes

    import numpy as np

    from dusty_cli.model.settings import Settings

    if c_loop is None or episodes <= 0:
        return []
    s = Settings()
    rewards = grid_rewards(side, side, generated_dusty(side, side))
    indptr = np.ascontiguousarray(rewards.indptr, dtype=np.int64)
    target = np.ascontiguousarray(rewards.target, dtype=np.int64)
    reward = np.ascontiguousarray(rewards.reward, dtype=np.float64)
    q, best = np.zeros(rewards.n_moves), np.zeros(rewards.n_rooms)
    tied = np.empty(max(1, rewards.most_moves), dtype=np.int64)
    alphas, epsilons = np.full(window, s.alpha), np.full(window, s.epsilon)
    bits = np.random.PCG64(s.seed)
    size = window * (1 + 2 * s.max_steps) + 6 * s.max_steps
    rest = np.empty(0, dtype=np.uint64)
    used = ctypes.c_int64(0)
    seconds, moves, done = 0.0, 0, 0
    while done < episodes:
        count = min(window, episodes - done)
        draws = np.concatenate([rest, bits.random_raw(size - len(rest))])
        start = time.perf_counter()
        made = c_loop(
            indptr.ctypes.data, target.ctypes.data, reward.ctypes.data, q.ctypes.data, best.ctypes.data,
            draws.ctypes.data, len(draws), alphas.ctypes.data, epsilons.ctypes.data, count, s.gamma,
            s.max_steps, rewards.n_rooms, tied.ctypes.data, ctypes.byref(used),
        )  # fmt: skip
        seconds += time.perf_counter() - start
        assert made >= 0, "the C loop ran out of draws"
        moves, done, rest = moves + made, done + count, draws[used.value :].copy()
    same = "the same moves as dusty's run" if moves == steps else f"**not** dusty's {steps:,} moves"
    return [
        f"The same {episodes:,} episodes in plain C (`bench/c_loop.c`, the Q-learning path of the loop) on draws "
        f"made beforehand, {window:,} episodes at a time: {seconds:.1f} s of the C loop alone "
        f"({1e9 * seconds / max(moves, 1):.1f} ns per move, {moves:,} moves: {same}), before making one draw.",
        "",
    ]


def check_cost(side: int, episodes: int) -> tuple[int, float]:
    """How many checks a run of ``episodes`` on a side x side grid makes, and what one costs (median of 5)."""
    import numpy as np

    from dusty_cli.learning.trainer import check_window, leads_to_reward
    from dusty_cli.learning.values import max_error, normalize
    from dusty_cli.model.settings import Settings

    rewards = grid_rewards(side, side, (0,))
    window = check_window(Settings(until_converged=True), rewards.n_rooms)
    q = np.random.default_rng(0).random(rewards.n_moves)
    reference, previous, must_learn = normalize(q), normalize(q[::-1].copy()), leads_to_reward(rewards)
    times = []
    for _ in range(5):
        start = time.perf_counter()
        values = np.array(q, dtype=np.float64)  # Learning.values()
        normalized = normalize(values)
        max_error(normalized, reference)
        max_error(normalized, previous)
        bool(np.all(values[must_learn] > 0))
        times.append(time.perf_counter() - start)
    return max(1, episodes // window), statistics.median(times)


LONGER_EPISODES = 5_000
"""The seeds part also times both commands with this many episodes a run: five times the work, the same
serial part."""


def seeds_on_two_cores(
    measured: Callable[..., tuple[float, float]], dusty: list[str], side: int = 100, rounds: int = 5
) -> list[str]:
    """``train --seeds 8`` and ``compare`` on a side x side grid: on one core (``taskset -c 0``) and on all.

    Each command runs once on one core and once free before it is timed (the outputs compared, and the
    bytecode cache of the timed runs filled: the first timed run paid for compiling every module), then
    ``rounds`` times pinned and free in turn; medians. Beside them, the same command with one run of one
    episode on one core: the start-up, the loading and the solving that one process does whatever the cores,
    which bounds the speed-up (Amdahl: with that part s of a one-core time t, two cores give at most
    t / (s + (t - s) / 2)). Then the same with ``LONGER_EPISODES`` episodes a run."""
    import shutil

    if shutil.which("taskset") is None:
        return ["The seeds on two cores were not measured: `taskset` is not installed.", ""]
    out = [
        f"### Several seeds on two cores: a {side} x {side} grid",
        "",
        "Each command end to end, pinned to one core with `taskset -c 0` (so dusty runs its seeds one by one) and "
        "free to use both (it runs them in two forked processes); the output is compared byte for byte. "
        f"Medians of {rounds} interleaved rounds after a warm-up. Serial part: the same command with "
        "`--seeds 1 --episodes 1` on one core (start-up, loading, Q*); bound: the speed-up two cores could give "
        "if all the rest were shared perfectly.",
        "",
        "| command | one core s | two cores s | speed-up | serial part s | bound | same output | peak RSS MiB (two cores) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | --- | ---: |",
    ]
    with tempfile.TemporaryDirectory(prefix="dusty-bench-seeds-") as name:
        folder = Path(name)
        path = folder / "grid.yaml"
        subprocess.run(
            [*dusty, "generate", "grid", str(side), str(side), "--out", str(path)], check=True, capture_output=True
        )
        commands = []
        for extra in ([], ["--episodes", str(LONGER_EPISODES)]):
            shown = f" --episodes {LONGER_EPISODES:,}" if extra else ""
            commands += [
                (f"`train --seeds 8{shown}`", ["train", str(path), "--seeds", "8", *extra], ["train", str(path)]),
                (
                    f"`compare --seeds 8{shown}` (q, sarsa)",
                    ["compare", str(path), "--seeds", "8", "--learners", "q,sarsa", *extra],
                    ["compare", str(path), "--learners", "q"],
                ),
            ]
        warm: set[str] = set()
        for label, argv, serial_argv in commands:
            pinned, free = ["taskset", "-c", "0", *dusty, *argv], [*dusty, *argv]
            alone = ["taskset", "-c", "0", *dusty, *serial_argv, "--seeds", "1", "--episodes", "1"]
            texts = [subprocess.run(c, capture_output=True, check=True, cwd=folder).stdout for c in (pinned, free)]
            if argv[0] not in warm:  # warm-up: the timed runs' bytecode cache, once per command
                warm.add(argv[0])
                for command in (pinned, free, alone):
                    measured(command, str(folder))
            ones, twos, serials, peak = [], [], [], 0.0
            for _ in range(rounds):
                ones.append(measured(pinned, str(folder))[0])
                two = measured(free, str(folder))
                twos.append(two[0])
                peak = max(peak, two[1])
                serials.append(measured(alone, str(folder))[0])
            one, two_s, serial = statistics.median(ones), statistics.median(twos), statistics.median(serials)
            bound = one / (serial + max(0.0, one - serial) / 2)
            out.append(
                f"| {label} | {one:.2f} | {two_s:.2f} | {one / two_s:.2f}x | {serial:.2f} | {bound:.2f}x | "
                f"{'yes' if texts[0] == texts[1] else '**no**'} | {peak:,.0f} |"
            )
    out.append(f"Load average at the end: {' '.join(Path('/proc/loadavg').read_text().split()[:3])}.")
    out.append("")
    return out
