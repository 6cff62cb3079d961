"""Properties over many inputs (hypothesis, derandomized in conftest).

- Every random valid apartment is accepted and compiles to the article's rule.
- Every random mutation of a valid file (lines deleted, duplicated, swapped or altered, characters
  swapped, tabs, YAML syntax, anchors and tags, random bytes, truncation) run through the command
  line either succeeds, or exits 1 or 2 with one line on stderr that starts with 'dusty: ' and is
  not an internal error. What dusty accepts obeys the rule, read back from 'show --json'.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import APARTMENTS, CLI_ENV
from dusty_cli.apartment import parse_apartment
from dusty_cli.cli import app
from strategies import apartments, reward_matrix

from typer.testing import CliRunner

RUNNER = CliRunner(env=CLI_ENV)
SEEDS = [(APARTMENTS / f"{name}.yaml").read_text(encoding="utf-8") for name in ("five_rooms", "seven_rooms")]
QUICK = settings(max_examples=60, suppress_health_check=[HealthCheck.too_slow])


@pytest.fixture(scope="module")
def folder():
    with tempfile.TemporaryDirectory() as name:
        yield Path(name)


def obeys_the_rule(data: dict) -> None:
    """Check R from 'show --json' against its own rooms, doors, dust and stay."""
    rooms, dusty, stay = data["rooms"], set(data["dusty"]), data["stay"]
    matrix = np.array(data["R"])
    assert matrix.shape == (len(rooms), len(rooms))
    for i, room in enumerate(rooms):
        doors = set(data["doors"][room])
        for j, other in enumerate(rooms):
            if i == j:
                assert matrix[i, j] == (1 if stay and room in dusty else -1)
            elif other in doors:
                assert matrix[i, j] == (1 if other in dusty else 0)
                assert room in data["doors"][other]  # a door goes both ways
            else:
                assert matrix[i, j] == -1


@QUICK
@given(apartments())
def test_random_valid_apartments_compile_to_the_rule(drawn):
    model, text = drawn
    apartment = parse_apartment(text, source="random.yaml")
    assert apartment.rooms == model.rooms
    assert sorted(apartment.dusty) == sorted(model.dusty)
    assert apartment.rewards.dense().astype(int).tolist() == reward_matrix(model)


@settings(max_examples=25, suppress_health_check=[HealthCheck.too_slow])
@given(apartments(max_rooms=5))
def test_random_valid_apartments_through_show_and_train(folder, drawn):
    model, text = drawn
    (folder / "random.yaml").write_text(text, encoding="utf-8")
    shown = RUNNER.invoke(app, ["show", str(folder / "random.yaml"), "--json"])
    assert shown.exit_code == 0, shown.output
    data = json.loads(shown.stdout)
    assert data["R"] == reward_matrix(model)
    obeys_the_rule(data)
    trained = RUNNER.invoke(app, ["train", str(folder / "random.yaml"), "--episodes", "5",
                                  "--out", str(folder / "policy.json"), "--json"])  # fmt: skip
    assert trained.exit_code == 0, trained.output
    assert set(json.loads(trained.stdout)["routes"]) == set(model.rooms)


# ----------------------------------------------------------------------------
# Mutations of valid files

YAML_BITS = ["\t", ":", ": ", "- ", "-", "[", "]", "{", "}", ",", "&a ", "*a", "!!python/object:os.system ",
             "!x ", "<<: ", "'", '"', "#", "|", "> ", "%", "@", "`", "?", "\n", "  ", "\x00", "\x07", "\ufeff",
             "~", "null", "yes", "no", "12", ".nan", "-1", "0x1F", "1e3", "living room", "kitchen"]  # fmt: skip


@st.composite
def mutation(draw, data: bytes) -> bytes:
    """One random damage to ``data``."""
    lines = data.split(b"\n")
    kind = draw(st.sampled_from(["delete line", "duplicate line", "swap lines", "replace line", "insert bit",
                                 "swap characters", "delete character", "random bytes", "truncate", "tab indent"]))
    if kind in ("delete line", "duplicate line", "replace line", "tab indent", "swap lines") and lines:
        i = draw(st.integers(0, len(lines) - 1))
        if kind == "delete line":
            del lines[i]
        elif kind == "duplicate line":
            lines.insert(i, lines[i])
        elif kind == "replace line":
            lines[i] = draw(st.text(max_size=30)).encode("utf-8", "surrogatepass")
        elif kind == "tab indent":
            lines[i] = b"\t" + lines[i]
        else:
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        return b"\n".join(lines)
    if not data:
        return draw(st.binary(max_size=20))
    at = draw(st.integers(0, len(data) - 1))
    if kind == "insert bit":
        return data[:at] + draw(st.sampled_from(YAML_BITS)).encode("utf-8") + data[at:]
    if kind == "swap characters" and at + 1 < len(data):
        return data[:at] + data[at + 1 : at + 2] + data[at : at + 1] + data[at + 2 :]
    if kind == "delete character":
        return data[:at] + data[at + 1 :]
    if kind == "random bytes":
        return data[:at] + draw(st.binary(min_size=1, max_size=4)) + data[at + 4 :]
    return data[:at]  # truncate


@st.composite
def damaged_files(draw) -> bytes:
    if draw(st.booleans()):
        text = draw(st.sampled_from(SEEDS))
    else:
        text = draw(apartments(max_rooms=5))[1]
    data = text.encode("utf-8")
    for _ in range(draw(st.integers(1, 3))):
        data = draw(mutation(data))
    return data


@settings(max_examples=150, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(damaged_files(), st.sampled_from(["show", "show --json", "train"]))
def test_damaged_files_get_an_answer_never_a_traceback(folder, data, command):
    path = folder / "damaged.yaml"
    path.write_bytes(data)
    args = command.split() + [str(path)]
    if command == "train":
        args += ["--episodes", "5", "--out", str(folder / "policy.json")]
    result = RUNNER.invoke(app, args)
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert "Traceback" not in result.output
    if result.exit_code == 0:
        if command != "show --json":
            result = RUNNER.invoke(app, ["show", "--json", str(path)])
            assert result.exit_code == 0
        obeys_the_rule(json.loads(result.stdout))
        return
    assert result.exit_code in (1, 2), result.output
    assert result.stdout == ""
    assert result.stderr.count("\n") == 1 and result.stderr.endswith("\n"), result.stderr
    assert result.stderr.startswith("dusty: error: "), result.stderr
    assert "internal error" not in result.stderr
