"""The plan of a sweep: its apartments, its settings combinations (counted, never built all at once), its runs.

A combination is an index into the Cartesian product of the swept values (the last setting varies
fastest, as ``itertools.product``): ``combinations[c]`` builds one when asked, so a plan of any size
costs the lists the file wrote and nothing more. Plans above ``MAX_RUNS`` runs or ``MAX_COMBINATIONS``
combinations are refused where the file is read.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, overload

from dusty_cli.errors import DustyError
from dusty_cli.model.apartment import Apartment, parse_apartment
from dusty_cli.model.settings import DEFAULTS, SETTING_NAMES, Settings, resolve

MAX_RUNS = 1_000_000
"""The most runs a sweep plans (apartments x combinations x seeds); a bigger plan is refused with its count."""
MAX_COMBINATIONS = 100_000
"""The most settings combinations a sweep plans (the summary has one row per combination)."""
KEY_LENGTH = 32
"""Hex digits of a run key (128 bits of SHA-256)."""

_ABSENT = {name: getattr(DEFAULTS, name) for name in SETTING_NAMES if name not in DEFAULTS.as_dict()}
"""Settings that ``Settings.as_dict`` leaves out when they have their default (``learner`` q)."""
CLEAN = "clean"
"""The swept name of the episode's rule (``first`` or ``all``): the sweep file's ``settings`` may list it, and
``--clean`` sweeps it with one value. It is no training setting: a run takes it apart from its flags."""


class SweepError(DustyError):
    """A sweep file or its results file cannot be used; the message names the file and the place."""


def canonical(data: Any) -> str:
    """JSON text that is the same for equal data: sorted keys, no spaces."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def key_prefix(digest: str, settings: Mapping[str, Any], clean: str | None = None) -> bytes:
    """What every run key of one apartment and resolved settings (``Settings.as_dict``) starts from.

    ``clean`` is the rule when it is not the apartment file's own (None: the file's, as every key before
    the rule could be swept)."""
    data: dict[str, Any] = {"apartment": digest, "settings": dict(settings)}
    if clean is not None:
        data[CLEAN] = clean
    return canonical(data).encode("utf-8")


def split_clean(combo: Mapping[str, Any]) -> tuple[str | None, dict[str, Any]]:
    """A combination's rule (None: not swept, the apartment file's) and its training flags."""
    flags = dict(combo)
    rule = flags.pop(CLEAN, None)
    return rule, flags


def run_key(prefix: bytes, seed_index: int) -> str:
    """The key of a run: a hash of its apartment's digest, its resolved settings and its seed index."""
    return hashlib.sha256(prefix + b"|" + str(seed_index).encode("ascii")).hexdigest()[:KEY_LENGTH]


@dataclass(frozen=True)
class Recipe:
    """How to make a generated apartment again: the generator and its arguments."""

    kind: str
    arguments: tuple[int, ...]
    seed: int
    dusty: int | None
    name: str | None

    def text(self) -> str:
        """The apartment's YAML, the same bytes each time."""
        from dusty_cli.run import generate

        make = {"grid": generate.grid_plan, "building": generate.building_plan, "random": generate.random_plan}
        return make[self.kind](*self.arguments, seed=self.seed, dusty=self.dusty, name=self.name).to_yaml()


@dataclass(frozen=True, eq=False)
class SweepApartment:
    """An apartment of a sweep, with what its results lines record of it.

    A file's apartment is kept (with the bytes workers get); a generated one keeps only its recipe and
    digest, and is made again where its runs run, so that a sweep of big generated plans never holds them.
    """

    name: str
    path: str | None
    """The file, relative to the sweep file's folder (None for a generated apartment)."""
    generated: str | None
    """The ``dusty generate`` command that makes it, for a generated apartment."""
    digest: str
    """SHA-256 of the apartment's YAML."""
    rooms: int
    doors: int
    source: str
    """Where the apartment comes from, as its messages name it."""
    clean: str = "first"
    """The apartment file's own rule (``clean: all`` in it, else first; a generated one's is first)."""
    training: Mapping[str, Any] = field(default_factory=dict)
    """Its file's training section (the combinations go over it)."""
    training_places: Mapping[str, str] = field(default_factory=dict)
    kept: Apartment | None = None
    data: bytes | None = None
    """A file's YAML exactly as parsed (None for a generated apartment)."""
    recipe: Recipe | None = None

    @property
    def record(self) -> dict[str, Any]:
        record: dict[str, Any] = {"name": self.name, "path": self.path, "sha256": self.digest}
        if self.generated is not None:
            record["generated"] = self.generated
        return record

    @property
    def apartment(self) -> Apartment:
        """The apartment (a generated one is made again each time: keep it only as long as needed)."""
        if self.kept is not None:
            return self.kept
        return parse_apartment(self.yaml(), source=self.source)

    @property
    def carried(self) -> bytes | Recipe:
        """What workers get: a file's bytes, or a generated apartment's recipe."""
        if self.data is not None:
            return self.data
        assert self.recipe is not None
        return self.recipe

    def yaml(self) -> bytes:
        if self.data is not None:
            return self.data
        assert self.recipe is not None
        return self.recipe.text().encode("utf-8")

    @property
    def warned(self) -> Apartment | None:
        """The apartment whose warnings are shown (a file's; a generator writes none)."""
        return self.kept


