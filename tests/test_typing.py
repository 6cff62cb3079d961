"""The public API is typed: ``mypy --strict`` passes on it, and catches a script's wrong use of it.

mypy's cache goes inside the virtual environment (never into the repository), so a second run
takes a second instead of ten.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from conftest import ROOT

pytest.importorskip("mypy")

# A script using the API: right on every line but the two marked ones, which mypy must report.
SCRIPT = """\
import dusty_cli

apartment = dusty_cli.load("apartments/seven_rooms.yaml")
result = dusty_cli.train(apartment, alpha=0.5, until_converged=True)
rooms: tuple[str, ...] = apartment.by_name.dusty
route: list[str] = result.route("kitchen")
best: str | None = result.next["hallway"]
error: float = result.convergence.max_error if result.convergence else 0.0
dusty_cli.train(apartment, alpah=0.5)
count: int = dusty_cli.solve(apartment).q
"""


def test_the_public_api_is_strictly_typed_and_checks_its_callers(tmp_path):
    files = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["mypy"]["files"]
    assert "dusty_cli/gym.py" in files
    if importlib.util.find_spec("gymnasium") is None:  # without the gym extra, the rest is still checked
        files.remove("dusty_cli/gym.py")
    script = tmp_path / "script.py"
    script.write_text(SCRIPT, encoding="utf-8")
    command = [
        sys.executable,
        "-m",
        "mypy",
        "--cache-dir",
        str(Path(sys.prefix) / ".mypy_cache"),
        "--no-error-summary",
        "--hide-error-context",
        *files,
        str(script),
    ]
    result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert result.stderr == ""
    lines = [line for line in result.stdout.splitlines() if " error: " in line]
    # The script's lines only (mypy's cache may name the script by an earlier run's temporary path).
    assert [line.split(":")[1] for line in lines if "script.py:" in line] == ["9", "10"], result.stdout
    assert len(lines) == 2, result.stdout
    errors = [line.split(" error: ")[1] for line in lines]
    assert errors[0].startswith('Unexpected keyword argument "alpah" for "train"')
    assert errors[1].startswith('Incompatible types in assignment (expression has type "dict[str, dict[str, float]]"')


def test_the_package_ships_its_type_marker():
    package_data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    assert (ROOT / "dusty_cli" / "py.typed").is_file()
    assert package_data["package-data"]["dusty_cli"] == ["py.typed"]
