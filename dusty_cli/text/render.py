"""Everything dusty shows people: rich text for terminals, plain data for ``--json``.

Renderers read run reports (``dusty_cli.run``) and never redo a decision of the
trainer, the solver or the run layer. Nothing here creates a ``Console``: the
caller passes one in, so tests render at a fixed width without colour.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from rich.console import Console
from rich.style import Style
from rich.table import Table
from rich.text import Text

from dusty_cli.learning.policy import DECIMALS, Policy, Route, summary_rooms
from dusty_cli.learning.solver import Convergence
from dusty_cli.names import listing
from dusty_cli.reading.jsontext import json_text
from dusty_cli.text.lines import ARROW, BEST, NO_DOOR, Line, number, plural
from dusty_cli.text.tables import matrix_tables, print_matrix, shade

if TYPE_CHECKING:
    from dusty_cli.model.apartment import Apartment
    from dusty_cli.model.settings import Settings
    from dusty_cli.run import Advice, RouteReport, SeedsReport, SolveReport, TrainReport

TABLE_ROOMS = 30
"""Above this many rooms, ``train`` and ``solve`` print a summary instead of the full table and every route."""
ROUTES_JSON_ROOMS = 1000
"""Above this many rooms, ``--json`` leaves out the full routes (``--routes all`` puts them back)."""
LONG_ROUTE = 12
"""Routes of more rooms show their first and last few, with a count of the rest."""


def _schedule_text(name: str, start: float, decay: str, floor: float) -> str:
    return f"{name}={number(start)}" if decay == "none" else f"{name}={number(start)}→{number(floor)} {decay}"


def _dust_text(apartment: Apartment) -> str:
    return listing([apartment.rooms[i] for i in apartment.dusty])


def settings_text(apartment: Apartment, settings: Settings, window: int | None = None) -> str:
    """One line: the apartment and the settings of the run (``window``: the check window of early stopping)."""
    s = settings
    parts = [
        _schedule_text("alpha", s.alpha, s.alpha_decay, s.alpha_min),
        f"gamma={number(s.gamma)}",
        f"episodes={s.episodes}",
        f"max_steps={s.max_steps}",
        f"seed={s.seed}",
        _schedule_text("epsilon", s.epsilon, s.epsilon_decay, s.epsilon_min),
    ]
    if s.until_converged:
        parts.append(f"until converged (tol={number(s.tol)}, check every {window})")
    if s.learner != "q":
        parts.append(f"learner={s.learner}")
    if apartment.slip:
        parts.append(slip_text(apartment.slip))
    return f"{_apartment_facts(apartment)} | " + " ".join(parts)


def slip_text(slip: float | tuple[float, ...], joiner: str = "=") -> str:
    """'slip=0.2', or 'slip=up to 0.3 in 2 rooms' for a per-room slip (nothing to say when no room slips)."""
    if isinstance(slip, tuple):
        slippery = [p for p in slip if p > 0]
        return f"slip{joiner}up to {number(max(slippery))} in {plural(len(slippery), 'room')}" if slippery else ""
    return f"slip{joiner}{number(slip)}" if slip else ""


def _apartment_facts(apartment: Apartment) -> str:
    return (
        f"{apartment.name}: {plural(len(apartment.rooms), 'room')}, {plural(len(apartment.doors), 'door')}, "
        f"dust in {_dust_text(apartment)}"
    )


def trained_text(report: TrainReport) -> str:
    """How much training ran, and why it stopped."""
    s, training = report.settings, report.training
    text = f"Trained {training.steps} moves in {training.episodes} episodes"
    if training.stopped_early:
        return (
            f"{text}: stopped early, the table changed by less than {number(s.tol)} over the last "
            f"{report.window} episodes (cap {s.episodes})."
        )
    if s.until_converged:
        return f"{text}: reached the cap before the table settled (tol {number(s.tol)})."
    return text + "."


SPARKS = "▁▂▃▄▅▆▇█"


def sparkline(values: list[float], width: int = 60) -> str:
    """Errors as bars on a log scale, at most ``width`` of them (evenly sampled)."""
    if not values:
        return ""
    if len(values) > width:
        picks = [round(i * (len(values) - 1) / (width - 1)) for i in range(width)]
        values = [values[i] for i in picks]
    floor = 1e-12
    logs = [math.log10(max(v, floor)) for v in values]
    low, high = min(logs), max(logs)
    if high - low < 1e-9:
        return SPARKS[-1 if values[0] > floor else 0] * len(values)
    return "".join(SPARKS[round((x - low) / (high - low) * (len(SPARKS) - 1))] for x in logs)


def curve_text(curve: tuple[tuple[int, float], ...]) -> str:
    """The learning curve on one line: bars of the largest error, then its first and last values.

    One point is no curve: it is said in words.
    """
    if not curve:
        return ""
    (first_episode, first), (last_episode, last) = curve[0], curve[-1]
    if len(curve) == 1:
        return f"Learning curve: one check, after {first_episode} episodes: largest error vs exact {first:.4f}"
    return (
        f"Learning curve (largest error vs exact, log scale, episodes {first_episode}–{last_episode}): "
        f"{sparkline([e for _, e in curve])} {first:.4f} → {last:.4f}"
    )


def verdict_text(convergence: Convergence) -> str:
    """'greedy route optimal from 7 of 7 rooms; largest error 0.0001', counting apart rooms that cannot reach dust."""
    counted = f"{convergence.optimal_rooms} of {plural(convergence.reaching_rooms, 'room')}"
    if convergence.cannot_reach:
        counted += f" that can reach dust; {convergence.cannot_reach} cannot"
    return f"greedy route optimal from {counted}; largest error {convergence.max_error:.4f}"


def advice_text(advice: Advice) -> str:
    """The advice line, naming the flags to try."""
    why = (
        "The table had not settled when the episode cap was reached"
        if advice.reason == "cap reached"
        else "Not every room's greedy move is optimal yet"
    )
    if advice.alpha_decay:
        return (
            f"Advice: {why}; try --episodes {advice.episodes} --max-steps {advice.max_steps} --alpha-decay "
            "exponential (on a slippery floor a constant alpha keeps the table moving for ever)."
        )
    return f"Advice: {why}; try --episodes {advice.episodes} --max-steps {advice.max_steps}."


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


def route_text(policy: Policy, route: Route) -> str:
    """A route for people, e.g. 'kitchen → living room → bedroom → children's room (3 moves)'."""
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
    console: Console, policy: Policy, routes: Sequence[Route], title: str, convergence: Convergence | None = None
) -> None:
    """One line per route; with ``convergence``, each starts with ✓ or ✗ (· where no dust can be reached)."""
    if convergence is not None:
        title += " (✓ first move optimal, ✗ not, per the exact solution)"
    console.print(Line(title, style="bold"), soft_wrap=True)
    for route in routes:
        console.print(Line("  " + _mark(convergence, route.rooms[0]) + route_text(policy, route)), soft_wrap=True)


