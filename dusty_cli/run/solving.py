"""``dusty solve``'s work: the exact table, as a policy."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dusty_cli.learning.policy import Policy
from dusty_cli.learning.solver import (
    OPTIMAL_TOLERANCE,
    Solution,
)
from dusty_cli.learning.solver import solve as exact_solution
from dusty_cli.learning.tours import shortest_tours
from dusty_cli.model.apartment import Apartment
from dusty_cli.model.settings import Settings
from dusty_cli.model.tour import task_of, with_clean
from dusty_cli.run.common import apartment_of, settings_for


@dataclass(frozen=True)
class SolveReport:
    """The exact table of an apartment, as a policy whose ties are judged at ``OPTIMAL_TOLERANCE``."""

    apartment: Apartment
    settings: Settings
    policy: Policy
    solution: Solution


def solve(
    apartment: Apartment | str | Path, flags: Mapping[str, Any] | None = None, *, clean: str | None = None
) -> SolveReport:
    """The exact solution; ``clean`` (``first`` or ``all``) replaces the file's rule."""
    apartment = with_clean(apartment_of(apartment), clean)
    settings = settings_for(apartment, flags)
    task = task_of(apartment)
    solution = exact_solution(task.rewards, settings.gamma, slip=task.slip)
    shortest = shortest_tours(apartment.tour, solution.q) if apartment.clean == "all" else None
    policy = Policy.from_values(apartment, solution.q, settings, tie_tolerance=OPTIMAL_TOLERANCE, shortest=shortest)
    return SolveReport(apartment, settings, policy, solution)
