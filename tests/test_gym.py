"""The Gymnasium environment: Gymnasium's own checker, the article's R as dynamics, and dusty's exact table."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from conftest import APARTMENTS  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from test_api import readme_python_blocks, run_doctest  # noqa: E402

import dusty_cli  # noqa: E402
from dusty_cli.errors import UsageError  # noqa: E402
from dusty_cli.gym import ENV_ID, ApartmentEnv  # noqa: E402

SEVEN = str(APARTMENTS / "seven_rooms.yaml")
KITCHEN, LIVING, CHILDREN, STUDY = 3, 4, 5, 6


def make(apartment=SEVEN, **kwargs):
    return gymnasium.make(f"dusty_cli.gym:{ENV_ID}", apartment=apartment, **kwargs)


def write(tmp_path, text: str) -> str:
    path = tmp_path / "flat.yaml"
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_check_env_passes_without_a_warning():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = make()
        check_env(env.unwrapped)  # every declared render mode, through the spec
        env.reset(seed=0)
        env.step(env.action_space.sample())  # the passive checker of make's wrappers, too
    assert [str(w.message) for w in caught] == []


def test_spaces_are_the_rooms():
    env = ApartmentEnv(dusty_cli.load(SEVEN))
    assert env.observation_space == gymnasium.spaces.Discrete(7)
    assert env.action_space == gymnasium.spaces.Discrete(7)


def test_moves_earn_what_r_says():
    env = ApartmentEnv(SEVEN)
    env.reset(seed=0, options={"start": "kitchen"})
    assert env.step(LIVING)[:4] == (LIVING, 0.0, False, False)
    assert env.step(CHILDREN)[:4] == (LIVING, -1.0, False, False)  # no door: the robot stays
    assert env.step(STUDY)[:4] == (STUDY, 0.0, False, False)
    assert env.step(CHILDREN)[:4] == (CHILDREN, 1.0, True, False)
    with pytest.warns(UserWarning, match="already returned terminated = True"):
        assert env.step(CHILDREN)[:4] == (CHILDREN, -1.0, False, False)  # no stay: true in this file


def test_with_stay_the_robot_may_stay_in_a_dusty_room(tmp_path):
    env = ApartmentEnv(write(tmp_path, "rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\nstay: true\n"))
    _, info = env.reset(seed=0, options={"start": "b"})
    assert info["action_mask"].tolist() == [1, 1]
    assert env.step(1)[:3] == (1, 1.0, True)
    env.reset(options={"start": "b"})
    assert env.step(0)[:3] == (0, 0.0, False)
    assert env.step(0)[:3] == (0, -1.0, False)


def test_the_action_mask_marks_the_doors_and_is_a_new_array_each_time():
    env = ApartmentEnv(SEVEN)
    _, first = env.reset(seed=0, options={"start": "living room"})
    assert first["action_mask"].dtype == np.int8
    assert first["action_mask"].tolist() == [1, 0, 1, 1, 0, 0, 1]
    first["action_mask"][:] = 0
    _, _, _, _, second = env.step(KITCHEN)
    _, _, _, _, third = env.step(KITCHEN)  # no door from the kitchen to itself: same room, same mask
    assert second["action_mask"].tolist() == third["action_mask"].tolist() == [0, 0, 0, 0, 1, 0, 0]
    assert second["action_mask"] is not third["action_mask"] and third["room"] == "kitchen"


def test_masked_sampling_only_moves_through_doors():
    env = ApartmentEnv(SEVEN)
    env.action_space.seed(0)
    room, info = env.reset(seed=0)
    for _ in range(300):
        after, reward, terminated, _, info = env.step(env.action_space.sample(info["action_mask"]))
        assert reward >= 0 and after != room
        room = after
        if terminated:
            room, info = env.reset()


def test_p_is_the_article_r_in_toy_text_form():
    env = ApartmentEnv(SEVEN)
    r = env.apartment.rewards.dense()
    for room in range(7):
        for action in range(7):
            door = r[room, action] >= 0
            expected = (1.0, action if door else room, float(r[room, action]), bool(r[room, action] == 1))
            assert env.P[room][action] == [expected]
            env.reset(options={"start": room})
            assert env.step(action)[:3] == expected[1:]


def planned(env) -> dict[str, dict[str, float]]:
    """Value iteration on ``env.P`` with the trainer's rule (see dusty_cli.learning.solver), normalized like ``Result.q``."""
    n = len(env.rooms)
    q = np.zeros((n, n))
    for _ in range(1000):
        q = np.array(
            [[sum(p * (r + 0.95 * q[s].max()) for p, s, r, _ in env.P[room][a]) for a in range(n)] for room in range(n)]
        )
    return {
        env.rooms[s]: {env.rooms[a]: q[s, a] / q.max() for a in np.flatnonzero(env.action_mask(s))} for s in range(n)
    }