def print_training(console: Console, report: TrainReport) -> None:
    """The text output of ``dusty train``."""
    console.print(Line(settings_text(report.apartment, report.settings, report.window)), soft_wrap=True)
    console.print(Line(trained_text(report)), soft_wrap=True)
    console.print()
    convergence = report.convergence
    if report.exact is not None and not report.exact.converged:
        convergence = None  # no ✓/✗ against an exact solution that is not one
    _print_table_and_routes(
        console, report.apartment, report.policy, "Normalized Q (Q / max Q)", "Greedy routes", convergence
    )
    if report.exact is not None and not report.exact.converged:
        console.print()
        console.print(
            Line(
                f"Convergence: not judged; the exact solution did not converge within {report.exact.iterations} "
                "iterations (see 'dusty solve')",
                style="bold",
            ),
            soft_wrap=True,
        )
    elif report.convergence is not None:
        console.print()
        console.print(Line(f"Convergence: {verdict_text(report.convergence)}", style="bold"), soft_wrap=True)
        if report.reference != "Q*":
            console.print(
                Line(
                    f"The errors are measured against {report.reference}, the table {report.settings.learner} "
                    "converges to; the routes are marked against Q*."
                ),
                soft_wrap=True,
            )
        if report.training.curve:
            console.print(Line(curve_text(report.training.curve)), soft_wrap=True)
    if report.advice is not None:
        console.print(Line(advice_text(report.advice)), soft_wrap=True)
    console.print()
    if report.saved_to is None:
        console.print(Line("Nothing saved (--no-save)."), soft_wrap=True)
        return
    replaced = f" (it replaced the policy of {report.replaced})" if report.replaced else ""
    console.print(
        Line(f"Saved the policy to {report.saved_to}{replaced}; 'dusty route --from ROOM' reads it."), soft_wrap=True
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
        console.print(Line(summary_note(policy)), soft_wrap=True)
        console.print()
        print_map(console, policy)
        sample = summary_rooms(policy.n_rooms)
        title = f"{routes_title} from {len(sample)} of {policy.n_rooms} rooms"
        print_routes(console, policy, [policy.route(room) for room in sample], title, convergence)
        return
    print_matrix(console, *q_tables(console, policy, table_title))
    console.print(Line(legend(), style="dim"))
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
        console.print(Line(line), soft_wrap=True)
    console.print()


def summary_note(policy: Policy) -> str:
    return (
        f"{policy.n_rooms} rooms is more than {TABLE_ROOMS}: showing a summary instead of the table. "
        "'dusty route --from ROOM' gives any room's route; --json gives every value."
    )


def print_solution(console: Console, report: SolveReport) -> None:
    """The text output of ``dusty solve``: the exact table and every optimal route."""
    console.print(Line(f"{_apartment_facts(report.apartment)} | gamma={number(report.settings.gamma)}"), soft_wrap=True)
    solution = report.solution
    if solution.converged:
        status = f"Exact solution by value iteration: converged in {solution.iterations} iterations."
    else:
        status = (
            f"Value iteration did NOT converge within {solution.iterations} iterations; "
            "the values below are its last sweep."
        )
    console.print(Line(status), soft_wrap=True)
    console.print()
    _print_table_and_routes(
        console,
        report.apartment,
        report.policy,
        "Exact normalized Q* (Q* / max Q*)",
        "Optimal routes (every equally good move is named)",
    )


def print_seeds(console: Console, report: SeedsReport) -> None:
    """The text output of ``dusty train --seeds N``: how the runs agree."""
    count = report.count
    console.print(Line(settings_text(report.apartment, report.settings)), soft_wrap=True)
    low, middle, high = min_median_max(report.max_error)
    console.print(
        Line(f"{count} runs, streams from SeedSequence({report.settings.seed}).spawn({count}); nothing saved."),
        soft_wrap=True,
    )
    every = "every room that can reach dust" if report.cannot_reach else "every room"
    console.print(Line(f"Optimal from {every} in {report.optimal_runs} of {count} runs.", style="bold"), soft_wrap=True)
    console.print(Line(f"Largest error: min {low:.4f}, median {middle:.4f}, max {high:.4f}."), soft_wrap=True)


def min_median_max(values) -> tuple[float, float, float]:
    """Min, median and max of an array of numbers (the spread of a set of runs)."""
    return float(values.min()), float(statistics.median(values.tolist())), float(values.max())


def print_route_report(console: Console, report: RouteReport) -> None:
    """The text output of ``dusty route``: one route, or every route under a heading naming the policy."""
    policy = report.policy
    if report.one:
        console.print(Line(route_text(policy, report.routes[0])), soft_wrap=True)
        return
    title = f"Greedy routes in {policy.apartment}"
    if len(report.routes) < policy.n_rooms:
        title += (
            f", from {len(report.routes)} of {policy.n_rooms} rooms (--from ROOM for one, --routes all for every room)"
        )
    console.print(Line(policy_origin_text(report)), soft_wrap=True)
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


def route_names(policy: Policy, route: Route) -> list[str]:
    return [policy.rooms[i] for i in route.rooms]


def table_json(policy: Policy) -> dict[str, dict[str, float]]:
    """``--json``'s ``q``: each room's normalized value of each move, by room name (also ``Result.q``)."""
    values = policy.normalized()
    q: dict[str, dict[str, float]] = {}
    for room in range(policy.n_rooms):
        lo, hi = int(policy.indptr[room]), int(policy.indptr[room + 1])
        q[policy.rooms[room]] = {policy.rooms[int(policy.target[i])]: float(values[i]) for i in range(lo, hi)}
    return q


def next_json(policy: Policy) -> dict[str, str | None]:
    """Each room's best next room (None where no move has a positive value)."""
    rooms = policy.rooms
    return {rooms[room]: (rooms[nxt] if nxt >= 0 else None) for room, nxt in enumerate(policy.greedy_next())}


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
        "q": table_json(policy),
        "next": next_json(policy),
    }
    if all_routes or policy.n_rooms <= ROUTES_JSON_ROOMS:
        data["routes"] = routes_json(policy)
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
            "per_run": [report.run(index) for index in range(report.count)],
        },
    }


def route_json(policy: Policy, route: Route) -> dict[str, Any]:
    """The object ``dusty route --json`` prints for one start room."""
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
    return json_text(data)
