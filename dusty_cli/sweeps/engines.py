"""Where a sweep's runs run: local processes (the default) or a Dask distributed cluster (the ``dask`` extra).

Either engine takes batches of runs and hands back their outcomes in the order they finish. Apartments
reach workers once, as their YAML bytes (a generated one as its recipe, made where it runs): workers need
no shared file system.

Local processes are dusty's own: each reads batches from a pipe, ignores Ctrl-C and takes the default
action on SIGTERM (the parent stops them), and dies with its parent (Linux's parent-death signal;
elsewhere, the pipe closing). The parent watches each process, so a killed one is one line, at once.
"""

from __future__ import annotations

import logging
import math
import os
import re
import signal
import socket
import time
from collections.abc import Generator, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from dusty_cli.errors import DustyError, UsageError
from dusty_cli.model.apartment import Apartment, parse_apartment
from dusty_cli.model.tour import with_clean
from dusty_cli.reading.files import TERMINATING
from dusty_cli.sweeps.plan import Recipe, SweepError, canonical, split_clean

BATCH_SECONDS = 0.1
"""A batch of runs should take about this long: long enough that handing it out costs little, short
enough that the last batches finish together and Ctrl-C loses little."""
MAX_BATCH = 256
JOBS_PER_CORE = 4
"""Local processes are capped at this many per core (and at the runs left to do)."""
DASK_EXTRA = "pip install 'dusty[dask]'"
RESUME = "the runs that finished are in the results file; run the sweep again to resume"
SCHEDULER_ENV = "DUSTY_SCHEDULER"
CONNECT_SECONDS = 5
"""How long dusty tries to reach a Dask scheduler."""

Task = tuple[str, str, Mapping[str, Any], int]
"""One run for a worker: its key, its apartment's digest, its combination (flags, and ``clean`` when the
rule is swept) and its seed index."""
Outcome = tuple[str, dict[str, Any], float, str]
"""What a worker hands back per run: its key, its outcome, the seconds it took, and the worker (host:pid)."""
Outcomes = Generator[list[Outcome], None, None]
"""An engine's outcomes, batch by batch: a generator, so that closing it stops the engine's work."""


class Engine(Protocol):
    workers: int

    def map(self, payload: Payload, batches: Iterator[list[Task]], seeds: int, kernel: str) -> Outcomes:
        """The outcomes of each batch, in the order batches finish."""
        ...

    def close(self) -> None: ...


@dataclass(frozen=True)
class Payload:
    """The sweep's apartments by digest, each its YAML bytes or its recipe, and where it comes from."""

    apartments: Mapping[str, tuple[bytes | Recipe, str]]


# ----------------------------------------------------------------------------
# Running a batch (in the parent, a local process or a Dask worker)

_parsed: dict[str, Apartment] = {}
_PARSED_KEPT = 8
_judges: dict[tuple[str, str], Any] = {}
_JUDGES_KEPT = 8


def run_batch(payload: Payload, batch: Sequence[Task], seeds: int, kernel: str) -> list[Outcome]:
    """Run a batch of runs where this function runs."""
    from dusty_cli import run

    worker = f"{socket.gethostname()}:{os.getpid()}"
    outcomes = []
    for key, digest, combo, seed_index in batch:
        started = time.perf_counter()
        rule, flags = split_clean(combo)
        apartment = _parsed.get(digest)
        if apartment is None:
            data, source = payload.apartments[digest]
            text = data.text() if isinstance(data, Recipe) else data
            apartment = _parsed[digest] = parse_apartment(text, source=source)
            if len(_parsed) > _PARSED_KEPT:
                _parsed.pop(next(iter(_parsed)))
        ruled = with_clean(apartment, rule)
        settings = run.settings_for(ruled, flags)
        # what the runs are judged against depends on the apartment, its rule and the settings, not on the seed
        judge = (digest, canonical({**settings.as_dict(), "seed": None, "clean": ruled.clean}))
        judged_by = _judges.get(judge)
        if judged_by is None:
            judged_by = _judges[judge] = run.references(ruled, settings)
            if len(_judges) > _JUDGES_KEPT:
                _judges.pop(next(iter(_judges)))
        result = run.sweep_run(ruled, flags, seed_index, seeds, kernel=kernel, judged_by=judged_by)
        outcomes.append((key, outcome_of(result), time.perf_counter() - started, worker))
    return outcomes


