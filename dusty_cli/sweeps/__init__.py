"""Sweeps: a sweep file -> a plan of runs -> results streamed to JSON Lines -> a summary per combination.

A sweep file names apartments (files, globs, generator specs), training settings
(each one value or a list: the sweep runs their Cartesian product) and a number
of seeds. Each run is one call of ``run.sweep_run``; run i of a combination uses
``SeedSequence(seed).spawn(seeds)[i]``, the stream of ``train --seeds``.

The results file holds one line per run and nothing else, so it is reproducible
byte for byte. A run's key is a hash of its apartment's digest, its resolved
settings and its seed index: a rerun skips the keys already in the file. While
a sweep runs, whole lines are appended per batch (then fsync), so a crash or
Ctrl-C loses at most the runs in flight; a torn last line is dropped when the
sweep resumes. At the end the file is rewritten sorted by key (an external
sort: memory stays flat), so it is the same bytes whatever the order runs
finished in and whatever engine ran them. Timings go to a side file.

Engines: local processes (``concurrent.futures``, runs batched per task), or a
Dask distributed cluster (the ``dask`` extra). Apartments travel to workers as
their YAML bytes, never as paths: workers need no shared file system.

This module never prints; the YAML checks are the apartment loader's.
"""

from __future__ import annotations

import contextlib
import glob
import hashlib
import heapq
import itertools
import json
import math
import os
import socket
import tempfile
import time
from array import array
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from dusty_cli.errors import ApartmentError, DustyError, SettingsError, UsageError
from dusty_cli.model import apartment as loader
from dusty_cli.model.apartment import Apartment, load_apartment, parse_apartment
from dusty_cli.model.settings import SETTING_NAMES, Settings, check_setting, describe
from dusty_cli.names import suggestion
from dusty_cli.run import ProgressFactory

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
SORT_CHUNK_LINES = 50_000
"""The final sort of the results file holds at most this many lines in memory at once."""
BATCH_SECONDS = 0.1
"""A batch of runs should take about this long: long enough that handing it out costs little, short
enough that the last batches finish together and Ctrl-C loses little."""
MAX_BATCH = 256
KEY_LENGTH = 32
"""Hex digits of a run key (128 bits of SHA-256)."""
DASK_EXTRA = "pip install 'dusty[dask]'"
RESUME = "the runs that finished are in the results file; run the sweep again to resume"


class SweepError(DustyError):
    """A sweep file or its results file cannot be used; the message names the file and the place."""


# ----------------------------------------------------------------------------
# The plan


@dataclass(frozen=True, eq=False)
class SweepApartment:
    """An apartment of a sweep, with what its results lines record of it and the bytes sent to workers."""

    apartment: Apartment
    path: str | None
    """The file, relative to the sweep file's folder (None for a generated apartment)."""
    generated: str | None
    """The ``dusty generate`` command that makes it, for a generated apartment."""
    data: bytes
    """The apartment's YAML exactly as parsed (its SHA-256 is the apartment's digest)."""

    @property
    def record(self) -> dict[str, Any]:
        record = {"name": self.apartment.name, "path": self.path, "sha256": self.apartment.digest}
        if self.generated is not None:
            record["generated"] = self.generated
        return record


@dataclass(frozen=True, eq=False)
class SweepPlan:
    """A checked sweep file: its apartments, settings combinations (file order) and seeds per combination."""

    source: str
    apartments: tuple[SweepApartment, ...]
    swept: tuple[str, ...]
    """The settings the file names, in file order."""
    combinations: tuple[Mapping[str, Any], ...]
    """The Cartesian product of the file's settings, as flags for ``run.sweep_run``."""
    seeds: int
    settings: tuple[tuple[Settings, ...], ...]
    """``settings[a][c]``: combination c resolved on apartment a (its file's training section under it)."""
    duplicates: int = 0
    """Apartments listed more than once (same bytes), run once."""

    @property
    def runs(self) -> int:
        return len(self.apartments) * len(self.combinations) * self.seeds

    def specs(self) -> Iterator[RunSpec]:
        """Every run of the plan, apartment by apartment, combination by combination, seed by seed."""
        for a, place in enumerate(self.apartments):
            for c in range(len(self.combinations)):
                prefix = _key_prefix(place.apartment.digest, self.settings[a][c])
                for index in range(self.seeds):
                    yield RunSpec(_run_key(prefix, index), a, c, index)

    def lookup(self) -> dict[tuple[str, str], int]:
        """(apartment digest, canonical settings JSON) -> combination index, to place a results line."""
        return {
            (place.apartment.digest, canonical(self.settings[a][c].as_dict())): c
            for a, place in enumerate(self.apartments)
            for c in range(len(self.combinations))
        }


