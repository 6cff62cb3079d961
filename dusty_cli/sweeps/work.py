"""The work of ``dusty sweep``: check the outputs, lock the results file, run what it lacks, summarize.

``sweep`` returns a frozen ``SweepReport``; it never prints or exits.
"""

from __future__ import annotations

import contextlib
import itertools
import json
from array import array
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dusty_cli.names import printable
from dusty_cli.reading.files import reason
from dusty_cli.sweeps import results as store
from dusty_cli.sweeps.engines import BatchSizes, Engine, Outcome, Payload, Task, check_engine, engine_for
from dusty_cli.sweeps.file import load_sweep
from dusty_cli.sweeps.plan import RunSpec, SweepError, SweepPlan, default_out, times_path

ProgressFactory = Callable[[int], Callable[[int], None]]


def resume_message(stopped_by: str) -> str:
    """What a sweep that was stopped says: what stopped it, that nothing finished is lost, how to resume."""
    return f"sweep {stopped_by}; the runs that finished are in the results file, run the same command again to resume"


def inputs_of(plan: SweepPlan) -> list[tuple[Path, str]]:
    """The files a sweep reads (the sweep file, its apartment files), each with what it is called."""
    found = [(Path(plan.source), "the sweep file itself")]
    found.extend((Path(place.source), "an apartment file of the sweep") for place in plan.apartments if place.path)
    return found


def execute(
    plan: SweepPlan, results: Path, *, engine: Engine, kernel: str = "auto", progress: ProgressFactory | None = None
) -> tuple[int, int]:
    """Run the runs of ``plan`` that ``results`` lacks, then sort the file; return (ran, skipped)."""
    results = Path(results)
    try:
        with store.locked(results):
            return _execute(plan, results, engine, kernel, progress)
    finally:
        engine.close()


def _execute(
    plan: SweepPlan, results: Path, engine: Engine, kernel: str, progress: ProgressFactory | None
) -> tuple[int, int]:
    done = store.done_keys(plan, results)  # every whole line checked before anything is changed
    store.repair(results)
    todo_count = plan.runs - len(done)
    if not todo_count:
        store.finish(results)
        return 0, len(done)
    report = progress(todo_count) if progress is not None else None
    payload = Payload({place.digest: (place.carried, place.source) for place in plan.apartments})
    sizes = BatchSizes(todo_count, engine.workers)
    tasks = ((spec, _task(plan, spec)) for spec in plan.specs() if spec.key not in done)
    specs: dict[str, RunSpec] = {}
    ran = 0
    try:
        with (
            results.open("a", encoding="utf-8", newline="\n") as out,
            times_path(results).open("a", encoding="utf-8", newline="\n") as times,
            contextlib.closing(engine.map(payload, _batches(tasks, sizes, specs), plan.seeds, kernel)) as batches,
        ):
            for outcomes in batches:
                ran += _record(plan, outcomes, specs, out, times, sizes)
                if report is not None:
                    report(ran)
    except OSError as error:
        raise SweepError(
            f"{printable(str(results))}: cannot write the results file ({reason(error)}); check the path"
        ) from None
    finally:
        if results.exists():
            store.finish(results)  # sorted even after Ctrl-C: the file is always a valid, sorted prefix of the sweep
    return ran, len(done)


def _record(
    plan: SweepPlan, outcomes: list[Outcome], specs: dict[str, RunSpec], out: Any, times: Any, sizes: BatchSizes
) -> int:
    lines, timing = [], []
    for key, outcome, seconds, worker in outcomes:
        lines.append(store.result_line(plan, specs.pop(key), outcome))
        timing.append(json.dumps({"key": key, "seconds": round(seconds, 6), "worker": worker}) + "\n")
    sizes.record(len(outcomes), sum(seconds for _, _, seconds, _ in outcomes))
    store.append(out, "".join(lines))
    times.write("".join(timing))
    times.flush()
    return len(lines)


def _task(plan: SweepPlan, spec: RunSpec) -> Task:
    digest = plan.apartments[spec.apartment].digest
    return (spec.key, digest, plan.combinations[spec.combination], spec.seed_index)


