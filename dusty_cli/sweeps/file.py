"""The sweep file: its three sections (apartments, settings, seeds), read with the apartment loader's YAML checks.

Every mistake is one line with ``file:line:column`` and what to do. The plan it makes is counted, never
built whole (``plan.py``); a plan above ``MAX_RUNS`` runs or ``MAX_COMBINATIONS`` combinations is refused
with its count. The apartments section is read by ``sections.py``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from dusty_cli.errors import SettingsError, UsageError
from dusty_cli.model.settings import SETTING_NAMES, check_setting, describe
from dusty_cli.model.tour import CLEAN_RULES, too_big, with_clean
from dusty_cli.names import printable
from dusty_cli.reading import yamlread
from dusty_cli.reading.files import TooBig, read_bounded, reason
from dusty_cli.reading.yamlread import Pair
from dusty_cli.sweeps.plan import (
    CLEAN,
    MAX_COMBINATIONS,
    MAX_RUNS,
    SweepApartment,
    SweepError,
    SweepPlan,
    default_out,
    resolved,
    times_path,
)
from dusty_cli.sweeps.sections import GENERATOR_COMMON, GENERATORS, SectionReader

MAX_SWEEP_BYTES = 1024 * 1024
"""Sweep files larger than this (1 MiB) are refused before parsing."""
MAX_SEEDS = 1_000_000
TOP_KEYS = ("apartments", "settings", "seeds")
SWEPT_NAMES = (*SETTING_NAMES, CLEAN)
"""What the settings section may list: the training settings, and the episode's rule."""


def load_sweep(path: str | Path, out: str | Path | None = None, clean: str | None = None) -> SweepPlan:
    """Read and check the sweep file at ``path``, load its apartments and check every combination on each.

    ``out`` is the results file (default: beside the sweep file); a glob never takes it in. ``clean``
    (``--clean``) sweeps that one rule, as a file's ``clean: RULE`` in its settings would."""
    where = printable(str(path))
    try:
        data, _ = read_bounded(path, MAX_SWEEP_BYTES, regular_only=True)
    except FileNotFoundError:
        raise SweepError(f"{where}: no such file; check the path of the sweep file") from None
    except TooBig:
        raise SweepError(
            f"{where}: the file is larger than the {MAX_SWEEP_BYTES // 2**20} MiB limit for sweep files; "
            "check that this is the right file"
        ) from None
    except OSError as error:
        raise SweepError(f"{where}: cannot read the sweep file ({reason(error)}); check the path") from None
    results = Path(out) if out is not None else default_out(path)
    return parse_sweep(
        data, source=str(path), folder=Path(path).parent, outputs=(results, times_path(results)), clean=clean
    )


