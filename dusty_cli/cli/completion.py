"""Dusty's zsh completion: a script that hands zsh the completions as data, so that zsh quotes what it inserts.

typer's zsh script evaluates the completions as zsh code inside single quotes, where a room name's
apostrophe (``children's room``) is lost. Dusty registers its own completion class for zsh instead,
with ``add_completion_class`` (the completion registry of the click that typer 0.29 carries inside it),
and makes ``--show-completion`` and ``--install-completion`` give its script for zsh. Bash, fish and
PowerShell keep typer's scripts.
"""

from __future__ import annotations

import os
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import typer
from typer._click.shell_completion import (  # typer 0.29 carries click; this is click's public completion API
    CompletionItem,
    ShellComplete,
    add_completion_class,
    split_arg_string,
)

WORDS_ENV = "_DUSTY_COMPLETE_WORDS"
"""The words of the command line up to the cursor, joined by spaces, as dusty's zsh script passes them."""

ZSH_SCRIPT = """\
#compdef %(prog_name)s

# dusty prints two lines a completion: the value, then its help ('_' for none). compadd quotes
# what it inserts (a space, an apostrophe), -U because dusty has matched the typed word already.
%(complete_func)s() {
  local -a lines described plain folders
  local value help
  lines=("${(@f)$(env %(words_var)s="${words[1,$CURRENT]}" %(complete_var)s=complete_zsh %(prog_name)s)}")
  if [[ -z ${lines[1]} ]]; then
    _files
    return
  fi
  for value help in "${lines[@]}"; do
    if [[ $value == */ ]]; then
      folders+=("$value")
    elif [[ $help == _ ]]; then
      plain+=("$value")
    else
      described+=("${value//:/\\\\:}:$help")
    fi
  done
  (( ${#described} )) && _describe -t values 'dusty' described -U
  (( ${#plain} )) && compadd -U -- "${plain[@]}"
  (( ${#folders} )) && compadd -U -S '' -- "${folders[@]}"
  return 0
}

if [[ $zsh_eval_context[-1] == loadautofunc ]]; then
  %(complete_func)s "$@"
else
  compdef %(complete_func)s %(prog_name)s
fi"""


class ZshCompletion(ShellComplete):
    """Completions for zsh as data: each a line with the value and a line with its help."""

    name = "zsh"
    source_template = ZSH_SCRIPT

    def source_vars(self) -> dict[str, Any]:
        return {
            "complete_func": self.func_name,
            "complete_var": self.complete_var,
            "prog_name": self.prog_name,
            "words_var": WORDS_ENV,
        }

    def get_completion_args(self) -> tuple[list[str], str]:
        line = os.environ.get(WORDS_ENV, "")
        words = split_arg_string(line)[1:]
        if words and not line.endswith(" "):
            return words[:-1], words[-1]
        return words, ""

    def format_completion(self, item: CompletionItem) -> str:
        help = " ".join(str(item.help or "").split()) or "_"
        return f"{' '.join(str(item.value).splitlines())}\n{help}"


def use_dusty_zsh_completion(group: Any) -> None:
    """Register dusty's zsh completion and give its script from ``--show-completion`` and
    ``--install-completion`` for zsh (typer registers its own classes each time it builds the command)."""
    add_completion_class(ZshCompletion, ZshCompletion.name)
    for param in group.params:
        if param.name in ("show_completion", "install_completion") and param.callback is not None:
            param.callback = for_zsh(param.callback, show=param.name == "show_completion")


def zsh_script(ctx: typer.Context) -> str:
    prog_name = ctx.find_root().info_name or "dusty"
    complete_var = "_{}_COMPLETE".format(prog_name.replace("-", "_").upper())
    return ZshCompletion(ctx.command, {}, prog_name, complete_var).source()


def for_zsh(callback: Callable[..., Any], show: bool) -> Callable[[typer.Context, Any, Any], Any]:
    """The ``callback`` of ``--show-completion`` (``show``) or ``--install-completion``, with dusty's script
    when the shell is zsh. Installing for zsh is typer's (``~/.zshrc`` loads ``~/.zfunc``), then dusty's
    script replaces typer's in ``~/.zfunc``."""

    def callback_for_zsh(ctx: typer.Context, param: Any, value: Any) -> Any:
        if not value or ctx.resilient_parsing or shell_of(value) != "zsh":
            return callback(ctx, param, value)
        if show:
            typer.echo(zsh_script(ctx))
            sys.exit(0)
        try:
            callback(ctx, param, value)
        except SystemExit as leaving:
            if leaving.code in (0, None):
                name = ctx.find_root().info_name or "dusty"
                (Path.home() / ".zfunc" / f"_{name}").write_text(zsh_script(ctx) + "\n", encoding="utf-8")
            raise
        return None

    return callback_for_zsh


def shell_of(value: Any) -> str | None:
    """The shell a completion option is for: its value, else the shell dusty runs in (as typer detects it)."""
    if isinstance(value, str):
        return value
    if os.environ.get("_TYPER_COMPLETE_TEST_DISABLE_SHELL_DETECTION"):
        return None
    import shellingham  # type: ignore[import-untyped]

    try:
        name, _ = shellingham.detect_shell()
    except shellingham.ShellDetectionFailure:
        return None
    return re.sub(r"[^a-z]", "", str(name).lower()) or None
