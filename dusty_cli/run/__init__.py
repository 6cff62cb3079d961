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
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from dusty_cli.errors import DustyError, PolicyError, UsageError
from dusty_cli.learning.policy import (
    Policy,
    PolicyNotFound,
    Route,
    load_policy,
    peek_apartment,
    save_policy,
    summary_rooms,
)
from dusty_cli.learning.solver import (
    OPTIMAL_TOLERANCE,
    Convergence,
    Solution,
    compare,
    reference,
)
from dusty_cli.learning.solver import solve as exact_solution
from dusty_cli.learning.trainer import Training, check_window
from dusty_cli.learning.trainer import train as train_q
from dusty_cli.learning.values import max_error, normalize
from dusty_cli.model.apartment import Apartment, load_apartment
from dusty_cli.model.settings import Settings, resolve
from dusty_cli.names import find_room, suggestion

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
) -> TrainReport:
    """Train one run; compare it with the exact solution (``compare_exact``) and save it (``save_to``).

    The policy is saved only once training has finished: Ctrl-C before that changes no file.
    """
    apartment = apartment_of(apartment)
    settings = settings_for(apartment, flags)
    rewards = apartment.rewards
    exact = exact_solution(rewards, settings.gamma, slip=apartment.slip) if compare_exact else None
    own, name = reference(rewards, settings, apartment.slip, q_star=exact) if exact is not None else (None, "Q*")
    training = train_q(
        rewards,
        settings,
        kernel=kernel,
        slip=apartment.slip,
        reference=normalize(own.q) if own is not None else None,
        progress=progress(settings.episodes) if progress is not None else None,
    )
    convergence = None
    if exact is not None:
        convergence = compare(rewards, training.q, exact.q, training.episodes, apartment.dusty)
        if own is not exact:
            convergence = replace(convergence, max_error=max_error(normalize(training.q), normalize(own.q)))
    policy = Policy.from_training(apartment, training, settings, convergence)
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


def _other_apartment(path: str | Path, apartment: Apartment) -> str | None:
    """The name of the apartment the policy at ``path`` was trained on, if it is not ``apartment``
    (the same file, edited since, is the same apartment)."""
    previous = peek_apartment(path)
    if previous is None or not isinstance(previous.get("name"), str):
        return None  # nothing there, or nothing worth naming: the save replaces it either way
    same_file = previous.get("path") == apartment.path if apartment.path else previous.get("source") == apartment.source
    if previous.get("sha256") == apartment.digest or same_file:
        return None
    return previous["name"]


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
        episodes=_round_up(episodes),
        max_steps=_round_up(max_steps),
        reason="cap reached" if capped and convergence.all_optimal else "not optimal",
        alpha_decay=bool(apartment.slip) and settings.alpha_decay == "none",
    )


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

    @property
    def count(self) -> int:
        return len(self.max_error)

    @property
    def optimal_runs(self) -> int:
        """Runs whose greedy route is optimal from every room that can reach dust."""
        return int(np.count_nonzero(self.optimal_rooms == self.reaching_rooms))

    def run(self, index: int) -> dict[str, float | int]:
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
) -> SeedsReport:
    """``count`` runs; run i uses ``SeedSequence(seed).spawn(count)[i]``. Nothing is saved."""
    apartment = apartment_of(apartment)
    settings = settings_for(apartment, flags)
    exact, own = references(apartment, settings)
    errors, optimal, episodes = np.zeros(count), np.zeros(count, dtype=np.int64), np.zeros(count, dtype=np.int64)
    curves = []
    judged = None
    for index, child in enumerate(spawned(settings.seed, count)):
        training = train_q(apartment.rewards, settings, slip=apartment.slip, reference=own, seed=child, kernel=kernel)
        judged = compare(apartment.rewards, training.q, exact, training.episodes, apartment.dusty)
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
    )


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
    solved = exact_solution(apartment.rewards, settings.gamma, slip=apartment.slip)
    own = normalize(reference(apartment.rewards, settings, apartment.slip, q_star=solved)[0].q)
    return solved.q, own


def sweep_run(
    apartment: Apartment | str | Path,
    flags: Mapping[str, Any] | None,
    seed_index: int,
    count: int,
    *,
    kernel: str = "auto",
    judged_by: tuple[np.ndarray, np.ndarray] | None = None,
) -> RunResult:
    """Run ``seed_index`` of ``train --seeds count``: the same stream, so the same numbers, as that run.

    ``judged_by`` is ``references(apartment, settings)``, when the caller has it already (a sweep
    makes many runs of one apartment and settings).
    """
    if not 0 <= seed_index < count:
        raise UsageError(f"seed index {seed_index} is not one of the {count} runs (0 to {count - 1})")
    apartment = apartment_of(apartment)
    settings = settings_for(apartment, flags)
    exact, own = judged_by if judged_by is not None else references(apartment, settings)
    child = spawned_child(settings.seed, seed_index)
    training = train_q(apartment.rewards, settings, slip=apartment.slip, reference=own, seed=child, kernel=kernel)
    judged = compare(apartment.rewards, training.q, exact, training.episodes, apartment.dusty)
    return RunResult(
        settings,
        seed_index,
        training.steps,
        training.episodes,
        training.stopped_early,
        max_error(normalize(training.q), own),
        judged,
    )


