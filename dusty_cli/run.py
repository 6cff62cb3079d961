"""The run layer: each command's work as one function that returns one frozen report.

Between the command line (which parses, calls one of these, renders the report
and maps errors to exit codes) and the library (loader, trainer, solver,
policy). Nothing here prints or exits, and nothing here formats text for
people: renderers read the reports. The Python API (``dusty_cli.api``) calls
the same functions, so a script gets exactly what a command computes.

Inputs are what a command line parses into: an apartment (a loaded
``Apartment`` or a path), the settings given as flags or keyword arguments
(``None`` means not given: the file's ``training`` section, then the default,
decides), and plain options.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dusty_cli.apartment import Apartment, load_apartment
from dusty_cli.errors import DustyError, PolicyError, UsageError
from dusty_cli.names import find_room, suggestion
from dusty_cli.policy import Policy, PolicyNotFound, Route, load_policy, save_policy, summary_rooms
from dusty_cli.settings import Settings, resolve
from dusty_cli.solver import OPTIMAL_TOLERANCE, Convergence, Solution, compare, solve as exact_solution
from dusty_cli.trainer import Training, check_window, train as train_q
from dusty_cli.values import normalize

ProgressFactory = Callable[[int], Callable[[int], None]]
"""Given the episodes a run will make at most, a callback told the episodes done after each check."""

ROUTES_ROOMS = 1000
"""Above this many rooms, a report carries routes from a few rooms only, unless every route is asked for."""


def apartment_of(apartment: Apartment | str | Path) -> Apartment:
    """The apartment itself, or the one loaded from a path (with every check of the loader)."""
    return apartment if isinstance(apartment, Apartment) else load_apartment(apartment)


def settings_for(apartment: Apartment, flags: Mapping[str, Any] | None = None) -> Settings:
    """The settings of a run on ``apartment``: ``flags`` over its file's training section over the defaults."""
    return resolve(flags, apartment.training, apartment.training_places, apartment.source)


# ----------------------------------------------------------------------------
# show


@dataclass(frozen=True)
class ShowReport:
    """What dusty understood of an apartment file, and the settings its training section resolves to."""

    apartment: Apartment
    settings: Settings


def show(apartment: Apartment | str | Path) -> ShowReport:
    """Check an apartment file as ``train`` would, the training section's combination included."""
    checked = apartment_of(apartment)
    return ShowReport(checked, settings_for(checked))


# ----------------------------------------------------------------------------
# train


@dataclass(frozen=True)
class Advice:
    """What to try when training was not good enough, computed from the run and the apartment."""

    episodes: int
    """Episodes to try (at least twice the episodes run)."""
    max_steps: int
    """Moves per episode to try (enough to cross the apartment to its farthest dust a few times)."""
    reason: str
    """Why advice is given: 'not optimal' or 'cap reached'."""


@dataclass(frozen=True)
class TrainReport:
    """One training run: what was trained on, how, what was learned and how good it is."""

    apartment: Apartment
    settings: Settings
    policy: Policy
    training: Training
    window: int
    """Episodes per check window (early stopping, learning curve, progress)."""
    exact: Solution | None
    """The exact solution the run was compared with; None when no comparison was asked for."""
    convergence: Convergence | None
    advice: Advice | None
    saved_to: str | None
    """Where the policy was saved, or None when nothing was saved."""
    replaced: str | None
    """The apartment of the policy that the save replaced, when it was another apartment's."""


def train(
    apartment: Apartment | str | Path,
    flags: Mapping[str, Any] | None = None,
    *,
    kernel: str = "auto",
    progress: ProgressFactory | None = None,
    save_to: str | Path | None = None,
    compare_exact: bool = True,
) -> TrainReport:
    """Train one run; compare it with the exact solution (``compare_exact``) and save it (``save_to``).

    The policy is saved only once training has finished: Ctrl-C before that changes no file.
    """
    apartment = apartment_of(apartment)
    settings = settings_for(apartment, flags)
    rewards = apartment.rewards
    exact = exact_solution(rewards, settings.gamma) if compare_exact else None
    training = train_q(
        rewards, settings, kernel=kernel,
        reference=normalize(exact.q) if exact is not None else None,
        progress=progress(settings.episodes) if progress is not None else None,
    )  # fmt: skip
    convergence = compare(rewards, training.q, exact.q, training.episodes, apartment.dusty) if exact is not None else None
    policy = Policy.from_training(apartment, training, settings, convergence)
    replaced = None
    if save_to is not None:
        replaced = _other_apartment(save_to, apartment)
        save_policy(policy, save_to)
    return TrainReport(
        apartment=apartment, settings=settings, policy=policy, training=training,
        window=check_window(settings, rewards.n_rooms), exact=exact, convergence=convergence,
        advice=advice(apartment, settings, training, convergence),
        saved_to=str(save_to) if save_to is not None else None, replaced=replaced,
    )  # fmt: skip