def _batches(
    tasks: Iterator[tuple[RunSpec, Task]], sizes: BatchSizes, specs: dict[str, RunSpec]
) -> Iterator[list[Task]]:
    """Tasks in lists of ``sizes.next()``, lazily; ``specs`` keeps the runs in flight (key -> spec) for the results lines."""
    while True:
        chunk = list(itertools.islice(tasks, sizes.next()))
        if not chunk:
            return
        for spec, _ in chunk:
            specs[spec.key] = spec
        yield [task for _, task in chunk]


# ----------------------------------------------------------------------------
# The summary


@dataclass(frozen=True)
class CombinationSummary:
    """The runs of one settings combination, over every apartment and seed."""

    settings: Mapping[str, Any]
    """The combination's swept values (the flags it hands each run)."""
    runs: int
    optimal_runs: int
    """Runs whose greedy move is optimal from every room that can reach dust."""
    max_error_median: float | None
    max_error_min: float | None
    max_error_max: float | None
    episodes_median: float | None
    """Median episodes run: with early stopping, the episodes until the table stopped changing."""


def summarize(plan: SweepPlan, results: Path) -> tuple[CombinationSummary, ...]:
    """The summary per combination, read back from the results file.

    Per combination it keeps two numbers a run (16 bytes, in arrays, not Python objects), for the medians.
    """
    count = len(plan.combinations)
    errors = [array("d") for _ in range(count)]
    episodes = [array("q") for _ in range(count)]
    optimal = [0] * count
    for record in store.read_results(Path(results)):
        combination = plan.place(record)
        if combination is None:
            continue
        errors[combination].append(float(record["max_error"]))
        episodes[combination].append(int(record["episodes_run"]))
        optimal[combination] += bool(record["all_optimal"])
    import numpy as np

    summaries = []
    for c, combo in enumerate(plan.combinations):
        found = np.frombuffer(errors[c], dtype=np.float64) if errors[c] else None  # a view: no copy, no objects
        ran = np.frombuffer(episodes[c], dtype=np.int64) if episodes[c] else None
        summaries.append(
            CombinationSummary(
                settings=dict(combo),
                runs=len(errors[c]),
                optimal_runs=optimal[c],
                max_error_median=float(np.median(found)) if found is not None else None,
                max_error_min=float(found.min()) if found is not None else None,
                max_error_max=float(found.max()) if found is not None else None,
                episodes_median=float(np.median(ran)) if ran is not None else None,
            )
        )
    return tuple(summaries)


def count_done(plan: SweepPlan, results: Path) -> int:
    """How many runs of ``plan`` the results file holds already (nothing is changed)."""
    return len(store.done_keys(plan, results))


# ----------------------------------------------------------------------------
# the command's work


def sweep(
    path: str | Path,
    *,
    out: str | Path | None = None,
    jobs: int | None = None,
    scheduler: Any = None,
    kernel: str = "auto",
    progress: ProgressFactory | None = None,
    check: bool = False,
    plot: str | Path | None = None,
    clean: str | None = None,
) -> SweepReport:
    """Run the sweep file at ``path`` (only the runs its results file lacks) and summarize it.

    ``jobs`` local processes (default: every core, see ``engines.jobs_for``), or the Dask scheduler at
    ``scheduler`` (an address, or a ``distributed.Client``). With ``check``, the file is only loaded and
    checked: nothing runs. ``plot`` is the chart the caller will write: refused here when it is the
    results file. Every output is checked before anything runs.
    """
    check_engine(jobs, scheduler)
    results = Path(out) if out is not None else default_out(path)
    plan = load_sweep(path, results, clean)
    store.check_outputs(results, inputs_of(plan), Path(plot) if plot is not None else None)
    if check:
        return SweepReport(plan, str(results), None, count_done(plan, results), 0, None)
    engine = engine_for(jobs, scheduler, plan.runs)
    ran, skipped = execute(plan, results, engine=engine, kernel=kernel, progress=progress)
    return SweepReport(plan, str(results), str(times_path(results)), skipped, ran, summarize(plan, results))


@dataclass(frozen=True)
class SweepReport:
    """A sweep: what it plans, where its results are, and the summary per settings combination."""

    plan: SweepPlan
    """The loaded sweep file."""
    results: str
    times: str | None
    skipped: int
    """Runs already in the results file, not run again."""
    ran: int
    summary: tuple[CombinationSummary, ...] | None
    """One summary per combination, or None when only checked."""
