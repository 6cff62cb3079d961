"""The sweep file: its three sections (apartments, settings, seeds), read with the apartment loader's YAML checks.

Every mistake is one line with ``file:line:column`` and what to do. The plan it makes is counted, never
built whole (``plan.py``); a plan above ``MAX_RUNS`` runs or ``MAX_COMBINATIONS`` combinations is refused
with its count. Globs are matched by ``globs.py``, which never follows a symbolic link with ``**``.
"""

from __future__ import annotations

import hashlib
import math
import os
import stat
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import yaml

from dusty_cli.errors import SettingsError, UsageError
from dusty_cli.model.apartment import MAX_FILE_BYTES, parse_apartment
from dusty_cli.model.settings import SETTING_NAMES, check_setting, describe
from dusty_cli.names import printable, suggestion
from dusty_cli.reading import yamlread
from dusty_cli.reading.files import TooBig, kind_of, read_bounded, reason
from dusty_cli.reading.yamlread import Pair
from dusty_cli.sweeps.globs import GlobError, matches
from dusty_cli.sweeps.plan import (
    MAX_COMBINATIONS,
    MAX_RUNS,
    Recipe,
    SweepApartment,
    SweepError,
    SweepPlan,
    default_out,
    relative,
    resolved,
    times_path,
)

MAX_SWEEP_BYTES = 1024 * 1024
"""Sweep files larger than this (1 MiB) are refused before parsing."""
MAX_SEEDS = 1_000_000
TOP_KEYS = ("apartments", "settings", "seeds")
GENERATORS = {
    "grid": ("width", "height"),
    "building": ("floors", "rooms_per_floor"),
    "random": ("rooms", "extra_doors"),
}
"""Each generator's own keys (all required but ``extra_doors``); every generator also takes seed, dusty and name."""
GENERATOR_COMMON = ("generate", "seed", "dusty", "name")
_PLANS = {"grid": "grid", "building": "building", "random": "random floor plan"}


def load_sweep(path: str | Path, out: str | Path | None = None) -> SweepPlan:
    """Read and check the sweep file at ``path``, load its apartments and check every combination on each.

    ``out`` is the results file (default: beside the sweep file); a glob never takes it in."""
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
    return parse_sweep(data, source=str(path), folder=Path(path).parent, outputs=(results, times_path(results)))


