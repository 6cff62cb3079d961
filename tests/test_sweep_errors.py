"""Every bad sweep file gets one line naming the file, the place and what to do; the schema agrees.

Each case runs in a folder holding flats/a.yaml (valid), flats/bad.yaml (a door to an unknown room)
and flats/dir.yaml (a directory); the sweep file is sweep.yaml, read from that folder. The third
field says whether the JSON Schema (schema/sweep.schema.json, as an editor's YAML reader sees the
file) refuses the file too ('rejects'), or cannot see the problem and accepts it ('beyond': files
on disk, what a generator can make, combinations, anchors and duplicate keys that YAML readers
resolve before any schema runs). The test checks both marks, so they stay honest.
"""

from __future__ import annotations

import json
import sys

import jsonschema
import pytest
import yaml
from conftest import ROOT

from dusty_cli import sweeps as sweeps
from dusty_cli.cli import app
from dusty_cli.errors import DustyError

VALIDATOR = jsonschema.Draft202012Validator(
    json.loads((ROOT / "schema" / "sweep.schema.json").read_text(encoding="utf-8"))
)

CASES = [
    (
        "syntax",
        "apartments: [flats/a.yaml\nseeds: 2\n",
        "rejects",
        "sweep.yaml:1:13: the '[' here is never closed; end the list with ']' on this line (or put each item on its own '- ' line)",
    ),
    (
        "list",
        "- flats/a.yaml\n",
        "rejects",
        "sweep.yaml:1:1: the sweep file must be a mapping of keys to values, not a list",
    ),
    (
        "unknown-key",
        "apartments: [flats/a.yaml]\nseed: 3\n",
        "rejects",
        "sweep.yaml:2:1: unknown key 'seed' in the sweep file; did you mean 'seeds'? (the keys are 'apartments', 'settings', 'seeds')",
    ),
    (
        "missing-apartments",
        "seeds: 3\n",
        "rejects",
        "sweep.yaml: missing key 'apartments'; add a list of apartment files, like apartments: [apartments/*.yaml]",
    ),
    (
        "apartments-text",
        "apartments: flats/a.yaml\n",
        "rejects",
        "sweep.yaml:1:13: 'apartments' must be a list, like apartments: [apartments/*.yaml], not 'flats/a.yaml'",
    ),
    (
        "apartments-empty",
        "apartments: []\n",
        "rejects",
        "sweep.yaml:1:13: 'apartments' is empty; list at least one apartment file, glob or generator",
    ),
    (
        "glob-none",
        "apartments: ['nothing/*.yaml']\n",
        "beyond",
        "sweep.yaml:1:14: 'nothing/*.yaml' matches no file; check the pattern (it is relative to the sweep file)",
    ),
    (
        "path-missing",
        "apartments: [flats/b.yaml]\n",
        "beyond",
        "sweep.yaml:1:14: 'flats/b.yaml': no such file; give an apartment file (relative to the sweep file)",
    ),
    (
        "path-dir",
        "apartments: [flats/dir.yaml]\n",
        "beyond",
        "sweep.yaml:1:14: 'flats/dir.yaml': is a directory; give an apartment file (relative to the sweep file)",
    ),
    (
        "item-number",
        "apartments: [5]\n",
        "rejects",
        "sweep.yaml:1:14: an apartment must be a path, a glob or a generator like {generate: grid, width: 5, height: 5}, not '5'",
    ),
    (
        "item-list",
        "apartments: [[flats/a.yaml]]\n",
        "rejects",
        "sweep.yaml:1:14: an apartment must be a path, a glob or a generator like {generate: grid, width: 5, height: 5}, not a list",
    ),
    (
        "gen-no-generate",
        "apartments: [{width: 2, height: 2}]\n",
        "rejects",
        "sweep.yaml:1:14: a generator needs 'generate', one of grid, building, random",
    ),
    (
        "gen-kind",
        "apartments: [{generate: maze, width: 2}]\n",
        "rejects",
        "sweep.yaml:1:25: 'generate' must be one of grid, building, random, not 'maze'",
    ),
    (
        "gen-other-key",
        "apartments: [{generate: grid, width: 2, height: 2, floors: 3}]\n",
        "rejects",
        "sweep.yaml:1:52: unknown key 'floors' in the grid generator; the keys are 'generate', 'seed', 'dusty', 'name', 'width', 'height'",
    ),
    (
        "gen-missing",
        "apartments: [{generate: grid, width: 2}]\n",
        "rejects",
        "sweep.yaml:1:14: the grid generator needs 'height'; add height: N",
    ),
    (
        "gen-zero",
        "apartments: [{generate: grid, width: 0, height: 2}]\n",
        "rejects",
        "sweep.yaml:1:38: 'width' of the grid generator must be a whole number of at least 1, not 0",
    ),
    (
        "gen-float",
        "apartments: [{generate: building, floors: 1.5, rooms_per_floor: 2}]\n",
        "rejects",
        "sweep.yaml:1:43: 'floors' of the building generator must be a whole number of at least 1, not 1.5",
    ),
    (
        "gen-text",
        "apartments: [{generate: random, rooms: many}]\n",
        "rejects",
        "sweep.yaml:1:40: 'rooms' of the random generator must be a whole number of at least 1, not many",
    ),
    (
        "gen-dusty",
        "apartments: [{generate: grid, width: 2, height: 2, dusty: 5}]\n",
        "beyond",
        "sweep.yaml:1:14: cannot generate this grid: dusty 5 is more than the 4 rooms; ask for at most 4",
    ),
    (
        "gen-extra",
        "apartments: [{generate: random, rooms: 4, extra_doors: 9}]\n",
        "beyond",
        "sweep.yaml:1:14: cannot generate this random floor plan: extra_doors 9 is too many: 4 rooms have room for 3 doors besides the 3 that connect them; ask for at most 3",
    ),
    (
        "gen-unknown",
        "apartments: [{generate: grid, width: 2, height: 2, colour: red}]\n",
        "rejects",
        "sweep.yaml:1:52: unknown key 'colour' in the grid generator; the keys are 'generate', 'seed', 'dusty', 'name', 'width', 'height'",
    ),
    (
        "settings-list",
        "apartments: [flats/a.yaml]\nsettings: [alpha]\n",
        "rejects",
        "sweep.yaml:2:11: 'settings' must be a mapping of keys to values, not a list",
    ),
    (
        "settings-unknown",
        "apartments: [flats/a.yaml]\nsettings:\n  alfa: 0.5\n",
        "rejects",
        "sweep.yaml:3:3: unknown key 'alfa' in 'settings'; did you mean 'alpha'? (the keys are 'alpha', 'gamma', 'episodes', 'max_steps', 'seed', 'epsilon', 'epsilon_decay', 'epsilon_min', 'alpha_decay', 'alpha_min', 'until_converged', 'tol', 'check_every', 'learner', 'clean')",
    ),
    (
        "settings-range",
        "apartments: [flats/a.yaml]\nsettings:\n  alpha: 2\n",
        "rejects",
        "sweep.yaml:3:10: in 'settings': alpha must be a number in (0, 1], not 2",
    ),
    (
        "settings-item",
        "apartments: [flats/a.yaml]\nsettings:\n  alpha: [0.5, 1.5]\n",
        "rejects",
        "sweep.yaml:3:16: in 'settings': alpha must be a number in (0, 1], not 1.5",
    ),
    (
        "settings-text",
        "apartments: [flats/a.yaml]\nsettings:\n  episodes: [10, lots]\n",
        "rejects",
        "sweep.yaml:3:18: in 'settings': episodes must be a whole number of at least 1, not 'lots'",
    ),
    (
        "settings-empty",
        "apartments: [flats/a.yaml]\nsettings:\n  alpha: []\n",
        "rejects",
        "sweep.yaml:3:10: in 'settings': alpha lists no value; give one value or a list of them",
    ),
    (
        "settings-dup",
        "apartments: [flats/a.yaml]\nsettings:\n  gamma: [0.9,\n          0.8, 0.9]\n",
        "rejects",
        "sweep.yaml:4:16: in 'settings': gamma lists 0.9 twice (first on line 3); list each value once",
    ),
    (
        "settings-null",
        "apartments: [flats/a.yaml]\nsettings:\n  alpha:\n",
        "rejects",
        "sweep.yaml:3:9: in 'settings': alpha has no value; give a number in (0, 1], or a list of them",
    ),
    (
        "settings-nested",
        "apartments: [flats/a.yaml]\nsettings:\n  alpha: [[0.5]]\n",
        "rejects",
        "sweep.yaml:3:11: in 'settings': a value of alpha must be a number in (0, 1], not a list",
    ),
    (
        "clean-unknown",
        "apartments: [flats/a.yaml]\nsettings:\n  clean: some\n",
        "rejects",
        "sweep.yaml:3:10: in 'settings': clean must be first or all, not 'some'",
    ),
    (
        "clean-item",
        "apartments: [flats/a.yaml]\nsettings:\n  clean: [first, 1]\n",
        "rejects",
        "sweep.yaml:3:18: in 'settings': clean must be first or all, not '1'",
    ),
    (
        "clean-dup",
        "apartments: [flats/a.yaml]\nsettings:\n  clean: [all, first,\n          all]\n",
        "rejects",
        "sweep.yaml:4:11: in 'settings': clean lists all twice (first on line 3); list each value once",
    ),
    (
        "clean-too-many-dusty",
        "apartments: [{generate: grid, width: 4, height: 4, dusty: 13}]\nsettings:\n  clean: [first, all]\n",
        "beyond",
        "sweep.yaml:3:10: in 'settings': clean all does not work on sweep.yaml:1:14 (dusty generate grid 4 4 --seed 0 "
        "--dusty 13): 'clean: all' takes at most 12 dusty rooms and this apartment has 13 (131,072 states, 393,216 "
        "moves); mark fewer rooms dusty or use 'clean: first'",
    ),
    (
        "settings-decay",
        "apartments: [flats/a.yaml]\nsettings:\n  epsilon_decay: [none, exponential]\n  epsilon_min: 0\n",
        "beyond",
        "sweep.yaml:4:16: in 'settings': the combination epsilon_decay=exponential, epsilon_min=0.0 does not work on flats/a.yaml: epsilon_min must be above 0 for an exponential decay of epsilon; change the sweep's settings",
    ),
    (
        "combination",
        "apartments: [flats/a.yaml]\nsettings:\n  epsilon: [1, 0.1]\n  epsilon_decay: linear\n  epsilon_min: 0.2\n",
        "beyond",
        "sweep.yaml:5:16: in 'settings': the combination epsilon=0.1, epsilon_decay=linear, epsilon_min=0.2 does not work on flats/a.yaml: epsilon_min (0.2) must not exceed epsilon (0.1) when epsilon decays; change the sweep's settings",
    ),
    (
        "seeds-zero",
        "apartments: [flats/a.yaml]\nseeds: 0\n",
        "rejects",
        "sweep.yaml:2:8: 'seeds' must be a whole number of at least 1, not 0",
    ),
    (
        "seeds-float",
        "apartments: [flats/a.yaml]\nseeds: 2.5\n",
        "rejects",
        "sweep.yaml:2:8: 'seeds' must be a whole number of at least 1, not 2.5",
    ),
    (
        "seeds-big",
        "apartments: [flats/a.yaml]\nseeds: 2000000\n",
        "rejects",
        "sweep.yaml:2:8: 'seeds' must be at most 1,000,000, not 2,000,000",
    ),
    (
        "seeds-list",
        "apartments: [flats/a.yaml]\nseeds: [1, 2]\n",
        "rejects",
        "sweep.yaml:2:8: 'seeds' must be a whole number of at least 1, not a list",
    ),
    (
        "bad-apartment",
        "apartments: [flats/bad.yaml]\n",
        "beyond",
        "flats/bad.yaml:2:13: unknown room 'c' in a door; the rooms are 'a', 'b'",
    ),
    (
        "anchor",
        "apartments: &x [flats/a.yaml]\n",
        "beyond",
        "sweep.yaml:1:13: the anchor '&x' is not supported (dusty reads no anchors or aliases); remove it and write values out in full",
    ),
    ("empty", "", "rejects", "sweep.yaml: the file is empty; a sweep needs apartments (and settings and seeds)"),
    (
        "comments",
        "# nothing\n",
        "rejects",
        "sweep.yaml: the file holds only comments; a sweep needs apartments (and settings and seeds)",
    ),
    (
        "duplicate-top",
        "apartments: [flats/a.yaml]\nseeds: 2\nseeds: 3\n",
        "beyond",
        "sweep.yaml:3:1: duplicate key 'seeds' (first on line 2); keep only one of them",
    ),
    ("empty", "", "rejects", "sweep.yaml: the file is empty; a sweep needs apartments (and settings and seeds)"),
]