@dataclass(frozen=True)
class RunSpec:
    key: str
    apartment: int
    combination: int
    seed_index: int


def canonical(data: Any) -> str:
    """JSON text that is the same for equal data: sorted keys, no spaces."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def _key_prefix(digest: str, settings: Settings) -> bytes:
    return canonical({"apartment": digest, "settings": settings.as_dict()}).encode("utf-8")


def _run_key(prefix: bytes, seed_index: int) -> str:
    return hashlib.sha256(prefix + b"|" + str(seed_index).encode("ascii")).hexdigest()[:KEY_LENGTH]


def run_key(digest: str, settings: Settings, seed_index: int) -> str:
    """The key of a run: a hash of its apartment's digest, its resolved settings and its seed index."""
    return _run_key(_key_prefix(digest, settings), seed_index)


# ----------------------------------------------------------------------------
# Reading the sweep file (with the apartment loader's YAML checks)


def load_sweep(path: str | Path) -> SweepPlan:
    """Read and check the sweep file at ``path``, load its apartments and check every combination on each."""
    from dusty_cli.reading.files import TooBig, read_bounded, reason

    where = str(path)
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
    return parse_sweep(data, source=where, folder=Path(path).parent)


def parse_sweep(data: bytes | str, source: str = "<sweep>", folder: str | Path = ".") -> SweepPlan:
    """Check sweep YAML; apartment paths and globs are relative to ``folder``."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = raw[: error.start].count(b"\n") + 1
        raise SweepError(f"{source}:{line}: the file is not UTF-8 text; save it as UTF-8") from None
    if not text.strip():
        raise SweepError(f"{source}: the file is empty; a sweep needs apartments (and settings and seeds)")
    try:
        loader._check_characters(text, source)
        loader._check_tabs(text, source)
        return _SweepReader(source, Path(folder)).read(text)
    except ApartmentError as error:  # the loader's YAML checks: the same messages, for a sweep file
        raise SweepError(str(error)) from None


class _SweepReader(loader._Reader):
    """The apartment loader's event reader (anchors, tags, special words and syntax errors refused at the
    place they appear; keys checked as they arrive), for the few small sections of a sweep file."""

    def __init__(self, source: str, folder: Path) -> None:
        super().__init__(source, "")
        self.folder = folder

    def document(self) -> SweepPlan:  # called by ``read``, which turns YAML errors into one line
        self.next()  # the stream starts
        if isinstance(self.next(), yaml.StreamEndEvent):
            raise SweepError(
                f"{self.where}: the file holds only comments; a sweep needs apartments (and settings and seeds)"
            )
        event = self.next()
        if not isinstance(event, yaml.MappingStartEvent):
            node = self.scalar(event) if isinstance(event, yaml.ScalarEvent) else self.stub(event)
            raise self.fail(node, f"the sweep file must be a mapping of keys to values, not {loader._kind(node)}")
        top: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        while not isinstance(event := self.next(), yaml.MappingEndEvent):
            key = self.key(event, "the sweep file", TOP_KEYS, top)
            top[key.value] = (key, self.whole_node(self.next(), f"'{key.value}'"))
        self.next()  # the document ends
        event = self.next()
        self.streaming = False
        if isinstance(event, yaml.DocumentStartEvent):
            raise SweepError(
                f"{loader._mark(self.where, event.start_mark)}: a second YAML document starts here; a sweep "
                "file holds one, so remove the '---' line and what follows"
            )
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
        seen: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        while not isinstance(item := self.next(), yaml.MappingEndEvent):
            if not isinstance(item, yaml.ScalarEvent):
                stub = self.stub(item)
                raise self.fail(stub, f"keys of {what} must be plain words, not {loader._kind(stub)}")
            key = self.scalar(item)
            if key.value in seen:
                raise self.fail(
                    key,
                    f"duplicate key '{loader._shown(key.value)}' (first on line "
                    f"{loader._line(seen[key.value][0])}); keep only one of them",
                )
            seen[key.value] = (key, self.whole_node(self.next(), what, depth - 1))
            node.value.append(seen[key.value])
        return node

    def mapping(self, node: yaml.Node, what: str, allowed: tuple[str, ...]) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        """The entries of a mapping read by ``whole_node``, each key one of ``allowed``."""
        if not isinstance(node, yaml.MappingNode):
            raise self.fail(node, f"{what} must be a mapping of keys to values, not {loader._kind(node)}")
        entries = {}
        for key, value in node.value:
            if key.value not in allowed:
                hint = suggestion(key.value, allowed, noun="keys", limit=len(allowed))
                raise self.fail(key, f"unknown key '{loader._shown(key.value)}' in {what}; {hint}")
            entries[key.value] = (key, value)
        return entries

    def sequence(self, node: yaml.Node, what: str, example: str) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            raise self.fail(node, f"'{what}' must be a list, like {what}: {example}, not {loader._kind(node)}")
        return node.value

    def plan(self, top: dict[str, tuple[yaml.Node, yaml.Node]]) -> SweepPlan:
        if "apartments" not in top:
            raise SweepError(
                f"{self.where}: missing key 'apartments'; add a list of apartment files, "
                "like apartments: [apartments/*.yaml]"
            )
        places, duplicates, seen = [], 0, set()
        for place in self.apartments(top["apartments"][1]):
            if place.apartment.digest in seen:
                duplicates += 1
                continue
            seen.add(place.apartment.digest)
            places.append(place)
        swept, values, nodes = self.settings(top["settings"][1]) if "settings" in top else ((), (), {})
        seeds = self.seeds(top["seeds"][1]) if "seeds" in top else 1
        combinations = tuple(dict(zip(swept, combo)) for combo in itertools.product(*values))
        settings = tuple(
            tuple(self.resolved(place.apartment, combo, nodes, top) for combo in combinations) for place in places
        )
        return SweepPlan(self.source, tuple(places), swept, combinations, seeds, settings, duplicates)

    # --- apartments

    def apartments(self, node: yaml.Node) -> Iterator[SweepApartment]:
        items = self.sequence(node, "apartments", "[apartments/*.yaml]")
        if not items:
            raise self.fail(node, "'apartments' is empty; list at least one apartment file, glob or generator")
        for item in items:
            if isinstance(item, yaml.MappingNode):
                yield self.generated(item)
            elif isinstance(item, yaml.ScalarNode) and item.tag == loader._YAML + "str" and item.value.strip():
                yield from self.files(item)
            else:
                raise self.fail(
                    item,
                    f"an apartment must be a path, a glob or a generator like "
                    f"{{generate: grid, width: 5, height: 5}}, not {loader._kind(item)}",
                )

    def files(self, node: yaml.Node) -> Iterator[SweepApartment]:
        written = node.value.strip()
        pattern = self.folder / written
        if glob.has_magic(written):
            itself = Path(self.source).resolve()  # a glob like *.yaml beside the sweep file must not take it in
            found = sorted(
                Path(p)
                for p in glob.glob(str(pattern), recursive=True)
                if Path(p).is_file() and Path(p).resolve() != itself
            )
            if not found:
                raise self.fail(
                    node, f"'{written}' matches no file; check the pattern (it is relative to the sweep file)"
                )
        else:
            if not pattern.is_file():
                what = "is a directory" if pattern.is_dir() else "no such file"
                raise self.fail(node, f"'{written}': {what}; give an apartment file (relative to the sweep file)")
            found = [pattern]
        for path in found:
            apartment = load_apartment(path)
            data = path.read_bytes()
            yield SweepApartment(apartment, _relative(path, self.folder), None, data)

    def generated(self, node: yaml.MappingNode) -> SweepApartment:
        kind_node = next(
            (value for key, value in node.value if isinstance(key, yaml.ScalarNode) and key.value == "generate"), None
        )
        if kind_node is None:
            raise self.fail(node, f"a generator needs 'generate', one of {', '.join(GENERATORS)}")
        kind = kind_node.value if isinstance(kind_node, yaml.ScalarNode) else None
        if kind not in GENERATORS:
            raise self.fail(
                kind_node, f"'generate' must be one of {', '.join(GENERATORS)}, not {loader._kind(kind_node)}"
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
        try:
            plan = make(
                *(numbers[k] for k in own if k in numbers),
                seed=numbers.get("seed", 0),
                dusty=numbers.get("dusty"),
                name=name,
            )
        except UsageError as error:
            raise self.fail(node, f"cannot generate this {_PLANS[kind]}: {_as_keys(str(error))}") from None
        text = plan.to_yaml()
        apartment = parse_apartment(text, source=f"{loader._place(self.source, node)} ({plan.command})")
        return SweepApartment(apartment, None, plan.command, text.encode("utf-8"))

    def whole(self, node: yaml.Node, what: str, least: int) -> int:
        value = loader._number(node) if node.tag == loader._YAML + "int" else None
        if not isinstance(value, int) or isinstance(value, bool) or value < least:
            shown = (
                node.value
                if isinstance(node, yaml.ScalarNode) and node.tag != loader._YAML + "null"
                else loader._kind(node)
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
            checked: list[Any] = []
            lines: list[int] = []
            for item in items:
                one = self.setting(name, item)
                if one in checked:
                    first = lines[checked.index(one)]
                    raise self.fail(
                        item,
                        f"in 'settings': {name} lists {item.value} twice (first on line {first}); list each value once",
                    )
                checked.append(one)
                lines.append(loader._line(item))
            values.append(tuple(checked))
        return tuple(entries), tuple(values), {name: entries[name][1] for name in entries}

    def setting(self, name: str, node: yaml.Node) -> Any:
        if node.tag == loader._YAML + "null" and name != "check_every":
            raise self.fail(node, f"in 'settings': {name} has no value; give {describe(name)}, or a list of them")
        if not isinstance(node, yaml.ScalarNode):
            raise self.fail(
                node, f"in 'settings': a value of {name} must be {describe(name)}, not {loader._kind(node)}"
            )
        if node.tag == loader._YAML + "null":
            return None  # check_every: the automatic window
        number = loader._number(node)  # a number as written: 017, 1:30 or 1_000 are refused with advice
        if isinstance(number, loader._Surprise):
            raise self.fail(node, f"in 'settings': {name} is written {loader._shown(node.value)}, {number.advice}")
        try:
            return check_setting(name, number)
        except SettingsError:
            numeric = isinstance(number, (int, float, loader._Digits)) and not isinstance(number, bool)
            shown = loader._digits_shown(node.value) if numeric else loader._kind(node)
            raise self.fail(node, f"in 'settings': {name} must be {describe(name)}, not {shown}") from None

    def seeds(self, node: yaml.Node) -> int:
        seeds = self.whole(node, "'seeds'", 1)
        if seeds > MAX_SEEDS:
            raise self.fail(node, f"'seeds' must be at most {MAX_SEEDS:,}, not {seeds:,}")
        return seeds

    def resolved(self, apartment: Apartment, combo: Mapping[str, Any], nodes: Mapping[str, yaml.Node], top) -> Settings:
        from dusty_cli.run import settings_for

        try:
            return settings_for(apartment, combo)
        except SettingsError as error:
            at = next(
                (nodes[name] for name in error.settings if name in nodes),
                top["settings"][1] if "settings" in top else None,
            )
            shown = ", ".join(f"{name}={_shown(value)}" for name, value in combo.items())
            raise self.fail(
                at,
                f"in 'settings': the combination {shown} does not work on {apartment.source}: {error}; "
                "change the sweep's settings",
            ) from error


_FLAG_KEYS = (
    ("--rooms-per-floor", "rooms_per_floor"),
    ("--extra-doors", "extra_doors"),
    ("--floors", "floors"),
    ("--rooms", "rooms"),
    ("--dusty", "dusty"),
    ("--seed", "seed"),
    ("--name", "name"),
    ("grid width W", "width"),
    ("grid height H", "height"),
)


def _as_keys(message: str) -> str:
    """A generator's message with its command-line flags named as the sweep file's keys."""
    for flag, key in _FLAG_KEYS:
        message = message.replace(flag, key)
    return message


def _shown(value: Any) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)


def _relative(path: Path, folder: Path) -> str:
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


# ----------------------------------------------------------------------------
# The results file


def result_line(plan: SweepPlan, spec: RunSpec, outcome: Mapping[str, Any]) -> str:
    """The results line of a run: the key first (so sorting lines sorts keys), then what the run was and did."""
    record = {
        "key": spec.key,
        "apartment": plan.apartments[spec.apartment].record,
        "settings": plan.settings[spec.apartment][spec.combination].as_dict(),
        "seed_index": spec.seed_index,
        **outcome,
    }
    return json.dumps(record, separators=(",", ":"), ensure_ascii=False) + "\n"


def repair(results: Path) -> int:
    """Drop a torn last line (a crash mid-append); return the bytes dropped."""
    try:
        with results.open("rb+") as handle:
            size = handle.seek(0, os.SEEK_END)
            if size == 0:
                return 0
            position = size
            while position > 0:  # back to the last newline, a block at a time
                start = max(0, position - 65536)
                handle.seek(start)
                block = handle.read(position - start)
                newline = block.rfind(b"\n")
                if newline >= 0:
                    keep = start + newline + 1
                    break
                position = start
            else:
                keep = 0
            if keep < size:
                handle.truncate(keep)
                handle.flush()
                os.fsync(handle.fileno())
            return size - keep
    except FileNotFoundError:
        return 0
    except OSError as error:
        raise SweepError(f"{results}: cannot read the results file ({error.strerror}); check the path") from None


def read_results(results: Path, *, complete_only: bool = False) -> Iterator[dict[str, Any]]:
    """The lines of a results file, checked; ``complete_only`` skips a torn last line instead of failing."""
    try:
        handle = results.open("r", encoding="utf-8", newline="\n")
    except FileNotFoundError:
        return
    except OSError as error:
        raise SweepError(f"{results}: cannot read the results file ({error.strerror}); check the path") from None
    with handle:
        for number, line in enumerate(handle, start=1):
            if not line.endswith("\n") and complete_only:
                return
            try:
                record = json.loads(line)
            except ValueError:
                record = None
            if not isinstance(record, dict) or not isinstance(record.get("key"), str) or not _is_result(record):
                raise SweepError(
                    f"{results}:{number}: this line is not a sweep result; give another results file, "
                    "or move this one away"
                )
            yield record


_RESULT_FIELDS = ("apartment", "settings", "seed_index", "max_error", "episodes_run", "all_optimal")


def _is_result(record: Mapping[str, Any]) -> bool:
    return (
        all(name in record for name in _RESULT_FIELDS)
        and isinstance(record["apartment"], dict)
        and isinstance(record["settings"], dict)
        and isinstance(record["seed_index"], int)
    )


def _planned(plan: SweepPlan, lookup: Mapping[tuple[str, str], int], record: Mapping[str, Any]) -> int | None:
    """The combination of a results line when the line is a run of ``plan``, else None."""
    combination = lookup.get((record["apartment"].get("sha256"), canonical(record["settings"])))
    if combination is None or not 0 <= record["seed_index"] < plan.seeds:
        return None
    return combination


def count_done(plan: SweepPlan, results: Path) -> int:
    """How many runs of ``plan`` the results file holds already (nothing is changed)."""
    lookup = plan.lookup()
    keys = set()
    for record in read_results(results, complete_only=True):
        if _planned(plan, lookup, record) is not None:
            keys.add(record["key"])
    return len(keys)


def _append(handle, text: str) -> None:
    """Append whole lines and make them durable before going on."""
    handle.write(text)
    handle.flush()
    os.fsync(handle.fileno())


def finish(results: Path) -> None:
    """Rewrite the results file sorted by key, one line per key, atomically.

    An external sort: sorted chunks of ``SORT_CHUNK_LINES`` lines spill to temporary files (binary, small
    buffers: UTF-8 bytes sort as their text does), then one merge streams them into the new file. Memory
    holds one chunk, then a few kB per chunk file.
    """
    chunks: list[Any] = []
    try:
        with results.open("rb") as handle:
            while True:
                lines = list(itertools.islice(handle, SORT_CHUNK_LINES))
                if not lines:
                    break
                lines.sort()
                if len(lines) < SORT_CHUNK_LINES and not chunks:
                    chunks.append(lines)  # the whole file in one chunk: no temp file
                    break
                spill = tempfile.TemporaryFile("w+b", buffering=_SPILL_BUFFER)
                spill.writelines(lines)
                spill.seek(0)
                chunks.append(spill)
                del lines
        _write_atomic_lines(results, _unique_keys(heapq.merge(*chunks)))
    finally:
        for chunk in chunks:
            if not isinstance(chunk, list):
                chunk.close()


_SPILL_BUFFER = 4096


def _unique_keys(lines: Iterable[bytes]) -> Iterator[bytes]:
    previous = None
    for line in lines:
        key = line[: 9 + KEY_LENGTH]  # '{"key":"', the key and its closing quote
        if key != previous:
            yield line
        previous = key


def _write_atomic_lines(path: Path, lines: Iterable[bytes]) -> None:
    from dusty_cli.reading.files import write_atomic

    try:
        write_atomic(path, lines)
    except OSError as error:
        raise SweepError(f"{path}: cannot write the results file ({error.strerror}); check the path") from None


# ----------------------------------------------------------------------------
# Running


def execute(
    plan: SweepPlan, results: Path, *, engine: Any, kernel: str = "auto", progress: Any = None
) -> tuple[int, int]:
    """Run the runs of ``plan`` that ``results`` lacks, then sort the file; return (ran, skipped)."""
    results = Path(results)
    repair(results)
    lookup = plan.lookup()
    done = {record["key"] for record in read_results(results) if _planned(plan, lookup, record) is not None}
    todo_count = plan.runs - len(done)
    report = progress(todo_count) if progress is not None and todo_count else None
    payload = _Payload({place.apartment.digest: (place.data, place.apartment.source) for place in plan.apartments})
    sizes = BatchSizes(todo_count, engine.workers)
    tasks = (_task(plan, spec) for spec in plan.specs() if spec.key not in done)
    specs = {}
    ran = 0
    try:
        results.parent.mkdir(parents=True, exist_ok=True)
        if not todo_count:
            return 0, len(done)
        with (
            results.open("a", encoding="utf-8", newline="\n") as out,
            times_path(results).open("a", encoding="utf-8", newline="\n") as times,
        ):
            finished = contextlib.closing(engine.map(payload, _batches(tasks, sizes, specs), plan.seeds, kernel))
            with finished as batches:
                for outcomes in batches:
                    lines, timing = [], []
                    for key, outcome, seconds, worker in outcomes:
                        lines.append(result_line(plan, specs.pop(key), outcome))
                        timing.append(json.dumps({"key": key, "seconds": round(seconds, 6), "worker": worker}) + "\n")
                    sizes.record(len(outcomes), sum(seconds for _, _, seconds, _ in outcomes))
                    _append(out, "".join(lines))
                    times.write("".join(timing))
                    times.flush()
                    ran += len(lines)
                    if report is not None:
                        report(ran)
    except OSError as error:
        raise SweepError(f"{results}: cannot write the results file ({error.strerror}); check the path") from None
    finally:
        engine.close()
        if results.exists():
            finish(results)  # sorted even after Ctrl-C: the file is always a valid, sorted prefix of the sweep
    return ran, len(done)


def _task(plan: SweepPlan, spec: RunSpec) -> tuple[RunSpec, tuple[str, str, Mapping[str, Any], int]]:
    digest = plan.apartments[spec.apartment].apartment.digest
    return spec, (spec.key, digest, plan.combinations[spec.combination], spec.seed_index)


def _batches(tasks: Iterator, sizes: BatchSizes, specs: dict) -> Iterator[list]:
    """Tasks in lists of ``sizes.next()``, lazily; ``specs`` keeps the runs in flight (key -> spec) for the results lines."""
    while True:
        chunk = list(itertools.islice(tasks, sizes.next()))
        if not chunk:
            return
        for spec, _ in chunk:
            specs[spec.key] = spec
        yield [task for _, task in chunk]


class BatchSizes:
    """How many runs the next batch gets: about ``BATCH_SECONDS`` of work at the run time measured so far
    (one run until a run has been timed), and no more than a share of what is left, so that the workers
    finish together. The sizes change only how runs are handed out, never a result."""

    def __init__(self, runs: int, workers: int) -> None:
        self.left, self.workers = runs, max(1, workers)
        self.runs, self.seconds = 0, 0.0

    def record(self, runs: int, seconds: float) -> None:
        self.runs += runs
        self.seconds += seconds

    def next(self) -> int:
        if self.runs == 0:
            size = 1
        elif self.seconds <= 0:
            size = MAX_BATCH
        else:
            size = int(BATCH_SECONDS * self.runs / self.seconds)
        share = math.ceil(self.left / (2 * self.workers))  # the tail: smaller batches as the end nears
        size = max(1, min(size, MAX_BATCH, share))
        self.left -= size
        return size


class _Payload:
    """The sweep's apartments as bytes, by digest: sent once to each worker (a Dask future, a pool initializer)."""

    def __init__(self, apartments: Mapping[str, tuple[bytes, str]]) -> None:
        self.apartments = dict(apartments)


