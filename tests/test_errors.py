"""Every bad input gets one clear line and the right exit code, and nothing the user keeps is lost.

Apartment files: each case of the loader's contract has its own exact message (through
``parse_apartment``/``load_apartment``, and a representative subset through the CLI). Then the
flags (exit 2, the valid range), the policy files ``route`` reads, the atomic policy write under
a crash and under Ctrl-C, and the last-resort handler for bugs.
"""

from __future__ import annotations

import errno
import json
import os
import shlex
import shutil
import subprocess
import sys
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from conftest import APARTMENTS, CLI_ENV, ROOT
from typer.testing import CliRunner

from dusty_cli.cli import app
from dusty_cli.errors import ApartmentError
from dusty_cli.model.apartment import MAX_FILE_BYTES, load_apartment, parse_apartment
from dusty_cli.model.settings import SETTING_NAMES

BASE = "rooms: [hallway, kitchen, bedroom]\ndoors:\n  - [hallway, kitchen]\n  - [hallway, bedroom]\ndusty: [kitchen]\n"
TWO = "rooms: [hallway, kitchen]\ndoors: [[hallway, kitchen]]\n"
ALL_TRAINING_KEYS = ", ".join(f"'{name}'" for name in SETTING_NAMES)

# (case, the file's text, the exact message); the file is called flat.yaml.
APARTMENT_CASES = [
    # --- YAML
    (
        "syntax-error",
        "rooms: [hallway, kitchen\ndoors: []\ndusty: [kitchen]\n",
        "flat.yaml:1:8: the '[' here is never closed; end the list with ']' on this line (or put each item on its own '- ' line)",
    ),
    (
        "syntax-error-mapping",
        "rooms: hallway: kitchen\n",
        "flat.yaml:1:15: a second ':' on this line; write one key: value per line, and put a value that holds ': ' in quotes",
    ),
    (
        "two-documents",
        "rooms: [hallway]\ndoors: []\ndusty: [hallway]\n---\nrooms: [kitchen]\n",
        "flat.yaml:4:1: a second YAML document starts here; an apartment file holds one, so remove the '---' line and what follows (or move it to a file of its own)",
    ),
    (
        "tab-indentation",
        "rooms:\n\t- hallway\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:2:1: a tab is used for indentation; YAML allows spaces only, so replace the tab with spaces",
    ),
    (
        "tab-after-spaces",
        "rooms:\n  \t- hallway\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:2:3: a tab is used for indentation; YAML allows spaces only, so replace the tab with spaces",
    ),
    (
        "tab-after-a-dash",
        "rooms:\n  -\thallway\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:2:4: a tab is used here, where YAML allows only spaces; replace the tab with spaces",
    ),
    (
        "duplicate-key",
        "rooms: [hallway, kitchen]\ndoors: []\ndusty: [kitchen]\nrooms: [hallway]\n",
        "flat.yaml:4:1: duplicate key 'rooms' (first on line 1); keep only one of them",
    ),
    (
        "duplicate-key-in-training",
        BASE + "training:\n  seed: 1\n  episodes: 5\n  seed: 2\n",
        "flat.yaml:9:3: duplicate key 'seed' (first on line 7); keep only one of them",
    ),
    (
        "anchor",
        "rooms: &all [hallway, kitchen]\ndoors: []\ndusty: [kitchen]\n",
        "flat.yaml:1:8: the anchor '&all' is not supported (dusty reads no anchors or aliases); "
        "remove it and write values out in full",
    ),
    (
        "anchor-on-a-door",
        "rooms: [hallway, kitchen]\ndoors:\n  - &door [hallway, kitchen]\ndusty: [kitchen]\n",
        "flat.yaml:3:5: the anchor '&door' is not supported (dusty reads no anchors or aliases); "
        "remove it and write values out in full",
    ),
    (
        "alias",
        "rooms: [hallway, kitchen]\ndoors: []\ndusty: *kitchen\n",
        "flat.yaml:3:8: the alias '*kitchen' is not supported (dusty reads no anchors or aliases); "
        "write the value out in full",
    ),
    (
        "tag-python-object",
        "rooms: !!python/object/apply:os.system ['echo pwned']\ndoors: []\ndusty: [kitchen]\n",
        "flat.yaml:1:8: the YAML tag '!!python/object/apply:os.system' is not allowed (dusty reads plain values "
        "only); remove the tag",
    ),
    (
        "tag-str",
        "rooms: [!!str hallway, kitchen]\ndoors: []\ndusty: [kitchen]\n",
        "flat.yaml:1:9: the YAML tag '!!str' is not allowed (dusty reads plain values only); remove the tag",
    ),
    (
        "tag-local",
        "rooms: [hallway, kitchen]\ndoors: !doors []\ndusty: [kitchen]\n",
        "flat.yaml:2:8: the YAML tag '!doors' is not allowed (dusty reads plain values only); remove the tag",
    ),
    (
        "merge-key",
        "rooms: [hallway, kitchen]\ndoors: []\ndusty: [kitchen]\n<<: {stay: true}\n",
        "flat.yaml:4:1: '<<' (a YAML merge key) is not supported; write the keys out in full",
    ),
    (
        "top-level-list",
        "- hallway\n- kitchen\n",
        "flat.yaml:1:1: the apartment file must be a mapping of keys to values, not a list",
    ),
    (
        "top-level-text",
        "hallway, kitchen\n",
        "flat.yaml:1:1: the apartment file must be a mapping of keys to values, not 'hallway, kitchen'",
    ),
    (
        "control-character",
        "rooms: [hallway, kit\x07chen]\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:1:21: the control character U+0007 is not allowed in YAML; remove it",
    ),
    (
        "nul-character",
        "rooms: [hallway]\ndoors: []\ndusty: [hall\x00way]\n",
        "flat.yaml:3:13: the control character U+0000 is not allowed in YAML; remove it",
    ),
    (
        "only-comments",
        "# an apartment, one day\n",
        "flat.yaml: the file holds only comments; an apartment needs rooms, doors and dusty",
    ),
    ("empty", "", "flat.yaml: the file is empty; an apartment needs rooms, doors and dusty"),
    ("blank", "  \n\n", "flat.yaml: the file is empty; an apartment needs rooms, doors and dusty"),
    # --- Structure
    (
        "unknown-key",
        "rooms: [hallway, kitchen]\ndoor: []\ndusty: [kitchen]\n",
        "flat.yaml:2:1: unknown key 'door' in the apartment file; did you mean 'doors'? (the keys are 'name', "
        "'rooms', 'doors', 'dusty', 'stay', 'clean', 'slip', 'training', 'positions', 'grid', 'map')",
    ),
    (
        "unknown-key-unlike-any",
        "rooms: [hallway, kitchen]\ndoors: []\ndusty: [kitchen]\nwindows: 3\n",
        "flat.yaml:4:1: unknown key 'windows' in the apartment file; the keys are 'name', 'rooms', 'doors', 'dusty', "
        "'stay', 'clean', 'slip', 'training', 'positions', 'grid', 'map'",
    ),
    (
        "unknown-training-key",
        BASE + "training:\n  sed: 3\n",
        f"flat.yaml:7:3: unknown key 'sed' in 'training'; did you mean 'seed'? (the keys are {ALL_TRAINING_KEYS})",
    ),
    (
        "missing-rooms",
        "doors: []\ndusty: [kitchen]\n",
        "flat.yaml: missing key 'rooms'; add the list of rooms, like rooms: [hallway, kitchen]",
    ),
    (
        "missing-doors",
        "rooms: [hallway, kitchen]\ndusty: [kitchen]\n",
        "flat.yaml: missing key 'doors'; add the list of doors, like doors: [[hallway, kitchen]] (doors: [] for none)",
    ),
    ("missing-dusty", TWO, "flat.yaml: missing key 'dusty'; add the dusty rooms, like dusty: [kitchen]"),
    (
        "rooms-not-a-list",
        "rooms: hallway\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:1:8: 'rooms' must be a list, like rooms: [hallway, kitchen], not 'hallway'",
    ),
    (
        "rooms-a-mapping",
        "rooms: {hallway: 1}\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:1:8: 'rooms' must be a list, like rooms: [hallway, kitchen], not a mapping",
    ),
    (
        "rooms-no-value",
        "rooms:\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:1:7: 'rooms' must be a list, like rooms: [hallway, kitchen], not empty",
    ),
    (
        "rooms-empty",
        "rooms: []\ndoors: []\ndusty: [kitchen]\n",
        "flat.yaml:1:8: 'rooms' is empty; list at least one room",
    ),
    (
        "doors-not-a-list",
        "rooms: [hallway, kitchen]\ndoors: hallway-kitchen\ndusty: [kitchen]\n",
        "flat.yaml:2:8: 'doors' must be a list, like doors: [[hallway, kitchen]], not 'hallway-kitchen'",
    ),
    ("name-not-text", "name: [my, flat]\n" + BASE, "flat.yaml:1:7: 'name' must be plain text, not a list"),
    ("name-empty", "name: ''\n" + BASE, "flat.yaml:1:7: 'name' is empty; give it a name"),
    ("stay-not-a-bool", BASE + "stay: 2\n", "flat.yaml:6:7: 'stay' must be true or false, not '2'"),
    ("stay-quoted", BASE + "stay: 'true'\n", "flat.yaml:6:7: 'stay' must be true or false, not the quoted text 'true'"),
    (
        "training-not-a-mapping",
        BASE + "training: fast\n",
        "flat.yaml:6:11: 'training' must be a mapping of keys to values, not 'fast'",
    ),
    (
        "key-not-a-word",
        "[rooms]: [hallway]\n",
        "flat.yaml:1:1: keys of the apartment file must be plain words, not a list",
    ),
    # --- Room names
    (
        "room-name-empty",
        "rooms: [hallway, '']\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:1:18: a room name is empty; give it a name",
    ),
    (
        "room-name-blank",
        "rooms: [hallway, '   ']\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:1:18: a room name is empty; give it a name",
    ),
    (
        "room-name-missing",
        "rooms:\n  - hallway\n  -\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:3:4: a room name is empty; give it a name",
    ),
    (
        "room-name-no-letters",
        "rooms: [hallway, '-_-']\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:1:18: room name '-_-' is nothing but '-', '_' and spaces; give it a real name",
    ),
    (
        "room-name-a-list",
        "rooms: [hallway, [kitchen]]\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:1:18: a room name must be plain text, not a list",
    ),
    (
        "room-name-two-lines",
        'rooms: [hallway, "kit\\nchen"]\ndoors: []\ndusty: [hallway]\n',
        "flat.yaml:1:18: a room name 'kit\\nchen' holds a line break or control character; write it on one line",
    ),
    (
        "room-names-collide",
        "rooms: [Living room, hallway, living_room]\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:1:31: room 'living_room' is the same name as 'Living room' (line 1) once case, spaces, '-' and "
        "'_' are ignored; give each room its own name",
    ),
    (
        "room-listed-twice",
        "rooms:\n  - hallway\n  - kitchen\n  - hallway\ndoors: []\ndusty: [kitchen]\n",
        "flat.yaml:4:5: room 'hallway' is listed twice (first on line 2); list each room once",
    ),
    # --- Doors
    (
        "door-unknown-room",
        "rooms: [hallway, kitchen]\ndoors: [[hallway, kichen]]\ndusty: [kitchen]\n",
        "flat.yaml:2:19: unknown room 'kichen' in a door; did you mean 'kitchen'? (the rooms are 'hallway', 'kitchen')",
    ),
    (
        "door-unknown-room-unlike-any",
        "rooms: [hallway, kitchen]\ndoors: [[hallway, garage]]\ndusty: [kitchen]\n",
        "flat.yaml:2:19: unknown room 'garage' in a door; the rooms are 'hallway', 'kitchen'",
    ),
    (
        "door-to-itself",
        "rooms: [hallway, kitchen]\ndoors: [[kitchen, Kitchen]]\ndusty: [kitchen]\n",
        "flat.yaml:2:9: door from 'kitchen' to itself; remove it (with stay: true the robot may stay in a dusty room)",
    ),
    (
        "door-duplicate",
        "rooms: [hallway, kitchen]\ndoors:\n  - [hallway, kitchen]\n  - [hallway, kitchen]\ndusty: [kitchen]\n",
        "flat.yaml:4:5: duplicate door between 'hallway' and 'kitchen' (first on line 3); doors go both ways, "
        "so list each one once",
    ),
    (
        "door-duplicate-reversed",
        "rooms: [hallway, kitchen]\ndoors:\n  - [hallway, kitchen]\n  - [kitchen, hallway]\ndusty: [kitchen]\n",
        "flat.yaml:4:5: duplicate door between 'kitchen' and 'hallway' (first on line 3); doors go both ways, "
        "so list each one once",
    ),
    (
        "door-of-three-rooms",
        "rooms: [hallway, kitchen, bedroom]\ndoors: [[hallway, kitchen, bedroom]]\ndusty: [kitchen]\n",
        "flat.yaml:2:9: a door must be a pair of two room names, like [hallway, kitchen]; this one has more than two",
    ),
    (
        "door-of-one-room",
        "rooms: [hallway, kitchen]\ndoors: [[hallway]]\ndusty: [kitchen]\n",
        "flat.yaml:2:9: a door must be a pair of two room names, like [hallway, kitchen]; this one has 1 item",
    ),
    (
        "door-not-a-list",
        "rooms: [hallway, kitchen]\ndoors: [hallway]\ndusty: [kitchen]\n",
        "flat.yaml:2:9: a door must be a pair of two room names, like [hallway, kitchen]; this one is 'hallway'",
    ),
    (
        "door-a-mapping",
        "rooms: [hallway, kitchen]\ndoors:\n  - hallway: kitchen\ndusty: [kitchen]\n",
        "flat.yaml:3:5: a door must be a pair of two room names, like [hallway, kitchen]; this one is a mapping",
    ),
    # --- Dust
    ("no-dusty-room", TWO + "dusty: []\n", "flat.yaml:3:8: no dusty room; list at least one room under 'dusty'"),
    ("dusty-no-value", TWO + "dusty:\n", "flat.yaml:3:7: 'dusty' must be a list, like dusty: [kitchen], not empty"),
    (
        "dusty-unknown-room",
        TWO + "dusty: [kitchn]\n",
        "flat.yaml:3:9: unknown room 'kitchn' in 'dusty'; did you mean 'kitchen'? (the rooms are 'hallway', 'kitchen')",
    ),
    (
        "dusty-listed-twice",
        TWO + "dusty: [kitchen, Kitchen]\n",
        "flat.yaml:3:18: 'kitchen' is listed twice under 'dusty' (first on line 3); list it once",
    ),
    (
        "dusty-a-mapping",
        TWO + "dusty: {kitchen: 1}\n",
        "flat.yaml:3:8: 'dusty' must be a list, like dusty: [kitchen], not a mapping",
    ),
    # --- The training section: the ranges of the flags, said with the value as written
    (
        "training-alpha-too-big",
        BASE + "training:\n  alpha: 1.5\n",
        "flat.yaml:7:10: in 'training': alpha must be a number in (0, 1], not 1.5",
    ),
    (
        "training-alpha-zero",
        BASE + "training:\n  alpha: 0\n",
        "flat.yaml:7:10: in 'training': alpha must be a number in (0, 1], not 0",
    ),
    (
        "training-gamma-one",
        BASE + "training:\n  gamma: 1\n",
        "flat.yaml:7:10: in 'training': gamma must be a number in [0, 1), not 1",
    ),
    (
        "training-episodes-zero",
        BASE + "training:\n  episodes: 0\n",
        "flat.yaml:7:13: in 'training': episodes must be a whole number of at least 1, not 0",
    ),
    (
        "training-max-steps-zero",
        BASE + "training:\n  max_steps: 0\n",
        "flat.yaml:7:14: in 'training': max_steps must be a whole number of at least 1, not 0",
    ),
    (
        "training-seed-negative",
        BASE + "training:\n  seed: -1\n",
        "flat.yaml:7:9: in 'training': seed must be a whole number of at least 0, not -1",
    ),
    (
        "training-episodes-fraction",
        BASE + "training:\n  episodes: 2.5\n",
        "flat.yaml:7:13: in 'training': episodes must be a whole number of at least 1, not 2.5",
    ),
    (
        "training-episodes-text",
        BASE + "training:\n  episodes: many\n",
        "flat.yaml:7:13: in 'training': episodes must be a whole number of at least 1, not 'many'",
    ),
    (
        "training-seed-yaml-bool",
        BASE + "training:\n  seed: yes\n",
        "flat.yaml:7:9: in 'training': seed must be a whole number of at least 0, not 'yes'",
    ),
    (
        "training-seed-quoted",
        BASE + "training:\n  seed: '3'\n",
        "flat.yaml:7:9: in 'training': seed must be a whole number of at least 0, not the quoted text '3'",
    ),
    (
        "training-seed-list",
        BASE + "training:\n  seed: [1, 2]\n",
        "flat.yaml:7:9: in 'training': seed must be a whole number of at least 0, not a list",
    ),
    (
        "training-alpha-nan",
        BASE + "training:\n  alpha: .nan\n",
        "flat.yaml:7:10: in 'training': alpha must be a number in (0, 1], not .nan",
    ),
    (
        "training-gamma-inf",
        BASE + "training:\n  gamma: .inf\n",
        "flat.yaml:7:10: in 'training': gamma must be a number in [0, 1), not .inf",
    ),
    (
        "training-alpha-minus-inf",
        BASE + "training:\n  alpha: -.inf\n",
        "flat.yaml:7:10: in 'training': alpha must be a number in (0, 1], not -.inf",
    ),
    (
        "training-no-value",
        BASE + "training:\n  seed:\n",
        "flat.yaml:7:8: in 'training': seed has no value; give a whole number of at least 0 or remove the line",
    ),
    # --- YAML syntax in plain words, on the line of the mistake (issue 11)
    (
        "indented-more-in-a-list",
        "rooms:\n  - hallway\n   - kitchen\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:3:4: this line continues 'hallway - kitchen' from the line above, because it is indented more than "
        "its siblings; indent it like them (or quote a value that spans lines)",
    ),
    (
        "indented-less-in-a-list",
        "rooms:\n  - hallway\n - kitchen\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:3:2: this line is indented less than line 2 above it; indent the items of one list or mapping alike (nested ones further, always with spaces)",
    ),
    (
        "indented-more-key",
        "rooms: [hallway]\n doors: []\ndusty: [hallway]\n",
        "flat.yaml:2:2: this line is indented more than line 1 above it; indent the items of one list or mapping alike (nested ones further, always with spaces)",
    ),
    (
        "indented-less-in-training",
        BASE + "training:\n    seed: 1\n  episodes: 3\n",
        "flat.yaml:8:3: this line is indented less than line 7 above it; indent the items of one list or mapping alike (nested ones further, always with spaces)",
    ),
    (
        "indented-more-in-training",
        BASE + "training:\n  seed: 1\n   episodes: 3\n",
        "flat.yaml:8:4: this line is indented more than line 7 above it; indent the items of one list or mapping alike (nested ones further, always with spaces)",
    ),
    (
        "missing-colon",
        "rooms [hallway, kitchen]\ndoors: []\ndusty: [kitchen]\n",
        "flat.yaml:1:1: this line has no ':' after its key; write it as key: value",
    ),
    (
        "missing-colon-later",
        "rooms: [hallway]\ndoors []\ndusty: [hallway]\n",
        "flat.yaml:2:1: this line has no ':' after its key; write it as key: value",
    ),
    (
        "missing-colon-in-training",
        BASE + "training:\n  seed 1\n  episodes: 3\n",
        "flat.yaml:7:3: this line has no ':' after its key; write it as key: value",
    ),
    (
        "unclosed-bracket-at-the-end",
        "rooms: [hallway]\ndusty: [hallway]\ndoors: [[hallway, kitchen]\n",
        "flat.yaml:3:8: the '[' here is never closed; end the list with ']' on this line (or put each item on its own "
        "'- ' line)",
    ),
    (
        "unclosed-brace",
        BASE + "training: {seed: 1\n",
        "flat.yaml:6:11: the '{' here is never closed; end the mapping with '}' on this line (or put each key: value "
        "on its own line)",
    ),
    (
        "missing-comma",
        'rooms: [hallway kitchen, "bath" room]\ndoors: []\ndusty: [hallway]\n',
        "flat.yaml:1:33: a ',' or ']' is missing before this; separate the items of a list with ', ' and end it with ']'",
    ),
    (
        "unclosed-double-quote",
        'name: "my flat\n' + BASE,
        'flat.yaml:1:7: the quote " here is never closed; end the text with " on the same line',
    ),
    (
        "unclosed-single-quote",
        "name: 'my flat\n" + BASE,
        "flat.yaml:1:7: the quote ' here is never closed; end the text with ' on the same line",
    ),
    (
        "second-colon",
        "name: my: flat\n" + BASE,
        "flat.yaml:1:9: a second ':' on this line; write one key: value per line, and put a value that holds ': ' in "
        "quotes",
    ),
    (
        "dusty-names-several-rooms",
        "rooms: [hallway, kitchen, kids room]\ndoors: []\ndusty: kitchen, kids room\n",
        "flat.yaml:3:8: unknown room 'kitchen, kids room' in 'dusty'; to name several rooms, write a list: "
        "dusty: [kitchen, kids room]",
    ),
    # --- Names: invisible characters refused, control characters escaped in the message, NFC
    (
        "room-zero-width-space",
        'rooms: [hallway, "kit\\u200bchen"]\ndoors: []\ndusty: [hallway]\n',
        "flat.yaml:1:18: a room name 'kit\\u200bchen' holds the invisible character U+200B (ZERO WIDTH SPACE); remove it, so that the name looks like what it is",
    ),
    (
        "room-bidi-override",
        'rooms: [hallway, "kit\\u202echen"]\ndoors: []\ndusty: [hallway]\n',
        "flat.yaml:1:18: a room name 'kit\\u202echen' holds the invisible character U+202E (RIGHT-TO-LEFT OVERRIDE); "
        "remove it, so that the name looks like what it is",
    ),
    (
        "door-bidi-isolate",
        'rooms: [hallway, kitchen]\ndoors: [[hallway, "kitchen\\u2066"]]\ndusty: [hallway]\n',
        "flat.yaml:2:19: a room name 'kitchen\\u2066' holds the invisible character U+2066 (LEFT-TO-RIGHT ISOLATE); "
        "remove it, so that the name looks like what it is",
    ),
    (
        "room-terminal-escape",
        'rooms: [hallway, "kit\\e[31mchen"]\ndoors: []\ndusty: [hallway]\n',
        "flat.yaml:1:18: a room name 'kit\\x1b[31mchen' holds a line break or control character; write it on one line",
    ),
    (
        "room-names-equal-in-nfc",
        'rooms: ["caf\\u00e9", "cafe\\u0301"]\ndoors: []\ndusty: [hallway]\n',
        "flat.yaml:1:22: room 'café' is listed twice (first on line 1); list each room once",
    ),
    (
        "merge-key-as-a-room",
        "rooms: [hallway, <<]\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:1:18: '<<' (a YAML merge key) is not supported; write the keys out in full",
    ),
    (
        "value-word-as-a-room",
        "rooms: [hallway, =]\ndoors: []\ndusty: [hallway]\n",
        "flat.yaml:1:18: '=' has a special meaning in YAML (!!value); put it in quotes",
    ),
    (
        "a-long-value-is-shortened",
        "rooms: " + "x" * 500 + "\ndoors: []\ndusty: [x]\n",
        "flat.yaml:1:8: 'rooms' must be a list, like rooms: [hallway, kitchen], not "
        "'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx… (500 characters)'",
    ),
    # --- Line numbers whatever the line ends
    (
        "control-character-cr-only",
        "rooms: [hallway]\rdoors: []\rdusty: [hall\x07way]\r",
        "flat.yaml:3:13: the control character U+0007 is not allowed in YAML; remove it",
    ),
    (
        "control-character-crlf",
        "rooms: [hallway]\r\ndoors: []\r\ndusty: [hall\x07way]\r\n",
        "flat.yaml:3:13: the control character U+0007 is not allowed in YAML; remove it",
    ),
    # --- Shapes refused at their first event, whatever follows
    (
        "door-of-many-rooms",
        "rooms: [a, b]\ndusty: [a]\ndoors: [[a, b, " + "a, " * 1000 + "b]]\n",
        "flat.yaml:3:9: a door must be a pair of two room names, like [hallway, kitchen]; this one has more than two",
    ),
    (
        "doors-before-rooms-repeat",
        "doors: [[a, b], [B, A]]\nrooms: [a, b]\ndusty: [a]\n",
        "flat.yaml:1:17: duplicate door between 'B' and 'A' (first on line 1); doors go both ways, so list each one once",
    ),
    (
        "dusty-before-rooms-repeat",
        "dusty: [a, A]\nrooms: [a, b]\ndoors: []\n",
        "flat.yaml:1:12: 'A' is listed twice under 'dusty' (first on line 1); list it once",
    ),
    (
        "a-mapping-of-rooms-with-more-keys-than-rooms",
        "rooms: [a]\ndoors: []\ndusty: [a]\nslip: {a: 0.1, a: 0.2}\n",
        "flat.yaml:4:16: this mapping has more keys than the 1 room listed above; give each room at most one",
    ),
    # --- Numbers: maxima, and what YAML 1.1 reads surprisingly
    (
        "training-episodes-thousands-of-digits",
        BASE + "training:\n  episodes: " + "9" * 5000 + "\n",
        "flat.yaml:7:13: in 'training': episodes must be a whole number of at least 1 and below 2**63, "
        "not a number of 5,000 digits",
    ),
    (
        "training-episodes-2-63",
        BASE + "training:\n  episodes: 9223372036854775808\n",
        "flat.yaml:7:13: in 'training': episodes must be a whole number of at least 1 and below 2**63, "
        "not 9223372036854775808",
    ),
    (
        "training-max-steps-10-100",
        BASE + "training:\n  max_steps: 1" + "0" * 100 + "\n",
        "flat.yaml:7:14: in 'training': max_steps must be a whole number of at least 1 and below 2**63, "
        "not a number of 101 digits",
    ),
    (
        "training-seed-2-128",
        BASE + "training:\n  seed: 340282366920938463463374607431768211456\n",
        "flat.yaml:7:9: in 'training': seed must be a whole number of at least 0 and below 2**128, "
        "not 340282366920938463463374607431768211456",
    ),
    (
        "training-alpha-thousands-of-digits",
        BASE + "training:\n  alpha: " + "1" * 5000 + "\n",
        "flat.yaml:7:10: in 'training': alpha must be a number in (0, 1], not a number of 5,000 digits",
    ),
    (
        "training-leading-zero",
        BASE + "training:\n  seed: 017\n",
        "flat.yaml:7:9: in 'training': seed is written 017, with a leading zero, which YAML 1.1 reads as an octal "
        "number; write it without, like 17",
    ),
    (
        "training-leading-zero-negative",
        BASE + "training:\n  seed: -017\n",
        "flat.yaml:7:9: in 'training': seed is written -017, with a leading zero, which YAML 1.1 reads as an octal "
        "number; write it without, like -17",
    ),
    (
        "training-leading-zero-decimal",
        BASE + "training:\n  alpha: 00.5\n",
        "flat.yaml:7:10: in 'training': alpha is written 00.5, with a leading zero; write it without, like 0.5",
    ),
    (
        "training-hexadecimal",
        BASE + "training:\n  seed: 0x1F\n",
        "flat.yaml:7:9: in 'training': seed is written 0x1F, a hexadecimal number; write it in decimal, like 31",
    ),
    (
        "training-octal-0o",
        BASE + "training:\n  seed: 0o17\n",
        "flat.yaml:7:9: in 'training': seed is written 0o17, an octal number; write it in decimal, like 15",
    ),
    (
        "training-binary",
        BASE + "training:\n  seed: 0b101\n",
        "flat.yaml:7:9: in 'training': seed is written 0b101, a binary number; write it in decimal, like 5",
    ),
    (
        "training-sexagesimal",
        BASE + "training:\n  episodes: 1:30\n",
        "flat.yaml:7:13: in 'training': episodes is written 1:30, which YAML 1.1 reads as a base-60 number (90); "
        "write the number in decimal",
    ),
    (
        "training-sexagesimal-float",
        BASE + "training:\n  alpha: 1:30.5\n",
        "flat.yaml:7:10: in 'training': alpha is written 1:30.5, which YAML 1.1 reads as a base-60 number (90.5); "
        "write the number in decimal",
    ),
    (
        "training-underscores",
        BASE + "training:\n  episodes: 1_000\n",
        "flat.yaml:7:13: in 'training': episodes is written 1_000, with '_' between digits, which YAML 1.1 drops; "
        "write it without them, like 1000",
    ),
    (
        "training-exponent-not-whole",
        BASE + "training:\n  seed: 1e-3\n",
        "flat.yaml:7:9: in 'training': seed must be a whole number of at least 0, not 1e-3",
    ),
    (
        "training-exponent-out-of-range",
        BASE + "training:\n  alpha: 1e400\n",
        "flat.yaml:7:10: in 'training': alpha must be a number in (0, 1], not 1e400",
    ),
]
MESSAGES = {case: message for case, _, message in APARTMENT_CASES}
TEXTS = {case: text for case, text, _ in APARTMENT_CASES}