def parse_sweep(
    data: bytes | str, source: str = "<sweep>", folder: str | Path = ".", outputs: tuple[Path, ...] = ()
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
    return _SweepReader(source, Path(folder), outputs).read(text)


class _SweepReader(yamlread.EventReader[SweepPlan]):
    """The sweep file on the public YAML event reader (anchors, tags, special words and syntax errors refused
    at the place they appear; keys checked as they arrive); its few small sections are read whole."""

    error = SweepError
    file_kind = "the sweep file"
    needs = "a sweep needs apartments (and settings and seeds)"
    one_document = "a sweep file holds one, so remove the '---' line and what follows"
    top_keys = TOP_KEYS

    def __init__(self, source: str, folder: Path, outputs: tuple[Path, ...] = ()) -> None:
        super().__init__(source)
        self.folder = folder
        self.skipped = (Path(source), *outputs)  # a glob like * beside the sweep file must not take these in

    def section(self, key: yaml.ScalarNode, event: yaml.Event) -> yaml.Node:
        return self.whole_node(event, f"'{key.value}'")

    def build(self, top: dict[str, Pair]) -> SweepPlan:
        return self.plan(top)

    def whole_node(self, event: yaml.Event, what: str, depth: int = 3) -> yaml.Node:
        """A node with every item (a sweep file is small), at most ``depth`` collections deep; a mapping's keys
        are plain words, each once (which keys are known is checked where the mapping is read)."""
        if isinstance(event, yaml.ScalarEvent):
            return self.scalar(event)
        node = self.stub(event)
        if depth <= 0:  # deeper than any part of a sweep file: refused where it is read, as a list or mapping
            self.skip()
            return node
        if isinstance(node, yaml.SequenceNode):
            while not isinstance(item := self.next(), yaml.SequenceEndEvent):
                node.value.append(self.whole_node(item, what, depth - 1))
            return node
        seen: dict[str, Pair] = {}
        while not isinstance(item := self.next(), yaml.MappingEndEvent):
            if not isinstance(item, yaml.ScalarEvent):
                stub = self.stub(item)
                raise self.fail(stub, f"keys of {what} must be plain words, not {yamlread.kind(stub)}")
            key = self.scalar(item)
            if key.value in seen:
                raise self.fail(
                    key,
                    f"duplicate key '{yamlread.shown(key.value)}' (first on line "
                    f"{yamlread.line(seen[key.value][0])}); keep only one of them",
                )
            seen[key.value] = (key, self.whole_node(self.next(), what, depth - 1))
            node.value.append(seen[key.value])
        return node

    def mapping(self, node: yaml.Node, what: str, allowed: tuple[str, ...]) -> dict[str, Pair]:
        """The entries of a mapping read by ``whole_node``, each key one of ``allowed``."""
        if not isinstance(node, yaml.MappingNode):
            raise self.fail(node, f"{what} must be a mapping of keys to values, not {yamlread.kind(node)}")
        entries = {}
        for key, value in node.value:
            if key.value not in allowed:
                hint = suggestion(key.value, allowed, noun="keys", limit=len(allowed))
                raise self.fail(key, f"unknown key '{yamlread.shown(key.value)}' in {what}; {hint}")
            entries[key.value] = (key, value)
        return entries

    def sequence(self, node: yaml.Node, what: str, example: str) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            raise self.fail(node, f"'{what}' must be a list, like {what}: {example}, not {yamlread.kind(node)}")
        return node.value

    def plan(self, top: dict[str, Pair]) -> SweepPlan:
        if "apartments" not in top:
            raise SweepError(
                f"{self.where}: missing key 'apartments'; add a list of apartment files, "
                "like apartments: [apartments/*.yaml]"
            )
        swept, values, nodes = self.settings(top["settings"][1]) if "settings" in top else ((), (), {})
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
        self.check_combinations(plan, nodes, top)
        return plan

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

    # --- apartments

    def apartments(self, node: yaml.Node) -> Iterator[SweepApartment]:
        items = self.sequence(node, "apartments", "[apartments/*.yaml]")
        if not items:
            raise self.fail(node, "'apartments' is empty; list at least one apartment file, glob or generator")
        for item in items:
            if isinstance(item, yaml.MappingNode):
                yield self.generated(item)
            elif isinstance(item, yaml.ScalarNode) and item.tag == yamlread.TAG + "str" and item.value.strip():
                yield from self.files(item)
            else:
                raise self.fail(
                    item,
                    f"an apartment must be a path, a glob or a generator like "
                    f"{{generate: grid, width: 5, height: 5}}, not {yamlread.kind(item)}",
                )

    def files(self, node: yaml.ScalarNode) -> Iterator[SweepApartment]:
        written = node.value.strip()
        pattern = self.folder / written
        if any(char in written for char in "*?["):
            try:
                found = [path for path in matches(pattern) if not any(_same(path, other) for other in self.skipped)]
            except GlobError as error:
                raise self.fail(node, f"'{yamlread.shown(written)}' {error}; narrow the pattern") from None
            if not found:
                raise self.fail(
                    node, f"'{written}' matches no file; check the pattern (it is relative to the sweep file)"
                )
        else:
            problem = _not_a_file(pattern)
            if problem is not None:
                raise self.fail(node, f"'{written}': {problem}; give an apartment file (relative to the sweep file)")
            found = [pattern]
        for path in found:
            yield self.file(node, path)

    def file(self, node: yaml.Node, path: Path) -> SweepApartment:
        try:
            data, _ = read_bounded(path, MAX_FILE_BYTES, regular_only=True)
        except TooBig:
            raise self.fail(
                node, f"'{path}': larger than the {MAX_FILE_BYTES // 2**20} MiB limit for apartment files"
            ) from None
        except OSError as error:
            raise self.fail(node, f"'{path}': cannot read the apartment file ({reason(error)})") from None
        apartment = parse_apartment(data, source=str(path), path=os.path.abspath(path))
        return SweepApartment(
            name=apartment.name,
            path=relative(path, self.folder),
            generated=None,
            digest=apartment.digest,
            rooms=len(apartment.rooms),
            doors=len(apartment.doors),
            source=str(path),
            training=apartment.training,
            training_places=apartment.training_places,
            kept=apartment,
            data=data,
        )

    def generated(self, node: yaml.MappingNode) -> SweepApartment:
        kind_node = next(
            (value for key, value in node.value if isinstance(key, yaml.ScalarNode) and key.value == "generate"), None
        )
        if kind_node is None:
            raise self.fail(node, f"a generator needs 'generate', one of {', '.join(GENERATORS)}")
        kind = kind_node.value if isinstance(kind_node, yaml.ScalarNode) else None
        if kind not in GENERATORS:
            raise self.fail(
                kind_node, f"'generate' must be one of {', '.join(GENERATORS)}, not {yamlread.kind(kind_node)}"
            )
        own = GENERATORS[kind]
        entries = self.mapping(node, f"the {kind} generator", GENERATOR_COMMON + own)
        for name in own:
            if name not in entries and name != "extra_doors":
                raise self.fail(node, f"the {kind} generator needs '{name}'; add {name}: N")
        numbers = {}
        for name in (*own, "seed", "dusty"):
            if name in entries:
                least = 0 if name in ("seed", "extra_doors") else 1
                numbers[name] = self.whole(entries[name][1], f"'{name}' of the {kind} generator", least)
        name = self.text(entries["name"][1], "'name' of the generator") if "name" in entries else None
        from dusty_cli.run import generate

        make = {"grid": generate.grid_plan, "building": generate.building_plan, "random": generate.random_plan}[kind]
        arguments = tuple(numbers[k] for k in own if k in numbers)
        try:
            plan = make(*arguments, seed=numbers.get("seed", 0), dusty=numbers.get("dusty"), name=name)
        except UsageError as error:
            raise self.fail(node, f"cannot generate this {_PLANS[kind]}: {error}") from None
        # only the digest is kept: the apartment is made again where its runs run
        digest = hashlib.sha256(plan.to_yaml().encode("utf-8")).hexdigest()
        recipe = Recipe(kind, arguments, numbers.get("seed", 0), numbers.get("dusty"), name)
        return SweepApartment(
            name=plan.name,
            path=None,
            generated=plan.command,
            digest=digest,
            rooms=len(plan.rooms),
            doors=len(plan.doors),
            source=f"{yamlread.place(self.source, node)} ({plan.command})",
            recipe=recipe,
        )

    def whole(self, node: yaml.Node, what: str, least: int) -> int:
        value = yamlread.number(node) if node.tag == yamlread.TAG + "int" else None
        if not isinstance(value, int) or isinstance(value, bool) or value < least:
            shown = (
                node.value
                if isinstance(node, yaml.ScalarNode) and node.tag != yamlread.TAG + "null"
                else yamlread.kind(node)
            )
            raise self.fail(node, f"{what} must be a whole number of at least {least}, not {shown}")
        return value

    # --- settings and seeds

    def settings(self, node: yaml.Node) -> tuple[tuple[str, ...], tuple[tuple[Any, ...], ...], dict[str, yaml.Node]]:
        entries = self.mapping(node, "'settings'", SETTING_NAMES)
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


def _not_a_file(path: Path) -> str | None:
    """Why ``path`` is not an apartment file to read (None when it is a regular file)."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return "no such file"
    except (OSError, ValueError) as error:
        return reason(error) if isinstance(error, OSError) else "the path holds a NUL character"
    if stat.S_ISDIR(mode):
        return "is a directory"
    if not stat.S_ISREG(mode):
        return f"is {kind_of(mode)}, not an apartment file"
    return None


def _same(one: Path, other: Path) -> bool:
    try:
        return one.resolve() == other.resolve()
    except (OSError, RuntimeError):
        return False
