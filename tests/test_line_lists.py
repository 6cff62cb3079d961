"""The short way for long lists of one item per line (model/line_lists.py): whatever the lines hold, the
apartment or the error is the one the usual event-by-event reading gives."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dusty_cli.errors import ApartmentError
from dusty_cli.model import line_lists
from dusty_cli.model.apartment import parse_apartment
from dusty_cli.reading.yamlread import EventReader

FIELDS = ("rooms", "doors", "dusty", "positions", "warnings", "name", "stay", "slip", "training")


def outcome(text: str) -> object:
    """The apartment's fields, or the error's message."""
    try:
        apartment = parse_apartment(text, source="lists.yaml")
    except ApartmentError as error:
        return str(error)
    return {name: getattr(apartment, name) for name in FIELDS}


def both_ways(text: str) -> tuple[object, object]:
    """(the outcome with the short way, the same read the usual way)."""
    short = outcome(text)
    with pytest.MonkeyPatch.context() as patched:
        patched.setattr(line_lists, "prescan", lambda text: (text, {}))
        usual = outcome(text)
    return short, usual


def events_read(text: str, monkeypatch: pytest.MonkeyPatch) -> int:
    """How many parser events reading ``text`` took."""
    count = 0
    original = EventReader.next

    def counting(self: EventReader[object]) -> object:
        nonlocal count
        count += 1
        return original(self)

    monkeypatch.setattr(EventReader, "next", counting)
    parse_apartment(text, source="lists.yaml")
    monkeypatch.undo()
    return count


# Names and numbers that YAML reads as written, and some it reads otherwise or not at all.
NAMES = ["a", "b b", "C", "Hall Way", "r1c1", "12", "yes", "null", "x-y", "é", "a  b", "b ", "#c", "a:b", "[d]", "a,b"]
NUMBERS = [
    "0",
    "1",
    "3",
    "-7",
    "-0",
    "1.5",
    "-2.25",
    "01",
    "0.50",
    "1e3",
    "0x1",
    ".5",
    "9999999999999999",
    "1_0",
    "1:3",
]


@st.composite
def line_list_files(draw: st.DrawFn) -> str:
    """An apartment file with rooms, doors and positions as lists of one item per line: a good one, written
    in the short shape, with now and then a line a little off it or a name or a number YAML reads otherwise."""
    names = draw(st.lists(st.sampled_from(NAMES[:8]), min_size=2, max_size=6, unique=True))
    count = len(names)
    pairs = [(a, b) for a in range(count) for b in range(a + 1, count)]
    doors = draw(st.lists(st.sampled_from(pairs), min_size=1, max_size=len(pairs), unique=True))
    points = draw(st.lists(st.tuples(*[st.sampled_from(NUMBERS[:7])] * 2), min_size=count, max_size=count, unique=True))
    rows = {
        "rooms": [("- {}", (name,)) for name in names],
        "doors": [("- [{}, {}]", (names[a], names[b])) for a, b in doors],
        "positions": [("{}: [{}, {}]", (name, *point)) for name, point in zip(names, points)],
    }
    odd = {
        "rooms": ["-  {}", "- '{}'", "-{}", "- {} # c", "- [{}]"],
        "doors": ["- [{},{}]", "- [{}, {}, {}]", "- [{}]", "- {}, {}", "- [{}, , {}]", "- [{}: [{}]", "- [{}]: {}"],
        "positions": ["{}: [{},{}]", "{}, {}: [{}]", "{}: [{}]", "{}: {}", "{}: [{}, {}] ", "{}: [{}, , {}]"],
    }
    other = {"rooms": st.sampled_from(NAMES), "doors": st.sampled_from(NAMES), "positions": st.sampled_from(NUMBERS)}
    spaces = draw(st.sampled_from(["  ", "  ", " ", "   "]))

    order = draw(st.permutations(["rooms", "doors", "positions", "dusty"]))
    if draw(st.integers(0, 3)) == 0:
        order.remove("positions")
    change = draw(st.sampled_from(["none", "shape", "item", "indent", "line"]))  # one change in one section
    changed = draw(st.sampled_from([key for key in order if key != "dusty"]))
    at = draw(st.integers(0, len(rows[changed]) - 1))

    def section(key: str) -> str:
        lines = [f"{key}:"]
        for number, (shape, values) in enumerate(rows[key]):
            here = key == changed and number == at
            if here and change == "shape":  # a line off the short shape
                shape = draw(st.sampled_from(odd[key]))
            if here and change == "item":  # an item YAML may read otherwise
                values = tuple(draw(other[key]) if draw(st.booleans()) else value for value in values)
            items = (values * 2)[: shape.count("{}")]
            indent = draw(st.sampled_from(["", " ", "    "])) if here and change == "indent" else spaces
            lines.append(indent + shape.format(*items))
        if key == changed and change == "line":
            lines.insert(at + 1, draw(st.sampled_from(["", "# a note", "  # a note", f"{spaces}- ", "- x"])))
        return "\n".join(lines) + "\n"

    text = "".join(section(key) if key != "dusty" else f"dusty: [{names[0]}]\n" for key in order)
    return text if draw(st.integers(0, 4)) else text.rstrip("\n")


@settings(max_examples=300)
@given(line_list_files())
def test_any_line_lists_read_the_same_both_ways(text):
    short, usual = both_ways(text)
    assert short == usual


def test_the_short_way_reads_spaced_names_and_decimals_in_bulk(monkeypatch):
    text = (
        "rooms:\n  - Hall Way\n  - kitchen\n  - Study 2\ndoors:\n  - [hall way, kitchen]\n  - [Study 2, Hall Way]\n"
        "dusty: [kitchen]\npositions:\n  Hall Way: [-1.5, 0]\n  kitchen: [2.25, -0]\n  study 2: [0, 10.125]\n"
    )
    short, usual = both_ways(text)
    assert short == usual and isinstance(short, dict)
    assert short["rooms"] == ("Hall Way", "kitchen", "Study 2") and short["doors"] == ((0, 1), (2, 0))
    assert short["positions"] == ((-1.5, 0.0), (2.25, 0.0), (0.0, 10.125))
    assert events_read(text, monkeypatch) < 20  # no event per item


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("  - [kitchen, cellar]", "lists.yaml:7:15: unknown room 'cellar' in a door;"),
        ("  - [kitchen, hall]", "lists.yaml:7:5: duplicate door between 'kitchen' and 'hall' (first on line 6);"),
        ("  - [kitchen, kitchen]", "lists.yaml:7:5: door from 'kitchen' to itself;"),
        ("  - [hall, kitchen, study]", "lists.yaml:7:5: a door must be a pair of two room names"),
    ],
)
def test_a_bad_door_in_a_long_list_is_named_at_its_line_and_column(line, message):
    text = "rooms:\n  - hall\n  - kitchen\n  - study\ndoors:\n  - [hall, kitchen]\n" + line + "\ndusty: [study]\n"
    short, usual = both_ways(text)
    assert short == usual
    assert isinstance(short, str) and short.startswith(message)