@pytest.mark.parametrize("text, message", [c[1:] for c in APARTMENT_CASES], ids=[c[0] for c in APARTMENT_CASES])
def test_each_bad_apartment_has_its_exact_message(text, message):
    with pytest.raises(ApartmentError) as caught:
        parse_apartment(text, source="flat.yaml")
    assert str(caught.value) == message
    assert "\n" not in str(caught.value)


def test_numbers_in_exponent_form_are_numbers():
    apartment = parse_apartment(BASE + "training:\n  alpha: 1e-3\n  tol: 1e-5\n  epsilon: 5E-1\n  gamma: .5\n")
    assert dict(apartment.training) == {"alpha": 0.001, "tol": 1e-05, "epsilon": 0.5, "gamma": 0.5}


def test_the_largest_counts_are_accepted():
    apartment = parse_apartment(BASE + f"training:\n  seed: {2**128 - 1}\n  episodes: {2**63 - 1}\n")
    assert dict(apartment.training) == {"seed": 2**128 - 1, "episodes": 2**63 - 1}


def test_room_names_are_read_in_nfc_and_match_either_way():
    apartment = parse_apartment('rooms: ["cafe\\u0301", hall]\ndoors: [["caf\\u00e9", hall]]\ndusty: ["CAFE\\u0301"]\n')
    assert apartment.rooms == ("caf\u00e9", "hall") and apartment.doors == ((0, 1),) and apartment.dusty == (0,)


