"""The one-line summaries of a run: its settings, what it trained, the learning curve, the verdict, the advice."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from dusty_cli.learning.solver import Convergence
from dusty_cli.model.tour import tour_states
from dusty_cli.names import listing, plural
from dusty_cli.text.lines import number

if TYPE_CHECKING:
    from dusty_cli.model.apartment import Apartment
    from dusty_cli.model.settings import Settings
    from dusty_cli.run import Advice, TrainReport


def _schedule_text(name: str, start: float, decay: str, floor: float) -> str:
    return f"{name}={number(start)}" if decay == "none" else f"{name}={number(start)}→{number(floor)} {decay}"


def _dust_text(apartment: Apartment) -> str:
    return listing([apartment.rooms[i] for i in apartment.dusty])


def settings_text(apartment: Apartment, settings: Settings, window: int | None = None) -> str:
    """One line: the apartment and the settings of the run (``window``: the check window of early stopping)."""
    s = settings
    parts = [
        _schedule_text("alpha", s.alpha, s.alpha_decay, s.alpha_min),
        f"gamma={number(s.gamma)}",
        f"episodes={s.episodes}",
        f"max_steps={s.max_steps}",
        f"seed={s.seed}",
        _schedule_text("epsilon", s.epsilon, s.epsilon_decay, s.epsilon_min),
    ]
    if s.until_converged:
        parts.append(f"until converged (tol={number(s.tol)}, check every {window})")
    if s.learner != "q":
        parts.append(f"learner={s.learner}")
    if apartment.slip:
        parts.append(slip_text(apartment.slip))
    return f"{apartment_facts(apartment)} | " + " ".join(parts)


def slip_text(slip: float | tuple[float, ...], joiner: str = "=") -> str:
    """'slip=0.2', or 'slip=up to 0.3 in 2 rooms' for a per-room slip (nothing to say when no room slips)."""
    if isinstance(slip, tuple):
        slippery = [p for p in slip if p > 0]
        return f"slip{joiner}up to {number(max(slippery))} in {plural(len(slippery), 'room')}" if slippery else ""
    return f"slip{joiner}{number(slip)}" if slip else ""


def apartment_facts(apartment: Apartment) -> str:
    facts = (
        f"{apartment.name}: {plural(len(apartment.rooms), 'room')}, {plural(len(apartment.doors), 'door')}, "
        f"dust in {_dust_text(apartment)}"
    )
    if apartment.clean == "all":
        facts += f"; clean all ({plural(tour_states(apartment), 'state')})"
    return facts


def trained_text(report: TrainReport) -> str:
    """How much training ran, and why it stopped."""
    s, training = report.settings, report.training
    text = f"Trained {training.steps} moves in {training.episodes} episodes"
    if training.stopped_early:
        return (
            f"{text}: stopped early, the table changed by less than {number(s.tol)} over the last "
            f"{report.window} episodes (cap {s.episodes})."
        )
    if s.until_converged:
        return f"{text}: reached the cap before the table settled (tol {number(s.tol)})."
    return text + "."


SPARKS = "▁▂▃▄▅▆▇█"


def sparkline(values: list[float], width: int = 60) -> str:
    """Errors as bars on a log scale, at most ``width`` of them (evenly sampled)."""
    if not values:
        return ""
    if len(values) > width:
        picks = [round(i * (len(values) - 1) / (width - 1)) for i in range(width)]
        values = [values[i] for i in picks]
    floor = 1e-12
    logs = [math.log10(max(v, floor)) for v in values]
    low, high = min(logs), max(logs)
    if high - low < 1e-9:
        return SPARKS[-1 if values[0] > floor else 0] * len(values)
    return "".join(SPARKS[round((x - low) / (high - low) * (len(SPARKS) - 1))] for x in logs)


def curve_text(curve: tuple[tuple[int, float], ...]) -> str:
    """The learning curve on one line: bars of the largest error, then its first and last values.

    One point is no curve: it is said in words.
    """
    if not curve:
        return ""
    (first_episode, first), (last_episode, last) = curve[0], curve[-1]
    if len(curve) == 1:
        return f"Learning curve: one check, after {first_episode} episodes: largest error vs exact {first:.4f}"
    return (
        f"Learning curve (largest error vs exact, log scale, episodes {first_episode}–{last_episode}): "
        f"{sparkline([e for _, e in curve])} {first:.4f} → {last:.4f}"
    )


def verdict_text(convergence: Convergence, tours: bool = False) -> str:
    """'greedy route optimal from 7 of 7 rooms; largest error 0.0001', counting apart rooms that cannot reach dust
    (with ``tours``: 'greedy tour shortest from ...', apart the rooms from which no tour cleans everything)."""
    counted = f"{convergence.optimal_rooms} of {plural(convergence.reaching_rooms, 'room')}"
    if convergence.cannot_reach:
        counted += f" that can {'clean everything' if tours else 'reach dust'}; {convergence.cannot_reach} cannot"
    what = "greedy tour shortest" if tours else "greedy route optimal"
    return f"{what} from {counted}; largest error {convergence.max_error:.4f}"


def advice_text(advice: Advice) -> str:
    """The advice line, naming the flags to try."""
    why = (
        "The table had not settled when the episode cap was reached"
        if advice.reason == "cap reached"
        else "Not every room's greedy move is optimal yet"
    )
    if advice.alpha_decay:
        return (
            f"Advice: {why}; try --episodes {advice.episodes} --max-steps {advice.max_steps} --alpha-decay "
            "exponential (on a slippery floor a constant alpha keeps the table moving for ever)."
        )
    return f"Advice: {why}; try --episodes {advice.episodes} --max-steps {advice.max_steps}."
