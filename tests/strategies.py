"""Hypothesis strategies shared by the property and schema tests: random valid apartment files.

``apartments()`` draws an apartment as a plain model (room names, doors as index pairs, dusty
indices, stay) together with one YAML text that spells it, in a random mix of styles: flow or
block lists, quoted or plain names, other case or '_' for ' ' in doors and dust, comments, an
optional name and training section. ``reward_matrix(model)`` is the article's rule, computed
here independently of dusty.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass

from hypothesis import strategies as st

# Words YAML 1.1 would read as something else when unquoted; written plain, they stay names
# for dusty, but a plain-YAML reader (the schema test) would see booleans or nulls.
_SPECIAL_WORDS = re.compile(r"^(y|n|yes|no|on|off|true|false|null|~|[-+.\d].*)$", re.I)
_LETTERS = "abcdefghijklmnopqrstuvwxyzäöüßé"


@dataclass(frozen=True)
class Model:
    rooms: tuple[str, ...]
    doors: tuple[tuple[int, int], ...]
    dusty: tuple[int, ...]
    stay: bool


def reward_matrix(model: Model) -> list[list[int]]:
    """-1 where there is no door, 0 for a door into a clean room, 1 into a dusty one; R[d][d] = 1 only with stay."""
    n = len(model.rooms)
    dusty = set(model.dusty)
    matrix = [[-1] * n for _ in range(n)]
    for a, b in model.doors:
        matrix[a][b] = 1 if b in dusty else 0
        matrix[b][a] = 1 if a in dusty else 0
    if model.stay:
        for d in dusty:
            matrix[d][d] = 1
    return matrix


def _plain(name: str) -> bool:
    """May ``name`` be written without quotes, and read back as the same text by any YAML reader?"""
    return re.fullmatch(r"[^\W\d_]([\w ]*\w)?", name) is not None and not _SPECIAL_WORDS.match(name)


def _key(name: str) -> str:
    return re.sub(r"[\s_\-]+", " ", name).strip().casefold()


room_names = st.builds(
    lambda first, rest: (first + rest).strip(),
    st.sampled_from(_LETTERS),
    st.text(alphabet=_LETTERS + _LETTERS.upper() + "0123456789 -_'", max_size=10),
).filter(lambda name: _key(name) != "")


@st.composite
def spelled(draw, name: str, plain_ok: bool) -> str:
    """One way to write ``name`` in YAML: plain, single- or double-quoted, maybe in other case or with '_'."""
    variant = draw(st.sampled_from(["same", "upper", "underscore"]))
    if variant == "upper":
        name = name.upper()
    elif variant == "underscore":
        name = name.replace(" ", "_")
    style = draw(st.sampled_from(["plain", "single", "double"] if plain_ok and _plain(name) else ["single", "double"]))
    if style == "plain":
        return name
    if style == "single":
        return "'" + name.replace("'", "''") + "'"
    return json.dumps(name, ensure_ascii=False)


def _flow(items: list[str]) -> str:
    return "[" + ", ".join(items) + "]"


@st.composite
def apartments(draw, max_rooms: int = 7) -> tuple[Model, str]:
    """A valid apartment and a YAML text for it.

    Most have two rooms or more and at least one door (where the rules act); about one in ten may
    have a single room or no door at all.
    """
    sparse = draw(st.integers(0, 9)) == 0
    names = draw(st.lists(room_names, min_size=1 if sparse else 2, max_size=max_rooms, unique_by=_key))
    n = len(names)
    pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]
    chosen = (
        draw(st.lists(st.sampled_from(pairs), unique=True, min_size=0 if sparse else 1, max_size=len(pairs)))
        if pairs
        else []
    )
    doors = tuple((b, a) if draw(st.booleans()) else (a, b) for a, b in chosen)
    dusty = tuple(draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=n, unique=True)))
    stay = draw(st.booleans())
    model = Model(tuple(names), doors, dusty, stay)

    block = draw(st.booleans())
    lines = []
    if draw(st.booleans()):
        lines.append("# a generated apartment")
    if draw(st.booleans()):
        lines.append("name: " + json.dumps("flat " + names[0], ensure_ascii=False))
    room_items = [_exact(draw, name) for name in names]
    if block:
        lines += ["rooms:"] + [f"  - {item}" for item in room_items]
    else:
        lines.append("rooms: " + _flow(room_items))
    door_items = [[draw(spelled(names[a], True)), draw(spelled(names[b], True))] for a, b in doors]
    if not door_items:
        lines.append("doors: []")
    elif block:
        lines += ["doors:"] + [f"  - {_flow(pair)}" for pair in door_items]
    else:
        lines.append("doors: " + _flow([_flow(pair) for pair in door_items]))
    dust_items = [draw(spelled(names[d], True)) for d in dusty]
    if len(dust_items) == 1 and draw(st.booleans()):
        lines.append(f"dusty: {dust_items[0]}")
    else:
        lines.append("dusty: " + _flow(dust_items))
    if stay or draw(st.booleans()):
        lines.append(f"stay: {'true' if stay else 'false'}")
    if draw(st.booleans()):
        lines.append("training:")
        lines.append(f"  alpha: {draw(st.sampled_from(['0.8', '1', '0.25']))}")
        lines.append(f"  gamma: {draw(st.sampled_from(['0.95', '0', '0.5']))}")
        lines.append(f"  episodes: {draw(st.integers(1, 5))}")
        lines.append(f"  seed: {draw(st.integers(0, 2**40))}")
    return model, "\n".join(lines) + "\n"


def _exact(draw, name: str) -> str:
    """The room list spells each name exactly (its case and spaces are the room's own name), plain or quoted."""
    style = draw(st.sampled_from(["plain", "double"] if _plain(name) else ["single", "double"]))
    if style == "plain":
        return name
    if style == "single":
        return "'" + name.replace("'", "''") + "'"
    return json.dumps(name, ensure_ascii=False)
