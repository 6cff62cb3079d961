"""What several commands share, written once: the APARTMENT argument, ``--json``, ``--kernel``,
``--routes``, ``--plot``, the settings options (built from ``Settings``' fields), and how a command
is registered (its usage line and its Examples section).
"""

from __future__ import annotations

import functools
import inspect
import os
import re
from collections.abc import Callable
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer
from typer.core import TyperCommand

from dusty_cli.cli.process import parameter_infos
from dusty_cli.errors import UsageError
from dusty_cli.learning.kernel_names import KernelName
from dusty_cli.model.settings import CHOICES, DEFAULTS, DOCS
from dusty_cli.reading.outputs import Output, check_outputs, write_outputs
from dusty_cli.run.limits import ROUTES_ROOMS

DEFAULT_POLICY = Path(".dusty/policy.json")
"""Where ``train`` saves the policy and ``route`` and ``draw`` read it, relative to the current directory."""

Command = TypeVar("Command", bound=Callable[..., Any])


class DustyCommand(TyperCommand):
    """A command whose usage line names its arguments in plain words (``dusty train [OPTIONS] APARTMENT``)
    and whose help shows every default one way, ``[default: …]``."""

    def get_help(self, ctx: Any) -> str:  # a click Context (typer brings its own click)
        return re.sub(r"\[default:(\s+)\(([^)]*)\)([;\]])", r"[default:\1\2\3", super().get_help(ctx))

    def format_options(self, ctx: Any, formatter: Any) -> None:
        """The Arguments and Options sections, each argument named once by its plain word (``APARTMENT``, not
        typer's ``APARTMENT <path>``); an option's value is named by ``METAVARS``."""
        sections: dict[str, list[tuple[str, str]]] = {"argument": [], "option": []}
        for param in self.get_params(ctx):
            record = param.get_help_record(ctx)
            if record is None or param.param_type_name not in sections:
                continue
            if param.param_type_name == "argument":
                record = (str(param.metavar or param.name.upper()).strip("[]"), record[1])
            sections[param.param_type_name].append(record)
        for title, kind in (("Arguments", "argument"), ("Options", "option")):
            if sections[kind]:
                with formatter.section(title):
                    formatter.write_dl(sections[kind])

    def collect_usage_pieces(self, ctx: Any) -> list[str]:
        pieces = [self.options_metavar] if self.options_metavar else []
        for param in self.get_params(ctx):
            if param.param_type_name == "argument":
                name = str(param.metavar or getattr(param, "human_readable_name", param.name))
                pieces.append(name if param.required else f"[{name.strip('[]')}]")
        return pieces


def examples_epilog(*examples: str) -> str:
    """A help's Examples section listing ``examples``, one per line."""
    examples_text = "\n".join(f"  {example}" for example in examples)
    return f"Examples:\n\n\b\n{examples_text}"  # \b: click keeps the lines


def command(group: typer.Typer, name: str, *examples: str) -> Callable[[Command], Command]:
    """Register a command on ``group``; its help ends with an Examples section listing ``examples``."""
    return group.command(name, cls=DustyCommand, epilog=examples_epilog(*examples))


METAVARS = {
    **dict.fromkeys(("--out", "--policy", "--plot"), "FILE"),
    **dict.fromkeys(
        ("--seeds", "--seed", "--episodes", "--max-steps", "--check-every", "--moves", "--repeat", "--jobs"), "N"
    ),
    **dict.fromkeys(("--dusty", "--floors", "--rooms-per-floor", "--rooms", "--extra-doors"), "N"),
    **dict.fromkeys(("--alpha", "--gamma", "--epsilon", "--epsilon-min", "--alpha-min", "--tol"), "NUMBER"),
    **dict.fromkeys(("--epsilon-decay", "--alpha-decay"), "SCHEDULE"),
    **dict.fromkeys(("--resolution", "--door-width"), "METRES"),
    **dict.fromkeys(("--from", "--dust", "--dusty-room", "--tour-from"), "ROOM"),
    "--clean": "RULE",
    "--learner": "LEARNER",
    "--learners": "LEARNERS",
    "--kernel": "KERNEL",
    "--routes": "WHICH",
    "--walk": "ROOMS",
    "--dust-at": "X,Y",
    "--cells": "SIZE",
    "--name": "NAME",
    "--scheduler": "ADDRESS",
}
"""The one name of each option's value, in every command's help: plain upper-case words."""


def plain_metavars(typer_app: typer.Typer) -> None:
    """Name every option's value by ``METAVARS`` (the same option, the same word, in every command), when the
    commands are registered: typer reads each parameter's ParameterInfo when it builds the command."""
    from typer.models import OptionInfo

    for info in parameter_infos(typer_app, OptionInfo):
        # under Annotated, typer reads a first argument '--out' as the declaration
        decls = [*(info.param_decls or ()), *([info.default] if isinstance(info.default, str) else [])]
        flags = [decl.split("/")[0] for decl in decls if decl.startswith("--")]
        if flags and flags[0] in METAVARS:
            info.metavar = METAVARS[flags[0]]