def outcome_of(result: Any) -> dict[str, Any]:
    """What a results line says a run did."""
    convergence = result.convergence
    return {
        "steps": result.steps,
        "episodes_run": result.episodes,
        "stopped_early": result.stopped_early,
        "max_error": result.max_error,
        "max_error_q_star": convergence.max_error,
        "optimal_rooms": convergence.optimal_rooms,
        "rooms": convergence.reaching_rooms,
        "cannot_reach": convergence.cannot_reach,
        "all_optimal": convergence.all_optimal,
    }


class BatchSizes:
    """How many runs the next batch gets: about ``BATCH_SECONDS`` of work at the run time measured so far
    (one run until a run has been timed), and no more than a share of what is left, so that the workers
    finish together. The sizes change only how runs are handed out, never a result."""

    def __init__(self, runs: int, workers: int) -> None:
        self.left, self.workers = runs, max(1, workers)
        self.runs, self.seconds = 0, 0.0

    def record(self, runs: int, seconds: float) -> None:
        self.runs += runs
        self.seconds += seconds

    def next(self) -> int:
        if self.runs == 0:
            size = 1
        elif self.seconds <= 0:
            size = MAX_BATCH
        else:
            size = int(BATCH_SECONDS * self.runs / self.seconds)
        share = math.ceil(self.left / (2 * self.workers))  # the tail: smaller batches as the end nears
        size = max(1, min(size, MAX_BATCH, share))
        self.left -= size
        return size


# ----------------------------------------------------------------------------
# Choosing an engine


def default_jobs() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def jobs_for(jobs: int | None, runs: int) -> int:
    """The local processes a sweep of ``runs`` runs gets: ``jobs`` (default: every core), at most
    ``JOBS_PER_CORE`` per core and one per run."""
    wanted = default_jobs() if jobs is None else jobs
    return max(1, min(wanted, JOBS_PER_CORE * default_jobs(), runs))


def check_engine(jobs: Any = None, scheduler: Any = None) -> None:
    """Refuse a number of jobs and a scheduler together, a bad number of jobs, or a scheduler address dusty
    cannot connect to, before anything runs."""
    if scheduler is not None and jobs is not None:
        raise UsageError(f"give --jobs for local runs or --scheduler (or {SCHEDULER_ENV}) for a Dask cluster, not both")
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise UsageError(f"--jobs must be a whole number of at least 1, not {jobs!r}")
    if isinstance(scheduler, str):
        check_address(scheduler)


_ADDRESS = re.compile(r"(?:tcp://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):([0-9]{1,5})")


_INPROC = re.compile(r"inproc://[^/]+/([0-9]+)/[0-9]+")


def check_address(address: str) -> None:
    """A scheduler address dusty connects to: ``tcp://HOST:PORT`` (or ``HOST:PORT``)."""
    match = _ADDRESS.fullmatch(address.strip())
    scheme = address.split("://", 1)[0] if "://" in address else None
    if match is not None and 0 < int(match.group(2)) < 65536:
        return
    here = _INPROC.fullmatch(address)
    if here is not None and int(here.group(1)) == os.getpid():  # a cluster of this very process (tests, notebooks)
        return
    if scheme == "inproc":
        why = "an inproc address works only inside the Python process that started that cluster"
    elif scheme in ("tls", "ucx", "unix", "ws", "wss"):
        why = f"dusty connects to Dask schedulers over tcp, not {scheme}"
    else:
        why = "a scheduler address is tcp://HOST:PORT"
    raise UsageError(f"--scheduler {address!r}: {why}; give the address 'dask scheduler' prints, like tcp://HOST:8786")


def engine_for(jobs: int | None = None, scheduler: Any = None, runs: int = 1) -> Engine:
    """The local engine for ``runs`` runs (see ``jobs_for``), or the Dask engine when a scheduler is given."""
    check_engine(jobs, scheduler)
    if scheduler is not None:
        return DaskEngine(scheduler)
    from dusty_cli.sweeps.local import LocalEngine

    return LocalEngine(jobs_for(jobs, runs))