_parsed: dict[str, Apartment] = {}
_judges: dict[tuple[str, str], Any] = {}
_JUDGES_KEPT = 8
_pool_payload: list[_Payload] = []


def run_batch(payload: _Payload, batch: list, seeds: int, kernel: str) -> list[tuple[str, dict[str, Any], float, str]]:
    """Run a batch of runs where this function runs (the parent, a pool process, a Dask worker)."""
    from dusty_cli import run

    worker = f"{socket.gethostname()}:{os.getpid()}"
    outcomes = []
    for key, digest, flags, seed_index in batch:
        started = time.perf_counter()
        apartment = _parsed.get(digest)
        if apartment is None:
            data, source = payload.apartments[digest]
            apartment = _parsed[digest] = parse_apartment(data, source=source)
            if len(_parsed) > 64:
                _parsed.pop(next(iter(_parsed)))
        settings = run.settings_for(apartment, flags)
        # what the runs are judged against depends on the apartment and the settings, not on the seed
        judge = (digest, canonical({**settings.as_dict(), "seed": None}))
        judged_by = _judges.get(judge)
        if judged_by is None:
            judged_by = _judges[judge] = run.references(apartment, settings)
            if len(_judges) > _JUDGES_KEPT:
                _judges.pop(next(iter(_judges)))
        result = run.sweep_run(apartment, flags, seed_index, seeds, kernel=kernel, judged_by=judged_by)
        outcomes.append((key, outcome_of(result), time.perf_counter() - started, worker))
    return outcomes


