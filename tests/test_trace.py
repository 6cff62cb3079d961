"""dusty trace: training, shown. Its table after N episodes is train --episodes N's, bit for bit, for
every learner, with and without slip; each step's printed terms are the loop's own numbers."""

import json

import numpy as np
import pytest
from conftest import APARTMENTS

from dusty_cli import run
from dusty_cli.errors import UsageError
from dusty_cli.learning import loop
from dusty_cli.model.apartment import load_apartment, parse_apartment
from dusty_cli.run.trace import forced_pick, trace
from dusty_cli.text.trace import Writer, trace_json, value

SEVEN = APARTMENTS / "seven_rooms.yaml"
FIVE = APARTMENTS / "five_rooms.yaml"
LEARNERS = ["q", "sarsa", "expected-sarsa", "double-q"]


def slippery_seven():
    text = SEVEN.read_text(encoding="utf-8")
    return parse_apartment(text + "slip: 0.3\n", source="slippery.yaml")


FLAGS = [
    {"episodes": 1},
    {"episodes": 2},
    {"episodes": 40, "epsilon": 0.3, "seed": 5},
    {"episodes": 30, "epsilon": 0.6, "epsilon_decay": "linear", "epsilon_min": 0.0, "alpha_decay": "exponential"},
    {"episodes": 25, "epsilon": 0.0, "max_steps": 9, "seed": 2},
]


@pytest.mark.parametrize("learner", LEARNERS)
@pytest.mark.parametrize("flags", FLAGS, ids=lambda f: "-".join(f"{k}{v}" for k, v in f.items()))
@pytest.mark.parametrize("slip", [False, True], ids=["dry", "slip"])
def test_the_traced_table_is_trains_bit_for_bit(learner, flags, slip):
    apartment = slippery_seven() if slip else load_apartment(SEVEN)
    given = {**flags, "learner": learner}
    traced = trace(apartment, given)
    trained = run.train(apartment, given, kernel="python", compare_exact=False)
    assert np.array_equal(traced.q, trained.training.q)
    assert traced.moves == trained.training.steps == len(traced.steps)
    assert len(traced.starts) == flags["episodes"]


@pytest.mark.parametrize("learner", LEARNERS)
def test_each_printed_term_gives_the_loops_new_value_bit_for_bit(learner):
    """old, reward, the bootstrapped value and alpha are the numbers the loop combined: the update
    recomputed from them is the loop's value exactly (a wrong term would not give the same bits)."""
    apartment = slippery_seven()
    report = trace(apartment, {"episodes": 20, "learner": learner, "epsilon": 0.4, "seed": 3})
    gamma = report.settings.gamma
    slipped = 0
    for step in report.steps:
        assert (1.0 - step.alpha) * step.old + step.alpha * (step.reward + gamma * step.ahead) == step.new
        target = apartment.rewards.target
        assert target[step.taken] != target[step.move] or not step.slipped or step.taken == step.move
        slipped += step.slipped
        if learner == "q":
            assert step.ahead == (max(step.ahead_values) if step.ahead_values else 0.0)
        if learner == "double-q":
            assert step.table in ("A", "B")
    assert slipped > 0


def test_the_greedy_and_explored_moves_follow_the_epsilon_draw():
    report = trace(SEVEN, {"episodes": 10, "epsilon": 0.5})
    kinds = {step.choice for step in report.steps}
    assert kinds == {"explore", "greedy"}
    for step in report.steps:
        assert step.draw is not None and (step.draw < 0.5) == (step.choice == "explore")


def test_moves_caps_the_steps_kept_not_the_training():
    full = trace(SEVEN, {"episodes": 5})
    capped = trace(SEVEN, {"episodes": 5}, moves=3)
    assert len(capped.steps) == 3 and capped.steps == full.steps[:3]
    assert capped.left_out == full.moves - 3
    assert np.array_equal(capped.q, full.q)


def test_the_articles_walk_replayed_once_and_twice():
    walk = ["hallway", "bedroom", "living room"]
    once = trace(FIVE, {"alpha": 1}, walk=walk)
    twice = trace(FIVE, {"alpha": 1}, walk=walk, repeat=2)
    first = once.steps[0]
    assert (first.old, first.new, first.ahead) == (0.0, 0.0, 0.0)  # Q(bedroom, ·) is still 0
    assert [s.new for s in once.steps] == [0.0, 1.0]
    assert twice.steps[2].new == 0.95 and twice.steps[2].ahead == 1.0
    assert [s.ended for s in twice.steps] == ["", "dust", "", "dust"]
    writer = Writer(twice)
    assert writer.update(twice.steps[2])[0] == (
        "Q(hallway, bedroom) = 1·(0 + 0.95·max[Q(bedroom, hallway), Q(bedroom, living room)])"
    )
    assert writer.update(twice.steps[2])[1].strip() == "= 1·(0 + 0.95·1) = 0.95"


