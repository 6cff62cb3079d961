"""Properties over many inputs (hypothesis, derandomized in conftest).

- Every random valid apartment is accepted and compiles to the article's rule.
- Every random mutation of a valid file (lines deleted, duplicated, swapped or altered, characters
  swapped, tabs, YAML syntax, anchors and tags, random bytes, truncation) run through the command
  line either succeeds, or exits 1 or 2 with one line on stderr that starts with 'dusty: ' and is
  not an internal error. What dusty accepts obeys the rule, read back from 'show --json'.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
from conftest import APARTMENTS, CLI_ENV
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import apartments, reward_matrix
from typer.testing import CliRunner

from dusty_cli.cli import app
from dusty_cli.model.apartment import parse_apartment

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
    trained = RUNNER.invoke(
        app, ["train", str(folder / "random.yaml"), "--episodes", "5", "--out", str(folder / "policy.json"), "--json"]
    )
    assert trained.exit_code == 0, trained.output
    assert set(json.loads(trained.stdout)["routes"]) == set(model.rooms)


# ----------------------------------------------------------------------------
# Mutations of valid files

YAML_BITS = [
    "\t",
    ":",
    ": ",
    "- ",
    "-",
    "[",
    "]",
    "{",
    "}",
    ",",
    "&a ",
    "*a",
    "!!python/object:os.system ",
    "!x ",
    "<<: ",
    "'",
    '"',
    "#",
    "|",
    "> ",
    "%",
    "@",
    "`",
    "?",
    "\n",
    "  ",
    "\x00",
    "\x07",
    "\ufeff",
    "~",
    "null",
    "yes",
    "no",
    "12",
    ".nan",
    "-1",
    "0x1F",
    "1e3",
    "living room",
    "kitchen",
]


@st.composite
def mutation(draw, data: bytes) -> bytes:
    """One random damage to ``data``."""
    lines = data.split(b"\n")
    kind = draw(
        st.sampled_from(
            [
                "delete line",
                "duplicate line",
                "swap lines",
                "replace line",
                "insert bit",
                "swap characters",
                "delete character",
                "random bytes",
                "truncate",
                "tab indent",
            ]
        )
    )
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
    args = [*command.split(), str(path)]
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


# ----------------------------------------------------------------------------
# Hostile input through the command line: huge settings, odd file-system targets, any names

from dusty_cli.model.settings import SETTING_NAMES  # noqa: E402
from dusty_cli.names import printable  # noqa: E402

COUNTS = {"episodes": 2**63, "max_steps": 2**63, "seed": 2**128, "check_every": 2**63, "seeds": 1_000_001}
FLAGS = {name: "--" + name.replace("_", "-") for name in COUNTS}


def one_clean_line(result, codes=(1, 2)) -> None:
    """The contract for a refused input: one line on stderr, escaped, a documented code, no bug report."""
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert result.exit_code in codes, result.output
    assert result.stderr.count("\n") == 1 and result.stderr.endswith("\n"), result.stderr
    assert result.stderr.startswith(("dusty: error: ", "dusty train: error: ", "dusty route: error: "))
    assert "internal error" not in result.stderr and "Traceback" not in result.output
    assert printable(result.stderr[:-1]) == result.stderr[:-1]  # nothing in it acts on a terminal


@pytest.fixture(scope="module")
def trained_folder(folder):
    (folder / "flat.yaml").write_text(SEEDS[0], encoding="utf-8")
    done = RUNNER.invoke(
        app, ["train", str(folder / "flat.yaml"), "--episodes", "20", "--out", str(folder / "policy.json")]
    )
    assert done.exit_code == 0, done.output
    return folder


too_big = st.sampled_from(sorted(COUNTS)).flatmap(
    lambda name: st.tuples(
        st.just(name),
        st.one_of(
            st.integers(min_value=COUNTS[name], max_value=10**80).map(str),
            st.integers(min_value=41, max_value=6000).map(lambda n: "9" * n),
            st.integers(max_value=-1, min_value=-(10**50)).map(str),
            st.sampled_from(["1e999", "-inf", "nan", "1.5", "0x10", "", "many"]),
        ),
    )
)


@settings(max_examples=40, suppress_health_check=[HealthCheck.too_slow])
@given(too_big)
def test_huge_or_wrong_flags_are_one_line_and_exit_2(trained_folder, drawn):
    name, value = drawn
    before = (trained_folder / "policy.json").read_bytes()
    result = RUNNER.invoke(
        app,
        [
            "train",
            str(trained_folder / "flat.yaml"),
            f"{FLAGS[name]}={value}",
            "--out",
            str(trained_folder / "policy.json"),
        ],
    )
    one_clean_line(result, codes=(2,))
    assert (trained_folder / "policy.json").read_bytes() == before


@settings(max_examples=40, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from([n for n in SETTING_NAMES if n != "until_converged"]),
    st.one_of(
        st.integers(min_value=-(10**60), max_value=10**60).map(str),
        st.integers(min_value=30, max_value=6000).map(lambda n: "1" * n),
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.sampled_from(["017", "0x1F", "0o7", "0b1", "1:30", "1_000", "1e-3", "1E5", ".5", "00.5"]),
    ),
)
def test_any_number_in_the_training_section_is_checked_by_show(folder, name, value):
    path = folder / "numbers.yaml"
    path.write_text(SEEDS[0].split("training:")[0] + f"training:\n  {name}: {value}\n", encoding="utf-8")
    result = RUNNER.invoke(app, ["show", "--json", str(path)])
    if result.exit_code == 0:
        assert name in json.loads(result.stdout)["training"]
        return
    one_clean_line(result, codes=(1,))
    assert result.stderr.startswith(f"dusty: error: {path}:")  # with line:col


def make_target(kind: str, where: Path) -> Path:
    """A file-system object of ``kind`` at ``where`` (or a path that reaches none)."""
    import socket

    if kind == "missing":
        return where / "a" / "b" / "p.json"
    if kind == "directory":
        where.mkdir()
    elif kind == "fifo":
        os.mkfifo(where)
    elif kind == "socket":
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(str(where))
        sock.close()
    elif kind == "loop":
        where.symlink_to(where.name)
    elif kind == "dangling":
        where.symlink_to(where.name + ".nowhere")
    elif kind == "regular":
        where.write_text("{}")
    elif kind == "under-a-file":
        where.write_text("{}")
        return where / "p.json"
    elif kind in ("/dev/null", "/dev/zero", "/dev/full"):
        return Path(kind)
    elif kind == "empty":
        return Path("")
    return where


TARGETS = [
    "missing",
    "directory",
    "fifo",
    "socket",
    "loop",
    "dangling",
    "regular",
    "under-a-file",
    "/dev/null",
    "/dev/zero",
    "/dev/full",
    "empty",
]


def snapshot(path: Path):
    try:
        info = os.lstat(path)
    except OSError:
        return None
    content = path.read_bytes() if path.is_file() and not path.is_symlink() else None
    return (info.st_mode, info.st_ino, info.st_rdev, content)


@settings(max_examples=30, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.sampled_from(TARGETS), st.sampled_from(["out", "policy", "apartment"]))
def test_any_file_system_target_gets_an_answer_and_nothing_else_is_touched(trained_folder, kind, role):
    if role == "apartment" and kind == "fifo":
        return  # an apartment may come from a pipe (dusty train /dev/stdin), so a FIFO is read and waits for its writer
    place = Path(tempfile.mkdtemp(dir=trained_folder))
    target = make_target(kind, place / "target")
    before, policy_before = snapshot(target), (trained_folder / "policy.json").read_bytes()
    flat = str(trained_folder / "flat.yaml")
    args = {
        "out": ["train", flat, "--episodes", "5", "--out", str(target)],
        "policy": ["route", "--policy", str(target)],
        "apartment": ["show", str(target)],
    }[role]
    result = RUNNER.invoke(app, args)
    if result.exit_code != 0:
        one_clean_line(result, codes=(1,))
    if role == "out" and result.exit_code == 0:
        assert kind in ("missing", "dangling", "regular")
        assert json.loads(Path(os.path.realpath(target)).read_text())["format"] == "dusty-policy"
    elif not (role == "out" and kind in ("missing", "dangling", "regular")):
        assert snapshot(target) == before  # what is not a policy file is never replaced
    assert (trained_folder / "policy.json").read_bytes() == policy_before
    assert not [p for p in place.rglob("*.tmp")]


@settings(max_examples=40, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.text(min_size=1, max_size=12), min_size=1, max_size=4, unique=True), st.binary(max_size=12))
def test_any_characters_in_names_are_refused_or_kept_and_messages_stay_clean(folder, names, raw):
    quoted = [json.dumps(name) for name in names]  # a JSON string is a YAML double-quoted scalar
    text = f"name: {quoted[0]}\nrooms: [{', '.join(quoted)}]\ndoors: []\ndusty: [{quoted[-1]}]\n"
    path = folder / "names.yaml"
    path.write_text(text, encoding="utf-8")
    result = RUNNER.invoke(app, ["show", "--json", str(path)])
    if result.exit_code == 0:
        import unicodedata

        shown = json.loads(result.stdout)
        assert shown["rooms"] == [unicodedata.normalize("NFC", n).strip() for n in names]  # JSON: names as they are
    else:
        one_clean_line(result, codes=(1,))
    missing = os.fsdecode(bytes(folder) + b"/" + (raw.replace(b"/", b"_").replace(b"\0", b"_") or b"x") + b".yaml")
    result = RUNNER.invoke(app, ["show", missing])
    if result.exit_code != 0:
        one_clean_line(result, codes=(1,))
