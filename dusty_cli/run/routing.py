"""``dusty route``'s work: greedy routes from a saved policy, or from training first."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from dusty_cli.learning.policy import Policy, Route, summary_rooms
from dusty_cli.learning.policy_file import load_policy
from dusty_cli.learning.tours import TourRoute
from dusty_cli.model.apartment import Apartment
from dusty_cli.names import room_index
from dusty_cli.run.limits import ROUTES_ROOMS
from dusty_cli.run.training import train


@dataclass(frozen=True)
class RouteReport:
    """Greedy routes read from a policy: from one room, or from every room (a few above ``ROUTES_ROOMS``)."""

    policy: Policy
    routes: tuple[Route | TourRoute, ...]
    """A tour's routes (``clean: all``) visit every dusty room."""
    one: bool
    """True when one start room was asked for."""
    stale: bool
    """The apartment file the policy was trained on has changed since."""
    trained_now: Apartment | None
    """The apartment trained on the fly (nothing saved), or None when the routes come from a saved policy."""


def route(
    *,
    policy_path: str | Path,
    apartment: Apartment | str | Path | None = None,
    start: str | None = None,
    all_routes: bool = False,
) -> RouteReport:
    """Routes from the saved policy at ``policy_path``, or from training ``apartment`` first (saving nothing)."""
    if apartment is not None:
        trained = train(apartment, compare_exact=False)
        policy, stale, trained_now = trained.policy, False, trained.apartment
    else:
        policy = load_policy(policy_path)
        stale, trained_now = policy.is_stale(), None
    if start is not None:
        return RouteReport(policy, (policy.route(room_index(policy.rooms, start)),), True, stale, trained_now)
    starts = range(policy.n_rooms) if all_routes or policy.n_rooms <= ROUTES_ROOMS else summary_rooms(policy.n_rooms)
    return RouteReport(policy, tuple(policy.route(room) for room in starts), False, stale, trained_now)
