"""Generated apartments: shapes, counts, connectivity, seeds, names, and the `dusty generate` commands."""

import json
from collections import deque

import pytest
from conftest import APARTMENTS, neighbours
from hypothesis import given
from hypothesis import strategies as st
from plans import building, grid, random_floorplan

from dusty_cli.cli import app
from dusty_cli.errors import UsageError
from dusty_cli.model.apartment import load_apartment, parse_apartment
from dusty_cli.model.template import SCHEMA
from dusty_cli.names import normalize_name
from dusty_cli.run.generate import (
    MAX_ROOMS,
    _pair,  # private: the pair enumeration every random plan's doors rest on, tested on its own here
    building_plan,
    grid_plan,
    random_plan,
)


def connected(apartment) -> bool:
    neighbours = [[] for _ in apartment.rooms]
    for a, b in apartment.doors:
        neighbours[a].append(b)
        neighbours[b].append(a)
    seen = {0}
    queue = deque([0])
    while queue:
        for other in neighbours[queue.popleft()]:
            if other not in seen:
                seen.add(other)
                queue.append(other)
    return len(seen) == len(apartment.rooms)


def loads(text: str):
    apartment = parse_apartment(text, source="generated.yaml")
    assert apartment.warnings == () or len(apartment.rooms) == 1
    return apartment


# ----------------------------------------------------------------------------
# The generators


def test_grid_rooms_doors_and_names():
    apartment = loads(grid(4, 3))
    assert len(apartment.rooms) == 12
    assert len(apartment.doors) == 3 * (4 - 1) + 4 * (3 - 1)
    assert apartment.rooms[:5] == ("r1c1", "r1c2", "r1c3", "r1c4", "r2c1")
    assert apartment.rooms[-1] == "r3c4"
    doors = {frozenset((apartment.rooms[a], apartment.rooms[b])) for a, b in apartment.doors}
    assert frozenset(("r2c2", "r2c3")) in doors and frozenset(("r2c2", "r3c2")) in doors
    assert frozenset(("r1c4", "r2c1")) not in doors  # no wrap-around at the end of a row
    assert connected(apartment)
    assert len(apartment.dusty) == 1


def test_grid_of_one_room_and_one_row():
    single = parse_apartment(grid(1, 1))
    assert single.rooms == ("r1c1",) and single.doors == () and single.dusty == (0,)
    row = loads(grid(5, 1))
    assert len(row.doors) == 4 and connected(row)


def test_building_rooms_doors_and_names():
    apartment = loads(building(3, 4, dusty=2))
    assert len(apartment.rooms) == 3 * (4 + 2)
    assert len(apartment.doors) == 3 * (4 + 1) + 2
    assert apartment.rooms[:6] == (
        "floor 1 hallway",
        "floor 1 room 1",
        "floor 1 room 2",
        "floor 1 room 3",
        "floor 1 room 4",
        "stairs 1",
    )
    assert connected(apartment)
    assert len(apartment.dusty) == 2
    rooms = apartment.rooms
    assert sorted(rooms[b] for a, b in apartment.doors if rooms[a] == "stairs 1") == ["stairs 2"]
    on_floor_2 = [rooms.index(f"floor 2 room {i}") for i in range(1, 5)] + [rooms.index("stairs 2")]
    assert neighbours(apartment, rooms.index("floor 2 hallway")) == on_floor_2


def test_random_plan_counts_and_connectivity():
    apartment = loads(random_floorplan(50, 30, seed=7, dusty=3))
    assert len(apartment.rooms) == 50
    assert len(apartment.doors) == 49 + 30
    assert apartment.rooms[0] == "room 1" and apartment.rooms[-1] == "room 50"
    assert connected(apartment)
    assert len(apartment.dusty) == 3


