"""``dusty show``'s work: check an apartment file as ``train`` would."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from dusty_cli.model.apartment import Apartment
from dusty_cli.model.settings import Settings
from dusty_cli.run.common import apartment_of, settings_for

# ----------------------------------------------------------------------------
# show


@dataclass(frozen=True)
class ShowReport:
    """What dusty understood of an apartment file, and the settings its training section resolves to."""

    apartment: Apartment
    settings: Settings
    areas: tuple[float, ...] | None = None
    """Each room's floor area in m², for an apartment imported from a map (its ``map:`` key)."""
    map_problem: str | None = None
    """Why the areas are missing when the map cannot be read."""


def show(apartment: Apartment | str | Path) -> ShowReport:
    """Check an apartment file as ``train`` would, the training section's combination included."""
    checked = apartment_of(apartment)
    if checked.map is None:
        return ShowReport(checked, settings_for(checked))
    from dusty_cli.run.mapareas import room_areas

    areas, problem = room_areas(checked)
    return ShowReport(checked, settings_for(checked), areas, problem)