@pytest.fixture
def folder(tmp_path, monkeypatch):
    (tmp_path / "flats" / "dir.yaml").mkdir(parents=True)
    (tmp_path / "flats" / "a.yaml").write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n", encoding="utf-8")
    (tmp_path / "flats" / "bad.yaml").write_text("rooms: [a, b]\ndoors: [[a, c]]\ndusty: [b]\n", encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize(("case", "text", "schema", "message"), CASES, ids=[case[0] for case in CASES])
def test_a_bad_sweep_file_gets_its_exact_message(folder, case, text, schema, message):
    (folder / "sweep.yaml").write_text(text, encoding="utf-8")
    with pytest.raises(DustyError) as raised:
        sweeps.load_sweep("sweep.yaml")
    assert str(raised.value) == message


def schema_accepts(text: str) -> bool:
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError:
        return False
    return VALIDATOR.is_valid(data)


@pytest.mark.parametrize(("case", "text", "schema", "message"), CASES, ids=[case[0] for case in CASES])
def test_the_schema_refuses_what_it_can_see(case, text, schema, message):
    assert schema_accepts(text) == (schema == "beyond")


def test_the_schema_accepts_good_sweep_files():
    from test_sweep import SWEEP

    assert schema_accepts(SWEEP)
    assert schema_accepts((ROOT / "sweeps" / "calibrate.yaml").read_text(encoding="utf-8"))
    assert schema_accepts(
        "apartments: [{generate: random, rooms: 5, extra_doors: 2, seed: 1, dusty: 2, name: x}]\n"
        "settings: {check_every: [null, 50], epsilon_decay: [none, exponential], epsilon_min: 0.1}\n"
    )


def test_a_file_that_is_not_utf8(folder):
    (folder / "sweep.yaml").write_bytes(b"apartments: [caf\xe9.yaml]\n")
    with pytest.raises(DustyError, match=r"^sweep\.yaml:1: the file is not UTF-8 text; save it as UTF-8$"):
        sweeps.load_sweep("sweep.yaml")


def test_no_such_sweep_file(folder):
    with pytest.raises(DustyError, match=r"^nowhere\.yaml: no such file; check the path of the sweep file$"):
        sweeps.load_sweep("nowhere.yaml")


def test_a_results_file_with_a_line_that_is_not_a_result(folder):
    (folder / "sweep.yaml").write_text("apartments: [flats/a.yaml]\nsettings: {episodes: 5}\n", encoding="utf-8")
    results = folder / "sweep.results.jsonl"
    results.write_text('{"key": "x"}\n', encoding="utf-8")
    message = "sweep.results.jsonl:1: line 1 is not a sweep result; give another results file with --out, or move this one away"
    with pytest.raises(DustyError) as raised:
        sweeps.sweep("sweep.yaml", jobs=1)
    assert str(raised.value) == message
    assert results.read_text(encoding="utf-8") == '{"key": "x"}\n'  # the user's file is left as it was


def test_a_scheduler_without_the_dask_extra(folder, monkeypatch):
    (folder / "sweep.yaml").write_text("apartments: [flats/a.yaml]\n", encoding="utf-8")
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails as when not installed
    message = "running a sweep on a Dask cluster needs the dask extra; install it with pip install 'dusty[dask]'"
    with pytest.raises(DustyError) as raised:
        sweeps.sweep("sweep.yaml", scheduler="tcp://127.0.0.1:8786")
    assert str(raised.value) == message


def test_the_command_maps_errors_to_one_line_and_exit_codes(folder, runner, monkeypatch):
    (folder / "sweep.yaml").write_text("apartments: [flats/a.yaml]\nseeds: 0\n", encoding="utf-8")
    bad = runner.invoke(app, ["sweep", "sweep.yaml", "--jobs", "1"])
    assert (bad.exit_code, bad.stderr) == (
        1,
        "dusty: error: sweep.yaml:2:8: 'seeds' must be a whole number of at least 1, not 0\n",
    )
    (folder / "sweep.yaml").write_text("apartments: [flats/a.yaml]\n", encoding="utf-8")
    both = runner.invoke(app, ["sweep", "sweep.yaml", "--jobs", "2", "--scheduler", "tcp://127.0.0.1:8786"])
    assert (both.exit_code, both.stderr) == (
        2,
        "dusty: error: give --jobs for local runs or --scheduler (or DUSTY_SCHEDULER) for a Dask cluster, not both\n",
    )
    zero = runner.invoke(app, ["sweep", "sweep.yaml", "--jobs", "0"])
    assert (zero.exit_code, zero.stderr) == (
        2,
        "dusty sweep: error: Invalid value for '--jobs' / '-j': Input should "
        "be greater than or equal to 1 (see 'dusty sweep --help')\n",
    )
    monkeypatch.setitem(sys.modules, "distributed", None)
    missing = runner.invoke(app, ["sweep", "sweep.yaml"], env={"DUSTY_SCHEDULER": "tcp://127.0.0.1:8786"})
    assert (missing.exit_code, missing.stderr) == (
        1,
        "dusty: error: running a sweep on a Dask cluster needs the "
        "dask extra; install it with pip install 'dusty[dask]'\n",
    )


def test_the_schema_knows_every_setting_and_generator():
    from dusty_cli.model.settings import SETTING_NAMES

    schema = VALIDATOR.schema
    assert list(schema["properties"]["settings"]["properties"]) == [*SETTING_NAMES, "clean"]
    assert list(schema["properties"]["settings"]["properties"]) == list(sweeps.SWEPT_NAMES)
    kinds = [
        item["properties"]["generate"]["const"] for item in schema["properties"]["apartments"]["items"]["oneOf"][1:]
    ]
    assert kinds == list(sweeps.GENERATORS)
    for item, (kind, own) in zip(schema["properties"]["apartments"]["items"]["oneOf"][1:], sweeps.GENERATORS.items()):
        assert set(item["properties"]) == set(sweeps.GENERATOR_COMMON) | set(own), kind