@pytest.mark.parametrize("slip", [None, "0.3", "{living room: 0.5, study: 0.2}"])
def test_planning_on_p_gives_dustys_exact_table(tmp_path, slip):
    apartment = dusty_cli.load(SEVEN) if slip is None else slippery(tmp_path, slip)
    exact = dusty_cli.solve(apartment).q
    found = planned(ApartmentEnv(apartment))
    assert found.keys() == exact.keys()
    for room, row in exact.items():
        assert found[room] == pytest.approx(row, abs=1e-9)


def test_the_time_limit_is_the_apartments_max_steps_unless_make_is_given_one(tmp_path):
    flat = write(tmp_path, "rooms: [a, b, c]\ndoors: [[a, b]]\ndusty: [b]\ntraining: {max_steps: 4}\n")
    assert make().spec.max_episode_steps == 100
    for env, steps in ((make(flat), 4), (make(flat, max_episode_steps=2), 2), (make(flat, max_episode_steps=9), 9)):
        env.reset(seed=0, options={"start": "c"})  # a room without doors: nothing ends the episode but time
        truncated = [env.step(0)[3] for _ in range(steps)]
        assert truncated == [False] * (steps - 1) + [True]
        assert env.spec.max_episode_steps == steps
        assert gymnasium.make(env.spec).spec.max_episode_steps == steps  # the spec makes the same environment


def test_reset_starts_in_a_seeded_uniformly_random_room_or_the_one_asked_for():
    env = ApartmentEnv(SEVEN)
    starts = [int(env.reset(seed=seed)[0]) for seed in range(300)]
    assert starts == [int(env.reset(seed=seed)[0]) for seed in range(300)]
    assert sorted(set(starts)) == list(range(7)) and max(np.bincount(starts)) < 70
    assert env.reset(options={"start": "LIVING-ROOM"})[0] == LIVING
    assert env.reset(options={"start": np.int64(2)})[1]["room"] == "bedroom"


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda env: env.reset(options={"start": "attic"}),
            "unknown room 'attic'; the rooms are 'hallway', 'bathroom', 'bedroom', 'kitchen', 'living room', "
            "'children's room', 'study'",
        ),
        (
            lambda env: env.reset(options={"start": 7}),
            "the start room must be a room's name or an index from 0 to 6, not 7",
        ),
        (
            lambda env: env.reset(options={"from": 1}),
            "unknown reset option 'from'; the only option is 'start' (a room)",
        ),
        (
            lambda env: env.reset(options="start"),
            "reset's options must be a dict such as {'start': 'kitchen'}, not 'start'",
        ),
        (lambda env: env.reset(seed="x"), "reset's seed must be a whole number of at least 0, or None, not 'x'"),
        (lambda env: env.outcomes(0, 99), "the action must be a room index from 0 to 6, not 99"),
        (lambda env: env.outcomes(99, 0), "the room must be a room index from 0 to 6, not 99"),
        (lambda env: env.action_mask(99), "the room must be a room index from 0 to 6, not 99"),
        (lambda env: env.action_mask(np.int64(-1)), "the room must be a room index from 0 to 6, not -1"),
        (lambda env: (env.reset(), env.step(-1)), "the action must be a room index from 0 to 6, not -1"),
        (lambda env: (env.reset(), env.step(np.int64(7))), "the action must be a room index from 0 to 6, not 7"),
        (lambda env: (env.reset(), env.step("study")), "the action must be a room index from 0 to 6, not 'study'"),
        (
            lambda env: ApartmentEnv(SEVEN, render_mode="human"),
            "unknown render mode 'human'; use one of 'ansi', 'rgb_array' or None",
        ),
    ],
)
def test_bad_calls_are_refused_in_one_line(call, message):
    with pytest.raises(UsageError) as caught:
        call(ApartmentEnv(SEVEN))
    assert str(caught.value) == message