def test_messages_are_the_same_from_a_file(tmp_path):
    (tmp_path / "flat.yaml").write_text(TEXTS["door-unknown-room"], encoding="utf-8")
    with pytest.raises(ApartmentError) as caught:
        load_apartment(tmp_path / "flat.yaml")
    assert str(caught.value) == MESSAGES["door-unknown-room"].replace("flat.yaml", str(tmp_path / "flat.yaml"))


# ----------------------------------------------------------------------------
# The file itself


def file_error(path) -> str:
    with pytest.raises(ApartmentError) as caught:
        load_apartment(path)
    return str(caught.value)


def test_missing_file(tmp_path):
    path = tmp_path / "nope.yaml"
    assert file_error(path) == f"{path}: no such file; check the path (bundled examples are in apartments/)"


def test_a_missing_file_suggests_the_file_beside_it_with_the_other_suffix_or_a_close_name(tmp_path):
    (tmp_path / "myflat.yaml").write_text(BASE, encoding="utf-8")
    (tmp_path / "house.yml").write_text(BASE, encoding="utf-8")
    (tmp_path / "notes.txt").write_text("", encoding="utf-8")
    expected = {
        "myflat.yml": "myflat.yaml",
        "myflat": "myflat.yaml",
        "myflt.yaml": "myflat.yaml",
        "house.yaml": "house.yml",
        "notes.yaml": None,  # not an apartment file
        "elsewhere.yaml": None,
    }
    for typed, meant in expected.items():
        path = tmp_path / typed
        remedy = (
            f"did you mean {tmp_path / meant}?" if meant else "check the path (bundled examples are in apartments/)"
        )
        assert file_error(path) == f"{path}: no such file; {remedy}"


