"""Everything dusty shows: rich tables and routes for people, plain data for ``--json``.

Nothing here creates a ``Console``: the caller passes one in, so tests can
render at a fixed width without colour.
"""

from __future__ import annotations

from typing import Any

from rich import box
from rich.color import Color
from rich.console import Console
from rich.style import Style
from rich.table import Table
from rich.text import Text

from dusty_cli.policy import DECIMALS, Policy, Route

NO_DOOR = "·"
BEST = "*"
ARROW = " → "

_LOW = Color.from_rgb(40, 40, 40)
_HIGH = Color.from_rgb(0, 110, 60)


def settings_text(policy: Policy, n_doors: int | None = None) -> str:
    """One line: the apartment and the settings of the run."""
    s = policy.settings
    dusty = ", ".join(policy.rooms[i] for i in policy.dusty)
    doors = f", {n_doors} doors" if n_doors is not None else ""
    return (
        f"{policy.apartment}: {policy.n_rooms} rooms{doors}, dust in {dusty} | "
        f"alpha={s.alpha:g} gamma={s.gamma:g} episodes={s.episodes} max_steps={s.max_steps} seed={s.seed}"
    )


def _shade(value: float) -> Style:
    blend = Color.from_rgb(
        *(int(lo + (hi - lo) * value) for lo, hi in zip(_LOW.get_truecolor(), _HIGH.get_truecolor()))
    )
    return Style(bgcolor=blend)


def q_table(policy: Policy, title: str = "Normalized Q (Q / max Q)", numbered: bool = False) -> Table:
    """The normalized table: a row per room the robot is in, a column per room it moves into.

    Room names head the columns; with ``numbered``, room numbers do, for
    narrow terminals, and the rows say which number is which room.
    """
    table = Table(
        title=title, title_justify="left", header_style="bold", box=box.SIMPLE_HEAD, pad_edge=False, padding=0
    )
    table.add_column("from \\ to", style="bold", no_wrap=True)
    for number, room in enumerate(policy.rooms):
        width = DECIMALS + 3 if numbered else _column_width(room)
        table.add_column(str(number) if numbered else room, justify="right", min_width=width)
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
        table.add_row(label, *cells)
    return table


def _column_width(room: str) -> int:
    return max(DECIMALS + 3, *(len(word) for word in room.split()))


def fitted_q_table(console: Console, policy: Policy) -> Table:
    """The table with room names as column heads if it fits the console (heads may wrap), else with numbers."""
    label = max(len("from \\ to"), *(len(room) for room in policy.rooms))
    # Each column is as wide as its widest cell, plus one separator; the box adds its edges.
    needed = label + sum(_column_width(room) + 1 for room in policy.rooms) + 3
    return q_table(policy, numbered=needed > console.width)


def legend() -> str:
    return f"{BEST} best move from that room   {NO_DOOR} no door   values are Q / max Q, {DECIMALS} decimals"


def route_text(policy: Policy, route: Route) -> str:
    """A route for people, e.g. 'kitchen → living room → bedroom → children's room (3 moves)'."""
    names = [policy.rooms[i] for i in route.rooms]
    start = names[0]
    if route.outcome == "already there":
        return f"{start}: already there (dusty room)"
    path = ARROW.join(names)
    notes = []
    for room, choices in route.ties:
        alternatives = " or ".join(policy.rooms[i] for i in choices)
        notes.append(f"via {alternatives}" if room == route.rooms[0] else f"from {policy.rooms[room]} via {alternatives}")
    if route.outcome == "dust":
        moves = f"{route.moves} move" + ("s" if route.moves != 1 else "")
        return f"{path} ({'; '.join([moves, *notes])})"
    if route.outcome == "loop":
        return f"{path}: loops back to {names[-1]} without reaching dust" + (f" ({'; '.join(notes)})" if notes else "")
    stuck = names[-1]
    return f"{path}: no path to dust from {stuck} (no learned move)" if len(names) > 1 else f"{start}: no path to dust"


def print_routes(console: Console, policy: Policy, routes: list[Route], title: str = "Greedy routes") -> None:
    console.print(Text(title, style="bold"))
    for route in routes:
        console.print(Text("  " + route_text(policy, route)), soft_wrap=True)


def print_training(console: Console, policy: Policy, n_doors: int, saved_to: str | None) -> None:
    """The text output of ``dusty train``."""
    console.print(Text(settings_text(policy, n_doors)), soft_wrap=True)
    console.print(Text(f"Trained {policy.steps} moves in {policy.episodes} episodes."))
    console.print()
    console.print(fitted_q_table(console, policy))
    console.print(Text(legend(), style="dim"))
    console.print()
    print_routes(console, policy, policy.routes())
    if saved_to is not None:
        console.print()
        console.print(Text(f"Saved the policy to {saved_to}; 'dusty route --from ROOM' reads it."), soft_wrap=True)


def warn(console: Console, message: str) -> None:
    """One warning line (the console is normally stderr's)."""
    console.print(Text(f"dusty: warning: {message}", style="yellow"), soft_wrap=True)


def print_warnings(console: Console, source: str, warnings: tuple[str, ...]) -> None:
    for warning in warnings:
        warn(console, f"{source}: {warning}")


# ----------------------------------------------------------------------------
# --json


def route_names(policy: Policy, route: Route) -> list[str]:
    return [policy.rooms[i] for i in route.rooms]


def training_json(policy: Policy) -> dict[str, Any]:
    """The object ``dusty train --json`` prints."""
    values = policy.normalized()
    q: dict[str, dict[str, float]] = {}
    for room in range(policy.n_rooms):
        lo, hi = int(policy.indptr[room]), int(policy.indptr[room + 1])
        q[policy.rooms[room]] = {policy.rooms[int(policy.target[i])]: float(values[i]) for i in range(lo, hi)}
    return {
        "apartment": policy.apartment,
        "rooms": list(policy.rooms),
        "dusty": [policy.rooms[i] for i in policy.dusty],
        "settings": policy.settings.as_dict(),
        "steps": policy.steps,
        "q": q,
        "routes": {policy.rooms[r.rooms[0]]: route_names(policy, r) for r in policy.routes()},
    }


def route_json(policy: Policy, route: Route) -> dict[str, Any]:
    """The object ``dusty route --json`` prints for one start room."""
    return {
        "from": policy.rooms[route.rooms[0]],
        "route": route_names(policy, route),
        "moves": route.moves,
        "outcome": route.outcome,
    }
