"""``dusty solve``: the exact Q-table and every optimal route."""

from typing import Any

import typer

from dusty_cli.cli.options import (
    ApartmentArg,
    CleanOpt,
    JsonOpt,
    Routes,
    RoutesOpt,
    clean_rule,
    command,
    with_settings,
)
from dusty_cli.cli.output import console, print_json


@with_settings("gamma")
def solve_command(
    apartment: ApartmentArg,
    flags: dict[str, Any],
    routes: RoutesOpt = Routes.AUTO,
    clean: CleanOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Compute the exact Q-table the trainer converges to, and every optimal route.

    Value iteration on Q*(s,a) = R(s,a) + γ·max Q*(a,·) until no value changes by more than 1e-12.
    """
    from dusty_cli.run import solving
    from dusty_cli.text import lines, render

    report = solving.solve(apartment, flags, clean=clean_rule(clean))
    lines.print_warnings(console(stderr=True), report.apartment)
    if as_json:
        print_json(render.solution_json(report, all_routes=routes == Routes.ALL))
    else:
        render.print_solution(console(), report)


def register(app: typer.Typer) -> None:
    command(
        app,
        "solve",
        "dusty solve apartments/seven_rooms.yaml",
        "dusty solve apartments/seven_rooms.yaml --gamma 0.8 --json",
    )(solve_command)
