"""``dusty draw``'s work: whose values to draw (a saved policy that belongs, or the exact solution), as a scene.

The scene (``run.scene``) is renderer-neutral: the command line hands it to ``drawing.svg``,
``drawing.dot`` or ``drawing.png`` and writes the file.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from dusty_cli.errors import PolicyError, UnknownRoom, UsageError
from dusty_cli.learning.policy import Policy, Route
from dusty_cli.learning.policy_file import PolicyNotFound, load_policy
from dusty_cli.model.apartment import Apartment
from dusty_cli.model.tour import with_clean
from dusty_cli.names import room_index
from dusty_cli.run.common import apartment_of
from dusty_cli.run.scene import Scene, build_scene
from dusty_cli.run.solving import solve
from dusty_cli.run.tour_scene import tour_scene

DRAWING_FORMATS = ("svg", "dot", "png")
"""What ``dusty draw`` writes, chosen by the output file's suffix."""


class WhyExact(StrEnum):
    """Why the exact solution was drawn rather than a saved policy."""

    ASKED = "asked for"
    NO_POLICY = "no saved policy"
    UNREADABLE = "unreadable"
    """The saved policy cannot be read."""
    OTHER_APARTMENT = "other apartment"
    """The saved policy was trained on another apartment (``DrawReport.saved_of`` names it)."""
    OTHER_ROOMS = "other rooms"
    """The saved policy's rooms are not the file's rooms any more."""
    OTHER_RULE = "other rule"
    """The saved policy was trained with the other ``clean`` rule (a tour, or the first dust)."""


@dataclass(frozen=True)
class DrawReport:
    """A drawing of an apartment shaded and arrowed by one policy's values."""

    apartment: Apartment
    policy: Policy
    values: str
    """'saved policy' or 'exact solution': whose values were drawn."""
    policy_path: str | None
    """The saved policy drawn, or None for the exact solution."""
    why_exact: WhyExact | None
    """Why the exact solution was drawn; None when a saved policy was."""
    stale: bool
    """The saved policy's apartment file has changed since training."""
    scene: Scene
    saved_of: str | None = None
    """The apartment of the saved policy that was not drawn because it is of another apartment."""
    tour_from: int | None = None
    """With ``--tour-from``: the room whose tour is drawn, its moves numbered."""


class PolicyOfAnotherApartment(UsageError):
    """The policy asked for was trained on another apartment (or on other rooms)."""

    def __init__(self, path: str, policy: Policy, apartment: Apartment, rooms_differ: bool) -> None:
        what = "its rooms are not the apartment's rooms" if rooms_differ else "it was trained on another apartment"
        super().__init__(f"{path}: {what}")
        self.path, self.policy, self.apartment, self.rooms_differ = path, policy, apartment, rooms_differ


def fits(policy: Policy, apartment: Apartment) -> bool:
    """The policy can be drawn on ``apartment``: it belongs to it and has its rooms."""
    return policy.belongs_to(apartment) and tuple(policy.rooms) == tuple(apartment.rooms)


def same_rule(policy: Policy, apartment: Apartment) -> bool:
    """The policy was trained with the apartment's ``clean`` rule (a tour's values, or the first dust's)."""
    return (policy.tour is not None) == (apartment.clean == "all")


def rule_of(policy: Policy) -> str:
    return "all" if policy.tour is not None else "first"


def draw(
    apartment: Apartment | str | Path,
    *,
    policy_path: str | Path | None = None,
    default_policy: str | Path | None = None,
    exact: bool = False,
    clean: str | None = None,
    tour_from: str | None = None,
) -> DrawReport:
    """The scene of ``apartment`` with the values of a saved policy or of the exact solution.

    ``policy_path`` must belong to the apartment (``Policy.belongs_to``) and have its rooms; without it
    the policy at ``default_policy`` is drawn when it does, else the exact solution. ``exact`` draws the
    exact solution whatever is saved. ``clean`` replaces the file's rule; ``tour_from`` (a room, with
    ``clean: all``) draws that room's tour with its moves numbered instead of every best move.
    """
    apartment = with_clean(apartment_of(apartment), clean)
    start = None
    if tour_from is not None:
        if apartment.clean != "all":
            raise UsageError(
                f"--tour-from {tour_from}: a tour cleans every dusty room, which needs 'clean: all'; "
                "give --clean all or put 'clean: all' in the file"
            )
        try:
            start = room_index(apartment.rooms, tour_from)
        except UnknownRoom as error:
            raise UsageError(f"--tour-from: {error}") from None
    policy, path, why_exact, saved_of = None, None, WhyExact.ASKED, None
    if not exact and policy_path is not None:
        policy, path = load_policy(policy_path), str(policy_path)
        if not fits(policy, apartment):
            raise PolicyOfAnotherApartment(path, policy, apartment, policy.belongs_to(apartment))
        if not same_rule(policy, apartment):
            raise UsageError(
                f"{path}: it was trained with 'clean: {rule_of(policy)}', not 'clean: {apartment.clean}'; "
                f"train it with 'dusty train {apartment.source} --clean {apartment.clean}', "
                "or draw the exact values with --exact"
            )
    elif not exact and default_policy is not None:
        try:
            saved = load_policy(default_policy)
        except PolicyNotFound:
            why_exact = WhyExact.NO_POLICY
        except PolicyError:
            why_exact = WhyExact.UNREADABLE
        else:
            if not saved.belongs_to(apartment):
                why_exact, saved_of = WhyExact.OTHER_APARTMENT, saved.apartment
            elif not fits(saved, apartment):
                why_exact = WhyExact.OTHER_ROOMS
            elif not same_rule(saved, apartment):
                why_exact = WhyExact.OTHER_RULE
            else:
                policy, path = saved, str(default_policy)
    if policy is not None:  # it belongs: the same contents, or the same file changed since training (stale)
        stale, values, why = policy.is_stale(apartment), "saved policy", None
    else:
        policy, values, stale, why = solve(apartment).policy, "exact solution", False, why_exact
    values_from = f"the {values}" if path is None else f"the {values} {path}"
    if start is not None:
        route = policy.route(start)
        assert not isinstance(route, Route)  # a policy of clean: all walks tours
        scene = tour_scene(apartment, policy, values_from, route)
    else:
        scene = build_scene(apartment, policy, values_from)
    return DrawReport(apartment, policy, values, path, why, stale, scene, saved_of, start)
