"""Reading YAML as a stream of checked events, for dusty's file formats.

The reader never constructs Python objects from YAML tags. It reads the parser's
events one at a time and checks each as it arrives: any anchor, alias or tag is
refused where it appears (so an alias bomb is stopped at its first anchor), and
so are YAML's special words (``<<``, ``=``). Every value is read from the text it
was written as (a name ``no`` stays the text ``no``) and every error points at
``file:line:column``. Memory stays bounded: a format keeps only what it needs,
and the collections it does not read are skipped event by event (``skip``) or
kept as a few nodes (``node``, ``SHORT_LIST``).

This module holds what any format needs: the text checks before parsing
(``check_characters``, ``check_tabs``), YAML syntax errors in plain words
(``syntax_error``, from ``yamlsyntax``), places (``mark``, ``place``, ``line``), values for messages
(``shown``, ``kind``), numbers as written (``number``, ``Surprise``, ``Digits``)
and the true/false spellings (``TRUE_WORDS``).

A file format on top of it
--------------------------
Subclass ``EventReader``, set the class attributes that word its messages
(``file_kind``, ``needs``, ``one_document``, ``top_keys``; ``error`` for the
exception type), and write:

- ``section(key, event)``: read one top-level key's value, starting at its first
  event, and return a node for it (the default keeps a small node, ``node(event, 3)``);
  refuse what is wrong at once with ``raise self.fail(node, message)``;
- ``build(top)``: turn the checked sections (key name -> (key node, value node))
  into the format's object; ``read(text)`` returns it.

``read`` turns YAML errors into one line with the place; ``fail`` makes the error
for a node and, while the stream is still being read, reports a syntax error,
anchor or tag right after the node first (it is what the reader would meet next).
The apartment file (``model/apartment_file.py``) is the main such format.
"""

from __future__ import annotations

import math
import re
from typing import Any, ClassVar, Generic, TypeVar

import yaml

from dusty_cli.errors import ApartmentError, DustyError
from dusty_cli.names import printable, suggestion
from dusty_cli.reading.yamlsyntax import explain

TAG = "tag:yaml.org,2002:"
"""The prefix of YAML's standard tags (``TAG + "str"``, ``TAG + "null"``, ...)."""

TRUE_WORDS = ("true", "yes", "on", "y")
"""The spellings YAML 1.1 reads as true (any case); the other booleans are false."""