# ----------------------------------------------------------------------------
# compare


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

    def run(self, index: int) -> dict[str, float | int]:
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
) -> CompareReport:
    """Each of ``learners`` over ``count`` runs; run i of every learner uses ``SeedSequence(seed).spawn(count)[i]``.

    With ``keep_curves``, every run records its learning curve against the learner's own reference.
    """
    apartment = apartment_of(apartment)
    base = settings_for(apartment, flags)
    rewards, slip = apartment.rewards, apartment.slip
    q_star = exact_solution(rewards, base.gamma, slip=slip)
    exact = normalize(q_star.q)
    results, judged = [], None
    for learner in learners:
        settings = replace(base, learner=learner)
        own, name = reference(rewards, settings, slip, q_star=q_star)
        own_normalized = normalize(own.q)
        arrays = [
            np.zeros(count),
            np.zeros(count),
            np.zeros(count, dtype=np.int64),
            np.zeros(count, dtype=np.int64),
            np.zeros(count),
        ]
        curves = []
        for index, child in enumerate(spawned(settings.seed, count)):
            training = train_q(
                rewards,
                settings,
                slip=slip,
                seed=child,
                kernel=kernel,
                returns=True,
                reference=own_normalized if keep_curves else None,
            )
            if keep_curves:
                curves.append(training.curve)
            judged = compare(rewards, training.q, q_star.q, training.episodes, apartment.dusty)
            learned = normalize(training.q)
            row = (
                max_error(learned, own_normalized),
                max_error(learned, exact),
                judged.optimal_rooms,
                training.episodes,
                training.earned / training.episodes,
            )
            for values, value in zip(arrays, row):
                values[index] = value
        results.append(LearnerRuns(str(settings.learner), name, *arrays, tuple(curves) if keep_curves else None))
    assert judged is not None  # at least one learner and one run
    window = check_window(base, rewards.n_rooms)
    return CompareReport(apartment, base, count, judged.reaching_rooms, judged.cannot_reach, window, tuple(results))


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
    solution = exact_solution(apartment.rewards, settings.gamma, slip=apartment.slip)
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


# ----------------------------------------------------------------------------
# init


@dataclass(frozen=True)
class InitReport:
    """The apartment file ``init`` wrote, checked by the loader like any other."""

    path: str
    apartment: Apartment


def init(path: str | Path) -> InitReport:
    """Write the commented template to ``path``, which must not exist yet."""
    from dusty_cli.model.template import template
    from dusty_cli.reading.files import write_new

    where = str(path)
    target = Path(path)
    if target.exists() or target.is_symlink():
        raise DustyError(f"{where}: already exists; dusty init never overwrites a file, so choose another path")
    try:
        write_new(target, template(target))
    except FileExistsError:
        raise DustyError(
            f"{where}: already exists; dusty init never overwrites a file, so choose another path"
        ) from None
    except OSError as error:
        raise DustyError(f"{where}: cannot write the file ({error.strerror}); check the path") from None
    return InitReport(where, load_apartment(target))


__all__ = [
    "Advice",
    "CompareReport",
    "InitReport",
    "LearnerRuns",
    "PolicyError",
    "PolicyNotFound",
    "RouteReport",
    "RunResult",
    "SeedsReport",
    "ShowReport",
    "SolveReport",
    "SweepReport",
    "TrainReport",
    "UnknownRoom",
    "apartment_of",
    "compare_learners",
    "init",
    "references",
    "route",
    "settings_for",
    "show",
    "solve",
    "spawned_child",
    "sweep",
    "sweep_run",
    "train",
    "train_seeds",
]


# ----------------------------------------------------------------------------
# draw

DRAWING_FORMATS = ("svg", "dot", "png")
"""What ``draw`` writes, chosen by the output file's suffix."""


@dataclass(frozen=True)
class DrawReport:
    """A drawing of an apartment shaded and arrowed by one policy's values, and where it went."""

    apartment: Apartment
    policy: Policy
    values: str
    """'saved policy' or 'exact solution': whose values were drawn."""
    policy_path: str | None
    """The saved policy drawn, or None for the exact solution."""
    why_exact: str | None
    """Why the exact solution was drawn: it was asked for, or no saved policy belongs to the apartment."""
    stale: bool
    """The saved policy's apartment file has changed since training."""
    format: str
    out: str | None
    """The file written, or None when the drawing is in ``text`` (SVG for stdout)."""
    text: str | None


