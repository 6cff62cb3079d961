"""The files a command writes, planned before any work: every output is checked up front
(``check_outputs``), then all are written together (``write_outputs``), so that a command that
fails leaves every file as it was.

``check_outputs`` is the one rule for outputs, used by every command that writes a file: a name
that is empty, ends in a slash or is too long; a directory, a device, a FIFO or a socket in the
way; a regular file where a folder of the path should be; two outputs that are the same file; an
output that is one of the command's inputs; the default policy path through a symbolic link.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from dusty_cli.errors import DustyError, UsageError
from dusty_cli.names import printable
from dusty_cli.reading.files import (
    NotARegularFile,
    Staged,
    cannot_write,
    catch_terminating_signals,
    commit,
    discard,
    restore_signals,
    same_file,
    stage,
)


@dataclass(frozen=True)
class Output:
    """A file a command is about to write."""

    path: str | Path
    """As typed (a trailing slash kept: ``x.svg/`` is refused, not written as ``x.svg``)."""
    what: str
    """What it holds, for messages: 'the policy', 'the chart', 'the drawing'."""
    flag: str
    """The flag (or argument) that names it: '--out', '--plot'."""
    default: bool = False
    """The command's default path, not typed: it is never followed through a symbolic link."""
    then: str | None = None
    """What to do when it cannot be written; default: choose another place with ``flag``."""

    @property
    def remedy(self) -> str:
        return self.then or f"choose another place with {self.flag}"

    @property
    def shown(self) -> str:
        return printable(str(self.path))


Input = tuple[str | Path, str]
"""A file the command reads, and what it is ('apartment', 'sweep', 'policy')."""


def check_name(text: str, flag: str) -> None:
    """Refuse an output name that names no file: empty, or ending in a slash (a folder's name)."""
    if not text.strip():
        raise UsageError(f"{flag} is empty; give a file name")
    if text.endswith(("/", os.sep)):
        raise UsageError(
            f"{flag} {printable(text)}: ends in '/', which names a folder; give a file name (without the '/')"
        )


def check_outputs(outputs: Iterable[Output | None], inputs: Iterable[Input] = ()) -> None:
    """Refuse, before any work, every output that cannot or must not be written (None: no such output).

    Exit 2 (the command line): an empty name or one ending in '/', two outputs that are the same file,
    an output that is an input. Exit 1 (the file system): a name too long, a symbolic link at a
    default path, a directory, device, FIFO or socket in the way, a file where a folder should be.
    """
    planned = [output for output in outputs if output is not None]
    read = list(inputs)
    for index, output in enumerate(planned):
        check_name(str(output.path), output.flag)
        for source, kind in read:
            if same_file(output.path, source):
                raise UsageError(
                    f"{output.flag} {output.shown}: is the {kind} file itself; choose another name for {output.what}"
                )
        for earlier in planned[:index]:
            if same_file(output.path, earlier.path):
                raise UsageError(
                    f"{output.flag} {output.shown}: is the same file as {earlier.flag} {earlier.shown}; "
                    "give each output its own name"
                )
        if output.default:
            check_no_link(output)
        check_place(output)


def check_no_link(output: Output) -> None:
    """A default path is never written through a symbolic link (one planted in a cloned repository
    would send the write anywhere): refuse, naming where it leads."""
    path = Path(output.path)
    for part in [*reversed(path.parents[:-1]), path]:  # '.dusty', then '.dusty/policy.json'
        if part.is_symlink():
            target = printable(os.readlink(part))
            raise DustyError(
                f"{printable(str(part))}: is a symbolic link to {target}; dusty does not write {output.what} "
                f"through a link at its default place: pass {output.flag} {output.shown} to write through it, "
                "or remove the link"
            )


def check_place(output: Output) -> None:
    """Refuse what stands in the way of ``output``: a name too long, something that is not a regular
    file, a regular file where a folder of its path should be."""
    path = Path(output.path)
    try:
        info = os.stat(path)
    except ValueError:
        raise UsageError(f"{output.flag}: the name holds a NUL character; give a file name") from None
    except OSError as error:
        if error.errno == errno.ENAMETOOLONG:
            raise DustyError(cannot_write(output.shown, output.what, error, "choose a shorter name")) from None
        if error.errno == errno.ENOTDIR:
            folder = path.parent
            while folder != folder.parent and not folder.exists():
                folder = folder.parent
            raise DustyError(
                f"{output.shown}: cannot write {output.what} ({printable(str(folder))} is a file, not a folder); "
                f"{output.remedy}"
            ) from None
        return  # not there yet (or a dangling link, or a loop): the write says what is wrong
    if not stat.S_ISREG(info.st_mode):
        raise DustyError(cannot_write(output.shown, output.what, NotARegularFile(path, info.st_mode), output.remedy))


def write_outputs(pieces: Sequence[tuple[Output, str | bytes]]) -> None:
    """Write every output atomically and together: each goes to a complete temp file beside it first;
    only when all are there are they renamed into place. A failure (or Ctrl-C, or a termination
    signal) before that leaves every file as it was and removes the temp files."""
    old_handlers = catch_terminating_signals()
    staged: list[Staged] = []
    try:
        for output, content in pieces:
            try:
                staged.append(stage(output.path, content))
            except OSError as error:
                raise DustyError(cannot_write(output.shown, output.what, error, output.remedy)) from None
            except ValueError:
                raise UsageError(f"{output.flag}: the name holds a NUL character; give a file name") from None
        for (output, _), planned in zip(pieces, staged, strict=True):
            try:
                commit(planned)
            except OSError as error:
                raise DustyError(cannot_write(output.shown, output.what, error, output.remedy)) from None
    except BaseException:
        for planned in staged:
            discard(planned)
        raise
    finally:
        restore_signals(old_handlers)