def test_the_issue_example_at_alpha_0_8():
    report = trace(FIVE, {}, walk=["hallway", "bedroom", "living room"])
    lines = Writer(report).update(report.steps[0])
    assert lines[0] + " " + lines[1].strip() == (
        "Q(hallway, bedroom) = (1 − 0.8)·0 + 0.8·(0 + 0.95·max[Q(bedroom, hallway), Q(bedroom, living room)])"
        " = 0.8·(0 + 0.95·0) = 0"
    )


@pytest.mark.parametrize("learner", LEARNERS)
def test_a_walk_is_followed_by_every_learner_even_on_a_slippery_floor(learner):
    apartment = slippery_seven()
    walk = ["kitchen", "living room", "study", "children's room"]
    report = trace(apartment, {"learner": learner, "epsilon": 0.5}, walk=walk, repeat=3)
    rooms = apartment.rooms
    for step in report.steps:
        assert step.choice == "walk" and not step.slipped
    path = [rooms[step.room] for step in report.steps[:3]] + [rooms[apartment.rewards.target[report.steps[2].taken]]]
    assert path == walk
    assert report.steps[-1].new > 0


@pytest.mark.parametrize(
    ("walk", "message"),
    [
        (["hallway"], "at least two rooms"),
        (["hallway", "garage"], "unknown room 'garage'"),
        (["hallway", "kitchen"], "no door from hallway to kitchen; its doors lead to bathroom, bedroom, living room"),
        (["bedroom", "living room", "kitchen"], "the episode ends in living room after 1 move (it found dust)"),
    ],
)
def test_a_walk_that_cannot_be_made_is_a_usage_error(walk, message):
    with pytest.raises(UsageError, match=message.replace("(", r"\(").replace(")", r"\)")):
        trace(FIVE, {}, walk=walk)


def test_a_walk_needs_some_exploration():
    with pytest.raises(UsageError, match="needs --epsilon above 0"):
        trace(FIVE, {"epsilon": 0}, walk=["hallway", "bedroom"])


@pytest.mark.parametrize("k", [1, 2, 3, 7, 12, 1000, 2**31 - 1])
def test_forced_picks_land_on_their_index(k):
    for index in {0, 1 % k, k // 2, k - 1}:
        assert loop.pick(forced_pick(index, k), k) == index


def test_the_loop_says_which_move_it_chose_and_made():
    graph = ([0, 1, 2], [1, 0], [0.0, 1.0], [], 2)
    table = ([0.0, 0.0], [0.0, 0.0], [], [0], [0.0])
    state = loop.new_state()
    stream = [forced_pick(0, 2)] + [0] * 5
    plan = ([1.0], [1.0], 0.5, 10, loop.Q_LEARNING, [])
    assert loop.learn(graph, table, stream, state, plan) == 0 and state[loop.MOVE] == -1
    state[loop.POS] = 0
    assert loop.learn(graph, table, [0] * 6, state, plan) == 1
    assert (state[loop.MOVE], state[loop.TAKEN]) == (0, 0)


def test_json_is_a_list_of_step_objects():
    report = trace(FIVE, {"alpha": 1}, walk=["hallway", "bedroom", "living room"], repeat=2)
    steps = json.loads(json.dumps(trace_json(report)))
    assert [s["new"] for s in steps] == [0.0, 1.0, 0.95, 1.0]
    third = steps[2]
    assert third["room"] == "hallway" and third["move"] == "bedroom" and third["reward"] == 0.0
    assert third["terms"]["ahead"] == {"hallway": 0.0, "living room": 1.0} and third["terms"]["bootstrap"] == 1.0
    assert third["update"].endswith("= 0.95")


def test_long_max_lists_are_shortened():
    apartment = parse_apartment(
        "rooms: [hub, a, b, c, d, e, f]\ndoors: [[hub, a], [hub, b], [hub, c], [hub, d], [hub, e], [hub, f]]\n"
        "dusty: [f]\n"
    )
    report = trace(apartment, {}, walk=["a", "hub", "f"])
    assert "max over 6 doors of Q(hub, ·)" in Writer(report).update(report.steps[0])[0]


def test_values_are_short_and_signed_properly():
    assert value(0.857375) == "0.8574" and value(-1.0) == "−1" and value(0.0) == "0" and value(1.0) == "1"


@pytest.mark.parametrize("learner", LEARNERS)
def test_each_steps_value_is_the_reported_tables(learner):
    """The value a step shows for its move is the one the final table holds, when no later step changed it."""
    report = trace(slippery_seven(), {"episodes": 15, "learner": learner, "epsilon": 0.5})
    last = {}
    for step in report.steps:
        last[step.move] = step.value
    assert last and all(report.q[move] == value for move, value in last.items())


def test_the_first_episodes_of_a_longer_run_follow_its_schedules():
    flags = {"episodes": 40, "epsilon": 0.9, "epsilon_decay": "linear", "epsilon_min": 0.0, "alpha_decay": "linear"}
    whole = trace(SEVEN, flags)
    first = trace(SEVEN, flags, first=4)
    assert first.steps == whole.steps[: len(first.steps)] and len(first.starts) == 4
    assert first.steps[-1].episode == 4 and whole.steps[len(first.steps)].episode == 5
