"""The globs of a sweep file's ``apartments``: matched by walking, bounded, never through a symbolic link with ``**``.

``*``, ``?`` and ``[...]`` match within one name (not a leading dot), as the shell's; ``**`` matches any
number of folders, but only real ones: a symbolic link to a folder is not walked into by ``**`` (so a
link loop cannot make a walk endless), while a pattern part that names it is followed. A walk looks at
no more than ``MAX_ENTRIES`` names.
"""

from __future__ import annotations

import fnmatch
import os
import stat
from collections.abc import Iterator
from pathlib import Path

MAX_ENTRIES = 100_000
"""The most directory entries one glob looks at."""


class GlobError(Exception):
    """A glob looked at more than ``MAX_ENTRIES`` names; the message is the rest of a sentence."""


def _magic(part: str) -> bool:
    return any(char in part for char in "*?[")


def matches(pattern: Path) -> list[Path]:
    """The regular files ``pattern`` matches, sorted."""
    parts = pattern.parts
    anchor = Path(parts[0]) if pattern.is_absolute() else Path()
    rest = parts[1:] if pattern.is_absolute() else parts
    counter = [0]
    found = {path for path in _walk(anchor, rest, counter) if _regular(path)}
    return sorted(found)


def _regular(path: Path) -> bool:
    try:
        return stat.S_ISREG(os.stat(path).st_mode)
    except (OSError, ValueError):
        return False


def _entries(folder: Path, counter: list[int]) -> Iterator[os.DirEntry[str]]:
    try:
        with os.scandir(folder if str(folder) else ".") as found:
            for entry in found:
                counter[0] += 1
                if counter[0] > MAX_ENTRIES:
                    raise GlobError(f"looks at more than {MAX_ENTRIES:,} files and folders")
                yield entry
    except (OSError, ValueError):
        return


def _walk(folder: Path, parts: tuple[str, ...], counter: list[int]) -> Iterator[Path]:
    if not parts:
        yield folder
        return
    part, rest = parts[0], parts[1:]
    if part == "**":
        yield from _walk(folder, rest, counter)
        for entry in _entries(folder, counter):
            if not entry.name.startswith(".") and entry.is_dir(follow_symlinks=False):
                yield from _walk(folder / entry.name, parts, counter)
    elif _magic(part):
        for entry in _entries(folder, counter):
            if entry.name.startswith(".") and not part.startswith("."):
                continue
            if fnmatch.fnmatchcase(entry.name, part) and (not rest or entry.is_dir()):
                yield from _walk(folder / entry.name, rest, counter)
    else:
        path = folder / part
        if not rest or path.is_dir():
            yield from _walk(path, rest, counter)
