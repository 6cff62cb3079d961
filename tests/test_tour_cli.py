"""``clean: all`` as people use it: train, solve, route, trace, draw --tour-from, compare, show, the API."""

from __future__ import annotations

import json
import re

import pytest
from conftest import TOUR_FLAT, unwrapped

import dusty_cli
from dusty_cli.cli import app

FLAT = TOUR_FLAT

SHORTEST = {"hallway": 6, "kitchen": 5, "bathroom": 5, "bedroom": 6, "living room": 5}
"""Counted by hand: out to one side room and back, the other, then bedroom and living room (or the reverse)."""


@pytest.fixture
def flat(workdir):
    (workdir / "flat.yaml").write_text(FLAT + "clean: all\n")
    (workdir / "plain.yaml").write_text(FLAT)
    return workdir


def invoke(runner, *args):
    result = runner.invoke(app, list(args))
    assert result.exit_code == 0, result.stderr
    return result


def test_solve_json_has_every_tour_shortest_and_every_state(runner, flat):
    data = json.loads(invoke(runner, "solve", "flat.yaml", "--json").stdout)
    assert data["clean"] == "all"
    tours = {tour["from"]: tour for tour in data["tours"]}
    assert {room: tour["moves"] for room, tour in tours.items()} == SHORTEST
    assert all(tour["is_shortest"] and tour["outcome"] == "clean" for tour in tours.values())
    assert tours["hallway"]["cleaned"][-1] == tours["hallway"]["route"][-1]
    assert sorted(tours["hallway"]["cleaned"]) == ["bathroom", "kitchen", "living room"]
    states = {(state["room"], tuple(state["dirty"])) for state in data["states"]}
    assert ("hallway", ("kitchen", "bathroom", "living room")) in states
    assert ("hallway", ("living room",)) in states
    assert all(state["dirty"] for state in data["states"])  # a state with everything clean has no moves


def test_the_file_and_the_flag_give_the_same_tours(runner, flat):
    from_file = json.loads(invoke(runner, "solve", "flat.yaml", "--json").stdout)
    from_flag = json.loads(invoke(runner, "solve", "plain.yaml", "--clean", "all", "--json").stdout)
    assert from_file["tours"] == from_flag["tours"]
    first = json.loads(invoke(runner, "solve", "flat.yaml", "--clean", "first", "--json").stdout)
    assert "tours" not in first and first["routes"]["hallway"] in (["hallway", "kitchen"], ["hallway", "bathroom"])


def test_train_learns_the_shortest_tours_and_route_reads_them_back(runner, flat):
    text = invoke(runner, "train", "flat.yaml", "--episodes", "3000").stdout
    assert "Normalized Q of the start states, every dusty room dirty" in text
    assert "Convergence: greedy tour shortest from 5 of 5 rooms" in text
    routed = json.loads(invoke(runner, "route", "--json").stdout)
    assert {tour["from"]: tour["moves"] for tour in routed} == SHORTEST
    one = invoke(runner, "route", "--from", "living room").stdout
    assert one.startswith("living room ✓ → bedroom → hallway → ") and one.rstrip().endswith("(5 moves, shortest)")
    assert "Greedy tours in flat" in invoke(runner, "route").stdout


def test_trace_shows_the_dirty_set_of_each_state_and_the_cleanings(runner, flat):
    walk = "hallway,kitchen,hallway,bathroom,hallway,bedroom,living room"
    text = invoke(runner, "trace", "flat.yaml", "--alpha", "1", "--walk", walk).stdout
    assert "Episode 1 starts in hallway [kitchen, bathroom, living room dirty]." in text
    assert "1.2  kitchen [bathroom, living room dirty] → hallway" in text
    assert "cleans bathroom; living room still dirty" in text
    assert "every dusty room clean: episode 1 ends after 6 moves" in text
    steps = json.loads(invoke(runner, "trace", "flat.yaml", "--alpha", "1", "--walk", walk, "--json").stdout)
    assert [step["dirty"] for step in steps][:2] == [
        ["kitchen", "bathroom", "living room"],
        ["bathroom", "living room"],
    ]
    assert steps[-1]["dirty_after"] == [] and steps[-1]["reward"] == 1.0 and steps[-1]["ended"] == "clean"
    assert [step["reward"] for step in steps[:-1]] == [0.0] * 5  # cleaning a room that is not the last earns 0


def test_a_walk_past_the_last_cleaning_is_refused(runner, flat):
    walk = "hallway,kitchen,hallway,bathroom,hallway,bedroom,living room,bedroom"
    result = runner.invoke(app, ["trace", "flat.yaml", "--walk", walk])
    assert result.exit_code == 2 and result.stdout == ""
    assert "the episode ends in living room after 6 moves (it cleaned every dusty room)" in result.stderr


