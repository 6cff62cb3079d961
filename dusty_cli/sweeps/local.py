"""The local engine: ``jobs`` processes of this machine, each fed batches through its own pipe.

The parent waits on every pipe and every process at once, so a finished batch is read as soon as it
is there and a process that died (killed, out of memory) is noticed at once. Whatever stops the
sweep (a failed run, Ctrl-C, SIGTERM, the caller closing the generator), every process is stopped
before ``map`` returns: SIGTERM, then SIGKILL after ``STOP_SECONDS``.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
from collections.abc import Iterator, Sequence
from typing import Any, Literal

from dusty_cli.reading.files import TERMINATING
from dusty_cli.sweeps.engines import Outcome, Outcomes, Payload, Task, run_batch, worker_signals
from dusty_cli.sweeps.plan import SweepError

IN_FLIGHT = 2
"""Batches handed to each process at once (one running, one waiting in its pipe)."""
STOP_SECONDS = 2.0
PR_SET_PDEATHSIG = 1


class LocalEngine:
    """``jobs`` processes of this machine; one job runs in this process."""

    def __init__(self, jobs: int) -> None:
        self.jobs = jobs
        self.workers = jobs

    def close(self) -> None:
        pass

    def map(self, payload: Payload, batches: Iterator[list[Task]], seeds: int, kernel: str) -> Outcomes:
        """The outcomes of each batch, in the order batches finish."""
        if self.jobs == 1:
            for batch in batches:
                yield run_batch(payload, batch, seeds, kernel)
            return
        workers = _start(self.jobs, payload)
        try:
            yield from _feed(workers, batches, seeds, kernel)
        finally:
            _stop(workers)


class _Worker:
    def __init__(self, process: Any, pipe: Any) -> None:
        self.process, self.pipe, self.busy = process, pipe, 0


def _start(jobs: int, payload: Payload) -> list[_Worker]:
    import multiprocessing
    from multiprocessing.context import ForkContext, ForkServerContext, SpawnContext

    method = _start_method()
    context = multiprocessing.get_context(method)
    assert isinstance(context, (ForkContext, ForkServerContext, SpawnContext))  # the ones that make a Process
    parent = os.getpid() if method == "fork" else None  # else the forkserver is the parent
    workers: list[_Worker] = []
    blocked = {signal.SIGINT, *TERMINATING}
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, blocked)  # no signal between fork and the worker's handlers
    try:
        for _ in range(jobs):
            mine, theirs = context.Pipe()
            process = context.Process(target=_work, args=(theirs, payload, parent), daemon=True)
            workers.append(_Worker(process, mine))
            process.start()
            theirs.close()
    except BaseException:
        _stop(workers)
        raise
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)
    return workers


def _feed(workers: list[_Worker], batches: Iterator[list[Task]], seeds: int, kernel: str) -> Iterator[list[Outcome]]:
    from multiprocessing.connection import wait

    waiting = iter(batches)
    more = True

    def hand_out(worker: _Worker) -> None:
        nonlocal more
        while more and worker.busy < IN_FLIGHT:
            batch = next(waiting, None)
            if batch is None:
                more = False
                return
            try:
                worker.pipe.send((batch, seeds, kernel))
            except OSError:  # its end of the pipe is gone: the process died
                raise _died(worker) from None
            worker.busy += 1

    for worker in workers:
        hand_out(worker)
    by_pipe = {worker.pipe: worker for worker in workers}
    by_sentinel = {worker.process.sentinel: worker for worker in workers}
    while any(worker.busy for worker in workers):
        ready = wait([*(w.pipe for w in workers if w.busy), *by_sentinel])
        for handle in sorted(ready, key=lambda h: h not in by_pipe):  # results first, then deaths
            worker = by_pipe.get(handle) or by_sentinel[handle]
            if handle in by_sentinel and not (worker.busy and worker.pipe.poll()):
                raise _died(worker)
            if not worker.busy:
                continue
            try:
                status, value = worker.pipe.recv()
            except (EOFError, OSError):
                raise _died(worker) from None
            worker.busy -= 1
            if status == "error":
                raise value
            hand_out(worker)
            yield value


def _died(worker: _Worker) -> SweepError:
    from dusty_cli.sweeps.engines import RESUME

    worker.process.join(STOP_SECONDS)  # its pipe may close a moment before it has exited
    code = worker.process.exitcode
    how = f"killed by {signal.Signals(-code).name}" if code is not None and code < 0 else "killed, or out of memory"
    return SweepError(f"a process of the sweep stopped unexpectedly ({how}); {RESUME}")


def _stop(workers: Sequence[_Worker]) -> None:
    """Stop every process at once: SIGTERM (they take the default action), SIGKILL for any still there."""
    import time

    for worker in workers:
        with contextlib.suppress(OSError, ValueError, AttributeError):
            if worker.process.is_alive():
                worker.process.terminate()
    deadline = time.monotonic() + STOP_SECONDS
    for worker in workers:
        with contextlib.suppress(OSError, ValueError, AssertionError):
            worker.process.join(max(0.0, deadline - time.monotonic()))
            if worker.process.is_alive():
                worker.process.kill()
                worker.process.join(STOP_SECONDS)
        with contextlib.suppress(OSError):
            worker.pipe.close()


def _work(pipe: Any, payload: Payload, parent: int | None) -> None:
    """A process of the sweep: run the batches its pipe brings until the pipe closes."""
    worker_signals()
    _die_with(parent)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, *TERMINATING})
    while True:
        try:
            message = pipe.recv()
        except (EOFError, OSError):  # the parent is gone
            return
        batch, seeds, kernel = message
        try:
            reply: tuple[str, Any] = ("done", run_batch(payload, batch, seeds, kernel))
        except Exception as error:
            reply = ("error", error)
        try:
            pipe.send(reply)
        except (EOFError, OSError):
            return
        except Exception as error:
            pipe.send(("error", RuntimeError(f"{type(error).__name__}: {error}")))


def _die_with(parent: int | None) -> None:
    """Ask the kernel to kill this process when its parent dies (Linux); exit now if it has died already."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if parent is not None and os.getppid() != parent:
        os._exit(1)


def _start_method() -> Literal["fork", "forkserver", "spawn"]:
    """How processes start: fork (instant: they inherit the imports) when this process runs no other
    thread; else forkserver, since forking a process with threads (a Dask client, a progress bar) can deadlock."""
    import multiprocessing
    import threading

    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and threading.active_count() == 1:
        return "fork"
    return "forkserver" if "forkserver" in methods else "spawn"
