"""Training settings: one frozen dataclass, and the checks shared by flags and files."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

from dusty_cli.errors import SettingsError


@dataclass(frozen=True)
class Settings:
    """Hyperparameters of one training run. Defaults are the article's."""

    alpha: float = 0.8
    """Learning rate α in (0, 1]: how far one update moves Q towards its target."""
    gamma: float = 0.95
    """Discount factor γ in [0, 1): the weight of the best value one move further on."""
    episodes: int = 1000
    """Number of episodes; each starts in a uniformly random room."""
    max_steps: int = 100
    """Moves per episode at most; an episode also ends when a move finds dust."""
    seed: int = 0
    """Seed of the PCG64 stream that decides every random draw of the run."""
    epsilon: float = 1.0
    """Exploration rate ε in [0, 1]: the chance of a uniformly random move; 1 is the article's."""
    epsilon_decay: str = "none"
    """Per-episode schedule of ε: none, linear or exponential, reaching epsilon_min at the last episode."""
    epsilon_min: float = 0.05
    """The floor ε decays to, in [0, 1] and at most epsilon (above 0 for exponential)."""
    alpha_decay: str = "none"
    """Per-episode schedule of α: none, linear or exponential, reaching alpha_min at the last episode."""
    alpha_min: float = 0.05
    """The floor α decays to, in (0, 1] and at most alpha."""
    until_converged: bool = False
    """Stop early once the normalized table changes by less than tol over a check window."""
    tol: float = 1e-4
    """Early-stopping threshold on the largest change of the normalized table, in (0, 1)."""
    check_every: int | None = None
    """Episodes per check window; None: max(100, 10 x rooms) for early stopping, else max(100, episodes / 100)."""
    learner: str = "q"
    """The learning rule: q (the article's Q-learning), sarsa, expected-sarsa or double-q (see ``trainer``)."""

    def __post_init__(self) -> None:
        for name, floor, start in (("epsilon", self.epsilon_min, self.epsilon), ("alpha", self.alpha_min, self.alpha)):
            decay = getattr(self, f"{name}_decay")
            if decay != "none" and floor > start:
                raise SettingsError(f"{name}_min ({floor:g}) must not exceed {name} ({start:g}) when {name} decays")
            if decay == "exponential" and floor <= 0:
                raise SettingsError(f"{name}_min must be above 0 for an exponential decay of {name}")

    def with_overrides(self, overrides: dict[str, Any]) -> Settings:
        """A copy with the given (already checked) fields replaced; None values are ignored."""
        return replace(self, **{k: v for k, v in overrides.items() if v is not None})

    def as_dict(self) -> dict[str, Any]:
        """Every setting by name; ``learner`` only when it is not q, so Q-learning's files and JSON stay as they were."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "learner" or self.learner != "q"}


SETTING_NAMES = tuple(f.name for f in fields(Settings))

_RULES = {
    "alpha": ("a number in (0, 1]", float, lambda v: 0 < v <= 1),
    "gamma": ("a number in [0, 1)", float, lambda v: 0 <= v < 1),
    "episodes": ("a whole number of at least 1", int, lambda v: v >= 1),
    "max_steps": ("a whole number of at least 1", int, lambda v: v >= 1),
    "seed": ("a whole number of at least 0", int, lambda v: v >= 0),
    "epsilon": ("a number in [0, 1]", float, lambda v: 0 <= v <= 1),
    "epsilon_decay": ("one of none, linear, exponential", str, lambda v: v in DECAYS),
    "epsilon_min": ("a number in [0, 1]", float, lambda v: 0 <= v <= 1),
    "alpha_decay": ("one of none, linear, exponential", str, lambda v: v in DECAYS),
    "alpha_min": ("a number in (0, 1]", float, lambda v: 0 < v <= 1),
    "until_converged": ("true or false", bool, lambda v: True),
    "tol": ("a number in (0, 1)", float, lambda v: 0 < v < 1),
    "check_every": ("a whole number of at least 1", int, lambda v: v >= 1),  # None (auto) is the default
    "learner": ("one of q, sarsa, expected-sarsa, double-q", str, lambda v: v in LEARNERS),
}

DECAYS = ("none", "linear", "exponential")
LEARNERS = ("q", "sarsa", "expected-sarsa", "double-q")


def describe(name: str) -> str:
    """What a valid value of setting ``name`` is, e.g. 'a number in (0, 1]'."""
    return _RULES[name][0]


def check_setting(name: str, value: Any) -> Any:
    """Return ``value`` as the setting's type, or raise SettingsError naming the valid range."""
    if name == "check_every" and value is None:
        return None  # automatic window
    what, kind, ok = _RULES[name]
    bad = SettingsError(f"{name} must be {what}, not {value!r}")
    if kind is bool or kind is str:
        if not isinstance(value, kind) or not ok(value):
            raise bad
        return value
    if isinstance(value, bool):
        raise bad
    if kind is float:
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise bad
        value = float(value)
    elif not isinstance(value, int):
        raise bad
    if not ok(value):
        raise bad
    return value
