"""The sentences commands say besides their reports: what they wrote, whose policy, what went wrong.

Each takes the facts (a report, a path, a name) and returns one line; the command line prints it
or raises it as an error. Names and paths are printed as they are given: the printer escapes them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from dusty_cli.names import plural

if TYPE_CHECKING:
    from dusty_cli.learning.policy import Policy
    from dusty_cli.model.apartment import Apartment
    from dusty_cli.run.picture import DrawReport, PolicyOfAnotherApartment
    from dusty_cli.run.training import TrainReport


def stale_text(policy: Policy) -> str:
    """The warning for a policy whose apartment file changed since training."""
    source = policy.source
    return f"the policy is stale: {source} changed since training; retrain with 'dusty train {source}'"


def missing_policy_text(path: str, example: str | None, default: bool) -> str:
    """No policy file at ``path``: how to make one (``example``: an apartment file to name, if any)."""
    out = "" if default else f" --out {path}"
    return f"{path}: no saved policy here; train one first with 'dusty train {example or 'APARTMENT.yaml'}{out}'"


def unknown_start_text(name: str, hint: str) -> str:
    """``route --from NAME`` names no room of the policy."""
    return f"unknown room '{name}' for --from; {hint}"


def another_apartment_text(error: PolicyOfAnotherApartment, default: bool) -> str:
    """``draw --policy PATH``: the policy is of another apartment, or of other rooms."""
    source = error.apartment.source
    if error.rooms_differ:
        why = f"its rooms are not the rooms of {source} any more"
    else:
        why = f"it is the policy of {error.policy.apartment} ({error.policy.source}), not of {source}"
    train = f"dusty train {source}" + ("" if default else f" --out {error.path}")
    return f"{error.path}: {why}; train it with '{train}', or draw the exact values with --exact"


WHY_EXACT = {
    "no saved policy": "no saved policy",
    "unreadable": "the saved policy cannot be read",
    "other rooms": "the saved policy's rooms are not the file's rooms any more",
    "other rule": "the saved policy was trained with the other 'clean' rule",
}
"""Why the exact solution was drawn (``run.picture.WhyExact``), in words; 'other apartment' names it."""


def chart_text(command: str, chart: str, where: str) -> str:
    """Where a ``--plot`` chart went: 'dusty train: drew the learning curve to curve.svg'."""
    return f"dusty {command}: drew {chart} to {where}"


def drew_text(report: DrawReport, where: str) -> str:
    """What ``dusty draw`` drew, with whose values, and where it went."""
    if report.policy_path is not None:
        origin = f"the saved policy {report.policy_path}"
    elif report.why_exact is None or report.why_exact == "asked for":
        origin = "the exact solution"
    elif report.why_exact == "other apartment":
        origin = f"the exact solution (the saved policy is of {report.saved_of})"
    else:
        origin = f"the exact solution ({WHY_EXACT[report.why_exact]})"
    return f"dusty draw: drew {report.apartment.source} with the values of {origin} to {where}"


def wrote_apartment_text(path: str, apartment: Apartment) -> str:
    """What ``dusty init`` wrote."""
    return (
        f"Wrote {path}: {plural(len(apartment.rooms), 'room')}, {plural(len(apartment.doors), 'door')}. "
        f"Check it with 'dusty show {path}'."
    )


def generated_text(path: str, rooms: int, doors: int, dust: Sequence[str]) -> str:
    """What ``dusty generate --out`` wrote."""
    from dusty_cli.names import listing

    return f"Wrote {path}: {plural(rooms, 'room')}, {plural(doors, 'door')}, dust in {listing(list(dust))}."


def wrote_report_text(path: str, run: TrainReport) -> str:
    """What ``dusty report`` wrote (and where the policy went, when it was saved)."""
    saved = f"; policy saved to {run.saved_to}" if run.saved_to else ""
    return f"dusty report: wrote {path} ({run.apartment.name}){saved}"