def test_random_plan_can_fill_every_pair():
    # Asking for nearly all free pairs takes the shuffled-pairs path; every pair at most once.
    apartment = loads(random_floorplan(12, 12 * 11 // 2 - 11, seed=3))
    assert len(apartment.doors) == 12 * 11 // 2
    assert connected(apartment)


@given(rooms=st.integers(1, 40), extra=st.integers(0, 60), seed=st.integers(0, 2**32))
def test_random_plans_are_connected_and_have_the_asked_doors(rooms, extra, seed):
    extra = min(extra, rooms * (rooms - 1) // 2 - (rooms - 1))
    plan = random_plan(rooms, extra, seed=seed)
    pairs = {(min(a, b), max(a, b)) for a, b in plan.doors}
    assert len(pairs) == len(plan.doors) == rooms - 1 + extra
    assert all(a != b for a, b in pairs)
    apartment = parse_apartment(plan.to_yaml())
    assert len(apartment.doors) == rooms - 1 + extra
    assert connected(apartment)


@pytest.mark.parametrize(
    "make", [lambda **o: grid(9, 7, **o), lambda **o: building(3, 5, **o), lambda **o: random_floorplan(40, 20, **o)]
)
def test_same_seed_same_bytes_other_seed_other_dust(make):
    first, again = make(seed=11, dusty=2), make(seed=11, dusty=2)
    assert first == again
    dusts = {parse_apartment(make(seed=seed, dusty=2)).dusty for seed in range(6)}
    assert len(dusts) > 1


def test_names_are_unique_after_normalization():
    for plan in (grid_plan(30, 20), building_plan(4, 12), random_plan(200, 10)):
        assert len({normalize_name(room) for room in plan.rooms}) == len(plan.rooms)


def test_named_dusty_rooms_match_loosely_and_are_written_in_room_order():
    apartment = loads(grid(3, 3, dusty_rooms=["R3C3", "R1c2"]))
    assert [apartment.rooms[d] for d in apartment.dusty] == ["r1c2", "r3c3"]
    named = loads(building(2, 2, dusty_rooms=["Floor-2-Room-1"]))
    assert [named.rooms[d] for d in named.dusty] == ["floor 2 room 1"]


def test_dusty_rooms_never_repeat_and_many_are_listed_in_block_form():
    plan = grid_plan(10, 10, seed=5, dusty=100)
    assert plan.dusty == tuple(range(100))
    apartment = loads(plan.to_yaml())
    assert len(apartment.dusty) == 100


def test_header_records_the_command_and_the_name_reads_back_as_written():
    text = random_floorplan(5, 2, seed=3, dusty_rooms=["room 2"], name='Ann\'s "flat"  #1')
    lines = text.splitlines()
    assert lines[0] == "# yaml-language-server: $schema=../schema/apartment.schema.json"
    assert lines[1] == (
        "# Generated by: dusty generate random --rooms 5 --extra-doors 2 --dusty-room 'room 2' "
        "--name 'Ann'\"'\"'s \"flat\" #1'"
    )
    assert parse_apartment(text).name == 'Ann\'s "flat" #1'
    assert grid(2, 2).splitlines()[1] == "# Generated by: dusty generate grid 2 2 --seed 0 --dusty 1"


def test_pair_index_enumerates_every_pair_once():
    assert [_pair(i) for i in range(6)] == [(0, 1), (0, 2), (1, 2), (0, 3), (1, 3), (2, 3)]
    assert len({_pair(i) for i in range(45)}) == 45 and max(b for _, b in map(_pair, range(45))) == 9


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: grid(0, 3), "grid width W must be a whole number of at least 1, not 0"),
        (lambda: grid(3, -1), "grid height H must be a whole number of at least 1, not -1"),
        (lambda: building(0, 3), "--floors must be a whole number of at least 1, not 0"),
        (lambda: building(2, 0), "--rooms-per-floor must be a whole number of at least 1, not 0"),
        (lambda: random_floorplan(0), "--rooms must be a whole number of at least 1, not 0"),
        (lambda: random_floorplan(3, -1), "--extra-doors must be a whole number of at least 0, not -1"),
        (lambda: random_floorplan(4, 4), "--extra-doors 4 is too many: 4 rooms have room for 3 doors"),
        (lambda: grid(2, 2, dusty=5), "--dusty 5 is more than the 4 rooms; ask for at most 4"),
        (lambda: grid(2, 2, dusty=0), "--dusty must be a whole number of at least 1, not 0"),
        (lambda: grid(2, 2, seed=-1), "--seed must be a whole number of at least 0, not -1"),
        (lambda: grid(2, 2, dusty=1, dusty_rooms=["r1c1"]), "give either --dusty K or --dusty-room NAME, not both"),
        (lambda: grid(2, 2, dusty_rooms=["r1c3"]), "unknown room 'r1c3' for --dusty-room; did you mean"),
        (lambda: grid(2, 2, dusty_rooms=["r1c1", "R1C1"]), "--dusty-room names 'r1c1' twice"),
        (lambda: grid(2, 2, name="  "), "--name is empty"),
        (lambda: grid(2, 2, name="a\x07b"), "holds control characters"),
        (lambda: grid(MAX_ROOMS, 2), f"has {2 * MAX_ROOMS:,} rooms, more than the {MAX_ROOMS:,}"),
    ],
)
def test_bad_arguments_are_usage_errors(call, message):
    """The library names the arguments by their Python names; the command line words them as flags."""
    from dusty_cli.cli.generate import PLAN_FLAGS
    from dusty_cli.run.generate import PlanError

    with pytest.raises(UsageError) as caught:
        call()
    error = caught.value
    assert message in (error.worded(PLAN_FLAGS) if isinstance(error, PlanError) else str(error))
    assert "--" not in str(error) and "{" not in str(error)
    assert error.exit_code == 2


