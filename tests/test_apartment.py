import numpy as np
import pytest
from conftest import APARTMENTS, neighbours
from plans import building, grid, random_floorplan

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


# ----------------------------------------------------------------------------
# Grid plans as a text map


def test_a_text_map_names_its_cells_joins_neighbours_and_places_them():
    apartment = parse_apartment("grid: |\n  ..#D\n  #...\n", source="map.yaml")
    assert apartment.rooms == ("r1c1", "r1c2", "r1c4", "r2c2", "r2c3", "r2c4")
    named = apartment.by_name
    assert named.doors == (
        ("r1c1", "r1c2"),
        ("r1c2", "r2c2"),
        ("r1c4", "r2c4"),
        ("r2c2", "r2c3"),
        ("r2c3", "r2c4"),
    )
    assert named.dusty == ("r1c4",)
    assert named.positions["r1c4"] == (3.0, 0.0) and named.positions["r2c2"] == (1.0, 1.0)
    assert apartment.warnings == ()


def test_a_text_map_takes_dusty_rooms_by_name_and_other_keys_as_usual():
    apartment = parse_apartment(
        "name: hall\ngrid: |\n  ...\ndusty: [R1C3]\nstay: true\nslip: {r1c2: 0.5}\n", source="map.yaml"
    )
    assert apartment.name == "hall" and apartment.stay
    assert apartment.by_name.dusty == ("r1c3",)
    assert apartment.slip == (0.0, 0.5, 0.0)


def test_a_walled_in_cell_is_a_room_without_doors():
    apartment = parse_apartment("grid: |\n  .#D\n  ###\n  ..#\n", source="map.yaml")
    assert apartment.rooms == ("r1c1", "r1c3", "r3c1", "r3c2")
    assert apartment.warnings == (
        "'r1c1', 'r1c3' have no door; add doors or remove the room",
        "no dusty room can be reached from 'r3c1', 'r3c2'; their routes say 'no path'",
    )


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "grid: |\n  ..#D\n  ..x.\n",
            "map.yaml:3:5: the character 'x' is not a cell of 'grid'; use '.' for floor, '#' for a wall, "
            "'D' for a dusty room",
        ),
        (
            "grid: |\n    ..D\n    . .\n",
            "map.yaml:3:6: the character ' ' is not a cell of 'grid'; use '.' for floor, '#' for a wall, "
            "'D' for a dusty room",
        ),
        (
            "grid: |\n  ..#D\n  ...\n",
            "map.yaml:3:6: row 2 of 'grid' has 3 cells and row 1 has 4; give every row the same number of "
            "characters ('#' for a wall)",
        ),
        (
            "grid: |\n  ..D\n  .....\n",
            "map.yaml:3:6: row 2 of 'grid' has 5 cells and row 1 has 3; give every row the same number of "
            "characters ('#' for a wall)",
        ),
        (
            "grid: |\n  ..D\n\n  ...\n",
            "map.yaml:3:1: row 2 of 'grid' is empty; write one row of cells per line, every row as wide "
            "('.' for floor, '#' for a wall, 'D' for a dusty room)",
        ),
        (
            "rooms: [a]\ngrid: |\n  ..D\n",
            "map.yaml:2:1: 'grid' and 'rooms' cannot both be given; a grid's cells are its rooms, so remove one of them",
        ),
        (
            "grid: |\n  ..D\ndoors: []\n",
            "map.yaml:3:1: 'grid' and 'doors' cannot both be given; a grid's doors join the cells side by side, "
            "so remove one of them",
        ),
        (
            "grid: |\n  ..D\npositions: {}\n",
            "map.yaml:3:1: 'grid' and 'positions' cannot both be given; a grid places each room at its row and "
            "column, so remove 'positions'",
        ),
        (
            "grid: |\n  ..#.\n",
            "map.yaml:1:7: 'grid' marks no dusty room; mark at least one cell 'D' (or list rooms under 'dusty')",
        ),
        ("grid: |\n  ###\n", "map.yaml:2:3: every cell of 'grid' is a wall; mark the rooms with '.' (or 'D' for dust)"),
        (
            "grid: ..D\n",
            "map.yaml:1:7: 'grid' must be a block of rows after 'grid: |', one character per cell ('.' for floor, "
            "'#' for a wall, 'D' for a dusty room), not '..D'",
        ),
        (
            "grid: |\n  ..D\ndusty: [r1c3]\n",
            "map.yaml:3:9: 'r1c3' is marked 'D' in 'grid' and listed under 'dusty'; give it once",
        ),
        ("grid: |\n  ..D\ndusty: [r2c1]\n", "map.yaml:3:9: unknown room 'r2c1' in 'dusty'; "),
    ],
)
def test_a_bad_text_map_is_refused_at_its_place(text, message):
    with pytest.raises(ApartmentError) as caught:
        parse_apartment(text, source="map.yaml")
    assert str(caught.value).startswith(message)
    if message.endswith("; "):
        return
    assert str(caught.value) == message


