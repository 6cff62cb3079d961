"""Writing files so that a crash never leaves a half-written or lost file."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable
from pathlib import Path


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path``: a temp file beside it, fsync, then ``os.replace``.

    Until the final rename, an existing file at ``path`` is untouched; if
    anything fails before it, the temp file is removed and the error re-raised.
    """
    write_atomic_lines(path, (text,))


def write_atomic_lines(path: str | Path, pieces: Iterable[str]) -> None:
    """``write_atomic`` for text that comes in pieces (lines), written as they come: memory holds one piece."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as out:
            # mkstemp makes the file private (0600); give it the mode a plain open() would have.
            os.fchmod(out.fileno(), _existing_mode(path))
            for piece in pieces:
                out.write(piece)
            out.flush()
            os.fsync(out.fileno())
        os.replace(temp, path)
    except BaseException:
        try:
            os.unlink(temp)
        except FileNotFoundError:
            pass
        raise


def _existing_mode(path: Path) -> int:
    """The mode of the file being replaced, or the default for a new file (0666 less the umask)."""
    try:
        return path.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask
