"""The results file of a sweep: one JSON line per run, checked field by field, locked, resumable, sorted at the end.

Nothing here ever shortens or replaces a file before it is known to be dusty's results: its lines are
read (each at most ``MAX_LINE_BYTES``), and each is checked once, field by field, its key included.
While a sweep runs, the file is locked (``fcntl.flock``), so a second sweep onto it stops at once.
"""

from __future__ import annotations

import contextlib
import errno
import heapq
import itertools
import json
import math
import os
import socket
import stat
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from typing import IO, Any

from dusty_cli.errors import UsageError
from dusty_cli.names import printable
from dusty_cli.reading.files import kind_of, reason
from dusty_cli.sweeps.plan import CLEAN, KEY_LENGTH, RunSpec, SweepError, SweepPlan, key_prefix, run_key, times_path

MAX_LINE_BYTES = 1 << 20
"""A results line is at most this long (1 MiB); a longer one is not a sweep result, and is never read whole."""
SORT_CHUNK_LINES = 50_000
"""The final sort of the results file holds at most this many lines in memory at once."""
MAX_COUNT = 2**62
"""Counts in a results line (steps, episodes, rooms) are below this."""
MAX_ERROR = 1e6
"""A run's largest error is a number from 0 to this (normalized tables differ by at most a few units)."""
_SPILL_BUFFER = 4096
_HEX = frozenset("0123456789abcdef")


def result_line(plan: SweepPlan, spec: RunSpec, outcome: Mapping[str, Any]) -> str:
    """The results line of a run: the key first (so sorting lines sorts keys), then what the run was and did.

    ``clean`` follows the settings only when the run's rule is not its apartment file's own."""
    record: dict[str, Any] = {
        "key": spec.key,
        "apartment": plan.apartments[spec.apartment].record,
        "settings": plan.settings_of(spec.apartment, spec.combination).as_dict(),
    }
    rule = plan.clean_of(spec.apartment, spec.combination)
    if rule is not None:
        record[CLEAN] = rule
    record["seed_index"] = spec.seed_index
    record.update(outcome)
    return json.dumps(record, separators=(",", ":"), ensure_ascii=False, allow_nan=False) + "\n"


# ----------------------------------------------------------------------------
# Checking a line


def _count(value: Any) -> bool:
    return type(value) is int and 0 <= value < MAX_COUNT


def _error(value: Any) -> bool:
    return type(value) in (int, float) and math.isfinite(value) and 0 <= value <= MAX_ERROR


def _digest(value: Any, length: int) -> bool:
    return type(value) is str and len(value) == length and set(value) <= _HEX


def _text(value: Any) -> bool:
    return type(value) is str


_OUTCOME: dict[str, Callable[[Any], bool]] = {
    "steps": _count,
    "episodes_run": _count,
    "stopped_early": lambda v: type(v) is bool,
    "max_error": _error,
    "max_error_q_star": _error,
    "optimal_rooms": _count,
    "rooms": _count,
    "cannot_reach": _count,
    "all_optimal": lambda v: type(v) is bool,
}
RESULT_FIELDS = ("key", "apartment", "settings", "seed_index", *_OUTCOME)
"""The fields of a results line, in the order they are written."""
CLEAN_FIELDS = ("key", "apartment", "settings", CLEAN, "seed_index", *_OUTCOME)
"""The fields of a line whose rule is not its apartment file's own (``clean`` after the settings)."""
CLEAN_RULES = ("first", "all")


def _setting_value(value: Any) -> bool:
    return (
        value is None
        or type(value) in (bool, str)
        or (type(value) is int and abs(value) < MAX_COUNT)
        or (type(value) is float and math.isfinite(value))
    )


def is_result(record: Any) -> bool:
    """True when ``record`` (a parsed line) is a sweep result: every field there with its type and range, and
    its key the hash of its apartment, settings and seed index (a line copied under another key is not)."""
    if type(record) is not dict or tuple(record) not in (RESULT_FIELDS, CLEAN_FIELDS):
        return False
    clean = record.get(CLEAN)
    if clean is not None and (type(clean) is not str or clean not in CLEAN_RULES):
        return False
    apartment, settings = record["apartment"], record["settings"]
    if not (
        _digest(record["key"], KEY_LENGTH)
        and _count(record["seed_index"])
        and type(apartment) is dict
        and set(apartment) in ({"name", "path", "sha256"}, {"name", "path", "sha256", "generated"})
        and _text(apartment["name"])
        and (apartment["path"] is None or _text(apartment["path"]))
        and _text(apartment.get("generated", ""))
        and _digest(apartment["sha256"], 64)
        and type(settings) is dict
        and all(_setting_value(value) for value in settings.values())
        and all(check(record[name]) for name, check in _OUTCOME.items())
    ):
        return False
    return bool(record["key"] == run_key(key_prefix(apartment["sha256"], settings, clean), record["seed_index"]))


