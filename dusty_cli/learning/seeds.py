"""Several training runs of one apartment on their own seeds, on every core when it pays.

``train_each`` gives the same ``Training`` for each seed as ``trainer.train`` would, in the
order of the seeds: each run is independent and deterministic in its seed, so where it runs
never changes a bit of its result. Runs go to a pool of forked processes (they inherit the
apartment and the imports) when there are several runs, several cores, and enough work per run
to pay for the processes; at most two runs per process wait in flight, so memory stays bounded
whatever the number of seeds. ``in_processes`` is that pool for any work of the same kind: ``dusty
compare`` gives it every learner's runs and the exact solutions they are judged against at once.
"""

from __future__ import annotations

import os
import threading
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from typing import Any, TypeVar

import numpy as np

from dusty_cli.learning.trainer import Training, train
from dusty_cli.model.rewards import Rewards
from dusty_cli.model.settings import Settings

PARALLEL_MOVES = 400_000
"""Runs go to processes when together they may make about this many moves or more (``count *
episodes * min(max_steps, rooms)``, a rough bound): below it they take a few tens of milliseconds,
about what starting the processes costs."""

_JOB: tuple[Callable[[Any, Any], Any], Any] | None = None
"""In a pool process: the function it runs on each item, and what every item of the pool shares."""

S = TypeVar("S")
T = TypeVar("T")
R = TypeVar("R")


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def workers_for(settings: Settings, count: int, rooms: int) -> int:
    """How many processes ``count`` runs of ``settings`` on ``rooms`` rooms use: 1 (this one) unless it pays."""
    if count < 2 or count * settings.episodes * min(settings.max_steps, rooms) < PARALLEL_MOVES:
        return 1
    if threading.active_count() > 1:  # forking a process that runs threads can deadlock
        return 1
    return max(1, min(cores(), count))


def train_each(
    rewards: Rewards,
    settings: Settings,
    seeds: Iterable[int | np.random.SeedSequence],
    count: int,
    *,
    jobs: int | None = None,
    **options: Any,
) -> Iterator[Training]:
    """``train(rewards, settings, seed=seed, **options)`` for each of the ``count`` seeds, in order.

    ``jobs`` is the number of processes (default: ``workers_for``); the results are the same for any.
    """
    workers = workers_for(settings, count, rewards.n_rooms) if jobs is None else max(1, min(jobs, count))
    if "progress" in options:  # the callback reports to this process
        workers = 1
    return in_processes(_train_seed, (rewards, settings, options), seeds, workers)


def in_processes(job: Callable[[S, T], R], shared: S, items: Iterable[T], workers: int) -> Iterator[R]:
    """``job(shared, item)`` for each item, in order: in this process when ``workers`` is 1, else on a
    pool of that many forked processes, which inherit ``shared`` (never pickled) and the imports.

    At most two items per process are in flight (sent and not yet read by the caller), so memory stays
    bounded whatever the number of items. Closing the iterator early, a failed item or Ctrl-C stop
    the processes at once. ``job`` must be a module's top-level function (it is sent by name).
    """
    if workers <= 1:
        return (job(shared, item) for item in items)
    return _pooled(job, shared, items, workers)


def _pooled(job: Callable[[S, T], R], shared: S, items: Iterable[T], workers: int) -> Iterator[R]:
    import multiprocessing

    pool = multiprocessing.get_context("fork").Pool(workers, initializer=_start, initargs=((job, shared),))
    try:
        waiting: deque[Any] = deque()
        for item in items:
            waiting.append(pool.apply_async(_run_one, (item,)))
            if len(waiting) >= 2 * workers:
                yield waiting.popleft().get()
        while waiting:
            yield waiting.popleft().get()
        pool.close()
    except BaseException:  # Ctrl-C, a failed item, the caller closing the generator: stop the processes at once
        pool.terminate()
        raise
    finally:
        pool.join()


def _start(job: tuple[Callable[[Any, Any], Any], Any]) -> None:
    global _JOB
    _JOB = job


def _run_one(item: Any) -> Any:
    assert _JOB is not None, "a pool process starts with its job"
    job, shared = _JOB
    return job(shared, item)


def _train_seed(shared: tuple[Rewards, Settings, dict[str, Any]], seed: int | np.random.SeedSequence) -> Training:
    rewards, settings, options = shared
    return train(rewards, settings, seed=seed, **options)
