"""Benchmarks for dusty (a script, not a test): run ``python bench/bench.py`` from the repository.

It measures, on this machine, and prints markdown tables:

1. **Side by side on seven_rooms:** a literal implementation of the article's code listing
   (dense R, ``np.where`` over the row, ``np.random.choice`` at every move, the start room kept for the
   whole episode) against ``dusty_cli.learning.trainer.train`` with the Python kernel and, when numba is installed,
   the compiled kernel (warm: its first call, which loads or compiles the machine code, is timed apart in
   fresh processes); and two baselines that read pre-made draws: the compiled kernel's loop alone, and the
   same loop in plain C (``bench/c_loop.c``, built at bench time with ``cc -O2`` into a temporary folder,
   called through ctypes), with the cost of numpy's PCG64 making those draws. Same apartment, same
   settings, same run, interleaved rounds: ns per move (one move is one Q update), medians, and ratios.
   Every line that learns a table checks that it is bit-identical to the Python kernel's.
2. **Size sweep:** generated grids of 7 to 100,000 rooms. For each size, fresh subprocesses load the
   generated file with ``load_apartment`` and train 2,000 episodes; they report the load time, ns per
   move of both kernels, total time and peak RSS (VmHWM). The article's dense N x N baseline runs only up
   to ``--article-max`` rooms (default 1,000): at 10,000 rooms its R and Q alone would take 1.6 GB. Then
   ``dusty train FILE --episodes 2000`` end to end on each file: wall clock and peak RSS.
3. **Start-up:** ``dusty --help`` against ``python -c "import typer, typer.rich_utils"``, and
   ``dusty train apartments/seven_rooms.yaml`` against
   ``python -c "import numpy, yaml, pydantic, typer, rich.console, rich.table"``, interleaved runs, medians;
   the same floor followed by typer parsing ``train``'s options for a no-op body (what typer's parsing
   costs), and the parts of one ``dusty train`` timed inside the process.

4. **Learners and slip:** the ns per move of each learner (q, sarsa, expected-sarsa, double-q), with and
   without slip, both kernels, next to Q-learning's, with the draws each move takes (part of "side").

5. **Sweeps:** ``dusty sweep`` (the whole command) on 64 runs of small apartments with one process, two
   processes and (with the dask extra) a local Dask cluster of two workers, interleaved rounds, medians, beside
   the machine's own two-process ceiling; each engine's start-up and per-run costs; the peak RSS of
   ``dusty sweep`` at two numbers of runs.

6. **A long run** (``long``): the compiled kernel on a seven_rooms run of more than 10^6 moves against the
   C loop on pre-made draws.
7. **The exact solver at scale** (``exact``, in bench/scale.py): ``dusty solve`` end to end on a 1000 x 1000
   text-map grid, and ``solver.solve`` alone; then against mdptoolbox-hiive's ``ValueIteration`` on the
   same sparse MDP at 10^4 and 4 x 10^4 rooms, when that package is installed (it is the bench's own, not
   one of dusty's dependencies or extras: without it the part says so and goes on).
8. **Every command** (``commands``): ``show``, ``show --json``, ``train``, ``train --json``, ``solve``,
   ``route``, ``draw`` and a ``sweep`` of one run, end to end at 10^3, 10^4 and 10^5 rooms.
9. **Seeds on two cores** (``seeds``): ``train --seeds 8`` and ``compare`` on a 100 x 100 grid pinned to
   one core and free on both, the outputs compared byte for byte.
10. **Until converged** (``converge``): ``dusty train --until-converged`` on a 316 x 316 grid, end to end,
   with the share of its run that the checks take.

``--quick`` runs a small subset (fewer repeats, sizes up to 10,000). ``--smoke`` only checks that the
benchmark runs: the side by side with one short round, no first-call or sweep or start-up parts (seconds;
the test suite runs it and reads its "same Q" columns).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
import scale  # noqa: E402  (bench/scale.py, beside this script)

SEVEN_ROOMS = ROOT / "apartments" / "seven_rooms.yaml"
ARTICLE_NUMBERS = ROOT / "tests" / "data" / "article_numbers.json"
SIZES = (7, 100, 1_000, 10_000, 100_000)
SWEEP_EPISODES = 2_000
ARTICLE_SWEEP_EPISODES = 200


# ----------------------------------------------------------------------------
# The article's algorithm, as its listing has it


def article_q_learning(R, gamma: float, alpha: float, episodes: int, max_steps: int = 100):
    """The article's listing, literally: returns (Q, moves).

    Dense Q of R's shape; each episode draws a start room with ``np.random.randint``; each of its
    up to ``max_steps`` moves finds the room's doors with ``np.where`` over the row of R, picks one
    with ``np.random.choice``, and updates Q. As in the listing, the current room is never changed
    inside an episode, which ends when a move earns 1. ``moves`` counts the Q updates.
    """
    import numpy as np

    rooms, columns = R.shape
    Q = np.zeros((rooms, columns))
    moves = 0
    for _ in range(episodes):
        here = np.random.randint(0, rooms, 1)
        for _ in range(max_steps):
            row = R[here]
            doors = np.where(row[0] > -1)[0]
            there = np.random.choice(doors, 1)
            Q[here, there] = (1 - alpha) * Q[here, there] + alpha * (R[here, there] + gamma * np.max(Q[there, :]))
            moves += 1
            if R[here, there] == 1:
                break
    return Q, moves


def time_article(R, settings, repeats: int) -> dict:
    import numpy as np

    runs = []
    for repeat in range(repeats):
        np.random.seed(settings.seed + repeat)
        start = time.perf_counter_ns()
        Q, moves = article_q_learning(R, settings.gamma, settings.alpha, settings.episodes, settings.max_steps)
        runs.append(((time.perf_counter_ns() - start) / moves, moves))
    return {
        "ns_per_move": statistics.median(r[0] for r in runs),
        "moves": statistics.median(r[1] for r in runs),
        "q": Q,
    }


def settings_for(episodes: int, seed: int = 0):
    from dusty_cli.model.settings import Settings

    return Settings(alpha=0.8, gamma=0.95, episodes=episodes, max_steps=100, seed=seed)


def compiled_installed() -> bool:
    import importlib.util

    return importlib.util.find_spec("numba") is not None


def median_ns_per_move(run, runs: int) -> tuple[float, int]:
    """``run()`` returns (ns, moves); the median ns per move over ``runs`` calls, and the moves of the last."""
    per_move = []
    for _ in range(runs):
        ns, moves = run()
        per_move.append(ns / moves)
    return statistics.median(per_move), moves


class Contenders:
    """Everything the side by side times, on one apartment and one settings, each as a ``run() -> (ns, moves)``."""

    def __init__(self, rewards, settings, c_loop) -> None:
        import numpy as np

        from dusty_cli.learning.trainer import schedule

        self.rewards, self.settings = rewards, settings
        s = settings
        self.alphas = np.array(schedule(s.alpha, s.alpha_min, s.alpha_decay, s.episodes), dtype=np.float64)
        self.epsilons = np.array(schedule(s.epsilon, s.epsilon_min, s.epsilon_decay, s.episodes), dtype=np.float64)
        # Enough raw draws for any run of these settings, made once (with the margin the loop keeps at its end):
        # the loops below read them instead of running the generator, so they do the kernels' work minus it.
        self.draws = np.random.PCG64(s.seed).random_raw(s.episodes * (1 + 2 * s.max_steps) + 6 * s.max_steps)
        self.indptr = np.ascontiguousarray(rewards.indptr, dtype=np.int64)
        self.target = np.ascontiguousarray(rewards.target, dtype=np.int64)
        self.reward = np.ascontiguousarray(rewards.reward, dtype=np.float64)
        self.tied = np.empty(max(1, int(np.diff(self.indptr).max(initial=0))), dtype=np.int64)
        self.c_loop = c_loop
        self.results: dict[str, np.ndarray] = {}
        self.used = 0

    def train(self, kernel: str):
        from dusty_cli.learning.trainer import train

        def run():
            start = time.perf_counter_ns()
            training = train(self.rewards, self.settings, kernel=kernel)
            ns = time.perf_counter_ns() - start
            self.results[kernel] = training.q
            return ns, training.steps

        return run

    def compiled_loop(self):
        """The compiled kernel's loop alone (``loop.learn`` compiled), on the pre-generated draws (as the C loop)."""
        import numpy as np

        from dusty_cli.learning import loop
        from dusty_cli.learning.kernel_compiled import learn as compiled_learn
        from dusty_cli.learning.trainer import discount_table

        s = self.settings
        graph = (
            self.indptr.astype(np.int32),
            self.target.astype(np.int32),
            self.reward,
            np.zeros(0),
            len(self.indptr) - 1,
        )
        stream = (self.draws >> np.uint64(11)).astype(np.int64)
        plan = (
            self.alphas,
            self.epsilons,
            s.gamma,
            s.max_steps,
            loop.Q_LEARNING,
            np.array(discount_table(s.gamma, s.max_steps)),
        )

        def run():
            table = (
                np.zeros(self.rewards.n_moves),
                np.zeros(self.rewards.n_rooms),
                np.zeros(0),
                self.tied.copy(),
                np.zeros(1),
            )
            state = np.array(loop.new_state(), dtype=np.int64)
            start = time.perf_counter_ns()
            steps = compiled_learn(graph, table, stream, state, plan)
            ns = time.perf_counter_ns() - start
            assert state[loop.EPISODE] == s.episodes
            self.results["compiled loop"] = table[0]
            return ns, steps

        return run

    def c(self):
        import ctypes

        import numpy as np

        s = self.settings
        used = ctypes.c_int64(0)

        def run():
            q, best = np.zeros(self.rewards.n_moves), np.zeros(self.rewards.n_rooms)
            start = time.perf_counter_ns()
            steps = self.c_loop(
                self.indptr.ctypes.data,
                self.target.ctypes.data,
                self.reward.ctypes.data,
                q.ctypes.data,
                best.ctypes.data,
                self.draws.ctypes.data,
                len(self.draws),
                self.alphas.ctypes.data,
                self.epsilons.ctypes.data,
                s.episodes,
                s.gamma,
                s.max_steps,
                self.rewards.n_rooms,
                self.tied.ctypes.data,
                ctypes.byref(used),
            )
            ns = time.perf_counter_ns() - start
            assert steps >= 0, "the C loop ran out of draws"
            self.results["C loop"] = q
            self.used = used.value
            return ns, steps

        return run

    def generator(self, moves: int):
        """numpy's PCG64 making the draws one run reads, charged per move of that run."""
        import numpy as np

        bits = np.random.PCG64(self.settings.seed)

        def run():
            start = time.perf_counter_ns()
            bits.random_raw(self.used)
            return time.perf_counter_ns() - start, moves

        return run


