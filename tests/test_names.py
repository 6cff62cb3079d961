import pytest

from dusty_cli.names import closest, find_room, normalize_name, suggestion

ROOMS = ["hallway", "Living room", "children's room", "study"]


@pytest.mark.parametrize("typed", ["living room", "Living-Room", "LIVING_ROOM", "  living   room ", "living-_room"])
def test_case_spaces_dashes_and_underscores_do_not_matter(typed):
    assert find_room(ROOMS, typed) == 1


def test_other_characters_still_matter():
    assert normalize_name("children's room") != normalize_name("childrens room")
    assert find_room(ROOMS, "livingroom") is None


def test_closest_finds_a_near_miss_and_nothing_far_away():
    assert closest("stdy", ROOMS) == "study"
    assert closest("garage", ROOMS) is None


def test_suggestion_names_the_closest_and_lists_the_choices():
    assert suggestion("hallwya", ROOMS) == (
        "did you mean 'hallway'? (the rooms are 'hallway', 'Living room', 'children's room', 'study')"
    )
    assert suggestion("garage", ROOMS, listing=False) == ""
    many = [f"r{i}" for i in range(20)]
    assert suggestion("zz", many).endswith("'r11' and 8 more")


from dusty_cli.names import describe_character, invisible, nfc, printable  # noqa: E402


@pytest.mark.parametrize(
    "name, shown",
    [
        ("kitchen", "kitchen"),
        ("café ☕ 台所", "café ☕ 台所"),
        ("a\x1b[2Jb", "a\\x1b[2Jb"),  # CSI: clear the screen
        ("a\x1b]0;title\x07b", "a\\x1b]0;title\\x07b"),  # OSC: set the window title
        ("a\x9b31mb", "a\\x9b31mb"),  # the one-byte CSI of C1
        ("kit\u202echen", "kit\\u202echen"),  # bidi override
        ("a\u2066b\u2069", "a\\u2066b\\u2069"),  # bidi isolates
        ("zero\u200bwidth", "zero\\u200bwidth"),
        ("line\nbreak\r\t", "line\\nbreak\\r\\t"),
        ("a\u2028b", "a\\u2028b"),
        ("bad\udcffbyte", "bad\\xffbyte"),  # a file name byte that is not UTF-8
        ("tag\U000e0041", "tag\\U000e0041"),
    ],
)
def test_printable_escapes_what_acts_on_a_terminal_or_hides(name, shown):
    assert printable(name) == shown
    assert printable(shown) == shown  # twice changes nothing more


def test_invisible_characters_and_nfc():
    assert invisible("kit\u200dchen") == "\u200d" and invisible("kitchen") is None and invisible("café") is None
    assert describe_character("\u202e") == "U+202E (RIGHT-TO-LEFT OVERRIDE)"
    assert nfc("cafe\u0301") == "caf\u00e9" and normalize_name("CAFE\u0301") == normalize_name("café")
    assert find_room(["café"], "Cafe\u0301") == 0


def test_room_index_finds_a_room_loosely_or_raises_unknown_room_with_the_suggestion():
    from dusty_cli.errors import DustyError, UnknownRoom
    from dusty_cli.names import room_index

    assert room_index(ROOMS, "LIVING-ROOM") == find_room(ROOMS, "LIVING-ROOM") == 1
    with pytest.raises(UnknownRoom) as caught:
        room_index(ROOMS, "kitchn")
    assert str(caught.value) == f"unknown room 'kitchn'; {suggestion('kitchn', ROOMS)}"
    assert (caught.value.name, caught.value.hint) == ("kitchn", suggestion("kitchn", ROOMS))
    assert isinstance(caught.value, DustyError) and isinstance(caught.value, KeyError)
    assert caught.value.exit_code == 2
