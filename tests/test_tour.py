"""``clean: all``: the augmented graph, its exact tours against Held-Karp, and learned tours."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from dusty_cli.errors import ApartmentError
from dusty_cli.learning.solver import solve
from dusty_cli.learning.trainer import train
from dusty_cli.model.apartment import Apartment, parse_apartment
from dusty_cli.model.settings import Settings
from dusty_cli.model.tour import MAX_TOUR_DUSTY
from dusty_cli.run.generate import grid_plan, random_plan

GAMMA = 0.9


def bfs(n: int, doors: tuple[tuple[int, int], ...], start: int) -> list[int]:
    """Doors between ``start`` and every room (-1 where none leads), written here on purpose."""
    near: list[list[int]] = [[] for _ in range(n)]
    for a, b in doors:
        near[a].append(b)
        near[b].append(a)
    distance = [-1] * n
    distance[start] = 0
    queue = deque([start])
    while queue:
        room = queue.popleft()
        for other in near[room]:
            if distance[other] < 0:
                distance[other] = distance[room] + 1
                queue.append(other)
    return distance


def held_karp(apartment: Apartment, start: int) -> int:
    """The fewest moves from ``start`` that enter every dusty room (a dusty start counts as clean)."""
    n, dusty = len(apartment.rooms), list(apartment.dusty)
    k = len(dusty)
    from_start = bfs(n, apartment.doors, start)
    between = [bfs(n, apartment.doors, d) for d in dusty]
    first = [0 if start == d else from_start[d] for d in dusty]
    # best[mask][j]: fewest moves that clean the rooms of mask, ending in dusty[j] (j in mask).
    infinity = 10**9
    best = [[infinity] * k for _ in range(1 << k)]
    for j in range(k):
        best[1 << j][j] = first[j]
    for mask in range(1, 1 << k):
        for j in range(k):
            if best[mask][j] >= infinity or not mask >> j & 1:
                continue
            for i in range(k):
                if not mask >> i & 1:
                    step = between[j][dusty[i]]
                    grown = mask | 1 << i
                    best[grown][i] = min(best[grown][i], best[mask][j] + step)
    return min(best[(1 << k) - 1])


def tour_length(apartment: Apartment, q: np.ndarray, start: int) -> int | None:
    states, outcome = apartment.tour.walk(q, start)
    return len(states) - 1 if outcome == "clean" else None


def generated(seed: int, k: int) -> Apartment:
    text = random_plan(14, 6, seed=seed, dusty=k).to_yaml() + "clean: all\n"
    return parse_apartment(text, source="generated.yaml")


@pytest.mark.parametrize("k", range(2, 9))
def test_exact_tours_are_as_short_as_held_karp(k):
    for seed in range(3):
        apartment = generated(seed, k)
        solution = solve(apartment.tour.rewards, GAMMA)
        assert solution.converged
        for start in range(len(apartment.rooms)):
            assert tour_length(apartment, solution.q, start) == held_karp(apartment, start), (seed, start)


def test_exact_tours_on_a_grid_with_a_wall_of_rooms():
    plan = grid_plan(5, 4, seed=3, dusty=5)
    apartment = parse_apartment(plan.to_yaml() + "clean: all\n", source="grid.yaml")
    solution = solve(apartment.tour.rewards, GAMMA)
    lengths = [tour_length(apartment, solution.q, start) for start in range(20)]
    assert lengths == [held_karp(apartment, start) for start in range(20)]


@pytest.mark.parametrize("k", [2, 3, 5])
def test_learned_tours_until_converged_are_shortest(k):
    apartment = generated(11, k)
    tour = apartment.tour
    settings = Settings(alpha=0.8, gamma=GAMMA, episodes=200_000, max_steps=400, until_converged=True, seed=1)
    training = train(tour.rewards, settings, starts=len(apartment.rooms))
    assert training.stopped_early
    for start in range(len(apartment.rooms)):
        assert tour_length(apartment, training.q, start) == held_karp(apartment, start), start


def test_the_value_of_a_start_is_gamma_to_its_tour_length_minus_one():
    apartment = generated(4, 3)
    solution = solve(apartment.tour.rewards, GAMMA)
    indptr = apartment.tour.rewards.indptr
    for start in range(len(apartment.rooms)):
        moves = held_karp(apartment, start)
        lo, hi = int(indptr[start]), int(indptr[start + 1])
        value = solution.q[lo:hi].max() if hi > lo else 0.0
        assert value == pytest.approx(GAMMA ** (moves - 1) if moves else 0.0)


def test_one_dusty_room_ends_an_episode_that_starts_there():
    apartment = parse_apartment("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\nclean: all\n")
    tour = apartment.tour
    assert tour.rewards.moves(1) == slice(tour.rewards.indptr[1], tour.rewards.indptr[1])  # no move from b
    assert tour.walk(np.zeros(tour.rewards.n_moves), 1) == ((1,), "clean")
    assert tour.dirty(0) == (1,) and tour.dirty(1) == ()


def test_every_move_is_one_an_episode_can_make():
    apartment = generated(2, 4)
    rewards = apartment.tour.rewards
    seen = {*range(len(apartment.rooms))}
    frontier = list(seen)
    while frontier:
        state = frontier.pop()
        for following in rewards.target[rewards.moves(state)].tolist():
            if following not in seen:
                seen.add(following)
                frontier.append(following)
    has_moves = np.flatnonzero(np.diff(rewards.indptr) > 0)
    assert set(has_moves.tolist()) <= seen
    assert rewards.reward.sum() > 0 and set(np.unique(rewards.reward).tolist()) <= {0.0, 1.0}


def test_clean_all_with_stay_is_refused_at_its_place():
    with pytest.raises(ApartmentError, match=r"x.yaml:4:8: 'clean: all' and 'stay: true' do not go together"):
        parse_apartment("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\nclean: all\nstay: true\n", source="x.yaml")


def test_too_many_dusty_rooms_are_refused_with_the_size():
    many = MAX_TOUR_DUSTY + 1
    text = random_plan(20, 0, seed=0, dusty=many).to_yaml() + "clean: all\n"
    with pytest.raises(ApartmentError, match=rf"at most {MAX_TOUR_DUSTY} dusty rooms .* has {many} \(163,840 states"):
        parse_apartment(text, source="big.yaml")


def test_a_bad_clean_word_is_refused():
    with pytest.raises(ApartmentError, match=r"'clean' must be first or all, not 'every'"):
        parse_apartment("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\nclean: every\n", source="x.yaml")


def test_clean_first_is_the_plain_graph():
    text = "rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n"
    assert parse_apartment(text).clean == "first"
    assert parse_apartment(text + "clean: first\n").clean == "first"


@pytest.mark.parametrize("learner", ["q", "sarsa", "expected-sarsa", "double-q"])
def test_every_learner_trains_tours_alike_in_both_kernels_with_slip(learner):
    pytest.importorskip("numba")
    from dusty_cli.model.tour import task_of

    text = random_plan(9, 3, seed=5, dusty=3).to_yaml() + "clean: all\nslip: 0.2\n"
    task = task_of(parse_apartment(text, source="slippery.yaml"))
    settings = Settings(episodes=300, max_steps=60, seed=3, learner=learner)
    python = train(task.rewards, settings, slip=task.slip, starts=task.starts, kernel="python")
    compiled = train(task.rewards, settings, slip=task.slip, starts=task.starts, kernel="compiled")
    assert python.steps == compiled.steps and np.array_equal(python.q, compiled.q)
    assert python.q.any()


def test_episodes_start_only_in_the_start_states():
    from dusty_cli.run.trace import trace

    apartment = generated(7, 3)
    traced = trace(apartment, {"episodes": 200, "max_steps": 5}, moves=0)
    assert len(traced.starts) == 200 and set(traced.starts) == set(range(len(apartment.rooms)))


def test_too_many_moves_are_refused_with_the_size_in_the_file_and_by_the_flag():
    from dusty_cli.errors import UsageError
    from dusty_cli.model.tour import MAX_TOUR_MOVES, with_clean

    text = random_plan(1001, 0, seed=0, dusty=12).to_yaml()  # 1,000 doors: 2,000 moves, 2**12 times
    why = rf"'clean: all' with 12 dusty rooms would take 8,192,000 moves, more than {MAX_TOUR_MOVES:,}"
    with pytest.raises(ApartmentError, match=why):
        parse_apartment(text + "clean: all\n", source="big.yaml")
    with pytest.raises(UsageError, match=rf"^--clean all: big.yaml: {why}"):
        with_clean(parse_apartment(text, source="big.yaml"), "all")
