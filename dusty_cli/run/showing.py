"""``dusty show``'s work: check an apartment file as ``train`` would, and gather what the output shows."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from dusty_cli.model.apartment import Apartment
from dusty_cli.model.settings import Settings
from dusty_cli.run.common import apartment_of, settings_for
from dusty_cli.run.limits import MAX_MATRIX_ROOMS


@dataclass(frozen=True)
class ShowReport:
    """What dusty understood of an apartment file, and the settings its training section resolves to.

    ``doors`` and ``matrix`` are computed from the apartment when the report is made.
    """

    apartment: Apartment
    settings: Settings
    areas: tuple[float, ...] | None = None
    """Each room's floor area in m², for an apartment imported from a map (its ``map:`` key)."""
    map_problem: str | None = None
    """Why the areas are missing when the map cannot be read."""
    doors: tuple[tuple[int, ...], ...] = field(init=False)
    """Each room's doors, as the rooms they lead into, in room order (stay moves left out)."""
    matrix: tuple[tuple[int, ...], ...] | None = field(init=False)
    """The reward matrix R (-1 no door, 0 a clean room, 1 dust), up to ``MAX_MATRIX_ROOMS`` rooms; else None."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "doors", doors_of(self.apartment))
        small = len(self.apartment.rooms) <= MAX_MATRIX_ROOMS
        matrix = self.apartment.rewards.dense().astype(int).tolist() if small else None
        object.__setattr__(self, "matrix", tuple(map(tuple, matrix)) if matrix is not None else None)


def doors_of(apartment: Apartment) -> tuple[tuple[int, ...], ...]:
    """Each room's doors, as room indices in room order (read from the compiled moves: linear time)."""
    rewards = apartment.rewards
    indptr, target = rewards.indptr.tolist(), rewards.target.tolist()
    return tuple(tuple(t for t in target[indptr[r] : indptr[r + 1]] if t != r) for r in range(len(apartment.rooms)))


def show(apartment: Apartment | str | Path) -> ShowReport:
    """Check an apartment file as ``train`` would, the training section's combination included."""
    checked = apartment_of(apartment)
    if checked.map is None:
        return ShowReport(checked, settings_for(checked))
    from dusty_cli.run.mapareas import room_areas

    areas, problem = room_areas(checked)
    return ShowReport(checked, settings_for(checked), areas, problem)