def test_train_suggests_the_yaml_file_when_given_the_yml_name(runner, workdir):
    (workdir / "myflat.yaml").write_text(BASE, encoding="utf-8")
    result = runner.invoke(app, ["train", "myflat.yml"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: myflat.yml: no such file; did you mean myflat.yaml?\n",
    )


def test_a_directory(tmp_path):
    assert file_error(tmp_path) == f"{tmp_path}: is a directory, not an apartment file; give the path of a .yaml file"


def test_an_unreadable_file(tmp_path, monkeypatch):
    path = tmp_path / "flat.yaml"
    path.write_text(BASE)
    import dusty_cli.reading.files as files

    real_open = files.os.open

    def refuse(name, *args, **kwargs):  # tests may run as root, where chmod 000 still reads
        if str(name) == str(path):
            raise PermissionError(errno.EACCES, "Permission denied", str(name))
        return real_open(name, *args, **kwargs)

    monkeypatch.setattr(files.os, "open", refuse)
    assert file_error(path) == f"{path}: permission denied; make the file readable"


def test_not_utf8(tmp_path):
    path = tmp_path / "flat.yaml"
    path.write_bytes("rooms: [hallway, küche]\n".encode("latin-1"))
    assert file_error(path) == f"{path}:1:19: the file is not UTF-8 text (the byte 0xfc here); save it as UTF-8"


def test_utf16_is_not_utf8(tmp_path):
    path = tmp_path / "flat.yaml"
    path.write_bytes(BASE.encode("utf-16"))
    assert file_error(path) == f"{path}:1:1: the file is not UTF-8 text (the byte 0xff here); save it as UTF-8"


def test_a_utf8_byte_order_mark_is_fine(tmp_path):
    path = tmp_path / "flat.yaml"
    path.write_bytes(b"\xef\xbb\xbf" + BASE.encode())
    assert load_apartment(path).rooms == ("hallway", "kitchen", "bedroom")


def test_empty_file(tmp_path):
    path = tmp_path / "flat.yaml"
    path.write_bytes(b"")
    assert file_error(path) == f"{path}: the file is empty; an apartment needs rooms, doors and dusty"


def test_larger_than_the_cap_is_refused_before_reading(tmp_path, monkeypatch):
    path = tmp_path / "huge.yaml"
    with path.open("wb") as out:  # sparse: nothing is written but the size
        out.truncate(MAX_FILE_BYTES + 1024**2)

    import dusty_cli.reading.files as files

    def no_reading(*args, **kwargs):
        raise AssertionError("a file over the cap must not be opened")

    monkeypatch.setattr(files.os, "open", no_reading)
    assert file_error(path) == (
        f"{path}: the file is 34,603,008 bytes, larger than the limit for apartment files (32 MiB, 33,554,432 bytes); "
        "check that this is the right file"
    )


def test_a_stream_that_never_ends_is_cut_at_the_cap():
    if not Path("/dev/zero").exists():
        pytest.skip("needs /dev/zero")
    assert file_error("/dev/zero") == (
        "/dev/zero: the file is larger than the limit for apartment files (32 MiB, 33,554,432 bytes); "
        "check that this is the right file"
    )


def test_text_larger_than_the_cap():
    with pytest.raises(ApartmentError) as caught:
        parse_apartment(b"#" * (MAX_FILE_BYTES + 1), source="big.yaml")
    assert str(caught.value) == (
        "big.yaml: the file is 33,554,433 bytes, larger than the limit for apartment files (32 MiB, 33,554,432 bytes); "
        "check that this is the right file"
    )


# ----------------------------------------------------------------------------
# Safe loading: no tag is ever constructed, an alias bomb costs nothing


def test_a_python_tag_is_refused_and_never_run(tmp_path):
    marker = tmp_path / "pwned"
    text = f"rooms: !!python/object/apply:os.system ['touch {marker}']\ndoors: []\ndusty: [a]\n"
    with pytest.raises(ApartmentError, match=r"^flat\.yaml:1:8: the YAML tag '!!python/object/apply:os\.system'"):
        parse_apartment(text, source="flat.yaml")
    text = "rooms: [a]\ndoors: []\ndusty: [a]\nname: !!python/object:collections.OrderedDict {}\n"
    with pytest.raises(ApartmentError, match=r"^flat\.yaml:4:7: the YAML tag '!!python/object:collections"):
        parse_apartment(text, source="flat.yaml")
    assert not marker.exists()


def billion_laughs(levels: int = 9, width: int = 9) -> str:
    """The classic alias bomb: expanded, it would hold width**levels strings (387 420 489 here)."""
    lines = [f"l0: &l0 [{', '.join(['lol'] * width)}]"]
    for level in range(1, levels):
        lines.append(f"l{level}: &l{level} [{', '.join([f'*l{level - 1}'] * width)}]")
    lines.append(f"rooms: *l{levels - 1}\ndoors: []\ndusty: [lol]\n")
    return "\n".join(lines)


def test_an_alias_bomb_is_refused_at_its_first_anchor_without_expanding():
    text = billion_laughs()
    tracemalloc.start()
    try:
        with pytest.raises(ApartmentError) as caught:
            parse_apartment(text, source="bomb.yaml")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert str(caught.value) == (
        "bomb.yaml:1:5: the anchor '&l0' is not supported (dusty reads no anchors or aliases); "
        "remove it and write values out in full"
    )
    assert peak < 2 * 1024**2  # expanded, it would need gigabytes


def test_an_alias_bomb_through_the_cli(runner, workdir):
    (workdir / "bomb.yaml").write_text(billion_laughs())
    result = runner.invoke(app, ["show", "bomb.yaml"])
    assert result.exit_code == 1
    assert result.stderr.startswith("dusty: error: bomb.yaml:1:5: the anchor '&l0' is not supported")
    assert result.stderr.count("\n") == 1


def test_yaml_booleans_and_numbers_stay_the_names_written():
    text = "rooms: [no, yes, on, off, 12, 1.5, null]\ndoors: [[no, yes], [on, off], [off, 12], [yes, on], [12, 1.5]]\n"
    apartment = parse_apartment(text + "dusty: [no]\n", source="flat.yaml")
    assert apartment.rooms == ("no", "yes", "on", "off", "12", "1.5", "null")
    assert apartment.dusty == (0,) and (0, 1) in apartment.doors


# ----------------------------------------------------------------------------
# Rooms without a door, or without a way to dust: accepted, with a warning that names them

STRANDED = "rooms: [hall, kitchen, attic, loft, cellar]\ndoors: [[hall, kitchen], [attic, loft]]\ndusty: [kitchen]\n"
STRANDED_WARNINGS = (
    "'cellar' has no door; add doors or remove the room",
    "no dusty room can be reached from 'attic', 'loft'; their routes say 'no path'",
)


def test_stranded_rooms_are_accepted_with_warnings_naming_them():
    assert parse_apartment(STRANDED, source="flat.yaml").warnings == STRANDED_WARNINGS


def test_stranded_rooms_do_not_crash_train_route_or_show(runner, workdir):
    (workdir / "flat.yaml").write_text(STRANDED)
    trained = runner.invoke(app, ["train", "flat.yaml", "--episodes", "50", "--json"])
    assert trained.exit_code == 0, trained.output
    assert trained.stderr == "".join(f"dusty: warning: flat.yaml: {w}\n" for w in STRANDED_WARNINGS)
    routes = json.loads(runner.invoke(app, ["route", "--json"]).stdout)
    outcomes = {r["from"]: r["outcome"] for r in routes}
    assert outcomes == {
        "hall": "dust",
        "kitchen": "already there",
        "attic": "no path",
        "loft": "no path",
        "cellar": "no path",
    }
    text = runner.invoke(app, ["route", "--from", "attic"])
    assert (text.exit_code, text.stdout) == (0, "attic: no path to dust\n")
    shown = runner.invoke(app, ["show", "flat.yaml", "--json"])
    assert shown.exit_code == 0 and json.loads(shown.stdout)["warnings"] == list(STRANDED_WARNINGS)
    on_the_fly = runner.invoke(app, ["route", "flat.yaml", "--from", "cellar"])
    assert (on_the_fly.exit_code, on_the_fly.stdout) == (0, "cellar: no path to dust\n")
    assert on_the_fly.stderr == trained.stderr
    solved = runner.invoke(app, ["solve", "flat.yaml"])
    assert solved.exit_code == 0 and solved.stderr == trained.stderr


def test_an_apartment_without_any_door_trains(runner, workdir):
    (workdir / "flat.yaml").write_text("rooms: [a, b]\ndoors: []\ndusty: [a]\n")
    result = runner.invoke(app, ["train", "flat.yaml", "--episodes", "5"])
    assert result.exit_code == 0, result.output
    assert "b: no path to dust" in result.stdout and "a: already there (dusty room)" in result.stdout


# ----------------------------------------------------------------------------
# The same messages through the command line: one line on stderr, exit 1, nothing saved

CLI_CASES = [
    "syntax-error",
    "tab-indentation",
    "duplicate-key",
    "alias",
    "tag-python-object",
    "top-level-list",
    "unknown-key",
    "missing-dusty",
    "rooms-empty",
    "room-names-collide",
    "door-unknown-room",
    "door-duplicate-reversed",
    "door-of-three-rooms",
    "no-dusty-room",
    "dusty-listed-twice",
    "training-alpha-nan",
    "training-seed-yaml-bool",
    "control-character",
]


@pytest.mark.parametrize("command", ["train", "show", "route", "solve"])
@pytest.mark.parametrize("case", CLI_CASES)
def test_bad_apartments_through_the_cli(runner, workdir, case, command):
    (workdir / "flat.yaml").write_text(TEXTS[case], encoding="utf-8")
    result = runner.invoke(app, [command, "flat.yaml"])
    assert result.exit_code == 1
    assert result.stderr == f"dusty: error: {MESSAGES[case]}\n"
    assert result.stdout == "" and "Traceback" not in result.output
    assert not (workdir / ".dusty").exists()


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda w: None, "nope.yaml: no such file; check the path (bundled examples are in apartments/)"),
        (
            lambda w: (w / "nope.yaml").mkdir(),
            "nope.yaml: is a directory, not an apartment file; give the path of a .yaml file",
        ),
        (
            lambda w: (w / "nope.yaml").write_bytes(b"rooms: [\xff]\n"),
            "nope.yaml:1:9: the file is not UTF-8 text (the byte 0xff here); save it as UTF-8",
        ),
        (
            lambda w: (w / "nope.yaml").write_bytes(b""),
            "nope.yaml: the file is empty; an apartment needs rooms, doors and dusty",
        ),
    ],
    ids=["missing", "directory", "not-utf8", "empty"],
)
def test_bad_files_through_the_cli(runner, workdir, make, message):
    make(workdir)
    result = runner.invoke(app, ["train", "nope.yaml"])
    assert (result.exit_code, result.stderr, result.stdout) == (1, f"dusty: error: {message}\n", "")


