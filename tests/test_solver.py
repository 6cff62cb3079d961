import numpy as np
import pytest
from conftest import APARTMENTS, dense
from plans import rewards_from_matrix

from dusty_cli.learning.solver import compare, normalize, room_max, solve
from dusty_cli.learning.trainer import train
from dusty_cli.model.apartment import load_apartment
from dusty_cli.model.settings import Settings
from dusty_cli.text.render import verdict_text


@pytest.mark.parametrize("key", ["five_rooms", "seven_rooms"])
def test_solve_matches_the_exact_fixed_point_of_the_article_matrices(article, key):
    rewards = rewards_from_matrix(article[key]["R"])
    solution = solve(rewards, 0.95)
    assert solution.converged and solution.iterations > 1
    assert np.abs(dense(rewards, normalize(solution.q)) - article[key]["exact_normalized_Q"]).max() < 1e-6


def test_the_solution_is_a_fixed_point_of_the_rule(article):
    rewards = rewards_from_matrix(article["seven_rooms"]["R"])
    q = solve(rewards, 0.9).q
    assert np.allclose(q, rewards.reward + 0.9 * room_max(q, rewards.indptr)[rewards.target], rtol=0, atol=1e-10)


def test_non_convergence_is_reported():
    rewards = rewards_from_matrix([[-1, 1], [0, -1]])
    solution = solve(rewards, 0.99, max_iterations=5)
    assert not solution.converged and solution.iterations == 5


def test_room_max_handles_rooms_without_moves():
    rewards = rewards_from_matrix([[-1, 0, 1], [-1, -1, -1], [0, -1, -1]])
    assert room_max(np.array([3.0, 5.0, 2.0]), rewards.indptr).tolist() == [5.0, 0.0, 2.0]


def test_report_is_honest_after_three_episodes_and_after_the_default_run():
    apartment = load_apartment(APARTMENTS / "seven_rooms.yaml")
    exact = solve(apartment.rewards, 0.95).q
    early = compare(apartment.rewards, train(apartment.rewards, Settings(episodes=3)).q, exact, 3, apartment.dusty)
    assert early.optimal_rooms < early.reaching_rooms == 7
    assert verdict_text(early).startswith(f"greedy route optimal from {early.optimal_rooms} of 7 rooms")
    full = compare(apartment.rewards, train(apartment.rewards, Settings()).q, exact, 1000, apartment.dusty)
    assert full.optimal_rooms == 7 and full.max_error < 1e-3
    assert full.as_dict() == {
        "max_error": full.max_error,
        "optimal_rooms": 7,
        "rooms": 7,
        "cannot_reach": 0,
        "episodes_run": 1000,
    }


def test_a_room_never_updated_is_not_optimal_and_a_wrong_move_is_caught():
    rewards = rewards_from_matrix([[-1, 0, 1], [0, -1, -1], [-1, -1, -1]])  # 0 -> 2 is the dust
    exact = solve(rewards, 0.9).q
    learned = np.zeros(rewards.n_moves)
    learned[0] = 1.0  # room 0 prefers room 1: wrong; room 1 never updated; room 2 has no move
    report = compare(rewards, learned, exact, 1)
    assert report.optimal == (False, False, False)
    learned[1] = 2.0  # now room 0 prefers the dust
    assert compare(rewards, learned, exact, 1).optimal == (True, False, False)


def test_rooms_that_cannot_reach_dust_are_counted_apart_and_dusty_rooms_are_never_wrong():
    from dusty_cli.model.apartment import parse_apartment

    apartment = parse_apartment("rooms: [a, b, c, d]\ndoors: [[a, b], [c, d]]\ndusty: [a]\n", source="x.yaml")
    exact = solve(apartment.rewards, 0.95).q
    nothing = compare(apartment.rewards, np.zeros_like(exact), exact, 0, apartment.dusty)
    assert nothing.reachable == (True, True, False, False) and nothing.optimal[0]
    assert (nothing.optimal_rooms, nothing.reaching_rooms, nothing.cannot_reach) == (1, 2, 2)
    assert verdict_text(nothing) == (
        "greedy route optimal from 1 of 2 rooms that can reach dust; 2 cannot; largest error 1.0000"
    )


def test_a_route_one_move_longer_is_not_optimal_even_when_it_is_only_1e3_worse():
    # Room 0 reaches the dust in 2 directly or through room 1. With gamma 0.999 the detour's normalized
    # value is only 1 - gamma = 1e-3 below the direct move's: far above OPTIMAL_TOLERANCE, so it is wrong.
    rewards = rewards_from_matrix([[-1, 0, 1], [0, -1, 1], [0, 0, -1]])
    exact = solve(rewards, 0.999).q
    direct, detour = rewards.indptr[0] + 1, rewards.indptr[0]  # moves 0 -> 2 and 0 -> 1
    gap = normalize(exact)[direct] - normalize(exact)[detour]
    assert 0.9e-3 < gap < 1.1e-3
    learned = np.zeros(rewards.n_moves)
    learned[detour], learned[direct] = 2.0, 1.0  # room 0 takes the detour
    learned[rewards.indptr[1] + 1] = 1.0  # room 1 goes straight to the dust: right
    learned[rewards.indptr[2]] = 1.0  # room 2 goes to 0, as good as going to 1 (an exact tie)
    assert compare(rewards, learned, exact, 1).optimal == (False, True, True)


@pytest.mark.parametrize(("gamma", "decimals"), [(0.95, 10), (0.999, 9), (0.5, 12), (0.0, 12), (0.99, 10)])
def test_exact_decimals_are_what_the_stopping_rule_guarantees(gamma, decimals):
    from dusty_cli.learning.solver import TOLERANCE, exact_decimals

    assert exact_decimals(gamma) == decimals
    assert 10.0 ** -exact_decimals(gamma) >= TOLERANCE * max(1.0, gamma / (1 - gamma))


@pytest.mark.parametrize("gamma", ["0.95", "0.9", "0.999"])
def test_solve_json_reads_as_the_closed_form_powers_of_gamma(runner, workdir, gamma):
    import json

    from dusty_cli.cli import app
    from dusty_cli.learning.solver import exact_decimals

    result = runner.invoke(app, ["solve", str(APARTMENTS / "five_rooms.yaml"), "--json", "--gamma", gamma])
    assert result.exit_code == 0, result.output
    q = json.loads(result.stdout)["q"]
    g = float(gamma)
    decimals = exact_decimals(g)
    # the five rooms: one move from dust is 1, two moves gamma, three gamma squared (normalized by max Q = 1)
    assert q["hallway"] == {"bathroom": round(g * g, decimals), "bedroom": round(g, decimals), "living room": 1.0}
    assert q["bathroom"] == {"hallway": round(g, decimals)}
    assert f'"bathroom": {round(g * g, decimals)!r}' in result.stdout
    assert all(value == round(value, decimals) for moves in q.values() for value in moves.values())