def test_library_messages_name_the_python_arguments():
    from dusty_cli.run.generate import PlanError

    with pytest.raises(PlanError) as caught:
        building(2, 0)
    assert str(caught.value) == "rooms_per_floor must be a whole number of at least 1, not 0"
    with pytest.raises(PlanError) as caught:
        grid(2, 2, dusty_rooms=["r{1}"])
    assert str(caught.value).startswith("unknown room 'r{1}' for dusty_rooms; ")


# ----------------------------------------------------------------------------
# The commands


@pytest.fixture
def in_apartments(monkeypatch):
    """Run in the repository's apartments/, where a printed file's schema line is the default one."""
    monkeypatch.chdir(APARTMENTS)


def test_generate_grid_prints_the_apartment_as_a_text_map(runner, snapshot, in_apartments):
    result = runner.invoke(app, ["generate", "grid", "3", "2", "--seed", "1"])
    assert result.exit_code == 0, result.output
    assert result.stdout == snapshot
    assert result.stdout == grid_plan(3, 2, seed=1).to_grid_yaml()
    assert result.stdout.endswith('name: "3 x 2 grid"\ngrid: |\n  ...\n  D..\n')


def test_generate_grid_with_rooms_and_doors_keeps_the_lists(runner, in_apartments):
    result = runner.invoke(app, ["generate", "grid", "3", "2", "--seed", "1", "--rooms-and-doors"])
    assert result.exit_code == 0, result.output
    assert result.stdout == grid(3, 2, seed=1)
    assert "\nrooms:\n  - r1c1\n" in result.stdout and "\ndoors:\n  - [r1c1, r1c2]\n" in result.stdout