def outcome_of(result: Any) -> dict[str, Any]:
    """What a results line says a run did."""
    convergence = result.convergence
    return {
        "steps": result.steps,
        "episodes_run": result.episodes,
        "stopped_early": result.stopped_early,
        "max_error": result.max_error,
        "max_error_q_star": convergence.max_error,
        "optimal_rooms": convergence.optimal_rooms,
        "rooms": convergence.reaching_rooms,
        "cannot_reach": convergence.cannot_reach,
        "all_optimal": convergence.all_optimal,
    }


def _pool_start(payload: _Payload) -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle: it stops the workers
    _pool_payload[:] = [payload]


def _pool_batch(batch: list, seeds: int, kernel: str) -> list:
    return run_batch(_pool_payload[0], batch, seeds, kernel)


# ----------------------------------------------------------------------------
# Engines


def default_jobs() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def engine_for(jobs: int | None = None, scheduler: Any = None) -> Any:
    """The local engine with ``jobs`` processes, or the Dask engine when a scheduler is given."""
    if scheduler is not None:
        if jobs is not None:
            raise UsageError("give either a number of local jobs or a Dask scheduler, not both")
        return DaskEngine(scheduler)
    jobs = default_jobs() if jobs is None else jobs
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise UsageError(f"jobs must be a whole number of at least 1, not {jobs!r}")
    return LocalEngine(jobs)


