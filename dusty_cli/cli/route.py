"""``dusty route``: greedy routes read from the saved policy (or from training first, saving nothing)."""

from pathlib import Path
from typing import Annotated

import typer

from dusty_cli.cli.options import (
    DEFAULT_POLICY,
    JsonOpt,
    Routes,
    RoutesOpt,
    as_typed,
    command,
    missing_policy_hint,
)
from dusty_cli.cli.output import console, print_json
from dusty_cli.errors import DustyError, UnknownRoom, UsageError

COMPLETION_BYTES = 64 * 2**20
"""Completion reads room names from the first 64 MiB of the policy file at most."""


def complete_room(ctx: typer.Context, incomplete: str) -> list[str]:
    """Room names of the saved policy (``--policy``, else the default) that start like ``incomplete``."""
    from dusty_cli.learning.policy_file import policy_field

    rooms = policy_field(Path(ctx.params.get("policy_path") or DEFAULT_POLICY), "rooms", limit=COMPLETION_BYTES)
    if not isinstance(rooms, list):
        return []
    typed = incomplete.casefold()
    return as_typed([room for room in rooms if isinstance(room, str) and room.casefold().startswith(typed)])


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
            autocompletion=complete_room,
            show_default="every room",
            help="The room to start from (case, spaces, '-' and '_' don't matter).",
        ),
    ] = None,
    policy_path: Annotated[Path, typer.Option("--policy", help="The policy file to read.")] = DEFAULT_POLICY,
    routes: RoutesOpt = Routes.AUTO,
    as_json: JsonOpt = False,
) -> None:
    """Print the greedy route from a room, read from the saved policy without retraining."""
    from dusty_cli.learning.policy_file import PolicyNotFound
    from dusty_cli.run import routing
    from dusty_cli.text import lines, messages, render

    err = console(stderr=True)
    try:
        report = routing.route(
            policy_path=policy_path, apartment=apartment, start=start, all_routes=routes == Routes.ALL
        )
    except PolicyNotFound:
        raise DustyError(missing_policy_hint(policy_path)) from None
    except UnknownRoom as error:
        raise UsageError(messages.unknown_start_text(error.name, error.hint)) from None
    if report.trained_now is not None:
        lines.print_warnings(err, report.trained_now)
    if report.stale:
        lines.warn(err, messages.stale_text(report.policy))
    if as_json:
        print_json(render.route_report_json(report))
    else:
        render.print_route_report(console(), report)


def register(app: typer.Typer) -> None:
    command(
        app,
        "route",
        "dusty route --from kitchen",
        "dusty route",
        "dusty route apartments/five_rooms.yaml --from bathroom --json",
    )(route_command)