@pytest.mark.parametrize(("width", "height", "dusty"), [(1, 1, 1), (3, 2, 1), (7, 5, 4), (40, 25, 9)])
def test_the_text_map_is_the_same_apartment_as_the_lists(width, height, dusty):
    plan = grid_plan(width, height, seed=3, dusty=dusty)
    mapped = parse_apartment(plan.to_grid_yaml(), source="map.yaml")
    listed = parse_apartment(plan.to_yaml(), source="map.yaml")
    assert mapped.rooms == listed.rooms == plan.rooms
    assert mapped.doors == listed.doors == plan.doors
    assert mapped.positions == listed.positions == plan.positions
    assert sorted(mapped.dusty) == sorted(listed.dusty) and mapped.dusty == tuple(sorted(plan.dusty))
    assert mapped.warnings == listed.warnings
    assert mapped.rewards.indptr.tolist() == listed.rewards.indptr.tolist()


def test_only_grids_have_a_text_map():
    plan = building_plan(2, 2)
    assert plan.grid_size is None and plan.to_grid_yaml() == plan.to_yaml()


def test_generate_building_and_random_print_the_apartment(runner, snapshot, in_apartments):
    built = runner.invoke(app, ["generate", "building", "--floors", "2", "--rooms-per-floor", "2", "--dusty", "2"])
    shuffled = runner.invoke(app, ["generate", "random", "--rooms", "6", "--extra-doors", "3", "--seed", "4"])
    assert (built.exit_code, shuffled.exit_code) == (0, 0), built.output + shuffled.output
    assert {"building": built.stdout, "random": shuffled.stdout} == snapshot
    assert "\nrooms:\n  - floor 1 hallway\n  - floor 1 room 1\n" in built.stdout
    assert "\n  - [floor 1 hallway, stairs 1]\n" in built.stdout
    assert built.stdout.count("\n  - room ") == 0 and shuffled.stdout.count("\n  - room ") == 6
    assert shuffled.stdout.count("\n  - [room ") == 5 + 3  # a tree of 5 doors and 3 more


@pytest.mark.parametrize(
    ("args", "rooms", "doors", "dusty"),
    [
        (["grid", "20", "15", "--dusty", "3"], 300, 15 * 19 + 20 * 14, 3),
        (["building", "--floors", "3", "--rooms-per-floor", "10", "--dusty-room", "stairs 3"], 36, 3 * 11 + 2, 1),
        (["random", "--rooms", "300", "--extra-doors", "150", "--dusty", "2"], 300, 449, 2),
    ],
)
def test_generated_files_load_with_the_expected_counts(runner, workdir, args, rooms, doors, dusty):
    out = workdir / "plans" / "flat.yaml"
    result = runner.invoke(app, ["generate", *args, "--seed", "9", "--out", str(out)])
    assert result.exit_code == 0, result.output
    apartment = load_apartment(out)
    assert (len(apartment.rooms), len(apartment.doors), len(apartment.dusty)) == (rooms, doors, dusty)
    assert connected(apartment)
    assert apartment.warnings == ()
    assert (
        result.stdout
        == f"Wrote {out}: {rooms} rooms, {doors} doors, dust in "
        + ", ".join(apartment.rooms[d] for d in apartment.dusty)
        + ".\n"
    )
    assert sorted(p.name for p in out.parent.iterdir()) == ["flat.yaml"]  # no temp file left behind
    again = workdir / "again" / "flat.yaml"  # at the same depth: the same schema line
    assert runner.invoke(app, ["generate", *args, "--seed", "9", "--out", str(again)]).exit_code == 0
    assert again.read_bytes() == out.read_bytes()


def test_generate_points_the_schema_line_at_the_schema_from_where_the_file_is(runner, workdir):
    for out in ("grid5.yaml", "deep/er/grid5.yaml"):
        result = runner.invoke(app, ["generate", "grid", "5", "5", "--out", out])
        assert result.exit_code == 0, result.output
        first = (workdir / out).read_text(encoding="utf-8").splitlines()[0]
        prefix = "# yaml-language-server: $schema="
        assert first.startswith(prefix)
        assert (workdir / out).parent.joinpath(first[len(prefix) :]).resolve() == SCHEMA
    printed = runner.invoke(app, ["generate", "grid", "2", "2"]).stdout.splitlines()[0]  # for a file in the cwd
    assert (workdir / printed[len(prefix) :]).resolve() == SCHEMA
    init = runner.invoke(app, ["init", "deep/er/init.yaml"])
    assert init.exit_code == 0, init.output
    assert (workdir / "deep/er/init.yaml").read_text(encoding="utf-8").splitlines()[0] == first  # as init writes it


