"""The conventions of a well-made command line: init, shell completion."""

import os
import shutil
import subprocess
import sys

import pytest
from conftest import ROOT, copy_apartment

from dusty_cli.cli import app


def test_init_writes_a_commented_file_that_show_accepts_and_never_overwrites(runner, workdir):
    result = runner.invoke(app, ["init"])
    assert (result.exit_code, result.stdout) == (
        0,
        "Wrote apartment.yaml: 5 rooms, 4 doors. Check it with 'dusty show apartment.yaml'.\n",
    )
    text = (workdir / "apartment.yaml").read_text(encoding="utf-8")
    assert text.startswith("# yaml-language-server: $schema=") and text.count("\n# ") >= 5
    assert runner.invoke(app, ["show", "apartment.yaml"]).exit_code == 0
    (workdir / "apartment.yaml").write_text("mine", encoding="utf-8")
    again = runner.invoke(app, ["init"])
    assert (again.exit_code, again.stderr) == (
        1,
        "dusty: error: apartment.yaml: already exists; dusty init never overwrites a file, so choose another path\n",
    )
    assert (workdir / "apartment.yaml").read_text(encoding="utf-8") == "mine"
    assert sorted(p.name for p in workdir.iterdir()) == ["apartment.yaml"]  # no temp file left


def complete(runner, words: str) -> list[str]:
    env = {"_DUSTY_COMPLETE": "complete_bash", "COMP_WORDS": words, "COMP_CWORD": str(len(words.split()) - 1)}
    result = runner.invoke(app, [], env=env, prog_name="dusty")
    assert result.exit_code == 0, result.output
    return result.stdout.split()


