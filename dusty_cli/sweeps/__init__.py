"""Sweeps: a sweep file -> a plan of runs -> results streamed to JSON Lines -> a summary per combination.

A sweep file names apartments (files, globs, generator specs), training settings
(each one value or a list: the sweep runs their Cartesian product) and a number
of seeds. Each run is one call of ``run.sweep_run``; run i of a combination uses
``SeedSequence(seed).spawn(seeds)[i]``, the stream of ``train --seeds``.

- ``file``: the sweep file's sections, read with the apartment loader's YAML checks; ``globs`` its globs.
- ``plan``: the plan (apartments, combinations counted and built one at a time, run keys).
- ``results``: the results file (checked line by line, locked, resumable, sorted at the end).
- ``engines``: running batches (``run_batch``), choosing an engine, Dask; ``local``: local processes.
- ``work``: the command's work, ``sweep()`` returning a ``SweepReport``, and the summary.

The results file holds one line per run and nothing else, so it is reproducible
byte for byte. A run's key is a hash of its apartment's digest, its resolved
settings (and its rule, when ``--clean`` or the file's ``clean`` makes it another
than the apartment file's own) and its seed index: a rerun skips the keys already in the file.

Nothing here prints.
"""

from __future__ import annotations

from dusty_cli.sweeps.engines import (
    BATCH_SECONDS,
    DASK_EXTRA,
    JOBS_PER_CORE,
    MAX_BATCH,
    RESUME,
    SCHEDULER_ENV,
    BatchSizes,
    DaskEngine,
    check_engine,
    default_jobs,
    engine_for,
    jobs_for,
    outcome_of,
    run_batch,
)
from dusty_cli.sweeps.file import (
    GENERATOR_COMMON,
    GENERATORS,
    MAX_SEEDS,
    MAX_SWEEP_BYTES,
    SWEPT_NAMES,
    load_sweep,
    parse_sweep,
)
from dusty_cli.sweeps.local import LocalEngine
from dusty_cli.sweeps.plan import (
    CLEAN,
    KEY_LENGTH,
    MAX_COMBINATIONS,
    MAX_RUNS,
    RunSpec,
    SweepApartment,
    SweepError,
    SweepPlan,
    canonical,
    default_out,
    times_path,
)
from dusty_cli.sweeps.results import MAX_LINE_BYTES, finish, read_results, result_line
from dusty_cli.sweeps.work import (
    CombinationSummary,
    SweepReport,
    count_done,
    execute,
    resume_message,
    summarize,
    sweep,
)

__all__ = [
    "BATCH_SECONDS",
    "CLEAN",
    "DASK_EXTRA",
    "GENERATORS",
    "GENERATOR_COMMON",
    "JOBS_PER_CORE",
    "KEY_LENGTH",
    "MAX_BATCH",
    "MAX_COMBINATIONS",
    "MAX_LINE_BYTES",
    "MAX_RUNS",
    "MAX_SEEDS",
    "MAX_SWEEP_BYTES",
    "RESUME",
    "SCHEDULER_ENV",
    "SWEPT_NAMES",
    "BatchSizes",
    "CombinationSummary",
    "DaskEngine",
    "LocalEngine",
    "RunSpec",
    "SweepApartment",
    "SweepError",
    "SweepPlan",
    "SweepReport",
    "canonical",
    "check_engine",
    "count_done",
    "default_jobs",
    "default_out",
    "engine_for",
    "execute",
    "finish",
    "jobs_for",
    "load_sweep",
    "outcome_of",
    "parse_sweep",
    "read_results",
    "result_line",
    "resume_message",
    "run_batch",
    "summarize",
    "sweep",
    "times_path",
]