def test_generate_leaves_the_schema_line_out_when_the_schema_is_not_at_hand(runner, workdir, monkeypatch):
    import dusty_cli.model.template as template

    monkeypatch.setattr(template, "SCHEMA", workdir / "no-such.schema.json")
    assert runner.invoke(app, ["generate", "grid", "2", "2", "--out", "g.yaml"]).exit_code == 0
    text = (workdir / "g.yaml").read_text(encoding="utf-8")
    assert text.startswith("# Generated by: dusty generate grid 2 2 ") and "$schema" not in text
    assert load_apartment(workdir / "g.yaml").rooms == ("r1c1", "r1c2", "r2c1", "r2c2")


def test_another_seed_gives_other_dust_but_the_same_rooms(runner, workdir):
    first = runner.invoke(app, ["generate", "grid", "30", "30", "--seed", "1"]).stdout
    other = runner.invoke(app, ["generate", "grid", "30", "30", "--seed", "2"]).stdout
    a, b = parse_apartment(first), parse_apartment(other)
    assert a.rooms == b.rooms and a.doors == b.doors and a.dusty != b.dusty


def test_a_generated_apartment_trains(runner, workdir):
    assert runner.invoke(app, ["generate", "grid", "4", "4", "--out", "grid.yaml"]).exit_code == 0
    result = runner.invoke(app, ["train", "grid.yaml", "--json", "--episodes", "200"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["apartment"] == "4 x 4 grid" and len(data["rooms"]) == 16


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["grid", "0", "3"], "dusty: error: grid width W must be a whole number of at least 1, not 0\n"),
        (["building", "--floors", "2", "--rooms-per-floor", "0"], "--rooms-per-floor must be a whole number"),
        (["random", "--rooms", "3", "--extra-doors", "5"], "--extra-doors 5 is too many"),
        (["grid", "2", "2", "--dusty-room", "kitchen"], "unknown room 'kitchen' for --dusty-room"),
        (["grid", "2", "2", "--seed", "-3"], "--seed must be a whole number of at least 0, not -3"),
        (["grid", "two", "3"], "Invalid value for 'W'"),
        (["building", "--floors", "2"], "Missing option '--rooms-per-floor'"),
    ],
)
def test_bad_command_lines_exit_2_with_one_line(runner, workdir, args, message):
    result = runner.invoke(app, ["generate", *args])
    assert result.exit_code == 2
    assert message in result.stderr
    assert result.stderr.count("\n") == 1
    assert result.stdout == ""
    assert list(workdir.iterdir()) == []


def test_a_file_too_large_to_load_is_refused(runner, workdir, monkeypatch):
    monkeypatch.setattr("dusty_cli.model.apartment.MAX_FILE_BYTES", 2**20)
    result = runner.invoke(app, ["generate", "grid", "150", "150", "--rooms-and-doors", "--out", "big.yaml"])
    assert result.exit_code == 2
    assert result.stderr == (
        "dusty: error: the apartment file would be 1.6 MiB, more than the 1 MiB dusty loads; "
        "ask for fewer rooms or doors\n"
    )
    assert list(workdir.iterdir()) == []


def test_a_failed_write_is_one_line_and_leaves_nothing(runner, workdir):
    (workdir / "taken").write_text("a file, not a directory")
    result = runner.invoke(app, ["generate", "grid", "2", "2", "--out", "taken/flat.yaml"])
    assert result.exit_code == 1
    assert result.stderr.startswith("dusty: error: taken/flat.yaml: cannot write the apartment file")
    assert result.stderr.count("\n") == 1