C_SOURCE = Path(__file__).resolve().parent / "c_loop.c"
C_FLAGS = ("-O2", "-ffp-contract=off", "-shared", "-fPIC")


def build_c_loop(folder: Path):
    """Compile bench/c_loop.c into ``folder`` and load it; returns (function, how it was built) or (None, why not)."""
    import ctypes

    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        return None, "no C compiler (cc) found"
    library = folder / "c_loop.so"
    built = subprocess.run([compiler, *C_FLAGS, "-o", str(library), str(C_SOURCE)], capture_output=True, text=True)
    if built.returncode != 0:
        return None, f"cc failed: {built.stderr.strip().splitlines()[-1] if built.stderr.strip() else built.returncode}"
    version = subprocess.run([compiler, "--version"], capture_output=True, text=True).stdout.splitlines()
    function = ctypes.CDLL(str(library)).dusty_c_train
    pointer, i64 = ctypes.c_void_p, ctypes.c_int64
    function.argtypes = [pointer] * 6 + [i64, pointer, pointer, i64, ctypes.c_double, i64, i64, pointer, pointer]
    function.restype = i64
    return function, f"`cc {' '.join(C_FLAGS)}` ({version[0] if version else compiler})"


def first_call_child() -> None:
    """In a fresh process: the one-time costs of the compiled kernel on seven_rooms; prints JSON."""
    from dusty_cli.learning.trainer import train
    from dusty_cli.model.apartment import load_apartment

    rewards = load_apartment(SEVEN_ROOMS).rewards
    settings = settings_for(1000)
    start = time.perf_counter()
    import dusty_cli.learning.kernel_compiled  # noqa: F401  (numba and the kernel's module)

    imported = time.perf_counter()
    train(rewards, settings, kernel="compiled")
    first = time.perf_counter()
    train(rewards, settings, kernel="compiled")
    second = time.perf_counter()
    print(json.dumps({"import_s": imported - start, "first_s": first - imported, "warm_s": second - first}))


def first_call(runs: int) -> dict:
    """Medians of the compiled kernel's one-time costs: with an empty numba cache, and with a filled one."""
    result = {}
    with tempfile.TemporaryDirectory(prefix="dusty-bench-numba-") as folder:
        for kind in ("compile", "cached"):
            measured = []
            for run in range(runs):
                # An empty cache for each compiling run; the compiling runs leave it filled for the cached ones.
                cache = Path(folder) / (f"empty{run}" if kind == "compile" else "empty0")
                env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
                out = subprocess.run(
                    [sys.executable, __file__, "--first-call"], env=env, capture_output=True, text=True, check=True
                )
                measured.append(json.loads(out.stdout))
            result[kind] = {key: statistics.median(m[key] for m in measured) for key in measured[0]}
    return result


