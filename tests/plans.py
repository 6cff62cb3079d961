"""Test helpers: generated apartments as YAML text, and reward graphs from the article's matrices."""

from __future__ import annotations

from typing import Any

import numpy as np

from dusty_cli.errors import DustyError
from dusty_cli.model.rewards import NO_DOOR, Rewards
from dusty_cli.run.generate import building_plan, grid_plan, random_plan


def grid(width: int, height: int, **options: Any) -> str:
    """The apartment YAML of ``grid_plan``."""
    return grid_plan(width, height, **options).to_yaml()


def building(floors: int, rooms_per_floor: int, **options: Any) -> str:
    """The apartment YAML of ``building_plan``."""
    return building_plan(floors, rooms_per_floor, **options).to_yaml()


def random_floorplan(rooms: int, extra_doors: int = 0, **options: Any) -> str:
    """The apartment YAML of ``random_plan``."""
    return random_plan(rooms, extra_doors, **options).to_yaml()


def rewards_from_matrix(matrix: Any) -> Rewards:
    """Rewards from a square matrix in the article's convention: -1 for no move, else the move's reward (>= 0)."""
    matrix = np.asarray(matrix, dtype=np.float64)
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1]:
        raise DustyError(f"a reward matrix must be square, not of shape {matrix.shape}")
    if not np.all(np.isfinite(matrix)):
        raise DustyError("a reward matrix must hold finite numbers only")
    exists = matrix != NO_DOOR
    if np.any(matrix[exists] < 0):
        raise DustyError("a reward matrix holds -1 for no door and rewards of 0 or more elsewhere")
    source, target = np.nonzero(exists)
    return Rewards.from_edges(matrix.shape[0], source, target, matrix[exists])
