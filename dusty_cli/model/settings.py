"""Training settings: one frozen dataclass, the checks shared by flags and files, and their resolution.

A run's settings come from three places, in this order of precedence: the
command line's flags (or the Python API's keyword arguments), the apartment
file's ``training`` section, then the defaults below. ``resolve`` is the one
place that merges them, and it checks the combination as a whole once.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields, replace
from enum import StrEnum
from typing import Any

from dusty_cli.errors import ApartmentError, SettingsError


class Decay(StrEnum):
    """How a setting moves from its start value to its floor over the episodes."""

    NONE = "none"
    LINEAR = "linear"
    EXPONENTIAL = "exponential"


class Learner(StrEnum):
    """The learning rule (see ``dusty_cli.learning.trainer``)."""

    Q = "q"
    SARSA = "sarsa"
    EXPECTED_SARSA = "expected-sarsa"
    DOUBLE_Q = "double-q"


def _setting(default: Any, doc: str) -> Any:
    """A settings field whose one-line description is also the help of its flag."""
    return field(default=default, metadata={"doc": doc})


@dataclass(frozen=True)
class Settings:
    """Hyperparameters of one training run. Defaults are the article's."""

    alpha: float = _setting(0.8, "Learning rate α in (0, 1]: how far one update moves Q towards its target.")
    gamma: float = _setting(0.95, "Discount factor γ in [0, 1): the weight of the best value one move further on.")
    episodes: int = _setting(1000, "Number of episodes; each starts in a uniformly random room.")
    max_steps: int = _setting(100, "Moves per episode at most; an episode also ends when a move finds dust.")
    seed: int = _setting(0, "Seed of the PCG64 stream that decides every random draw of the run.")
    epsilon: float = _setting(
        1.0, "Exploration rate ε in [0, 1]: the chance of a uniformly random move; 1 is the article's."
    )
    epsilon_decay: Decay = _setting(Decay.NONE, "Per-episode schedule of ε, reaching epsilon_min at the last episode.")
    epsilon_min: float = _setting(
        0.05, "The floor ε decays to, in [0, 1] and at most epsilon (above 0 for exponential)."
    )
    alpha_decay: Decay = _setting(Decay.NONE, "Per-episode schedule of α, reaching alpha_min at the last episode.")
    alpha_min: float = _setting(0.05, "The floor α decays to, in (0, 1] and at most alpha.")
    until_converged: bool = _setting(
        False, "Stop early once the normalized table changes by less than tol over a check window."
    )
    tol: float = _setting(1e-4, "Early-stopping threshold on the largest change of the normalized table, in (0, 1).")
    check_every: int | None = _setting(
        None,
        "Episodes per check window; default max(100, 10 x rooms) for early stopping, else max(100, episodes / 100).",
    )
    learner: Learner = _setting(
        Learner.Q, "The learning rule: q (the article's Q-learning), sarsa, expected-sarsa or double-q."
    )

    def __post_init__(self) -> None:
        for spec in fields(self):  # one type per setting, whatever spelling it came in (1 and 1.0 are 1.0)
            value = getattr(self, spec.name)
            if _RULES[spec.name][1] is float and isinstance(value, int) and not isinstance(value, bool):
                object.__setattr__(self, spec.name, float(value))
        for name, floor, start in (("epsilon", self.epsilon_min, self.epsilon), ("alpha", self.alpha_min, self.alpha)):
            decay = getattr(self, f"{name}_decay")
            involved = (f"{name}_min", name, f"{name}_decay")
            if decay != Decay.NONE and floor > start:
                raise SettingsError(
                    f"{name}_min ({floor:g}) must not exceed {name} ({start:g}) when {name} decays", involved
                )
            if decay == Decay.EXPONENTIAL and floor <= 0:
                raise SettingsError(f"{name}_min must be above 0 for an exponential decay of {name}", involved)

    def as_dict(self) -> dict[str, Any]:
        """Every setting by name, as plain JSON values (decays as their names); ``learner`` only when it
        is not q, so that Q-learning's policy files and JSON stay as they were."""
        return {
            f.name: _plain(getattr(self, f.name))
            for f in fields(self)
            if f.name != "learner" or self.learner != Learner.Q
        }


def _plain(value: Any) -> Any:
    return str(value) if isinstance(value, StrEnum) else value


