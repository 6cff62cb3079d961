"""The documentation holds together: links lead somewhere, every command and flag is written down,
the apartment files it shows load, and the README stays a front door rather than a manual."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import ROOT

README = ROOT / "README.md"
PAGES = sorted((ROOT / "docs").glob("*.md"))
DOCUMENTS = [README, *PAGES]
README_LIMIT = 10 * 1024

FENCE = re.compile(r"^(```|~~~).*?^\1[ \t]*$", re.S | re.M)
CODE_SPAN = re.compile(r"`+[^`\n]*`+")
LINK = re.compile(r"!?\[[^\]\n]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
HEADING = re.compile(r"^#{1,6}[ \t]+(.+?)[ \t#]*$", re.M)


def prose(text: str) -> str:
    """The text without code blocks and code spans, where a link or heading is only an example."""
    return CODE_SPAN.sub("", FENCE.sub("", text))


def anchors(text: str) -> set[str]:
    """The anchors GitHub makes of a page's headings: lower case, punctuation dropped, spaces as '-'."""
    seen: dict[str, int] = {}
    found = set()
    for heading in HEADING.findall(FENCE.sub("", text)):
        slug = re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")
        count = seen.get(slug, 0)
        seen[slug] = count + 1
        found.add(slug if count == 0 else f"{slug}-{count}")
    return found


def relative_links(path: Path) -> list[str]:
    return [
        target
        for target in LINK.findall(prose(path.read_text(encoding="utf-8")))
        if not re.match(r"[a-z][a-z0-9+.-]*:", target, re.I)
    ]


def broken_links(path: Path) -> list[str]:
    """Each relative link of ``path`` whose file, or whose heading anchor, does not exist."""
    broken = []
    for target in relative_links(path):
        file_part, _, anchor = target.partition("#")
        linked = (path.parent / file_part).resolve() if file_part else path
        if not linked.exists():
            broken.append(f"{target}: no such file")
        elif anchor and linked.suffix == ".md" and anchor not in anchors(linked.read_text(encoding="utf-8")):
            broken.append(f"{target}: no heading with anchor '#{anchor}'")
    return broken


def test_there_are_docs_pages_and_the_readme_links_to_each():
    names = {page.name for page in PAGES}
    assert {
        "format.md",
        "output.md",
        "commands.md",
        "errors.md",
        "convergence.md",
        "performance.md",
        "development.md",
    } <= names
    linked = {target.partition("#")[0] for target in relative_links(README)}
    assert {f"docs/{name}" for name in names} <= linked


