"""``dusty train``'s work: one run, compared with the exact solution and saved (several runs on spawned seeds:
``training_seeds``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

from dusty_cli.learning.policy import Policy, trained_on
from dusty_cli.learning.policy_file import peek_apartment, policy_file_text, save_policy
from dusty_cli.learning.solver import (
    Convergence,
    Solution,
    reference,
)
from dusty_cli.learning.solver import solve as exact_solution
from dusty_cli.learning.tours import judge, shortest_tours
from dusty_cli.learning.trainer import Training, check_window
from dusty_cli.learning.trainer import train as train_q
from dusty_cli.learning.values import max_error, normalize
from dusty_cli.model.apartment import Apartment
from dusty_cli.model.settings import Settings
from dusty_cli.model.tour import task_of, with_clean
from dusty_cli.reading.outputs import Output, write_outputs
from dusty_cli.run.common import ProgressFactory, apartment_of, settings_for


@dataclass(frozen=True)
class Advice:
    """What to try when training was not good enough, computed from the run and the apartment."""

    episodes: int
    """Episodes to try (at least twice the episodes run)."""
    max_steps: int
    """Moves per episode to try (enough to cross the apartment to its farthest dust a few times)."""
    reason: str
    """Why advice is given: 'not optimal' or 'cap reached'."""
    alpha_decay: bool = False
    """The floor slips and alpha is constant: its updates never settle, a decaying alpha would."""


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
    """Routes judged against Q*; ``max_error`` (and the learning curve) against ``reference``."""
    advice: Advice | None
    saved_to: str | None
    """Where the policy was saved, or None when nothing was saved."""
    replaced: str | None
    """The apartment of the policy that the save replaced, when it was another apartment's."""
    reference: str = "Q*"
    """The table the learner converges to, which the errors are measured against (``solver.reference``)."""


def train(
    apartment: Apartment | str | Path,
    flags: Mapping[str, Any] | None = None,
    *,
    kernel: str = "auto",
    progress: ProgressFactory | None = None,
    save_to: str | Path | None = None,
    compare_exact: bool = True,
    clean: str | None = None,
) -> TrainReport:
    """Train one run; compare it with the exact solution (``compare_exact``) and save it (``save_to``).

    ``clean`` (``first`` or ``all``) replaces the file's rule. The policy is saved only once training
    has finished: Ctrl-C before that changes no file.
    """
    apartment = with_clean(apartment_of(apartment), clean)
    settings = settings_for(apartment, flags)
    task = task_of(apartment)
    rewards = task.rewards
    exact = exact_solution(rewards, settings.gamma, slip=task.slip) if compare_exact else None
    own, name = reference(rewards, settings, task.slip, q_star=exact) if exact is not None else (None, "Q*")
    training = train_q(
        rewards,
        settings,
        kernel=kernel,
        slip=task.slip,
        reference=normalize(own.q) if own is not None else None,
        progress=progress(settings.episodes) if progress is not None else None,
        starts=task.starts,
    )
    convergence = None
    if exact is not None:
        convergence = judge(apartment, training.q, exact.q, training.episodes)
        if own is not None and own is not exact:
            convergence = replace(convergence, max_error=max_error(normalize(training.q), normalize(own.q)))
    shortest = shortest_tours(apartment.tour, exact.q) if exact is not None and apartment.clean == "all" else None
    policy = Policy.from_values(
        apartment,
        training.q,
        settings,
        steps=training.steps,
        episodes=training.episodes,
        quality=MappingProxyType(convergence.as_dict()) if convergence is not None else None,
        shortest=shortest,
    )
    replaced = None
    if save_to is not None:
        replaced = _other_apartment(save_to, apartment)
        save_policy(policy, save_to)
    return TrainReport(
        apartment=apartment,
        settings=settings,
        policy=policy,
        training=training,
        window=check_window(settings, rewards.n_rooms),
        exact=exact,
        convergence=convergence,
        advice=advice(apartment, settings, training, convergence),
        saved_to=str(save_to) if save_to is not None else None,
        replaced=replaced,
        reference=name,
    )


def save(report: TrainReport, to: Output, also: Sequence[tuple[Output, str | bytes]] = ()) -> TrainReport:
    """Save ``report``'s policy to ``to`` together with the outputs ``also`` (a chart): every file is
    written, or none is (``outputs.write_outputs``). Check them first with ``outputs.check_outputs``."""
    replaced = _other_apartment(to.path, report.apartment)
    write_outputs([(to, policy_file_text(report.policy)), *also])
    return replace(report, saved_to=str(to.path), replaced=replaced)


def _other_apartment(path: str | Path, apartment: Apartment) -> str | None:
    """The name of the apartment the policy at ``path`` was trained on, if it is not ``apartment``
    (``trained_on``: the same file, edited since, is the same apartment)."""
    previous = peek_apartment(path)
    if previous is None or not isinstance(previous.get("name"), str):
        return None  # nothing there, or nothing worth naming: the save replaces it either way
    recorded = previous.get("path") or previous.get("source")
    if trained_on(previous.get("sha256"), recorded if isinstance(recorded, str) else None, apartment):
        return None
    return str(previous["name"])


def advice(
    apartment: Apartment, settings: Settings, training: Training, convergence: Convergence | None
) -> Advice | None:
    """Advice when not every room that can reach dust is optimal, or early stopping reached its cap."""
    capped = settings.until_converged and not training.stopped_early
    if convergence is None or (convergence.all_optimal and not capped):
        return None
    distance = max(1, farthest_dust(apartment))
    episodes = max(2 * training.episodes, 20 * len(apartment.rooms) * distance)
    max_steps = max(settings.max_steps, 4 * distance * max(1, len(apartment.rooms) // max(1, len(apartment.dusty))))
    return Advice(
        episodes=round_up(episodes),
        max_steps=round_up(max_steps),
        reason="cap reached" if capped and convergence.all_optimal else "not optimal",
        alpha_decay=bool(apartment.slip) and settings.alpha_decay == "none",
    )


def round_up(value: int) -> int:
    """``value`` rounded up to two significant digits, so advice reads like a person's."""
    scale = 10 ** max(0, len(str(value)) - 2)
    return int(-(-value // scale) * scale)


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
