"""Reading and writing files safely.

Reading: never more than a limit, never blocking on something that is not a
file when a file is wanted. Writing: a crash or a signal never leaves a
half-written or lost file, and nothing that is not a regular file (a device,
a FIFO, a socket, a directory) is ever replaced.
"""

from __future__ import annotations

import errno
import os
import signal
import stat
import tempfile
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

_REASONS = {
    errno.ENOENT: "no such file",
    errno.ELOOP: "a symbolic link loop",
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.ENOTDIR: "a part of the path is a file, not a folder",
    errno.EISDIR: "is a directory",
    errno.ENAMETOOLONG: "the name is too long",
}


def reason(error: OSError) -> str:
    """The cause of ``error`` in plain words (never the path: the caller names it)."""
    if isinstance(error, (NotARegularFile, InTheWay)):
        return str(error.strerror)
    said = _REASONS.get(error.errno) if error.errno is not None else None
    return said or error.strerror or type(error).__name__


def cannot_write(path: str | Path, what: str, error: OSError, then: str) -> str:
    """The one wording of a failed write: ``PATH: cannot write WHAT (the reason); THEN``."""
    return f"{path}: cannot write {what} ({reason(error)}); {then}"


def same_file(path: str | Path, other: str | Path) -> bool:
    """Does ``path`` name the file ``other`` (an output about to replace its own input)? Both are
    resolved (symbolic links followed, from the current directory); a path that cannot be resolved
    (a link loop) is not the same, and its write says what is wrong."""
    try:
        return Path(path).resolve() == Path(other).resolve()
    except (OSError, RuntimeError, ValueError):
        return False