class PolicyOfAnotherApartment(UsageError):
    """The policy asked for was trained on another apartment (or on other rooms)."""

    def __init__(self, path: str, policy: Policy, apartment: Apartment, rooms_differ: bool) -> None:
        what = "its rooms are not the apartment's rooms" if rooms_differ else "it was trained on another apartment"
        super().__init__(f"{path}: {what}")
        self.path, self.policy, self.apartment, self.rooms_differ = path, policy, apartment, rooms_differ


def belongs(policy: Policy, apartment: Apartment) -> bool:
    """The policy was trained on this apartment: the same file contents (digest), or the same file (its
    recorded absolute path; a version 1 policy's path as typed, from the current directory)."""
    if policy.digest and policy.digest == apartment.digest:
        return True
    recorded = policy.apartment_path or policy.source
    if not recorded:
        return False
    try:
        return Path(recorded).resolve() == Path(apartment.path or apartment.source).resolve()
    except (OSError, RuntimeError, ValueError):
        return False


def draw(
    apartment: Apartment | str | Path,
    *,
    out: str | Path | None,
    format: str = "svg",
    policy_path: str | Path | None = None,
    default_policy: str | Path | None = None,
    exact: bool = False,
) -> DrawReport:
    """Draw ``apartment`` with the values of a saved policy or of the exact solution, to ``out`` (None: text).

    ``policy_path`` must belong to the apartment (see ``belongs``); without it the policy at
    ``default_policy`` is drawn when it belongs, else the exact solution. ``exact`` draws the exact
    solution whatever is saved.
    """
    from dusty_cli.run.scene import build_scene

    apartment = apartment_of(apartment)
    if format not in DRAWING_FORMATS:
        raise ValueError(f"unknown drawing format {format!r}")
    if out is not None and apartment.source and Path(out).resolve() == Path(apartment.source).resolve():
        raise DustyError(f"{out}: is the apartment file itself; choose another name for the drawing")
    policy, path, why_exact, stale = None, None, "asked for", False
    if not exact and policy_path is not None:
        policy, path = load_policy(policy_path), str(policy_path)
        if not belongs(policy, apartment) or tuple(policy.rooms) != tuple(apartment.rooms):
            raise PolicyOfAnotherApartment(path, policy, apartment, belongs(policy, apartment))
    elif not exact and default_policy is not None:
        try:
            saved = load_policy(default_policy)
        except PolicyNotFound:
            why_exact = "no saved policy"
        except PolicyError:
            why_exact = "the saved policy cannot be read"
        else:
            if not belongs(saved, apartment):
                why_exact = f"the saved policy is of {saved.apartment}"
            elif tuple(saved.rooms) != tuple(apartment.rooms):
                why_exact = "the saved policy's rooms are not the file's rooms any more"
            else:
                policy, path = saved, str(default_policy)
    if policy is not None:  # it belongs: the same contents, or the same file changed since training (stale)
        stale, values, why_exact = policy.digest != apartment.digest, "saved policy", None
    else:
        policy, values = solve(apartment).policy, "exact solution"
    scene = build_scene(apartment, policy, f"the {values}" if path is None else f"the {values} {path}")
    content = _drawing(scene, format, Path(out).stem if out is not None else Path(apartment.source).stem)
    if out is None:
        return DrawReport(apartment, policy, values, path, why_exact, stale, format, None, content)
    from dusty_cli.reading.files import write_atomic

    if Path(out).is_dir():
        raise DustyError(f"{out}: is a directory; give the drawing a file name")
    folder = Path(out).parent
    if folder.exists() and not folder.is_dir():
        raise DustyError(f"{out}: cannot write the drawing ({folder} is a file, not a folder); choose another place")
    try:
        write_atomic(out, content)
    except OSError as error:
        raise DustyError(f"{out}: cannot write the drawing ({error.strerror}); choose another place") from None
    return DrawReport(apartment, policy, values, path, why_exact, stale, format, str(out), None)


def _drawing(scene, format: str, stem: str) -> str | bytes:
    if format == "dot":
        from dusty_cli.drawing.dot import scene_dot

        return scene_dot(scene, stem)
    from dusty_cli.drawing.svg import scene_svg

    svg = scene_svg(scene)
    if format == "svg":
        return svg
    from dusty_cli.drawing.png import render_png

    return render_png(svg)


__all__ += ["DrawReport", "PolicyOfAnotherApartment", "belongs", "draw"]