def side_by_side(repeats: int, folder: Path, smoke: bool = False) -> list[str]:
    import numpy as np

    from dusty_cli.model.apartment import load_apartment

    apartment = load_apartment(SEVEN_ROOMS)
    settings = settings_for(1000)
    R = apartment.rewards.dense()
    compiled = compiled_installed()
    c_loop, c_how = build_c_loop(folder)
    contenders = Contenders(apartment.rewards, settings, c_loop)
    # name -> (run, runs per round); every round runs each once (the article) or many times (the quick ones),
    # so that all of them meet the same state of this shared machine.
    slow, quick = (2, 5) if smoke else (10, 100)
    plan: dict[str, tuple] = {"python": (contenders.train("python"), slow)}
    if compiled:
        plan["compiled"] = (contenders.train("compiled"), quick)
        plan["compiled loop"] = (contenders.compiled_loop(), quick)
    if c_loop is not None:
        plan["C loop"] = (contenders.c(), quick)
    for run, _ in plan.values():  # warm-up, not timed: numba loads (or compiles) its kernel here
        _, moves = run()
    if c_loop is not None:
        plan["generator"] = (contenders.generator(moves), quick)
    article_runs = []
    timed: dict[str, list[float]] = {name: [] for name in plan}
    for repeat in range(repeats):
        np.random.seed(settings.seed + repeat)
        start = time.perf_counter_ns()
        _Q, article_moves = article_q_learning(R, settings.gamma, settings.alpha, settings.episodes, settings.max_steps)
        article_runs.append(((time.perf_counter_ns() - start) / article_moves, article_moves))
        for name, (run, runs) in plan.items():
            timed[name].append(median_ns_per_move(run, runs)[0])
    article = statistics.median(r[0] for r in article_runs)
    ns = {name: statistics.median(values) for name, values in timed.items()}
    same = {name: bool(np.array_equal(q, contenders.results["python"])) for name, q in contenders.results.items()}
    # A check that the baseline is the article's algorithm: on the article's own R it prints the article's table.
    gap = None
    if not smoke:  # seconds of the listing, and nothing a smoke run checks
        numbers = json.loads(ARTICLE_NUMBERS.read_text(encoding="utf-8"))["seven_rooms"]
        np.random.seed(0)
        q, _ = article_q_learning(np.array(numbers["R"], dtype=float), 0.95, 0.8, 1000)
        gap = float(np.max(np.abs(np.round(q / q.max(), 4) - np.array(numbers["article_normalized_Q"]))))

    c_ns = ns.get("C loop")

    def row(label: str, name: str) -> str:
        versus_c = f"{ns[name] / c_ns:.2f}x" if c_ns else "-"
        identical = "-" if name not in same else "yes" if same[name] else "**no**"
        if name == "python":
            identical = "(itself)"
        return f"| {label} | {moves:,} | {ns[name]:,.1f} | {article / ns[name]:,.0f}x | {versus_c} | {identical} |"

    lines = [
        "### Side by side: seven_rooms, alpha 0.8, gamma 0.95, 1000 episodes, max_steps 100",
        "",
        "| implementation | moves per run | ns per move (median) | vs article | vs C loop | same Q as python |",
        "| --- | ---: | ---: | ---: | ---: | --- |",
        f"| article listing (dense R, np.where, np.random.choice) "
        f"| {statistics.median(r[1] for r in article_runs):,.0f} "
        f"| {article:,.0f} | 1x | - | - |",
        row('dusty `train(kernel="python")`', "python"),
    ]
    if compiled:
        lines.append(row('dusty `train(kernel="compiled")`, warm', "compiled"))
        lines.append(row("compiled loop alone (`kernel_compiled.learn` on pre-made draws)", "compiled loop"))
    if c_loop is not None:
        lines.append(row("C loop (`bench/c_loop.c` on pre-made draws)", "C loop"))
        lines.append(
            f"| numpy `PCG64.random_raw` making one run's {contenders.used:,} draws "
            f"({ns['generator'] * moves / contenders.used:.2f} ns per draw) | {moves:,} | {ns['generator']:,.1f} "
            "| - | - | - |"
        )
    lines += [
        "",
        f"Medians over {repeats} rounds, measured together: each round runs the article listing once and each "
        f"other line many times ({slow} for the Python kernel, {quick} for the others) and keeps that median. All run on "
        f"the R that dusty compiles from apartments/seven_rooms.yaml. *vs article* is the article's ns per move "
        "over the line's; *vs C loop* the line's over the C loop's. *ns per move* of a `train` line is the whole "
        "call (making the kernel, the random draws in chunks, the loop) divided by its moves.",
        "",
    ]
    if compiled and smoke:
        lines += ["The compiled kernel's first call is not measured in a smoke run.", ""]
    elif compiled:
        cost = first_call(max(1, min(repeats, 3)))
        lines += [
            f"The compiled line is **warm**: its first call in the process, which loads numba's cached machine code "
            f"(or compiles it), is not timed. Measured apart, in fresh processes (medians of "
            f"{max(1, min(repeats, 3))}): importing numba and the kernel module takes "
            f'{cost["cached"]["import_s"] * 1000:,.0f} ms; the first `train(kernel="compiled")` then takes '
            f"{cost['cached']['first_s'] * 1000:,.0f} ms with numba's cache filled (the usual case after the first "
            "run) "
            f"and {cost['compile']['first_s']:,.1f} s with an empty cache (compiling); the second call takes "
            f"{cost['cached']['warm_s'] * 1000:,.2f} ms.",
            "",
        ]
    else:
        lines += ["The compiled kernel was not measured: numba is not installed (`pip install -e '.[fast]'`).", ""]
    if c_loop is not None:
        lines += [
            f"The C loop is built at bench time with {c_how} into a temporary folder and called through ctypes. It "
            "makes the same episodes with the same floating-point operations as the kernels, but reads its draws "
            "from an array made beforehand by numpy's `PCG64(seed).random_raw`; the last line is what making those "
            "draws costs, per move. The C loop plus that line is the whole job done in C with numpy's generator.",
            "",
        ]
    else:
        lines += [f"The C loop was not measured: {c_how}.", ""]
    if compiled and c_loop is not None:
        lines += [
            f"Against dusty's targets: the compiled kernel is {article / ns['compiled']:,.0f}x the article's listing "
            f"per move (target: at least 1500x) and {ns['compiled'] / c_ns:.2f}x the C loop "
            f"({ns['compiled'] / (c_ns + ns['generator']):.2f}x the C loop plus the generator; on a run this short "
            f"the kernel's fixed work counts, the long run below holds the 1.5x target); its loop alone is "
            f"{ns['compiled loop'] / c_ns:.2f}x the C loop. The default Python kernel is "
            f"{article / ns['python']:,.0f}x the article's listing (target: at least 30x).",
            "",
        ]
    if gap is not None:
        lines += [
            f"Check of the baseline: run on the article's printed R (seed 0), the listing's normalized table is "
            f"within {gap:.4f} of the article's printed one.",
            "",
        ]
    return lines


LONG_EPISODES = 110_000
"""seven_rooms episodes for the long run: a little over 10^6 moves."""


def long_run(repeats: int, folder: Path) -> list[str]:
    """The compiled kernel on a run of more than a million moves, against the C loop on pre-made draws."""
    import numpy as np

    from dusty_cli.model.apartment import load_apartment

    if not compiled_installed():
        return ["The long run was not measured: numba is not installed.", ""]
    c_loop, how = build_c_loop(folder)
    if c_loop is None:
        return [f"The long run was not measured: {how}.", ""]
    rewards = load_apartment(SEVEN_ROOMS).rewards
    contenders = Contenders(rewards, settings_for(LONG_EPISODES), c_loop)
    plan = {
        "compiled": contenders.train("compiled"),
        "compiled loop": contenders.compiled_loop(),
        "C loop": contenders.c(),
    }
    for run in plan.values():  # warm-up
        _, moves = run()
    timed: dict[str, list[float]] = {name: [] for name in plan}
    for _ in range(repeats):
        for name, run in plan.items():
            timed[name].append(median_ns_per_move(run, 3)[0])
    ns = {name: statistics.median(values) for name, values in timed.items()}
    same = all(np.array_equal(q, contenders.results["compiled"]) for q in contenders.results.values())
    c_ns = ns["C loop"]
    return [
        f"### A long run: seven_rooms, {LONG_EPISODES:,} episodes ({moves:,} moves)",
        "",
        "| implementation | ns per move | vs C loop |",
        "| --- | ---: | ---: |",
        f'| dusty `train(kernel="compiled")`, warm | {ns["compiled"]:.2f} | {ns["compiled"] / c_ns:.2f}x |',
        f"| compiled loop alone, on pre-made draws | {ns['compiled loop']:.2f} | {ns['compiled loop'] / c_ns:.2f}x |",
        f"| C loop, on pre-made draws | {c_ns:.2f} | 1.00x |",
        "",
        f"Medians over {repeats} rounds of 3 runs each; the three tables are bit-identical: "
        f"{'yes' if same else '**no**'}. The compiled kernel's line is the whole `train` call (numpy's generator "
        "making the draws in chunks, the loop, the setup); the C loop reads draws made beforehand. Target: the "
        f"compiled kernel within 1.5x of the C loop; it is {ns['compiled'] / c_ns:.2f}x.",
        "",
    ]


# ----------------------------------------------------------------------------
# The learners and slip


