"""What every command's work shares: the apartment from a path, the settings of a run, seeds, progress."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from dusty_cli.model.apartment import Apartment, load_apartment
from dusty_cli.model.settings import Settings, resolve

ProgressFactory = Callable[[int], Callable[[int], None]]
"""Given the episodes a run will make at most, a callback told the episodes done after each check."""


def apartment_of(apartment: Apartment | str | Path) -> Apartment:
    """The apartment itself, or the one loaded from a path (with every check of the loader)."""
    return apartment if isinstance(apartment, Apartment) else load_apartment(apartment)


def settings_for(apartment: Apartment, flags: Mapping[str, Any] | None = None) -> Settings:
    """The settings of a run on ``apartment``: ``flags`` over its file's training section over the defaults."""
    return resolve(flags, apartment.training, apartment.training_places, apartment.source)


def spawned(seed: int, count: int) -> Iterator[np.random.SeedSequence]:
    """The streams ``SeedSequence(seed).spawn(count)`` gives, made one at a time (memory stays flat)."""
    for index in range(count):
        yield spawned_child(seed, index)


def spawned_child(seed: int, index: int) -> np.random.SeedSequence:
    """Stream ``index`` of ``SeedSequence(seed).spawn(count)``, for any count above ``index``, made alone.

    A spawned child depends only on the parent and its index, not on how many siblings were spawned.
    """
    parent = np.random.SeedSequence(seed)
    return np.random.SeedSequence(parent.entropy, spawn_key=(*parent.spawn_key, index), pool_size=parent.pool_size)
