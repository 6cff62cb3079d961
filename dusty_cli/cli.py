"""The ``dusty`` command line: parse, call, render, and turn errors into one-line messages.

Commands import their modules when they run, so ``dusty --help`` stays quick.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any, Optional

import typer
from typer.core import TyperGroup

from dusty_cli.errors import DustyError, UsageError

DEBUG_ENV = "DUSTY_DEBUG"


class _DustyGroup(TyperGroup):
    """Runs a command and reports every failure as one line on stderr, with exit codes 0, 1, 2, 130."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):  # noqa: ARG002
        args = list(sys.argv[1:] if args is None else args)
        debug = "--debug" in args or os.environ.get(DEBUG_ENV, "") not in ("", "0")
        try:
            code = super().main(
                args=args, prog_name=prog_name or "dusty", complete_var=complete_var, standalone_mode=False, **extra
            )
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
            _fail(
                f"dusty: internal error: {type(error).__name__}: {error}; this is a bug in dusty, "
                f"rerun with --debug (or {DEBUG_ENV}=1) to see the traceback",
                1,
            )
        sys.exit(code if isinstance(code, int) else 0)


def _fail(message: str, code: int) -> None:
    typer.echo(message, err=True)
    sys.exit(code)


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
    def callback(value):
        if value is None:
            return None
        from dusty_cli.errors import SettingsError
        from dusty_cli.settings import check_setting

        try:
            return check_setting(name, value)
        except SettingsError as error:
            raise typer.BadParameter(str(error)) from None

    return callback


def _console(stderr: bool = False):
    from rich.console import Console

    return Console(stderr=stderr, highlight=False)


def _print_json(data: Any) -> None:
    typer.echo(json.dumps(data, indent=2, ensure_ascii=False))


ALPHA = typer.Option(None, "--alpha", help="Learning rate α in (0, 1]. Default 0.8.", callback=_checked("alpha"))
GAMMA = typer.Option(None, "--gamma", help="Discount factor γ in [0, 1). Default 0.95.", callback=_checked("gamma"))
EPISODES = typer.Option(None, "--episodes", help="Episodes to train, at least 1. Default 1000.", callback=_checked("episodes"))
MAX_STEPS = typer.Option(
    None, "--max-steps", help="Moves per episode at most, at least 1. Default 100.", callback=_checked("max_steps")
)
SEED = typer.Option(None, "--seed", help="Seed of the random stream, an integer ≥ 0. Default 0.", callback=_checked("seed"))


def _train(apartment_path: Path, flags: dict[str, Any]):
    """Load the apartment and train; returns (apartment, policy)."""
    from dusty_cli.apartment import load_apartment
    from dusty_cli.policy import Policy
    from dusty_cli.settings import Settings
    from dusty_cli.trainer import train

    apartment = load_apartment(apartment_path)
    settings = Settings().with_overrides(dict(apartment.training)).with_overrides(flags)
    try:
        training = train(apartment.rewards, settings)
    except KeyboardInterrupt:
        raise Interrupted("training interrupted; no policy file was changed") from None
    return apartment, Policy.from_training(apartment, training, settings)


@app.command("train")
def train_command(
    apartment: Path = typer.Argument(..., help="The apartment YAML file.", show_default=False),
    alpha: Optional[float] = ALPHA,
    gamma: Optional[float] = GAMMA,
    episodes: Optional[int] = EPISODES,
    max_steps: Optional[int] = MAX_STEPS,
    seed: Optional[int] = SEED,
    out: Path = typer.Option(Path(".dusty/policy.json"), "--out", help="Where to save the trained policy."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON instead of text."),
) -> None:
    """Train Q-learning on APARTMENT, print the normalized Q-table and routes, and save the policy.

    Settings come from the flags, then the file's training section, then the article's defaults.
    """
    from dusty_cli.policy import save_policy
    from dusty_cli.render import print_training, print_warnings, training_json

    flags = {"alpha": alpha, "gamma": gamma, "episodes": episodes, "max_steps": max_steps, "seed": seed}
    apartment_data, policy = _train(apartment, flags)
    save_policy(policy, out)
    print_warnings(_console(stderr=True), apartment_data.source, apartment_data.warnings)
    if as_json:
        _print_json(training_json(policy))
    else:
        print_training(_console(), policy, len(apartment_data.doors), str(out))


def _missing_policy_hint(path: Path) -> str:
    examples = sorted(Path("apartments").glob("*.yaml")) or sorted(Path(".").glob("*.yaml"))
    apartment = str(examples[0]) if examples else "APARTMENT.yaml"
    out = "" if path == Path(".dusty/policy.json") else f" --out {path}"
    return f"{path}: no saved policy here; train one first with 'dusty train {apartment}{out}'"


@app.command("route")
def route_command(
    apartment: Optional[Path] = typer.Argument(
        None, help="Train on this apartment file first (nothing is saved) instead of reading the saved policy."
    ),
    start: Optional[str] = typer.Option(
        None, "--from", help="The room to start from (case, spaces, '-' and '_' don't matter). Default: every room."
    ),
    policy_path: Path = typer.Option(Path(".dusty/policy.json"), "--policy", help="The policy file to read."),
    as_json: bool = typer.Option(False, "--json", help="Print the route as JSON instead of text."),
) -> None:
    """Print the greedy route from a room, read from the saved policy without retraining."""
    from dusty_cli.names import find_room, suggestion
    from dusty_cli.policy import PolicyNotFound, load_policy
    from dusty_cli.render import print_routes, route_json, route_text, warn

    err = _console(stderr=True)
    if apartment is not None:
        _, policy = _train(apartment, {})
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
            _console().print(route_text(policy, route), highlight=False, markup=False, soft_wrap=True)
        return
    routes = policy.routes()
    if as_json:
        _print_json([route_json(policy, r) for r in routes])
    else:
        print_routes(_console(), policy, routes, title=f"Greedy routes in {policy.apartment}")


def main() -> None:
    """Entry point of the ``dusty`` console script."""
    app()
