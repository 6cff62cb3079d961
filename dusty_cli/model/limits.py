"""The sizes an apartment may have, shared by the loader and the generators."""

MAX_ROOMS = 1_000_000
"""The most rooms an apartment may have (what ``dusty generate`` writes at most)."""

MAX_DOORS = 2_000_000
"""The most doors an apartment may have."""
