"""The ``dusty`` command line: parse, call the run layer, render its report, map errors to exit codes.

Each command is a few lines: it hands what typer parsed to one function of
``dusty_cli.run``, and the report it gets back to a renderer. Commands import
those modules when they run, so ``dusty --help`` stays quick. Every failure
ends as one line on stderr with exit code 1 (a user's or the environment's
problem), 2 (a wrong command line) or 130 (Ctrl-C).
"""

import contextlib
import errno
import functools
import inspect
import os
import re
import signal
import sys
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer
from typer.core import TyperCommand, TyperGroup

from dusty_cli import __version__
from dusty_cli.errors import DustyError, UsageError
from dusty_cli.model.settings import CHOICES, DEFAULTS, DOCS

DEBUG_ENV = "DUSTY_DEBUG"
DEFAULT_POLICY = Path(".dusty/policy.json")
"""Where ``train`` saves the policy and ``route`` reads it, relative to the current directory."""

_state = {"debug": os.environ.get(DEBUG_ENV, "") not in ("", "0")}


class _DustyGroup(TyperGroup):
    """Runs a command and reports every failure as one line on stderr, with exit codes 0, 1, 2, 130
    (Ctrl-C) and 128 + N for the termination signal N (SIGTERM, SIGHUP, SIGQUIT)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        from dusty_cli.reading.files import TERMINATING, raise_on_signal

        previous = {}
        for signum in TERMINATING:  # a termination signal unwinds like Ctrl-C: temp files are removed
            with contextlib.suppress(ValueError, OSError):  # not the main thread
                previous[signum] = signal.signal(signum, raise_on_signal)
        try:
            self._main(args, prog_name, complete_var, **extra)
        except KeyboardInterrupt:  # Ctrl-C before or after the command ran
            _fail("dusty: interrupted", 130)
        except _Signalled() as caught:
            _fail(f"dusty: stopped by {caught.name}; no file was changed", 128 + caught.signum)
        finally:
            for signum, handler in previous.items():
                if handler is not None:  # None: a handler not set from Python, which cannot be put back
                    signal.signal(signum, handler)

    def _main(self, args, prog_name, complete_var, **extra):
        _check_streams()
        _no_click_file_checks(app)
        _state["debug"] = os.environ.get(DEBUG_ENV, "") not in ("", "0")
        try:
            code = super().main(
                args=args, prog_name=prog_name or "dusty", complete_var=complete_var, standalone_mode=False, **extra
            )
            _flush_stdout()
        except SystemExit as leaving:
            # typer and rich meet a broken pipe with a silent exit 1; say what happened
            if type(sys.stdout).__name__ == "PacifyFlushWrapper" or isinstance(leaving.__context__, BrokenPipeError):
                _output_failed(BrokenPipeError(errno.EPIPE, "Broken pipe"))
                _fail("dusty: error: cannot write the output (the reader closed the pipe); nothing more was printed", 1)
            raise
        except OSError as error:
            if not _output_failed(error):
                if _state["debug"]:
                    raise
                _internal(error)
            _fail(f"dusty: error: cannot write the output ({_reason(error)}); nothing more was printed", 1)
        except typer.TyperException as error:  # typer's own (click's) errors: a wrong command line
            context = getattr(error, "ctx", None)
            where = context.command_path if context is not None else "dusty"
            if not error.format_message():  # 'dusty' alone: the help was shown
                sys.exit(error.exit_code)
            message = error.format_message().replace(": Value error, ", ": ")  # pydantic's prefix says nothing
            if error.exit_code == 2:
                _fail(f"{where}: error: {message} (see '{where} --help')", 2)
            _fail(f"{where}: error: {message}", error.exit_code)
        except typer.Abort:
            _fail("dusty: aborted", 1)
        except DustyError as error:
            _fail(f"dusty: error: {error}", error.exit_code)
        except Exception as error:  # the last resort: never a traceback unless asked for
            if _state["debug"]:
                raise
            _internal(error)
        if code == 130:  # typer turns Ctrl-C outside training into a silent exit 130
            _fail("dusty: interrupted", 130)
        sys.exit(code if isinstance(code, int) else 0)


def _internal(error: BaseException) -> None:
    _fail(
        f"dusty: internal error: {type(error).__name__}: {' '.join(str(error).split())}; this is a bug in "
        f"dusty, rerun with --debug (or {DEBUG_ENV}=1) to see the traceback",
        1,
    )


def _fail(message: str, code: int) -> None:
    """Print ``message`` as one line on stderr (escaped: nothing in it acts on the terminal) and exit."""
    from dusty_cli.names import printable

    with contextlib.suppress(OSError, ValueError):  # stderr itself may be gone; the exit code still tells
        typer.echo(printable(message), err=True)
    sys.exit(code)


def _Signalled():
    from dusty_cli.reading.files import Signalled

    return Signalled


_OUTPUT_ERRORS = {errno.EPIPE, errno.ENOSPC, errno.EBADF, errno.EIO, errno.EDQUOT, errno.EFBIG}


def _output_failed(error: OSError) -> bool:
    """True when ``error`` came from writing to stdout (full, closed, a broken pipe), not from a file."""
    if isinstance(error, BrokenPipeError) or (
        error.errno in _OUTPUT_ERRORS and getattr(error, "filename", None) is None
    ):
        # Nothing more can be written there; let the exit not try again (and complain) either.
        with contextlib.suppress(OSError, ValueError, AttributeError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return True
    return False


def _flush_stdout() -> None:
    if sys.stdout is not None:
        sys.stdout.flush()


def _reason(error: OSError) -> str:
    from dusty_cli.reading.files import reason

    return "the reader closed the pipe" if isinstance(error, BrokenPipeError) else reason(error)


def _check_streams() -> None:
    """A closed stdout is an error, never a silent success; output the terminal cannot encode is
    printed with ASCII stand-ins ('->' for '→') instead of failing."""
    if sys.stdout is None:
        _fail(
            "dusty: error: the standard output is closed; run dusty with its output going to a terminal, "
            "a file or a pipe",
            1,
        )
    for stream in (sys.stdout, sys.stderr):
        encoding = (getattr(stream, "encoding", None) or "ascii").lower().replace("_", "-")
        if stream is not None and encoding not in ("utf-8", "utf8") and hasattr(stream, "reconfigure"):
            with contextlib.suppress(Exception):
                stream.reconfigure(errors=_ascii_fallback())


def _ascii_fallback() -> str:
    """The name of a codec error handler that writes ASCII stand-ins for dusty's symbols, '?' for others."""
    import codecs

    stand_ins = {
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

    def replace(error: UnicodeError):
        text = error.object[error.start : error.end]
        return "".join(stand_ins.get(char, "?") for char in text), error.end

    with contextlib.suppress(LookupError):
        codecs.lookup_error("dusty-ascii")
        return "dusty-ascii"
    codecs.register_error("dusty-ascii", replace)
    return "dusty-ascii"


def _no_click_file_checks(typer_app) -> None:
    """Let dusty, not typer, check the files it reads and writes: typer's readable check says
    "File '...' is not readable." with exit 2 for what is a file problem (exit 1, dusty's message).
    The check reads each parameter's ParameterInfo when it converts a value, so turning it off
    here, before parsing, is enough."""
    import inspect

    from typer.models import ParameterInfo

    apps = [typer_app]
    while apps:
        current = apps.pop()
        apps.extend(group.typer_instance for group in current.registered_groups if group.typer_instance)
        for command in current.registered_commands:
            for parameter in inspect.signature(command.callback).parameters.values():
                extras = getattr(parameter.annotation, "__metadata__", ())  # Annotated[Path, typer.Option(...)]
                for info in (parameter.default, *extras):
                    if isinstance(info, ParameterInfo):
                        info.readable = info.writable = False


class _DustyCommand(TyperCommand):
    """A command whose usage line names its arguments in plain words (``dusty train [OPTIONS] APARTMENT``)
    and whose help shows every default one way, ``[default: …]``."""

    def get_help(self, ctx: typer.Context) -> str:
        return re.sub(r"\[default:(\s+)\(([^)]*)\)\]", r"[default:\1\2]", super().get_help(ctx))

    def collect_usage_pieces(self, ctx: typer.Context) -> list[str]:
        pieces = [self.options_metavar] if self.options_metavar else []
        for param in self.get_params(ctx):
            if param.param_type_name == "argument":
                name = param.metavar or param.human_readable_name
                pieces.append(name if param.required else f"[{name.strip('[]')}]")
        return pieces


def _command(group: typer.Typer, name: str, *examples: str):
    """Register a command on ``group``; its help ends with an Examples section listing ``examples``."""
    examples_text = "\n".join(f"  {example}" for example in examples)
    return group.command(
        name, cls=_DustyCommand, epilog=f"Examples:\n\n\b\n{examples_text}"
    )  # \b: click keeps the lines


class Interrupted(DustyError):
    """Ctrl-C stopped the command."""

    exit_code = 130


app = typer.Typer(
    cls=_DustyGroup,
    name="dusty",
    help="Calibrate the Dusty3000 vacuum robot: train tabular Q-learning on an apartment and read its routes.",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _show_version(value: bool) -> None:
    if value:
        typer.echo(f"dusty {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    debug: Annotated[
        bool, typer.Option("--debug", help=f"Show the full traceback of an internal error (or set {DEBUG_ENV}=1).")
    ] = False,
    version: Annotated[
        bool,
        typer.Option("--version", "-V", help="Print dusty's version and exit.", callback=_show_version, is_eager=True),
    ] = False,
) -> None:
    """Calibrate the Dusty3000 vacuum robot: train tabular Q-learning on an apartment and read its routes."""
    if debug:
        _state["debug"] = True


# ----------------------------------------------------------------------------
# Options shared by several commands


class Kernel(StrEnum):
    """Which training loop runs: the results are identical."""

    AUTO = "auto"
    PYTHON = "python"
    COMPILED = "compiled"


class Routes(StrEnum):
    """Which routes a big apartment's output lists."""

    AUTO = "auto"
    ALL = "all"


def _checked(name: str):
    """A parser for a setting's flag that checks the text typed with the setting's own rule, so that
    '--seed 1.5' or '--alpha x' get the message stating the valid range."""

    def parse(text: str):
        from dusty_cli.errors import SettingsError
        from dusty_cli.model.settings import check_setting

        try:
            return check_setting(name, _as_number(text) if isinstance(text, str) else text)
        except SettingsError as error:
            raise typer.BadParameter(str(error)) from None

    return parse


def _as_number(text: str) -> Any:
    """The int or float a flag's text spells, else the text unchanged (also for an integer too long
    to convert, which the setting's check then refuses by its number of digits)."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            if kind is int and text.strip().lstrip("+-").isdigit():
                return text.strip()
    return text


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _setting_option(name: str) -> Any:
    """The typed option of setting ``name``: its help, default and check come from ``dusty_cli.model.settings``."""
    default = getattr(DEFAULTS, name)
    if name in CHOICES:
        choices = "|".join(CHOICES[name])
        option = typer.Option(_flag(name), help=DOCS[name], parser=_checked(name), metavar=f"<{choices}>")
        return Annotated[CHOICES[name], option]
    if isinstance(default, bool):
        return Annotated[bool, typer.Option(f"{_flag(name)}/--no-{_flag(name)[2:]}", help=DOCS[name])]
    kind, metavar = (int, "<int>") if name in ("episodes", "max_steps", "seed", "check_every") else (float, "<float>")
    option = typer.Option(
        _flag(name), help=DOCS[name], parser=_checked(name), metavar=metavar, show_default=default is not None
    )
    return Annotated[kind | None, option]


def _given(context: typer.Context, name: str) -> bool:
    """Was option ``name`` typed (or set from the environment), rather than left at its default?"""
    source = context.get_parameter_source(name)
    return source is not None and source.name != "DEFAULT"


def with_settings(*names: str):
    """Add an option per setting in ``names`` to a command, handed to it as ``flags``.

    An option shows the setting's default in its help; a flag left out is None in ``flags`` (click's
    parameter source tells), so the apartment file's training section can decide it.
    """

    def decorate(command):
        signature = inspect.signature(command)
        kept = [p for p in signature.parameters.values() if p.name != "flags"]
        added = [
            inspect.Parameter(
                name, inspect.Parameter.KEYWORD_ONLY, default=getattr(DEFAULTS, name), annotation=_setting_option(name)
            )
            for name in names
        ]
        context = inspect.Parameter("_context", inspect.Parameter.POSITIONAL_OR_KEYWORD, annotation=typer.Context)

        @functools.wraps(command)
        def wrapper(_context: typer.Context, **kwargs: Any) -> Any:
            given = {name: kwargs.pop(name) for name in names}
            flags = {name: value if _given(_context, name) else None for name, value in given.items()}
            return command(flags=flags, **kwargs)

        wrapper.__signature__ = signature.replace(parameters=[context, *kept, *added])
        wrapper.__annotations__ = {p.name: p.annotation for p in wrapper.__signature__.parameters.values()}
        return wrapper

    return decorate


TRAINING_SETTINGS = tuple(DOCS)


def _complete_apartment(incomplete: str) -> list[str]:
    """Apartment files (``.yaml``, ``.yml``) and folders that start like ``incomplete``."""
    folder, _, stem = incomplete.rpartition("/")
    base = Path(folder or ".")
    try:
        entries = sorted(base.iterdir())
    except OSError:
        return []
    found = []
    for entry in entries:
        if not entry.name.startswith(stem) or (entry.name.startswith(".") and not stem.startswith(".")):
            continue
        shown = f"{folder}/{entry.name}" if folder else entry.name
        if entry.is_dir():
            found.append(shown + "/")
        elif entry.suffix in (".yaml", ".yml"):
            found.append(shown)
    return found


ApartmentArg = Annotated[
    Path,
    typer.Argument(
        help="The apartment YAML file.", show_default=False, metavar="APARTMENT", autocompletion=_complete_apartment
    ),
]
RoutesOpt = Annotated[
    Routes,
    typer.Option("--routes", help="auto: every route up to 1000 rooms (a few above); all: every route at any size."),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print the result as JSON instead of text.")]
KernelOpt = Annotated[
    Kernel,
    typer.Option(
        "--kernel", help="Training loop: python, compiled (needs dusty[fast]) or auto. Results are identical."
    ),
]


def _console(stderr: bool = False):
    from rich.console import Console

    return Console(stderr=stderr, highlight=False)


def _print_json(data: Any) -> None:
    from dusty_cli.text.render import dumps

    typer.echo(dumps(data))


@contextlib.contextmanager
def _interruptible():
    """Ctrl-C while training becomes a short message and exit code 130; nothing has been saved yet."""
    try:
        yield
    except KeyboardInterrupt:
        raise Interrupted("training interrupted; no policy file was changed") from None


def _progress(as_json: bool):
    """The progress bar's factory: on an interactive terminal only, never in CI or for --json."""
    from dusty_cli.text.progress import progress_bar, wanted

    err = _console(stderr=True)
    return progress_bar(err, enabled=wanted(as_json, err.is_terminal, os.environ))