# ----------------------------------------------------------------------------
# The settings options


def checked(name: str) -> Callable[[str], Any]:
    """A parser for a setting's flag that checks the text typed with the setting's own rule, so that
    '--seed 1.5' or '--alpha x' get the message stating the valid range."""

    def parse(text: str) -> Any:
        from dusty_cli.errors import SettingsError
        from dusty_cli.model.settings import check_setting

        try:
            return check_setting(name, as_number(text) if isinstance(text, str) else text)
        except SettingsError as error:
            raise typer.BadParameter(str(error)) from None

    return parse


def as_number(text: str) -> Any:
    """The int or float a flag's text spells, else the text unchanged (also for an integer too long
    to convert, which the setting's check then refuses by its number of digits)."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            if kind is int and text.strip().lstrip("+-").isdigit():
                return text.strip()
    return text


def flag(name: str) -> str:
    """The flag of setting ``name``: ``--max-steps`` for ``max_steps``."""
    return "--" + name.replace("_", "-")


def setting_option(name: str) -> Any:
    """The typed option of setting ``name``: its help, default and check come from ``dusty_cli.model.settings``."""
    default = getattr(DEFAULTS, name)
    if name in CHOICES:
        values = [str(value) for value in CHOICES[name]]
        listed = all(value in DOCS[name] for value in values)
        help = DOCS[name] if listed else f"{DOCS[name]} One of: {', '.join(values)}."
        option = typer.Option(flag(name), help=help, parser=checked(name))
        return Annotated[CHOICES[name], option]
    if isinstance(default, bool):
        return Annotated[bool, typer.Option(f"{flag(name)}/--no-{flag(name)[2:]}", help=DOCS[name])]
    kind = int if name in ("episodes", "max_steps", "seed", "check_every") else float
    option = typer.Option(flag(name), help=DOCS[name], parser=checked(name), show_default=default is not None)
    return Annotated[kind | None, option]


def given(context: typer.Context, name: str) -> bool:
    """Was option ``name`` typed (or set from the environment), rather than left at its default?"""
    source = context.get_parameter_source(name)
    # typer brings its own copy of click: take the enum from the value, and compare members, not names.
    return source is not None and source is not type(source).DEFAULT


def with_settings(*names: str) -> Callable[[Callable[..., None]], Callable[..., None]]:
    """Add an option per setting in ``names`` to a command, handed to it as ``flags``.

    An option shows the setting's default in its help; a flag left out is None in ``flags`` (click's
    parameter source tells), so the apartment file's training section can decide it.
    """

    def decorate(command: Callable[..., None]) -> Callable[..., None]:
        signature = inspect.signature(command)
        kept = [p for p in signature.parameters.values() if p.name != "flags"]
        added = [
            inspect.Parameter(
                name, inspect.Parameter.KEYWORD_ONLY, default=getattr(DEFAULTS, name), annotation=setting_option(name)
            )
            for name in names
        ]
        context = inspect.Parameter("_context", inspect.Parameter.POSITIONAL_OR_KEYWORD, annotation=typer.Context)

        @functools.wraps(command)
        def wrapper(_context: typer.Context, **kwargs: Any) -> None:
            values = {name: kwargs.pop(name) for name in names}
            flags = {name: value if given(_context, name) else None for name, value in values.items()}
            command(flags=flags, **kwargs)

        new_signature = signature.replace(parameters=[context, *kept, *added])
        wrapper.__signature__ = new_signature  # type: ignore[attr-defined]  # inspect.signature reads it; typing declares no such attribute
        wrapper.__annotations__ = {p.name: p.annotation for p in new_signature.parameters.values()}
        return wrapper

    return decorate


TRAINING_SETTINGS = tuple(DOCS)
"""Every setting of a training run, in ``Settings``' order (the order of the options in the help)."""


# ----------------------------------------------------------------------------
# Arguments and options


class Routes(StrEnum):
    """Which routes a big apartment's output lists."""

    AUTO = "auto"
    ALL = "all"


COMPLETE_ENV = "_DUSTY_COMPLETE"
"""What dusty's completion scripts set when they ask for completions: ``complete_bash``, ``complete_zsh``, ..."""


def as_typed(values: list[str]) -> list[str]:
    """Completions as the shell must insert them. Bash inserts a completion as it is, so a name with a
    space or an apostrophe is escaped (``children\\'s\\ room``) to stay one word; zsh quotes what it
    inserts itself (dusty's zsh script, ``dusty_cli.cli.completion``, hands it the values as they are)."""
    if os.environ.get(COMPLETE_ENV) != "complete_bash":
        return values
    return [re.sub(r"([^\w./:@%+=,~-])", r"\\\1", value) for value in values]


