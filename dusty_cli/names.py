"""Room names as people type them: matching and suggestions."""

from __future__ import annotations

import difflib
import re
from collections.abc import Sequence

_SEPARATORS = re.compile(r"[\s_\-]+")


def normalize_name(name: str) -> str:
    """The form two names are compared in: case, spaces, '-' and '_' do not matter."""
    return _SEPARATORS.sub(" ", name).strip().casefold()


def closest(query: str, candidates: Sequence[str]) -> str | None:
    """The candidate most like ``query``, or None when nothing is close."""
    by_key = {normalize_name(c): c for c in candidates}
    found = difflib.get_close_matches(normalize_name(query), list(by_key), n=1, cutoff=0.6)
    return by_key[found[0]] if found else None


def suggestion(
    query: str, candidates: Sequence[str], *, listing: bool = True, noun: str = "rooms", limit: int = 12
) -> str:
    """A sentence that helps after an unknown name: the closest match and the first ``limit`` choices (``noun``)."""
    parts = []
    near = closest(query, candidates)
    if near is not None:
        parts.append(f"did you mean '{near}'?")
    if listing:
        shown = ", ".join(f"'{c}'" for c in candidates[:limit])
        more = f" and {len(candidates) - limit} more" if len(candidates) > limit else ""
        parts.append(f"the {noun} are {shown}{more}")
    return " ".join(parts) if near is None else f"{parts[0]} ({'; '.join(parts[1:])})" if len(parts) > 1 else parts[0]


def find_room(rooms: Sequence[str], query: str) -> int | None:
    """The index of the room called ``query`` (loosely), or None."""
    key = normalize_name(query)
    for index, room in enumerate(rooms):
        if normalize_name(room) == key:
            return index
    return None
