"""``dusty report``: one training run as one self-contained, offline HTML page."""

from pathlib import Path
from typing import Annotated, Any

import typer

from dusty_cli.cli.options import (
    DEFAULT_POLICY,
    TRAINING_SETTINGS,
    ApartmentArg,
    CleanOpt,
    KernelOpt,
    checked,
    clean_rule,
    command,
    output_name,
    with_settings,
)
from dusty_cli.cli.output import console, interruptible, progress
from dusty_cli.errors import DustyError, UsageError
from dusty_cli.learning.kernel_names import KernelName
from dusty_cli.reading.outputs import Output, check_outputs


def check_out(out: Path, apartment: Path, policy: Output | None) -> None:
    """Refuse a page name that is not .html, and every output that cannot or must not be written
    (``outputs.check_outputs``: the apartment itself, a folder, the policy's own file), before training."""
    if out.suffix.lower() not in (".html", ".htm"):
        raise UsageError(f"--out {out}: the report is an HTML page; end the name with .html")
    check_outputs([Output(out, "the page", "--out"), policy], [(apartment, "apartment")])


@with_settings(*TRAINING_SETTINGS)
def report_command(
    apartment: ApartmentArg,
    flags: dict[str, Any],
    out: Annotated[Path, typer.Option("--out", help="Where to write the page.", parser=output_name("--out"))] = Path(
        "run.html"
    ),
    seeds: Annotated[
        int | None,
        typer.Option(
            "--seeds",
            parser=checked("seeds"),
            help="Also train N runs (streams spawned from --seed) and draw every run's learning curve and their median.",
        ),
    ] = None,
    kernel: KernelOpt = KernelName.AUTO,
    policy: Annotated[
        Path | None,
        typer.Option(
            "--policy",
            help="Where to save the trained policy.",
            parser=output_name("--policy"),
            show_default=str(DEFAULT_POLICY),
        ),
    ] = None,
    no_save: Annotated[bool, typer.Option("--no-save", help="Save no policy (the saved one stays as it is).")] = False,
    clean: CleanOpt = None,
) -> None:
    """Train on APARTMENT as 'dusty train' does and write the run as one offline HTML page.

    The page holds the run's settings, the command that makes it again and the verdict; the drawing
    (hover a room for its values, click it for its route); a rollout player; the first episodes move
    by move; the learning curve; the learned-vs-exact table and the normalized Q-table. Above 1,000
    rooms it keeps the drawing, the curve and the verdict. It asks no network for anything.
    """
    from dusty_cli.drawing.html import page
    from dusty_cli.reading.files import cannot_write, write_atomic
    from dusty_cli.run import report as reporting
    from dusty_cli.text import lines
    from dusty_cli.text.messages import wrote_report_text
    from dusty_cli.text.trace import page_words

    saving = None if no_save else Output(policy or DEFAULT_POLICY, "the policy", "--policy", default=policy is None)
    check_out(out, apartment, saving)
    with progress(False) as bar, interruptible():
        made = reporting.report(
            apartment,
            flags,
            out=out,
            seeds=seeds,
            kernel=kernel,
            save_to=None if saving is None else saving.path,
            progress=bar,
            clean=clean_rule(clean),
        )
    lines.print_warnings(console(stderr=True), made.trained.apartment)
    try:
        write_atomic(out, page(made, page_words(made)))
    except OSError as error:
        raise DustyError(cannot_write(out, "the page", error, "choose another place with --out")) from None
    console().print(wrote_report_text(str(out), made.trained), highlight=False, soft_wrap=True)


def register(app: typer.Typer) -> None:
    command(
        app,
        "report",
        "dusty report apartments/seven_rooms.yaml --out run.html",
        "dusty report apartments/five_rooms.yaml --epsilon 0.5 --seeds 10 --out five.html --no-save",
    )(report_command)
