"""Room names as people type them: matching, suggestions, and showing them safely."""

from __future__ import annotations

import difflib
import re
import unicodedata
from collections.abc import Sequence

from dusty_cli.errors import UnknownRoom

_SEPARATORS = re.compile(r"[\s_\-]+")

# Characters that would act on a terminal or hide in text: C0 and C1 controls (ESC starts every
# terminal escape sequence), DEL, format characters (zero-width, bidi overrides and isolates),
# line and paragraph separators, and the surrogates Python uses for undecodable bytes of file names.
_UNPRINTABLE = re.compile(
    "[\x00-\x1f\x7f-\x9f\u00ad\u061c\u180e\u200b-\u200f\u2028-\u202e\u2060-\u206f\ufeff\ufff9-\ufffb\ud800-\udfff]"
)
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def printable(text: str) -> str:
    """``text`` safe to print on a terminal or in a one-line message.

    Control characters, terminal escapes (ESC, OSC, CSI), invisible and bidi formatting
    characters become visible escapes (``\\x1b``, ``\\u202e``, ``\\n``); a byte of a file name
    that was not UTF-8 shows as ``\\xff``. Everything else is unchanged, and applying it twice
    changes nothing more. JSON, SVG and DOT carry names as they are; this is for terminals.
    """
    if not _UNPRINTABLE.search(text) and not _has_other_format_characters(text):
        return text
    out = []
    for char in text:
        code = ord(char)
        if char in _NAMED:
            out.append(_NAMED[char])
        elif 0xDC80 <= code <= 0xDCFF:  # surrogateescape: the undecodable byte itself
            out.append(f"\\x{code - 0xDC00:02x}")
        elif _UNPRINTABLE.match(char) or unicodedata.category(char) in ("Cc", "Cf", "Cs", "Zl", "Zp"):
            out.append(f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}")
        else:
            out.append(char)
    return "".join(out)


def _has_other_format_characters(text: str) -> bool:
    """Rare format characters beyond the common ones (e.g. U+E0001 language tags); only for non-ASCII text."""
    return not text.isascii() and any(unicodedata.category(c) == "Cf" for c in text if ord(c) > 0xFFFF)


def invisible(name: str) -> str | None:
    """The first invisible character of ``name`` (zero-width, bidi control, other formatting), or None."""
    if name.isascii():
        return None
    for char in name:
        if unicodedata.category(char) == "Cf" or char in "\u2028\u2029":
            return char
    return None


def describe_character(char: str) -> str:
    """``U+200B (ZERO WIDTH SPACE)``: a character by its code point and Unicode name."""
    name = unicodedata.name(char, "")
    return f"U+{ord(char):04X}" + (f" ({name})" if name else "")


def nfc(name: str) -> str:
    """``name`` in Unicode normal form C, so 'café' typed with one or with two code points is one name."""
    return name if name.isascii() else unicodedata.normalize("NFC", name)


def normalize_name(name: str) -> str:
    """The form two names are compared in: case, spaces, '-' and '_' and the Unicode form do not matter."""
    return nfc(_SEPARATORS.sub(" ", nfc(name)).strip().casefold())


def closest(query: str, candidates: Sequence[str]) -> str | None:
    """The candidate most like ``query``, or None when nothing is close."""
    by_key = {normalize_name(c): c for c in candidates}
    found = difflib.get_close_matches(normalize_name(query), list(by_key), n=1, cutoff=0.6)
    return by_key[found[0]] if found else None


def listing(items: Sequence[str], limit: int = 3, total: int | None = None) -> str:
    """'a, b, c', or 'a, b, c and 4 more' past ``limit`` items: the one way dusty lists a few names.

    ``total`` is how many there are when ``items`` holds only the first ones.
    """
    total = len(items) if total is None else total
    more = f" and {total - limit} more" if total > limit else ""
    return ", ".join(items[:limit]) + more


_listing = listing  # for suggestion, whose flag of the same name hides it


def suggestion(
    query: str, candidates: Sequence[str], *, listing: bool = True, noun: str = "rooms", limit: int = 12
) -> str:
    """A sentence that helps after an unknown name: the closest match and the first ``limit`` choices (``noun``)."""
    parts = []
    near = closest(query, candidates)
    if near is not None:
        parts.append(f"did you mean '{printable(near)}'?")
    if listing:
        quoted = [f"'{printable(c)}'" for c in candidates[:limit]]
        parts.append(f"the {noun} are {_listing(quoted, limit, len(candidates))}")
    return " ".join(parts) if near is None else f"{parts[0]} ({'; '.join(parts[1:])})" if len(parts) > 1 else parts[0]


def plural(count: int, noun: str, *, thousands: bool = False) -> str:
    """'1 door', '2 doors' (with ``thousands``, '1,000 doors'): the one plural rule of every message."""
    shown = f"{count:,}" if thousands else str(count)
    return f"{shown} {noun}{'' if count == 1 else 's'}"


def find_room(rooms: Sequence[str], query: str) -> int | None:
    """The index of the room called ``query`` (loosely), or None."""
    key = normalize_name(query)
    for index, room in enumerate(rooms):
        if normalize_name(room) == key:
            return index
    return None


def room_index(rooms: Sequence[str], query: str) -> int:
    """The index of the room called ``query`` (matched loosely); ``UnknownRoom`` with the closest rooms if none is."""
    index = find_room(rooms, query)
    if index is None:
        raise UnknownRoom(query, suggestion(query, rooms))
    return index