# ----------------------------------------------------------------------------
# Flags: exit 2 and the valid range

ALPHA = "alpha must be a number in (0, 1]"
GAMMA = "gamma must be a number in [0, 1)"
EPISODES = "episodes must be a whole number of at least 1"
MAX_STEPS = "max_steps must be a whole number of at least 1"
SEED = "seed must be a whole number of at least 0"

BAD_FLAGS = [
    ("--alpha", "0", f"{ALPHA}, not 0"),
    ("--alpha", "1.5", f"{ALPHA}, not 1.5"),
    ("--alpha", "-0.1", f"{ALPHA}, not -0.1"),
    ("--alpha", "nan", f"{ALPHA}, not nan"),
    ("--alpha", "inf", f"{ALPHA}, not inf"),
    ("--alpha", "-inf", f"{ALPHA}, not -inf"),
    ("--alpha", "fast", f"{ALPHA}, not 'fast'"),
    ("--gamma", "1", f"{GAMMA}, not 1"),
    ("--gamma", "-0.5", f"{GAMMA}, not -0.5"),
    ("--gamma", "nan", f"{GAMMA}, not nan"),
    ("--gamma", "inf", f"{GAMMA}, not inf"),
    ("--gamma", "", f"{GAMMA}, not ''"),
    ("--episodes", "0", f"{EPISODES}, not 0"),
    ("--episodes", "-3", f"{EPISODES}, not -3"),
    ("--episodes", "2.5", f"{EPISODES}, not 2.5"),
    ("--episodes", "nan", f"{EPISODES}, not nan"),
    ("--episodes", "inf", f"{EPISODES}, not inf"),
    ("--episodes", "many", f"{EPISODES}, not 'many'"),
    ("--max-steps", "0", f"{MAX_STEPS}, not 0"),
    ("--max-steps", "1e9", f"{MAX_STEPS}, not 1000000000.0"),
    ("--seed", "-1", f"{SEED}, not -1"),
    ("--seed", "1.5", f"{SEED}, not 1.5"),
    ("--seed", "nan", f"{SEED}, not nan"),
    ("--seed", "x", f"{SEED}, not 'x'"),
]


@pytest.mark.parametrize("flag, value, message", BAD_FLAGS, ids=[f"{f}={v}" for f, v, _ in BAD_FLAGS])
def test_each_invalid_flag_exits_2_and_states_the_valid_range(runner, workdir, flag, value, message):
    shutil.copy(APARTMENTS / "five_rooms.yaml", workdir / "flat.yaml")
    result = runner.invoke(app, ["train", "flat.yaml", flag, value])
    assert result.exit_code == 2
    assert result.stderr == (f"dusty train: error: Invalid value for '{flag}': {message} (see 'dusty train --help')\n")
    assert result.stdout == "" and not (workdir / ".dusty").exists()


def test_gamma_is_checked_for_solve_too(runner, workdir):
    shutil.copy(APARTMENTS / "five_rooms.yaml", workdir / "flat.yaml")
    result = runner.invoke(app, ["solve", "flat.yaml", "--gamma", "nan"])
    assert result.exit_code == 2
    assert (
        result.stderr
        == f"dusty solve: error: Invalid value for '--gamma': {GAMMA}, not nan (see 'dusty solve --help')\n"
    )


def test_the_edges_of_every_range_are_accepted(runner, workdir):
    shutil.copy(APARTMENTS / "five_rooms.yaml", workdir / "flat.yaml")
    result = runner.invoke(
        app,
        [
            "train",
            "flat.yaml",
            "--alpha",
            "1",
            "--gamma",
            "0",
            "--episodes",
            "1",
            "--max-steps",
            "1",
            "--seed",
            "0",
            "--json",
        ],
    )
    assert result.exit_code == 0, result.output
    settings = json.loads(result.stdout)["settings"]
    assert [settings[k] for k in ("alpha", "gamma", "episodes", "max_steps", "seed")] == [1.0, 0.0, 1, 1, 0]


def test_an_unknown_option_exits_2(runner, workdir):
    result = runner.invoke(app, ["train", "flat.yaml", "--alpah", "0.5"])
    assert result.exit_code == 2
    assert result.stderr.startswith("dusty train: error: No such option: --alpah")
    assert result.stderr.count("\n") == 1


# ----------------------------------------------------------------------------
# Policy files: route refuses each damaged one with one line, exit 1


@pytest.fixture
def trained(runner, workdir) -> Path:
    """A policy trained on the five-room apartment, at the default path."""
    shutil.copy(APARTMENTS / "five_rooms.yaml", workdir / "flat.yaml")
    assert runner.invoke(app, ["train", "flat.yaml", "--episodes", "50"]).exit_code == 0
    return workdir / ".dusty" / "policy.json"


def edited(policy: Path, change) -> str:
    data = json.loads(policy.read_text())
    change(data)
    return json.dumps(data)


POLICY_CASES = [
    (
        "not-json",
        lambda p: "this is not JSON\n",
        "p.json:1:1: the policy is not valid JSON (Expecting value), perhaps truncated; retrain to replace it",
    ),
    (
        "empty",
        lambda p: "",
        "p.json:1:1: the policy is not valid JSON (Expecting value), perhaps truncated; retrain to replace it",
    ),
    (
        "not-a-policy",
        lambda p: '{"rooms": ["a"]}',
        'p.json: not a dusty policy file (it lacks "format": "dusty-policy"); pass a file written by \'dusty train\'',
    ),
    (
        "a-json-list",
        lambda p: "[1, 2, 3]",
        'p.json: not a dusty policy file (it lacks "format": "dusty-policy"); pass a file written by \'dusty train\'',
    ),
    (
        "unsupported-version",
        lambda p: edited(p, lambda d: d.update(format_version=3)),
        "p.json: policy format version 3 is not supported; dusty 0.1.0 reads versions 1 to 2, so retrain with this dusty",
    ),
    (
        "no-version",
        lambda p: edited(p, lambda d: d.pop("format_version")),
        "p.json: policy format version None is not supported; dusty 0.1.0 reads versions 1 to 2, so retrain with "
        "this dusty",
    ),
    (
        "q-too-short",
        lambda p: edited(p, lambda d: d.update(q=d["q"][:-1])),
        "p.json: damaged policy: Q has 10 values and 11 targets, but the rooms' moves need 11; retrain to replace it",
    ),
    (
        "q-for-other-rooms",
        lambda p: edited(p, lambda d: d.update(rooms=d["rooms"][1:])),
        "p.json: damaged policy: 'moves.indptr' must rise from 0 in 5 entries for 4 rooms, it has 6; "
        "retrain to replace it",
    ),
    (
        "q-not-numbers",
        lambda p: edited(p, lambda d: d.update(q=["x"] * len(d["q"]))),
        "p.json: damaged policy: 'q' must be a list of numbers; retrain to replace it",
    ),
    (
        "q-nan",
        lambda p: edited(p, lambda d: d.update(q=[float("nan")] * len(d["q"]))),
        "p.json: damaged policy: Q holds a value that is not a finite number; retrain to replace it",
    ),
    (
        "missing-key",
        lambda p: edited(p, lambda d: d.pop("moves")),
        "p.json: damaged policy: the key 'moves' is missing; retrain to replace it",
    ),
    (
        "nested-too-deeply",
        lambda p: "[" * 100_000,
        "p.json: not a dusty policy file (JSON that dusty cannot read); retrain to replace it",
    ),
]


@pytest.mark.parametrize("make, message", [c[1:] for c in POLICY_CASES], ids=[c[0] for c in POLICY_CASES])
def test_route_refuses_each_damaged_policy(runner, trained, make, message):
    (trained.parent.parent / "p.json").write_text(make(trained), encoding="utf-8")
    result = runner.invoke(app, ["route", "--policy", "p.json"])
    assert result.exit_code == 1
    assert result.stderr == f"dusty: error: {message}\n"
    assert result.stdout == ""


@pytest.mark.parametrize("keep", [0.25, 0.5, 0.99])
def test_route_refuses_a_truncated_policy(runner, trained, keep):
    text = trained.read_text()
    cut = text[: int(len(text) * keep)]
    (trained.parent.parent / "p.json").write_text(cut, encoding="utf-8")
    with pytest.raises(json.JSONDecodeError) as where:  # where the cut falls decides the place in the message
        json.loads(cut)
    error = where.value
    result = runner.invoke(app, ["route", "--policy", "p.json"])
    assert result.exit_code == 1
    assert result.stderr == (
        f"dusty: error: p.json:{error.lineno}:{error.colno}: the policy is not valid JSON ({error.msg}), "
        "perhaps truncated; retrain to replace it\n"
    )


