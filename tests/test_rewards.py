import numpy as np
import pytest
from plans import rewards_from_matrix

from dusty_cli.errors import DustyError
from dusty_cli.model.rewards import Rewards


def test_matrix_round_trip(article):
    for key in ("five_rooms", "seven_rooms"):
        matrix = np.array(article[key]["R"], dtype=float)
        rewards = rewards_from_matrix(matrix)
        assert np.array_equal(rewards.dense(), matrix)
        assert rewards.n_moves == int((matrix != -1).sum())


def test_moves_are_grouped_by_room_and_sorted_by_target():
    rewards = Rewards.from_edges(3, [2, 0, 0, 1], [0, 2, 1, 0], [1, 0, 1, 0])
    assert rewards.indptr.tolist() == [0, 2, 3, 4]
    assert rewards.target.tolist() == [1, 2, 0, 0]
    assert rewards.reward.tolist() == [1, 0, 0, 1]
    assert rewards.source().tolist() == [0, 0, 1, 2]
    assert rewards.moves(0) == slice(0, 2)


def test_arrays_are_read_only():
    rewards = rewards_from_matrix([[-1, 1], [0, -1]])
    with pytest.raises(ValueError):
        rewards.reward[0] = 5


@pytest.mark.parametrize(
    "matrix",
    [[[0, 1]], [[-1, -2], [0, -1]], [[np.nan, 0], [0, -1]], [1, 2]],
)
def test_bad_matrices_are_refused(matrix):
    with pytest.raises(DustyError):
        rewards_from_matrix(matrix)