def test_a_text_map_of_many_rooms_is_read_without_one_event_per_room(monkeypatch):
    from dusty_cli.reading.yamlread import EventReader

    events = 0
    original = EventReader.next

    def counting(self):
        nonlocal events
        events += 1
        return original(self)

    monkeypatch.setattr(EventReader, "next", counting)
    rows = "\n".join("  " + "." * 300 for _ in range(200))
    apartment = parse_apartment(f"grid: |\n{rows}\ndusty: [r200c300]\n", source="big.yaml")
    assert len(apartment.rooms) == 60_000 and len(apartment.doors) == 200 * 299 + 300 * 199
    assert events < 20


def test_the_init_template_loads_and_so_do_its_commented_options():
    from dusty_cli.model.template import template

    text = template("apartment.yaml")
    plain = parse_apartment(text, source="apartment.yaml")
    assert plain.positions is None and plain.slip == 0.0
    lines = text.splitlines()
    block = [i for i, line in enumerate(lines) if line.startswith(("# slip:", "# positions:", "#   "))]
    assert len(block) == 1 + 6 + 2  # slip, positions with its five rooms, the grid's two rows
    rows = ("#   ...#", "#   .#.D")  # the grid's, left out here: a grid replaces rooms, doors and positions
    uncommented = [
        line[2:] if line.startswith(("# slip:", "# positions:", "#   ")) else line for line in lines if line not in rows
    ]
    options = "\n".join(uncommented) + "\n"
    full = parse_apartment(options, source="apartment.yaml")
    assert full.slip == 0.1 and full.by_name.positions["living room"] == (1.0, 1.0)
    body = [line for line in lines if not line.startswith("#") and line.strip()]
    keep = [line for line in body if line.startswith(("name:", "stay:", "training:", "  "))]
    as_grid = parse_apartment("\n".join(keep) + "\ngrid: |\n  ...#\n  .#.D\n", source="apartment.yaml")
    assert len(as_grid.rooms) == 6 and as_grid.by_name.dusty == ("r2c4",)
    assert "# grid: |\n#   ...#\n#   .#.D\n" in text


# ----------------------------------------------------------------------------
# Long lists of one item per line, read by patterns (model/line_lists.py): the same apartment, the same errors


def both_ways(text: str, monkeypatch):
    """(the result or message with the short way, the same without it)."""
    from dusty_cli.model import line_lists

    def outcome():
        try:
            apartment = parse_apartment(text, source="lists.yaml")
        except ApartmentError as error:
            return str(error)
        fields = ("rooms", "doors", "dusty", "positions", "warnings", "name", "stay", "slip", "training")
        return {name: getattr(apartment, name) for name in fields}

    short = outcome()
    with monkeypatch.context() as patched:
        patched.setattr(line_lists, "prescan", lambda text: (text, {}))
        usual = outcome()
    return short, usual


LISTS = "rooms:\n  - a\n  - b b\n  - C\ndoors:\n  - [a, b b]\n  - [c, a]\npositions:\n  a: [0, 0]\n  b b: [1, 0]\n  C: [0, 1.5]\ndusty: [a]\n"


