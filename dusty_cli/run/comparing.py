"""``dusty compare``'s work: several learners over the same spawned streams."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from dusty_cli.learning.seeds import in_processes, workers_for
from dusty_cli.learning.solver import Convergence, Solution, reference_epsilon, reference_name
from dusty_cli.learning.solver import solve as exact_solution
from dusty_cli.learning.tours import judge
from dusty_cli.learning.trainer import Training, check_window, train
from dusty_cli.learning.values import max_error, normalize
from dusty_cli.model.apartment import Apartment
from dusty_cli.model.rewards import Rewards
from dusty_cli.model.settings import Learner, Settings
from dusty_cli.model.tour import task_of, with_clean
from dusty_cli.run.common import apartment_of, settings_for, spawned_child

if TYPE_CHECKING:
    from dusty_cli.learning.solver import Slip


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
    jobs: int | None = None,
) -> CompareReport:
    """Each of ``learners`` over ``count`` runs; run i of every learner uses ``SeedSequence(seed).spawn(count)[i]``.

    With ``keep_curves``, every run records its learning curve against the learner's own reference.
    ``clean`` (``first`` or ``all``) replaces the file's rule. ``jobs``: the processes that share the runs
    and the exact solutions (default: ``seeds.workers_for`` of all the runs); the report is the same for any.
    """
    apartment = with_clean(apartment_of(apartment), clean)
    base = settings_for(apartment, flags)
    task = task_of(apartment)
    every = tuple(replace(base, learner=Learner(learner)) for learner in learners)
    epsilons = tuple(reference_epsilon(settings) for settings in every)
    if jobs is None:
        jobs = workers_for(base, count * len(every), task.rewards.n_rooms)
    work = _Work(task.rewards, base.gamma, task.slip, every, {"kernel": kernel, "starts": task.starts})
    tables = _Tables(apartment)
    if keep_curves:  # every run measures its learning curve against its reference: solve them first
        solves = [_Item(epsilon) for epsilon in dict.fromkeys((0.0, *epsilons))]
        for item, solved in zip(solves, in_processes(_do, work, solves, jobs), strict=True):
            assert isinstance(solved, Solution)
            tables.solved(item.epsilon, solved)
        work = replace(work, references=tuple(tables.own(epsilon) for epsilon in epsilons))
    runs = [_Runs(count) for _ in every]
    done_by = in_processes(_do, work, _items(epsilons, count, not keep_curves), jobs)
    for item, done in zip(_items(epsilons, count, not keep_curves), done_by, strict=True):
        if isinstance(done, Solution):  # a fixed point: it comes before the runs judged against it
            tables.solved(item.epsilon, done)
        else:
            runs[item.learner].add(item.index, done, tables, item.epsilon, keep_curves)
    judged = tables.judged
    assert judged is not None  # at least one learner and one run
    results = tuple(
        runs[i].report(str(settings.learner), reference_name(epsilons[i]), keep_curves)
        for i, settings in enumerate(every)
    )
    window = check_window(base, task.rewards.n_rooms)
    return CompareReport(apartment, base, count, judged.reaching_rooms, judged.cannot_reach, window, results)


@dataclass(frozen=True)
class _Item:
    """What one process does: solve the fixed point at ``epsilon`` (``solver.reference_epsilon``; 0 is
    Q*) when ``learner`` is -1, else run ``index`` of the ``learner``-th learner (whose fixed point that is)."""

    epsilon: float
    learner: int = -1
    index: int = 0


def _items(epsilons: tuple[float, ...], count: int, with_solves: bool) -> Iterator[_Item]:
    """Every learner's runs in order, each fixed point (Q* first) just before the first runs judged against it."""
    solved: set[float] = set()
    for learner, epsilon in enumerate(epsilons):
        for wanted in (0.0, epsilon):
            if with_solves and wanted not in solved:
                solved.add(wanted)
                yield _Item(wanted)
        for index in range(count):
            yield _Item(epsilon, learner, index)


@dataclass(frozen=True, eq=False)
class _Work:
    """What every item of a comparison shares (forked into each process, never pickled)."""

    rewards: Rewards
    gamma: float
    slip: Slip
    settings: tuple[Settings, ...]
    options: dict[str, Any]
    references: tuple[np.ndarray, ...] | None = None
    """Per learner, its normalized reference, when the runs record their learning curves."""


def _do(work: _Work, item: _Item) -> Solution | Training:
    """One item of a comparison, in whichever process runs it."""
    if item.learner < 0:
        return exact_solution(work.rewards, work.gamma, slip=work.slip, epsilon=item.epsilon)
    settings = work.settings[item.learner]
    return train(
        work.rewards,
        settings,
        slip=work.slip,
        seed=spawned_child(settings.seed, item.index),
        reference=None if work.references is None else work.references[item.learner],
        returns=True,
        **work.options,
    )


class _Tables:
    """The fixed points solved so far, and the last run's judgement (its rooms that can reach dust)."""

    def __init__(self, apartment: Apartment) -> None:
        self.apartment = apartment
        self.q_star: np.ndarray | None = None
        self.normalized: dict[float, np.ndarray] = {}
        self.judged: Convergence | None = None

    def solved(self, epsilon: float, solution: Solution) -> None:
        if epsilon == 0.0:
            self.q_star = solution.q
        self.normalized[epsilon] = normalize(solution.q)

    def own(self, epsilon: float) -> np.ndarray:
        """The normalized fixed point at ``epsilon`` (Q* at 0)."""
        return self.normalized[epsilon]

    def judge(self, training: Training) -> Convergence:
        assert self.q_star is not None, "Q* is solved before the first run comes back"
        self.judged = judge(self.apartment, training.q, self.q_star, training.episodes)
        return self.judged


class _Runs:
    """One learner's per-run numbers as they come back, in arrays."""

    def __init__(self, count: int) -> None:
        self.own_errors, self.q_star_errors, self.returns = np.zeros(count), np.zeros(count), np.zeros(count)
        self.optimal, self.episodes = np.zeros(count, dtype=np.int64), np.zeros(count, dtype=np.int64)
        self.curves: list[tuple[tuple[int, float], ...]] = []

    def add(self, index: int, training: Training, tables: _Tables, epsilon: float, keep_curve: bool) -> None:
        if keep_curve:
            self.curves.append(training.curve)
        judged = tables.judge(training)
        learned = normalize(training.q)
        self.own_errors[index] = max_error(learned, tables.own(epsilon))
        self.q_star_errors[index] = max_error(learned, tables.own(0.0))
        self.optimal[index], self.episodes[index] = judged.optimal_rooms, training.episodes
        self.returns[index] = training.earned / training.episodes

    def report(self, learner: str, reference: str, keep_curves: bool) -> LearnerRuns:
        kept = tuple(self.curves) if keep_curves else None
        return LearnerRuns(
            learner, reference, self.own_errors, self.q_star_errors, self.optimal, self.episodes, self.returns, kept
        )