# ----------------------------------------------------------------------------
# Commands


@_command(
    app,
    "train",
    "dusty train apartments/seven_rooms.yaml",
    "dusty train apartments/seven_rooms.yaml --epsilon 0.5 --epsilon-decay linear --until-converged",
    "dusty train apartments/five_rooms.yaml --seeds 20 --json",
)
@with_settings(*TRAINING_SETTINGS)
def train_command(
    apartment: ApartmentArg,
    flags: dict[str, Any],
    seeds: Annotated[
        int | None,
        typer.Option(
            "--seeds",
            parser=_checked("seeds"),
            metavar="N",
            help="Train N independent runs (streams spawned from --seed), at most 1,000,000, and compare them; "
            "saves nothing.",
        ),
    ] = None,
    kernel: KernelOpt = Kernel.AUTO,
    routes: RoutesOpt = Routes.AUTO,
    out: Annotated[Path, typer.Option("--out", help="Where to save the trained policy.")] = DEFAULT_POLICY,
    no_save: Annotated[bool, typer.Option("--no-save", help="Save nothing (the saved policy stays as it is).")] = False,
    plot: Annotated[
        Path | None,
        typer.Option(
            "--plot",
            metavar="FILE.svg",
            show_default=False,
            help="Also write the learning curve as an SVG chart (with --seeds: every run and the median).",
        ),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Train Q-learning on APARTMENT, print the normalized Q-table and routes, and save the policy.

    Settings come from the flags, then the file's training section, then the article's defaults.
    The result is compared with the exact solution (see 'dusty solve').
    """
    from dusty_cli import run
    from dusty_cli.text import render

    err = _console(stderr=True)
    _check_plot(plot, apartment)
    if seeds is not None:
        with _interruptible():
            seeds_report = run.train_seeds(apartment, flags, seeds, kernel=kernel, keep_curves=plot is not None)
        _write_plot(plot, seeds_report.apartment, seeds_report.curves)
        render.print_warnings(err, seeds_report.apartment)
        if as_json:
            _print_json(render.seeds_json(seeds_report))
        else:
            render.print_seeds(_console(), seeds_report)
        return
    with _progress(as_json) as progress, _interruptible():
        report = run.train(apartment, flags, kernel=kernel, progress=progress, save_to=None if no_save else out)
    _write_plot(plot, report.apartment, [report.training.curve])
    render.print_warnings(err, report.apartment)
    if as_json:
        _print_json(render.training_json(report, all_routes=routes == Routes.ALL))
    else:
        render.print_training(_console(), report)


@_command(
    app,
    "solve",
    "dusty solve apartments/seven_rooms.yaml",
    "dusty solve apartments/seven_rooms.yaml --gamma 0.8 --json",
)
@with_settings("gamma")
def solve_command(
    apartment: ApartmentArg, flags: dict[str, Any], routes: RoutesOpt = Routes.AUTO, as_json: JsonOpt = False
) -> None:
    """Compute the exact Q-table the trainer converges to, and every optimal route.

    Value iteration on Q*(s,a) = R(s,a) + γ·max Q*(a,·) until no value changes by more than 1e-12.
    """
    from dusty_cli import run
    from dusty_cli.text import render

    report = run.solve(apartment, flags)
    render.print_warnings(_console(stderr=True), report.apartment)
    if as_json:
        _print_json(render.solution_json(report, all_routes=routes == Routes.ALL))
    else:
        render.print_solution(_console(), report)


def _missing_policy_hint(path: Path) -> str:
    examples = sorted(Path("apartments").glob("*.yaml")) or sorted(Path(".").glob("*.yaml"))
    apartment = str(examples[0]) if examples else "APARTMENT.yaml"
    out = "" if path == DEFAULT_POLICY else f" --out {path}"
    return f"{path}: no saved policy here; train one first with 'dusty train {apartment}{out}'"


def _complete_room(ctx: typer.Context, incomplete: str) -> list[str]:
    """Room names of the saved policy (``--policy``, else the default) that start like ``incomplete``."""
    import json

    path = Path(ctx.params.get("policy_path") or DEFAULT_POLICY)
    try:
        if path.stat().st_size > 64 * 2**20:
            return []
        rooms = json.loads(path.read_text(encoding="utf-8"))["rooms"]
    except (OSError, ValueError, KeyError, TypeError):
        return []
    typed = incomplete.casefold()
    return [room for room in rooms if isinstance(room, str) and room.casefold().startswith(typed)]


@_command(
    app,
    "route",
    "dusty route --from kitchen",
    "dusty route",
    "dusty route apartments/five_rooms.yaml --from bathroom --json",
)
def route_command(
    apartment: Annotated[
        Path | None,
        typer.Argument(
            help="Train on this apartment file first (nothing is saved) instead of reading the saved policy.",
            metavar="[APARTMENT]",
            show_default=False,
        ),
    ] = None,
    start: Annotated[
        str | None,
        typer.Option(
            "--from",
            metavar="ROOM",
            autocompletion=_complete_room,
            show_default="every room",
            help="The room to start from (case, spaces, '-' and '_' don't matter).",
        ),
    ] = None,
    policy_path: Annotated[Path, typer.Option("--policy", help="The policy file to read.")] = DEFAULT_POLICY,
    routes: RoutesOpt = Routes.AUTO,
    as_json: JsonOpt = False,
) -> None:
    """Print the greedy route from a room, read from the saved policy without retraining."""
    from dusty_cli import run
    from dusty_cli.learning.policy import PolicyNotFound
    from dusty_cli.text import render

    err = _console(stderr=True)
    try:
        report = run.route(policy_path=policy_path, apartment=apartment, start=start, all_routes=routes == Routes.ALL)
    except PolicyNotFound:
        raise DustyError(_missing_policy_hint(policy_path)) from None
    except run.UnknownRoom as error:
        raise UsageError(f"unknown room '{error.name}' for --from; {error.hint}") from None
    if report.trained_now is not None:
        render.print_warnings(err, report.trained_now)
    if report.stale:
        source = report.policy.source
        render.warn(err, f"the policy is stale: {source} changed since training; retrain with 'dusty train {source}'")
    if as_json:
        _print_json(render.route_report_json(report))
    else:
        render.print_route_report(_console(), report)


@_command(app, "show", "dusty show apartments/seven_rooms.yaml", "dusty show apartments/seven_rooms.yaml --json")
def show_command(
    apartment: Annotated[
        Path, typer.Argument(help="The apartment YAML file to check.", show_default=False, metavar="APARTMENT")
    ],
    as_json: Annotated[bool, typer.Option("--json", help="Print the same facts as JSON instead of text.")] = False,
) -> None:
    """Check APARTMENT and print what dusty understood: rooms, doors, the reward matrix R, warnings.

    Nothing is trained or saved. Run it while writing an apartment file.
    """
    from dusty_cli import run
    from dusty_cli.text import render

    report = run.show(apartment)
    if as_json:
        typer.echo(render.apartment_json_text(report.apartment))
    else:
        render.print_apartment(_console(), report)


@_command(app, "init", "dusty init", "dusty init apartments/my_flat.yaml")
def init_command(
    path: Annotated[
        Path, typer.Argument(help="Where to write the new apartment file.", metavar="[PATH]", show_default=False)
    ] = Path("apartment.yaml"),
) -> None:
    """Write a commented apartment file to start from (apartment.yaml by default); never overwrites a file."""
    from dusty_cli import run
    from dusty_cli.names import printable
    from dusty_cli.text import render

    report = run.init(path)
    typer.echo(
        printable(
            f"Wrote {report.path}: {render.plural(len(report.apartment.rooms), 'room')}, "
            f"{render.plural(len(report.apartment.doors), 'door')}. Check it with 'dusty show {report.path}'."
        )
    )


# ----------------------------------------------------------------------------
# dusty generate


generate_app = typer.Typer(
    name="generate",
    help="Write a generated apartment file: a grid, a building or a random floor plan.",
    no_args_is_help=True,
    rich_markup_mode=None,
)
app.add_typer(generate_app, name="generate")

GenSeed = Annotated[int, typer.Option("--seed", help="Seed that picks the dusty rooms (and a random plan's doors).")]
GenDusty = Annotated[
    int | None, typer.Option("--dusty", metavar="N", help="How many dusty rooms the seed picks.", show_default="1")
]
GenDustyRoom = Annotated[
    list[str] | None,
    typer.Option(
        "--dusty-room",
        metavar="NAME",
        help="A dusty room by name, instead of --dusty (repeat for more).",
        show_default=False,
    ),
]
GenName = Annotated[str | None, typer.Option("--name", help="The apartment's name.", show_default="describes the plan")]
GenOut = Annotated[
    Path | None,
    typer.Option("--out", help="Write the apartment file here (atomically).", show_default="print it"),
]


_PLAN_FLAGS = {
    "seed": "--seed",
    "width": "grid width W",
    "height": "grid height H",
    "floors": "--floors",
    "rooms_per_floor": "--rooms-per-floor",
    "rooms": "--rooms",
    "extra_doors": "--extra-doors",
    "dusty": "--dusty",
    "dusty_rooms": "--dusty-room",
    "name": "--name",
}
"""How the generators' arguments are called on the command line."""


@contextlib.contextmanager
def _plan_flags():
    """A generator's argument error, worded with the command line's flags."""
    from dusty_cli.run.generate import PlanError

    try:
        yield
    except PlanError as error:
        raise UsageError(error.worded(_PLAN_FLAGS)) from None


def _write_generated(plan, out: Path | None) -> None:
    """Print the plan's YAML, or write it to ``out`` and say so."""
    from dusty_cli.model.apartment import MAX_FILE_BYTES
    from dusty_cli.names import listing

    text = plan.to_yaml()
    size = len(text.encode("utf-8"))
    if size > MAX_FILE_BYTES:
        raise UsageError(
            f"the apartment file would be {size / 2**20:.1f} MiB, more than the {MAX_FILE_BYTES // 2**20} MiB "
            "dusty loads; ask for fewer rooms or doors"
        )
    if out is None:
        typer.echo(text, nl=False)
        return
    from dusty_cli.reading.files import write_atomic

    try:
        write_atomic(out, text)
    except OSError as error:
        raise DustyError(f"{out}: cannot write the apartment file ({error.strerror}); check the path") from None
    dust = listing([plan.rooms[d] for d in plan.dusty])
    from dusty_cli.names import printable

    typer.echo(printable(f"Wrote {out}: {len(plan.rooms)} rooms, {len(plan.doors)} doors, dust in {dust}."))


@_command(
    generate_app, "grid", "dusty generate grid 5 5 --out grid.yaml", "dusty generate grid 20 10 --dusty 3 --seed 7"
)
def generate_grid_command(
    width: Annotated[int, typer.Argument(metavar="W", help="Rooms per row, at least 1.", show_default=False)],
    height: Annotated[int, typer.Argument(metavar="H", help="Rows, at least 1.", show_default=False)],
    seed: GenSeed = 0,
    dusty: GenDusty = None,
    dusty_room: GenDustyRoom = None,
    name: GenName = None,
    out: GenOut = None,
) -> None:
    """A W x H grid of rooms r1c1 … rHcW, each with a door to its neighbours."""
    from dusty_cli.run.generate import grid_plan

    with _plan_flags():
        plan = grid_plan(width, height, seed=seed, dusty=dusty, dusty_rooms=dusty_room or (), name=name)
    _write_generated(plan, out)


@_command(
    generate_app,
    "building",
    "dusty generate building --floors 3 --rooms-per-floor 6 --out house.yaml",
    "dusty generate building --floors 10 --rooms-per-floor 20 --dusty 4",
)
def generate_building_command(
    floors: Annotated[int, typer.Option("--floors", help="Floors, at least 1.", show_default=False)],
    rooms_per_floor: Annotated[
        int, typer.Option("--rooms-per-floor", help="Rooms on each floor, at least 1.", show_default=False)
    ],
    seed: GenSeed = 0,
    dusty: GenDusty = None,
    dusty_room: GenDustyRoom = None,
    name: GenName = None,
    out: GenOut = None,
) -> None:
    """A building: on each floor a hallway with doors to the floor's rooms and to the stairs, which join the floors."""
    from dusty_cli.run.generate import building_plan

    with _plan_flags():
        plan = building_plan(floors, rooms_per_floor, seed=seed, dusty=dusty, dusty_rooms=dusty_room or (), name=name)
    _write_generated(plan, out)


@_command(
    generate_app,
    "random",
    "dusty generate random --rooms 40 --extra-doors 10 --out plan.yaml",
    "dusty generate random --rooms 200 --seed 3 --dusty 2",
)
def generate_random_command(
    rooms: Annotated[int, typer.Option("--rooms", help="Rooms, at least 1.", show_default=False)],
    extra_doors: Annotated[
        int, typer.Option("--extra-doors", help="Doors beyond the random tree that connects the rooms.")
    ] = 0,
    seed: GenSeed = 0,
    dusty: GenDusty = None,
    dusty_room: GenDustyRoom = None,
    name: GenName = None,
    out: GenOut = None,
) -> None:
    """A random connected floor plan: a random tree of doors between the rooms, plus extra random doors."""
    from dusty_cli.run.generate import random_plan

    with _plan_flags():
        plan = random_plan(rooms, extra_doors, seed=seed, dusty=dusty, dusty_rooms=dusty_room or (), name=name)
    _write_generated(plan, out)


# ----------------------------------------------------------------------------
# compare (the learners of issue 12 side by side)


def _learner_list(text: str) -> tuple[str, ...]:
    """``--learners q,sarsa``: each name once, each one a learner."""
    from dusty_cli.model.settings import LEARNERS

    names = tuple(name.strip() for name in text.split(",") if name.strip())
    if not names:
        raise UsageError(f"--learners names no learner; give some of {','.join(LEARNERS)}")
    for name in names:
        if name not in LEARNERS:
            raise UsageError(f"--learners names an unknown learner '{name}'; use some of {','.join(LEARNERS)}")
        if names.count(name) > 1:
            raise UsageError(f"--learners names '{name}' twice; name each learner once")
    return names


@_command(
    app,
    "compare",
    "dusty compare apartments/seven_rooms.yaml",
    "dusty compare apartments/seven_rooms.yaml --learners q,sarsa --seeds 20 --epsilon 0.2",
    "dusty compare apartments/five_rooms.yaml --until-converged --alpha-decay exponential --json",
)
@with_settings(*(name for name in TRAINING_SETTINGS if name != "learner"))
def compare_command(
    apartment: ApartmentArg,
    flags: dict[str, Any],
    learners: Annotated[
        str, typer.Option("--learners", metavar="NAMES", help="The learners to compare, separated by commas.")
    ] = "q,sarsa,expected-sarsa,double-q",
    seeds: Annotated[
        int,
        typer.Option(
            "--seeds",
            parser=_checked("seeds"),
            metavar="N",
            help="Runs per learner, on streams spawned from --seed (the same for every learner), at most 1,000,000.",
        ),
    ] = 10,
    kernel: KernelOpt = Kernel.AUTO,
    plot: Annotated[
        Path | None,
        typer.Option(
            "--plot",
            metavar="FILE.svg",
            show_default=False,
            help="Also draw each learner's median learning curve, side by side, as SVG.",
        ),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Train several learners on APARTMENT, each on the same N streams, and compare them in one table.

    Per learner: runs whose greedy route is optimal from every room, the final largest error against
    the table it converges to and against Q*, the episodes run and the mean return per episode.
    Saves nothing.
    """
    from dusty_cli import run
    from dusty_cli.text.compare import compare_json, print_compare
    from dusty_cli.text.render import print_warnings

    names = _learner_list(learners)
    _check_plot(plot, apartment)
    with _interruptible():
        report = run.compare_learners(apartment, flags, names, seeds, kernel=kernel, keep_curves=plot is not None)
    if plot is not None:
        from dusty_cli.drawing.chart import learners_svg

        _write_chart(
            plot,
            learners_svg(
                [(r.learner, r.curves or ()) for r in report.learners],
                f"{report.apartment.name}: {seeds} runs per learner",
            ),
        )
    print_warnings(_console(stderr=True), report.apartment)
    if as_json:
        _print_json(compare_json(report))
    else:
        print_compare(_console(), report)


# ----------------------------------------------------------------------------
# dusty draw


def _drawing_out(out: str | None, apartment: Path) -> tuple[Path | None, str]:
    """Where the drawing goes (None: stdout) and its format, from --out's suffix."""
    if out == "-":
        return None, "svg"
    if out is None:
        stem = apartment.name[: -len(".yaml")] if apartment.name.endswith(".yaml") else apartment.stem
        return Path(f"{stem or 'drawing'}.svg"), "svg"
    if not out.strip():
        raise UsageError("--out is empty; give a file name ending in .svg, .dot or .png, or - for SVG on stdout")
    suffix = Path(out).suffix.lower()
    if suffix not in (".svg", ".dot", ".png"):
        shown = f"'{suffix}'" if suffix else "no suffix"
        raise UsageError(
            f"--out {out}: {shown} is not a drawing format dusty writes; end the name with .svg, .dot or .png "
            "(or give - for SVG on stdout)"
        )
    return Path(out), suffix[1:]


@_command(
    app,
    "draw",
    "dusty draw apartments/seven_rooms.yaml",
    "dusty draw apartments/seven_rooms.yaml --exact --out seven.png",
    "dusty draw grid.yaml --policy runs/grid.json --out grid.dot",
)
def draw_command(
    apartment: ApartmentArg,
    out: Annotated[
        str | None,
        typer.Option(
            "--out",
            metavar="FILE",
            show_default="STEM.svg, STEM being APARTMENT's name without .yaml",
            help="The drawing: .svg, .dot (Graphviz) or .png (needs the png extra); - writes SVG to stdout.",
        ),
    ] = None,
    policy_path: Annotated[
        Path | None,
        typer.Option(
            "--policy",
            metavar="PATH",
            show_default=False,
            help=f"Draw this saved policy (it must be of APARTMENT). Default: {DEFAULT_POLICY} when it is.",
        ),
    ] = None,
    exact: Annotated[
        bool, typer.Option("--exact", help="Draw the exact solution's values (see 'dusty solve').")
    ] = False,
) -> None:
    """Draw APARTMENT: rooms shaded by their best value, doors, and the best move from each room as an arrow.

    The values come from the saved policy when it belongs to APARTMENT, else from the exact solution;
    a line on stderr says which. A grid plan (positions on whole-number cells, doors between
    neighbours) is drawn as a floor-plan heat map.
    """
    from dusty_cli import run
    from dusty_cli.learning.policy import PolicyNotFound
    from dusty_cli.text import render

    if exact and policy_path is not None:
        raise UsageError("give either --policy PATH or --exact, not both")
    target, fmt = _drawing_out(out, apartment)
    if fmt == "png":
        from dusty_cli.drawing.png import require

        require()
    try:
        report = run.draw(
            apartment, out=target, format=fmt, policy_path=policy_path, default_policy=DEFAULT_POLICY, exact=exact
        )
    except PolicyNotFound:
        raise DustyError(_missing_policy_hint(policy_path or DEFAULT_POLICY)) from None
    except run.PolicyOfAnotherApartment as error:
        source = error.apartment.source
        if error.rooms_differ:
            why = f"its rooms are not the rooms of {source} any more"
        else:
            why = f"it is the policy of {error.policy.apartment} ({error.policy.source}), not of {source}"
        train = f"dusty train {source}" + ("" if Path(error.path) == DEFAULT_POLICY else f" --out {error.path}")
        raise UsageError(
            f"{error.path}: {why}; train it with '{train}', or draw the exact values with --exact"
        ) from None
    err = _console(stderr=True)
    render.print_warnings(err, report.apartment)
    if report.stale:
        source = report.policy.source
        render.warn(err, f"the policy is stale: {source} changed since training; retrain with 'dusty train {source}'")
    where = "stdout" if report.out is None else report.out
    if report.policy_path is not None:
        origin = f"the saved policy {report.policy_path}"
    else:
        origin = "the exact solution" + (f" ({report.why_exact})" if report.why_exact != "asked for" else "")
    err.print(
        f"dusty draw: drew {report.apartment.source} with the values of {origin} to {where}",
        markup=False,
        soft_wrap=True,
    )
    if report.text is not None:
        typer.echo(report.text, nl=False)


def _check_plot(plot: Path | None, apartment: Path) -> None:
    """Refuse a --plot name that is not .svg, or that is the apartment file, before anything is trained."""
    if plot is None:
        return
    if plot.suffix.lower() != ".svg":
        raise UsageError(f"--plot {plot}: the learning curve is written as SVG; end the name with .svg")
    if plot.resolve() == apartment.resolve():
        raise UsageError(f"--plot {plot}: is the apartment file itself; choose another name for the chart")
    if plot.parent.exists() and not plot.parent.is_dir():
        raise DustyError(
            f"{plot}: cannot write the chart ({plot.parent} is a file, not a folder); choose another place with --plot"
        )


def _write_plot(plot: Path | None, apartment, curves) -> None:
    """Write the learning-curve chart of ``curves`` (one per run) to ``plot``, atomically."""
    if plot is None:
        return
    from dusty_cli.drawing.chart import curve_svg

    runs = f"{len(curves)} runs" if len(curves) > 1 else "learning curve"
    _write_chart(plot, curve_svg(curves, f"{apartment.name}: {runs}"))


def _write_chart(plot: Path, svg: str) -> None:
    from dusty_cli.reading.files import write_atomic

    try:
        write_atomic(plot, svg)
    except OSError as error:
        raise DustyError(
            f"{plot}: cannot write the chart ({error.strerror}); choose another place with --plot"
        ) from None


# ----------------------------------------------------------------------------
# dusty sweep

SCHEDULER_ENV = "DUSTY_SCHEDULER"


@_command(
    app,
    "sweep",
    "dusty sweep sweeps/calibrate.yaml",
    "dusty sweep sweeps/calibrate.yaml --jobs 2 --json",
    "dusty sweep sweeps/calibrate.yaml --check",
    "dusty sweep sweeps/calibrate.yaml --plot summary.svg",
    "dusty sweep sweeps/calibrate.yaml --scheduler tcp://scheduler:8786",
)
def sweep_command(
    sweep_file: Annotated[Path, typer.Argument(help="The sweep YAML file.", show_default=False, metavar="SWEEP")],
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            help="The results file (JSON Lines); runs already in it are skipped.",
            show_default="SWEEP's name with .results.jsonl, beside it",
        ),
    ] = None,
    jobs: Annotated[
        int | None,
        typer.Option(
            "--jobs", "-j", min=1, max=4096, metavar="N", help="Local processes to run on.", show_default="every core"
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            envvar=SCHEDULER_ENV,
            metavar="tcp://HOST:8786",
            show_default="run locally",
            help=f"Run on the Dask cluster of this scheduler (or set {SCHEDULER_ENV}); needs dusty[dask].",
        ),
    ] = None,
    kernel: KernelOpt = Kernel.AUTO,
    check: Annotated[
        bool, typer.Option("--check", help="Only check the sweep file and its apartments; run nothing.")
    ] = False,
    plot: Annotated[
        Path | None,
        typer.Option(
            "--plot",
            metavar="FILE.svg",
            show_default=False,
            help="Also draw the summary as an SVG chart: per combination, the runs' largest error.",
        ),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Train every apartment x settings combination x seed of a sweep file, on every core or a Dask cluster.

    Results stream to a JSON Lines file, one line per run, sorted by run key at the end; rerunning the
    command resumes where it stopped. A summary per settings combination is printed.
    """
    from dusty_cli import sweeps
    from dusty_cli.text import sweep as render_sweep

    if scheduler is not None and not scheduler.strip():
        scheduler = None
    sweeps.check_engine(jobs, scheduler)
    if plot is not None:
        if check:
            raise UsageError("--plot draws the results of a sweep, and --check runs none; leave one of them out")
        if plot.suffix.lower() != ".svg":
            raise UsageError(f"--plot {plot}: the summary chart is written as SVG; end the name with .svg")
        if plot.resolve() == sweep_file.resolve():
            raise UsageError(f"--plot {plot}: is the sweep file itself; choose another name for the chart")
    from dusty_cli.text.render import print_warnings

    err = _console(stderr=True)
    if check:
        report = sweeps.sweep(sweep_file, out=out, check=True)
        for place in report.plan.apartments:
            if place.warned is not None:
                print_warnings(err, place.warned)
        if as_json:
            _print_json(render_sweep.sweep_check_json(report))
        else:
            render_sweep.print_sweep_check(_console(), report)
        return
    from dusty_cli.text.progress import progress_bar, wanted

    try:
        with progress_bar(err, wanted(as_json, err.is_terminal, os.environ), label="sweep") as progress:
            report = sweeps.sweep(
                sweep_file, out=out, jobs=jobs, scheduler=scheduler, kernel=kernel, progress=progress, plot=plot
            )
    except KeyboardInterrupt:
        raise Interrupted(sweeps.resume_message("interrupted")) from None
    except _Signalled() as caught:  # SIGTERM and the like: the same, with exit code 128 + N
        stopped = Interrupted(sweeps.resume_message(f"stopped by {caught.name}"))
        stopped.exit_code = 128 + caught.signum
        raise stopped from None
    for place in report.plan.apartments:
        if place.warned is not None:
            print_warnings(err, place.warned)
    if plot is not None:
        from dusty_cli.reading.files import write_atomic

        try:
            write_atomic(plot, render_sweep.summary_svg(report))
        except OSError as error:
            raise DustyError(
                f"{plot}: cannot write the chart ({error.strerror}); choose another place with --plot"
            ) from None
        err.print(render_sweep.plot_line(report, str(plot)), soft_wrap=True)
    if as_json:
        _print_json(render_sweep.sweep_json(report))
    else:
        render_sweep.print_sweep(_console(), report)


def main() -> None:
    """Run the ``dusty`` command line (``dusty_cli.__main__`` calls it, catching Ctrl-C while importing)."""
    app()
