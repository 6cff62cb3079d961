"""``dusty report``'s work: one training run (``train``'s), with everything its HTML page shows.

The page itself is drawn by ``dusty_cli.drawing.html`` from the frozen ``PageReport`` made
here: the run (the same run layer, flags, seed and saved policy as ``train``), the first
episodes traced move by move (``run.trace``, the same loop and stream), the drawing's
scene (``dusty draw``'s), every room's greedy route (``dusty route``'s), the exact
solution, and with ``seeds`` every spawned run's learning curve.
"""

from __future__ import annotations

import shlex
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dusty_cli import __version__
from dusty_cli.errors import ApartmentError
from dusty_cli.learning.policy import Policy, Route
from dusty_cli.learning.solver import OPTIMAL_TOLERANCE
from dusty_cli.learning.tours import TourRoute
from dusty_cli.model.settings import DEFAULTS, Settings
from dusty_cli.model.tour import with_clean
from dusty_cli.run.common import ProgressFactory, apartment_of
from dusty_cli.run.scene import Scene, build_scene
from dusty_cli.run.solving import solve
from dusty_cli.run.trace import TraceReport, trace
from dusty_cli.run.training import TrainReport, train
from dusty_cli.run.training_seeds import SeedsReport, train_seeds

FULL_ROOMS = 1000
"""Above this many rooms the page keeps the drawing, the curve and the verdict only."""
PLAYER_EPISODES = 3
"""The episode player shows this many first episodes of the run."""
PLAYER_MOVES = 400
"""... and at most this many of their moves (the page stays small)."""


@dataclass(frozen=True, eq=False)
class PageReport:
    """Everything ``dusty report``'s page shows, computed; nothing here is HTML."""

    trained: TrainReport
    """The training run the page shows (``dusty train``'s report of it)."""
    scene: Scene | None
    """The drawing's scene, or None when the apartment cannot be drawn (``no_drawing`` says why)."""
    exact: Policy
    """The exact solution, as a policy (the learned-vs-exact table)."""
    routes: tuple[Route | TourRoute, ...] | None
    """Every room's greedy route from the learned policy (``dusty route --from``; with ``clean: all`` its
    tour), or None above ``FULL_ROOMS``."""
    trace: TraceReport | None
    """The first episodes, move by move, or None above ``FULL_ROOMS``."""
    seeds: SeedsReport | None
    """With ``seeds``: every spawned run (their curves drawn with the median)."""
    command: str
    """The command that makes this page again."""
    no_drawing: str | None = None
    version: str = __version__

    @property
    def full(self) -> bool:
        return self.trained.apartment.rewards.n_rooms <= FULL_ROOMS

    @property
    def curves(self) -> tuple[tuple[tuple[int, float], ...], ...]:
        if self.seeds is not None and self.seeds.curves is not None:
            return self.seeds.curves
        return (self.trained.training.curve,)


def report(
    apartment: Any,
    flags: Mapping[str, Any] | None = None,
    *,
    out: str | Path = "run.html",
    seeds: int | None = None,
    kernel: str = "auto",
    save_to: str | Path | None = None,
    progress: ProgressFactory | None = None,
    clean: str | None = None,
) -> PageReport:
    """Train as ``train`` does (saving to ``save_to`` unless None), and gather what the page shows;
    ``clean`` (``first`` or ``all``) replaces the file's rule."""
    read = apartment_of(apartment)
    apartment = with_clean(read, clean)
    ran = train(apartment, flags, kernel=kernel, save_to=save_to, progress=progress)
    exact = solve(apartment, flags).policy
    full = apartment.rewards.n_rooms <= FULL_ROOMS
    scene, no_drawing = None, None
    try:
        scene = build_scene(apartment, ran.policy, "the learned policy")
    except ApartmentError as error:  # too many rooms to lay out, and no positions: the page goes on without it
        no_drawing = str(error)
    routes = tuple(ran.policy.routes()) if full else None
    traced = trace(apartment, flags, first=PLAYER_EPISODES, moves=PLAYER_MOVES) if full else None
    spawned = train_seeds(apartment, flags, seeds, kernel=kernel, keep_curves=True) if seeds is not None else None
    return PageReport(
        trained=ran,
        scene=scene,
        exact=exact,
        routes=routes,
        trace=traced,
        seeds=spawned,
        command=command_line(
            apartment.source, ran.settings, out, seeds, save_to is None, save_to, clean if clean != read.clean else None
        ),
        no_drawing=no_drawing,
    )


def command_line(
    source: str,
    settings: Settings,
    out: str | Path,
    seeds: int | None,
    no_save: bool,
    policy: str | Path | None = None,
    clean: str | None = None,
) -> str:
    """``dusty report`` with every setting that is not the default, so that it makes the same page again
    (``policy``: where the policy was saved, named when it is not the default place; ``clean``: the
    ``--clean`` given, when it is not the file's)."""
    words = ["dusty", "report", source]
    for name, value in settings.as_dict().items():
        if name == "seed" or value != getattr(DEFAULTS, name):
            flag = "--" + name.replace("_", "-")
            if isinstance(value, bool):
                words.append(flag if value else f"--no-{flag[2:]}")
            elif value is not None:
                words += [flag, _number(value) if isinstance(value, float) else str(value)]
    if seeds is not None:
        words += ["--seeds", str(seeds)]
    if clean is not None:
        words += ["--clean", clean]
    words += ["--out", str(out)]
    if no_save:
        words.append("--no-save")
    elif policy is not None and Path(policy) != Path(".dusty/policy.json"):
        words += ["--policy", str(policy)]
    return " ".join(shlex.quote(word) for word in words)


def _number(value: float) -> str:
    """Short, but never rounded into another value."""
    text = f"{value:g}"
    return text if float(text) == value else repr(value)


__all__ = ["FULL_ROOMS", "OPTIMAL_TOLERANCE", "PageReport", "command_line", "report"]
