"""``dusty train --seeds N``'s work: several runs on streams spawned from one seed, each compared with the
exact solution; nothing is saved. Apart from ``training`` so that one run imports none of this."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dusty_cli.learning.seeds import train_each
from dusty_cli.learning.tours import judge
from dusty_cli.learning.trainer import check_window
from dusty_cli.learning.values import max_error, normalize
from dusty_cli.model.apartment import Apartment
from dusty_cli.model.settings import Settings
from dusty_cli.model.tour import task_of, with_clean
from dusty_cli.run.common import apartment_of, settings_for, spawned
from dusty_cli.run.sweeping import references


@dataclass(frozen=True, eq=False)
class SeedsReport:
    """Several runs on streams spawned from one seed, each compared with the exact solution.

    Per run it keeps four numbers in arrays (memory stays small whatever the count), and the
    learning curves only when they were asked for.
    """

    apartment: Apartment
    settings: Settings
    max_error: np.ndarray
    """Per run: the largest error of its final table against the exact one."""
    optimal_rooms: np.ndarray
    """Per run: rooms that can reach dust whose greedy move is optimal."""
    episodes_run: np.ndarray
    """Per run: episodes it ran (fewer than the cap when it stopped early)."""
    reaching_rooms: int
    """Rooms that can reach dust (the same for every run: it depends on the exact solution only)."""
    cannot_reach: int
    curves: tuple[tuple[tuple[int, float], ...], ...] | None
    """Each run's learning curve, when ``keep_curves`` asked for them."""
    window: int
    """Episodes per check window (early stopping, learning curve), the same for every run."""

    @property
    def count(self) -> int:
        return len(self.max_error)

    @property
    def optimal_runs(self) -> int:
        """Runs whose greedy route is optimal from every room that can reach dust."""
        return int(np.count_nonzero(self.optimal_rooms == self.reaching_rooms))

    def numbers(self, index: int) -> dict[str, float | int]:
        """Run ``index``'s numbers, with the keys of ``Convergence.as_dict``."""
        return {
            "max_error": float(self.max_error[index]),
            "optimal_rooms": int(self.optimal_rooms[index]),
            "rooms": self.reaching_rooms,
            "cannot_reach": self.cannot_reach,
            "episodes_run": int(self.episodes_run[index]),
        }


def train_seeds(
    apartment: Apartment | str | Path,
    flags: Mapping[str, Any] | None,
    count: int,
    *,
    kernel: str = "auto",
    keep_curves: bool = False,
    clean: str | None = None,
) -> SeedsReport:
    """``count`` runs; run i uses ``SeedSequence(seed).spawn(count)[i]``. Nothing is saved."""
    apartment = with_clean(apartment_of(apartment), clean)
    settings = settings_for(apartment, flags)
    exact, own = references(apartment, settings)
    task = task_of(apartment)
    errors, optimal, episodes = np.zeros(count), np.zeros(count, dtype=np.int64), np.zeros(count, dtype=np.int64)
    curves = []
    judged = None
    runs = train_each(
        task.rewards,
        settings,
        spawned(settings.seed, count),
        count,
        slip=task.slip,
        reference=own,
        kernel=kernel,
        starts=task.starts,
    )
    for index, training in enumerate(runs):
        judged = judge(apartment, training.q, exact, training.episodes)
        errors[index], optimal[index], episodes[index] = (
            max_error(normalize(training.q), own),
            judged.optimal_rooms,
            training.episodes,
        )
        if keep_curves:
            curves.append(training.curve)
    assert judged is not None  # count >= 1
    return SeedsReport(
        apartment,
        settings,
        errors,
        optimal,
        episodes,
        judged.reaching_rooms,
        judged.cannot_reach,
        tuple(curves) if keep_curves else None,
        check_window(settings, task.rewards.n_rooms),
    )
