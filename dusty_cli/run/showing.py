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


def show(apartment: Apartment | str | Path) -> ShowReport:
    """Check an apartment file as ``train`` would, the training section's combination included."""
    checked = apartment_of(apartment)
    return ShowReport(checked, settings_for(checked))