class LocalEngine:
    """``jobs`` processes of this machine (``concurrent.futures``); one job runs in this process."""

    def __init__(self, jobs: int) -> None:
        self.jobs = jobs
        self.workers = jobs

    def close(self) -> None:
        pass

    def map(self, payload: _Payload, batches: Iterator[list], seeds: int, kernel: str) -> Iterator[list]:
        """The outcomes of each batch, in the order batches finish; a few batches per worker in flight."""
        if self.jobs == 1:
            for batch in batches:
                yield run_batch(payload, batch, seeds, kernel)
            return
        import multiprocessing
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
        from concurrent.futures.process import BrokenProcessPool

        pool = ProcessPoolExecutor(
            self.jobs,
            mp_context=multiprocessing.get_context(_start_method()),
            initializer=_pool_start,
            initargs=(payload,),
        )
        pending: set = set()
        try:
            for batch in itertools.chain(batches, [None]):
                if batch is not None:
                    pending.add(pool.submit(_pool_batch, batch, seeds, kernel))
                while pending and (batch is None or len(pending) >= 2 * self.jobs):
                    finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for future in finished:
                        try:
                            outcomes = future.result()
                        except BrokenProcessPool:
                            raise SweepError(
                                f"a process of the sweep stopped unexpectedly (killed, or out of memory); {RESUME}"
                            ) from None
                        yield outcomes
            pool.shutdown(wait=True)
        except BaseException:  # Ctrl-C, a failed run, the caller closing the generator: stop at once
            for future in pending:
                future.cancel()
            for process in list(getattr(pool, "_processes", {}).values()):  # Python 3.14 has terminate_workers()
                process.terminate()
            pool.shutdown(wait=True, cancel_futures=True)
            raise


