"""The ``dusty`` command line: parse, call, render, and turn errors into one-line messages.

Commands import their modules when they run, so ``dusty --help`` stays quick.
"""

from __future__ import annotations

import contextlib
import errno
import os
import signal
import sys
from pathlib import Path
from typing import Any, Optional

import typer
from typer.core import TyperGroup

from dusty_cli.errors import DustyError, UsageError

DEBUG_ENV = "DUSTY_DEBUG"
DEFAULT_POLICY = Path(".dusty/policy.json")
"""Where ``train`` saves the policy and ``route`` reads it, relative to the current directory."""


class _DustyGroup(TyperGroup):
    """Runs a command and reports every failure as one line on stderr, with exit codes 0, 1, 2, 130
    (Ctrl-C) and 128 + N for the termination signal N (SIGTERM, SIGHUP, SIGQUIT)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):  # noqa: ARG002
        try:
            self._main(args, prog_name, complete_var, **extra)
        except KeyboardInterrupt:  # Ctrl-C before or after the command ran
            _fail("dusty: interrupted", 130)
        except _Signalled() as caught:
            _fail(f"dusty: stopped by {caught.name}; no file was changed", 128 + caught.signum)

    def _main(self, args, prog_name, complete_var, **extra):
        from dusty_cli.files import TERMINATING, raise_on_signal

        _check_streams()
        for signum in TERMINATING:  # a termination signal unwinds like Ctrl-C: temp files are removed
            with contextlib.suppress(ValueError, OSError):  # not the main thread
                signal.signal(signum, raise_on_signal)
        _no_click_file_checks(app)
        args = list(sys.argv[1:] if args is None else args)
        debug = "--debug" in args or os.environ.get(DEBUG_ENV, "") not in ("", "0")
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
                if debug:
                    raise
                _internal(error)
            _fail(f"dusty: error: cannot write the output ({_reason(error)}); nothing more was printed", 1)
        except typer.TyperException as error:  # typer's own (click's) errors: a wrong command line
            context = getattr(error, "ctx", None)
            where = context.command_path if context is not None else "dusty"
            if not error.format_message():  # 'dusty' alone: the help was shown
                sys.exit(error.exit_code)
            if error.exit_code == 2:
                _fail(f"{where}: error: {error.format_message()} (see '{where} --help')", 2)
            _fail(f"{where}: error: {error.format_message()}", error.exit_code)
        except typer.Abort:
            _fail("dusty: aborted", 1)
        except DustyError as error:
            _fail(f"dusty: error: {error}", error.exit_code)
        except Exception as error:  # the last resort: never a traceback unless asked for
            if debug:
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


def _Signalled():  # noqa: N802 - the exception class, imported when needed
    from dusty_cli.files import Signalled

    return Signalled


_OUTPUT_ERRORS = {errno.EPIPE, errno.ENOSPC, errno.EBADF, errno.EIO, errno.EDQUOT, errno.EFBIG}


def _output_failed(error: OSError) -> bool:
    """True when ``error`` came from writing to stdout (full, closed, a broken pipe), not from a file."""
    if isinstance(error, BrokenPipeError) or (error.errno in _OUTPUT_ERRORS and getattr(error, "filename", None) is None):
        # Nothing more can be written there; let the exit not try again (and complain) either.
        with contextlib.suppress(OSError, ValueError, AttributeError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return True
    return False


def _flush_stdout() -> None:
    if sys.stdout is not None:
        sys.stdout.flush()


def _reason(error: OSError) -> str:
    from dusty_cli.files import reason

    return "the reader closed the pipe" if isinstance(error, BrokenPipeError) else reason(error)


def _check_streams() -> None:
    """A closed stdout is an error, never a silent success; output the terminal cannot encode is
    printed with ASCII stand-ins ('->' for '→') instead of failing."""
    if sys.stdout is None:
        _fail("dusty: error: the standard output is closed; run dusty with its output going to a terminal, "
              "a file or a pipe", 1)  # fmt: skip
    for stream in (sys.stdout, sys.stderr):
        encoding = (getattr(stream, "encoding", None) or "ascii").lower().replace("_", "-")
        if stream is not None and encoding not in ("utf-8", "utf8") and hasattr(stream, "reconfigure"):
            with contextlib.suppress(Exception):
                stream.reconfigure(errors=_ascii_fallback())


def _ascii_fallback() -> str:
    """The name of a codec error handler that writes ASCII stand-ins for dusty's symbols, '?' for others."""
    import codecs

    stand_ins = {"→": "->", "←": "<-", "↑": "^", "↓": "v", "✓": "+", "✗": "x", "·": ".", "…": "...", "─": "-",
                 "│": "|", "α": "alpha", "γ": "gamma", "ε": "epsilon", "≥": ">=", "≤": "<=", "×": "x", "–": "-",
                 "—": "-", "’": "'", "▁": "_", "▂": "_", "▃": "-", "▄": "-", "▅": "=", "▆": "=", "▇": "#", "█": "#"}  # fmt: skip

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
                if isinstance(parameter.default, ParameterInfo):
                    parameter.default.readable = parameter.default.writable = False