def test_trace_table_is_train_s_table_of_the_start_states(runner, flat):
    traced = invoke(runner, "trace", "plain.yaml", "--clean", "all", "--episodes", "5", "--json").stdout
    assert all("dirty" in step for step in json.loads(traced))
    text = invoke(runner, "trace", "plain.yaml", "--clean", "all", "--episodes", "5").stdout
    assert "Q of the start states (every dusty room dirty) after 5 episodes, raw values" in text


def test_draw_tour_from_numbers_every_move_of_the_tour(runner, flat):
    invoke(runner, "solve", "flat.yaml")
    result = invoke(runner, "draw", "flat.yaml", "--exact", "--tour-from", "Hallway", "--out", "-")
    svg = result.stdout
    assert "the tour from hallway (6 moves)" in svg
    assert ">tour move</text>" in svg and ">best move</text>" not in svg
    steps = re.findall(r'<g class="step" data-from="([^"]+)" data-to="([^"]+)">.*?>([0-9, ]+)</text></g>', svg)
    numbered = sorted((int(n), a, b) for a, b, text in steps for n in text.split(", "))
    assert [n for n, _, _ in numbered] == list(range(1, 7))
    walk = [numbered[0][1]] + [b for _, _, b in numbered]
    assert walk[0] == "hallway" and walk[-1] in ("living room", "kitchen", "bathroom") and len(walk) == 7
    assert set(walk) == {"hallway", "kitchen", "bathroom", "bedroom", "living room"}
    moves = re.findall(r'<g class="move" data-from="([^"]+)" data-to="([^"]+)">', svg)
    assert sorted(moves) == sorted({(a, b) for _, a, b in numbered})  # only the tour's doors have arrows
    dot = invoke(runner, "draw", "flat.yaml", "--exact", "--tour-from", "hallway", "--out", "tour.dot")
    assert "tour.dot" in dot.stderr
    labels = re.findall(r'-> "[^"]+" \[class=move, label="([0-9, ]+)"\];', (flat / "tour.dot").read_text())
    assert sorted(int(n) for text in labels for n in text.split(", ")) == list(range(1, 7))


def test_a_plain_drawing_is_unchanged_by_the_tour_code(runner, flat):
    svg = invoke(runner, "draw", "plain.yaml", "--exact", "--out", "-").stdout
    assert 'class="steps"' not in svg and 'class="step"' not in svg


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["draw", "plain.yaml", "--tour-from", "hallway"], "--tour-from hallway: a tour cleans every dusty room"),
        (["draw", "flat.yaml", "--tour-from", "hall"], "--tour-from: unknown room 'hall'"),
        (["solve", "stay.yaml", "--clean", "all"], "--clean all: stay.yaml has 'stay: true'"),
        (["train", "flat.yaml", "--clean", "every"], "Invalid value for '--clean'"),
    ],
)
def test_clean_mistakes_are_one_line_errors(runner, flat, args, message):
    (flat / "stay.yaml").write_text(FLAT + "stay: true\n")
    result = runner.invoke(app, args)
    assert result.exit_code == 2 and result.stdout == ""
    assert message in result.stderr and "Traceback" not in result.stderr


def test_draw_refuses_a_saved_policy_of_the_other_rule(runner, flat):
    invoke(runner, "train", "plain.yaml", "--episodes", "200", "--out", "first.json")
    result = runner.invoke(app, ["draw", "plain.yaml", "--clean", "all", "--policy", "first.json", "--out", "-"])
    assert result.exit_code == 2
    assert "first.json: it was trained with 'clean: first', not 'clean: all'" in result.stderr
    invoke(runner, "train", "plain.yaml", "--episodes", "200")
    drawn = invoke(runner, "draw", "plain.yaml", "--clean", "all", "--out", "-")
    assert "the saved policy was trained with the other 'clean' rule" in drawn.stderr


def test_compare_judges_tours(runner, flat):
    data = json.loads(
        invoke(runner, "compare", "plain.yaml", "--clean", "all", "--learners", "q", "--seeds", "2", "--json").stdout
    )
    assert data["learners"][0]["optimal_runs"] == 2


def test_show_says_the_rule_and_its_states(runner, flat):
    text = invoke(runner, "show", "flat.yaml").stdout
    assert "clean: all (40 states: rooms x 2^3 dirty sets)" in unwrapped(text).splitlines()[0]
    data = json.loads(invoke(runner, "show", "flat.yaml", "--json").stdout)
    assert data["clean"] == "all" and data["states"] == 40
    assert "clean" not in json.loads(invoke(runner, "show", "plain.yaml", "--json").stdout)