def kind_of(mode: int) -> str:
    """What a file of this ``st_mode`` is, as a noun phrase."""
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (a named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


class NotARegularFile(OSError):
    """The path exists and is not a regular file (a directory, a device, a FIFO, a socket)."""

    def __init__(self, path: str | Path, mode: int) -> None:
        super().__init__(errno.EINVAL, f"it is {kind_of(mode)}, not a regular file", str(path))
        self.mode = mode


class InTheWay(NotADirectoryError):
    """A regular file stands where a folder of the path should be."""


class TooBig(Exception):
    """The file holds more than the limit; ``size`` is its size when it is known (a regular file)."""

    def __init__(self, size: int | None) -> None:
        super().__init__(size)
        self.size = size


def read_bounded(path: str | Path, limit: int, *, regular_only: bool = False) -> tuple[bytes, bool]:
    """Read the file at ``path``, never more than ``limit`` bytes; return (data, is it a regular file).

    A regular file over the limit is refused (``TooBig`` with its size) before anything is read.
    Something else (a device, a pipe) is read up to one byte past the limit and refused if it
    goes on. With ``regular_only`` anything but a regular file is refused (``NotARegularFile``)
    without being read, and the file is opened without blocking, so a FIFO never hangs.
    Errors are OSError (see ``reason``).
    """
    info = os.stat(path)
    if stat.S_ISDIR(info.st_mode) or (regular_only and not stat.S_ISREG(info.st_mode)):
        raise NotARegularFile(path, info.st_mode)
    if stat.S_ISREG(info.st_mode) and info.st_size > limit:
        raise TooBig(info.st_size)
    flags = os.O_RDONLY | getattr(os, "O_CLOEXEC", 0) | (getattr(os, "O_NONBLOCK", 0) if regular_only else 0)
    handle = os.open(path, flags)
    try:
        opened = os.fstat(handle)  # the path may have changed since the stat above
        regular = stat.S_ISREG(opened.st_mode)
        if stat.S_ISDIR(opened.st_mode) or (regular_only and not regular):
            raise NotARegularFile(path, opened.st_mode)
        if regular and opened.st_size > limit:
            raise TooBig(opened.st_size)
        chunks, total = [], 0
        while total <= limit:
            chunk = os.read(handle, min(1 << 20, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    finally:
        os.close(handle)
    if total > limit:
        raise TooBig(None if not regular else total)
    return b"".join(chunks), regular


class Signalled(BaseException):
    """A termination signal (SIGTERM, SIGHUP, SIGQUIT) arrived; like KeyboardInterrupt, it unwinds."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum
        self.name = signal.Signals(signum).name


TERMINATING = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP", "SIGQUIT") if hasattr(signal, name))


def raise_on_signal(signum: int, frame: object) -> None:
    """A signal handler that turns a termination signal into ``Signalled``, so cleanups run."""
    raise Signalled(signum)


def write_atomic(path: str | Path, text: str | bytes | Iterable[str | bytes]) -> None:
    """Write ``text`` (UTF-8; bytes as they are) to ``path``: a temp file beside it, fsync, then ``os.replace``.

    ``text`` may also come in pieces (say the lines of a long file), written as they come, so that
    memory holds one piece at a time.

    Until the final rename, an existing file at ``path`` is untouched; if anything fails
    before it (an error, Ctrl-C, SIGTERM/SIGHUP/SIGQUIT), the temp file is removed and the
    error re-raised. A ``path`` that exists and is not a regular file is refused
    (``NotARegularFile``) and left alone. A symbolic link is written through: the file it
    points to is replaced and the link kept. Temp files left by a killed writer (its
    process is gone) are removed.
    """
    old_handlers = catch_terminating_signals()
    try:
        commit(stage(path, text))
    finally:
        restore_signals(old_handlers)


@dataclass(frozen=True)
class Staged:
    """A complete, fsynced temp file beside ``path``, to be renamed over it (``commit``) or removed (``discard``)."""

    path: Path
    """Where it goes: the file a symbolic link names, followed to its end."""
    temp: str


def stage(path: str | Path, text: str | bytes | Iterable[str | bytes]) -> Staged:
    """The first half of ``write_atomic``: ``text`` written to a temp file beside ``path``, nothing replaced
    yet. A ``path`` that exists and is not a regular file is refused (``NotARegularFile``)."""
    path = _through_links(Path(path))
    try:
        info = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):  # a file in the way of a folder is named below
        info = None
    if info is not None and not stat.S_ISREG(info.st_mode):
        raise NotARegularFile(path, info.st_mode)
    _make_parents(path.parent)
    _remove_stale_temps(path)
    return Staged(path, _temp_beside(path, text, _existing_mode(info)))


def commit(staged: Staged) -> None:
    """The second half of ``write_atomic``: the temp file renamed over its path (removed if that fails)."""
    try:
        os.replace(staged.temp, staged.path)
    except BaseException:
        _unlink(staged.temp)
        raise


def discard(staged: Staged) -> None:
    """Remove a staged temp file that will not be committed (nothing if it was)."""
    _unlink(staged.temp)


def restore_signals(old_handlers: dict[int, Any]) -> None:
    """Put back the handlers ``catch_terminating_signals`` replaced."""
    for signum, handler in old_handlers.items():
        if handler is not None:
            signal.signal(signum, handler)


def _temp_beside(path: Path, text: str | bytes | Iterable[str | bytes], mode: int) -> str:
    """A complete, fsynced temp file beside ``path`` holding ``text``, with ``mode``; removed if that fails.

    Its name (``.NAME.PID.*.tmp``) tells ``_remove_stale_temps`` which process wrote it.
    """
    handle, temp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as out:
            # mkstemp makes the file private (0600); give it the mode a plain open() would have.
            os.fchmod(out.fileno(), mode)
            for piece in (text,) if isinstance(text, (str, bytes)) else text:
                out.write(piece.encode("utf-8") if isinstance(piece, str) else piece)
            out.flush()
            os.fsync(out.fileno())
    except BaseException:
        _unlink(temp)
        raise
    return temp


def _unlink(temp: str) -> None:
    try:
        os.unlink(temp)
    except FileNotFoundError:
        pass


def _through_links(path: Path) -> Path:
    """Where writing to ``path`` lands: the target of a symbolic link (followed to its end)."""
    if not path.is_symlink():
        return path
    try:
        return Path(os.path.realpath(path, strict=True))
    except FileNotFoundError:  # a dangling link: the file it names is created
        return Path(os.path.realpath(path))


def _make_parents(folder: Path) -> None:
    """Create ``folder`` and its parents; a regular file in the way is named in the error."""
    probe = folder
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise InTheWay(errno.ENOTDIR, f"{probe} is a file, not a folder", str(probe))
    folder.mkdir(parents=True, exist_ok=True)


def _remove_stale_temps(path: Path) -> None:
    """Remove ``.NAME.PID.*.tmp`` files beside ``path`` whose writer process no longer exists."""
    prefix = f".{path.name}."
    try:
        names = [n for n in os.listdir(path.parent) if n.startswith(prefix) and n.endswith(".tmp")]
    except OSError:
        return
    for name in names:
        pid = name[len(prefix) :].split(".", 1)[0]
        if not pid.isdigit() or int(pid) == os.getpid() or _alive(int(pid)):
            continue
        try:
            os.unlink(path.parent / name)
        except OSError:
            pass


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def catch_terminating_signals() -> dict[int, Any]:
    """Let SIGTERM, SIGHUP and SIGQUIT unwind like Ctrl-C while writing; return the old handlers."""
    old: dict[int, Any] = {}
    for signum in TERMINATING:
        try:
            current = signal.getsignal(signum)
            if current == signal.SIG_DFL:
                old[signum] = signal.signal(signum, raise_on_signal)
        except ValueError:  # not the main thread: signals cannot be handled here
            break
    return old


def _existing_mode(info: os.stat_result | None) -> int:
    """The mode of the file being replaced, or the default for a new file (0666 less the umask)."""
    if info is not None:
        return info.st_mode & 0o7777
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def write_new(path: str | Path, text: str) -> None:
    """Write ``text`` to a file that must not exist yet, atomically: a complete file appears, or none.

    The text goes to a temp file beside ``path``; a hard link then gives it its name, which fails
    (``FileExistsError``) if anything is there already, so an existing file is never replaced.
    """
    path = Path(path)
    temp = _temp_beside(path, text, _existing_mode(None))
    try:
        os.link(temp, path)
    finally:
        _unlink(temp)
