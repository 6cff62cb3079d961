"""Everything dusty shows: rich tables and routes for people, plain data for ``--json``.

Nothing here creates a ``Console``: the caller passes one in, so tests can
render at a fixed width without colour.
"""

from __future__ import annotations

import json
import math
import statistics
from typing import TYPE_CHECKING, Any

from rich import box
from rich.color import Color
from rich.console import Console
from rich.style import Style
from rich.table import Table
from rich.text import Text

from dusty_cli.policy import DECIMALS, Policy, Route
from dusty_cli.solver import Convergence, Solution
from dusty_cli.trainer import check_window

if TYPE_CHECKING:
    from dusty_cli.apartment import Apartment

TABLE_ROOMS = 30
"""Above this many rooms, ``train`` prints a summary instead of the full table and every route."""
ROUTES_JSON_ROOMS = 1000
"""Above this many rooms, ``--json`` leaves out the full routes (``--routes all`` puts them back)."""
SUMMARY_ROUTES = 5
"""How many routes a summary shows, from evenly spaced rooms."""
LONG_ROUTE = 12
"""Routes of more rooms show their first and last few, with a count of the rest."""

NO_DOOR = "·"
BEST = "*"
ARROW = " → "

_LOW = Color.from_rgb(40, 40, 40)
_HIGH = Color.from_rgb(0, 110, 60)


def _schedule_text(name: str, start: float, decay: str, floor: float) -> str:
    return f"{name}={start:g}" if decay == "none" else f"{name}={start:g}→{floor:g} {decay}"


def settings_text(policy: Policy, n_doors: int | None = None) -> str:
    """One line: the apartment and the settings of the run."""
    s = policy.settings
    dusty = ", ".join(policy.rooms[i] for i in policy.dusty)
    doors = f", {n_doors} doors" if n_doors is not None else ""
    parts = [
        _schedule_text("alpha", s.alpha, s.alpha_decay, s.alpha_min),
        f"gamma={s.gamma:g}",
        f"episodes={s.episodes}",
        f"max_steps={s.max_steps}",
        f"seed={s.seed}",
        _schedule_text("epsilon", s.epsilon, s.epsilon_decay, s.epsilon_min),
    ]
    if s.until_converged:
        parts.append(f"until converged (tol={s.tol:g}, check every {check_window(s, policy.n_rooms)})")
    return f"{policy.apartment}: {policy.n_rooms} rooms{doors}, dust in {dusty} | " + " ".join(parts)


def trained_text(policy: Policy, stopped_early: bool) -> str:
    """How much training ran, and why it stopped."""
    s = policy.settings
    text = f"Trained {policy.steps} moves in {policy.episodes} episodes"
    if stopped_early:
        return (
            f"{text}: stopped early, the table changed by less than {s.tol:g} over the last "
            f"{check_window(s, policy.n_rooms)} episodes (cap {s.episodes})."
        )
    if s.until_converged:
        return f"{text}: reached the cap before the table settled (tol {s.tol:g})."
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
    """The learning curve on one line: bars of the largest error, then its first and last values."""
    if not curve:
        return ""
    (first_episode, first), (last_episode, last) = curve[0], curve[-1]
    return (
        f"Learning curve (largest error vs exact, log scale, episodes {first_episode}–{last_episode}): "
        f"{sparkline([e for _, e in curve])} {first:.4f} → {last:.4f}"
    )


def _shade(value: float) -> Style:
    blend = Color.from_rgb(
        *(int(lo + (hi - lo) * value) for lo, hi in zip(_LOW.get_truecolor(), _HIGH.get_truecolor()))
    )
    return Style(bgcolor=blend)


