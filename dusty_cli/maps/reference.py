"""The ``map:`` key of an apartment file: which map the apartment was imported from, and how.

Light on purpose (no numpy, no scipy): the apartment loader keeps one of these, and only drawing and
``dusty show`` read the map itself.
"""

from __future__ import annotations

from dataclasses import dataclass

MAP_KEYS = ("file", "mode", "door_width", "cells", "resolution")
MAP_MODES = ("rooms", "cells")


@dataclass(frozen=True)
class MapReference:
    """``map: {file: PATH, mode: rooms|cells, door_width: M, cells: SIZE, resolution: M}``; ``map: PATH`` is
    ``{file: PATH}`` with the defaults (rooms mode, door width 0.6 m)."""

    file: str
    """The map's path as written (relative to the apartment file)."""
    path: str
    """The map's path from the current directory (``file`` joined to the apartment file's folder)."""
    mode: str = "rooms"
    door_width: float = 0.6
    cells: float | None = None
    resolution: float | None = None
