"""The progress bar of long training runs: a rich bar on stderr, shown only when it helps.

The bar appears once a run has taken ``after`` seconds, and only on an
interactive terminal, never in CI or for ``--json``. The clock and the
terminal check are passed in, so tests decide both.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator, Mapping
from typing import Any

from rich.console import Console

PROGRESS_AFTER = 1.0
"""Seconds of training before a progress bar appears."""


def wanted(as_json: bool, is_terminal: bool, environ: Mapping[str, str]) -> bool:
    """Should a progress bar be offered? Only on an interactive terminal, never for JSON or in CI."""
    return is_terminal and not as_json and not environ.get("CI")


@contextlib.contextmanager
def progress_bar(
    console: Console,
    enabled: bool,
    *,
    label: str = "training",
    after: float = PROGRESS_AFTER,
    clock: Callable[[], float] = time.monotonic,
) -> Iterator[Callable[[int], Callable[[int], None]] | None]:
    """Yield a factory of progress callbacks (``factory(total)(done)``), or None when no bar may show.

    ``enabled`` is the caller's decision (an interactive terminal, not CI, not ``--json``).
    """
    if not enabled:
        yield None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(
        TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), console=console, transient=True
    )
    state: dict[str, Any] = {}

    def factory(total: int) -> Callable[[int], None]:
        started = clock()

        def report(done: int) -> None:
            if "task" not in state:
                if clock() - started < after:
                    return
                bar.start()
                state["task"] = bar.add_task(label, total=total)
            bar.update(state["task"], completed=done)

        return report

    try:
        yield factory
    finally:
        if "task" in state:
            bar.stop()
