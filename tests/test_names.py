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