def complete_apartment(incomplete: str) -> list[str]:
    """Apartment files (``.yaml``, ``.yml``) and folders that start like ``incomplete``."""
    folder, _, stem = incomplete.rpartition("/")
    base = Path(folder or ".")
    try:
        entries = sorted(base.iterdir())
    except OSError:
        return []
    found = []
    for entry in entries:
        if not entry.name.startswith(stem) or (entry.name.startswith(".") and not stem.startswith(".")):
            continue
        shown = f"{folder}/{entry.name}" if folder else entry.name
        if entry.is_dir():
            found.append(shown + "/")
        elif entry.suffix in (".yaml", ".yml"):
            found.append(shown)
    return as_typed(found)


def apartment_argument(help: str = "The apartment YAML file.") -> Any:
    """The APARTMENT argument (with completion of apartment files), with ``help``: ``Annotated[Path, ...]``."""
    return typer.Argument(help=help, show_default=False, metavar="APARTMENT", autocompletion=complete_apartment)


ApartmentArg = Annotated[Path, apartment_argument()]
RoutesOpt = Annotated[
    Routes,
    typer.Option(
        "--routes",
        help=f"auto: every route up to {ROUTES_ROOMS} rooms (a few above); all: every route at any size.",
    ),
]


def json_option(help: str = "Print the result as JSON instead of text.") -> Any:
    """The ``--json`` switch, with ``help``: ``Annotated[bool, ...]``."""
    return typer.Option("--json", help=help)


JsonOpt = Annotated[bool, json_option()]
KernelOpt = Annotated[
    KernelName,
    typer.Option(
        "--kernel", help="Training loop: python, compiled (needs dusty[fast]) or auto. Results are identical."
    ),
]


def output_name(flag: str) -> Callable[[str | Path], Path]:
    """A parser for an output flag that keeps what was typed: an empty name, or one ending in '/'
    (which ``Path`` would quietly drop), is refused (``outputs.check_name``)."""

    def parse(text: str | Path) -> Path:
        from dusty_cli.reading.outputs import check_name

        if isinstance(text, Path):  # a default, not typed
            return text
        check_name(text, flag)
        return Path(text)

    return parse


def plot_option(help: str) -> Any:
    """The ``--plot FILE`` option (.svg, or .png with the png extra), with ``help`` saying what its chart shows;
    see ``check_plot``.
    A command declares ``Annotated[Path | None, plot_option("...")]``."""
    return typer.Option("--plot", show_default=False, help=help, parser=output_name("--plot"))


def plot_output(plot: Path | None) -> Output | None:
    """The ``--plot`` chart as an output (None without ``--plot``)."""
    return None if plot is None else Output(plot, "the chart", "--plot")


def check_plot(plot: Path | None, source: Path, *, chart: str, source_kind: str) -> None:
    """Refuse a --plot name that is neither .svg nor .png (PNG needs the png extra), or that is the input
    file, or that cannot be written, before anything runs (``outputs.check_outputs``). ``chart`` names what
    is drawn ('the learning curve'), ``source_kind`` the input ('apartment')."""
    if plot is None:
        return
    suffix = plot.suffix.lower()
    if suffix not in (".svg", ".png"):
        raise UsageError(f"--plot {plot}: {chart} is written as SVG or PNG; end the name with .svg or .png")
    if suffix == ".png":
        from dusty_cli.drawing.png import require

        require()
    check_outputs([plot_output(plot)], [(source, source_kind)])


def chart_content(plot: Path, svg: str) -> str | bytes:
    """A --plot chart as its file holds it: the SVG, or the PNG drawn from it for a .png name."""
    if plot.suffix.lower() != ".png":
        return svg
    from dusty_cli.drawing.png import render_png

    return render_png(svg)


def say_chart(command: str, chart: str, plot: Path) -> None:
    """Say on stderr where a --plot chart went, as ``dusty draw`` does: 'dusty train: drew the learning
    curve to curve.svg'."""
    from dusty_cli.cli.output import console
    from dusty_cli.names import printable
    from dusty_cli.text.messages import chart_text

    console(stderr=True).print(printable(chart_text(command, chart, str(plot))), markup=False, soft_wrap=True)


def write_chart(plot: Path, svg: str) -> None:
    """Write a --plot chart (SVG, or PNG by its name), atomically."""
    write_outputs([(Output(plot, "the chart", "--plot"), chart_content(plot, svg))])


def missing_policy_hint(path: Path) -> str:
    """The message for a policy file that is not there: which command makes one."""
    from dusty_cli.text.messages import missing_policy_text

    examples = sorted(Path("apartments").glob("*.yaml")) or sorted(Path(".").glob("*.yaml"))
    return missing_policy_text(str(path), str(examples[0]) if examples else None, path == DEFAULT_POLICY)


class Clean(StrEnum):
    """When an episode ends: at the first dust (the file's rule unless it says ``clean: all``) or once all is clean."""

    FIRST = "first"
    ALL = "all"


CleanOpt = Annotated[
    Clean | None,
    typer.Option(
        "--clean",
        help="first: an episode ends at the first dust found; all: once every dusty room is clean (a tour). "
        "Default: the file's 'clean', else first.",
        show_default=False,
    ),
]


def clean_rule(clean: Clean | None) -> str | None:
    """The rule ``--clean`` asks for, as the run layer takes it (None: the file's)."""
    return clean.value if clean is not None else None