def draws_per_move(rewards, settings, slip: float) -> float:
    """The draws one move takes on average: the Python loop run once over a pre-made stream."""
    import numpy as np

    from dusty_cli.learning import loop
    from dusty_cli.learning.trainer import LEARNER_CODES, discount_table, schedule

    s = settings
    stream = [x >> 11 for x in np.random.PCG64(s.seed).random_raw(s.episodes * (1 + 6 * s.max_steps)).tolist()]
    n_moves, n_rooms = rewards.n_moves, rewards.n_rooms
    twin = 2 * n_moves if s.learner == "double-q" else 0
    graph = (
        rewards.indptr.tolist(),
        rewards.target.tolist(),
        rewards.reward.tolist(),
        [slip] * n_rooms if slip else [],
        n_rooms,
    )
    table = ([0.0] * n_moves, [0.0] * n_rooms, [0.0] * twin, [0] * n_moves, [0.0])
    plan = (
        schedule(s.alpha, s.alpha_min, s.alpha_decay, s.episodes),
        schedule(s.epsilon, s.epsilon_min, s.epsilon_decay, s.episodes),
        s.gamma,
        s.max_steps,
        LEARNER_CODES[s.learner],
        discount_table(s.gamma, s.max_steps),
    )
    state = loop.new_state()
    moves = loop.learn(graph, table, stream, state, plan)
    assert state[loop.EPISODE] == s.episodes
    return state[loop.POS] / moves