@pytest.mark.parametrize("path", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_leads_to_a_file_and_heading(path):
    assert broken_links(path) == []


def test_the_link_check_finds_missing_files_and_headings(tmp_path):
    (tmp_path / "other.md").write_text("# Other page\n\n## A `code` heading, with: punctuation\n", encoding="utf-8")
    page = tmp_path / "page.md"
    page.write_text(
        "# Page\n\n[ok](other.md) [ok](other.md#a-code-heading-with-punctuation) [ok](#page)\n"
        "[gone](missing.md) ![gone](pictures/none.svg) [bad](other.md#nowhere) [bad](#nowhere)\n"
        "[web](https://example.com/x) `[code](not-a-link.md)`\n\n```md\n[fenced](not-a-link.md)\n```\n",
        encoding="utf-8",
    )
    assert broken_links(page) == [
        "missing.md: no such file",
        "pictures/none.svg: no such file",
        "other.md#nowhere: no heading with anchor '#nowhere'",
        "#nowhere: no heading with anchor '#nowhere'",
    ]


def test_the_readme_stays_a_front_door():
    size = len(README.read_bytes())
    assert size < README_LIMIT, f"README.md is {size} bytes; move reference material into docs/"


def commands() -> list[tuple[list[str], object]]:
    """Every command of the CLI as (path of names, command), the root first."""
    import typer.main

    from dusty_cli.cli import app

    found = []

    def walk(command, path):
        found.append((path, command))
        for name, sub in sorted(getattr(command, "commands", {}).items()):
            if not getattr(sub, "hidden", False):
                walk(sub, [*path, name])

    walk(typer.main.get_command(app), [])
    return found


def section(text: str, heading: str) -> str:
    """The text under the heading ``heading`` (any level), up to the next heading of that level or higher."""
    match = re.search(rf"^(#+) {re.escape(heading)}[ \t]*$", text, re.M)
    assert match, f"no heading '{heading}'"
    level = len(match.group(1))
    rest = text[match.end() :]
    end = re.search(rf"^#{{1,{level}}} ", rest, re.M)
    return rest[: end.start()] if end else rest


def word(text: str, line: str) -> bool:
    """Does ``text`` appear in ``line`` as a whole word or flag (``--seed`` is not in ``--seeds``)?"""
    return re.search(rf"(?<![\w-]){re.escape(text)}(?![\w-])", line) is not None


def test_every_command_is_in_the_readme_table():
    table = section(README.read_text(encoding="utf-8"), "Commands")
    rows = [line for line in table.splitlines() if line.startswith("| `dusty ")]
    missing = []
    for path, _ in commands():
        if not path:
            continue
        rows_of = [row for row in rows if word(f"dusty {path[0]}", row)]
        if not any(all(word(name, row) for name in path[1:]) for row in rows_of):
            missing.append(" ".join(path))
    assert missing == []


def test_every_flag_is_in_its_commands_section():
    page = (ROOT / "docs" / "commands.md").read_text(encoding="utf-8")
    missing = []
    for path, command in commands():
        heading = f"dusty {path[0]}" if path else "Options of `dusty` itself"
        text = section(page, heading)
        for param in command.params:
            for flag in [*getattr(param, "opts", []), *getattr(param, "secondary_opts", [])]:
                if param.param_type_name == "option" and not getattr(param, "hidden", False):
                    if not word(flag, text):
                        missing.append(f"{' '.join(['dusty', *path])} {flag}")
    assert missing == []


def layout_tree(layout: str) -> set[str]:
    """The paths the code layout's tree lists, relative to dusty_cli/ (folders end in '/')."""
    block = re.search(r"^```text\ndusty_cli/\n(.*?)^```", layout, re.S | re.M)
    assert block is not None, "the code layout has no tree of dusty_cli/"
    listed, folder = set(), ""
    for line in block.group(1).splitlines():
        entry = re.match(r"^((?:[│ ]   )*)[├└]── (\S+)", line)
        assert entry is not None, f"not a line of the tree: {line!r}"
        depth, name = len(entry.group(1)) // 4, entry.group(2)
        if depth == 0:
            folder = name if name.endswith("/") else ""
            listed.add(name)
        else:
            assert depth == 1 and folder, f"nested too deep or outside a folder: {line!r}"
            listed.add(folder + name)
    return listed


def test_the_code_layout_lists_every_module_and_nothing_else():
    layout = section((ROOT / "docs" / "development.md").read_text(encoding="utf-8"), "Code layout")
    package = ROOT / "dusty_cli"
    modules = {p.relative_to(package).as_posix() for p in package.rglob("*.py") if "__pycache__" not in p.parts}
    folders = {
        f"{p.relative_to(package).as_posix()}/" for p in package.rglob("*") if p.is_dir() and p.name != "__pycache__"
    }
    # Every module and top-level folder is listed; a folder's __init__.py may be left to the folder's line.
    wanted = {m for m in modules if "/" not in m or not m.endswith("/__init__.py")}
    wanted |= {f for f in folders if f.count("/") == 1}
    listed = layout_tree(layout)
    assert sorted(wanted - listed) == [] and sorted(listed - modules - folders) == []


def yaml_blocks(path: Path) -> list[str]:
    return re.findall(r"^```yaml\n(.*?)^```", path.read_text(encoding="utf-8"), re.S | re.M)


@pytest.mark.parametrize(
    "path", [p for p in DOCUMENTS if any("rooms:" in b for b in yaml_blocks(p))], ids=lambda p: str(p.relative_to(ROOT))
)
def test_the_apartment_files_the_docs_show_load(path, tmp_path):
    from dusty_cli.model.apartment import load_apartment

    for number, block in enumerate(b for b in yaml_blocks(path) if "rooms:" in b):
        file = tmp_path / f"shown_{number}.yaml"
        file.write_text(block, encoding="utf-8")
        apartment = load_apartment(file)
        assert apartment.rooms and apartment.dusty and apartment.warnings == ()
