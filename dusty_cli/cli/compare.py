"""``dusty compare``: several learners on one apartment, each over the same spawned streams, in one table."""

from pathlib import Path
from typing import Annotated, Any

import typer

from dusty_cli.cli.options import (
    TRAINING_SETTINGS,
    ApartmentArg,
    CleanOpt,
    JsonOpt,
    KernelOpt,
    chart_content,
    check_plot,
    checked,
    clean_rule,
    command,
    plot_option,
    say_chart,
    with_settings,
)
from dusty_cli.cli.output import console, interruptible, print_json
from dusty_cli.errors import UsageError
from dusty_cli.learning.kernel_names import KernelName
from dusty_cli.reading.outputs import Output, write_outputs

PlotOpt = Annotated[
    Path | None,
    plot_option(
        "Also draw every learner's median learning curve, overlaid on one chart: .svg, or .png with the png extra."
    ),
]


def learner_list(text: str) -> tuple[str, ...]:
    """``--learners q,sarsa``: each name once, each one a learner."""
    from dusty_cli.model.settings import LEARNERS

    names = tuple(name.strip() for name in text.split(",") if name.strip())
    if not names:
        raise UsageError(f"--learners names no learner; give some of {','.join(LEARNERS)}")
    for name in names:
        if name not in LEARNERS:
            raise UsageError(f"--learners names an unknown learner '{name}'; use some of {','.join(LEARNERS)}")
        if names.count(name) > 1:
            raise UsageError(f"--learners names '{name}' twice; name each learner once")
    return names


@with_settings(*(name for name in TRAINING_SETTINGS if name != "learner"))
def compare_command(
    apartment: ApartmentArg,
    flags: dict[str, Any],
    learners: Annotated[
        str, typer.Option("--learners", help="The learners to compare, separated by commas.")
    ] = "q,sarsa,expected-sarsa,double-q",
    seeds: Annotated[
        int,
        typer.Option(
            "--seeds",
            parser=checked("seeds"),
            help="Runs per learner, on streams spawned from --seed (the same for every learner), at most 1,000,000.",
        ),
    ] = 10,
    kernel: KernelOpt = KernelName.AUTO,
    plot: PlotOpt = None,
    clean: CleanOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Train several learners on APARTMENT, each on the same N streams, and compare them in one table.

    Per learner: runs whose greedy route is optimal from every room, the final largest error against
    the table it converges to and against Q*, the episodes run and the mean return per episode.
    Saves nothing.
    """
    from dusty_cli.run import comparing
    from dusty_cli.text.compare import compare_json, print_compare
    from dusty_cli.text.lines import print_warnings

    names = learner_list(learners)
    check_plot(plot, apartment, chart="the learning curve", source_kind="apartment")
    with interruptible():
        report = comparing.compare_learners(
            apartment, flags, names, seeds, kernel=kernel, keep_curves=plot is not None, clean=clean_rule(clean)
        )
    if plot is not None:
        from dusty_cli.drawing.chart import learners_svg

        svg = learners_svg(
            [(r.learner, r.curves or ()) for r in report.learners], f"{report.apartment.name}: {seeds} runs per learner"
        )
        write_outputs([(Output(plot, "the chart", "--plot"), chart_content(plot, svg))])
    print_warnings(console(stderr=True), report.apartment)
    if plot is not None:
        say_chart("compare", "the learners' learning curves", plot)
    if as_json:
        print_json(compare_json(report))
    else:
        print_compare(console(), report)


def register(app: typer.Typer) -> None:
    command(
        app,
        "compare",
        "dusty compare apartments/seven_rooms.yaml",
        "dusty compare apartments/seven_rooms.yaml --learners q,sarsa --seeds 20 --epsilon 0.2",
        "dusty compare apartments/five_rooms.yaml --until-converged --alpha-decay exponential --json",
    )(compare_command)