def q_table(policy: Policy, title: str = "Normalized Q (Q / max Q)", numbered: bool = False) -> Table:
    """The normalized table: a row per room the robot is in, a column per room it moves into.

    Room names head the columns; with ``numbered``, room numbers do, for
    narrow terminals, and the rows say which number is which room. Every
    label is a ``Text``, so a name is shown as written, never read as rich
    markup or emoji codes (``[storage]``, ``:bulb:``).
    """
    table = Table(
        title=Text(title, style="table.title"), title_justify="left", header_style="bold", box=box.SIMPLE_HEAD,
        pad_edge=False, padding=0,
    )  # fmt: skip
    table.add_column(Text("from \\ to"), style="bold", no_wrap=True)
    for number, room in enumerate(policy.rooms):
        width = DECIMALS + 3 if numbered else _column_width(room)
        table.add_column(Text(str(number) if numbered else room), justify="right", min_width=width)
    for room in range(policy.n_rooms):
        values = policy.row(room)
        best = set(policy.best_moves(room))
        cells: list[Text] = []
        for other in range(policy.n_rooms):
            if other not in values:
                cells.append(Text(NO_DOOR + " ", style="dim"))
                continue
            value = values[other]
            style = _shade(max(0.0, min(1.0, value)))
            if other in best:
                style += Style(bold=True)
            cells.append(Text(f"{value:.{DECIMALS}f}{BEST if other in best else ' '}", style=style))
        label = f"{room} {policy.rooms[room]}" if numbered else policy.rooms[room]
        table.add_row(Text(label), *cells)
    return table


def _column_width(room: str) -> int:
    return max(DECIMALS + 3, *(len(word) for word in room.split()))


def fitted_q_table(console: Console, policy: Policy, title: str = "Normalized Q (Q / max Q)") -> Table:
    """The table with room names as column heads if it fits the console (heads may wrap), else with numbers."""
    label = max(len("from \\ to"), *(len(room) for room in policy.rooms))
    # Each column is as wide as its widest cell, plus one separator; the box adds its edges.
    needed = label + sum(_column_width(room) + 1 for room in policy.rooms) + 3
    return q_table(policy, title=title, numbered=needed > console.width)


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
    for room, choices in shown_ties:
        alternatives = " or ".join(policy.rooms[i] for i in choices)
        notes.append(f"via {alternatives}" if room == route.rooms[0] else f"from {policy.rooms[room]} via {alternatives}")
    if len(route.ties) > len(shown_ties):
        notes.append(f"{len(route.ties) - len(shown_ties)} more ties")
    if route.outcome == "dust":
        moves = f"{route.moves} move" + ("s" if route.moves != 1 else "")
        return f"{path} ({'; '.join([moves, *notes])})"
    if route.outcome == "loop":
        return f"{path}: loops back to {names[-1]} without reaching dust" + (f" ({'; '.join(notes)})" if notes else "")
    stuck = names[-1]
    return f"{path}: no path to dust from {stuck} (no learned move)" if len(names) > 1 else f"{start}: no path to dust"


def print_routes(
    console: Console, policy: Policy, routes: list[Route], title: str = "Greedy routes", optimal=None
) -> None:
    """One line per route; with ``optimal`` (a flag per room), each starts with ✓ or ✗."""
    if optimal is not None:
        title += " (✓ first move optimal, ✗ not, per the exact solution)"
    console.print(Text(title, style="bold"), soft_wrap=True)
    for route in routes:
        mark = "" if optimal is None else ("✓ " if optimal[route.rooms[0]] else "✗ ")
        console.print(Text("  " + mark + route_text(policy, route)), soft_wrap=True)


def print_training(
    console: Console,
    policy: Policy,
    n_doors: int,
    saved_to: str | None,
    convergence: Convergence | None = None,
    curve: tuple[tuple[int, float], ...] = (),
    stopped_early: bool = False,
) -> None:
    """The text output of ``dusty train``."""
    console.print(Text(settings_text(policy, n_doors)), soft_wrap=True)
    console.print(Text(trained_text(policy, stopped_early)), soft_wrap=True)
    console.print()
    optimal = convergence.optimal if convergence else None
    _print_table_and_routes(console, policy, "Normalized Q (Q / max Q)", "Greedy routes", optimal)
    if convergence is not None:
        console.print()
        console.print(Text(f"Convergence: {convergence.verdict()}", style="bold"), soft_wrap=True)
        if curve:
            console.print(Text(curve_text(curve)), soft_wrap=True)
    if saved_to is not None:
        console.print()
        console.print(Text(f"Saved the policy to {saved_to}; 'dusty route --from ROOM' reads it."), soft_wrap=True)


def _print_table_and_routes(console: Console, policy: Policy, table_title: str, routes_title: str, optimal=None):
    """The table, its legend and every route; above TABLE_ROOMS rooms a note and a few routes instead."""
    if policy.n_rooms > TABLE_ROOMS:
        console.print(Text(summary_note(policy)), soft_wrap=True)
        console.print()
        sample = summary_rooms(policy.n_rooms)
        title = f"{routes_title} from {len(sample)} of {policy.n_rooms} rooms"
        print_routes(console, policy, [policy.route(room) for room in sample], title=title, optimal=optimal)
        return
    console.print(fitted_q_table(console, policy, title=table_title))
    console.print(Text(legend(), style="dim"))
    console.print()
    print_routes(console, policy, policy.routes(), title=routes_title, optimal=optimal)