class Combinations(Sequence[Mapping[str, Any]]):
    """The Cartesian product of the swept values, in file order, one combination built per index."""

    def __init__(self, swept: tuple[str, ...], values: tuple[tuple[Any, ...], ...]) -> None:
        self.swept, self.values = swept, values
        self.size = math.prod(len(v) for v in values)

    def __len__(self) -> int:
        return self.size

    @overload
    def __getitem__(self, index: int) -> Mapping[str, Any]: ...
    @overload
    def __getitem__(self, index: slice) -> Sequence[Mapping[str, Any]]: ...
    def __getitem__(self, index: int | slice) -> Mapping[str, Any] | Sequence[Mapping[str, Any]]:
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(self.size))]
        if not -self.size <= index < self.size:
            raise IndexError(index)
        index %= self.size
        combo: dict[str, Any] = {}
        for name, values in zip(reversed(self.swept), reversed(self.values)):
            index, at = divmod(index, len(values))
            combo[name] = values[at]
        return {name: combo[name] for name in self.swept}

    def index_of(self, positions: Sequence[int]) -> int:
        """The combination taking value ``positions[k]`` of each swept setting ``k``."""
        index = 0
        for at, values in zip(positions, self.values):
            index = index * len(values) + at
        return index


@dataclass(frozen=True, eq=False)
class SweepPlan:
    """A checked sweep file: its apartments, settings combinations (file order) and seeds per combination."""

    source: str
    apartments: tuple[SweepApartment, ...]
    swept: tuple[str, ...]
    """The settings the file names, in file order."""
    values: tuple[tuple[Any, ...], ...]
    """The values of each swept setting, checked, in file order."""
    seeds: int
    duplicates: int = 0
    """Apartments listed more than once (same bytes), run once."""
    combinations: Combinations = field(init=False)
    _settings: dict[tuple[int, int], Settings] = field(init=False, default_factory=dict, repr=False)
    _forms: tuple[dict[str, int], ...] = field(init=False, repr=False)
    _apartments: dict[str, int] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "combinations", Combinations(self.swept, self.values))
        forms = tuple(
            {canonical(_as_recorded(name, value)): at for at, value in enumerate(values)}
            for name, values in zip(self.swept, self.values)
        )
        object.__setattr__(self, "_forms", forms)
        object.__setattr__(self, "_apartments", {place.digest: a for a, place in enumerate(self.apartments)})

    @property
    def runs(self) -> int:
        return len(self.apartments) * len(self.combinations) * self.seeds

    def settings_of(self, apartment: int, combination: int) -> Settings:
        """Combination ``combination`` resolved on apartment ``apartment`` (its file's training section under it)."""
        found = self._settings.get((apartment, combination))
        if found is None:
            found = resolved(self.combinations[combination], self.apartments[apartment])
            if len(self._settings) >= 4096:
                self._settings.clear()
            self._settings[(apartment, combination)] = found
        return found

    def clean_of(self, apartment: int, combination: int) -> str | None:
        """The rule a results line records for a run: the combination's when it is not the apartment file's own
        (None: the file's own rule, which a line without ``clean`` ran with)."""
        rule = self.combinations[combination].get(CLEAN) if CLEAN in self.swept else None
        return rule if rule is not None and rule != self.apartments[apartment].clean else None

    def specs(self) -> Iterator[RunSpec]:
        """Every run of the plan, apartment by apartment, combination by combination, seed by seed."""
        for a, place in enumerate(self.apartments):
            for c in range(len(self.combinations)):
                prefix = key_prefix(place.digest, self.settings_of(a, c).as_dict(), self.clean_of(a, c))
                for index in range(self.seeds):
                    yield RunSpec(run_key(prefix, index), a, c, index)

    def place(self, record: Mapping[str, Any]) -> int | None:
        """The combination of a (checked) results line when the line is a run of this plan, else None."""
        apartment = self._apartments.get(record["apartment"]["sha256"])
        if apartment is None or not 0 <= record["seed_index"] < self.seeds:
            return None
        written = record["settings"]
        rule = record.get(CLEAN, self.apartments[apartment].clean)
        positions = []
        for name, forms in zip(self.swept, self._forms):
            value = rule if name == CLEAN else written.get(name, _ABSENT.get(name))
            at = forms.get(canonical(value))
            if at is None:  # a null flag (check_every) leaves the file's value
                at = forms.get("null")
            if at is None:
                return None
            positions.append(at)
        combination = self.combinations.index_of(positions)
        if canonical(self.settings_of(apartment, combination).as_dict()) != canonical(written):
            return None
        if record.get(CLEAN) != self.clean_of(apartment, combination):
            return None  # another rule than this plan's (without a swept rule: the file's own)
        return combination


def _as_recorded(name: str, value: Any) -> Any:
    """A swept value as a results line's settings hold it (``Settings.as_dict``'s plain JSON)."""
    return str(value) if isinstance(value, str) else value


def resolved(combo: Mapping[str, Any], place: SweepApartment) -> Settings:
    """The settings of a combination on an apartment: the combination over its file's training section."""
    return resolve(split_clean(combo)[1], place.training, place.training_places, place.source)


@dataclass(frozen=True)
class RunSpec:
    key: str
    apartment: int
    combination: int
    seed_index: int


def relative(path: Path, folder: Path) -> str:
    """``path`` relative to ``folder``, with '/' separators, so results lines do not depend on the current directory."""
    return Path(os.path.relpath(path, folder)).as_posix()


def default_out(source: str | Path) -> Path:
    """The results file beside the sweep file: ``NAME.yaml`` -> ``NAME.results.jsonl``."""
    source = Path(source)
    return source.with_name(f"{source.stem}.results.jsonl")


def times_path(results: str | Path) -> Path:
    """The side file of timings: ``X.jsonl`` -> ``X.times.jsonl``."""
    results = Path(results)
    stem = results.name[: -len(".jsonl")] if results.name.endswith(".jsonl") else results.name
    return results.with_name(f"{stem}.times.jsonl")