def _start_method() -> str:
    """How pool processes start: fork (instant: they inherit the imports) when this process runs no other
    thread; else forkserver, since forking a process with threads (a Dask client, a progress bar) can deadlock."""
    import multiprocessing
    import threading

    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and threading.active_count() == 1:
        return "fork"
    return "forkserver" if "forkserver" in methods else "spawn"


class DaskEngine:
    """A Dask distributed cluster: its scheduler's address, or a ``distributed.Client`` already connected."""

    def __init__(self, scheduler: Any) -> None:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise SweepError(
                f"running a sweep on a Dask cluster needs the dask extra; install it with {DASK_EXTRA}"
            ) from None
        self.client, self.owned = self._connect(scheduler)
        self.workers = max(1, sum(self.client.nthreads().values()))

    def _connect(self, scheduler: Any):
        from distributed import Client

        if not isinstance(scheduler, str):
            return scheduler, False
        try:
            return Client(scheduler, timeout="10s", set_as_default=False), True
        except (OSError, TimeoutError, ValueError) as error:
            reason = " ".join(str(error).split()) or type(error).__name__
            raise SweepError(
                f"cannot reach the Dask scheduler at {scheduler} ({reason}); start one with "
                "'dask scheduler' or check the address"
            ) from None

    def map(self, payload: _Payload, batches: Iterator[list], seeds: int, kernel: str) -> Iterator[list]:
        try:
            yield from self._map(payload, batches, seeds, kernel)
        except DustyError:
            raise
        except (OSError, TimeoutError) as error:  # the scheduler went away (CommClosedError is an OSError)
            reason = " ".join(str(error).split()) or type(error).__name__
            raise SweepError(f"lost the Dask scheduler ({reason}); {RESUME}") from None
        except Exception as error:
            if type(error).__name__ != "KilledWorker":
                raise
            raise SweepError(
                f"Dask workers died running the sweep ({' '.join(str(error).split())}); {RESUME}"
            ) from None

    def _map(self, payload: _Payload, batches: Iterator[list], seeds: int, kernel: str) -> Iterator[list]:
        from distributed import as_completed

        client, threads = self.client, self.workers
        pending = []
        try:
            shared = client.scatter(payload, broadcast=True, hash=False)
            queue = as_completed(loop=client.loop)  # this client's loop: it need not be the default client
            for batch in batches:
                future = client.submit(run_batch, shared, batch, seeds, kernel, pure=False)
                pending.append(future)
                queue.add(future)
                if queue.count() >= 2 * threads:
                    finished = next(queue)
                    pending.remove(finished)
                    yield finished.result()
            for finished in queue:
                pending.remove(finished)
                yield finished.result()
        finally:
            if pending:
                client.cancel(pending)

    def close(self) -> None:
        if self.owned:
            self.client.close()
            self.owned = False


