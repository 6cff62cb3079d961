"""The exact fixed points on slippery floors and of epsilon-greedy policies, against hand-computed values
and an independent plain implementation (dense, one value at a time)."""

import numpy as np
import pytest
from conftest import dense, grid_rewards
from plans import rewards_from_matrix

from dusty_cli.learning.solver import reference, solve
from dusty_cli.model.apartment import parse_apartment
from dusty_cli.model.settings import Settings

# Rooms a and b, a door between them, dust in b and stay: true. Moves a->b (1), b->a (0), b->b (1).
TWO_ROOMS = "rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\nstay: true\n"


def test_two_rooms_with_slip_by_hand():
    # gamma 1/2, slip 1/2 in both rooms (a has one door, so it cannot slip anywhere else). With
    # x = V(b) = Q(b, b) and c = 1 - p (1 - gamma) / 2 = 7/8: x = c / (1 - gamma c) = 14/9, then
    # Q(a, b) = 1 + x / 2 = 16/9 and Q(b, a) = (1 - p) gamma Q(a, b) + p mean(Q's targets) = 4/9 + 6/9.
    apartment = parse_apartment(TWO_ROOMS + "slip: 0.5\n")
    solution = solve(apartment.rewards, 0.5, slip=apartment.slip)
    table = dense(apartment.rewards, solution.q)
    assert solution.converged
    assert np.allclose([table[0, 1], table[1, 0], table[1, 1]], [16 / 9, 10 / 9, 14 / 9], rtol=0, atol=1e-10)


def test_two_rooms_epsilon_greedy_by_hand():
    # gamma 1/2, epsilon 1/2, no slip: V(b) = max / 2 + mean / 2 over Q(b, a) = (1 + V(b) / 2) / 2 and
    # Q(b, b) = 1 + V(b) / 2, so V(b) = 7/8 + 7/16 V(b) = 14/9: Q(a, b) = Q(b, b) = 16/9, Q(b, a) = 8/9.
    rewards = parse_apartment(TWO_ROOMS).rewards
    table = dense(rewards, solve(rewards, 0.5, epsilon=0.5).q)
    assert np.allclose([table[0, 1], table[1, 0], table[1, 1]], [16 / 9, 8 / 9, 16 / 9], rtol=0, atol=1e-10)


def plain_fixed_point(rewards, gamma, slip, epsilon):
    """The module doc's equations iterated plainly, room by room and door by door, to 1e-13."""
    n = rewards.n_rooms
    R = rewards.dense()
    doors = [[b for b in range(n) if R[s, b] != -1] for s in range(n)]
    Q = {(s, a): 0.0 for s in range(n) for a in doors[s]}
    for _ in range(10_000):

        def value(room):
            if not doors[room]:
                return 0.0
            values = [Q[room, b] for b in doors[room]]
            return (1 - epsilon) * max(values) + epsilon * sum(values) / len(values)

        V = [value(room) for room in range(n)]
        new = {}
        for s in range(n):
            for a in doors[s]:
                mean = sum(R[s, b] + gamma * V[b] for b in doors[s]) / len(doors[s])
                new[s, a] = (1 - slip[s]) * (R[s, a] + gamma * V[a]) + slip[s] * mean
        change = max(abs(new[k] - Q[k]) for k in Q)
        Q = new
        if change < 1e-13:
            break
    table = np.zeros((n, n))
    for (s, a), v in Q.items():
        table[s, a] = v
    return table


@pytest.mark.parametrize("epsilon", [0.0, 0.3, 1.0])
@pytest.mark.parametrize("case", ["grid", "article", "stay"])
def test_the_fixed_points_match_an_independent_plain_implementation(article, case, epsilon):
    if case == "grid":
        rewards = grid_rewards(3, 3, dusty=8)
    elif case == "article":
        rewards = rewards_from_matrix(article["five_rooms"]["R"])
    else:
        rewards = parse_apartment(
            "rooms: [a, b, c, d]\ndoors: [[a, b], [b, c], [c, d], [a, c]]\ndusty: [d]\nstay: true\n"
        ).rewards
    slip = tuple(0.1 * (room % 4) for room in range(rewards.n_rooms))
    for gamma in (0.5, 0.95):
        expected = plain_fixed_point(rewards, gamma, slip, epsilon)
        solution = solve(rewards, gamma, slip=slip, epsilon=epsilon)
        assert solution.converged
        assert np.allclose(dense(rewards, solution.q), expected, rtol=0, atol=1e-9)


def test_no_slip_and_no_epsilon_is_the_deterministic_solution_bit_for_bit():
    rewards = grid_rewards(20, 20, dusty=7)  # big enough for the padded sweeps
    plain = solve(rewards, 0.9)
    for slip in (None, 0.0, (0.0,) * rewards.n_rooms):
        again = solve(rewards, 0.9, slip=slip)
        assert np.array_equal(again.q, plain.q) and again.iterations == plain.iterations


def test_slip_lowers_the_values_where_a_wrong_door_costs():
    rewards = grid_rewards(4, 1, dusty=3)  # a corridor: slipping sends the robot back
    dry, wet = solve(rewards, 0.9).q, solve(rewards, 0.9, slip=0.4).q
    assert np.all(wet <= dry + 1e-12) and np.any(wet < dry - 1e-3)


def test_reference_names_the_table_each_learner_converges_to():
    rewards = grid_rewards(3, 2, dusty=5)
    q_star = solve(rewards, 0.95, slip=0.2).q
    for learner in ("q", "double-q"):
        solution, name = reference(rewards, Settings(learner=learner, epsilon=0.3), 0.2)
        assert name == "Q*" and np.array_equal(solution.q, q_star)
    solution, name = reference(rewards, Settings(learner="sarsa", epsilon=0.3), 0.2)
    assert name == "the epsilon-greedy fixed point (epsilon=0.3)"
    assert np.array_equal(solution.q, solve(rewards, 0.95, slip=0.2, epsilon=0.3).q)
    decaying = Settings(learner="expected-sarsa", epsilon_decay="linear", epsilon_min=0.05)
    assert reference(rewards, decaying)[1] == "the epsilon-greedy fixed point (epsilon=0.05)"
    to_zero = Settings(learner="sarsa", epsilon_decay="linear", epsilon_min=0.0)
    solution, name = reference(rewards, to_zero)
    assert name == "Q*" and np.array_equal(solution.q, solve(rewards, 0.95).q)