def test_ansi_says_where_the_robot_is_and_where_it_can_go():
    env = make(render_mode="ansi")
    env.reset(seed=0, options={"start": "kitchen"})
    env.step(LIVING)
    assert env.render() == (
        "Seven-room test apartment: the robot is in the living room, after 1 move\n"
        "last move: came from the kitchen, reward 0\n"
        "doors to: hallway, bedroom, kitchen, study\n"
        "dust in: children's room\n"
    )
    env.step(CHILDREN)
    assert env.render().splitlines()[:2] == [
        "Seven-room test apartment: the robot is in the living room, after 2 moves",
        "last move: stayed (no door there), reward -1",
    ]


def amber_inside(frame, box) -> bool:
    """Is the robot's amber fill there, and only inside ``box`` (a drawn room)?"""
    ys, xs = np.nonzero(np.all(frame == (0xFF, 0xB3, 0x00), axis=2))
    return (
        len(xs) > 100
        and box.x - 1 <= xs.min()
        and xs.max() <= box.x + box.width + 1
        and box.y - 1 <= ys.min()
        and ys.max() <= box.y + box.height + 1
    )


def test_rgb_array_is_the_drawing_with_the_robots_room_filled_the_same_way_every_time():
    pytest.importorskip("matplotlib")
    from dusty_cli.run.scene import build_scene

    scene = build_scene(dusty_cli.load(SEVEN), dusty_cli.solve(SEVEN).policy, "the exact solution")
    env = make(render_mode="rgb_array")
    env.reset(seed=0, options={"start": "kitchen"})
    kitchen = env.render()
    assert kitchen.dtype == np.uint8 and kitchen.shape == (scene.height, scene.width, 3)
    assert amber_inside(kitchen, scene.rooms[KITCHEN])
    shown = kitchen.copy()
    kitchen[:] = 0  # a frame is the caller's to change
    env.step(LIVING)
    living = env.render()
    assert amber_inside(living, scene.rooms[LIVING])
    env.step(KITCHEN)
    assert np.array_equal(env.render(), shown)
    again = make(render_mode="rgb_array")
    again.reset(seed=5, options={"start": "living room"})
    assert np.array_equal(again.render(), living)


def test_the_readmes_tabular_agent_learns_what_solve_says_on_its_own(monkeypatch):
    run_doctest(readme_python_blocks()[1], monkeypatch)  # the block alone: it imports and loads what it uses


def slippery(tmp_path, slip: str):
    """The seven-room apartment with ``slip: <slip>`` in its file."""
    text = (
        (APARTMENTS / "seven_rooms.yaml")
        .read_text(encoding="utf-8")
        .replace("stay: false\n", f"stay: false\nslip: {slip}\n")
    )
    assert f"slip: {slip}" in text
    return dusty_cli.load(write(tmp_path, text))


def test_a_slippery_floor_lists_every_outcome_in_p(tmp_path):
    env = ApartmentEnv(slippery(tmp_path, "{living room: 0.3}"))
    assert env.P[KITCHEN][LIVING] == [(1.0, LIVING, 0.0, False)]  # the kitchen's floor does not slip
    to_kitchen = env.P[LIVING][KITCHEN]
    assert to_kitchen[0] == (pytest.approx(0.7 + 0.3 / 4), KITCHEN, 0.0, False)
    assert [outcome[1:] for outcome in to_kitchen[1:]] == [(0, 0.0, False), (2, 0.0, False), (STUDY, 0.0, False)]
    to_nowhere = env.P[LIVING][CHILDREN]  # no door: the robot stays unless the floor slips
    assert to_nowhere[0] == (pytest.approx(0.7), LIVING, -1.0, False) and len(to_nowhere) == 5
    for room in range(7):
        for action in range(7):
            assert sum(outcome[0] for outcome in env.P[room][action]) == pytest.approx(1.0)


def test_a_slippery_step_draws_outcomes_as_often_as_p_says(tmp_path):
    env = ApartmentEnv(slippery(tmp_path, "0.4"))
    env.reset(seed=3)
    counts: dict[int, int] = {}
    for _ in range(4000):
        env.reset(options={"start": "living room"})
        after = int(env.step(KITCHEN)[0])
        counts[after] = counts.get(after, 0) + 1
    expected = {int(s): p for p, s, _, _ in env.P[LIVING][KITCHEN]}
    assert counts.keys() == expected.keys()
    for room, p in expected.items():
        assert counts[room] / 4000 == pytest.approx(p, abs=0.03)
    again = ApartmentEnv(env.apartment)
    again.reset(seed=3)
    assert [int(again.step(KITCHEN)[0]) for _ in range(50)] != [KITCHEN] * 50