def _other_apartment(path: str | Path, apartment: Apartment) -> str | None:
    """The name of the apartment the policy at ``path`` was trained on, if it is not ``apartment``."""
    try:
        previous = load_policy(path)
    except DustyError:
        return None  # nothing there, or nothing worth naming: the save replaces it either way
    if previous.digest == apartment.digest or previous.source == apartment.source:
        return None
    return previous.apartment


def advice(apartment: Apartment, settings: Settings, training: Training, convergence: Convergence | None) -> Advice | None:
    """Advice when not every room that can reach dust is optimal, or early stopping reached its cap."""
    capped = settings.until_converged and not training.stopped_early
    if convergence is None or (convergence.all_optimal and not capped):
        return None
    distance = max(1, farthest_dust(apartment))
    episodes = max(2 * training.episodes, 20 * len(apartment.rooms) * distance)
    max_steps = max(settings.max_steps, 4 * distance * max(1, len(apartment.rooms) // max(1, len(apartment.dusty))))
    return Advice(
        episodes=_round_up(episodes), max_steps=_round_up(max_steps),
        reason="cap reached" if capped and convergence.all_optimal else "not optimal",
    )  # fmt: skip


def _round_up(value: int) -> int:
    """``value`` rounded up to two significant digits, so advice reads like a person's."""
    scale = 10 ** max(0, len(str(value)) - 2)
    return -(-value // scale) * scale


def farthest_dust(apartment: Apartment) -> int:
    """The most doors between any room that can reach dust and its nearest dusty room (breadth-first)."""
    rewards = apartment.rewards
    indptr, target = rewards.indptr.tolist(), rewards.target.tolist()
    distance = [-1] * rewards.n_rooms
    frontier = list(apartment.dusty)
    for room in frontier:
        distance[room] = 0
    steps = 0
    while frontier:
        steps += 1
        following = []
        for room in frontier:
            for other in target[indptr[room] : indptr[room + 1]]:  # doors go both ways: out is also in
                if distance[other] < 0:
                    distance[other] = steps
                    following.append(other)
        frontier = following
    return max(distance)


@dataclass(frozen=True)
class SeedsReport:
    """Several runs on streams spawned from one seed, each compared with the exact solution."""

    apartment: Apartment
    settings: Settings
    runs: tuple[Convergence, ...]
    curves: tuple[tuple[tuple[int, float], ...], ...]
    """Each run's learning curve: (episodes run, largest error) per check window."""

    @property
    def optimal_runs(self) -> int:
        return sum(run.all_optimal for run in self.runs)


def train_seeds(
    apartment: Apartment | str | Path, flags: Mapping[str, Any] | None, count: int, *, kernel: str = "auto"
) -> SeedsReport:
    """``count`` runs; run i uses ``SeedSequence(seed).spawn(count)[i]``. Nothing is saved."""
    apartment = apartment_of(apartment)
    settings = settings_for(apartment, flags)
    exact = exact_solution(apartment.rewards, settings.gamma).q
    reference = normalize(exact)
    runs, curves = [], []
    for child in spawned(settings.seed, count):
        training = train_q(apartment.rewards, settings, reference=reference, seed=child, kernel=kernel)
        runs.append(compare(apartment.rewards, training.q, exact, training.episodes, apartment.dusty))
        curves.append(training.curve)
    return SeedsReport(apartment, settings, tuple(runs), tuple(curves))


def spawned(seed: int, count: int):
    """The streams ``SeedSequence(seed).spawn(count)`` gives, made one at a time (memory stays flat)."""
    for index in range(count):
        yield spawned_child(seed, index)


def spawned_child(seed: int, index: int) -> np.random.SeedSequence:
    """Stream ``index`` of ``SeedSequence(seed).spawn(count)``, for any count above ``index``, made alone.

    A spawned child depends only on the parent and its index, not on how many siblings were spawned.
    """
    parent = np.random.SeedSequence(seed)
    return np.random.SeedSequence(parent.entropy, spawn_key=(*parent.spawn_key, index), pool_size=parent.pool_size)


# ----------------------------------------------------------------------------
# sweep


@dataclass(frozen=True)
class RunResult:
    """One run of a sweep: run ``seed_index`` of ``count`` on streams spawned from the settings' seed."""

    settings: Settings
    seed_index: int
    steps: int
    """Moves made (Q updates)."""
    episodes: int
    """Episodes run (fewer than the settings' episodes when training stopped early)."""
    stopped_early: bool
    convergence: Convergence


def sweep_run(
    apartment: Apartment | str | Path, flags: Mapping[str, Any] | None, seed_index: int, count: int,
    *, kernel: str = "auto", exact: np.ndarray | None = None,
) -> RunResult:
    """Run ``seed_index`` of ``train --seeds count``: the same stream, so the same numbers, as that run.

    ``exact`` is the exact table of the apartment at the settings' gamma, when the caller has it already.
    """  # fmt: skip
    if not 0 <= seed_index < count:
        raise UsageError(f"seed index {seed_index} is not one of the {count} runs (0 to {count - 1})")
    apartment = apartment_of(apartment)
    settings = settings_for(apartment, flags)
    if exact is None:
        exact = exact_solution(apartment.rewards, settings.gamma).q
    child = spawned_child(settings.seed, seed_index)
    training = train_q(apartment.rewards, settings, reference=normalize(exact), seed=child, kernel=kernel)
    convergence = compare(apartment.rewards, training.q, exact, training.episodes, apartment.dusty)
    return RunResult(settings, seed_index, training.steps, training.episodes, training.stopped_early, convergence)


def sweep(
    path: str | Path,
    *,
    out: str | Path | None = None,
    jobs: int | None = None,
    scheduler: Any = None,
    kernel: str = "auto",
    progress: ProgressFactory | None = None,
    check: bool = False,
) -> SweepReport:
    """Run the sweep file at ``path`` (only the runs its results file lacks) and summarize it.

    ``jobs`` local processes (default: every core), or the Dask scheduler at ``scheduler`` (an address,
    or a ``distributed.Client``). With ``check``, the file is only loaded and checked: nothing runs.
    """
    from dusty_cli import sweep as sweeps

    plan = sweeps.load_sweep(path)
    results = Path(out) if out is not None else sweeps.default_out(plan.source)
    if check:
        return SweepReport(plan, str(results), None, sweeps.count_done(plan, results), 0, None)
    ran, skipped = sweeps.execute(
        plan, results, engine=sweeps.engine_for(jobs, scheduler), kernel=kernel, progress=progress
    )
    return SweepReport(plan, str(results), str(sweeps.times_path(results)), skipped, ran,
                       sweeps.summarize(plan, results))  # fmt: skip


@dataclass(frozen=True)
class SweepReport:
    """A sweep: what it plans, where its results are, and the summary per settings combination."""

    plan: Any
    """The loaded sweep file (``dusty_cli.sweep.SweepPlan``)."""
    results: str
    times: str | None
    skipped: int
    """Runs already in the results file, not run again."""
    ran: int
    summary: Any
    """One ``dusty_cli.sweep.CombinationSummary`` per combination (a tuple), or None when only checked."""


# ----------------------------------------------------------------------------
# solve


@dataclass(frozen=True)
class SolveReport:
    """The exact table of an apartment, as a policy whose ties are judged at ``OPTIMAL_TOLERANCE``."""

    apartment: Apartment
    settings: Settings
    policy: Policy
    solution: Solution


def solve(apartment: Apartment | str | Path, flags: Mapping[str, Any] | None = None) -> SolveReport:
    apartment = apartment_of(apartment)
    settings = settings_for(apartment, flags)
    solution = exact_solution(apartment.rewards, settings.gamma)
    policy = Policy.from_values(apartment, solution.q, settings, tie_tolerance=OPTIMAL_TOLERANCE)
    return SolveReport(apartment, settings, policy, solution)


# ----------------------------------------------------------------------------
# route


@dataclass(frozen=True)
class RouteReport:
    """Greedy routes read from a policy: from one room, or from every room (a few above ``ROUTES_ROOMS``)."""

    policy: Policy
    routes: tuple[Route, ...]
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
        index = find_room(policy.rooms, start)
        if index is None:
            raise UnknownRoom(start, suggestion(start, policy.rooms))
        return RouteReport(policy, (policy.route(index),), True, stale, trained_now)
    starts = range(policy.n_rooms) if all_routes or policy.n_rooms <= ROUTES_ROOMS else summary_rooms(policy.n_rooms)
    return RouteReport(policy, tuple(policy.route(room) for room in starts), False, stale, trained_now)


class UnknownRoom(UsageError):
    """A room name matches no room of the policy; ``hint`` names the closest and the rooms."""

    def __init__(self, name: str, hint: str) -> None:
        super().__init__(f"unknown room '{name}'; {hint}")
        self.name, self.hint = name, hint


__all__ = [
    "Advice", "PolicyError", "PolicyNotFound", "RouteReport", "RunResult", "SeedsReport", "ShowReport", "SolveReport",
    "SweepReport", "TrainReport", "UnknownRoom", "apartment_of", "route", "settings_for", "show", "solve", "sweep",
    "sweep_run", "train", "train_seeds",
]  # fmt: skip
