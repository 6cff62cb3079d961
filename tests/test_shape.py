"""The package keeps its shape: the stages import one way, no module reaches into another's private
names, no module grows past about 500 lines, no class past about 250, and ruff finds nothing to lint
or format (docs/development.md)."""

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "dusty_cli"
MAX_LINES = 500
MAX_CLASS_LINES = 250

# Modules over the limit, classes over the limit and modules using another's private names, each
# with the reason it must be so. Empty: every module and class fits and uses public names only.
TOO_LONG: dict[str, str] = {}
LONG_CLASSES: dict[str, str] = {}
PRIVATE_USERS: dict[str, str] = {}


def modules() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def relative(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_module(name: str) -> bool:
    """Is ``name`` (dotted) a module or package of dusty_cli?"""
    path = ROOT.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_uses(path: Path) -> list[str]:
    """Each import of another dusty_cli module's private name, and each ``module._name`` of one."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    here = module_name(path)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    modules_named: dict[str, str] = {}  # local name -> the dusty_cli module it is bound to
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                source = ".".join([*base, *([node.module] if node.module else [])])
            else:
                source = node.module or ""
            if source != "dusty_cli" and not source.startswith("dusty_cli."):
                continue
            for alias in node.names:
                if private(alias.name) and source != here:
                    found.append(f"line {getattr(alias, 'lineno', node.lineno)}: from {source} import {alias.name}")
                if is_module(f"{source}.{alias.name}"):
                    modules_named[alias.asname or alias.name] = f"{source}.{alias.name}"
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == "dusty_cli" or alias.name.startswith("dusty_cli."):
                    if any(private(part) for part in alias.name.split(".")):
                        found.append(f"line {node.lineno}: import {alias.name}")
                    if alias.asname:
                        modules_named[alias.asname] = alias.name
                    else:
                        modules_named["dusty_cli"] = "dusty_cli"
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and private(node.attr):
            dotted = dotted_name(node.value)
            if dotted is None:
                continue
            head, _, rest = dotted.partition(".")
            if head not in modules_named:
                continue
            target = ".".join(filter(None, [modules_named[head], rest]))
            if is_module(target) and target != here:
                found.append(f"line {node.lineno}: {dotted}.{node.attr}")
    return found


def dotted_name(node: ast.expr) -> str | None:
    """``a.b.c`` for a chain of names and attributes, else None."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        inner = dotted_name(node.value)
        return f"{inner}.{node.attr}" if inner is not None else None
    return None


def test_the_stages_import_one_way():
    pytest.importorskip("importlinter")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    result = subprocess.run([tool("lint-imports")], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


def tool(name: str) -> str:
    """The command ``name`` of this environment (or of PATH), or a skip naming the extra that installs it."""
    found = shutil.which(name, path=os.pathsep.join([str(Path(sys.executable).parent), os.environ["PATH"]]))
    if found is None:
        pytest.skip(f"{name} is not installed (pip install 'dusty[test]')")
    return found


@pytest.mark.parametrize("check", [["check", "."], ["format", "--check", "."]], ids=["lint", "format"])
def test_ruff_finds_nothing_to_change(check):
    result = subprocess.run([tool("ruff"), *check, "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr


def test_no_module_uses_another_modules_private_names():
    found = {relative(path): uses for path in modules() if (uses := private_uses(path))}
    assert {path: uses for path, uses in found.items() if path not in PRIVATE_USERS} == {}


def test_a_test_says_why_it_uses_a_private_name():
    # Tests use the public names too; where one cannot, the line says why ('# private: ...').
    unexplained = {}
    for path in sorted((ROOT / "tests").glob("*.py")):
        lines = path.read_text(encoding="utf-8").splitlines()
        uses = [use for use in private_uses(path) if "# private:" not in lines[int(use.split(":")[0][5:]) - 1]]
        if uses:
            unexplained[relative(path)] = uses
    assert unexplained == {}


def test_no_module_is_over_500_lines():
    long = {
        relative(path): n for path in modules() if (n := len(path.read_text(encoding="utf-8").splitlines())) > MAX_LINES
    }
    assert {path: n for path, n in long.items() if path not in TOO_LONG} == {}


def test_no_class_is_over_250_lines():
    long = {}
    for path in modules():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef) and (n := node.end_lineno - node.lineno + 1) > MAX_CLASS_LINES:
                long[f"{relative(path)}:{node.name}"] = n
    assert {name: n for name, n in long.items() if name not in LONG_CLASSES} == {}


def csr_reads(path: Path) -> list[str]:
    """Each read of the reward graph's arrays: ``.indptr`` anywhere, ``rewards.target``/``.reward``, ``.source()``."""
    found: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not isinstance(node, ast.Attribute):
            continue
        owner = dotted_name(node.value) or ""
        if node.attr == "indptr" or (node.attr in ("target", "reward", "source") and owner.split(".")[-1] == "rewards"):
            found.append((node.lineno, f"line {node.lineno}: {owner}.{node.attr}"))
    return [text for _, text in sorted(found)]


def test_renderers_read_no_arrays_of_the_reward_graph():
    # Renderers read reports and the reward graph's named views (Rewards.exits, Rewards.pairs).
    renderers = [p for stage in ("drawing", "text") for p in sorted((PACKAGE / stage).rglob("*.py"))]
    assert {relative(p): reads for p in renderers if (reads := csr_reads(p))} == {}


def test_no_module_but_a_package_gives_names_through_getattr():
    # A module-level __getattr__ is how a package exports lazily; anywhere else it hides an old name.
    found = []
    for path in modules():
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.FunctionDef) and node.name == "__getattr__" and path.name != "__init__.py":
                found.append(relative(path))
    assert found == []


# The checks themselves: each finds what it is for.


def test_the_private_name_check_finds_imports_and_attributes(tmp_path, monkeypatch):
    fake = tmp_path / "dusty_cli"
    (fake / "model").mkdir(parents=True)
    for name in ("__init__.py", "model/__init__.py", "model/apartment.py"):
        (fake / name).write_text("", encoding="utf-8")
    (fake / "user.py").write_text(
        "from dusty_cli.model.apartment import _Reader, load\n"
        "from dusty_cli.model import apartment\n"
        "import dusty_cli.model.apartment as ap\n"
        "from .model import apartment as rel\n"
        "x = apartment._mark, ap._n, rel._shown, apartment.public, dusty_cli_thing._y\n",
        encoding="utf-8",
    )
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    assert private_uses(fake / "user.py") == [
        "line 1: from dusty_cli.model.apartment import _Reader",
        "line 5: apartment._mark",
        "line 5: ap._n",
        "line 5: rel._shown",
    ]


def test_the_reward_graph_check_finds_array_reads(tmp_path):
    module = tmp_path / "renderer.py"
    module.write_text(
        "a = apartment.rewards.indptr[0]\nb = rewards.target\nc = self.rewards.source()\nd = step.target, rewards.exits(0)\n",
        encoding="utf-8",
    )
    assert csr_reads(module) == [
        "line 1: apartment.rewards.indptr",
        "line 2: rewards.target",
        "line 3: self.rewards.source",
    ]