def learners(repeats: int, smoke: bool = False) -> list[str]:
    """Per-move cost of each learner, without and with slip, both kernels, measured in the same rounds."""
    from dataclasses import replace

    import numpy as np

    from dusty_cli.learning.trainer import train
    from dusty_cli.model.apartment import load_apartment
    from dusty_cli.model.settings import LEARNERS

    rewards = load_apartment(SEVEN_ROOMS).rewards
    kernels = ["python", "compiled"] if compiled_installed() else ["python"]
    runs = {"python": 1 if smoke else 10, "compiled": 2 if smoke else 100}
    epsilons = (0.3,) if smoke else (1.0, 0.3)
    cases = [(learner, slip, epsilon) for epsilon in epsilons for learner in LEARNERS for slip in (0.0, 0.2)]
    timed: dict[tuple, list[float]] = {(*case, kernel): [] for case in cases for kernel in kernels}
    same: dict[tuple, bool] = {}
    for case in cases:  # warm-up (numba compiles or loads here) and the bit-identity check
        learner, slip, epsilon = case
        settings = replace(settings_for(1000), learner=learner, epsilon=epsilon)
        results = [train(rewards, settings, slip=slip, kernel=kernel) for kernel in kernels]
        same[case] = all(np.array_equal(r.q, results[0].q) and r.steps == results[0].steps for r in results)
    for _ in range(repeats):
        for case in cases:
            learner, slip, epsilon = case
            settings = replace(settings_for(1000), learner=learner, epsilon=epsilon)
            for kernel in kernels:

                def run(settings=settings, slip=slip, kernel=kernel):
                    start = time.perf_counter_ns()
                    result = train(rewards, settings, slip=slip, kernel=kernel)
                    return time.perf_counter_ns() - start, result.steps

                timed[(*case, kernel)].append(median_ns_per_move(run, runs[kernel])[0])
    ns = {key: statistics.median(values) for key, values in timed.items()}
    lines = [
        "### Learners and slip: seven_rooms, alpha 0.8, gamma 0.95, 1000 episodes, max_steps 100",
        "",
        "| learner | epsilon | slip | draws per move | Python ns/move | vs q | compiled ns/move | vs q | "
        "compiled same Q |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    for learner, slip, epsilon in cases:
        settings = replace(settings_for(1000), learner=learner, epsilon=epsilon)
        cells = []
        for kernel in kernels:
            mine, q = ns[(learner, slip, epsilon, kernel)], ns[("q", 0.0, epsilon, kernel)]
            cells.append(f"{mine:,.1f} | {mine / q:.2f}x")
        if len(kernels) == 1:
            cells.append("not installed | -")
        identical = "yes" if same[(learner, slip, epsilon)] else "**no**"
        if len(kernels) == 1:
            identical = "-"
        lines.append(
            f"| {learner} | {epsilon:g} | {slip:g} | {draws_per_move(rewards, settings, slip):.2f} | "
            f"{' | '.join(cells)} | {identical} |"
        )
    lines += [
        "",
        f"Medians over {repeats} rounds; each round runs every line {runs['python']} times with the Python kernel"
        + (f" and {runs['compiled']} times with the compiled one (warm)" if len(kernels) > 1 else "")
        + ", and keeps the median. *vs q* is the line's cost over Q-learning's at the same epsilon without "
        "slip. *draws per move* counts every draw of the run (start rooms included) over its moves: slip adds "
        "one draw per move, and one more on the moves that slip.",
        "",
    ]
    return lines


# ----------------------------------------------------------------------------
# The size sweep


def grid_shape(rooms: int) -> tuple[int, int]:
    """The most nearly square W x H grid with exactly ``rooms`` rooms (a row when ``rooms`` is prime)."""
    height = max(h for h in range(1, int(rooms**0.5) + 1) if rooms % h == 0)
    return rooms // height, height


def peak_rss_mib() -> float:
    """This process's peak resident memory, MiB. On Linux VmHWM: ``ru_maxrss`` there also counts the memory the
    parent process had when it forked this one (the benchmark's own, numba and all)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def child(path: str, episodes: int) -> None:
    """One measurement in a fresh process: load, train, peak memory; prints JSON."""
    before = peak_rss_mib()
    from dusty_cli.learning.trainer import train
    from dusty_cli.model.apartment import load_apartment

    settings = settings_for(episodes)
    imported = peak_rss_mib()
    start = time.perf_counter_ns()
    apartment = load_apartment(path)
    loaded = time.perf_counter_ns()
    rewards = apartment.rewards
    compiled = time.perf_counter_ns()
    training = train(rewards, settings, kernel="python")
    trained = time.perf_counter_ns()
    peak = peak_rss_mib()

    def warm(kernel: str) -> float:
        """The cost per move once the process is warm: three more runs, the median."""
        runs = []
        for _ in range(3):
            start_warm = time.perf_counter_ns()
            again = train(rewards, settings, kernel=kernel)
            runs.append((time.perf_counter_ns() - start_warm) / again.steps)
            assert again.steps == training.steps and bool((again.q == training.q).all()), kernel
        return statistics.median(runs)

    def marginal(kernel: str) -> float:
        """The cost of one more move, without the per-run setup (turning the arrays into lists, the
        first draws): (time at twice the episodes - time at the episodes) / (the moves they add)."""
        double = settings_for(2 * episodes)
        single_ns, double_ns = [], []
        for _ in range(3):
            start_single = time.perf_counter_ns()
            once = train(rewards, settings, kernel=kernel)
            single_ns.append(time.perf_counter_ns() - start_single)
            start_double = time.perf_counter_ns()
            twice = train(rewards, double, kernel=kernel)
            double_ns.append(time.perf_counter_ns() - start_double)
        return (statistics.median(double_ns) - statistics.median(single_ns)) / (twice.steps - once.steps)

    python_ns = warm("python")
    python_marginal = marginal("python")
    compiled_ns = compiled_marginal = None
    if compiled_installed():  # after the peak was read: numba's import is not dusty's default path
        train(rewards, settings, kernel="compiled")  # loads (or compiles) the kernel; not timed
        compiled_ns = warm("compiled")
        compiled_marginal = marginal("compiled")
    text_map = Path(path).with_suffix(".map.yaml")
    map_load_s = None
    if text_map.exists():
        before_map = time.perf_counter_ns()
        same = load_apartment(text_map)
        map_load_s = (time.perf_counter_ns() - before_map) / 1e9
        assert same.rooms == apartment.rooms and same.doors == apartment.doors, "the text map is the same plan"
    print(
        json.dumps(
            {
                "rooms": len(apartment.rooms),
                "doors": len(apartment.doors),
                "load_s": (loaded - start) / 1e9,
                "map_load_s": map_load_s,
                "compile_s": (compiled - loaded) / 1e9,
                "train_s": (trained - compiled) / 1e9,
                "total_s": (trained - start) / 1e9,
                "steps": training.steps,
                "ns_per_move": python_ns,
                "compiled_ns_per_move": compiled_ns,
                "marginal_ns_per_move": python_marginal,
                "compiled_marginal_ns_per_move": compiled_marginal,
                "cold_ns_per_move": (trained - compiled) / training.steps,
                "rss_start_mib": before,
                "rss_imported_mib": imported,
                "peak_rss_mib": peak,
            }
        )
    )


def cli_env(folder: str) -> dict[str, str]:
    """The environment for timing the CLI: 100 columns, no colour, and a private bytecode cache in ``folder``, so
    that every module loads from bytecode as after a normal install, even where PYTHONDONTWRITEBYTECODE is set
    (it would make Python compile dusty's sources on every run, but not the dependencies' installed bytecode)."""
    env = {key: value for key, value in os.environ.items() if key not in ("PYTHONDONTWRITEBYTECODE", "CI")}
    env.update(COLUMNS="100", NO_COLOR="1", PYTHONPYCACHEPREFIX=str(Path(folder) / "pycache"))
    return env


# Runs a command and prints its wall clock and peak RSS (wait4's ru_maxrss). A small launcher, because a child's
# ru_maxrss starts from the memory of the process that forked it: this one is small, the benchmark is not.
LAUNCHER = """
import json, os, subprocess, sys, time
start = time.perf_counter()
process = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
error = process.stderr.read().decode(errors="replace")
_, status, usage = os.wait4(process.pid, 0)
print(json.dumps({"s": time.perf_counter() - start, "mib": usage.ru_maxrss / 1024,
                  "code": os.waitstatus_to_exitcode(status), "error": error}))
"""


def run_measured(argv: list[str], cwd: str) -> tuple[float, float]:
    """Run a command; return its wall-clock seconds and its own peak RSS in MiB."""
    out = subprocess.run(
        [sys.executable, "-c", LAUNCHER, *argv], cwd=cwd, env=cli_env(cwd), capture_output=True, text=True, check=True
    )
    result = json.loads(out.stdout)
    if result["code"] != 0:
        raise RuntimeError(f"{' '.join(argv)} failed ({result['code']}): {result['error']}")
    return result["s"], result["mib"]


def sweep(sizes: list[int], repeats: int, article_max: int, article_repeats: int) -> list[str]:
    from dusty_cli.model.apartment import load_apartment
    from dusty_cli.reading.files import write_atomic
    from dusty_cli.run.generate import grid_plan

    rows = []
    with tempfile.TemporaryDirectory(prefix="dusty-bench-") as folder:
        for size in sizes:
            width, height = grid_shape(size)
            path = Path(folder) / f"grid_{width}x{height}.yaml"
            plan = grid_plan(width, height, seed=0)
            write_atomic(path, plan.to_yaml())
            write_atomic(path.with_suffix(".map.yaml"), plan.to_grid_yaml())  # the same plan as a text map
            runs = []
            for _ in range(repeats):
                out = subprocess.run(
                    [sys.executable, __file__, "--child", str(path), str(SWEEP_EPISODES)],
                    capture_output=True,
                    text=True,
                    check=True,
                )
                runs.append(json.loads(out.stdout))
            row = {
                key: statistics.median(run[key] for run in runs) if runs[0][key] is not None else None
                for key in runs[0]
            }
            command = [*dusty_command(), "train", path.name, "--episodes", str(SWEEP_EPISODES), "--out", "policy.json"]
            ends = [run_measured(command, folder) for _ in range(repeats + 1)][1:]  # the first fills the bytecode cache
            row["cli_s"] = statistics.median(end[0] for end in ends)
            row["cli_mib"] = statistics.median(end[1] for end in ends)
            row["policy_mib"] = (Path(folder) / "policy.json").stat().st_size / 2**20
            row["shape"] = f"{width} x {height}"
            row["mib"] = path.stat().st_size / 2**20
            row["article"] = None
            if size <= article_max:
                rewards = load_apartment(path).rewards
                row["article"] = time_article(rewards.dense(), settings_for(ARTICLE_SWEEP_EPISODES), article_repeats)
            rows.append(row)
    fastest = min(row["ns_per_move"] for row in rows)
    compiled = [row["compiled_ns_per_move"] for row in rows if row["compiled_ns_per_move"] is not None]
    fastest_compiled = min(compiled) if compiled else None
    cheapest_marginal = min(row["marginal_ns_per_move"] for row in rows)
    compiled_marginals = [row["compiled_marginal_ns_per_move"] for row in rows if row["compiled_marginal_ns_per_move"]]
    cheapest_compiled_marginal = min(compiled_marginals) if compiled_marginals else None
    lines = [
        f"### Size sweep: generated grids, one dusty room, {SWEEP_EPISODES:,} episodes, max_steps 100",
        "",
        "| rooms | grid | doors | file MiB | load s | text map load s | train s | ns/move | vs fastest | compiled ns/move | vs fastest "
        "| marginal ns/move | vs cheapest | compiled marginal | vs cheapest "
        "| load + train s | peak RSS MiB | article ns/move | speed-up |",
        "| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: "
        "| ---: | ---: |",
    ]
    for row in rows:
        article = row["article"]
        versus = (
            f"{article['ns_per_move']:,.0f} | {article['ns_per_move'] / row['ns_per_move']:,.1f}x"
            if article
            else ("skipped (dense N x N) | -")
        )
        fast = row["compiled_ns_per_move"]
        fast_text = f"{fast:,.1f} | {fast / fastest_compiled:.2f}x" if fast is not None else "not installed | -"
        extra = row["marginal_ns_per_move"]
        fast_extra = row["compiled_marginal_ns_per_move"]
        extra_text = f"{extra:,.0f} | {extra / cheapest_marginal:.2f}x | " + (
            f"{fast_extra:,.1f} | {fast_extra / cheapest_compiled_marginal:.2f}x" if fast_extra else "not installed | -"
        )
        lines.append(
            f"| {row['rooms']:,.0f} | {row['shape']} | {row['doors']:,.0f} | {row['mib']:.2f} | {row['load_s']:.3f} "
            f"| {row['map_load_s']:.3f} "
            f"| {row['train_s']:.3f} | {row['ns_per_move']:,.0f} | {row['ns_per_move'] / fastest:.2f}x | {fast_text} "
            f"| {extra_text} | {row['total_s']:.2f} | {row['peak_rss_mib']:,.0f} | {versus} |"
        )
    imported = statistics.median(row["rss_imported_mib"] for row in rows)
    lines += [
        "",
        f"Each size: medians over {repeats} fresh processes. *load s* is `load_apartment` on the generated file "
        "(read, YAML compose, checks); *train s* is the first `trainer.train` of the process (the Python kernel); "
        "*ns/move* is the time per move (Q update), the median of three more runs in the same process (the first run "
        "pays one-time costs such as the first chunk of draws); *compiled ns/move* the same for "
        '`train(kernel="compiled")` after one untimed call that loads numba\'s cached kernel, with the same Q and '
        "steps (checked); *marginal ns/move* is what one more move costs, without the per-run setup that a whole "
        "run's ns/move spreads over its moves (turning the reward arrays into lists, fetching the first draws): the "
        f"time of a {2 * SWEEP_EPISODES:,}-episode run less that of a {SWEEP_EPISODES:,}-episode one, over the moves "
        "it adds; *load + train s* is load, compiling the reward arrays and the first "
        f"run. *peak RSS* is the process's peak resident memory up to then (VmHWM; before numba is imported), about "
        f"{imported:.0f} MiB "
        "of which is the interpreter with numpy and yaml imported. The article column runs the listing on the "
        f"same grid's dense R for {ARTICLE_SWEEP_EPISODES} episodes (medians over {article_repeats} repeats), only up "
        f"to {article_max:,} rooms.",
        "",
        f"End to end, `dusty train FILE --episodes {SWEEP_EPISODES}` on the same files: loading, the exact solution, "
        "training with the learning curve, saving the policy and printing (a summary above 30 rooms), as a user "
        f"runs it; the process's wall clock and its own peak RSS, medians over {repeats} runs.",
        "",
        "| rooms | `dusty train` s | peak RSS MiB | policy file MiB |",
        "| ---: | ---: | ---: | ---: |",
        *(
            f"| {row['rooms']:,.0f} | {row['cli_s']:.2f} | {row['cli_mib']:,.0f} | {row['policy_mib']:.2f} |"
            for row in rows
        ),
        "",
    ]
    return lines


# ----------------------------------------------------------------------------
# Start-up


def dusty_command() -> list[str]:
    script = Path(sys.executable).with_name("dusty")
    return [str(script)] if script.exists() else [sys.executable, "-m", "dusty_cli"]


FLOOR_IMPORTS = "import numpy, yaml, pydantic, typer, rich.console, rich.table"

# The `train` floor, then `dusty train` with the command's body replaced by a no-op: typer still builds the command
# and turns every option into its value. So this run costs the floor plus typer's parsing, and nothing of dusty's
# work but importing dusty_cli.cli (about a millisecond).
PARSE_ONLY = (
    FLOOR_IMPORTS
    + """
import functools, sys
import dusty_cli.cli as cli
for command in cli.app.registered_commands:
    if command.callback.__name__ == "train_command":
        command.callback = functools.wraps(command.callback)(lambda **options: None)
sys.argv = ["dusty", *sys.argv[1:]]
cli.main()
"""
)

# (module, function, what it is) for the in-process breakdown of one `dusty train`.
STAGES = (
    (
        "typer.core",
        "build_runtime_param",
        "typer turning the options into values (it imports typer._adapters and "
        "builds a pydantic TypeAdapter per option, given or not)",
    ),
    ("dusty_cli.model.apartment", "load_apartment", "dusty: load the apartment file"),
    ("dusty_cli.learning.solver", "solve", "dusty: exact solution (value iteration) for the convergence report"),
    (
        "dusty_cli.learning.trainer",
        "train",
        "dusty: train, recording the learning curve (its first call imports numpy.random)",
    ),
    ("dusty_cli.learning.solver", "compare", "dusty: compare with the exact solution"),
    ("dusty_cli.reading.outputs", "write_outputs", "dusty: save the policy"),
    ("dusty_cli.text.render", "print_training", "dusty: print the table, routes and report"),
)
DUSTY_MODULES = (
    "dusty_cli.model.apartment",
    "dusty_cli.learning.solver",
    "dusty_cli.learning.trainer",
    "dusty_cli.learning.policy_file",
    "dusty_cli.run.training",
    "dusty_cli.text.render",
)


def stages_child(args: list[str]) -> None:
    """One `dusty train` in this process with its parts timed; prints JSON {part: seconds}. Not for wall time."""
    import functools
    import importlib

    spent: dict[str, float] = {}
    start = time.perf_counter()
    exec(FLOOR_IMPORTS)
    spent["the floor's imports (numpy, yaml, pydantic, typer, rich.console, rich.table)"] = time.perf_counter() - start
    start = time.perf_counter()
    import dusty_cli.cli as cli

    spent["dusty: import dusty_cli.cli"] = time.perf_counter() - start
    start = time.perf_counter()
    for name in DUSTY_MODULES:  # imported here, not inside the command, so that their functions can be timed
        importlib.import_module(name)
    spent["dusty: import the modules `train` needs (" + ", ".join(DUSTY_MODULES) + ")"] = time.perf_counter() - start
    for module_name, function_name, label in STAGES:
        module = importlib.import_module(module_name)
        function = getattr(module, function_name)

        def timed(*a, _function=function, _label=label, **k):
            began = time.perf_counter()
            try:
                return _function(*a, **k)
            finally:
                spent[_label] = spent.get(_label, 0.0) + time.perf_counter() - began

        wrapped = functools.wraps(function)(timed)
        for loaded in list(sys.modules.values()):  # where it is defined and every module that imported it
            if getattr(loaded, "__name__", "").startswith("dusty_cli"):
                for attribute, value in list(vars(loaded).items()):
                    if value is function:
                        setattr(loaded, attribute, wrapped)
        setattr(module, function_name, wrapped)
    sys.argv = ["dusty", *args]
    start = time.perf_counter()
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            cli.main()
    except SystemExit as done:
        assert not done.code, done.code
    spent["total: the command, from typer's start to its end"] = time.perf_counter() - start
    print(json.dumps(spent))


def startup(runs: int) -> list[str]:
    dusty = dusty_command()
    seven = ["train", "apartments/seven_rooms.yaml"]
    floor = FLOOR_IMPORTS
    commands = {  # all run in the same rounds, interleaved
        "help": [*dusty, "--help"],
        "help floor": [sys.executable, "-c", "import typer, typer.rich_utils"],
        "train": [*dusty, *seven],
        "train floor": [sys.executable, "-c", floor],
        # For information: `import pydantic` is lazy, while parsing options makes typer import typer._adapters,
        # which loads the pydantic modules it needs; this floor includes them.
        "train floor + adapters": [sys.executable, "-c", floor + ", typer._adapters"],
        "parse only": [sys.executable, "-c", PARSE_ONLY, *seven],
    }
    rows = [
        ("`dusty --help`", "help", '`python -c "import typer, typer.rich_utils"`', "help floor"),
        ("`dusty train apartments/seven_rooms.yaml`", "train", f'`python -c "{floor}"`', "train floor"),
        ("(same)", "train", "the same + `typer._adapters`", "train floor + adapters"),
        (
            "the `train` floor, then `dusty train …` with a no-op body (typer's parsing)",
            "parse only",
            "the `train` floor",
            "train floor",
        ),
    ]
    with tempfile.TemporaryDirectory(prefix="dusty-bench-") as folder:
        (Path(folder) / "apartments").mkdir()
        shutil.copy(SEVEN_ROOMS, Path(folder) / "apartments" / "seven_rooms.yaml")
        env = cli_env(folder)  # its bytecode cache is written in the warm-up round
        times: dict[str, list[float]] = {key: [] for key in commands}
        for _ in range(runs + 1):  # the first round only warms the caches
            for key, argv in commands.items():
                start = time.perf_counter()
                subprocess.run(argv, cwd=folder, env=env, check=True, capture_output=True)
                times[key].append(time.perf_counter() - start)
        parts = []
        for _ in range(runs):
            out = subprocess.run(
                [sys.executable, __file__, "--stages", *seven],
                cwd=folder,
                env=env,
                check=True,
                capture_output=True,
                text=True,
            )
            parts.append(json.loads(out.stdout))
    ms = {key: statistics.median(values[1:]) * 1000 for key, values in times.items()}
    lines = [
        "### Start-up",
        "",
        "| command | median ms | floor | floor median ms | ratio |",
        "| --- | ---: | --- | ---: | ---: |",
    ]
    for name, key, floor_name, floor_key in rows:
        ratio = ms[key] / ms[floor_key]
        lines.append(f"| {name} | {ms[key]:.0f} | {floor_name} | {ms[floor_key]:.0f} | {ratio:.2f}x |")
    lines += [
        "",
        f"Medians over {runs} runs of each, interleaved, after one warm-up round that also fills a private "
        "bytecode cache (PYTHONPYCACHEPREFIX), so both sides load compiled modules. Of `dusty train`'s "
        f"{ms['train'] - ms['train floor']:.0f} ms above its floor, {ms['parse only'] - ms['train floor']:.0f} ms "
        "is typer parsing the command line (the no-op row) and "
        f"{ms['train'] - ms['parse only']:.0f} ms is dusty's own work.",
        "",
        f"Where the time of one `dusty train apartments/seven_rooms.yaml` goes, measured inside the process (medians "
        f"of {runs} runs; the parts are timed apart, so they do not add up exactly to the total):",
        "",
        "| part | ms |",
        "| --- | ---: |",
    ]
    for label in parts[0]:
        lines.append(f"| {label} | {statistics.median(part.get(label, 0.0) for part in parts) * 1000:.1f} |")
    lines.append("")
    return lines


# ----------------------------------------------------------------------------
# Sweeps: one process against two, and a Dask cluster of two workers

ENGINES_EPISODES = 6_000
ENGINES_SWEEP = f"""\
apartments:
  - {{generate: grid, width: 4, height: 4, seed: 1}}
  - {{generate: grid, width: 5, height: 5, seed: 2}}
  - {{generate: building, floors: 2, rooms_per_floor: 4, seed: 3}}
  - {{generate: random, rooms: 20, extra_doors: 5, seed: 4}}
settings:
  alpha: [0.5, 0.8]
  episodes: {ENGINES_EPISODES}
seeds: 8
"""
"""4 small apartments x 2 combinations x 8 seeds = 64 runs of about 70 ms each."""
TINY_SWEEP = "apartments: [{generate: grid, width: 2, height: 1}]\nsettings: {episodes: 1}\nseeds: %d\n"
"""Runs that train one episode on two rooms: what is left of their time is the sweep's own cost."""


def _burn(_: int) -> float:
    """A pure-Python loop (about 0.2 s): what this machine's cores give two processes at the moment."""
    start = time.perf_counter()
    total = 0
    for value in range(6_000_000):
        total += value
    return time.perf_counter() - start


def cpu_ceiling() -> float:
    """How much faster two processes finish two loops than one process finishes one loop twice (2.0: two free cores)."""
    import multiprocessing

    start = time.perf_counter()
    _burn(0)
    _burn(0)
    alone = time.perf_counter() - start
    with multiprocessing.get_context("fork").Pool(2) as pool:
        start = time.perf_counter()
        pool.map(_burn, [0, 1])
        together = time.perf_counter() - start
    return alone / together


def sweep_engines(
    repeats: int, folder: Path, tiny_runs: int = 512, memory_runs: tuple[int, int] = (1_000, 8_000)
) -> list[str]:
    """``dusty sweep`` per engine, in interleaved rounds: a 64-run sweep, the engine's start-up and per-run costs."""
    sweep_file = folder / "engines.yaml"
    sweep_file.write_text(ENGINES_SWEEP, encoding="utf-8")
    few = max(16, tiny_runs // 8)
    sweeps = {"engines": sweep_file}
    for count in (few, tiny_runs):
        sweeps[f"tiny-{count}"] = folder / f"tiny-{count}.yaml"
        sweeps[f"tiny-{count}"].write_text(TINY_SWEEP % count, encoding="utf-8")
    engines: dict[str, list[str]] = {"1 process": ["--jobs", "1"], "2 processes": ["--jobs", "2"]}
    cluster = None
    try:
        import distributed

        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
        engines["Dask, 2 workers (local cluster)"] = ["--scheduler", cluster.scheduler_address]
    except ImportError:
        pass
    try:
        walls: dict[tuple[str, str], list[float]] = {(name, kind): [] for name in engines for kind in sweeps}
        inside: dict[str, list[float]] = {name: [] for name in engines}
        expected: dict[str, bytes] = {}
        ceilings: list[float] = []
        for number in range(repeats + 1):  # round 0 warms every engine up and is not counted
            if number:
                ceilings.append(cpu_ceiling())
            for index, (name, options) in enumerate(engines.items()):
                for kind, path in sweeps.items():
                    out = folder / f"{kind}-{number}-{index}.jsonl"
                    elapsed, _ = run_measured(
                        [*dusty_command(), "sweep", str(path), "--out", str(out), *options], str(folder)
                    )
                    data = out.read_bytes()
                    if expected.setdefault(kind, data) != data:
                        raise RuntimeError(f"{name} wrote other results than the first engine for {kind}")
                    if number:
                        walls[(name, kind)].append(elapsed)
                        if kind == f"tiny-{tiny_runs}":
                            times = out.with_suffix(".times.jsonl").open(encoding="utf-8")
                            inside[name].append(statistics.median(json.loads(line)["seconds"] for line in times))
        one = statistics.median(walls[("1 process", "engines")])
        lines = [
            "### Sweeps: engines side by side",
            "",
            f"`dusty sweep` (the whole command, a fresh process each time) on 64 runs: 4 small generated apartments "
            f"x 2 settings x 8 seeds, {ENGINES_EPISODES:,} episodes. Interleaved rounds, medians of {repeats}; every "
            f"engine's results file is byte-identical to the first's. The machine's ceiling, measured in the same "
            f"rounds: two processes ran a pure-Python loop {statistics.median(ceilings):.2f}x as fast as one (2.00x "
            f"when both cores are free). An engine's costs come from sweeps of {few} and {tiny_runs} runs that train "
            f"1 episode on 2 rooms: the per-run cost is the difference of the two per extra run, times the workers, "
            f"less the time a run takes inside its worker (what is left: batching, transport, the results file); "
            f"start-up is what the small sweep takes beyond its runs (dusty's own start, the pool's, connecting). "
            f"The Dask cluster was up already.",
            "",
            "| engine | 64 runs, s | vs 1 process | start-up, ms | per-run cost, ms | run inside its worker, ms |",
            "| --- | ---: | ---: | ---: | ---: | ---: |",
        ]
        for name in engines:
            wall = statistics.median(walls[(name, "engines")])
            small = statistics.median(walls[(name, f"tiny-{few}")])
            large = statistics.median(walls[(name, f"tiny-{tiny_runs}")])
            workers = 1 if name == "1 process" else 2
            per_run_wall = (large - small) / (tiny_runs - few)
            own = statistics.median(inside[name])
            lines.append(
                f"| {name} | {wall:.2f} | {one / wall:.2f}x | {(small - few * per_run_wall) * 1000:.0f} | "
                f"{(per_run_wall * workers - own) * 1000:.2f} | {own * 1000:.2f} |"
            )
        lines.append("")
    finally:
        if cluster is not None:
            cluster.close()
    lines += sweep_memory(folder, memory_runs)
    return lines


def sweep_memory(folder: Path, runs: tuple[int, int]) -> list[str]:
    """Peak RSS of ``dusty sweep`` (one job) on tiny sweeps of two sizes: the results stream to the file."""
    lines = ["| runs (1 job, tiny) | wall, s | peak RSS, MiB | results file, MiB |", "| ---: | ---: | ---: | ---: |"]
    for count in runs:
        path = folder / f"memory-{count}.yaml"
        path.write_text(TINY_SWEEP % count, encoding="utf-8")
        seconds, mib = run_measured([*dusty_command(), "sweep", str(path), "--jobs", "1"], str(folder))
        size = path.with_name(f"memory-{count}.results.jsonl").stat().st_size / 2**20
        lines.append(f"| {count:,} | {seconds:.2f} | {mib:.1f} | {size:.2f} |")
    return ["Memory of `dusty sweep` as the number of runs grows:", "", *lines, ""]


# ----------------------------------------------------------------------------


def machine() -> list[str]:
    import numpy as np

    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return [
        f"Machine: {cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}; "
        f"Python {platform.python_version()}, numpy {np.__version__}.",
        "",
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and sizes up to 10,000 rooms")
    parser.add_argument("--smoke", action="store_true", help="a few seconds: does the benchmark run, bit-identically?")
    parser.add_argument("--sizes", help="comma-separated room counts for the sweep, e.g. 7,100,1000")
    parser.add_argument("--repeats", type=int, help="repeats per measurement (default 5, quick 2)")
    parser.add_argument("--runs", type=int, help="start-up runs per command (default 15, quick 5)")
    parser.add_argument("--article-max", type=int, default=1_000, help="largest sweep size for the article baseline")
    parser.add_argument(
        "--skip",
        action="append",
        default=[],
        choices=[
            "side",
            "long",
            "sweep",
            "startup",
            "draw",
            "engines",
            "commands",
            "exact",
            "seeds",
            "converge",
            "maps",
            "tours",
        ],
        help="leave a part out (repeatable)",
    )
    parser.add_argument("--child", nargs=2, metavar=("PATH", "EPISODES"), help=argparse.SUPPRESS)
    parser.add_argument("--first-call", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--stages", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    parser.add_argument("--solve-child", nargs=2, type=int, metavar=("WIDTH", "HEIGHT"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT))  # dusty_cli from this checkout, installed or not
    if args.solve_child:
        scale.solve_child(*args.solve_child)
        return
    if args.child:
        child(args.child[0], int(args.child[1]))
        return
    if args.first_call:
        first_call_child()
        return
    if args.stages is not None:
        stages_child(args.stages)
        return
    repeats = args.repeats or (2 if args.quick else 5)
    runs = args.runs or (5 if args.quick else 15)
    if args.sizes:
        sizes = [int(s.replace("_", "")) for s in args.sizes.split(",") if s.strip()]
    else:
        sizes = [s for s in SIZES if not args.quick or s <= 10_000]
    if args.smoke:
        repeats, args.skip = 1, ["long", "sweep", "startup", "engines", "commands", "exact", "seeds", "converge"]
    lines = ["## dusty benchmarks", "", *machine()]
    if "side" not in args.skip:
        with tempfile.TemporaryDirectory(prefix="dusty-bench-c-") as folder:
            lines += side_by_side(repeats, Path(folder), smoke=args.smoke)
        lines += learners(repeats, smoke=args.smoke)
        print("\n".join(lines), flush=True)
        lines = []
    if "long" not in args.skip:
        with tempfile.TemporaryDirectory(prefix="dusty-bench-c-") as folder:
            print("\n".join(long_run(max(1, min(repeats, 3)), Path(folder))), flush=True)
    if "exact" not in args.skip:
        side = 300 if args.quick else 1000
        print("\n".join(scale.exact_at_scale(run_measured, dusty_command(), side, side)), flush=True)
        print("\n".join(scale.versus_mdptoolbox((2_500, 10_000) if args.quick else (10_000, 40_000))), flush=True)
    if "sweep" not in args.skip:
        lines += sweep(sizes, max(1, min(repeats, 3)), args.article_max, max(1, min(repeats, 3)))
        print("\n".join(lines), flush=True)
        lines = []
    if "startup" not in args.skip:
        print("\n".join(startup(runs)), flush=True)
    if "draw" not in args.skip:
        print("\n".join(drawings(max(1, min(repeats, 3)), args.quick, smoke=args.smoke)), flush=True)
    if "commands" not in args.skip:
        sizes = (100, 1_000, 10_000) if args.quick else scale.COMMAND_SIZES
        print("\n".join(scale.every_command(sizes, max(1, min(repeats, 3)), run_measured, dusty_command())), flush=True)
    if "seeds" not in args.skip:
        print(
            "\n".join(
                scale.seeds_on_two_cores(
                    run_measured, dusty_command(), 30 if args.quick else 100, 1 if args.quick else 5
                )
            ),
            flush=True,
        )
    if "converge" not in args.skip:
        with tempfile.TemporaryDirectory(prefix="dusty-bench-c-") as c_folder:
            c_loop, _ = build_c_loop(Path(c_folder))
            side = 30 if args.quick else 316
            print("\n".join(scale.until_converged(run_measured, dusty_command(), side, c_loop=c_loop)), flush=True)
    if "maps" not in args.skip:  # bench_maps.py: finding rooms in real maps, import speed
        from bench_maps import maps_section

        print("\n".join(maps_section(max(1, min(repeats, 3)), args.quick, smoke=args.smoke)), flush=True)
    if "tours" not in args.skip:  # bench_tours.py: what clean: all costs per move, exact tours up to 12 dusty rooms
        from bench_tours import tours_section

        print("\n".join(tours_section(max(1, min(repeats, 3)), args.quick, smoke=args.smoke)), flush=True)
    if "engines" not in args.skip:
        with tempfile.TemporaryDirectory(prefix="dusty-bench-sweep-") as folder:
            smaller = {"tiny_runs": 256, "memory_runs": (500, 4_000)} if args.quick else {}
            print("\n".join(sweep_engines(repeats, Path(folder), **smaller)), flush=True)


# ----------------------------------------------------------------------------
# Drawings

DRAW_CASES = (
    ("apartments/seven_rooms.yaml", None, "seven rooms (positions)"),
    (None, ["grid", "5", "5"], "5 x 5 grid heat map"),
    (None, ["random", "--rooms", "40", "--extra-doors", "10"], "random plan, 40 rooms (positions)"),
    (
        None,
        ["random", "--rooms", "200", "--extra-doors", "100", "--no-positions"],
        "random plan, 200 rooms, laid out automatically",
    ),
    (
        None,
        ["random", "--rooms", "500", "--extra-doors", "250", "--no-positions"],
        "random plan, 500 rooms, laid out automatically",
    ),
    (None, ["grid", "100", "100"], "100 x 100 grid heat map"),
    (None, ["grid", "200", "200"], "200 x 200 grid heat map"),
)


def drawings(repeats: int, quick: bool, smoke: bool = False) -> list[str]:
    """``dusty draw FILE --exact`` end to end, to SVG and to PNG (with the png extra): wall clock, peak RSS, size.

    A smoke run draws the two small cases as SVG only."""
    try:
        import matplotlib  # noqa: F401

        formats = ("svg",) if smoke else ("svg", "png")
    except ImportError:
        formats = ("svg",)
    lines = [
        "",
        "### dusty draw",
        "",
        "`dusty draw FILE --exact --out OUT` end to end (median of "
        f"{repeats}; load, exact solution, layout, drawing, writing).",
        "",
        "| drawing | rooms | "
        + " | ".join(f"{f.upper()} s | {f.upper()} MiB RSS | {f.upper()} file" for f in formats)
        + " |",
        "| --- | ---: | " + " | ".join("---: | ---: | ---:" for _ in formats) + " |",
    ]
    with tempfile.TemporaryDirectory(prefix="dusty-bench-draw-") as folder:
        for number, (bundled, generate, what) in enumerate(DRAW_CASES[:2] if smoke else DRAW_CASES):
            if quick and generate and "200" in generate[1:3] and generate[0] == "grid":
                continue
            path = Path(folder) / f"plan{number}.yaml"
            if bundled:
                shutil.copy(ROOT / bundled, path)
            else:
                args = [a for a in generate if a != "--no-positions"]
                subprocess.run(
                    [*dusty_command(), "generate", *args, "--out", str(path)], check=True, capture_output=True
                )
                if "--no-positions" in generate:
                    text = path.read_text(encoding="utf-8")
                    path.write_text(text[: text.index("positions:")], encoding="utf-8")
            from dusty_cli.model.apartment import load_apartment

            rooms = len(load_apartment(path).rooms)
            cells = []
            for fmt in formats:
                out = Path(folder) / f"plan{number}.{fmt}"
                runs = [
                    run_measured([*dusty_command(), "draw", str(path), "--exact", "--out", str(out)], folder)
                    for _ in range(repeats)
                ]
                cells.append(
                    f"{statistics.median(r[0] for r in runs):.2f} | {statistics.median(r[1] for r in runs):.0f} | "
                    f"{out.stat().st_size / 2**20:.2f} MiB"
                )
            lines.append(f"| {what} | {rooms:,} | " + " | ".join(cells) + " |")
    return lines


if __name__ == "__main__":
    main()
