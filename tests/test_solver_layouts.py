"""The solver's two sweep layouts (per move on CSR, per room on a padded layout) give bit-identical solutions."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import APARTMENTS, grid_rewards
from plans import building, grid, random_floorplan, rewards_from_matrix

from dusty_cli.learning import solver
from dusty_cli.learning.solver import (  # private: the two layouts solve picks between, compared bit for bit
    MAX_ITERATIONS,
    TOLERANCE,
    _solve_csr,  # private: the per-move sweeps, the reference layout
    _solve_padded,  # private: the per-room sweeps solve uses from PADDED_MIN_MOVES on
    solve,
)
from dusty_cli.model.apartment import load_apartment, parse_apartment
from dusty_cli.model.rewards import Rewards


def reward_into(rewards: Rewards) -> np.ndarray:
    into = np.zeros(rewards.n_rooms + 1)
    into[rewards.target] = rewards.reward
    assert np.array_equal(into[rewards.target], rewards.reward), "not a reward per target room"
    return into


def both(rewards: Rewards, gamma: float, max_iterations: int = MAX_ITERATIONS):
    csr = _solve_csr(rewards, gamma, TOLERANCE, max_iterations)
    padded = _solve_padded(rewards, gamma, TOLERANCE, max_iterations, np.diff(rewards.indptr), reward_into(rewards))
    return csr, padded


def assert_identical(expected, got) -> None:
    assert got.iterations == expected.iterations
    assert got.converged == expected.converged
    assert got.q.dtype == expected.q.dtype and got.q.shape == expected.q.shape
    assert got.q.tobytes() == expected.q.tobytes()  # bit for bit, signed zeros included


def article_rule(n: int, doors, dusty: set[int], stay: bool) -> Rewards:
    matrix = np.full((n, n), -1)
    for a, b in doors:
        matrix[a, b] = int(b in dusty)
        matrix[b, a] = int(a in dusty)
    if stay:
        for d in dusty:
            matrix[d, d] = 1
    return rewards_from_matrix(matrix)


def plans() -> dict[str, Rewards]:
    found = {
        "five_rooms": load_apartment(APARTMENTS / "five_rooms.yaml").rewards,
        "seven_rooms": load_apartment(APARTMENTS / "seven_rooms.yaml").rewards,
        "one room, stay": rewards_from_matrix([[1]]),
        "grid 9 x 7, 3 dusty": parse_apartment(grid(9, 7, seed=4, dusty=3)).rewards,
        "grid 20 x 20": grid_rewards(20, 20, dusty=137),
        "building 4 x 9": parse_apartment(building(4, 9, seed=2, dusty=2)).rewards,
        "random 150 + 60": parse_apartment(random_floorplan(150, 60, seed=5)).rewards,
        "random 40, 1 dusty": parse_apartment(random_floorplan(40, 0, seed=8)).rewards,
    }
    rng = np.random.default_rng(3)
    for case in range(4):  # random door graphs: rooms without doors (the last one too), stay moves, several dusty
        n = 12 + 30 * case
        doors = [(a, b) for a in range(n - 1) for b in range(a + 1, n - 1) if a != case and rng.random() < 4 / n]
        dusty = {int(d) for d in rng.choice(n, size=1 + case, replace=False)}
        found[f"random doors {n}, stay {case % 2}"] = article_rule(n, doors, dusty, stay=bool(case % 2))
    for case in range(3):  # one-way moves: a room's predecessors are not its successors
        n = 30 + 40 * case
        matrix = np.full((n, n), -1)
        dusty = {int(d) for d in rng.choice(n, size=1 + case, replace=False)}
        for a in range(n):
            for b in rng.choice(n, size=int(rng.integers(0, 4)), replace=False):
                matrix[a, b] = int(b in dusty)
        found[f"one-way moves {n}"] = rewards_from_matrix(matrix)
    return found


PLANS = plans()


@pytest.mark.parametrize("gamma", [0.0, 0.5, 0.9, 0.95, 0.99])
@pytest.mark.parametrize("name", sorted(PLANS))
def test_padded_sweeps_equal_csr_sweeps_bit_for_bit(name, gamma):
    csr, padded = both(PLANS[name], gamma)
    assert csr.converged
    assert_identical(csr, padded)


def test_the_random_plans_have_rooms_without_doors_and_stay_moves():
    rewards = PLANS["random doors 72, stay 0"]
    assert np.any(np.diff(rewards.indptr) == 0) and np.diff(rewards.indptr)[-1] == 0
    stay = PLANS["random doors 102, stay 1"]
    assert np.any(stay.source() == stay.target)


@pytest.mark.parametrize("max_iterations", [1, 2, 7])
def test_an_unfinished_solution_is_the_same_in_both_layouts(max_iterations):
    csr, padded = both(PLANS["grid 20 x 20"], 0.95, max_iterations)
    assert not csr.converged and csr.iterations == max_iterations
    assert_identical(csr, padded)


@pytest.fixture
def compiled(monkeypatch):
    """The padded sweeps compiled by numba, at any size (they are compiled only for big plans otherwise)."""
    pytest.importorskip("numba")
    monkeypatch.setattr(solver, "COMPILED_MIN_MOVES", 0)


@pytest.mark.parametrize("gamma", [0.0, 0.5, 0.95, 0.99])
@pytest.mark.parametrize("name", sorted(PLANS))
def test_compiled_padded_sweeps_equal_csr_sweeps_bit_for_bit(compiled, name, gamma):
    if not solver.compiled_sweep(PLANS[name].n_moves):
        pytest.fail("the compiled sweep was not used")
    csr, padded = both(PLANS[name], gamma)
    assert_identical(csr, padded)


@pytest.mark.parametrize("max_iterations", [1, 2, 7, 30])
def test_an_unfinished_compiled_solution_is_the_same_too(compiled, max_iterations):
    rewards = grid_rewards(31, 17, dusty=31 * 8 + 3)
    csr, padded = both(rewards, 0.95, max_iterations)
    assert not csr.converged and csr.iterations == max_iterations
    assert_identical(csr, padded)


def refuse(*args):
    raise AssertionError("this layout should not have been used")


def test_solve_takes_the_padded_layout_for_a_big_even_plan(monkeypatch):
    rewards = PLANS["grid 20 x 20"]
    expected = _solve_csr(rewards, 0.95, TOLERANCE, MAX_ITERATIONS)
    monkeypatch.setattr(solver, "_solve_csr", refuse)
    assert_identical(expected, solve(rewards, 0.95))


def test_solve_keeps_csr_when_padding_would_cost_too_much(monkeypatch):
    # A star: one hub with a door to each of 300 rooms. Padding every room to 300 slots is ~150x the moves.
    n = 301
    rewards = article_rule(n, [(0, room) for room in range(1, n)], {7}, stay=False)
    assert rewards.n_moves >= solver.PADDED_MIN_MOVES
    expected = _solve_padded(rewards, 0.95, TOLERANCE, MAX_ITERATIONS, np.diff(rewards.indptr), reward_into(rewards))
    monkeypatch.setattr(solver, "_solve_padded", refuse)
    assert_identical(expected, solve(rewards, 0.95))


def test_solve_keeps_csr_when_rewards_differ_between_moves_into_one_room(monkeypatch):
    # Not an apartment (there a reward depends only on the room moved into), but any reward graph is solvable.
    rng = np.random.default_rng(11)
    n = 60
    matrix = np.where(rng.random((n, n)) < 0.2, rng.integers(0, 3, (n, n)), -1)
    rewards = rewards_from_matrix(matrix)
    assert rewards.n_moves >= solver.PADDED_MIN_MOVES
    monkeypatch.setattr(solver, "_solve_padded", refuse)
    assert solve(rewards, 0.9).converged


def test_small_plans_keep_csr(monkeypatch):
    monkeypatch.setattr(solver, "_solve_padded", refuse)
    assert solve(PLANS["seven_rooms"], 0.95).converged
