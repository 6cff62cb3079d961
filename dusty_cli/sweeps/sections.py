"""The sweep file's apartments section, and the reading every section shares, on the public YAML reader.

``SectionReader`` reads a sweep file's small sections whole (``whole_node``) and checks the apartments:
files (each read once, bounded, a FIFO or a device refused with what it is), globs (``globs.py``) and
generator specs (made once for their digest and size, then dropped: see ``plan.Recipe``).
"""

from __future__ import annotations

import hashlib
import os
import stat
from collections.abc import Iterator
from pathlib import Path

import yaml

from dusty_cli.errors import UsageError
from dusty_cli.model.apartment import MAX_FILE_BYTES, parse_apartment
from dusty_cli.names import suggestion
from dusty_cli.reading import yamlread
from dusty_cli.reading.files import TooBig, kind_of, read_bounded, reason
from dusty_cli.reading.yamlread import Pair
from dusty_cli.sweeps.globs import GlobError, matches
from dusty_cli.sweeps.plan import Recipe, SweepApartment, SweepError, SweepPlan, relative

GENERATORS = {
    "grid": ("width", "height"),
    "building": ("floors", "rooms_per_floor"),
    "random": ("rooms", "extra_doors"),
}
"""Each generator's own keys (all required but ``extra_doors``); every generator also takes seed, dusty and name."""
GENERATOR_COMMON = ("generate", "seed", "dusty", "name")
_PLANS = {"grid": "grid", "building": "building", "random": "random floor plan"}


class SectionReader(yamlread.EventReader[SweepPlan]):
    """What the sweep file's reader needs beyond the event reader: whole small sections, and the apartments."""

    error = SweepError

    def __init__(self, source: str, folder: Path, outputs: tuple[Path, ...] = ()) -> None:
        super().__init__(source)
        self.folder = folder
        self.skipped = (Path(source), *outputs)  # a glob like * beside the sweep file must not take these in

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
        items: list[yaml.Node] = node.value
        return items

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
            clean=apartment.clean,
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
        named = self.text(entries["name"][1], "'name' of the generator") if "name" in entries else None
        from dusty_cli.run import generate

        make = {"grid": generate.grid_plan, "building": generate.building_plan, "random": generate.random_plan}[kind]
        arguments = tuple(numbers[k] for k in own if k in numbers)
        try:
            plan = make(*arguments, seed=numbers.get("seed", 0), dusty=numbers.get("dusty"), name=named)
        except UsageError as error:
            raise self.fail(node, f"cannot generate this {_PLANS[kind]}: {error}") from None
        # only the digest is kept: the apartment is made again where its runs run
        digest = hashlib.sha256(plan.to_yaml().encode("utf-8")).hexdigest()
        recipe = Recipe(kind, arguments, numbers.get("seed", 0), numbers.get("dusty"), named)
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
