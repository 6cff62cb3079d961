"""The words of ``clean: all``: tours with their cleanings marked, the titles, and ``--json``'s every state."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from dusty_cli.learning.by_name import tour_by_name
from dusty_cli.learning.tours import NO_TOUR, TourRoute
from dusty_cli.names import plural

if TYPE_CHECKING:
    from dusty_cli.learning.policy import Policy

ARROW = " → "
CLEANED = " ✓"
"""After a room the tour cleans."""
LONG_TOUR = 24
"""Tours of more rooms show their first and last few, with a count of the rest."""

START_STATES = "the start states, every dusty room dirty"


def table_title(exact: bool) -> str:
    """The table's title: the start states' values, normalized over every state's."""
    if exact:
        return f"Exact normalized Q* of {START_STATES} (Q* / max Q* over all states)"
    return f"Normalized Q of {START_STATES} (Q / max Q over all states)"


ROUTES_TITLE = "Greedy tours"
SOLVED_TITLE = "Shortest tours (✓ after a room: cleaned there)"
MARKS = " (✓ a shortest tour, ✗ not, per the exact solution; ✓ after a room: cleaned there)"


def tour_text(policy: Policy, route: TourRoute) -> str:
    """A tour for people: 'kitchen → hallway → bathroom ✓ → hallway → bedroom ✓ (4 moves, shortest)'."""
    names = [policy.rooms[room] + (CLEANED if i in route.cleaned else "") for i, room in enumerate(route.rooms)]
    if route.outcome == "already clean":
        return f"{names[0]}: clean at once (the only dusty room)"
    if len(names) > LONG_TOUR:
        hidden = len(names) - LONG_TOUR + 2
        half = LONG_TOUR // 2 - 1
        path = ARROW.join([*names[:half], f"… {hidden} more …", *names[-half:]])
    else:
        path = ARROW.join(names)
    if route.outcome == "clean":
        return f"{path} ({plural(route.moves, 'move')}{_shortness(route)})"
    left = route.dirty[-1]
    dirty = ", ".join(policy.rooms[room] for room in left)
    if route.outcome == "loop":
        return f"{path}: comes back to a state it was in, with {dirty} still dirty"
    if route.shortest == NO_TOUR:
        return f"{path}: cannot clean {dirty} (no door leads there)"
    return f"{path}: no learned move, with {dirty} still dirty"


def _shortness(route: TourRoute) -> str:
    if route.shortest is None or route.shortest == NO_TOUR:
        return ""
    if route.is_shortest:
        return ", shortest"
    return f", the shortest takes {route.shortest}"


def tour_json(policy: Policy, route: TourRoute) -> dict[str, Any]:
    """One tour for ``--json``: where it starts, then ``learning.by_name.tour_by_name``'s keys."""
    return {"from": policy.rooms[route.rooms[0]], **tour_by_name(policy, route)}


def state_values_json(policy: Policy) -> list[dict[str, Any]]:
    """Every state with moves: its room, its dirty set and its normalized values by room moved into."""
    from dusty_cli.learning.values import normalize

    assert policy.tour is not None
    tour, rooms = policy.tour.tour, policy.rooms
    values = normalize(policy.tour.q)
    states: dict[tuple[int, tuple[int, ...]], dict[str, Any]] = {}
    for state in range(tour.n_states):
        exits = tour.rewards.exits(state)
        key = (tour.room_of(state), tour.dirty(state))
        if not exits or key in states:  # a dusty start room is the state of that room just cleaned
            continue
        states[key] = {
            "room": rooms[key[0]],
            "dirty": [rooms[room] for room in key[1]],
            "q": {rooms[tour.room_of(into)]: float(values[i]) for i, into in exits},
        }
    return list(states.values())
