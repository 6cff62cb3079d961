"""The commented apartment file ``dusty init`` writes: a small, valid start to edit."""

from __future__ import annotations

import os
from pathlib import Path

SCHEMA = Path(__file__).resolve().parent.parent.parent / "schema" / "apartment.schema.json"

BODY = """\
# An apartment for the Dusty3000: rooms, the doors between them, and where the dust is.
# Check it with 'dusty show {name}', train with 'dusty train {name}'.
name: My apartment

# Every room, once. Names are matched loosely elsewhere: case, spaces, '-' and '_' don't matter.
rooms: [hallway, kitchen, living room, bedroom, bathroom]

# Each door joins two rooms and goes both ways.
doors:
  - [hallway, kitchen]
  - [hallway, living room]
  - [hallway, bathroom]
  - [living room, bedroom]

# Entering a dusty room earns reward 1; a list of one or more rooms.
dusty: [bedroom]

# With stay: true the robot may also stay in a dusty room (reward 1).
stay: false

# Optional: clean: all makes an episode go on until every dusty room is clean, so the robot learns
# the shortest tour through them all (at most 12 dusty rooms, and not with stay: true).
# The default, clean: first, ends it at the first dust.
# clean: all

# Optional: a slippery floor, the chance in [0, 1) that a move goes through a random door instead.
# slip: 0.1

# Optional: where 'dusty draw' puts each room, x to the right and y downward; every room or none.
# positions:
#   bathroom: [0, 0]
#   hallway: [1, 0]
#   kitchen: [2, 0]
#   bedroom: [0, 1]
#   living room: [1, 1]

# A grid world can be a text map instead of rooms, doors and positions: one character per cell,
# '.' floor, '#' wall, 'D' dust. Its rooms are r1c1, r1c2, ... (row, column), doors join neighbours.
# grid: |
#   ...#
#   .#.D

# Optional training settings; a flag on the command line overrides each of them.
training:
  alpha: 0.8        # learning rate, in (0, 1]
  gamma: 0.95       # discount factor, in [0, 1)
  episodes: 1000    # episodes to train
  max_steps: 100    # moves per episode at most
  seed: 0           # the seed that decides every random draw
"""


def template(path: str | Path) -> str:
    """The template for a file at ``path``, its schema line pointing at dusty's JSON Schema when it is at hand."""
    path = Path(path)
    body = BODY.format(name=str(path))
    line = schema_line(path)
    return body if line is None else f"{line}\n{body}"


def schema_line(path: str | Path) -> str | None:
    """The line that points editors at dusty's JSON Schema from a file at ``path`` (by a path relative to the
    file's folder); None when the schema is not at hand (an install without the repository's ``schema/``
    folder) or has no relative path from there (another drive)."""
    if not SCHEMA.is_file():
        return None
    try:
        schema = os.path.relpath(SCHEMA, Path(path).resolve().parent)
    except ValueError:
        return None
    return f"# yaml-language-server: $schema={Path(schema).as_posix()}"