def summary_rooms(n_rooms: int, count: int = SUMMARY_ROUTES) -> list[int]:
    """``count`` evenly spaced rooms, first and last included."""
    if n_rooms <= count:
        return list(range(n_rooms))
    return sorted({round(i * (n_rooms - 1) / (count - 1)) for i in range(count)})


def summary_note(policy: Policy) -> str:
    return (
        f"{policy.n_rooms} rooms is more than {TABLE_ROOMS}: showing a summary instead of the table. "
        "'dusty route --from ROOM' gives any room's route; --json gives every value."
    )


def print_solution(console: Console, policy: Policy, n_doors: int, solution: Solution) -> None:
    """The text output of ``dusty solve``: the exact table and every optimal route."""
    dusty = ", ".join(policy.rooms[i] for i in policy.dusty)
    console.print(
        Text(f"{policy.apartment}: {policy.n_rooms} rooms, {n_doors} doors, dust in {dusty} | gamma={policy.settings.gamma:g}"),
        soft_wrap=True,
    )
    if solution.converged:
        status = f"Exact solution by value iteration: converged in {solution.iterations} iterations."
    else:
        status = (
            f"Value iteration did NOT converge within {solution.iterations} iterations; "
            "the values below are its last sweep."
        )
    console.print(Text(status), soft_wrap=True)
    console.print()
    _print_table_and_routes(
        console, policy, "Exact normalized Q* (Q* / max Q*)", "Optimal routes (every equally good move is named)"
    )


def print_seeds(console: Console, policy: Policy, n_doors: int, runs: list, spawn_of: int) -> None:
    """The text output of ``dusty train --seeds N``: how the runs agree."""
    console.print(Text(settings_text(policy, n_doors)), soft_wrap=True)
    errors = sorted(run.max_error for run in runs)
    perfect = sum(run.optimal_rooms == run.rooms for run in runs)
    console.print(
        Text(f"{len(runs)} runs, streams from SeedSequence({spawn_of}).spawn({len(runs)}); nothing saved."),
        soft_wrap=True,
    )
    console.print(Text(f"Optimal from every room in {perfect} of {len(runs)} runs.", style="bold"), soft_wrap=True)
    console.print(
        Text(f"Largest error: min {errors[0]:.4f}, median {statistics.median(errors):.4f}, max {errors[-1]:.4f}."),
        soft_wrap=True,
    )


def warn(console: Console, message: str) -> None:
    """One warning line (the console is normally stderr's)."""
    console.print(Text(f"dusty: warning: {message}", style="yellow"), soft_wrap=True)


def print_warnings(console: Console, source: str, warnings: tuple[str, ...]) -> None:
    for warning in warnings:
        warn(console, f"{source}: {warning}")


# ----------------------------------------------------------------------------
# dusty show: what dusty understood of an apartment file

MAX_MATRIX_ROOMS = 1000
"""``show --json`` gives R as a list of lists up to this many rooms (a million cells), else null."""

REWARD_TITLE = "Reward matrix R"


def _neighbours(apartment: Apartment) -> list[list[int]]:
    """Each room's doors, as room indices in room order (read from the compiled moves: linear time)."""
    rewards = apartment.rewards
    indptr, target = rewards.indptr.tolist(), rewards.target.tolist()
    return [[t for t in target[indptr[r] : indptr[r + 1]] if t != r] for r in range(len(apartment.rooms))]


def apartment_text(apartment: Apartment) -> str:
    """One line: the apartment's name, its file and what it holds."""
    dusty = ", ".join(apartment.rooms[i] for i in apartment.dusty)
    rooms, doors = len(apartment.rooms), len(apartment.doors)
    return (
        f"{apartment.name} ({apartment.source}): {rooms} room{'s' * (rooms != 1)}, {doors} door{'s' * (doors != 1)}, "
        f"dust in {dusty}, stay: {'true' if apartment.stay else 'false'}"
    )