def test_a_slippery_env_passes_check_env_too(tmp_path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(make(slippery(tmp_path, "0.25")).unwrapped)  # an Apartment, not a path, through make
    assert [str(w.message) for w in caught] == []


def test_rgb_array_without_matplotlib_says_what_to_install(monkeypatch):
    from dusty_cli.drawing import png

    def missing() -> None:
        raise png.MissingExtra("no matplotlib")

    monkeypatch.setattr(png, "require", missing)
    env = ApartmentEnv(SEVEN, render_mode="rgb_array")
    env.reset(seed=0)
    with pytest.raises(gymnasium.error.DependencyNotInstalled) as caught:
        env.render()
    assert str(caught.value) == (
        "rgb_array frames are the PNG drawing, which needs matplotlib; install it with pip install 'dusty[gym]'"
    )


def test_a_step_after_the_episode_ended_warns_once_as_gymnasiums_own_environments_do(tmp_path):
    env = make()
    env.reset(seed=0, options={"start": "study"})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert env.step(CHILDREN)[2] is True
        assert caught == []
        env.step(STUDY)
        env.step(CHILDREN)
    assert [str(w.message).count("already returned terminated = True") for w in caught] == [1]
    flat = write(tmp_path, "rooms: [a, b, c]\ndoors: [[a, b]]\ndusty: [b]\n")
    env = make(flat, max_episode_steps=2)
    for _ in range(2):  # each episode warns again
        env.reset(options={"start": "c"})
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            assert [env.step(0)[3] for _ in range(2)] == [False, True]
            assert caught == []
            env.step(0)
            env.step(0)
        assert [str(w.message).count("already returned truncated = True") for w in caught] == [1]


@pytest.mark.parametrize("made", ["by id", "from its own spec"])
def test_a_first_reset_that_raises_leaves_the_made_environment_usable(made):
    env = make() if made == "by id" else gymnasium.make(make().spec)
    with pytest.raises(UsageError):
        env.reset(options={"start": "attic"})
    with pytest.raises(UsageError):
        env.reset(options="start")
    fresh = make()
    for made in (env, fresh):
        made.action_space.seed(1)
    runs = []
    for made in (env, fresh):
        room, info = made.reset(seed=4)
        steps = [int(room)]
        for _ in range(20):
            room, _, terminated, truncated, info = made.step(made.action_space.sample(info["action_mask"]))
            steps.append(int(room))
            if terminated or truncated:
                room, info = made.reset()
        runs.append(steps)
    assert runs[0] == runs[1]


def old_step(env, room: int, action: int) -> tuple[int, float, bool]:
    """The slip rule as step wrote it before ``P``'s model was its one home: the reference for same seed, same run."""
    r = env.apartment.rewards.dense()
    moves = np.flatnonzero(r[room] >= 0)
    after, reward = (action, float(r[room, action])) if r[room, action] >= 0 else (room, -1.0)
    p = env.apartment.slip if isinstance(env.apartment.slip, float) else env.apartment.slip[room]
    if p > 0.0 and env.np_random.random() < p and len(moves):
        after = int(moves[int(env.np_random.integers(len(moves)))])
        reward = float(r[room, after])
    return after, reward, reward >= 1.0


@pytest.mark.parametrize("slip", ["0.4", "{living room: 0.5, study: 0.2}"])
def test_a_seeded_slippery_run_is_the_one_it_was(tmp_path, slip):
    apartment = slippery(tmp_path, slip)
    for seed in range(5):
        env, reference = ApartmentEnv(apartment), ApartmentEnv(apartment)
        env.reset(seed=seed, options={"start": "kitchen"})
        reference.reset(seed=seed, options={"start": "kitchen"})
        room, moves = KITCHEN, np.random.default_rng(seed).integers(7, size=200)
        for action in moves:
            expected = old_step(reference, room, int(action))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # steps after the dust was found go on
                assert env.step(int(action))[:3] == expected
            room = expected[0]