SHORT_LIST = 3
"""A list inside a small section keeps this many items as nodes; the rest are only counted."""

Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""PyYAML's fastest safe loader (libyaml's when present); only its events and resolver are used."""

Pair = tuple[yaml.Node, yaml.Node]
"""A mapping entry: its key node and its value node."""

# Typing: PyYAML's stubs give marks as optional and of two classes (Python's and libyaml's), though
# every event and node the parser makes has them; the helpers that read marks take ``Any``.

# ----------------------------------------------------------------------------
# The text, before parsing

# The characters a YAML stream may not hold (YAML 1.1, section 5.1), as PyYAML checks them.
_NOT_PRINTABLE = re.compile("[^\x09\x0a\x0d\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")
# The ASCII characters a YAML stream may hold: a text of ASCII only is checked against these, faster.
_ASCII_ALLOWED = bytes(range(0x20, 0x7F)) + b"\t\n\r"
# What YAML counts as a line break: a Windows, a Unix or an old Mac line end, NEL, LS and PS.
BREAK = re.compile("\r\n|[\r\n\x85\u2028\u2029]")
"""What YAML counts as a line break."""


def position(text: str, index: int) -> tuple[int, int]:
    """The 1-based line and column of character ``index`` in ``text``, counting every YAML line break."""
    line, start = 1, 0
    for found in BREAK.finditer(text, 0, index):
        line, start = line + 1, found.end()
    if index > 0 and text[index - 1] == "\r" and text[index : index + 1] == "\n":  # inside a CR LF
        line, start = line - 1, text.rfind("\n", 0, index - 1) + 1
    return line, index - start + 1


def lines(text: str) -> list[str]:
    """The lines of ``text``, split at every YAML line break."""
    return BREAK.split(text)


def syntax_error(error: yaml.MarkedYAMLError, text: str, where: str) -> str:
    """The message for a YAML syntax error in ``text``, on the line where the mistake most likely is."""
    return explain(error, lines(text), where)


def check_characters(
    text: str, where: str, error: type[DustyError] = ApartmentError, data: bytes | None = None
) -> None:
    """Refuse the first character a YAML stream may not hold, at its line and column. ``data``: the text's
    bytes as read, if at hand (an ASCII text is then checked on them, without a copy of the text)."""
    if text.isascii():
        written = data if data is not None and len(data) == len(text) else text.encode("ascii")
        if not written.translate(None, _ASCII_ALLOWED):
            return  # every character allowed, found without the slower search below
    found = _NOT_PRINTABLE.search(text)
    if found:
        line, column = position(text, found.start())
        code = ord(found.group())
        what = "control character" if code < 0x20 or 0x7F <= code < 0xA0 else "character"
        raise error(f"{where}:{line}:{column}: the {what} U+{code:04X} is not allowed in YAML; remove it")


def check_tabs(text: str, where: str, error: type[DustyError] = ApartmentError) -> None:
    """Refuse the first tab used for indentation, at its line and column."""
    if "\t" not in text:
        return
    for number, line in enumerate(lines(text), start=1):
        indent = line[: len(line) - len(line.lstrip(" \t"))]
        if "\t" in indent:
            column = indent.index("\t") + 1
            raise error(
                f"{where}:{number}:{column}: a tab is used for indentation; YAML allows spaces only, "
                "so replace the tab with spaces"
            )


# ----------------------------------------------------------------------------
# Places and values in messages


def mark(source: str, at: Any) -> str:
    """``source:line:column`` of a parser mark (1-based)."""
    return f"{source}:{at.line + 1}:{at.column + 1}"


def place(source: str, node: Any) -> str:
    """``source:line:column`` where ``node`` (or an event) starts."""
    return mark(source, node.start_mark)


def line(node: Any) -> int:
    """The 1-based line ``node`` (or an event) starts on."""
    return int(node.start_mark.line) + 1


def shown(text: str, limit: int = 60) -> str:
    """``text`` for a message: escaped (see ``printable``) and shortened when it is long."""
    text = printable(text)
    return text if len(text) <= limit else f"{text[: limit - 20]}… ({len(text):,} characters)"


def kind(node: yaml.Node) -> str:
    """What ``node`` is, for a message: ``a mapping``, ``a list``, ``empty`` or the value as written."""
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if node.tag == TAG + "null":
        return "empty"
    if getattr(node, "style", None) in ("'", '"'):
        return f"the quoted text '{shown(node.value)}'"
    return f"'{shown(node.value)}'"


# ----------------------------------------------------------------------------
# Numbers as written

_DECIMAL = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?\Z")
_INTEGER = re.compile(r"[-+]?[0-9]+\Z")
_SPECIAL_FLOATS = {".inf": math.inf, "+.inf": math.inf, "-.inf": -math.inf, ".nan": math.nan}
PLAIN_DECIMAL = re.compile(r"-?(?:0|[1-9][0-9]{0,15})(?:\.[0-9]{1,17})?\Z")
"""A plain decimal number that YAML resolves as written (readers may skip resolving it)."""


class Surprise:
    """A number YAML 1.1 would read other than most people expect; ``advice`` says how to write it."""

    def __init__(self, advice: str) -> None:
        self.advice = advice


class Digits(str):
    """An integer written with more than 40 digits (beyond every range; never converted)."""


def number(node: yaml.Node) -> Any:
    """A value as written: a number in decimal or exponent form, a bool, or the text.

    YAML 1.1 reads ``017`` as 15 (octal), ``1:30`` as 90 (base 60), ``0x1F``, ``1_000``; those
    come back as a ``Surprise`` saying how to write the number. ``1e-3`` is a number here,
    though YAML 1.1 reads it as text. An integer of more than 40 digits (beyond every range)
    comes back as ``Digits`` and is never converted. A list is ``[]``, a mapping ``{}``.
    """
    if not isinstance(node, yaml.ScalarNode):
        return [] if isinstance(node, yaml.SequenceNode) else {}
    text = node.value
    if node.style is not None:
        return text  # quoted: text, whatever it spells
    if node.tag == TAG + "bool":
        return text.lower() in TRUE_WORDS
    lower = text.lower()
    if lower in _SPECIAL_FLOATS:
        return _SPECIAL_FLOATS[lower]
    if node.tag not in (TAG + "int", TAG + "float") and not _DECIMAL.match(text):
        if re.match(r"[-+]?0[oO][0-7]+\Z", text):
            return Surprise(f"an octal number; write it in decimal, like {int(text.lower(), 8)}")
        return text
    bare = text.lstrip("+-")
    sign = "-" if text.startswith("-") else ""
    if "_" in bare:
        return Surprise(
            f"with '_' between digits, which YAML 1.1 drops; write it without them, like {sign}{bare.replace('_', '')}"
        )
    if bare[:2].lower() in ("0x", "0b", "0o"):
        base = {"0x": (16, "a hexadecimal"), "0b": (2, "a binary"), "0o": (8, "an octal")}[bare[:2].lower()]
        value = int(bare[2:], base[0])
        return Surprise(f"{base[1]} number; write it in decimal, like {sign}{value}")
    if ":" in bare:
        return Surprise(
            f"which YAML 1.1 reads as a base-60 number ({sign}{_sexagesimal(bare)}); write the number in decimal"
        )
    if re.match(r"0[0-9]", bare):
        plain = bare.lstrip("0") or "0"
        plain = "0" + plain if plain.startswith(".") else plain
        octal = "" if any(c in bare for c in ".eE") else ", which YAML 1.1 reads as an octal number"
        return Surprise(f"with a leading zero{octal}; write it without, like {sign}{plain}")
    if _INTEGER.match(text):
        return Digits(text) if len(bare) > 40 else int(text)
    return float(text)


def _sexagesimal(text: str) -> str:
    value: float = 0.0 if "." in text else 0
    for part in text.split(":"):
        value = value * 60 + (float(part) if "." in part else int(part or 0))
    return f"{value:g}" if isinstance(value, float) else str(value)


def digits_shown(text: str) -> str:
    """A number as written, for a message; one of more than 40 digits is said by its length."""
    bare = text.lstrip("+-")
    if _INTEGER.match(text) and len(bare) > 40:
        return f"a number of {len(bare):,} digits"
    return shown(text)


def is_numeric(value: Any) -> bool:
    """True for what ``number`` returns for a number (an int, a float or ``Digits``), not for a bool."""
    return isinstance(value, (int, float, Digits)) and not isinstance(value, bool)


# ----------------------------------------------------------------------------
# The event reader

_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f]")
NULLS = frozenset({"", "~", "null", "Null", "NULL"})
"""The plain scalars YAML reads as null."""
_PLAIN_EVENTS = (
    yaml.SequenceEndEvent,
    yaml.MappingEndEvent,
    yaml.DocumentStartEvent,
    yaml.DocumentEndEvent,
    yaml.StreamStartEvent,
    yaml.StreamEndEvent,
)
_VALUE_EVENTS = (yaml.ScalarEvent, yaml.SequenceStartEvent, yaml.MappingStartEvent)
SPECIAL_WORDS = ("<<", "=")
"""Plain scalars with a special meaning in YAML, refused unless quoted."""

T = TypeVar("T")


class EventReader(Generic[T]):
    """A file format read from the parser's events, each checked as it arrives (see the module's docstring)."""

    error: ClassVar[type[DustyError]] = ApartmentError
    """The exception every message is raised as."""
    file_kind: ClassVar[str] = "the file"
    """The file in messages, like ``the apartment file``."""
    needs: ClassVar[str] = ""
    """What the file needs, like ``an apartment needs rooms, doors and dusty``."""
    one_document: ClassVar[str] = ""
    """The advice for a second document, like ``an apartment file holds one, so remove ...``."""
    top_keys: ClassVar[tuple[str, ...]] = ()
    """The keys allowed at the top."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.where = printable(source)
        self.streaming = False
        self.yaml_text = ""

    # --- hooks

    def section(self, key: yaml.ScalarNode, event: yaml.Event) -> yaml.Node:
        """Read the value of the top-level ``key`` from its first ``event``; by default a small node."""
        return self.node(event, 3)

    def build(self, top: dict[str, Pair]) -> T:
        """The format's object from its checked top-level sections."""
        raise NotImplementedError

    def count_key(self, key: yaml.Node, count: int) -> None:
        """Called by ``node`` before it keeps the key of a mapping that already holds ``count`` keys;
        a format refuses a mapping larger than it can need here (nothing by default)."""

    # --- events

    def next(self) -> yaml.Event:
        """The next event; refuses the first anchor, alias or explicit tag as the parser meets it
        (so an alias bomb ends at its first anchor, and no tag ever reaches a constructor)."""
        event: Any = self.loader.get_event()
        kind_of = event.__class__
        if kind_of in _PLAIN_EVENTS or (kind_of in _VALUE_EVENTS and event.anchor is None and event.tag is None):
            checked: yaml.Event = event
            return checked
        return self.check(event)

    def check(self, event: Any) -> yaml.Event:
        """``event`` itself, unless it is an alias or carries an anchor or a tag (refused)."""
        if isinstance(event, yaml.AliasEvent):
            raise self.error(
                f"{mark(self.where, event.start_mark)}: the alias '*{shown(str(event.anchor))}' is not supported "
                "(dusty reads no anchors or aliases); write the value out in full"
            )
        if getattr(event, "anchor", None) is not None:
            raise self.error(
                f"{mark(self.where, event.start_mark)}: the anchor '&{shown(event.anchor)}' is not supported "
                "(dusty reads no anchors or aliases); remove it and write values out in full"
            )
        tag = getattr(event, "tag", None)
        if tag is not None:
            raise self.error(
                f"{mark(self.where, event.start_mark)}: the YAML tag '{shown(tag.replace(TAG, '!!'))}' is not "
                "allowed (dusty reads plain values only); remove the tag"
            )
        checked: yaml.Event = event
        return checked

    def scalar(self, event: Any, resolve: bool = True) -> yaml.ScalarNode:
        """A node for a scalar event; refuses words YAML gives a special meaning (``<<``, ``=``).
        Without ``resolve``, a plain scalar is text or null (no numbers or booleans)."""
        value, plain = event.value, event.implicit[0]
        if not plain:
            tag = TAG + "str"
        elif value == "<<":
            raise self.error(
                f"{mark(self.where, event.start_mark)}: '<<' (a YAML merge key) is not supported; "
                "write the keys out in full"
            )
        elif value == "=":
            raise self.error(
                f"{mark(self.where, event.start_mark)}: '=' has a special meaning in YAML (!!value); put it in quotes"
            )
        elif resolve:
            tag = self.loader.resolve(yaml.ScalarNode, value, event.implicit)
        else:
            tag = TAG + ("null" if value in NULLS else "str")
        return yaml.ScalarNode(tag, value, event.start_mark, event.end_mark, event.style or None)

    def value(self, event: yaml.Event) -> yaml.Node:
        """A scalar's node, or an empty stub for a collection (its contents not read)."""
        return self.scalar(event) if isinstance(event, yaml.ScalarEvent) else self.stub(event)

    def stub(self, event: Any) -> yaml.Node:
        """An empty node standing for a collection whose contents are not read (yet)."""
        at: Any = event.start_mark
        if isinstance(event, yaml.SequenceStartEvent):
            return yaml.SequenceNode(TAG + "seq", [], at, at)
        return yaml.MappingNode(TAG + "map", [], at, at)

    def skip(self) -> None:
        """Consume the rest of the collection just started (checking its events), building nothing."""
        depth = 1
        while depth:
            event = self.next()
            if isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
                depth += 1
            elif isinstance(event, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
                depth -= 1

    def node(self, event: yaml.Event, depth: int) -> yaml.Node:
        """A node for a small section, at most ``depth`` collections deep (deeper ones are stubs);
        a list keeps its first ``SHORT_LIST`` items (the others are counted as copies of the last)."""
        if isinstance(event, yaml.ScalarEvent):
            return self.scalar(event)
        node = self.stub(event)
        if depth <= 0:
            self.skip()
            return node
        if isinstance(node, yaml.SequenceNode):
            while not isinstance(event := self.next(), yaml.SequenceEndEvent):
                if len(node.value) < SHORT_LIST:
                    node.value.append(self.node(event, depth - 1))
                else:  # counted, not kept: no key of the format needs a long list here
                    if not isinstance(event, yaml.ScalarEvent):
                        self.skip()
                    node.value.append(node.value[-1])
            return node
        while not isinstance(event := self.next(), yaml.MappingEndEvent):
            key = self.node(event, 0)
            self.count_key(key, len(node.value))
            node.value.append((key, self.node(self.next(), depth - 1)))
        return node

    def fail(self, node: yaml.Node | yaml.Event | None, message: str) -> DustyError:
        """The error for ``node``; while reading, a syntax error, anchor or tag right after it comes first."""
        if self.streaming:
            self.streaming = False
            try:
                self.check(self.loader.peek_event())
            except yaml.MarkedYAMLError as error:
                return self.error(syntax_error(error, self.yaml_text, self.where))
            except DustyError as error:
                return error
        spot = place(self.where, node) if node is not None else self.where
        return self.error(f"{spot}: {message}")

    # --- the document

    def read(self, text: str) -> T:
        """Parse ``text`` (already checked by ``check_characters`` and ``check_tabs``) into the format's object."""
        self.loader = Loader(text)
        self.yaml_text = text
        self.streaming = True
        try:
            return self.document()
        except yaml.MarkedYAMLError as error:
            raise self.error(syntax_error(error, text, self.where)) from None
        except yaml.YAMLError as error:
            raise self.error(f"{self.where}: YAML error: {' '.join(str(error).split())}; fix the YAML") from None
        finally:
            self.loader.dispose()

    def document(self) -> T:
        """The whole document: ``build`` of ``top_level`` (a format with another shape overrides this)."""
        return self.build(self.top_level())

    def top_level(self) -> dict[str, Pair]:
        """The one document's top mapping, each key checked and its value read by ``section``."""
        self.next()  # the stream starts
        if isinstance(self.next(), yaml.StreamEndEvent):
            raise self.error(f"{self.where}: the file holds only comments; {self.needs}")
        event = self.next()
        if not isinstance(event, yaml.MappingStartEvent):
            node = self.value(event)
            raise self.fail(node, f"{self.file_kind} must be a mapping of keys to values, not {kind(node)}")
        top: dict[str, Pair] = {}
        while not isinstance(event := self.next(), yaml.MappingEndEvent):
            key = self.key(event, self.file_kind, self.top_keys, top)
            top[key.value] = (key, self.section(key, self.next()))
        self.next()  # the document ends
        event = self.next()
        self.streaming = False
        if isinstance(event, yaml.DocumentStartEvent):
            raise self.error(
                f"{mark(self.where, event.start_mark)}: a second YAML document starts here; {self.one_document}"
            )
        return top

    def key(self, event: yaml.Event, what: str, allowed: tuple[str, ...], seen: dict[str, Pair]) -> yaml.ScalarNode:
        """Check a mapping's key as it arrives: a plain word, known, not seen before."""
        if not isinstance(event, yaml.ScalarEvent):
            raise self.fail(self.stub(event), f"keys of {what} must be plain words, not {kind(self.stub(event))}")
        key = self.scalar(event)
        name = key.value
        if name in seen:
            raise self.fail(
                key, f"duplicate key '{shown(name)}' (first on line {line(seen[name][0])}); keep only one of them"
            )
        if name not in allowed:
            hint = suggestion(name, allowed, noun="keys", limit=len(allowed))
            raise self.fail(key, f"unknown key '{shown(name)}' in {what}; {hint}")
        return key

    # --- values

    def text(self, node: yaml.Node, what: str) -> str:
        """A plain, non-empty, one-line text, stripped."""
        if not isinstance(node, yaml.ScalarNode):
            raise self.fail(node, f"{what} must be plain text, not {kind(node)}")
        value: str = node.value.strip()
        if not value:
            raise self.fail(node, f"{what} is empty; give it a name")
        if _CONTROL.search(node.value):
            raise self.fail(
                node, f"{what} '{shown(node.value)}' holds a line break or control character; write it on one line"
            )
        return value

    def flag(self, node: yaml.Node, what: str) -> bool:
        """True or false, in any of YAML 1.1's spellings."""
        if isinstance(node, yaml.ScalarNode) and node.tag == TAG + "bool":
            return bool(node.value.lower() in TRUE_WORDS)
        raise self.fail(node, f"'{what}' must be true or false, not {kind(node)}")
