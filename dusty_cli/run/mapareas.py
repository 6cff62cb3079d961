"""The floor area of each room of an apartment imported from a map, for ``dusty show``."""

from __future__ import annotations

from dusty_cli.errors import DustyError
from dusty_cli.maps.plan import matching, plan_of
from dusty_cli.model.apartment import Apartment


def room_areas(apartment: Apartment) -> tuple[tuple[float, ...] | None, str | None]:
    """Each room's area in m², in room order, from the apartment's map; or None and why it cannot be read."""
    if apartment.map is None:
        return None, None
    try:
        plan = plan_of(apartment.map)
        match = matching(plan, apartment.rooms, apartment.positions, apartment.source)
    except DustyError as error:
        return None, str(error)
    areas = plan.areas
    return tuple(float(areas[index]) for index in match), None
