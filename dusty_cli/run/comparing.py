"""``dusty compare``'s work: several learners over the same spawned streams."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from dusty_cli.learning.seeds import train_each
from dusty_cli.learning.solver import reference
from dusty_cli.learning.solver import solve as exact_solution
from dusty_cli.learning.tours import judge
from dusty_cli.learning.trainer import check_window
from dusty_cli.learning.values import max_error, normalize
from dusty_cli.model.apartment import Apartment
from dusty_cli.model.settings import Learner, Settings
from dusty_cli.model.tour import task_of, with_clean
from dusty_cli.run.common import apartment_of, settings_for, spawned


@dataclass(frozen=True, eq=False)
class LearnerRuns:
    """One learner's runs in a comparison: per run, in arrays (memory stays small whatever the count)."""

    learner: str
    reference: str
    """The table this learner converges to (``solver.reference``), which ``max_error`` is measured against."""
    max_error: np.ndarray
    """Per run: the largest error of its final normalized table against its own reference."""
    max_error_q_star: np.ndarray
    """Per run: the same against Q*."""
    optimal_rooms: np.ndarray
    """Per run: rooms that can reach dust whose greedy move is optimal (against Q*)."""
    episodes_run: np.ndarray
    """Per run: episodes it ran (fewer than the cap when ``until_converged`` stopped it)."""
    mean_return: np.ndarray
    """Per run: its discounted return per episode over the training (``Training.earned / episodes``)."""
    curves: tuple[tuple[tuple[int, float], ...], ...] | None = None
    """Per run: its learning curve against its own reference, when ``keep_curves`` asked for them."""

    def numbers(self, index: int) -> dict[str, float | int]:
        return {
            "max_error": float(self.max_error[index]),
            "max_error_q_star": float(self.max_error_q_star[index]),
            "optimal_rooms": int(self.optimal_rooms[index]),
            "episodes_run": int(self.episodes_run[index]),
            "mean_return": float(self.mean_return[index]),
        }


@dataclass(frozen=True, eq=False)
class CompareReport:
    """Several learners on one apartment and settings, each over the same ``count`` spawned streams."""

    apartment: Apartment
    settings: Settings
    """The settings every learner ran with (but for its ``learner``)."""
    count: int
    reaching_rooms: int
    """Rooms that can reach dust (what 'optimal from every room' counts)."""
    cannot_reach: int
    window: int
    """Episodes per check window (early stopping)."""
    learners: tuple[LearnerRuns, ...]

    def optimal_runs(self, runs: LearnerRuns) -> int:
        """Runs of ``runs`` whose greedy route is optimal from every room that can reach dust."""
        return int(np.count_nonzero(runs.optimal_rooms == self.reaching_rooms))


def compare_learners(
    apartment: Apartment | str | Path,
    flags: Mapping[str, Any] | None,
    learners: tuple[str, ...],
    count: int,
    *,
    kernel: str = "auto",
    keep_curves: bool = False,
    clean: str | None = None,
) -> CompareReport:
    """Each of ``learners`` over ``count`` runs; run i of every learner uses ``SeedSequence(seed).spawn(count)[i]``.

    With ``keep_curves``, every run records its learning curve against the learner's own reference.
    ``clean`` (``first`` or ``all``) replaces the file's rule.
    """
    apartment = with_clean(apartment_of(apartment), clean)
    base = settings_for(apartment, flags)
    task = task_of(apartment)
    rewards, slip = task.rewards, task.slip
    q_star = exact_solution(rewards, base.gamma, slip=slip)
    exact = normalize(q_star.q)
    results, judged = [], None
    for learner in learners:
        settings = replace(base, learner=Learner(learner))
        own, name = reference(rewards, settings, slip, q_star=q_star)
        own_normalized = normalize(own.q)
        own_errors, q_star_errors, returns = np.zeros(count), np.zeros(count), np.zeros(count)
        optimal, episodes = np.zeros(count, dtype=np.int64), np.zeros(count, dtype=np.int64)
        curves = []
        runs = train_each(
            rewards,
            settings,
            spawned(settings.seed, count),
            count,
            slip=slip,
            kernel=kernel,
            returns=True,
            reference=own_normalized if keep_curves else None,
            starts=task.starts,
        )
        for index, training in enumerate(runs):
            if keep_curves:
                curves.append(training.curve)
            judged = judge(apartment, training.q, q_star.q, training.episodes)
            learned = normalize(training.q)
            own_errors[index], q_star_errors[index] = max_error(learned, own_normalized), max_error(learned, exact)
            optimal[index], episodes[index] = judged.optimal_rooms, training.episodes
            returns[index] = training.earned / training.episodes
        kept = tuple(curves) if keep_curves else None
        results.append(
            LearnerRuns(str(settings.learner), name, own_errors, q_star_errors, optimal, episodes, returns, kept)
        )
    assert judged is not None  # at least one learner and one run
    window = check_window(base, rewards.n_rooms)
    return CompareReport(apartment, base, count, judged.reaching_rooms, judged.cannot_reach, window, tuple(results))
