"""The package is typed: ``mypy --strict`` passes on all of it, catches a script's wrong use of the API,
and does so where users run it: on the README's own examples and, after the README's editable install,
on a script outside the repository.

mypy's cache goes inside the virtual environment or a temporary directory (never into the repository),
so a second run takes a second instead of ten.
"""

from __future__ import annotations

import doctest
import importlib.metadata
import importlib.util
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
from pathlib import Path

import pytest
from conftest import ROOT
from test_api import readme_python_blocks

pytest.importorskip("mypy")

# A script using the API: right on every line but the marked ones, which mypy must report.
SCRIPT = """\
import dusty_cli

apartment = dusty_cli.load("apartments/seven_rooms.yaml")
result = dusty_cli.train(apartment, alpha=0.5, until_converged=True, learner="sarsa", epsilon_decay=None)
rooms: tuple[str, ...] = apartment.by_name.dusty
route: list[str] = result.route("kitchen")
best: str = result.next["hallway"]
error: float = result.convergence.max_error
dusty_cli.train(apartment, alpah=0.5)  # error
count: int = dusty_cli.solve(apartment).q  # error
dusty_cli.train(apartment, learner="sarsaa")  # error
dusty_cli.train(apartment, epsilon_decay="slow")  # error
dusty_cli.solve(apartment).convergence  # error
stuck: tuple[str, ...] = dusty_cli.load_policy("policy.json").stuck
try:
    dusty_cli.solve(apartment).q["garage"]
except dusty_cli.UnknownRoom as unknown:
    hint: str = unknown.hint
"""
ERRORS = [
    (9, 'Unexpected keyword argument "alpah" for "train"'),
    (10, 'Incompatible types in assignment (expression has type "Mapping[str, Mapping[str, float]]"'),
    (11, 'Argument "learner" to "train" has incompatible type "Literal[\'sarsaa\']"'),
    (12, 'Argument "epsilon_decay" to "train" has incompatible type "Literal[\'slow\']"'),
    (13, '"Result" has no attribute "convergence"'),
]


def mypy(*args: str, cwd: Path, cache: Path) -> list[tuple[str, int, str]]:
    """Run ``mypy --strict`` and return its errors as (file name, line, message)."""
    command = [sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(cache), "--no-error-summary"]
    command += ["--hide-error-context", "--no-pretty", *args]
    environment = {key: value for key, value in os.environ.items() if key not in ("PYTHONPATH", "MYPYPATH")}
    result = subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=300, env=environment)
    assert result.stderr == ""
    errors = []
    for line in result.stdout.splitlines():
        if " error: " in line:
            where, message = line.split(" error: ", 1)
            name, number = where.split(":")[:2]
            errors.append((Path(name).name, int(number), message))
    return errors


def assert_script_errors(errors: list[tuple[str, int, str]]) -> None:
    found = [(line, message) for name, line, message in errors if name == "script.py"]
    assert len(found) == len(ERRORS), found
    for (line, message), (expected_line, start) in zip(found, ERRORS):
        assert line == expected_line and message.startswith(start), found


EXTRAS = {
    "numba": "fast",
    "matplotlib": "png",
    "gymnasium": "gym",
    "distributed": "dask",
    "scipy": "maps",
    "skimage": "maps",
    "PIL": "maps",
}
"""The modules of the extras that parts of the package import, and the extra that brings each."""


def test_the_whole_package_is_configured_strict_with_no_exceptions():
    mypy_config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["mypy"]
    assert mypy_config["strict"] is True and mypy_config["files"] == ["dusty_cli"]
    assert "overrides" not in mypy_config and "ignore_errors" not in mypy_config


def test_the_package_is_strictly_typed_and_the_api_checks_its_callers(tmp_path):
    missing = sorted(extra for module, extra in EXTRAS.items() if importlib.util.find_spec(module) is None)
    if missing:
        pytest.skip(f"mypy checks the whole package with every extra installed; missing: {', '.join(missing)}")
    files = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["mypy"]["files"]
    script = tmp_path / "script.py"
    script.write_text(SCRIPT, encoding="utf-8")
    errors = mypy(*files, str(script), cwd=ROOT, cache=Path(sys.prefix) / ".mypy_cache")
    assert_script_errors(errors)
    assert [error for error in errors if error[0] != "script.py"] == []


def readme_block_source(block: str) -> str:
    """The Python of a README block written as a doctest: its examples' source, without the output."""
    return "".join(example.source for example in doctest.DocTestParser().get_examples(block))


def test_the_readmes_python_blocks_type_check_as_written(tmp_path):
    blocks = readme_python_blocks()
    assert len(blocks) == 2
    if importlib.util.find_spec("gymnasium") is None:
        blocks = blocks[:1]  # the Gymnasium block needs the gym extra
    for index, block in enumerate(blocks):
        path = tmp_path / f"readme_block_{index}.py"
        path.write_text(readme_block_source(block), encoding="utf-8")
        assert "import dusty_cli" in path.read_text(encoding="utf-8")  # each block stands on its own
        errors = mypy(str(path), cwd=ROOT, cache=Path(sys.prefix) / ".mypy_cache")
        assert errors == [], f"README block {index + 1}: {errors}"


def setuptools_that_builds_offline() -> str | None:
    """Why this environment cannot build the editable install without the network, or None if it can."""
    if importlib.util.find_spec("setuptools") is None:
        return "setuptools is not installed (the test extra installs it)"
    version = tuple(int(part) for part in importlib.metadata.version("setuptools").split(".")[:2])
    if version < (70, 1):  # older ones need the wheel package to build an editable wheel
        return f"setuptools {importlib.metadata.version('setuptools')} is older than 70.1 (the test extra's)"
    if importlib.util.find_spec("pip") is None:
        return "pip is not installed"
    return None


def test_a_script_outside_the_tree_type_checks_after_the_readmes_editable_install(tmp_path):
    reason = setuptools_that_builds_offline()
    if reason is not None:
        pytest.skip(f"cannot install dusty editable offline here: {reason}")
    project = tmp_path / "dusty"  # a copy: the install writes its metadata beside the package
    project.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, project / name)
    shutil.copytree(ROOT / "dusty_cli", project / "dusty_cli", ignore=shutil.ignore_patterns("__pycache__"))
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    # The README's `pip install -e .`, offline: pip and setuptools come from this environment, the
    # dependencies are left out (mypy reads dusty's own annotations, not numpy's).
    environment = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    environment["PYTHONPATH"] = sysconfig.get_paths()["purelib"]
    command = [str(python), "-m", "pip", "install", "--no-deps", "--no-build-isolation", "--no-index", "-e", "."]
    installed = subprocess.run(command, cwd=project, capture_output=True, text=True, timeout=300, env=environment)
    assert installed.returncode == 0, installed.stdout + installed.stderr
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "script.py").write_text(SCRIPT, encoding="utf-8")
    errors = mypy("--python-executable", str(python), "script.py", cwd=elsewhere, cache=tmp_path / "cache")
    assert not any("Cannot find implementation or library stub" in message for _, _, message in errors), errors
    assert_script_errors(errors)


def test_the_package_ships_its_type_marker():
    package_data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    assert (ROOT / "dusty_cli" / "py.typed").is_file()
    assert package_data["package-data"]["dusty_cli"] == ["py.typed"]