class Interrupted(DustyError):
    """Ctrl-C stopped the command."""

    exit_code = 130


app = typer.Typer(
    cls=_DustyGroup,
    name="dusty",
    help="Calibrate the Dusty3000 vacuum robot: train tabular Q-learning on an apartment and read its routes.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


@app.callback()
def _options(
    debug: bool = typer.Option(False, "--debug", help=f"Show the full traceback of an internal error (or set {DEBUG_ENV}=1)."),
) -> None:
    """Calibrate the Dusty3000 vacuum robot: train tabular Q-learning on an apartment and read its routes."""


def _checked(name: str):
    """Check a flag with the setting's rule. As a ``parser`` it gets the text typed, so that
    '--seed 1.5' or '--alpha x' also get the message stating the valid range; as a
    ``callback`` it gets the value typer converted."""

    def callback(value):
        if value is None:
            return None
        from dusty_cli.errors import SettingsError
        from dusty_cli.settings import check_setting

        try:
            return check_setting(name, _as_number(value) if isinstance(value, str) else value)
        except SettingsError as error:
            raise typer.BadParameter(str(error)) from None

    return callback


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


def _console(stderr: bool = False):
    from rich.console import Console

    return Console(stderr=stderr, highlight=False)


PROGRESS_AFTER = 1.0
"""Seconds of training before a progress bar appears (on an interactive terminal only)."""


@contextlib.contextmanager
def _progress(enabled: bool):
    """Yield a factory of progress callbacks; a rich bar appears once training passes PROGRESS_AFTER
    seconds, only on an interactive terminal and never in CI or for --json."""
    console = _console(stderr=True)
    if not enabled or not console.is_terminal or os.environ.get("CI"):
        yield None
        return
    import time

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn("training"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                   console=console, transient=True)  # fmt: skip
    state: dict[str, Any] = {}

    def factory(total: int):
        started = time.monotonic()

        def report(done: int) -> None:
            if "task" not in state:
                if time.monotonic() - started < PROGRESS_AFTER:
                    return
                bar.start()
                state["task"] = bar.add_task("training", total=total)
            bar.update(state["task"], completed=done)

        return report

    try:
        yield factory
    finally:
        if "task" in state:
            bar.stop()


def _print_json(data: Any) -> None:
    import json

    typer.echo(json.dumps(data, indent=2, ensure_ascii=False))


ALPHA = typer.Option(None, "--alpha", help="Learning rate α in (0, 1]. Default 0.8.", parser=_checked("alpha"))
GAMMA = typer.Option(None, "--gamma", help="Discount factor γ in [0, 1). Default 0.95.", parser=_checked("gamma"))
EPISODES = typer.Option(None, "--episodes", help="Episodes to train, at least 1. Default 1000.", parser=_checked("episodes"))
MAX_STEPS = typer.Option(
    None, "--max-steps", help="Moves per episode at most, at least 1. Default 100.", parser=_checked("max_steps")
)
SEED = typer.Option(None, "--seed", help="Seed of the random stream, an integer ≥ 0. Default 0.", parser=_checked("seed"))
EPSILON = typer.Option(
    None, "--epsilon", help="Exploration rate ε in [0, 1]; 1 (default) is uniform random moves.", parser=_checked("epsilon")
)
EPSILON_DECAY = typer.Option(
    None, "--epsilon-decay", help="Decay ε per episode: none, linear or exponential.", parser=_checked("epsilon_decay")
)
EPSILON_MIN = typer.Option(
    None, "--epsilon-min", help="The floor ε decays to by the last episode. Default 0.05.", parser=_checked("epsilon_min")
)
ALPHA_DECAY = typer.Option(
    None, "--alpha-decay", help="Decay α per episode: none, linear or exponential.", parser=_checked("alpha_decay")
)
ALPHA_MIN = typer.Option(
    None, "--alpha-min", help="The floor α decays to by the last episode. Default 0.05.", parser=_checked("alpha_min")
)
UNTIL_CONVERGED = typer.Option(
    False, "--until-converged", help="Stop once the normalized table changes less than --tol over a check window."
)
TOL = typer.Option(None, "--tol", help="Early-stopping threshold in (0, 1). Default 0.0001.", parser=_checked("tol"))
CHECK_EVERY = typer.Option(
    None, "--check-every",
    help="Episodes per check window (and learning-curve point). Default: max(100, 10 x rooms) with "
    "--until-converged, else max(100, episodes / 100).",
    parser=_checked("check_every"),
)


def _routes_choice(value: str) -> str:
    if value not in ("auto", "all"):
        raise typer.BadParameter(f"routes must be auto or all, not {value!r}")
    return value


ROUTES = typer.Option(
    "auto", "--routes", callback=_routes_choice,
    help="auto: every route only up to 1000 rooms (a few above); all: every route at any size.",
)


def _kernel_choice(value: str) -> str:
    if value not in ("auto", "python", "compiled"):
        raise typer.BadParameter(f"kernel must be one of auto, python, compiled, not {value!r}")
    return value


def _settings(apartment, flags: dict[str, Any]):
    """The run's settings: flags over the file's training section over the defaults."""
    from dusty_cli.errors import ApartmentError, SettingsError
    from dusty_cli.settings import Settings

    try:
        from_file = Settings().with_overrides(dict(apartment.training))
    except SettingsError as error:
        raise ApartmentError(f"{apartment.source}: in 'training': {error}") from None
    try:
        return from_file.with_overrides(flags)
    except SettingsError as error:
        raise UsageError(str(error)) from None


@contextlib.contextmanager
def _interruptible():
    """Ctrl-C while training becomes a short message and exit code 130; nothing has been saved yet."""
    try:
        yield
    except KeyboardInterrupt:
        raise Interrupted("training interrupted; no policy file was changed") from None


def _prepare(apartment_path: Path, flags: dict[str, Any]):
    """Load the apartment and settle its settings; returns (apartment, settings)."""
    from dusty_cli.apartment import load_apartment

    apartment = load_apartment(apartment_path)
    return apartment, _settings(apartment, flags)


def _train(apartment_path: Path, flags: dict[str, Any], kernel: str = "auto", progress=None, report: bool = True):
    """Load the apartment, train it and, with ``report``, compare with the exact solution.

    Returns (apartment, policy, training, convergence); convergence is None without ``report``.
    """
    from dusty_cli.policy import Policy
    from dusty_cli.solver import compare, normalize, solve
    from dusty_cli.trainer import train

    apartment, settings = _prepare(apartment_path, flags)
    exact = solve(apartment.rewards, settings.gamma).q if report else None
    with _interruptible():
        training = train(
            apartment.rewards, settings, reference=normalize(exact) if report else None, kernel=kernel,
            progress=progress(settings.episodes) if progress else None,
        )  # fmt: skip
    convergence = compare(apartment.rewards, training.q, exact, training.episodes) if report else None
    return apartment, Policy.from_training(apartment, training, settings), training, convergence


def _train_seeds(apartment_path: Path, flags: dict[str, Any], count: int, kernel: str = "auto"):
    """Train ``count`` runs on streams spawned from the seed; returns (apartment, settings, convergences)."""
    import numpy as np

    from dusty_cli.solver import compare, normalize, solve
    from dusty_cli.trainer import train

    apartment, settings = _prepare(apartment_path, flags)
    exact = solve(apartment.rewards, settings.gamma).q
    reference = normalize(exact)
    runs = []
    with _interruptible():
        for child in np.random.SeedSequence(settings.seed).spawn(count):
            training = train(apartment.rewards, settings, reference=reference, seed=child, kernel=kernel)
            runs.append(compare(apartment.rewards, training.q, exact, training.episodes))
    return apartment, settings, runs


@app.command("train")
def train_command(
    apartment: Path = typer.Argument(..., help="The apartment YAML file.", show_default=False),
    alpha: Optional[float] = ALPHA,
    gamma: Optional[float] = GAMMA,
    episodes: Optional[int] = EPISODES,
    max_steps: Optional[int] = MAX_STEPS,
    seed: Optional[int] = SEED,
    epsilon: Optional[float] = EPSILON,
    epsilon_decay: Optional[str] = EPSILON_DECAY,
    epsilon_min: Optional[float] = EPSILON_MIN,
    alpha_decay: Optional[str] = ALPHA_DECAY,
    alpha_min: Optional[float] = ALPHA_MIN,
    until_converged: bool = UNTIL_CONVERGED,
    tol: Optional[float] = TOL,
    check_every: Optional[int] = CHECK_EVERY,
    seeds: Optional[int] = typer.Option(
        None, "--seeds", parser=_checked("seeds"),
        help="Train N independent runs (streams spawned from --seed), at most 1,000,000, and compare them; saves nothing.",
    ),
    kernel: str = typer.Option(
        "auto", "--kernel", help="Training loop: python, compiled (needs dusty[fast]) or auto. Results are identical.",
        callback=_kernel_choice,
    ),
    routes: str = ROUTES,
    out: Path = typer.Option(DEFAULT_POLICY, "--out", help="Where to save the trained policy."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON instead of text."),
) -> None:
    """Train Q-learning on APARTMENT, print the normalized Q-table and routes, and save the policy.

    Settings come from the flags, then the file's training section, then the article's defaults.
    The result is compared with the exact solution (see 'dusty solve').
    """
    import numpy as np

    from dusty_cli.policy import Policy, save_policy
    from dusty_cli.render import print_seeds, print_training, print_warnings, seeds_json, training_json

    flags = {
        "alpha": alpha, "gamma": gamma, "episodes": episodes, "max_steps": max_steps, "seed": seed,
        "epsilon": epsilon, "epsilon_decay": epsilon_decay, "epsilon_min": epsilon_min,
        "alpha_decay": alpha_decay, "alpha_min": alpha_min, "until_converged": True if until_converged else None,
        "tol": tol, "check_every": check_every,
    }  # fmt: skip
    if seeds is not None:
        apartment_data, settings, runs = _train_seeds(apartment, flags, seeds, kernel)
        print_warnings(_console(stderr=True), apartment_data.source, apartment_data.warnings)
        summary = Policy.from_values(apartment_data, np.zeros(apartment_data.rewards.n_moves), settings)
        if as_json:
            _print_json(seeds_json(summary, runs, settings.seed))
        else:
            print_seeds(_console(), summary, len(apartment_data.doors), runs, settings.seed)
        return
    with _progress(enabled=not as_json) as progress:
        apartment_data, policy, training, convergence = _train(apartment, flags, kernel, progress)
    save_policy(policy, out)
    print_warnings(_console(stderr=True), apartment_data.source, apartment_data.warnings)
    if as_json:
        _print_json(training_json(policy, convergence, training.curve, all_routes=routes == "all"))
    else:
        print_training(
            _console(), policy, len(apartment_data.doors), str(out), convergence, training.curve, training.stopped_early
        )


@app.command("solve")
def solve_command(
    apartment: Path = typer.Argument(..., help="The apartment YAML file.", show_default=False),
    gamma: Optional[float] = GAMMA,
    routes: str = ROUTES,
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON instead of text."),
) -> None:
    """Compute the exact Q-table the trainer converges to, and every optimal route.

    Value iteration on Q*(s,a) = R(s,a) + γ·max Q*(a,·) until no value changes by more than 1e-12.
    """
    from dusty_cli.apartment import load_apartment
    from dusty_cli.policy import Policy
    from dusty_cli.render import print_solution, print_warnings, solution_json
    from dusty_cli.solver import OPTIMAL_TOLERANCE, solve

    apartment_data = load_apartment(apartment)
    settings = _settings(apartment_data, {"gamma": gamma})
    solution = solve(apartment_data.rewards, settings.gamma)
    exact = Policy.from_values(apartment_data, solution.q, settings, tie_tolerance=OPTIMAL_TOLERANCE)
    print_warnings(_console(stderr=True), apartment_data.source, apartment_data.warnings)
    if as_json:
        _print_json(solution_json(exact, solution, all_routes=routes == "all"))
    else:
        print_solution(_console(), exact, len(apartment_data.doors), solution)


def _missing_policy_hint(path: Path) -> str:
    examples = sorted(Path("apartments").glob("*.yaml")) or sorted(Path(".").glob("*.yaml"))
    apartment = str(examples[0]) if examples else "APARTMENT.yaml"
    out = "" if path == DEFAULT_POLICY else f" --out {path}"
    return f"{path}: no saved policy here; train one first with 'dusty train {apartment}{out}'"


@app.command("route")
def route_command(
    apartment: Optional[Path] = typer.Argument(
        None, help="Train on this apartment file first (nothing is saved) instead of reading the saved policy."
    ),
    start: Optional[str] = typer.Option(
        None, "--from", help="The room to start from (case, spaces, '-' and '_' don't matter). Default: every room."
    ),
    policy_path: Path = typer.Option(DEFAULT_POLICY, "--policy", help="The policy file to read."),
    routes: str = ROUTES,
    as_json: bool = typer.Option(False, "--json", help="Print the route as JSON instead of text."),
) -> None:
    """Print the greedy route from a room, read from the saved policy without retraining."""
    from dusty_cli.names import find_room, suggestion
    from dusty_cli.policy import PolicyNotFound, load_policy
    from dusty_cli.render import (
        ROUTES_JSON_ROOMS,
        print_routes,
        print_warnings,
        route_json,
        route_text,
        summary_rooms,
        warn,
    )

    err = _console(stderr=True)
    if apartment is not None:
        trained_on, policy = _train(apartment, {}, report=False)[:2]  # routes only: no exact solution needed
        print_warnings(err, trained_on.source, trained_on.warnings)
    else:
        try:
            policy = load_policy(policy_path)
        except PolicyNotFound:
            raise DustyError(_missing_policy_hint(policy_path)) from None
        if policy.is_stale():
            warn(
                err,
                f"the policy is stale: {policy.source} changed since training; "
                f"retrain with 'dusty train {policy.source}'",
            )
    if start is not None:
        index = find_room(policy.rooms, start)
        if index is None:
            raise UsageError(f"unknown room '{start}' for --from; {suggestion(start, policy.rooms)}")
        route = policy.route(index)
        if as_json:
            _print_json(route_json(policy, route))
        else:
            _console().print(route_text(policy, route), highlight=False, markup=False, emoji=False, soft_wrap=True)
        return
    title = f"Greedy routes in {policy.apartment}"
    starts = range(policy.n_rooms)
    if routes != "all" and policy.n_rooms > ROUTES_JSON_ROOMS:
        starts = summary_rooms(policy.n_rooms)
        title += f", from {len(starts)} of {policy.n_rooms} rooms (--from ROOM for one, --routes all for every room)"
    found = [policy.route(room) for room in starts]
    if as_json:
        _print_json([route_json(policy, r) for r in found])
    else:
        print_routes(_console(), policy, found, title=title)


generate_app = typer.Typer(
    name="generate",
    help="Write a generated apartment file: a grid, a building or a random floor plan.",
    no_args_is_help=True,
)
app.add_typer(generate_app, name="generate")

GEN_SEED = typer.Option(0, "--seed", help="Seed that picks the dusty rooms (and a random plan's doors), ≥ 0.")
GEN_DUSTY = typer.Option(None, "--dusty", help="How many dusty rooms the seed picks. Default 1.", show_default=False)
GEN_DUSTY_ROOM = typer.Option(
    None, "--dusty-room", metavar="NAME", help="A dusty room by name, instead of --dusty (repeat for more).",
    show_default=False,
)
GEN_NAME = typer.Option(None, "--name", help="The apartment's name. Default: describes the plan.", show_default=False)
GEN_OUT = typer.Option(
    None, "--out", help="Write the apartment file here (atomically). Default: print it.", show_default=False
)


def _write_generated(plan, out: Optional[Path]) -> None:
    """Print the plan's YAML, or write it to ``out`` and say so."""
    from dusty_cli.apartment import MAX_FILE_BYTES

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
    from dusty_cli.files import write_atomic

    try:
        write_atomic(out, text)
    except OSError as error:
        raise DustyError(f"{out}: cannot write the apartment file ({error.strerror}); check the path") from None
    dust = ", ".join(plan.rooms[d] for d in plan.dusty[:3])
    if len(plan.dusty) > 3:
        dust += f" and {len(plan.dusty) - 3} more"
    typer.echo(f"Wrote {out}: {len(plan.rooms)} rooms, {len(plan.doors)} doors, dust in {dust}.")


@generate_app.command("grid")
def generate_grid_command(
    width: int = typer.Argument(..., metavar="W", help="Rooms per row, at least 1.", show_default=False),
    height: int = typer.Argument(..., metavar="H", help="Rows, at least 1.", show_default=False),
    seed: int = GEN_SEED,
    dusty: Optional[int] = GEN_DUSTY,
    dusty_room: Optional[list[str]] = GEN_DUSTY_ROOM,
    name: Optional[str] = GEN_NAME,
    out: Optional[Path] = GEN_OUT,
) -> None:
    """A W x H grid of rooms r1c1 … rHcW, each with a door to its neighbours."""
    from dusty_cli.generate import grid_plan

    plan = grid_plan(width, height, seed=seed, dusty=dusty, dusty_rooms=dusty_room or (), name=name)
    _write_generated(plan, out)


@generate_app.command("building")
def generate_building_command(
    floors: int = typer.Option(..., "--floors", help="Floors, at least 1.", show_default=False),
    rooms_per_floor: int = typer.Option(
        ..., "--rooms-per-floor", help="Rooms on each floor, at least 1.", show_default=False
    ),
    seed: int = GEN_SEED,
    dusty: Optional[int] = GEN_DUSTY,
    dusty_room: Optional[list[str]] = GEN_DUSTY_ROOM,
    name: Optional[str] = GEN_NAME,
    out: Optional[Path] = GEN_OUT,
) -> None:
    """A building: on each floor a hallway with doors to the floor's rooms and to the stairs, which join the floors."""
    from dusty_cli.generate import building_plan

    plan = building_plan(floors, rooms_per_floor, seed=seed, dusty=dusty, dusty_rooms=dusty_room or (), name=name)
    _write_generated(plan, out)


@generate_app.command("random")
def generate_random_command(
    rooms: int = typer.Option(..., "--rooms", help="Rooms, at least 1.", show_default=False),
    extra_doors: int = typer.Option(0, "--extra-doors", help="Doors beyond the random tree that connects the rooms."),
    seed: int = GEN_SEED,
    dusty: Optional[int] = GEN_DUSTY,
    dusty_room: Optional[list[str]] = GEN_DUSTY_ROOM,
    name: Optional[str] = GEN_NAME,
    out: Optional[Path] = GEN_OUT,
) -> None:
    """A random connected floor plan: a random tree of doors between the rooms, plus extra random doors."""
    from dusty_cli.generate import random_plan

    plan = random_plan(rooms, extra_doors, seed=seed, dusty=dusty, dusty_rooms=dusty_room or (), name=name)
    _write_generated(plan, out)


@app.command("show")
def show_command(
    apartment: Path = typer.Argument(..., help="The apartment YAML file to check.", show_default=False),
    as_json: bool = typer.Option(False, "--json", help="Print the same facts as JSON instead of text."),
) -> None:
    """Check APARTMENT and print what dusty understood: rooms, doors, the reward matrix R, warnings.

    Nothing is trained or saved. Run it while writing an apartment file.
    """
    from dusty_cli.apartment import load_apartment
    from dusty_cli.render import apartment_json_text, print_apartment

    checked = load_apartment(apartment)
    if as_json:
        typer.echo(apartment_json_text(checked))
    else:
        print_apartment(_console(), checked)


def main() -> None:
    """Entry point of the ``dusty`` console script."""
    app()