# ----------------------------------------------------------------------------
# Dask


class DaskEngine:
    """A Dask distributed cluster: its scheduler's address, or a ``distributed.Client`` already connected."""

    def __init__(self, scheduler: Any) -> None:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise SweepError(
                f"running a sweep on a Dask cluster needs the dask extra; install it with {DASK_EXTRA}"
            ) from None
        self.quieted: int | None = None
        if isinstance(scheduler, str):  # dusty's own client: its errors are dusty's one line, not Dask's log
            self.quieted = logging.root.manager.disable
            logging.disable(logging.CRITICAL)
        try:
            self.client, self.owned = self._connect(scheduler)
            self.workers = max(1, sum(self.client.nthreads().values()))
        except BaseException:
            self._speak()
            raise

    def _connect(self, scheduler: Any) -> tuple[Any, bool]:
        from distributed import Client

        if not isinstance(scheduler, str):
            return scheduler, False
        check_address(scheduler)
        try:
            # distributed gives no type hints for Client and as_completed (below)
            client = Client(scheduler, timeout=f"{CONNECT_SECONDS}s", set_as_default=False)  # type: ignore[no-untyped-call]
            return client, True
        except (OSError, TimeoutError, ValueError, TypeError) as error:
            reason = " ".join(str(error).split()) or type(error).__name__
            raise SweepError(
                f"cannot reach the Dask scheduler at {scheduler} ({reason}); start one with "
                "'dask scheduler' or check the address"
            ) from None

    def map(self, payload: Payload, batches: Iterator[list[Task]], seeds: int, kernel: str) -> Outcomes:
        from asyncio import CancelledError as Cancelled
        from concurrent.futures import CancelledError

        try:
            yield from self._map(payload, batches, seeds, kernel)
        except DustyError:
            raise
        except (OSError, TimeoutError, CancelledError, Cancelled) as error:  # the scheduler went away
            raise SweepError(f"lost the Dask scheduler ({lost_reason(error)}); {RESUME}") from None
        except Exception as error:
            if type(error).__name__ not in ("KilledWorker", "FutureCancelledError"):
                raise
            raise SweepError(
                f"Dask workers died running the sweep ({' '.join(str(error).split())}); {RESUME}"
            ) from None

    def _map(self, payload: Payload, batches: Iterator[list[Task]], seeds: int, kernel: str) -> Iterator[list[Outcome]]:
        from distributed import as_completed

        client, threads = self.client, self.workers
        pending: list[Any] = []
        try:
            shared = client.scatter(payload, broadcast=True, hash=False)
            queue = as_completed(loop=client.loop)  # type: ignore[no-untyped-call]  # this client's loop, not the default client's
            for batch in batches:
                future = client.submit(run_batch, shared, batch, seeds, kernel, pure=False)
                pending.append(future)
                queue.add(future)  # type: ignore[no-untyped-call]
                if queue.count() >= 2 * threads:  # type: ignore[no-untyped-call]
                    finished = next(queue)
                    pending.remove(finished)
                    yield finished.result()
            for finished in queue:
                pending.remove(finished)
                yield finished.result()
        finally:
            if pending:
                try:
                    client.cancel(pending)
                except Exception:
                    pass

    def close(self) -> None:
        if self.owned:
            self.owned = False
            try:
                self.client.close(timeout=CONNECT_SECONDS)
            except Exception:
                pass
        self._speak()

    def _speak(self) -> None:
        """Give the process its logging back as it was before this engine quieted Dask's."""
        if self.quieted is not None:
            logging.disable(self.quieted)
            self.quieted = None


def lost_reason(error: BaseException) -> str:
    """Why the scheduler went away, in a few words: Dask's reason for a cancelled future (without its key
    and advice), else the error's own text."""
    reason = getattr(error, "reason", None)
    if isinstance(reason, str) and reason:
        return reason.replace("-", " ")
    return " ".join(str(error).split()) or type(error).__name__


def worker_signals() -> None:
    """In a worker: Ctrl-C is the parent's to handle, and a termination signal ends the worker at once
    (never the parent's handler, which would unwind with a traceback)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for signum in TERMINATING:
        signal.signal(signum, signal.SIG_DFL)
