"""A policy read by room name: what ``--json`` prints under ``q``, ``next`` and ``routes``, and what the API returns."""

from __future__ import annotations

from typing import Any

from dusty_cli.learning.policy import Policy, Route
from dusty_cli.learning.tours import NO_TOUR, TourRoute


def q_by_name(policy: Policy) -> dict[str, dict[str, float]]:
    """Each room's normalized value of each move, by room name: ``{from_room: {to_room: value}}``."""
    values = policy.normalized()
    rooms, indptr, target = policy.rooms, policy.indptr, policy.target
    q: dict[str, dict[str, float]] = {}
    for room in range(policy.n_rooms):
        lo, hi = int(indptr[room]), int(indptr[room + 1])
        q[rooms[room]] = {rooms[int(target[i])]: float(values[i]) for i in range(lo, hi)}
    return q


def next_by_name(policy: Policy) -> dict[str, str | None]:
    """Each room's best next room (None where no move has a positive value)."""
    rooms = policy.rooms
    return {rooms[room]: (rooms[nxt] if nxt >= 0 else None) for room, nxt in enumerate(policy.greedy_next())}


def route_names(policy: Policy, route: Route | TourRoute) -> list[str]:
    """The rooms of ``route`` by name, its start first."""
    return [policy.rooms[i] for i in route.rooms]


def tour_by_name(policy: Policy, route: TourRoute) -> dict[str, Any]:
    """A tour (``clean: all``) by name: its rooms, the rooms it cleaned in order, its moves, its outcome,
    the shortest tour's moves per the exact solution (None when unknown or impossible) and whether it is as short."""
    rooms = policy.rooms
    return {
        "route": [rooms[room] for room in route.rooms],
        "cleaned": [rooms[route.rooms[i]] for i in route.cleaned],
        "moves": route.moves,
        "outcome": route.outcome,
        "shortest": route.shortest if route.shortest is not None and route.shortest != NO_TOUR else None,
        "is_shortest": route.is_shortest,
    }
