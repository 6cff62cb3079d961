"""The JSON Schema of apartment files (schema/apartment.schema.json) and the loader agree.

The corpus is tests/corpus/good/*.yaml (and the bundled apartments), which both accept, and
tests/corpus/bad/*.yaml, which the loader refuses. Each bad file starts with two comment lines:

    # expect: <the loader's exact message>
    # schema: rejects                     the schema refuses the file too, or
    # beyond-schema: <why>                the schema cannot see the problem and accepts the file

A JSON Schema checks the shape of each value on its own. It cannot say that a door names a room
listed under 'rooms', that 'Living room' and 'living_room' are one room, that [a, b] and [b, a]
are the same door, nor see what YAML readers resolve before any schema runs (anchors, tags, merge
keys, duplicate keys); and no range refuses NaN, and JSON Schema counts 1.0 as an integer where
dusty wants a whole number written as one. Those files are marked beyond-schema, and the test checks that the schema
really does accept them, so the mark stays honest: if the schema ever learns to refuse one, the
test says so. Everything else must be refused by both.

The schema sees a file as an editor's YAML reader would: here PyYAML's safe_load (YAML 1.1), a
file it cannot read counting as refused. Room names are therefore allowed to be numbers or
booleans (an unquoted 12 or no is a room name for dusty).
"""

from __future__ import annotations

import datetime
import json
from pathlib import Path

import jsonschema
import pytest
import yaml
from conftest import APARTMENTS, ROOT
from hypothesis import given, settings
from strategies import apartments

from dusty_cli.errors import ApartmentError
from dusty_cli.model.apartment import load_apartment, parse_apartment
from dusty_cli.model.settings import SETTING_NAMES

SCHEMA_PATH = ROOT / "schema" / "apartment.schema.json"
CORPUS = Path(__file__).resolve().parent / "corpus"
GOOD = sorted((CORPUS / "good").glob("*.yaml")) + sorted(APARTMENTS.glob("*.yaml"))
BAD = sorted((CORPUS / "bad").glob("*.yaml"))
VALIDATOR = jsonschema.Draft202012Validator(json.loads(SCHEMA_PATH.read_text(encoding="utf-8")))


def as_json(value):
    """What a JSON Schema validator sees of a YAML value: string keys, dates as text."""
    if isinstance(value, dict):
        return {str(key): as_json(item) for key, item in value.items()}
    if isinstance(value, list):
        return [as_json(item) for item in value]
    if isinstance(value, (datetime.date, datetime.datetime)):
        return value.isoformat()
    return value


def schema_accepts(data: bytes) -> bool:
    try:
        document = yaml.safe_load(data)
    except yaml.YAMLError:
        return False  # an editor cannot read it either
    return VALIDATOR.is_valid(as_json(document))


def header(path: Path) -> tuple[str, str | None]:
    """The expected message and the beyond-schema reason (None: the schema must refuse the file)."""
    first, second = path.read_bytes().split(b"\n")[:2]
    assert first.startswith(b"# expect: "), f"{path.name}: the first line must be '# expect: MESSAGE'"
    if second == b"# schema: rejects":
        return first[len(b"# expect: ") :].decode(), None
    assert second.startswith(b"# beyond-schema: "), f"{path.name}: the second line must say what the schema does"
    return first[len(b"# expect: ") :].decode(), second[len(b"# beyond-schema: ") :].decode()


def test_the_schema_is_a_valid_draft_2020_12_schema():
    jsonschema.Draft202012Validator.check_schema(VALIDATOR.schema)


@pytest.mark.parametrize("path", sorted(APARTMENTS.glob("*.yaml")), ids=lambda p: p.name)
def test_the_bundled_apartments_point_editors_to_the_schema(path):
    first = path.read_text(encoding="utf-8").splitlines()[0]
    assert first == "# yaml-language-server: $schema=../schema/apartment.schema.json"
    assert (path.parent / "../schema/apartment.schema.json").resolve() == SCHEMA_PATH


def test_the_corpus_covers_both_kinds_of_bad_file():
    reasons = [header(path)[1] for path in BAD]
    assert len(GOOD) >= 10 and reasons.count(None) >= 30 and sum(r is not None for r in reasons) >= 8


@pytest.mark.parametrize("path", GOOD, ids=lambda p: p.name)
def test_good_files_are_accepted_by_both(path):
    load_apartment(path)
    assert schema_accepts(path.read_bytes()), list(VALIDATOR.iter_errors(as_json(yaml.safe_load(path.read_bytes()))))


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.name)
def test_bad_files_are_refused_by_the_loader_and_by_the_schema_where_it_can_see(path):
    message, beyond = header(path)
    with pytest.raises(ApartmentError) as caught:
        parse_apartment(path.read_bytes(), source=path.name)
    assert str(caught.value) == message
    if beyond is None:
        assert not schema_accepts(path.read_bytes()), f"the schema accepts {path.name}"
    else:
        assert schema_accepts(path.read_bytes()), (
            f"the schema now refuses {path.name}: change its second line to '# schema: rejects'"
        )


@settings(max_examples=40)
@given(apartments(max_rooms=6))
def test_random_valid_apartments_are_accepted_by_the_schema(drawn):
    _, text = drawn
    assert schema_accepts(text.encode("utf-8")), text


# The training section: the schema's ranges are the loader's ranges, value by value, each value
# written in YAML and read by both (the loader from its text, the schema through safe_load).

PROBES = [
    "-1",
    "0",
    "0.000001",
    "0.5",
    "0.999999",
    "1",
    "1.5",
    "2",
    "100",
    "100000000000000000000",
    ".inf",
    "-.inf",
    "true",
    "false",
    "yes",
    "'0.5'",
    "'1'",
    "none",
    "linear",
    "exponential",
    "quick",
    "''",
    "[1]",
    "{a: 1}",
    "~",
]
# Where they differ, and why (each has a beyond-schema file in the corpus too):
INTEGRAL_FLOATS = ["1.0", "-0.0", "100.0"]  # JSON Schema counts 1.0 as an integer; dusty wants 1
NAN = [".nan", ".NaN"]  # NaN compares false to every bound, so no JSON Schema range refuses it


def loader_accepts(text: str) -> bool:
    try:
        parse_apartment(text)
    except ApartmentError:
        return False
    return True


def test_the_schema_knows_every_training_setting():
    assert set(VALIDATOR.schema["properties"]["training"]["properties"]) == set(SETTING_NAMES)


def known_difference(name: str, value: str) -> bool:
    """The two places where a schema cannot follow dusty (both have a beyond-schema file in the corpus)."""
    rule = VALIDATOR.schema["properties"]["training"]["properties"][name]
    if value in NAN:
        return rule.get("type") == "number"
    if value in INTEGRAL_FLOATS:
        return rule.get("type") == "integer" and float(value) >= rule.get("minimum", float("-inf"))
    return False


@pytest.mark.parametrize("name", SETTING_NAMES)
def test_the_schema_and_the_loader_agree_on_each_training_value(name):
    for value in PROBES + INTEGRAL_FLOATS + NAN:
        text = f"rooms: [a]\ndoors: []\ndusty: [a]\ntraining:\n  {name}: {value}\n"
        loader, schema = loader_accepts(text), schema_accepts(text.encode())
        if known_difference(name, value):
            assert (loader, schema) == (False, True), f"{name}: {value}: no longer a difference, update this test"
        else:
            assert schema == loader, f"{name}: {value} is {'accepted' if loader else 'refused'} by dusty only"
