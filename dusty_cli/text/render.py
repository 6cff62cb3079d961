"""Everything dusty shows people: rich text for terminals, plain data for ``--json``.

Renderers read run reports (``dusty_cli.run``) and never redo a decision of the
trainer, the solver or the run layer. Nothing here creates a ``Console``: the
caller passes one in, so tests render at a fixed width without colour.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from rich.console import Console
from rich.style import Style
from rich.table import Table
from rich.text import Text

from dusty_cli.learning.by_name import next_by_name, q_by_name, route_names
from dusty_cli.learning.policy import DECIMALS, Policy, Route, summary_rooms
from dusty_cli.learning.solver import Convergence, exact_decimals
from dusty_cli.learning.tours import TourRoute
from dusty_cli.names import plural
from dusty_cli.run.limits import ROUTES_JSON_ROOMS
from dusty_cli.text import tours
from dusty_cli.text.lines import ARROW, BEST, NO_DOOR, Line, number, print_wrapped
from dusty_cli.text.summary import (
    advice_text,
    apartment_facts,
    curve_text,
    settings_text,
    trained_text,
    verdict_text,
)
from dusty_cli.text.tables import matrix_tables, print_matrix, shade
from dusty_cli.text.tours import tour_text

if TYPE_CHECKING:
    from dusty_cli.model.apartment import Apartment
    from dusty_cli.run import Advice, RouteReport, SeedsReport, SolveReport, TrainReport

TABLE_ROOMS = 30
"""Above this many rooms, ``train`` and ``solve`` print a summary instead of the full table and every route."""
LONG_ROUTE = 12
"""Routes of more rooms show their first and last few, with a count of the rest."""


def q_tables(console: Console, policy: Policy, title: str) -> tuple[list[Table], str | None]:
    """The normalized table: a row per room the robot is in, a column per room it moves into, best moves starred."""
    rows = [policy.row(room) for room in range(policy.n_rooms)]
    best = [set(policy.best_moves(room)) for room in range(policy.n_rooms)]

    def cell(room: int, other: int) -> Text:
        if other not in rows[room]:
            return Text(NO_DOOR + " ", style="dim")
        value = rows[room][other]
        style = shade(max(0.0, min(1.0, value)))
        starred = other in best[room]
        if starred:
            style += Style(bold=True)
        return Text(f"{value:.{DECIMALS}f}{BEST if starred else ' '}", style=style)

    return matrix_tables(console, title, policy.rooms, cell, DECIMALS + 3)


def legend() -> str:
    return f"{BEST} best move from that room   {NO_DOOR} no door   values are Q / max Q, {DECIMALS} decimals"


def route_text(policy: Policy, route: Route | TourRoute) -> str:
    """A route for people, e.g. 'kitchen → living room → bedroom → children's room (3 moves)'."""
    if isinstance(route, TourRoute):
        return tour_text(policy, route)
    names = [policy.rooms[i] for i in route.rooms]
    start = names[0]
    if route.outcome == "already there":
        return f"{start}: already there (dusty room)"
    if len(names) > LONG_ROUTE:
        hidden = len(names) - LONG_ROUTE + 2
        path = ARROW.join([*names[: LONG_ROUTE // 2 - 1], f"… {hidden} more …", *names[-(LONG_ROUTE // 2 - 1) :]])
    else:
        path = ARROW.join(names)
    notes = []
    shown_ties = route.ties[:3]
    last = route.rooms[-2] if len(route.rooms) > 1 else None
    for room, choices in shown_ties:
        alternatives = " or ".join(policy.rooms[i] for i in choices)
        if room == last and route.outcome == "dust":  # the last move: into dust, not via it
            notes.append(f"from {policy.rooms[room]} equally good: {alternatives}")
        elif room == route.rooms[0]:
            notes.append(f"via {alternatives}")
        else:
            notes.append(f"from {policy.rooms[room]} via {alternatives}")
    if len(route.ties) > len(shown_ties):
        notes.append(plural(len(route.ties) - len(shown_ties), "more tie"))
    if route.outcome == "dust":
        return f"{path} ({'; '.join([plural(route.moves, 'move'), *notes])})"
    if route.outcome == "loop":
        return f"{path}: loops back to {names[-1]} without reaching dust" + (f" ({'; '.join(notes)})" if notes else "")
    stuck = names[-1]
    return f"{path}: no path to dust from {stuck} (no learned move)" if len(names) > 1 else f"{start}: no path to dust"


def _mark(convergence: Convergence | None, room: int) -> str:
    if convergence is None:
        return ""
    if not convergence.reachable[room]:
        return "· "
    return "✓ " if convergence.optimal[room] else "✗ "


def print_routes(
    console: Console,
    policy: Policy,
    routes: Sequence[Route | TourRoute],
    title: str,
    convergence: Convergence | None = None,
) -> None:
    """One line per route; with ``convergence``, each starts with ✓ or ✗ (· where no dust can be reached)."""
    if convergence is not None:
        title += tours.MARKS if policy.tour is not None else " (✓ first move optimal, ✗ not, per the exact solution)"
    print_wrapped(console, title, "bold")
    for route in routes:
        print_wrapped(console, "  " + _mark(convergence, route.rooms[0]) + route_text(policy, route))


def print_training(console: Console, report: TrainReport) -> None:
    """The text output of ``dusty train``."""
    print_wrapped(console, settings_text(report.apartment, report.settings, report.window))
    print_wrapped(console, trained_text(report))
    console.print()
    convergence = report.convergence
    if report.exact is not None and not report.exact.converged:
        convergence = None  # no ✓/✗ against an exact solution that is not one
    titles = (
        ("Normalized Q (Q / max Q)", "Greedy routes")
        if report.policy.tour is None
        else (tours.table_title(exact=False), tours.ROUTES_TITLE)
    )
    _print_table_and_routes(console, report.apartment, report.policy, *titles, convergence)
    if report.exact is not None and not report.exact.converged:
        console.print()
        print_wrapped(
            console,
            f"Convergence: not judged; the exact solution did not converge within {report.exact.iterations} "
            "iterations (see 'dusty solve')",
            "bold",
        )
    elif report.convergence is not None:
        console.print()
        print_wrapped(
            console, f"Convergence: {verdict_text(report.convergence, report.policy.tour is not None)}", "bold"
        )
        if report.reference != "Q*":
            print_wrapped(
                console,
                f"The errors are measured against {report.reference}, the table {report.settings.learner} "
                "converges to; the routes are marked against Q*.",
            )
        if report.training.curve:
            print_wrapped(console, curve_text(report.training.curve))
    if report.advice is not None:
        print_wrapped(console, advice_text(report.advice))
    console.print()
    if report.saved_to is None:
        print_wrapped(console, "Nothing saved (--no-save).")
        return
    replaced = f" (it replaced the policy of {report.replaced})" if report.replaced else ""
    print_wrapped(
        console,
        f"Saved the policy to {report.saved_to}{replaced}; 'dusty route --from ROOM' reads it.",
    )


def _print_table_and_routes(
    console: Console,
    apartment: Apartment,
    policy: Policy,
    table_title: str,
    routes_title: str,
    convergence: Convergence | None = None,
) -> None:
    """The table, its legend and every route; above TABLE_ROOMS rooms a note and a few routes instead."""
    if policy.n_rooms > TABLE_ROOMS:
        print_wrapped(console, summary_note(policy))
        console.print()
        print_map(console, policy)
        sample = summary_rooms(policy.n_rooms)
        title = f"{routes_title} from {len(sample)} of {policy.n_rooms} rooms"
        print_routes(console, policy, [policy.route(room) for room in sample], title, convergence)
        return
    print_matrix(console, *q_tables(console, policy, table_title))
    print_wrapped(console, legend(), "dim")
    console.print()
    print_map(console, policy)
    print_routes(console, policy, policy.routes(), routes_title, convergence)


def print_map(console: Console, policy: Policy) -> None:
    """The map of a grid plan under the heading ``Map``, then a blank line; nothing for other plans."""
    from dusty_cli.text.textmap import map_lines

    lines = map_lines(policy, console.width, console.height - 2 if console.is_terminal else None)
    if not lines:
        return
    console.print(Line("Map", style="bold"))
    for line in lines:
        console.print(Line(line), soft_wrap=True)  # a row of the map: never wrapped
    console.print()


def summary_note(policy: Policy) -> str:
    return (
        f"{policy.n_rooms} rooms is more than {TABLE_ROOMS}: showing a summary instead of the table. "
        "'dusty route --from ROOM' gives any room's route; --json gives every value."
    )


def print_solution(console: Console, report: SolveReport) -> None:
    """The text output of ``dusty solve``: the exact table and every optimal route."""
    print_wrapped(console, f"{apartment_facts(report.apartment)} | gamma={number(report.settings.gamma)}")
    solution = report.solution
    if solution.converged:
        status = f"Exact solution by value iteration: converged in {solution.iterations} iterations."
    else:
        status = (
            f"Value iteration did NOT converge within {solution.iterations} iterations; "
            "the values below are its last sweep."
        )
    print_wrapped(console, status)
    console.print()
    _print_table_and_routes(
        console,
        report.apartment,
        report.policy,
        "Exact normalized Q* (Q* / max Q*)" if report.policy.tour is None else tours.table_title(exact=True),
        "Optimal routes (every equally good move is named)" if report.policy.tour is None else tours.SOLVED_TITLE,
    )


def print_seeds(console: Console, report: SeedsReport) -> None:
    """The text output of ``dusty train --seeds N``: how the runs agree."""
    count = report.count
    print_wrapped(console, settings_text(report.apartment, report.settings, report.window))
    low, middle, high = min_median_max(report.max_error)
    print_wrapped(
        console,
        f"{count} runs, streams from SeedSequence({report.settings.seed}).spawn({count}); nothing saved.",
    )
    every = "every room that can reach dust" if report.cannot_reach else "every room"
    print_wrapped(console, f"Optimal from {every} in {report.optimal_runs} of {count} runs.", "bold")
    print_wrapped(console, f"Largest error: min {low:.4f}, median {middle:.4f}, max {high:.4f}.")


def min_median_max(values: np.ndarray) -> tuple[float, float, float]:
    """Min, median and max of an array of numbers (the spread of a set of runs)."""
    import statistics  # only the summaries of several runs need it

    return float(values.min()), float(statistics.median(values.tolist())), float(values.max())


def print_route_report(console: Console, report: RouteReport) -> None:
    """The text output of ``dusty route``: one route, or every route under a heading naming the policy."""
    policy = report.policy
    if report.one:
        print_wrapped(console, route_text(policy, report.routes[0]))
        return
    title = f"Greedy {'routes' if policy.tour is None else 'tours'} in {policy.apartment}"
    if len(report.routes) < policy.n_rooms:
        title += (
            f", from {len(report.routes)} of {policy.n_rooms} rooms (--from ROOM for one, --routes all for every room)"
        )
    print_wrapped(console, policy_origin_text(report))
    console.print()
    print_map(console, policy)
    print_routes(console, policy, report.routes, title)


def policy_origin_text(report: RouteReport) -> str:
    """Which apartment the routes' policy belongs to, and how good it was when it was trained."""
    policy = report.policy
    if report.trained_now is not None:
        return f"Policy: trained just now on {policy.source} ({policy.episodes} episodes), not saved."
    quality = policy.quality
    how = ""
    if quality is not None:
        cannot = int(quality.get("cannot_reach", 0))
        reach = " that can reach dust" if cannot else ""
        how = (
            f"; optimal from {int(quality['optimal_rooms'])} of {plural(int(quality['rooms']), 'room')}{reach}, "
            f"largest error {float(quality['max_error']):.4f}"
        )
    return f"Policy: {policy.apartment} ({policy.source}), {policy.episodes} episodes{how}."


# ----------------------------------------------------------------------------
# --json


def routes_json(policy: Policy) -> dict[str, list[str]]:
    """Every room's greedy route as room names; a dusty room's is [room]."""
    rooms = policy.rooms
    return {rooms[start]: [rooms[i] for i in policy.path(start)[0]] for start in range(policy.n_rooms)}


def _values_json(
    apartment_name: str, policy: Policy, settings: dict[str, Any], all_routes: bool, **extra: Any
) -> dict[str, Any]:
    """The keys ``train --json`` and ``solve --json`` share, in their order; ``extra`` goes after ``settings``."""
    data = {
        "apartment": apartment_name,
        "rooms": list(policy.rooms),
        "dusty": [policy.rooms[i] for i in policy.dusty],
        "settings": settings,
        **extra,
        "q": q_by_name(policy),
        "next": next_by_name(policy),
    }
    if all_routes or policy.n_rooms <= ROUTES_JSON_ROOMS:
        data["routes"] = routes_json(policy)
    if policy.tour is not None:
        data["clean"] = "all"
        data["states"] = tours.state_values_json(policy)
        if "routes" in data:
            data["tours"] = [tours.tour_json(policy, policy.tour.route(room)) for room in range(policy.n_rooms)]
    return data


def advice_json(advice: Advice | None) -> dict[str, Any] | None:
    if advice is None:
        return None
    return {
        "episodes": advice.episodes,
        "max_steps": advice.max_steps,
        "reason": advice.reason,
        "text": advice_text(advice),
    }


def training_json(report: TrainReport, all_routes: bool = False) -> dict[str, Any]:
    """The object ``dusty train --json`` prints; ``routes`` only up to ROUTES_JSON_ROOMS rooms or with ``all_routes``."""
    policy = report.policy
    data = _values_json(policy.apartment, policy, report.settings.as_dict(), all_routes, steps=report.training.steps)
    if report.convergence is not None:
        data["convergence"] = report.convergence.as_dict()
        data["curve"] = [[episode, error] for episode, error in report.training.curve]
    data["advice"] = advice_json(report.advice)
    data["saved_to"] = report.saved_to
    return data


def solution_json(report: SolveReport, all_routes: bool = False) -> dict[str, Any]:
    """The object ``dusty solve --json`` prints: the keys of ``train --json`` that apply, and iterations."""
    policy = report.policy
    data = _values_json(policy.apartment, policy, {"gamma": report.settings.gamma}, all_routes)
    decimals = exact_decimals(report.settings.gamma)  # so that 0.9024999999982 reads as the closed form 0.9025
    data["q"] = {room: {to: round(value, decimals) for to, value in moves.items()} for room, moves in data["q"].items()}
    if "routes" in data:
        data["optimal_next"] = {
            policy.rooms[room]: [policy.rooms[i] for i in policy.best_moves(room)] for room in range(policy.n_rooms)
        }
    data["iterations"] = report.solution.iterations
    data["converged"] = report.solution.converged
    return data


def seeds_json(report: SeedsReport) -> dict[str, Any]:
    """The object ``dusty train --seeds N --json`` prints."""
    low, middle, high = min_median_max(report.max_error)
    return {
        "apartment": report.apartment.name,
        "rooms": list(report.apartment.rooms),
        "settings": report.settings.as_dict(),
        "seeds": {
            "spawned_from": report.settings.seed,
            "runs": report.count,
            "optimal_runs": report.optimal_runs,
            "max_error": {"min": low, "median": middle, "max": high},
            "per_run": [report.numbers(index) for index in range(report.count)],
        },
    }


def route_json(policy: Policy, route: Route | TourRoute) -> dict[str, Any]:
    """The object ``dusty route --json`` prints for one start room."""
    if isinstance(route, TourRoute):
        return tours.tour_json(policy, route)
    return {
        "from": policy.rooms[route.rooms[0]],
        "route": route_names(policy, route),
        "moves": route.moves,
        "outcome": route.outcome,
    }


def route_report_json(report: RouteReport) -> Any:
    """``dusty route --json``: one route's object with ``--from``, else a list of them."""
    found = [route_json(report.policy, route) for route in report.routes]
    return found[0] if report.one else found


def dumps(data: Any) -> str:
    """JSON text as every ``--json`` prints it: indented, names as written (not escaped to ASCII)."""
    from dusty_cli.reading.jsontext import json_text

    return json_text(data)