def test_route_refuses_a_binary_file_and_a_directory(runner, trained):
    work = trained.parent.parent
    (work / "p.json").write_bytes(bytes(range(256)))
    result = runner.invoke(app, ["route", "--policy", "p.json"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: p.json: not a dusty policy (not UTF-8 text); retrain to replace it\n",
    )
    result = runner.invoke(app, ["route", "--policy", ".dusty"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: .dusty: is a directory, not a policy file; pass the policy's JSON file with --policy\n",
    )


def test_route_without_the_policy_file_names_the_train_command(runner, workdir):
    result = runner.invoke(app, ["route", "--policy", "elsewhere/p.json"])
    assert result.exit_code == 1
    assert result.stderr == (
        "dusty: error: elsewhere/p.json: no saved policy here; train one first with "
        "'dusty train APARTMENT.yaml --out elsewhere/p.json'\n"
    )


# ----------------------------------------------------------------------------
# A failed or interrupted train never changes the saved policy


def test_a_crash_in_the_middle_of_writing_leaves_the_old_policy(runner, trained, monkeypatch):
    before = trained.read_bytes()
    import dusty_cli.reading.files as files

    real_fdopen = files.os.fdopen

    class HalfWriter:
        """Writes half of the text to the temp file, then the disk fails."""

        def __init__(self, handle):
            self.handle = handle

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.handle.close()

        def fileno(self):
            return self.handle.fileno()

        def write(self, text):
            self.handle.write(text[: len(text) // 2])
            self.handle.flush()
            raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(files.os, "fdopen", lambda *a, **k: HalfWriter(real_fdopen(*a, **k)))
    result = runner.invoke(app, ["train", "flat.yaml", "--seed", "7"])
    assert result.exit_code == 1
    assert result.stderr == (
        "dusty: error: .dusty/policy.json: cannot write the policy (Input/output error); "
        "choose another place with --out\n"
    )
    assert trained.read_bytes() == before
    assert sorted(p.name for p in trained.parent.iterdir()) == ["policy.json"]  # the half-written temp is gone


def test_a_failing_rename_leaves_the_old_policy(runner, trained, monkeypatch):
    before = trained.read_bytes()
    import dusty_cli.reading.files as files

    def full_disk(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(files.os, "replace", full_disk)
    result = runner.invoke(app, ["train", "flat.yaml", "--seed", "7"])
    assert result.exit_code == 1
    assert result.stderr == (
        "dusty: error: .dusty/policy.json: cannot write the policy (No space left on device); "
        "choose another place with --out\n"
    )
    assert trained.read_bytes() == before
    assert sorted(p.name for p in trained.parent.iterdir()) == ["policy.json"]


def test_out_may_not_overwrite_the_apartment_file(runner, workdir):
    shutil.copy(APARTMENTS / "five_rooms.yaml", workdir / "flat.yaml")
    before = (workdir / "flat.yaml").read_bytes()
    result = runner.invoke(app, ["train", "flat.yaml", "--episodes", "5", "--out", "./flat.yaml"])
    assert result.exit_code == 2
    assert result.stderr == (
        "dusty: error: --out flat.yaml: is the apartment file itself; choose another name for the policy\n"
    )
    assert (workdir / "flat.yaml").read_bytes() == before


def test_out_that_is_a_directory(runner, workdir):
    shutil.copy(APARTMENTS / "five_rooms.yaml", workdir / "flat.yaml")
    (workdir / "policies").mkdir()
    result = runner.invoke(app, ["train", "flat.yaml", "--episodes", "5", "--out", "policies"])
    assert result.exit_code == 1
    assert result.stderr == (
        "dusty: error: policies: cannot write the policy (it is a directory, not a regular file); "
        "choose another place with --out\n"
    )
    assert list((workdir / "policies").iterdir()) == []


def test_ctrl_c_in_the_middle_of_training_exits_130_and_keeps_the_old_policy(runner, trained, monkeypatch):
    before = trained.read_bytes()
    import dusty_cli.learning.trainer as trainer

    calls = []
    real_ensure = trainer.Draws.ensure

    def interrupt_later(self, needed):
        calls.append(needed)
        if len(calls) == 5:  # well into the run (the draws are fetched per check window): Q has values
            raise KeyboardInterrupt
        return real_ensure(self, needed)

    monkeypatch.setattr(trainer.Draws, "ensure", interrupt_later)
    result = runner.invoke(app, ["train", "flat.yaml", "--episodes", "1000", "--seed", "7"])
    assert len(calls) == 5
    assert result.exit_code == 130
    assert result.stderr == "dusty: error: training interrupted; no policy file was changed\n"
    assert result.stdout == ""
    assert trained.read_bytes() == before
    assert sorted(p.name for p in trained.parent.iterdir()) == ["policy.json"]


def test_ctrl_c_outside_training_exits_130_with_a_short_message(runner, workdir, monkeypatch):
    import dusty_cli.run.common as run  # apartment_of loads the file there

    def interrupted(path):
        raise KeyboardInterrupt

    monkeypatch.setattr(run, "load_apartment", interrupted)
    result = runner.invoke(app, ["show", "flat.yaml"])
    assert (result.exit_code, result.stderr, result.stdout) == (130, "dusty: interrupted\n", "")


# ----------------------------------------------------------------------------
# The last resort: a bug is one line, and its traceback only on request

BUG = (
    "import sys\n"
    "import dusty_cli.model.apartment as apartment\n"
    "def bug(path):\n"
    "    raise RuntimeError('the loader broke')\n"
    "apartment.load_apartment = bug\n"
    "from dusty_cli.cli import main\n"
    "main()\n"
)
INTERNAL = (
    "dusty: internal error: RuntimeError: the loader broke; this is a bug in dusty, rerun with --debug "
    "(or DUSTY_DEBUG=1) to see the traceback\n"
)


def test_an_unexpected_exception_is_one_line_and_exit_1(runner, workdir, monkeypatch):
    import dusty_cli.run.common as run  # apartment_of loads the file there

    def bug(path):
        raise RuntimeError("the loader\nbroke")

    monkeypatch.setattr(run, "load_apartment", bug)
    result = runner.invoke(app, ["show", "flat.yaml"])
    assert result.exit_code == 1
    assert result.stderr == INTERNAL
    assert result.stdout == ""


def run_bug(*args: str, debug_env: str | None = None) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "DUSTY_DEBUG"}
    if debug_env is not None:
        env["DUSTY_DEBUG"] = debug_env
    return subprocess.run(
        [sys.executable, "-c", BUG, *args], capture_output=True, text=True, env=env, cwd=ROOT, check=False, timeout=60
    )


@pytest.mark.parametrize(
    "args, debug_env, traceback",
    [((), None, False), (("--debug",), None, True), ((), "1", True), ((), "0", False)],
    ids=["plain", "--debug", "DUSTY_DEBUG=1", "DUSTY_DEBUG=0"],
)
def test_the_traceback_appears_only_with_debug(args, debug_env, traceback):
    done = run_bug(*args, "show", "apartments/five_rooms.yaml", debug_env=debug_env)
    assert done.returncode == 1 and done.stdout == ""
    if traceback:
        assert done.stderr.startswith("Traceback (most recent call last):")
        assert done.stderr.rstrip().endswith("RuntimeError: the loader broke")
    else:
        assert done.stderr == INTERNAL


def test_good_input_still_works_after_all_this(runner, workdir):
    shutil.copy(APARTMENTS / "seven_rooms.yaml", workdir / "flat.yaml")
    result = runner.invoke(app, ["show", "flat.yaml", "--json"])
    assert result.exit_code == 0
    assert np.array(json.loads(result.stdout)["R"]).shape == (7, 7)


# ----------------------------------------------------------------------------
# Files that cannot be read or written: exit 1 with dusty's message, never typer's exit 2


def test_a_symbolic_link_loop_is_not_called_missing(runner, workdir):
    (workdir / "loop.yaml").symlink_to("loop.yaml")
    result = runner.invoke(app, ["show", "loop.yaml"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: loop.yaml: is a symbolic link loop (or too many links); point the link at the file\n",
    )
    result = runner.invoke(app, ["route", "--policy", "loop.yaml"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: loop.yaml: is a symbolic link loop (or too many links); point the link at the policy\n",
    )


def test_a_path_through_a_regular_file(runner, workdir):
    shutil.copy(APARTMENTS / "five_rooms.yaml", workdir / "flat.yaml")
    result = runner.invoke(app, ["show", "flat.yaml/inside.yaml"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: flat.yaml/inside.yaml: a part of the path is a file, not a folder; check the path\n",
    )
    result = runner.invoke(app, ["train", "flat.yaml", "--episodes", "5", "--out", "flat.yaml/p.json"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: flat.yaml/p.json: cannot write the policy (flat.yaml is a file, not a folder); "
        "choose another place with --out\n",
    )


def test_a_file_name_that_is_not_utf8_is_shown_escaped(runner, workdir):
    name = os.fsdecode(b"fl\xffat.yaml")
    result = runner.invoke(app, ["show", name])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: fl\\xffat.yaml: no such file; check the path (bundled examples are in apartments/)\n",
    )
    (workdir / name).write_text(TEXTS["door-unknown-room"])
    result = runner.invoke(app, ["show", name])
    assert result.exit_code == 1 and result.stderr.startswith("dusty: error: fl\\xffat.yaml:2:19: unknown room")


def test_a_file_name_with_a_terminal_escape_is_shown_escaped(runner, workdir):
    result = runner.invoke(app, ["show", "\x1b]0;owned\x07.yaml"])
    assert result.stderr == (
        "dusty: error: \\x1b]0;owned\\x07.yaml: no such file; check the path (bundled examples are in apartments/)\n"
    )


WORLD = {"mode": 0o777}


def as_nobody(function):
    """``function()`` run in a forked child as the user nobody (65534); returns its result.

    The suite often runs as root, which reads every file whatever its mode; the child drops
    that privilege first. Everything the child needs must be imported before (it may not be
    able to read the Python installation)."""
    if os.geteuid() != 0:
        return function()
    reader, writer = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns into pytest
        try:
            os.setgroups([])
            os.setgid(65534)
            os.setuid(65534)
        except BaseException as error:  # only the privilege drop may turn into a skip
            payload = json.dumps({"cannot drop": repr(error)})
        else:
            try:
                payload = json.dumps({"result": function()})
            except BaseException as error:  # the function under test failed: the test fails
                payload = json.dumps({"failed": repr(error)})
        os.write(writer, payload.encode())
        os._exit(0)
    os.close(writer)
    with os.fdopen(reader, "rb") as pipe:
        answer = json.loads(pipe.read() or b'{"failed": "the child gave no answer"}')
    os.waitpid(pid, 0)
    if "cannot drop" in answer:
        pytest.skip(f"cannot run as another user here: {answer['cannot drop']}")
    if "failed" in answer:
        pytest.fail(f"as the user nobody: {answer['failed']}")
    return answer["result"]


@pytest.fixture
def shared(tmp_path_factory):
    """A folder everyone may enter, with the five-room apartment and a trained policy."""
    import tempfile

    folder = Path(tempfile.mkdtemp(prefix="dusty-shared-"))
    folder.chmod(0o777)
    shutil.copy(APARTMENTS / "five_rooms.yaml", folder / "flat.yaml")
    (folder / "flat.yaml").chmod(0o644)
    runner = CliRunner(env=CLI_ENV)
    done = runner.invoke(app, ["train", str(folder / "flat.yaml"), "--episodes", "5", "--out", str(folder / "p.json")])
    assert done.exit_code == 0, done.output
    for args in (["show", str(folder / "flat.yaml")], ["route", "--policy", str(folder / "p.json")]):
        assert runner.invoke(app, args).exit_code == 0  # imports everything the child needs
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


def invoke_as_nobody(args):
    def run():
        result = CliRunner(env=CLI_ENV).invoke(app, args)
        return [result.exit_code, result.stderr]

    return tuple(as_nobody(run))


def test_unreadable_files_as_a_user_without_privileges(shared):
    (shared / "flat.yaml").chmod(0)
    (shared / "p.json").chmod(0)
    assert invoke_as_nobody(["show", str(shared / "flat.yaml")]) == (
        1,
        f"dusty: error: {shared}/flat.yaml: permission denied; make the file readable\n",
    )
    assert invoke_as_nobody(["train", str(shared / "flat.yaml")]) == (
        1,
        f"dusty: error: {shared}/flat.yaml: permission denied; make the file readable\n",
    )
    assert invoke_as_nobody(["route", "--policy", str(shared / "p.json")]) == (
        1,
        f"dusty: error: {shared}/p.json: permission denied; make the policy file readable\n",
    )


def test_an_unreadable_folder_as_a_user_without_privileges(shared):
    (shared / "closed").mkdir()
    shutil.copy(shared / "flat.yaml", shared / "closed" / "flat.yaml")
    (shared / "closed").chmod(0)
    assert invoke_as_nobody(["show", str(shared / "closed" / "flat.yaml")]) == (
        1,
        f"dusty: error: {shared}/closed/flat.yaml: permission denied on a folder of the path; make the folders "
        "readable or copy the file\n",
    )


def test_out_needs_only_to_be_writable(shared):
    (shared / "mine.json").write_text("{}")
    (shared / "mine.json").chmod(0o222)  # writable, not readable: typer used to refuse it with exit 2
    (shared / "locked").mkdir(mode=0o555)
    (shared / "locked").chmod(0o555)
    flat = str(shared / "flat.yaml")
    assert invoke_as_nobody(["train", flat, "--episodes", "5", "--out", str(shared / "mine.json")]) == (0, "")
    assert invoke_as_nobody(["train", flat, "--episodes", "5", "--out", str(shared / "locked" / "p.json")]) == (
        1,
        f"dusty: error: {shared}/locked/p.json: cannot write the policy (permission denied); "
        "choose another place with --out\n",
    )


def run_unprivileged(args, cwd):
    """``dusty ARGS`` run as its own process by a user without privileges: as root (as CI runs), through
    ``setpriv --reuid=nobody --regid=nogroup --clear-groups``; as anyone else, as that user. Skips when
    nobody cannot run this Python (an interpreter under a folder only root may enter)."""
    env = {k: v for k, v in os.environ.items() if k != "DUSTY_DEBUG"}
    env["PYTHONPATH"] = str(ROOT)
    command = [sys.executable, "-m", "dusty_cli", *args]
    if os.geteuid() == 0:
        if shutil.which("setpriv") is None:
            pytest.skip("setpriv is not installed")
        drop = ["setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups"]
        probe = subprocess.run(
            [*drop, sys.executable, "-c", "import dusty_cli"], capture_output=True, env=env, cwd=cwd, check=False
        )
        if probe.returncode != 0:
            pytest.skip(f"the user nobody cannot run {sys.executable} with dusty here")
        command = [*drop, *command]
    return subprocess.run(command, capture_output=True, text=True, env=env, cwd=cwd, timeout=120, check=False)


@pytest.fixture
def open_folder():
    """A temp folder the user nobody can enter and write (the path to it is traversable too)."""
    import tempfile

    folder = Path(tempfile.mkdtemp(prefix="dusty-nobody-"))
    folder.chmod(0o777)
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


def test_a_locked_file_is_dustys_message_and_exit_1_for_a_user_without_privileges(open_folder):
    shutil.copy(APARTMENTS / "five_rooms.yaml", open_folder / "locked.yaml")
    (open_folder / "locked.yaml").chmod(0)
    done = run_unprivileged(["show", "locked.yaml"], open_folder)
    assert (done.returncode, done.stderr, done.stdout) == (
        1,
        "dusty: error: locked.yaml: permission denied; make the file readable\n",
        "",
    )


def test_a_write_only_out_is_written_by_a_user_without_privileges(open_folder):
    shutil.copy(APARTMENTS / "five_rooms.yaml", open_folder / "flat.yaml")
    (open_folder / "flat.yaml").chmod(0o644)
    (open_folder / "w").mkdir()
    (open_folder / "w").chmod(0o777)
    (open_folder / "w" / "wo.json").write_text("{}", encoding="utf-8")
    (open_folder / "w" / "wo.json").chmod(0o222)  # anyone may write it, nobody may read it
    done = run_unprivileged(["train", "flat.yaml", "--episodes", "5", "--out", "w/wo.json"], open_folder)
    assert (done.returncode, done.stderr) == (0, ""), done.stderr
    assert "Saved the policy to w/wo.json" in done.stdout
    (open_folder / "w" / "wo.json").chmod(0o644)
    saved = json.loads((open_folder / "w" / "wo.json").read_text(encoding="utf-8"))
    assert saved["format"] == "dusty-policy" and saved["rooms"][0] == "hallway"


# ----------------------------------------------------------------------------
# Never damage what is not a policy file


@pytest.mark.parametrize("target", ["directory", "fifo", "socket", "device"])
def test_out_refuses_what_is_not_a_regular_file_and_leaves_it(runner, workdir, target):
    import socket
    import stat

    shutil.copy(APARTMENTS / "five_rooms.yaml", workdir / "flat.yaml")
    path = workdir / "target"
    if target == "directory":
        path.mkdir()
        what = "a directory"
    elif target == "fifo":
        os.mkfifo(path)
        what = "a FIFO (a named pipe)"
    elif target == "socket":
        server = socket.socket(socket.AF_UNIX)
        server.bind(str(path))
        what = "a socket"
    else:
        path = Path("/dev/null")
        what = "a character device"
    before = os.stat(path)
    result = runner.invoke(app, ["train", "flat.yaml", "--episodes", "5", "--out", str(path)])
    assert (result.exit_code, result.stderr, result.stdout) == (
        1,
        f"dusty: error: {path}: cannot write the policy (it is {what}, not a regular file); "
        "choose another place with --out\n",
        "",
    )
    after = os.stat(path)
    assert (stat.S_IFMT(after.st_mode), after.st_ino, after.st_rdev) == (
        stat.S_IFMT(before.st_mode),
        before.st_ino,
        before.st_rdev,
    )
    assert not [p for p in workdir.iterdir() if p.name.endswith(".tmp")]


def test_generate_out_refuses_a_device_too(runner, workdir):
    result = runner.invoke(app, ["generate", "grid", "2", "2", "--out", "/dev/null"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: /dev/null: cannot write the apartment file (it is a character device, not a regular file); "
        "check the path\n",
    )
    assert Path("/dev/null").is_char_device()


def test_out_through_a_symbolic_link_replaces_the_file_it_names_and_keeps_the_link(runner, workdir):
    shutil.copy(APARTMENTS / "five_rooms.yaml", workdir / "flat.yaml")
    (workdir / "store").mkdir()
    (workdir / "store" / "real.json").write_text("old")
    (workdir / "p.json").symlink_to("store/real.json")
    result = runner.invoke(app, ["train", "flat.yaml", "--episodes", "5", "--out", "p.json"])
    assert result.exit_code == 0, result.output
    assert (workdir / "p.json").is_symlink() and json.loads((workdir / "store" / "real.json").read_text())["rooms"]
    (workdir / "loop.json").symlink_to("loop.json")
    result = runner.invoke(app, ["train", "flat.yaml", "--episodes", "5", "--out", "loop.json"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: loop.json: cannot write the policy (a symbolic link loop); choose another place with --out\n",
    )


def test_a_stale_temp_file_of_a_killed_writer_is_removed_by_the_next_write(runner, trained):
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True, check=True
    ).stdout.strip()
    stale = trained.parent / f".policy.json.{dead}.x1y2z3.tmp"
    stale.write_text("half a policy")
    alive = trained.parent / f".policy.json.{os.getppid()}.a1b2c3.tmp"  # a writer that may still be at work
    alive.write_text("being written")
    assert runner.invoke(app, ["train", "flat.yaml", "--episodes", "5"]).exit_code == 0
    assert sorted(p.name for p in trained.parent.iterdir()) == sorted(["policy.json", alive.name])


SIGNAL_WHILE_WRITING = """
import os, signal, sys
import dusty_cli.reading.files as files
real_fsync = files.os.fsync
number = getattr(signal, sys.argv[1])
def fsync_then_signal(fd):
    real_fsync(fd)
    os.kill(os.getpid(), number)
files.os.fsync = fsync_then_signal
sys.argv = ["dusty", "train", "flat.yaml", "--episodes", "5", "--seed", "9"]
from dusty_cli.__main__ import main
main()
"""


@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP"])  # SIGQUIT takes the same path; SIGINT is tested in-process
def test_a_signal_while_writing_removes_the_temp_file_and_keeps_the_old_policy(trained, name):
    import signal

    before = trained.read_bytes()
    done = subprocess.run(
        [sys.executable, "-c", SIGNAL_WHILE_WRITING, name],
        capture_output=True,
        text=True,
        cwd=trained.parent.parent,
        timeout=60,
        check=False,
    )
    number = getattr(signal, name)
    message = "dusty: interrupted\n" if name == "SIGINT" else f"dusty: stopped by {name}; no file was changed\n"
    assert (done.returncode, done.stderr, done.stdout) == (128 + number, message, "")
    assert trained.read_bytes() == before
    assert sorted(p.name for p in trained.parent.iterdir()) == ["policy.json"]


# ----------------------------------------------------------------------------
# Output that cannot be written, a terminal that cannot encode, Ctrl-C while starting


class FailingOutput(__import__("io").RawIOBase):
    """A stdout whose every write fails with ``code`` (ENOSPC: /dev/full; EPIPE: the reader left)."""

    def __init__(self, code: int) -> None:
        super().__init__()
        self.code = code
        self.spare = os.open(os.devnull, os.O_WRONLY)  # what rich may redirect to on a broken pipe

    def writable(self) -> bool:
        return True

    def write(self, data) -> int:
        raise OSError(self.code, os.strerror(self.code))

    def fileno(self) -> int:
        return self.spare


OUTPUT_COMMANDS = [
    ["show", "flat.yaml"],
    ["show", "--json", "flat.yaml"],
    ["solve", "flat.yaml"],
    ["solve", "--json", "flat.yaml"],
    ["train", "flat.yaml", "--episodes", "5", "--out", "other.json"],
    ["train", "flat.yaml", "--episodes", "5", "--json", "--out", "other.json"],
    ["train", "flat.yaml", "--episodes", "5", "--seeds", "2"],
    ["route"],
    ["route", "--json"],
    ["route", "--from", "kitchen"],
    ["route", "flat.yaml"],
    ["generate", "grid", "2", "2"],
    ["--help"],
    ["train", "--help"],
]


@pytest.mark.parametrize(
    "code, why",
    [
        (errno.ENOSPC, "No space left on device"),
        (errno.EPIPE, None),  # the reader left: dusty stops quietly, exit 0
        (errno.EIO, "Input/output error"),
    ],
    ids=["full", "broken-pipe", "io-error"],
)
@pytest.mark.parametrize("args", OUTPUT_COMMANDS, ids=[" ".join(a) for a in OUTPUT_COMMANDS])
def test_every_command_says_when_its_output_cannot_be_written(trained, monkeypatch, args, code, why):
    import io

    broken = io.TextIOWrapper(io.BufferedWriter(FailingOutput(code), buffer_size=64), encoding="utf-8")
    errors = io.StringIO()
    monkeypatch.setattr(sys, "stdout", broken)
    monkeypatch.setattr(sys, "stderr", errors)
    for key, value in CLI_ENV.items():
        if value is None:
            monkeypatch.delenv(key, raising=False)
        else:
            monkeypatch.setenv(key, value)
    with pytest.raises(SystemExit) as leaving:
        app(args, prog_name="dusty")
    if why is None:
        assert (leaving.value.code, errors.getvalue()) == (0, "")
        return
    assert (leaving.value.code, errors.getvalue()) == (
        1,
        f"dusty: error: cannot write the output ({why}); nothing more was printed\n",
    )


def run_dusty(*args, **kwargs) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("DUSTY_DEBUG",)}
    env.update(kwargs.pop("env", {}))
    return subprocess.run(
        [sys.executable, "-m", "dusty_cli", *args],
        capture_output=kwargs.pop("capture", True),
        text=True,
        timeout=60,
        check=False,
        env=env,
        **kwargs,
    )


def test_a_full_disk_a_closed_stdout_and_a_broken_pipe_for_real(trained):
    work = trained.parent.parent
    with open("/dev/full", "w") as full:
        done = subprocess.run(
            [sys.executable, "-m", "dusty_cli", "show", "flat.yaml"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            cwd=work,
            timeout=60,
            check=False,
        )
    assert (done.returncode, done.stderr) == (
        1,
        "dusty: error: cannot write the output (No space left on device); nothing more was printed\n",
    )
    done = subprocess.run(
        [sys.executable, "-m", "dusty_cli", "route"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        cwd=work,
        timeout=60,
        check=False,
        preexec_fn=lambda: os.close(1),
    )
    assert (done.returncode, done.stderr) == (
        1,
        "dusty: error: the standard output is closed; run dusty with its output going to a terminal, a file or a "
        "pipe\n",
    )
    reader, writer = os.pipe()
    os.close(reader)  # nobody will ever read: the first write fails
    done = subprocess.run(
        [sys.executable, "-m", "dusty_cli", "route", "--json"],
        stdout=writer,
        stderr=subprocess.PIPE,
        text=True,
        cwd=work,
        timeout=60,
        check=False,
    )
    os.close(writer)
    assert (done.returncode, done.stderr) == (0, "")  # the reader closed the pipe: a quiet stop


@pytest.mark.parametrize("args", [["show", "big.yaml"], ["show", "--json", "big.yaml"]])
def test_a_pipe_into_head_stops_dusty_quietly_with_exit_0_under_pipefail(trained, args):
    work = trained.parent.parent
    made = run_dusty("generate", "grid", "60", "60", "--out", "big.yaml", cwd=work)
    assert made.returncode == 0, made.stderr
    # show's output of 3600 rooms is far more than a pipe holds: head leaves while dusty still writes
    command = " ".join(shlex.quote(part) for part in [sys.executable, "-m", "dusty_cli", *args])
    script = f"set -o pipefail; {command} | head -1; echo status=$?"
    done = subprocess.run(["bash", "-c", script], capture_output=True, text=True, cwd=work, timeout=120, check=False)
    assert done.stderr == ""
    assert done.stdout.splitlines()[-1] == "status=0" and len(done.stdout.splitlines()) == 2


def test_a_terminal_that_cannot_encode_gets_ascii_stand_ins(trained):
    done = run_dusty(
        "train",
        "flat.yaml",
        "--episodes",
        "50",
        "--out",
        "other.json",
        cwd=trained.parent.parent,
        env={"PYTHONIOENCODING": "ascii", "COLUMNS": "100"},
    )
    assert done.returncode == 0 and done.stderr == ""
    assert done.stdout.isascii() and "hallway -> living room" in done.stdout
    done = run_dusty("route", "--from", "kitchen", cwd=trained.parent.parent, env={"PYTHONIOENCODING": "ascii"})
    assert (done.returncode, done.stdout, done.stderr) == (0, "kitchen -> living room (1 move)\n", "")


CTRL_C_WHILE_IMPORTING = """
import builtins, sys
real_import = builtins.__import__
def interrupted(name, *args, **kwargs):
    if name == "typer":
        raise KeyboardInterrupt
    return real_import(name, *args, **kwargs)
builtins.__import__ = interrupted
sys.argv = ["dusty", "show", "flat.yaml"]
from dusty_cli.__main__ import main
main()
"""


def test_ctrl_c_while_starting_up_is_one_line_and_exit_130(tmp_path):
    done = subprocess.run(
        [sys.executable, "-c", CTRL_C_WHILE_IMPORTING],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=60,
        check=False,
    )
    assert (done.returncode, done.stderr, done.stdout) == (130, "dusty: interrupted\n", "")


def test_route_after_training_from_stdin_does_not_wait_on_stdin(tmp_path):
    text = (APARTMENTS / "five_rooms.yaml").read_text()
    done = run_dusty("train", "/dev/stdin", "--episodes", "20", "--out", "p.json", cwd=tmp_path, input=text)
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "p.json").read_text())["apartment"]["path"] is None
    waiting = subprocess.Popen(
        [sys.executable, "-m", "dusty_cli", "route", "--policy", "p.json"],
        cwd=tmp_path,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        out, err = waiting.communicate(timeout=30)  # stdin stays open and empty: reading it would hang
    finally:
        waiting.kill()
    assert waiting.returncode == 0 and err == "" and "living room" in out


@pytest.mark.parametrize("where", ["/dev/zero", "fifo"])
def test_route_with_a_policy_naming_a_device_or_a_fifo_does_not_hang(runner, trained, where):
    if where == "fifo":
        where = str(trained.parent / "fifo")
        os.mkfifo(where)
    data = json.loads(trained.read_text())
    data["apartment"]["path"] = where
    trained.write_text(json.dumps(data))
    result = runner.invoke(app, ["route", "--from", "kitchen"])
    assert (result.exit_code, result.stderr) == (0, "")


# ----------------------------------------------------------------------------
# Bounded memory for any file: millions of tiny nodes are refused at the first wrong one

MEMORY_PROBE = """
import resource, sys, time
from dusty_cli.model.apartment import load_apartment
from dusty_cli.errors import ApartmentError
for path in sys.argv[1:]:
    started = time.perf_counter()
    try:
        load_apartment(path)
        print("accepted")
    except ApartmentError as error:
        print(error)
    print(round(time.perf_counter() - started, 1), file=sys.stderr)
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024)
"""


def at_the_limit(path: Path, head: str, unit: str, tail: str) -> Path:
    count = (MAX_FILE_BYTES - len(head) - len(tail)) // len(unit)
    path.write_text(head + unit * count + tail)
    return path


def test_millions_of_tiny_nodes_at_the_size_limit_cost_little_memory(tmp_path):
    files = [
        at_the_limit(tmp_path / "name.yaml", "name: [", "a, ", "a]\n"),
        at_the_limit(tmp_path / "lists.yaml", "[", "[], ", "[]]\n"),
        at_the_limit(tmp_path / "doors.yaml", "rooms: [a, b]\ndusty: [a]\ndoors: [", "[a, b], ", "[a, b]]\n"),
        at_the_limit(tmp_path / "doors_first.yaml", "doors: [", "[a, b], ", "[a, b]]\nrooms: [a, b]\ndusty: [a]\n"),
        at_the_limit(tmp_path / "door.yaml", "rooms: [a, b]\ndusty: [a]\ndoors: [[", "a, ", "b]]\n"),
        at_the_limit(
            tmp_path / "training.yaml", "rooms: [a]\ndoors: []\ndusty: [a]\ntraining: {seed: [", "1, ", "1]}\n"
        ),
    ]
    done = subprocess.run(
        [sys.executable, "-c", MEMORY_PROBE, *map(str, files)], capture_output=True, text=True, timeout=120, check=True
    )
    *messages, peak = done.stdout.splitlines()
    assert [m.split(": ", 1)[1] for m in messages] == [
        "'name' must be plain text, not a list",
        "the apartment file must be a mapping of keys to values, not a list",
        "duplicate door between 'a' and 'b' (first on line 3); doors go both ways, so list each one once",
        "duplicate door between 'a' and 'b' (first on line 1); doors go both ways, so list each one once",
        "a door must be a pair of two room names, like [hallway, kitchen]; this one has more than two",
        "in 'training': seed must be a whole number of at least 0, not a list",
    ]
    assert int(peak) < 400, f"peak {peak} MiB"  # the text itself is 32 MiB, decoded 32 MiB more
    assert all(float(seconds) < 15 for seconds in done.stderr.split()), done.stderr


# ----------------------------------------------------------------------------
# A write that fails is worded one way, whatever is written (files.cannot_write)


@pytest.mark.parametrize(
    "args, what, then",
    [
        (["generate", "grid", "2", "2", "--out", "out.yaml"], "the apartment file", "check the path"),
        (["init", "out.yaml"], "the file", "check the path"),
        (["draw", "flat.yaml", "--out", "out.svg"], "the drawing", "choose another place with --out"),
        (["train", "flat.yaml", "--no-save", "--plot", "out.svg"], "the chart", "choose another place with --plot"),
        (["train", "flat.yaml", "--out", "out.json"], "the policy", "choose another place with --out"),
    ],
)
def test_every_failed_write_says_why_in_the_same_words(runner, workdir, monkeypatch, args, what, then):
    import dusty_cli.reading.files as files

    (workdir / "flat.yaml").write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n", encoding="utf-8")

    def refused(path, *rest, **options):
        raise PermissionError(errno.EACCES, "Permission denied", str(path))

    import dusty_cli.reading.outputs as outputs

    monkeypatch.setattr(files, "write_atomic", refused)
    monkeypatch.setattr(files, "write_new", refused)
    monkeypatch.setattr(outputs, "stage", refused)  # a command's outputs written together (write_outputs)
    if args[0] == "train" and "--plot" not in args:
        import dusty_cli.learning.policy_file as policy_file

        monkeypatch.setattr(policy_file, "write_atomic", refused)  # imported there when the module loads
    result = runner.invoke(app, args)
    out = args[args.index("--out") + 1] if "--out" in args else args[-1]
    assert (result.exit_code, result.stderr) == (
        1,
        f"dusty: error: {out}: cannot write {what} (permission denied); {then}\n",
    )
    assert not (workdir / out).exists()
