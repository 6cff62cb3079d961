"""``dusty draw``'s work: whose values to draw (a saved policy that belongs, or the exact solution), as a scene.

The scene (``run.scene``) is renderer-neutral: the command line hands it to ``drawing.svg``,
``drawing.dot`` or ``drawing.png`` and writes the file.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from dusty_cli.errors import PolicyError, UsageError
from dusty_cli.learning.policy import Policy
from dusty_cli.learning.policy_file import PolicyNotFound, load_policy
from dusty_cli.model.apartment import Apartment
from dusty_cli.run.common import apartment_of
from dusty_cli.run.scene import Scene, build_scene
from dusty_cli.run.solving import solve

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


class PolicyOfAnotherApartment(UsageError):
    """The policy asked for was trained on another apartment (or on other rooms)."""

    def __init__(self, path: str, policy: Policy, apartment: Apartment, rooms_differ: bool) -> None:
        what = "its rooms are not the apartment's rooms" if rooms_differ else "it was trained on another apartment"
        super().__init__(f"{path}: {what}")
        self.path, self.policy, self.apartment, self.rooms_differ = path, policy, apartment, rooms_differ


def fits(policy: Policy, apartment: Apartment) -> bool:
    """The policy can be drawn on ``apartment``: it belongs to it and has its rooms."""
    return policy.belongs_to(apartment) and tuple(policy.rooms) == tuple(apartment.rooms)


def draw(
    apartment: Apartment | str | Path,
    *,
    policy_path: str | Path | None = None,
    default_policy: str | Path | None = None,
    exact: bool = False,
) -> DrawReport:
    """The scene of ``apartment`` with the values of a saved policy or of the exact solution.

    ``policy_path`` must belong to the apartment (``Policy.belongs_to``) and have its rooms; without it
    the policy at ``default_policy`` is drawn when it does, else the exact solution. ``exact`` draws the
    exact solution whatever is saved.
    """
    apartment = apartment_of(apartment)
    policy, path, why_exact, saved_of = None, None, WhyExact.ASKED, None
    if not exact and policy_path is not None:
        policy, path = load_policy(policy_path), str(policy_path)
        if not fits(policy, apartment):
            raise PolicyOfAnotherApartment(path, policy, apartment, policy.belongs_to(apartment))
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
            else:
                policy, path = saved, str(default_policy)
    if policy is not None:  # it belongs: the same contents, or the same file changed since training (stale)
        stale, values, why = policy.is_stale(apartment), "saved policy", None
    else:
        policy, values, stale, why = solve(apartment).policy, "exact solution", False, why_exact
    scene = build_scene(apartment, policy, f"the {values}" if path is None else f"the {values} {path}")
    return DrawReport(apartment, policy, values, path, why, stale, scene, saved_of)