def rooms_table(apartment: Apartment) -> Table:
    """A row per room, in file order: its number, its name, whether it is dusty, and its doors."""
    table = Table(
        title="Rooms and doors", title_justify="left", header_style="bold", box=box.SIMPLE_HEAD, pad_edge=False
    )
    table.add_column("#", justify="right", no_wrap=True)
    table.add_column("room", no_wrap=True)
    table.add_column("dust", no_wrap=True)
    table.add_column("doors to")
    dusty = set(apartment.dusty)
    for room, others in enumerate(_neighbours(apartment)):
        mark = ("dusty, may stay" if apartment.stay else "dusty") if room in dusty else ""
        doors = Text(", ".join(apartment.rooms[i] for i in others)) if others else Text("no door", style="dim")
        table.add_row(str(room), Text(apartment.rooms[room]), mark, doors)  # Text: a name is never markup
    return table


def _room_lines(apartment: Apartment) -> list[str]:
    dusty, width = set(apartment.dusty), len(str(len(apartment.rooms) - 1))
    lines = []
    for room, others in enumerate(_neighbours(apartment)):
        mark = (" [dusty, may stay]" if apartment.stay else " [dusty]") if room in dusty else ""
        doors = ", ".join(apartment.rooms[i] for i in others) if others else "no door"
        lines.append(f"  {room:>{width}} {apartment.rooms[room]}{mark}: {doors}")
    return lines


def _reward_width(room: str) -> int:
    return max(2, *(len(word) for word in room.split()))


def reward_table(apartment: Apartment, numbered: bool = False) -> Table:
    """The article's reward matrix R, labelled like the Q table: -1 no door, 0 into a clean room, 1 into dust."""
    table = Table(
        title=REWARD_TITLE, title_justify="left", header_style="bold", box=box.SIMPLE_HEAD, pad_edge=False, padding=0
    )
    n = len(apartment.rooms)
    table.add_column("from \\ to", style="bold", no_wrap=True)
    for number, room in enumerate(apartment.rooms):
        width = max(2, len(str(n - 1))) if numbered else _reward_width(room)
        table.add_column(Text(str(number) if numbered else room), justify="right", min_width=width)
    matrix = apartment.rewards.dense()
    for room in range(n):
        cells = []
        for value in matrix[room].tolist():
            cell = int(value)
            style = "dim" if cell < 0 else "bold" if cell > 0 else ""
            cells.append(Text(str(cell), style=style))
        label = f"{room} {apartment.rooms[room]}" if numbered else apartment.rooms[room]
        table.add_row(Text(label), *cells)
    return table


def fitted_reward_table(console: Console, apartment: Apartment) -> Table | None:
    """R with room names as column heads if they fit the console, else with numbers; None if neither fits."""
    rooms = apartment.rooms
    label = max(len("from \\ to"), *(len(room) for room in rooms))
    if label + sum(_reward_width(room) + 1 for room in rooms) + 3 <= console.width:
        return reward_table(apartment)
    number = max(2, len(str(len(rooms) - 1)))
    label = max(len("from \\ to"), *(len(f"{i} {room}") for i, room in enumerate(rooms)))
    if len(rooms) <= MAX_MATRIX_ROOMS and label + len(rooms) * (number + 1) + 3 <= console.width:
        return reward_table(apartment, numbered=True)
    return None


def reward_legend(apartment: Apartment) -> str:
    stay = "R[d][d] = 1 (stay: true)" if apartment.stay else "R[d][d] = -1 (stay: false)"
    return f"-1 no door   0 door into a clean room   1 door into a dusty room   {stay}"


def print_apartment(console: Console, apartment: Apartment) -> None:
    """The text output of ``dusty show``."""
    console.print(Text(apartment_text(apartment)), soft_wrap=True)
    console.print()
    n = len(apartment.rooms)
    if n <= MAX_MATRIX_ROOMS:
        console.print(rooms_table(apartment))
    else:  # one plain line per room: a table of this size would take rich seconds to lay out
        console.print(Text("Rooms and doors (# room [dusty]: doors to)", style="bold"))
        console.print(Text("\n".join(_room_lines(apartment))), soft_wrap=True)
    console.print()
    table = fitted_reward_table(console, apartment)
    if table is None:
        where = "'dusty show --json' gives R as a list of rows" if n <= MAX_MATRIX_ROOMS else "the doors above give it"
        console.print(Text(REWARD_TITLE, style="bold"), soft_wrap=True)
        console.print(Text(f"  {n} x {n} cells do not fit {console.width} columns; {where}"), soft_wrap=True)
    else:
        console.print(table)
        console.print(Text(reward_legend(apartment), style="dim"))
    console.print()
    if apartment.warnings:
        console.print(Text("Warnings", style="bold"))
        for warning in apartment.warnings:
            console.print(Text(f"  {warning}", style="yellow"), soft_wrap=True)
    else:
        console.print(Text("No warnings: every room has a door and a way to dust."))