@pytest.mark.parametrize(
    "text",
    [
        LISTS,
        LISTS.replace("dusty: [a]\n", "dusty: [a]\nstay: true\n# the end\n"),
        "doors:\n  - [a, b]\nrooms:\n  - a\n  - b\ndusty: [b]\n",  # doors before rooms
        LISTS.replace("  - [c, a]\n", "  - [c, a]\n# a comment\n  - [b b, c]\n"),  # a comment in the list
        LISTS.replace("  - [c, a]\n", "  - [c, a]\n- [b b, c]\n"),  # an item at column 0
        LISTS.replace("  - C\n", "  - C\n  - a\n"),  # a room twice
        LISTS.replace("  - [c, a]\n", "  - [c, a]\n  - [a, b b]\n"),  # a door twice
        LISTS.replace("  - [c, a]\n", "  - [c, x]\n"),  # an unknown room
        LISTS.replace("  - [c, a]\n", "  - [c, c]\n"),  # a door to itself
        LISTS.replace("C: [0, 1.5]", "C: [0, 9999999999999999]"),  # beyond 1e12
        LISTS.replace("C: [0, 1.5]", "C: [1, 0]"),  # on the same point
        LISTS.replace("C: [0, 1.5]", "C: [0, 0.0000000001]"),  # too close
        LISTS.replace("  C: [0, 1.5]\n", ""),  # a room without a position
        LISTS.replace("dusty: [a]\n", "dusty: [a]\nrooms:\n  - z\n"),  # a key twice
        'name: "two\nrooms:\n  - x\n"\nrooms:\n  - a\ndoors: []\ndusty: [a]\n',  # 'rooms:' inside a quoted name
        "dusty: [a,\nrooms:\n  - b\n]\nrooms:\n  - a\ndoors: []\n",  # 'rooms:' inside a flow list
        LISTS.replace("rooms:\n", "rooms: \n"),
        LISTS.replace("  - [c, a]\n", "  - [c, a]\n   - [b b, c]\n"),  # another indentation
        LISTS.replace("dusty: [a]\n", "dusty: [a]\n---\nrooms: []\n"),  # a second document
        LISTS.replace("  - b b\n", "  - b b\n  - yes\n  - 12\n  - null\n"),  # YAML words stay names
        LISTS + "positions:\n  a: [0, 0]\n",
    ],
)
def test_the_short_way_reads_the_same_apartment_and_says_the_same_errors(text, monkeypatch):
    short, usual = both_ways(text, monkeypatch)
    assert short == usual


@pytest.mark.parametrize(
    "text",
    [
        grid(7, 5, seed=1, dusty=3),
        building(3, 4, dusty=2),
        random_floorplan(60, 20, seed=4),
    ],
)
def test_generated_files_take_the_short_way_with_the_same_result(text, monkeypatch):
    from dusty_cli.reading.yamlread import EventReader

    short, usual = both_ways(text, monkeypatch)
    assert short == usual and isinstance(short, dict) and short["positions"] is not None
    events = 0
    original = EventReader.next

    def counting(self):
        nonlocal events
        events += 1
        return original(self)

    monkeypatch.setattr(EventReader, "next", counting)
    parse_apartment(text, source="lists.yaml")
    assert events < 40  # rooms, doors and positions took no event per item


def test_the_connected_parts_are_those_a_breadth_first_walk_finds():
    from dusty_cli.model.graph import adjacency, distances, labels

    rng = np.random.default_rng(11)
    for n, m in [(1, 0), (5, 0), (50, 30), (400, 380), (2000, 1500), (3000, 6000)]:
        pairs = rng.integers(0, n, size=(m, 2))
        pairs = pairs[pairs[:, 0] != pairs[:, 1]]
        part = labels(n, pairs[:, 0], pairs[:, 1])
        indptr, targets = adjacency(n, pairs)
        for room in rng.integers(0, n, size=5).tolist():
            walked = distances(indptr, targets, [room]) >= 0
            assert np.array_equal(part == part[room], walked)
            assert part[room] == np.flatnonzero(walked).min()  # the smallest room of the part
    snake = np.arange(100_000)
    assert not labels(100_000, snake[:-1], snake[1:]).any()
