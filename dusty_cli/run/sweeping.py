"""One run of a sweep: run i of ``train --seeds``, made alone (``dusty_cli.sweeps`` makes many)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dusty_cli.errors import UsageError
from dusty_cli.learning.solver import (
    Convergence,
    reference,
)
from dusty_cli.learning.solver import solve as exact_solution
from dusty_cli.learning.tours import judge
from dusty_cli.learning.trainer import train as train_q
from dusty_cli.learning.values import max_error, normalize
from dusty_cli.model.apartment import Apartment
from dusty_cli.model.settings import Settings
from dusty_cli.model.tour import task_of, with_clean
from dusty_cli.run.common import apartment_of, settings_for, spawned_child


@dataclass(frozen=True)
class RunResult:
    """One run of a sweep: run ``seed_index`` of ``train --seeds`` on streams spawned from the settings' seed."""

    settings: Settings
    seed_index: int
    steps: int
    """Moves made."""
    episodes: int
    """Episodes run (fewer than the settings' episodes when training stopped early)."""
    stopped_early: bool
    max_error: float
    """The largest error of the final normalized table against the table its learner converges to
    (``solver.reference``), as ``train --seeds`` reports it."""
    convergence: Convergence
    """The comparison with Q* (its ``max_error`` is against Q*)."""


def references(apartment: Apartment, settings: Settings) -> tuple[np.ndarray, np.ndarray]:
    """What a run is judged against: Q* (raw) and its learner's own reference (normalized)."""
    task = task_of(apartment)
    solved = exact_solution(task.rewards, settings.gamma, slip=task.slip)
    own = normalize(reference(task.rewards, settings, task.slip, q_star=solved)[0].q)
    return solved.q, own


def sweep_run(
    apartment: Apartment | str | Path,
    flags: Mapping[str, Any] | None,
    seed_index: int,
    count: int,
    *,
    kernel: str = "auto",
    judged_by: tuple[np.ndarray, np.ndarray] | None = None,
    clean: str | None = None,
) -> RunResult:
    """Run ``seed_index`` of ``train --seeds count``: the same stream, so the same numbers, as that run.

    ``judged_by`` is ``references(apartment, settings)``, when the caller has it already (a sweep
    makes many runs of one apartment and settings).
    """
    if not 0 <= seed_index < count:
        raise UsageError(f"seed index {seed_index} is not one of the {count} runs (0 to {count - 1})")
    apartment = with_clean(apartment_of(apartment), clean)
    settings = settings_for(apartment, flags)
    exact, own = judged_by if judged_by is not None else references(apartment, settings)
    child = spawned_child(settings.seed, seed_index)
    task = task_of(apartment)
    training = train_q(
        task.rewards, settings, slip=task.slip, reference=own, seed=child, kernel=kernel, starts=task.starts
    )
    judged = judge(apartment, training.q, exact, training.episodes)
    return RunResult(
        settings,
        seed_index,
        training.steps,
        training.episodes,
        training.stopped_early,
        max_error(normalize(training.q), own),
        judged,
    )