# ----------------------------------------------------------------------------
# The summary


@dataclass(frozen=True)
class CombinationSummary:
    """The runs of one settings combination, over every apartment and seed."""

    settings: Mapping[str, Any]
    """The combination's swept values (the flags it hands each run)."""
    runs: int
    optimal_runs: int
    """Runs whose greedy move is optimal from every room that can reach dust."""
    max_error_median: float | None
    max_error_min: float | None
    max_error_max: float | None
    episodes_median: float | None
    """Median episodes run: with early stopping, the episodes until the table stopped changing."""


def summarize(plan: SweepPlan, results: Path) -> tuple[CombinationSummary, ...]:
    """The summary per combination, read back from the results file.

    Per combination it keeps two numbers a run (16 bytes, in arrays, not Python objects), for the medians.
    """
    lookup = plan.lookup()
    errors = [array("d") for _ in plan.combinations]
    episodes = [array("q") for _ in plan.combinations]
    optimal = [0] * len(plan.combinations)
    for record in read_results(Path(results)):
        combination = _planned(plan, lookup, record)
        if combination is None:
            continue
        errors[combination].append(float(record["max_error"]))
        episodes[combination].append(int(record["episodes_run"]))
        optimal[combination] += bool(record["all_optimal"])
    import numpy as np

    summaries = []
    for c, combo in enumerate(plan.combinations):
        found = np.frombuffer(errors[c], dtype=np.float64) if errors[c] else None  # a view: no copy, no objects
        ran = np.frombuffer(episodes[c], dtype=np.int64) if episodes[c] else None
        summaries.append(
            CombinationSummary(
                settings=dict(combo),
                runs=len(errors[c]),
                optimal_runs=optimal[c],
                max_error_median=float(np.median(found)) if found is not None else None,
                max_error_min=float(found.min()) if found is not None else None,
                max_error_max=float(found.max()) if found is not None else None,
                episodes_median=float(np.median(ran)) if ran is not None else None,
            )
        )
    return tuple(summaries)


# ----------------------------------------------------------------------------
# the command's work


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
    plan = load_sweep(path)
    results = Path(out) if out is not None else default_out(plan.source)
    if check:
        return SweepReport(plan, str(results), None, count_done(plan, results), 0, None)
    ran, skipped = execute(plan, results, engine=engine_for(jobs, scheduler), kernel=kernel, progress=progress)
    return SweepReport(plan, str(results), str(times_path(results)), skipped, ran, summarize(plan, results))


@dataclass(frozen=True)
class SweepReport:
    """A sweep: what it plans, where its results are, and the summary per settings combination."""

    plan: Any
    """The loaded sweep file (``dusty_cli.SweepPlan``)."""
    results: str
    times: str | None
    skipped: int
    """Runs already in the results file, not run again."""
    ran: int
    summary: Any
    """One ``dusty_cli.CombinationSummary`` per combination (a tuple), or None when only checked."""