def apartment_json(apartment: Apartment) -> dict[str, Any]:
    """The object ``dusty show --json`` prints: the same facts as the text, R as a list of rows."""
    rooms = apartment.rooms
    small = len(rooms) <= MAX_MATRIX_ROOMS
    return {
        "name": apartment.name,
        "source": apartment.source,
        "rooms": list(rooms),
        "dusty": [rooms[i] for i in apartment.dusty],
        "stay": apartment.stay,
        "doors": {rooms[room]: [rooms[i] for i in others] for room, others in enumerate(_neighbours(apartment))},
        "R": apartment.rewards.dense().astype(int).tolist() if small else None,
        "training": dict(apartment.training),
        "warnings": list(apartment.warnings),
    }


def apartment_json_text(apartment: Apartment) -> str:
    """``apartment_json`` as indented JSON text, each row of R on one line like the article's matrix."""
    data = apartment_json(apartment)
    matrix = data["R"]
    if matrix is None:
        return json.dumps(data, indent=2, ensure_ascii=False)
    # No name can hold a control character, so this marker stands only for R.
    data["R"] = "\0R\0"
    text = json.dumps(data, indent=2, ensure_ascii=False)
    rows = ",\n".join("    " + json.dumps(row) for row in matrix)
    return text.replace(json.dumps("\0R\0"), "[\n" + rows + "\n  ]", 1)


# ----------------------------------------------------------------------------
# --json


def route_names(policy: Policy, route: Route) -> list[str]:
    return [policy.rooms[i] for i in route.rooms]


def _table_json(policy: Policy) -> dict[str, dict[str, float]]:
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


def _values_json(policy: Policy, settings: dict[str, Any], all_routes: bool, **extra: Any) -> dict[str, Any]:
    """The keys ``train --json`` and ``solve --json`` share, in their order; ``extra`` goes after ``settings``."""
    data = {
        "apartment": policy.apartment,
        "rooms": list(policy.rooms),
        "dusty": [policy.rooms[i] for i in policy.dusty],
        "settings": settings,
        **extra,
        "q": _table_json(policy),
        "next": next_json(policy),
    }
    if all_routes or policy.n_rooms <= ROUTES_JSON_ROOMS:
        data["routes"] = routes_json(policy)
    return data


def training_json(
    policy: Policy,
    convergence: Convergence | None = None,
    curve: tuple[tuple[int, float], ...] = (),
    all_routes: bool = False,
) -> dict[str, Any]:
    """The object ``dusty train --json`` prints; ``routes`` only up to ROUTES_JSON_ROOMS rooms or with ``all_routes``."""
    data = _values_json(policy, policy.settings.as_dict(), all_routes, steps=policy.steps)
    if convergence is not None:
        data["convergence"] = convergence.as_dict()
        data["curve"] = [[episode, error] for episode, error in curve]
    return data


def solution_json(policy: Policy, solution: Solution, all_routes: bool = False) -> dict[str, Any]:
    """The object ``dusty solve --json`` prints: the keys of ``train --json`` that apply, and iterations."""
    data = _values_json(policy, {"gamma": policy.settings.gamma}, all_routes)
    if "routes" in data:
        data["optimal_next"] = {
            policy.rooms[room]: [policy.rooms[i] for i in policy.best_moves(room)] for room in range(policy.n_rooms)
        }
    data["iterations"] = solution.iterations
    data["converged"] = solution.converged
    return data


def seeds_json(policy: Policy, runs: list, spawn_of: int) -> dict[str, Any]:
    """The object ``dusty train --seeds N --json`` prints."""
    errors = [run.max_error for run in runs]
    return {
        "apartment": policy.apartment,
        "rooms": list(policy.rooms),
        "settings": policy.settings.as_dict(),
        "seeds": {
            "spawned_from": spawn_of,
            "runs": len(runs),
            "optimal_runs": sum(run.optimal_rooms == run.rooms for run in runs),
            "max_error": {"min": min(errors), "median": float(statistics.median(errors)), "max": max(errors)},
            "per_run": [run.as_dict() for run in runs],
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
