"""The command line as a process: exit codes, signals, the standard streams, ``--debug``/``--version``.

Every failure ends as one line on stderr with exit code 1 (a user's or the
environment's problem), 2 (a wrong command line), 130 (Ctrl-C) or 128 + N
(the termination signal N). Nothing here knows a command.
"""

from __future__ import annotations

import codecs
import contextlib
import errno
import inspect
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from types import FrameType
from typing import Annotated, Any, NoReturn, TypeVar

import typer
from typer.core import TyperGroup

from dusty_cli import __version__
from dusty_cli.errors import DustyError

InfoT = TypeVar("InfoT")

DEBUG_ENV = "DUSTY_DEBUG"
"""Set to anything but '' or '0', an internal error shows its traceback (as ``--debug`` does)."""


def debug_from_environment() -> bool:
    return os.environ.get(DEBUG_ENV, "") not in ("", "0")


class Debug:
    """Whether an internal error shows its traceback: ``--debug`` or ``DUSTY_DEBUG``, read per invocation."""

    on = debug_from_environment()


class Interrupted(DustyError):
    """Ctrl-C (or a termination signal) stopped the command."""

    exit_code = 130


SignalHandler = Callable[[int, FrameType | None], Any] | int | None


class DustyGroup(TyperGroup):
    """Runs a command and reports every failure as one line on stderr, with exit codes 0, 1, 2, 130
    (Ctrl-C) and 128 + N for the termination signal N (SIGTERM, SIGHUP, SIGQUIT)."""

    def main(
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        windows_expand_args: bool = True,
        **extra: Any,
    ) -> NoReturn:
        from dusty_cli.reading.files import TERMINATING, Signalled, raise_on_signal

        previous: dict[int, SignalHandler] = {}
        for signum in TERMINATING:  # a termination signal unwinds like Ctrl-C: temp files are removed
            with contextlib.suppress(ValueError, OSError):  # not the main thread
                previous[signum] = signal.signal(signum, raise_on_signal)
        try:
            self.run_command(args, prog_name, complete_var, windows_expand_args=windows_expand_args, **extra)
        except KeyboardInterrupt:  # Ctrl-C before or after the command ran
            fail("dusty: interrupted", 130)
        except Signalled as caught:
            fail(f"dusty: stopped by {caught.name}; no file was changed", 128 + caught.signum)
        finally:
            for signum, handler in previous.items():
                if handler is not None:  # None: a handler not set from Python, which cannot be put back
                    signal.signal(signum, handler)

    def run_command(
        self, args: Sequence[str] | None, prog_name: str | None, complete_var: str | None, **extra: Any
    ) -> NoReturn:
        from dusty_cli.cli.completion import use_dusty_zsh_completion

        check_streams()
        Debug.on = debug_from_environment()
        use_dusty_zsh_completion(self)
        try:
            code = super().main(
                args=args, prog_name=prog_name or "dusty", complete_var=complete_var, standalone_mode=False, **extra
            )
            flush_stdout()
        except SystemExit as leaving:
            # typer (click) and rich meet a broken pipe with a silent exit 1, raised while handling it; say what
            # happened (an OSError of errno EPIPE is a BrokenPipeError)
            if isinstance(leaving.__context__, BrokenPipeError):
                output_failed(BrokenPipeError(errno.EPIPE, "Broken pipe"))
                reader_left()
            raise
        except BrokenPipeError as error:
            output_failed(error)
            reader_left()
        except OSError as error:
            if not output_failed(error):
                if Debug.on:
                    raise
                internal(error)
            fail(f"dusty: error: cannot write the output ({output_reason(error)}); nothing more was printed", 1)
        except typer.TyperException as error:  # typer's own (click's) errors: a wrong command line
            context = getattr(error, "ctx", None)
            where = context.command_path if context is not None else "dusty"
            if not error.format_message():  # 'dusty' alone: the help was shown
                sys.exit(error.exit_code)
            message = error.format_message().replace(": Value error, ", ": ")  # pydantic's prefix says nothing
            if error.exit_code == 2:
                fail(f"{where}: error: {message} (see '{where} --help')", 2)
            fail(f"{where}: error: {message}", error.exit_code)
        except typer.Abort:
            fail("dusty: aborted", 1)
        except DustyError as error:
            fail(f"dusty: error: {error}", error.exit_code)
        except Exception as error:  # the last resort: never a traceback unless asked for
            if Debug.on:
                raise
            internal(error)
        if code == 130:  # typer turns Ctrl-C outside training into a silent exit 130
            fail("dusty: interrupted", 130)
        sys.exit(code if isinstance(code, int) else 0)


def reader_left() -> NoReturn:
    """The reader of stdout closed the pipe (``dusty train ... | head -1``): it has what it wanted, so stop
    quietly with exit 0, as ``head`` expects, rather than fail a ``set -o pipefail`` script. Files were
    written before any output, so nothing is lost."""
    sys.exit(0)


def internal(error: BaseException) -> NoReturn:
    fail(
        f"dusty: internal error: {type(error).__name__}: {' '.join(str(error).split())}; this is a bug in "
        f"dusty, rerun with --debug (or {DEBUG_ENV}=1) to see the traceback",
        1,
    )