def test_the_api_trains_and_solves_tours(flat):
    solved = dusty_cli.solve("plain.yaml", clean="all")
    assert solved.clean == "all"
    assert {room: solved.tour(room)["moves"] for room in solved.rooms} == SHORTEST
    assert solved.route("kitchen")[0] == "kitchen" and len(solved.route("kitchen")) == 6
    trained = dusty_cli.train("flat.yaml", episodes=3000)
    assert trained.convergence.all_optimal
    assert dusty_cli.solve("flat.yaml", clean="first").clean == "first"
    with pytest.raises(dusty_cli.UsageError, match="clean must be 'first' or 'all'"):
        dusty_cli.solve("flat.yaml", clean="every")  # type: ignore[arg-type]
    with pytest.raises(dusty_cli.UsageError, match=r"Result\.tour: this policy ends at the first dust"):
        dusty_cli.solve("plain.yaml").tour("hallway")
    (flat / "stay.yaml").write_text(FLAT + "stay: true\n")
    with pytest.raises(dusty_cli.UsageError) as refused:
        dusty_cli.train("stay.yaml", clean="all")
    assert str(refused.value) == (
        "train: clean='all': stay.yaml has 'stay: true', which a tour cannot use (it ends once all is clean); "
        "remove 'stay' from the file or pass clean=None"
    )


def test_a_saved_tour_policy_loads_with_its_tours(runner, flat):
    invoke(runner, "solve", "flat.yaml")
    invoke(runner, "train", "flat.yaml", "--episodes", "3000", "--out", "tour.json")
    loaded = dusty_cli.load_policy("tour.json")
    assert loaded.clean == "all"
    assert {room: loaded.tour(room)["moves"] for room in loaded.rooms} == SHORTEST
    assert all(loaded.tour(room)["is_shortest"] for room in loaded.rooms)


def test_the_gym_environment_walks_states(flat):
    gymnasium = pytest.importorskip("gymnasium")
    import dusty_cli.gym  # noqa: F401

    env = gymnasium.make("dusty/Apartment-v0", apartment="plain.yaml", clean="all")
    assert env.observation_space == gymnasium.spaces.Discrete(5 * 2**3)
    assert env.action_space == gymnasium.spaces.Discrete(5)
    state, info = env.reset(seed=0, options={"start": "hallway"})
    assert state == 0 and info["room"] == "hallway" and info["dirty"] == ["kitchen", "bathroom", "living room"]
    rooms = env.unwrapped.rooms
    rewards, ends = [], []
    for room in ["kitchen", "hallway", "bathroom", "hallway", "bedroom", "living room"]:
        assert info["action_mask"][rooms.index(room)] == 1
        state, reward, terminated, _, info = env.step(rooms.index(room))
        rewards.append(reward)
        ends.append(terminated)
    assert rewards == [0.0] * 5 + [1.0] and ends == [False] * 5 + [True]
    assert info["dirty"] == [] and info["room"] == "living room" and not info["action_mask"].any()
    assert state == rooms.index("living room") + 5 * 0b111
    _, info = env.reset(seed=0, options={"start": "kitchen"})
    assert info["dirty"] == ["bathroom", "living room"]  # a dusty start room is clean at once
    _, reward, _, _, _ = env.step(rooms.index("bedroom"))  # no door there: the robot stays
    assert reward == -1.0


def test_the_gym_environment_of_one_dusty_room_started_there_ends_at_once(workdir):
    gymnasium = pytest.importorskip("gymnasium")
    import dusty_cli.gym  # noqa: F401

    (workdir / "two.yaml").write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\nclean: all\n")
    env = gymnasium.make("dusty/Apartment-v0", apartment="two.yaml")
    _, info = env.reset(seed=0, options={"start": "b"})
    assert info["dirty"] == []
    _, reward, terminated, _, _ = env.step(0)
    assert reward == 0.0 and terminated


def test_a_sweep_trains_an_apartment_of_clean_all_as_train_seeds_does(runner, flat):
    from dusty_cli import run

    (flat / "sweep.yaml").write_text("apartments: [flat.yaml, plain.yaml]\nsettings:\n  episodes: 300\nseeds: 3\n")
    invoke(runner, "sweep", "sweep.yaml", "--jobs", "1")
    lines = [json.loads(line) for line in (flat / "sweep.results.jsonl").read_text().splitlines()]
    for name in ("flat", "plain"):
        swept = sorted((line for line in lines if line["apartment"]["name"] == name), key=lambda r: r["seed_index"])
        seeds = run.train_seeds(f"{name}.yaml", {"episodes": 300}, 3)
        assert [line["optimal_rooms"] for line in swept] == seeds.optimal_rooms.tolist()
        assert [line["max_error"] for line in swept] == seeds.max_error.tolist()
    tour_steps = [line["steps"] for line in lines if line["apartment"]["name"] == "flat"]
    plain_steps = [line["steps"] for line in lines if line["apartment"]["name"] == "plain"]
    assert min(tour_steps) > max(plain_steps)  # a tour takes more moves than a walk to the nearest dust