SETTING_NAMES = tuple(f.name for f in fields(Settings))
DOCS = {f.name: f.metadata["doc"] for f in fields(Settings)}
"""The one-line description of each setting (the help text of its flag)."""

DECAYS = tuple(d.value for d in Decay)
LEARNERS = tuple(learner.value for learner in Learner)

_RULES: dict[str, tuple[str, type, Callable[[Any], bool]]] = {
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
    "seeds": ("a whole number of at least 1", int, lambda v: v >= 1),  # the flag --seeds, not a setting
}

# Every count has a maximum (exclusive), so that no run is asked for what no integer type holds:
# episode and step counts fit a signed 64-bit integer, a seed fits the 128 bits SeedSequence keeps,
# and --seeds stays small enough for its summary.
_MAXIMA = {
    "episodes": (2**63, "below 2**63"),
    "max_steps": (2**63, "below 2**63"),
    "check_every": (2**63, "below 2**63"),
    "seed": (2**128, "below 2**128"),
    "seeds": (1_000_001, "at most 1,000,000"),
}

DEFAULTS = Settings()

CHOICES = {"epsilon_decay": Decay, "alpha_decay": Decay, "learner": Learner}
"""Settings whose values are names, and the enum that holds them."""


def describe(name: str) -> str:
    """What a valid value of setting ``name`` is, e.g. 'a number in (0, 1]'."""
    return _RULES[name][0]


def maximum(name: str) -> str | None:
    """The upper limit of a count in words, e.g. 'below 2**63'; None for other settings."""
    return _MAXIMA[name][1] if name in _MAXIMA else None


def upper_bound(name: str) -> int | None:
    """The first value too large for a count (exclusive maximum); None for other settings."""
    return _MAXIMA[name][0] if name in _MAXIMA else None


def _shown(value: Any) -> str:
    """A value for a message: a long integer by its number of digits, anything long shortened."""
    if isinstance(value, str) and len(value) > 40 and value.lstrip("+-").isdigit():
        return f"a number of {len(value.lstrip('+-')):,} digits"
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**40:
        return f"a number of about {int(math.log10(abs(value))) + 1:,} digits"
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:40]}… ({len(text):,} characters)"


def check_setting(name: str, value: Any) -> Any:
    """Return ``value`` as the setting's type, or raise SettingsError naming the valid range."""
    if name == "check_every" and value is None:
        return None  # automatic window
    what, kind, ok = _RULES[name]
    if name in _MAXIMA and (
        (isinstance(value, int) and not isinstance(value, bool) and value >= _MAXIMA[name][0])
        or (isinstance(value, str) and len(value) > 40 and value.lstrip("+").isdigit())
    ):
        raise SettingsError(f"{name} must be {what} and {_MAXIMA[name][1]}, not {_shown(value)}", (name,))
    bad = SettingsError(f"{name} must be {what}, not {_shown(value)}", (name,))
    if kind is bool or kind is str:
        if not isinstance(value, kind) or not ok(value):
            raise bad
        return CHOICES[name](str(value)) if name in CHOICES else value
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


def resolve(
    flags: Mapping[str, Any] | None = None,
    file_values: Mapping[str, Any] | None = None,
    places: Mapping[str, str] | None = None,
    source: str = "<apartment>",
) -> Settings:
    """The run's settings: each of ``flags`` (None: not given) over ``file_values`` over the defaults.

    Every value was checked alone already (``check_setting``); here the combination is checked once.
    When the file's section is invalid by itself and the flags do not make it valid, the error is the
    file's (an ``ApartmentError`` at the place of the setting to change, from ``places``); when the
    flags make a valid section invalid, it is theirs (a ``SettingsError``).
    """
    file_values = dict(file_values or {})
    given = {name: value for name, value in (flags or {}).items() if value is not None}
    unknown = sorted(set(given) - set(SETTING_NAMES))
    if unknown:
        raise SettingsError(
            f"unknown setting '{unknown[0]}'; the settings are {', '.join(SETTING_NAMES)}", tuple(unknown)
        )
    try:
        return replace(DEFAULTS, **{**file_values, **given})
    except SettingsError as error:
        combined = error
    try:
        replace(DEFAULTS, **file_values)
    except SettingsError as error:
        at = next((places[name] for name in error.settings if places and name in places), source)
        raise ApartmentError(f"{at}: in 'training': {error}; change the file's training section") from None
    raise combined