def fail(message: str, code: int) -> NoReturn:
    """Print ``message`` as one line on stderr (escaped: nothing in it acts on the terminal) and exit."""
    from dusty_cli.names import printable

    with contextlib.suppress(OSError, ValueError):  # stderr itself may be gone; the exit code still tells
        typer.echo(printable(message), err=True)
    sys.exit(code)


OUTPUT_ERRORS = {errno.EPIPE, errno.ENOSPC, errno.EBADF, errno.EIO, errno.EDQUOT, errno.EFBIG}
"""What writing to stdout fails with, when the error names no file."""


def output_failed(error: OSError) -> bool:
    """True when ``error`` came from writing to stdout (full, closed, a broken pipe), not from a file."""
    if isinstance(error, BrokenPipeError) or (
        error.errno in OUTPUT_ERRORS and getattr(error, "filename", None) is None
    ):
        # Nothing more can be written there; let the exit not try again (and complain) either.
        with contextlib.suppress(OSError, ValueError, AttributeError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return True
    return False


def flush_stdout() -> None:
    if sys.stdout is not None:
        sys.stdout.flush()


def output_reason(error: OSError) -> str:
    from dusty_cli.reading.files import reason

    return "the reader closed the pipe" if isinstance(error, BrokenPipeError) else reason(error)


def check_streams() -> None:
    """A closed stdout is an error, never a silent success; output the terminal cannot encode is
    printed with ASCII stand-ins ('->' for '→') instead of failing."""
    if sys.stdout is None:
        fail(
            "dusty: error: the standard output is closed; run dusty with its output going to a terminal, "
            "a file or a pipe",
            1,
        )
    for stream in (sys.stdout, sys.stderr):
        encoding = (getattr(stream, "encoding", None) or "ascii").lower().replace("_", "-")
        if stream is not None and encoding not in ("utf-8", "utf8") and hasattr(stream, "reconfigure"):
            with contextlib.suppress(Exception):
                stream.reconfigure(errors=ascii_fallback())


STAND_INS = {
    "→": "->",
    "←": "<-",
    "↑": "^",
    "↓": "v",
    "✓": "+",
    "✗": "x",
    "·": ".",
    "…": "...",
    "─": "-",
    "│": "|",
    "α": "alpha",
    "γ": "gamma",
    "ε": "epsilon",
    "≥": ">=",
    "≤": "<=",
    "×": "x",
    "–": "-",
    "−": "-",
    "—": "-",
    "’": "'",
    "▁": "_",
    "▂": "_",
    "▃": "-",
    "▄": "-",
    "▅": "=",
    "▆": "=",
    "▇": "#",
    "█": "#",
}
"""What a terminal that cannot show dusty's symbols gets instead ('?' for any other character)."""


def ascii_fallback() -> str:
    """The name of a codec error handler that writes ASCII stand-ins for dusty's symbols, '?' for others."""

    def replace(error: UnicodeError) -> tuple[str, int]:
        assert isinstance(error, UnicodeEncodeError)
        text = error.object[error.start : error.end]
        return "".join(STAND_INS.get(char, "?") for char in text), error.end

    with contextlib.suppress(LookupError):
        codecs.lookup_error("dusty-ascii")
        return "dusty-ascii"
    codecs.register_error("dusty-ascii", replace)
    return "dusty-ascii"


def no_click_file_checks(typer_app: typer.Typer) -> None:
    """Let dusty, not typer, check the files it reads and writes: typer's readable check says
    "File '...' is not readable." with exit 2 for what is a file problem (exit 1, dusty's message).
    The check reads each parameter's ParameterInfo when it converts a value, so turning it off
    once, when the commands are registered, is enough."""
    from typer.models import ParameterInfo

    for info in parameter_infos(typer_app, ParameterInfo):
        info.readable = info.writable = False


def parameter_infos(typer_app: typer.Typer, kind: type[InfoT]) -> Iterator[InfoT]:
    """Every ``kind`` (typer's ``ParameterInfo`` or ``OptionInfo``) that a command of ``typer_app`` or of its
    groups declares, as a default or under ``Annotated``: what typer reads when it builds each command."""
    apps = [typer_app]
    while apps:
        current = apps.pop()
        apps.extend(group.typer_instance for group in current.registered_groups if group.typer_instance)
        for command in current.registered_commands:
            if command.callback is None:
                continue
            for parameter in inspect.signature(command.callback).parameters.values():
                extras = getattr(parameter.annotation, "__metadata__", ())  # Annotated[Path, typer.Option(...)]
                for info in (parameter.default, *extras):
                    if isinstance(info, kind):
                        yield info


def show_version(value: bool) -> None:
    if value:
        typer.echo(f"dusty {__version__}")
        raise typer.Exit()


def root_options(
    debug: Annotated[
        bool, typer.Option("--debug", help=f"Show the full traceback of an internal error (or set {DEBUG_ENV}=1).")
    ] = False,
    version: Annotated[
        bool,
        typer.Option("--version", "-V", help="Print dusty's version and exit.", callback=show_version, is_eager=True),
    ] = False,
) -> None:
    """Calibrate the Dusty3000 vacuum robot: train tabular Q-learning on an apartment and read its routes."""
    if debug:
        Debug.on = True