def parse_sweep(
    data: bytes | str,
    source: str = "<sweep>",
    folder: str | Path = ".",
    outputs: tuple[Path, ...] = (),
    clean: str | None = None,
) -> SweepPlan:
    """Check sweep YAML; apartment paths and globs are relative to ``folder``; globs never take in ``outputs``."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = raw[: error.start].count(b"\n") + 1
        raise SweepError(f"{source}:{line}: the file is not UTF-8 text; save it as UTF-8") from None
    if not text.strip():
        raise SweepError(f"{source}: the file is empty; a sweep needs apartments (and settings and seeds)")
    yamlread.check_characters(text, source, SweepError)
    yamlread.check_tabs(text, source, SweepError)
    if clean is not None and clean not in CLEAN_RULES:
        raise UsageError(f"--clean {clean}: unknown rule; use first or all")
    reader = _SweepReader(source, Path(folder), outputs)
    reader.clean = clean
    return reader.read(text)


class _SweepReader(SectionReader):
    """The sweep file on the public YAML event reader (anchors, tags, special words and syntax errors refused
    at the place they appear; keys checked as they arrive); its few small sections are read whole."""

    error = SweepError
    file_kind = "the sweep file"
    needs = "a sweep needs apartments (and settings and seeds)"
    one_document = "a sweep file holds one, so remove the '---' line and what follows"
    top_keys = TOP_KEYS
    clean: str | None = None
    """``--clean``: the one rule swept, or None."""

    def section(self, key: yaml.ScalarNode, event: yaml.Event) -> yaml.Node:
        return self.whole_node(event, f"'{key.value}'")

    def build(self, top: dict[str, Pair]) -> SweepPlan:
        return self.plan(top)

    def plan(self, top: dict[str, Pair]) -> SweepPlan:
        if "apartments" not in top:
            raise SweepError(
                f"{self.where}: missing key 'apartments'; add a list of apartment files, "
                "like apartments: [apartments/*.yaml]"
            )
        swept, values, nodes = self.settings(top["settings"][1]) if "settings" in top else ((), (), {})
        if self.clean is not None:
            if CLEAN in nodes:
                raise UsageError(
                    f"--clean {self.clean}: {yamlread.place(self.source, nodes[CLEAN])}: the sweep file lists "
                    "clean in its settings already; leave out --clean, or clean in the file"
                )
            swept, values = (*swept, CLEAN), (*values, (self.clean,))
        seeds = self.seeds(top["seeds"][1]) if "seeds" in top else 1
        combinations = math.prod(len(v) for v in values)
        if combinations > MAX_COMBINATIONS:
            raise self.fail(
                top["settings"][0],
                f"'settings' makes {combinations:,} combinations, more than the {MAX_COMBINATIONS:,} a sweep "
                "runs; list fewer values",
            )
        places: list[SweepApartment] = []
        duplicates, seen = 0, set()
        for place in self.apartments(top["apartments"][1]):
            if place.digest in seen:
                duplicates += 1
                continue
            seen.add(place.digest)
            places.append(place)
            runs = len(places) * combinations * seeds
            if runs > MAX_RUNS:
                raise self.fail(
                    top["apartments"][1],
                    f"the sweep makes {runs:,} runs or more ({len(places):,} apartments x {combinations:,} "
                    f"combinations x {seeds:,} seeds), more than the {MAX_RUNS:,} a sweep runs; "
                    "list fewer apartments, values or seeds",
                )
        plan = SweepPlan(self.source, tuple(places), swept, values, seeds, duplicates)
        self.check_rules(plan, nodes.get(CLEAN))
        self.check_combinations(plan, nodes, top)
        return plan

    def check_rules(self, plan: SweepPlan, node: yaml.Node | None) -> None:
        """Every apartment can take every swept rule: a tour (``all``) refuses ``stay: true`` and too many
        dusty rooms. ``node`` is the file's ``clean`` (None: ``--clean``, whose errors are a usage error)."""
        if CLEAN not in plan.swept or "all" not in plan.values[plan.swept.index(CLEAN)]:
            return
        for place in plan.apartments:
            if place.clean == "all":
                continue
            apartment = place.apartment
            if node is None:
                with_clean(apartment, "all")
                continue
            why = (
                "it has 'stay: true', which a tour cannot use (it ends once all is clean); "
                "remove 'stay' from the file or sweep only clean: first"
                if apartment.stay
                else too_big(len(apartment.rooms), 2 * len(apartment.doors), len(apartment.dusty))
            )
            if why is not None:
                raise self.fail(node, f"in 'settings': clean all does not work on {place.source}: {why}")

    def check_combinations(self, plan: SweepPlan, nodes: Mapping[str, yaml.Node], top: dict[str, Pair]) -> None:
        """Every combination on every apartment, once per distinct training section (which alone can change it)."""
        checked = set()
        for place in plan.apartments:
            section = repr(sorted(place.training.items()))
            if section in checked:
                continue
            checked.add(section)
            for combo in plan.combinations:
                try:
                    resolved(combo, place)
                except SettingsError as error:
                    at = next(
                        (nodes[name] for name in error.settings if name in nodes),
                        top["settings"][1] if "settings" in top else None,
                    )
                    shown = ", ".join(f"{name}={_shown(value)}" for name, value in combo.items())
                    raise self.fail(
                        at,
                        f"in 'settings': the combination {shown} does not work on {place.source}: {error}; "
                        "change the sweep's settings",
                    ) from error

    # --- settings and seeds

    def settings(self, node: yaml.Node) -> tuple[tuple[str, ...], tuple[tuple[Any, ...], ...], dict[str, yaml.Node]]:
        entries = self.mapping(node, "'settings'", SWEPT_NAMES)
        values: list[tuple[Any, ...]] = []
        for name, (_, value) in entries.items():
            items = value.value if isinstance(value, yaml.SequenceNode) else [value]
            if not items:
                raise self.fail(value, f"in 'settings': {name} lists no value; give one value or a list of them")
            checked: dict[tuple[type, Any], tuple[Any, int]] = {}  # by type too: true is not 1
            for item in items:
                one = self.setting(name, item)
                if (type(one), one) in checked:
                    first = checked[(type(one), one)][1]
                    raise self.fail(
                        item,
                        f"in 'settings': {name} lists {item.value} twice (first on line {first}); list each value once",
                    )
                checked[(type(one), one)] = (one, yamlread.line(item))
            values.append(tuple(one for one, _ in checked.values()))
        return tuple(entries), tuple(values), {name: entries[name][1] for name in entries}

    def setting(self, name: str, node: yaml.Node) -> Any:
        if name == CLEAN:
            if (
                not isinstance(node, yaml.ScalarNode)
                or node.tag != yamlread.TAG + "str"
                or node.value not in CLEAN_RULES
            ):
                plain = isinstance(node, yaml.ScalarNode) and node.tag == yamlread.TAG + "str"
                shown = f"'{yamlread.shown(node.value)}'" if plain else yamlread.kind(node)
                raise self.fail(node, f"in 'settings': clean must be first or all, not {shown}")
            return node.value
        if node.tag == yamlread.TAG + "null" and name != "check_every":
            raise self.fail(node, f"in 'settings': {name} has no value; give {describe(name)}, or a list of them")
        if not isinstance(node, yaml.ScalarNode):
            raise self.fail(
                node, f"in 'settings': a value of {name} must be {describe(name)}, not {yamlread.kind(node)}"
            )
        if node.tag == yamlread.TAG + "null":
            return None  # check_every: the automatic window
        number = yamlread.number(node)  # a number as written: 017, 1:30 or 1_000 are refused with advice
        if isinstance(number, yamlread.Surprise):
            raise self.fail(node, f"in 'settings': {name} is written {yamlread.shown(node.value)}, {number.advice}")
        try:
            return check_setting(name, number)
        except SettingsError:
            numeric = isinstance(number, (int, float, yamlread.Digits)) and not isinstance(number, bool)
            shown = yamlread.digits_shown(node.value) if numeric else yamlread.kind(node)
            raise self.fail(node, f"in 'settings': {name} must be {describe(name)}, not {shown}") from None

    def seeds(self, node: yaml.Node) -> int:
        seeds = self.whole(node, "'seeds'", 1)
        if seeds > MAX_SEEDS:
            raise self.fail(node, f"'seeds' must be at most {MAX_SEEDS:,}, not {seeds:,}")
        return seeds


def _shown(value: Any) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)


__all__ = ["GENERATORS", "GENERATOR_COMMON", "MAX_SEEDS", "MAX_SWEEP_BYTES", "SWEPT_NAMES", "load_sweep", "parse_sweep"]