def test_completion_offers_commands_options_apartment_files_and_rooms_of_the_saved_policy(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    assert complete(runner, "dusty tr") == ["train", "trace"]
    assert "--episodes" in complete(runner, f"dusty train {path} --epi")
    assert complete(runner, "dusty train apartments/sev") == ["apartments/seven_rooms.yaml"]
    assert complete(runner, "dusty train apa") == ["apartments/"]
    assert runner.invoke(app, ["train", path]).exit_code == 0
    assert complete(runner, "dusty route --from ki") == ["kitchen"]
    assert complete(runner, "dusty route --from b") == ["bathroom", "bedroom"]


def test_every_command_of_an_apartment_completes_its_file_show_included(runner, workdir):
    copy_apartment(workdir, "seven_rooms")
    for command in ("train", "solve", "show", "compare", "draw", "trace", "report"):
        assert complete(runner, f"dusty {command} apartments/sev") == ["apartments/seven_rooms.yaml"], command


def test_room_completion_reads_the_policy_given_with_policy(runner, workdir):
    path = copy_apartment(workdir, "five_rooms")
    assert runner.invoke(app, ["train", path, "--out", "elsewhere.json"]).exit_code == 0
    assert complete(runner, "dusty route --policy elsewhere.json --from ba") == ["bathroom"]
    assert complete(runner, "dusty route --from ba") == []  # the default policy is not there
    (workdir / "broken.json").write_text('{"rooms": ["bath', encoding="utf-8")
    assert complete(runner, "dusty route --policy broken.json --from ba") == []


def test_room_completion_without_a_policy_offers_nothing(runner, workdir):
    assert complete(runner, "dusty route --from ki") == []
    assert not os.path.exists(workdir / ".dusty")


def test_every_command_module_is_registered_in_the_order_of_the_help(runner):
    from pathlib import Path

    from dusty_cli import cli

    plumbing = {"__init__", "process", "options", "output", "completion"}
    modules = {p.stem for p in Path(cli.__file__).parent.glob("*.py")} - plumbing
    assert sorted(cli.COMMANDS) == sorted(modules)
    section = runner.invoke(app, ["--help"]).stdout.split("Commands:\n")[1].split("\n\n")[0]
    listed = [line.split()[0] for line in section.splitlines() if line.startswith("  ")]
    groups = ["generate"]  # click lists the groups of commands after the commands
    named = {"importmap": "import"}  # 'import' is a Python keyword, so its module has another name
    commands = [named.get(name, name) for name in cli.COMMANDS]
    assert listed == [name for name in commands if name not in groups] + groups


BASH_TAB = """
source "$1"
COMP_WORDS=("${@:2}")
COMP_CWORD=$(( $# - 2 ))
_dusty_completion dusty
for reply in "${COMPREPLY[@]}"; do
    printf '%s\\n' "$reply"
    eval "set -- $reply"  # the word the shell reads back from what the completion inserted
    printf 'read back: [%s] (%s word)\\n' "$*" "$#"
done
"""


def _completion_folder(runner, workdir):
    """A trained seven_rooms copy, a folder and a file whose names need quoting, and a ``dusty`` on a bin
    folder for a shell to run; returns the apartment's path and that bin folder."""
    path = copy_apartment(workdir, "seven_rooms")
    assert runner.invoke(app, ["train", path, "--episodes", "50"]).exit_code == 0
    (workdir / "my flats").mkdir()
    shutil.copy(workdir / path, workdir / "Ann's flat.yaml")
    bin_dir = workdir / "bin"
    bin_dir.mkdir()
    (bin_dir / "dusty").write_text(f'#!/bin/sh\nexec {sys.executable} -m dusty_cli "$@"\n', encoding="utf-8")
    (bin_dir / "dusty").chmod(0o755)
    return path, bin_dir


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_bash_completion_escapes_rooms_with_spaces_and_apostrophes_so_the_shell_reads_them_back(runner, workdir):
    _, bin_dir = _completion_folder(runner, workdir)
    env = {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}", "PYTHONPATH": str(ROOT)}
    env.pop("_DUSTY_COMPLETE", None)
    script = subprocess.run(
        [str(bin_dir / "dusty")], env={**env, "_DUSTY_COMPLETE": "source_bash"}, capture_output=True, text=True
    )
    assert script.returncode == 0 and "complete" in script.stdout, script.stderr
    (workdir / "completion.bash").write_text(script.stdout, encoding="utf-8")

    def tab(*words):
        done = subprocess.run(
            ["bash", "--norc", "-c", BASH_TAB, "tab", str(workdir / "completion.bash"), "dusty", *words],
            env=env,
            capture_output=True,
            text=True,
            cwd=workdir,
            timeout=60,
        )
        assert done.returncode == 0, done.stderr
        return done.stdout.splitlines()

    assert tab("route", "--from", "livi") == ["living\\ room", "read back: [living room] (1 word)"]
    assert tab("route", "--from", "chi") == ["children\\'s\\ room", "read back: [children's room] (1 word)"]
    assert tab("show", "my") == ["my\\ flats/", "read back: [my flats/] (1 word)"]
    assert tab("show", "Ann") == ["Ann\\'s\\ flat.yaml", "read back: [Ann's flat.yaml] (1 word)"]


ZSH_TAB = r"""
# Type "$2<TAB>" in an interactive zsh whose fpath holds the completion function _dusty (folder $1), then print
# the line zsh made and the last word of it as zsh reads it back.
zmodload zsh/zpty
zpty -b tab zsh -f -i
zpty -w tab "PS1=''; fpath=(${(q)1} \$fpath); autoload -Uz compinit; compinit -u -D"
zpty -w tab 'show-line() {
  local -a read=("${(@Q)${(z)BUFFER}}")
  zle -I; print -r -- "${:-LI}NE<$BUFFER> ${:-LA}ST<${read[-1]}> (${#read} words)${:-EN}D"; zle send-break
}; zle -N show-line; bindkey "^X" show-line'
zpty -w -n tab "$2"$'\t\C-x'
local out
zpty -r -m tab out '*LINE<*END*' || exit 1
print -r -- "LINE<${${out##*LINE<}%%END*}"
zpty -d tab
"""


@pytest.mark.skipif(shutil.which("zsh") is None, reason="needs zsh")
def test_zsh_completion_quotes_rooms_with_spaces_and_apostrophes_so_the_shell_reads_them_back(runner, workdir):
    path, bin_dir = _completion_folder(runner, workdir)
    home = workdir / "home"
    home.mkdir()
    env = {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}", "PYTHONPATH": str(ROOT), "HOME": str(home)}
    env.pop("_DUSTY_COMPLETE", None)
    # what --show-completion and --install-completion give for zsh is dusty's script, the one zsh asks to source
    source = subprocess.run(["dusty"], env={**env, "_DUSTY_COMPLETE": "source_zsh"}, capture_output=True, text=True)
    assert source.returncode == 0 and "compadd" in source.stdout, source.stderr
    no_detection = {**env, "_TYPER_COMPLETE_TEST_DISABLE_SHELL_DETECTION": "1"}
    shown = subprocess.run(["dusty", "--show-completion", "zsh"], env=no_detection, capture_output=True, text=True)
    assert (shown.returncode, shown.stdout) == (0, source.stdout), shown.stderr
    installed = subprocess.run(
        ["dusty", "--install-completion", "zsh"], env=no_detection, capture_output=True, text=True
    )
    assert installed.returncode == 0 and "zsh completion installed in" in installed.stdout, installed.stderr
    assert (home / ".zfunc" / "_dusty").read_text(encoding="utf-8") == source.stdout
    assert "fpath+=~/.zfunc" in (home / ".zshrc").read_text(encoding="utf-8")

    def tab(line):
        done = subprocess.run(
            ["zsh", "-f", "-c", ZSH_TAB, "tab", str(home / ".zfunc"), line],
            env={**env, "TERM": "dumb"},
            capture_output=True,
            text=True,
            cwd=workdir,
            timeout=60,
        )
        assert done.returncode == 0, done.stdout + done.stderr
        return done.stdout.strip()

    assert tab(f"dusty route {path} --from chil") == (
        f"LINE<dusty route {path} --from children\\'s\\ room > LAST<children's room> (5 words)"
    )
    assert tab("dusty route --from livi") == "LINE<dusty route --from living\\ room > LAST<living room> (4 words)"
    assert tab("dusty show my") == "LINE<dusty show my\\ flats/> LAST<my flats/> (3 words)"
    assert tab("dusty show Ann") == "LINE<dusty show Ann\\'s\\ flat.yaml > LAST<Ann's flat.yaml> (3 words)"
    assert tab("dusty tra") == "LINE<dusty tra> LAST<tra> (2 words)"  # train and trace: zsh lists them
    assert tab("dusty route --js") == "LINE<dusty route --json > LAST<--json> (3 words)"
