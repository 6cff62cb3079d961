"""``dusty train``: one run (or ``--seeds N`` runs) on an apartment, its table, routes and saved policy."""

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from dusty_cli.cli.options import (
    DEFAULT_POLICY,
    TRAINING_SETTINGS,
    ApartmentArg,
    CleanOpt,
    JsonOpt,
    KernelOpt,
    Routes,
    RoutesOpt,
    chart_content,
    check_plot,
    checked,
    clean_rule,
    command,
    output_name,
    plot_option,
    plot_output,
    say_chart,
    with_settings,
)
from dusty_cli.cli.output import console, interruptible, print_json, progress
from dusty_cli.learning.kernel_names import KernelName
from dusty_cli.reading.outputs import Output, check_outputs, write_outputs

if TYPE_CHECKING:
    from dusty_cli.model.apartment import Apartment

PlotOpt = Annotated[
    Path | None,
    plot_option(
        "Also draw the learning curve (with --seeds: every run and the median) as a chart: .svg, or .png with the "
        "png extra."
    ),
]


@with_settings(*TRAINING_SETTINGS)
def train_command(
    apartment: ApartmentArg,
    flags: dict[str, Any],
    seeds: Annotated[
        int | None,
        typer.Option(
            "--seeds",
            parser=checked("seeds"),
            help="Train N independent runs (streams spawned from --seed), at most 1,000,000, and compare them; "
            "saves nothing.",
        ),
    ] = None,
    kernel: KernelOpt = KernelName.AUTO,
    routes: RoutesOpt = Routes.AUTO,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            help="Where to save the trained policy.",
            parser=output_name("--out"),
            show_default=str(DEFAULT_POLICY),
        ),
    ] = None,
    no_save: Annotated[bool, typer.Option("--no-save", help="Save nothing (the saved policy stays as it is).")] = False,
    plot: PlotOpt = None,
    clean: CleanOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Train Q-learning on APARTMENT, print the normalized Q-table and routes, and save the policy.

    Settings come from the flags, then the file's training section, then the article's defaults.
    The result is compared with the exact solution (see 'dusty solve').
    """
    from dusty_cli.run import training
    from dusty_cli.text import lines, render

    err = console(stderr=True)
    check_plot(plot, apartment, chart="the learning curve", source_kind="apartment")
    saving = None
    if seeds is None and not no_save:
        saving = Output(out or DEFAULT_POLICY, "the policy", "--out", default=out is None)
    check_outputs([saving, plot_output(plot)], [(apartment, "apartment")])
    if seeds is not None:
        from dusty_cli.run import training_seeds

        with interruptible():
            seeds_report = training_seeds.train_seeds(
                apartment, flags, seeds, kernel=kernel, keep_curves=plot is not None, clean=clean_rule(clean)
            )
        write_outputs(chart(plot, seeds_report.apartment, seeds_report.curves or ()))
        lines.print_warnings(err, seeds_report.apartment)
        said(plot)
        if as_json:
            print_json(render.seeds_json(seeds_report))
        else:
            render.print_seeds(console(), seeds_report)
        return
    with progress(as_json) as bar, interruptible():
        report = training.train(apartment, flags, kernel=kernel, progress=bar, clean=clean_rule(clean))
    charts = chart(plot, report.apartment, [report.training.curve])
    if saving is not None:
        report = training.save(report, saving, charts)
    else:
        write_outputs(charts)
    lines.print_warnings(err, report.apartment)
    said(plot)
    if as_json:
        print_json(render.training_json(report, all_routes=routes == Routes.ALL))
    else:
        render.print_training(console(), report)


def chart(
    plot: Path | None, apartment: "Apartment", curves: Sequence[Sequence[tuple[int, float]]]
) -> list[tuple[Output, str | bytes]]:
    """The learning-curve chart of ``curves`` (one per run) as the ``--plot`` output; nothing without ``--plot``."""
    if plot is None:
        return []
    from dusty_cli.drawing.chart import curve_svg

    runs = f"{len(curves)} runs" if len(curves) > 1 else "learning curve"
    return [(Output(plot, "the chart", "--plot"), chart_content(plot, curve_svg(curves, f"{apartment.name}: {runs}")))]


def said(plot: Path | None) -> None:
    """Say on stderr where the chart went (nothing without --plot)."""
    if plot is not None:
        say_chart("train", "the learning curve", plot)


def register(app: typer.Typer) -> None:
    command(
        app,
        "train",
        "dusty train apartments/seven_rooms.yaml",
        "dusty train apartments/seven_rooms.yaml --epsilon 0.5 --epsilon-decay linear --until-converged",
        "dusty train apartments/five_rooms.yaml --seeds 20 --json",
    )(train_command)