def parse_line(line: bytes) -> dict[str, Any] | None:
    """The results line ``line`` (bytes, its newline included), or None when it is not a sweep result."""
    try:
        record = json.loads(line.decode("utf-8"), parse_constant=_no_constant)
    except (ValueError, RecursionError):  # not UTF-8, not JSON, Infinity or NaN, nested too deep
        return None
    return record if is_result(record) else None


def _no_constant(word: str) -> Any:
    raise ValueError(word)


# ----------------------------------------------------------------------------
# Reading


def _not_a_result(results: Path, number: int) -> SweepError:
    return SweepError(
        f"{printable(str(results))}:{number}: line {number} is not a sweep result; give another results file "
        "with --out, or move this one away"
    )


def _cannot_read(results: Path, error: OSError) -> SweepError:
    return SweepError(f"{printable(str(results))}: cannot read the results file ({reason(error)}); check the path")


def bounded_lines(handle: IO[bytes]) -> Iterator[bytes | None]:
    """The lines of a binary file, each whole or None where a line is longer than ``MAX_LINE_BYTES``."""
    while True:
        line = handle.readline(MAX_LINE_BYTES + 1)
        if not line:
            return
        if len(line) > MAX_LINE_BYTES:
            yield None
            return
        yield line


def read_results(results: Path, *, complete_only: bool = False) -> Iterator[dict[str, Any]]:
    """The checked lines of a results file; ``complete_only`` skips a torn last line instead of failing."""
    try:
        handle = _open_regular(results)
    except FileNotFoundError:
        return
    except OSError as error:
        raise _cannot_read(results, error) from None
    with handle:
        for number, line in enumerate(bounded_lines(handle), start=1):
            if line is not None and not line.endswith(b"\n") and complete_only and _torn(line):
                return
            record = parse_line(line) if line is not None else None
            if record is None:
                raise _not_a_result(results, number)
            yield record


def _torn(line: bytes) -> bool:
    """A last line without its newline that a crash mid-append may have left: the start of a results line."""
    return line.startswith(b'{"key":"')


def _open_regular(path: Path) -> IO[bytes]:
    """``path`` opened for reading when it is a regular file (never blocking on a FIFO, never reading a device)."""
    handle = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    try:
        mode = os.fstat(handle).st_mode
        if not stat.S_ISREG(mode):
            raise OSError(errno.EINVAL, f"it is {kind_of(mode)}, not a regular file")
        os.set_blocking(handle, True)
        return os.fdopen(handle, "rb")
    except BaseException:
        os.close(handle)
        raise


def done_keys(plan: SweepPlan, results: Path) -> set[str]:
    """The keys of the runs of ``plan`` that the results file holds already (a torn last line skipped)."""
    return {record["key"] for record in read_results(results, complete_only=True) if plan.place(record) is not None}


def repair(results: Path) -> int:
    """Drop a torn last line (a crash mid-append); return the bytes dropped.

    Call it only on a file every whole line of which was read as a result (``done_keys``): it shortens
    the file only when its last line is the start of one."""
    try:
        with results.open("rb+") as handle:
            size = handle.seek(0, os.SEEK_END)
            if size == 0:
                return 0
            start = max(0, size - MAX_LINE_BYTES - 1)
            handle.seek(start)
            tail = handle.read(size - start)
            if tail.endswith(b"\n"):
                return 0
            newline = tail.rfind(b"\n")
            keep = start + newline + 1 if newline >= 0 else 0
            if not _torn(tail[newline + 1 :]):
                raise _not_a_result(results, 1 + _lines_before(handle, keep))
            handle.truncate(keep)
            handle.flush()
            os.fsync(handle.fileno())
            return size - keep
    except FileNotFoundError:
        return 0
    except OSError as error:
        raise _cannot_read(results, error) from None


def _lines_before(handle: IO[bytes], end: int) -> int:
    handle.seek(0)
    count, left = 0, end
    while left > 0:
        block = handle.read(min(left, 1 << 20))
        count += block.count(b"\n")
        left -= len(block)
    return count


# ----------------------------------------------------------------------------
# The outputs: checked before any work, locked while the sweep runs


