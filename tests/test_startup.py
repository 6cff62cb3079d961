"""Start-up stays light: the CLI imports numpy, yaml and the trainer only when a command needs them.

Each check runs in a fresh interpreter, since this test process has imported everything already.
"""

import subprocess
import sys

import pytest

HEAVY = ("numpy", "yaml", "dusty_cli.learning.trainer", "dusty_cli.model.apartment", "dusty_cli.run.generate")

# After the command has run (help exits through SystemExit), print the heavy modules that got imported.
_REPORT = f"""
import atexit, sys
atexit.register(lambda: print("heavy:" + ",".join(m for m in {HEAVY!r} if m in sys.modules)))
sys.argv = ["dusty", *sys.argv[1:]]
from dusty_cli.cli import main
main()
"""


def test_importing_the_cli_leaves_numpy_out():
    check = "import dusty_cli.cli, sys; assert 'numpy' not in sys.modules, 'numpy was imported'"
    result = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr


def test_importing_the_cli_leaves_every_heavy_module_out():
    check = f"import dusty_cli.cli, sys; print(','.join(m for m in {HEAVY!r} if m in sys.modules))"
    result = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "\n"


HELP = [["--help"], ["train", "--help"], ["generate", "--help"], ["generate", "grid", "--help"]]


@pytest.mark.parametrize("args", HELP)
def test_help_imports_no_heavy_module(args):
    result = subprocess.run([sys.executable, "-c", _REPORT, *args], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert "Usage: dusty" in result.stdout
    assert result.stdout.splitlines()[-1] == "heavy:"


def test_the_report_sees_heavy_modules_when_a_command_needs_them():
    command = [sys.executable, "-c", _REPORT, "generate", "grid", "2", "2"]
    result = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[-1] == "heavy:numpy,yaml,dusty_cli.model.apartment,dusty_cli.run.generate"


def test_the_python_api_never_imports_rich(tmp_path):
    # Rendering stays in the renderers: a script's q, next, routes and saved policy come from the
    # learning stage, with no terminal text (rich, dusty_cli.text) imported on the way.
    from conftest import APARTMENTS

    check = f"""
import sys
import dusty_cli
result = dusty_cli.train({str(APARTMENTS / "seven_rooms.yaml")!r}, episodes=200)
result.q["kitchen"], result.next["kitchen"], result.route("kitchen"), result.convergence
result.save({str(tmp_path / "policy.json")!r})
dusty_cli.load_policy({str(tmp_path / "policy.json")!r}).next
dusty_cli.solve({str(APARTMENTS / "seven_rooms.yaml")!r}).route("kitchen")
print(",".join(sorted(m for m in sys.modules if m == "rich" or m.startswith(("rich.", "dusty_cli.text", "typer")))))
"""
    result = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "\n"


# What one `dusty train` of a rooms-and-doors apartment never needs: the --seeds runs and the sweep's
# references, text maps, imported maps, the summaries of several runs, numpy's typing aliases.
TRAIN_NEVER = (
    "dusty_cli.run.training_seeds",
    "dusty_cli.run.sweeping",
    "dusty_cli.learning.seeds",
    "dusty_cli.model.grid",
    "dusty_cli.maps.reference",
    "statistics",
    "numpy.typing",
)

_TRAIN_REPORT = f"""
import atexit, sys
atexit.register(lambda: print("imported:" + ",".join(m for m in {TRAIN_NEVER!r} if m in sys.modules)))
sys.argv = ["dusty", *sys.argv[1:]]
from dusty_cli.cli import main
main()
"""


def train_imports(tmp_path, *args):
    """The modules of ``TRAIN_NEVER`` that ``dusty train seven_rooms.yaml ARGS`` imported."""
    from conftest import APARTMENTS

    command = [sys.executable, "-c", _TRAIN_REPORT, "train", str(APARTMENTS / "seven_rooms.yaml"), *args]
    result = subprocess.run(command, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "Greedy routes" in result.stdout or "runs" in result.stdout
    return result.stdout.splitlines()[-1].removeprefix("imported:").split(",")


def test_one_training_run_imports_only_what_it_needs(tmp_path):
    assert train_imports(tmp_path, "--episodes", "200") == [""]
    assert (tmp_path / ".dusty" / "policy.json").is_file()  # the run saved its policy, as a plain train does


def test_the_train_report_sees_the_modules_of_several_runs(tmp_path):
    imported = train_imports(tmp_path, "--seeds", "2", "--episodes", "50")
    assert {"dusty_cli.run.training_seeds", "dusty_cli.learning.seeds", "dusty_cli.run.sweeping", "statistics"} <= set(
        imported
    )
