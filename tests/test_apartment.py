import numpy as np
import pytest
from conftest import APARTMENTS, neighbours

from dusty_cli.errors import ApartmentError
from dusty_cli.model.apartment import load_apartment, parse_apartment


def test_five_rooms_compiles_to_the_articles_first_matrix(article):
    apartment = load_apartment(APARTMENTS / "five_rooms.yaml")
    assert list(apartment.rooms) == article["five_rooms"]["rooms"]
    assert [apartment.rooms[i] for i in apartment.dusty] == article["five_rooms"]["dusty"]
    assert np.array_equal(apartment.rewards.dense(), np.array(article["five_rooms"]["R"], dtype=float))


def test_seven_rooms_differs_from_the_articles_matrix_in_one_cell_only(article):
    apartment = load_apartment(APARTMENTS / "seven_rooms.yaml")
    assert list(apartment.rooms) == article["seven_rooms"]["rooms"]
    ours = apartment.rewards.dense()
    printed = np.array(article["seven_rooms"]["R"], dtype=float)
    study, children = apartment.rooms.index("study"), apartment.rooms.index("children's room")
    differing = [tuple(int(i) for i in cell) for cell in np.argwhere(ours != printed)]
    assert differing == [(study, children)]
    # A door into the dusty room earns 1; the article prints 0 there.
    assert ours[study, children] == 1 and printed[study, children] == 0


def test_reward_rule():
    apartment = parse_apartment("rooms: [a, b, c]\ndoors: [[a, b], [b, c]]\ndusty: [c]\nstay: true\n", source="t.yaml")
    expected = np.array([[-1, 0, -1], [0, -1, 1], [-1, 0, 1]], dtype=float)
    assert np.array_equal(apartment.rewards.dense(), expected)
    without_stay = parse_apartment("rooms: [a, b, c]\ndoors: [[a, b], [b, c]]\ndusty: [c]\n")
    assert without_stay.rewards.dense()[2, 2] == -1


def test_apartment_is_immutable_and_keeps_settings_and_digest():
    apartment = load_apartment(APARTMENTS / "seven_rooms.yaml")
    with pytest.raises(AttributeError):
        apartment.name = "x"
    with pytest.raises(TypeError):
        apartment.training["alpha"] = 0.5
    assert dict(apartment.training) == {"alpha": 0.8, "gamma": 0.95, "episodes": 1000, "max_steps": 100, "seed": 0}
    assert len(apartment.digest) == 64
    assert apartment.name == "Seven-room test apartment"
    assert neighbours(apartment, apartment.rooms.index("living room")) == [0, 2, 3, 6]


def test_names_in_doors_and_dust_match_loosely():
    apartment = parse_apartment("rooms: [Living room, Hall]\ndoors: [[living_room, HALL]]\ndusty: [living-room]\n")
    assert apartment.doors == ((0, 1),)
    assert apartment.dusty == (0,)


def test_yaml_booleans_stay_the_text_they_were_written_as():
    apartment = parse_apartment(
        "rooms: [no, yes, on, off, 12]\ndoors: [[no, yes], [on, off], [off, 12], [yes, on]]\ndusty: [12]\n"
    )
    assert apartment.rooms == ("no", "yes", "on", "off", "12")


def test_name_defaults_to_the_file_stem(tmp_path):
    path = tmp_path / "my_flat.yaml"
    path.write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n")
    assert load_apartment(path).name == "my_flat"


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "rooms: [a, b\n",
            "t.yaml:1:8: the '[' here is never closed; end the list with ']' on this line (or put each item on its own '- ' line)",
        ),
        (
            "rooms: [a, b]\ndoors: [[a, c]]\ndusty: [b]\n",
            "t.yaml:2:13: unknown room 'c' in a door; the rooms are 'a', 'b'",
        ),
        (
            "rooms: [kitchen, hall]\ndoors: [[kitchen, hall]]\ndusty: [kitchn]\n",
            "t.yaml:3:9: unknown room 'kitchn' in 'dusty'; did you mean 'kitchen'? (the rooms are 'kitchen', 'hall')",
        ),
        (
            "rooms: [a, b, a]\ndoors: []\ndusty: [a]\n",
            "t.yaml:1:15: room 'a' is listed twice (first on line 1); list each room once",
        ),
    ],
)
def test_loading_errors_name_the_file_and_place(text, message):
    with pytest.raises(ApartmentError) as caught:
        parse_apartment(text, source="t.yaml")
    assert str(caught.value) == message


def test_warnings_name_rooms_without_a_way_to_dust():
    apartment = parse_apartment("rooms: [a, b, c, d, e]\ndoors: [[a, b], [c, d]]\ndusty: [a]\n")
    assert apartment.warnings == (
        "'e' has no door; add doors or remove the room",
        "no dusty room can be reached from 'c', 'd'; their routes say 'no path'",
    )


def test_warnings_name_eight_rooms_and_count_the_rest():
    rooms = ", ".join(f"s{i}" for i in range(10))
    doors = ", ".join(f"[s{i}, s{i + 1}]" for i in range(9))
    apartment = parse_apartment(f"rooms: [d, {rooms}]\ndoors: [{doors}]\ndusty: [d]\n", source="x.yaml")
    assert apartment.warnings == (
        "'d' has no door; add doors or remove the room",
        "no dusty room can be reached from 's0', 's1', 's2', 's3', 's4', 's5', 's6', 's7' and 2 more; "
        "their routes say 'no path'",
    )