def check_outputs(results: Path, inputs: Iterable[tuple[Path, str]], plot: Path | None = None) -> None:
    """Refuse a results file (or its timings file, or the chart) that cannot be one, before anything runs:
    a directory, a device or a FIFO there, an input of the sweep (``inputs``: each path and what it is),
    or ``--plot`` naming the same file."""
    for path, what in ((results, "results file"), (times_path(results), "timings file")):
        shown = printable(str(path))
        try:
            mode = os.stat(path).st_mode
        except FileNotFoundError:
            mode = None
        except (OSError, ValueError) as error:
            cause = reason(error) if isinstance(error, OSError) else "the path holds a NUL character"
            raise SweepError(f"{shown}: cannot use it as the {what} ({cause}); choose another --out") from None
        if mode is not None and not stat.S_ISREG(mode):
            raise SweepError(f"{shown}: is {kind_of(mode)}, not a place for the {what}; choose another --out")
        for given, name in inputs:
            if _same(path, given):
                raise SweepError(f"{shown}: is {name}, not a place for the {what}; choose another --out")
        if plot is not None and _same(path, plot):
            raise UsageError(f"--plot {printable(str(plot))}: is the sweep's {what}; choose another name for the chart")


def _same(one: Path, other: Path) -> bool:
    try:
        if one.exists() and other.exists():
            return os.path.samefile(one, other)
        return one.resolve() == other.resolve()
    except (OSError, RuntimeError, ValueError):
        return False


@contextlib.contextmanager
def locked(results: Path) -> Iterator[None]:
    """Hold an advisory lock on the results file while the sweep runs; a second sweep onto it stops at once."""
    import fcntl

    try:
        results.parent.mkdir(parents=True, exist_ok=True)
        handle = os.open(results, os.O_RDWR | os.O_CREAT | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0), 0o666)
    except OSError as error:
        raise SweepError(
            f"{printable(str(results))}: cannot write the results file ({reason(error)}); check the path"
        ) from None
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = lock_holder(handle)
            who = f" (pid {holder} on {socket.gethostname()})" if holder is not None else ""
            raise SweepError(
                f"{printable(str(results))}: another sweep{who} is writing this results file; wait for it to "
                "finish, or give another --out"
            ) from None
        yield
    finally:
        os.close(handle)


def lock_holder(handle: int) -> int | None:
    """The process holding a lock on the open file ``handle``, from Linux's /proc/locks (None elsewhere)."""
    info = os.fstat(handle)
    inode = f"{os.major(info.st_dev):02x}:{os.minor(info.st_dev):02x}:{info.st_ino}"
    try:
        with open("/proc/locks", encoding="ascii", errors="replace") as locks:
            for line in itertools.islice(locks, 100_000):
                parts = line.split()
                if len(parts) > 5 and parts[1] == "FLOCK" and parts[5] == inode and parts[4].isdigit():
                    return int(parts[4])
    except OSError:
        return None
    return None


# ----------------------------------------------------------------------------
# Writing


def append(handle: IO[str], text: str) -> None:
    """Append whole lines and make them durable before going on."""
    handle.write(text)
    handle.flush()
    os.fsync(handle.fileno())


def finish(results: Path) -> None:
    """Rewrite the results file sorted by key, one line per key, atomically.

    An external sort: sorted chunks of ``SORT_CHUNK_LINES`` lines spill to temporary files (binary, small
    buffers: UTF-8 bytes sort as their text does), then one merge streams them into the new file. Memory
    holds one chunk, then a few kB per chunk file.
    """
    chunks: list[Any] = []
    try:
        with results.open("rb") as handle:
            while True:
                lines = list(itertools.islice(handle, SORT_CHUNK_LINES))
                if not lines:
                    break
                lines.sort()
                if len(lines) < SORT_CHUNK_LINES and not chunks:
                    chunks.append(lines)  # the whole file in one chunk: no temp file
                    break
                spill = tempfile.TemporaryFile("w+b", buffering=_SPILL_BUFFER)
                spill.writelines(lines)
                spill.seek(0)
                chunks.append(spill)
                del lines
        _write_atomic_lines(results, _unique_keys(heapq.merge(*chunks)))
    finally:
        for chunk in chunks:
            if not isinstance(chunk, list):
                chunk.close()


def _unique_keys(lines: Iterable[bytes]) -> Iterator[bytes]:
    previous = None
    for line in lines:
        key = line[: 9 + KEY_LENGTH]  # '{"key":"', the key and its closing quote
        if key != previous:
            yield line
        previous = key


def _write_atomic_lines(path: Path, lines: Iterable[bytes]) -> None:
    from dusty_cli.reading.files import write_atomic

    try:
        write_atomic(path, lines)
    except OSError as error:
        raise SweepError(
            f"{printable(str(path))}: cannot write the results file ({reason(error)}); check the path"
        ) from None
