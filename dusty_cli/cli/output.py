"""Where a command's output goes: the consoles, JSON on stdout, the progress bar, Ctrl-C while training."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import typer

from dusty_cli.cli.process import Interrupted

if TYPE_CHECKING:
    from rich.console import Console

    from dusty_cli.run.common import ProgressFactory


def console(stderr: bool = False) -> Console:
    """A rich console on stdout (or stderr) that highlights nothing by itself."""
    from rich.console import Console

    return Console(stderr=stderr, highlight=False)


def print_json(data: Any) -> None:
    """``data`` as dusty's JSON text on stdout."""
    from dusty_cli.text.render import dumps

    typer.echo(dumps(data))


@contextlib.contextmanager
def interruptible() -> Iterator[None]:
    """Ctrl-C while training becomes a short message and exit code 130; nothing has been saved yet."""
    try:
        yield
    except KeyboardInterrupt:
        raise Interrupted("training interrupted; no policy file was changed") from None


def progress(as_json: bool) -> contextlib.AbstractContextManager[ProgressFactory | None]:
    """The progress bar's factory: on an interactive terminal only, never in CI or for --json."""
    from dusty_cli.text.progress import progress_bar, wanted

    err = console(stderr=True)
    return progress_bar(err, enabled=wanted(as_json, err.is_terminal, os.environ))
