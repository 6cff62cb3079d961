"""``dusty sweep``: every apartment x settings x seed of a sweep file, on every core or a Dask cluster."""

import os
from pathlib import Path
from typing import Annotated

import typer

from dusty_cli.cli.options import (
    CleanOpt,
    JsonOpt,
    KernelOpt,
    check_plot,
    clean_rule,
    command,
    plot_option,
    write_chart,
)
from dusty_cli.cli.output import console, print_json
from dusty_cli.cli.process import Interrupted
from dusty_cli.errors import UsageError
from dusty_cli.learning.kernel_names import KernelName

SCHEDULER_ENV = "DUSTY_SCHEDULER"
"""``sweeps.engines.SCHEDULER_ENV`` (a test keeps them equal): the help needs it before any sweep module is imported."""

PlotOpt = Annotated[
    Path | None,
    plot_option(
        "Also draw the summary as a chart, per combination the runs' largest error: .svg, or .png with the png extra."
    ),
]


def sweep_command(
    sweep_file: Annotated[Path, typer.Argument(help="The sweep YAML file.", show_default=False, metavar="SWEEP")],
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            help="The results file (JSON Lines); runs already in it are skipped.",
            show_default="SWEEP's name with .results.jsonl, beside it",
        ),
    ] = None,
    jobs: Annotated[
        int | None,
        typer.Option("--jobs", "-j", min=1, max=4096, help="Local processes to run on.", show_default="every core"),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            envvar=SCHEDULER_ENV,
            show_default="run locally",
            help=f"Run on the Dask cluster of this scheduler (or set {SCHEDULER_ENV}); needs dusty[dask].",
        ),
    ] = None,
    kernel: KernelOpt = KernelName.AUTO,
    check: Annotated[
        bool, typer.Option("--check", help="Only check the sweep file and its apartments; run nothing.")
    ] = False,
    plot: PlotOpt = None,
    clean: CleanOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Train every apartment x settings combination x seed of a sweep file, on every core or a Dask cluster.

    Results stream to a JSON Lines file, one line per run, sorted by run key at the end; rerunning the
    command resumes where it stopped. A summary per settings combination is printed.
    """
    from dusty_cli import sweeps
    from dusty_cli.reading.files import Signalled
    from dusty_cli.text import sweep as render_sweep

    if scheduler is not None and not scheduler.strip():
        scheduler = None
    sweeps.check_engine(jobs, scheduler)
    if plot is not None and check:
        raise UsageError("--plot draws the results of a sweep, and --check runs none; leave one of them out")
    check_plot(plot, sweep_file, chart="the summary chart", source_kind="sweep")
    from dusty_cli.text.lines import print_warnings

    err = console(stderr=True)
    if check:
        checked = sweeps.sweep(sweep_file, out=out, check=True, clean=clean_rule(clean))
        for place in checked.plan.apartments:
            if place.warned is not None:
                print_warnings(err, place.warned)
        if as_json:
            print_json(render_sweep.sweep_check_json(checked))
        else:
            render_sweep.print_sweep_check(console(), checked)
        return
    from dusty_cli.text.progress import progress_bar, wanted

    try:
        with progress_bar(err, wanted(as_json, err.is_terminal, os.environ), label="sweep") as progress:
            report = sweeps.sweep(
                sweep_file,
                out=out,
                jobs=jobs,
                scheduler=scheduler,
                kernel=kernel,
                progress=progress,
                plot=plot,
                clean=clean_rule(clean),
            )
    except KeyboardInterrupt:
        raise Interrupted(sweeps.resume_message("interrupted")) from None
    except Signalled as caught:  # SIGTERM and the like: the same, with exit code 128 + N
        stopped = Interrupted(sweeps.resume_message(f"stopped by {caught.name}"))
        stopped.exit_code = 128 + caught.signum
        raise stopped from None
    for place in report.plan.apartments:
        if place.warned is not None:
            print_warnings(err, place.warned)
    if plot is not None:
        write_chart(plot, render_sweep.summary_svg(report))
        err.print(render_sweep.plot_line(report, str(plot)), soft_wrap=True)
    if as_json:
        print_json(render_sweep.sweep_json(report))
    else:
        render_sweep.print_sweep(console(), report)


def register(app: typer.Typer) -> None:
    command(
        app,
        "sweep",
        "dusty sweep sweeps/calibrate.yaml",
        "dusty sweep sweeps/calibrate.yaml --jobs 2 --json",
        "dusty sweep sweeps/calibrate.yaml --check",
        "dusty sweep sweeps/calibrate.yaml --plot summary.svg",
        "dusty sweep sweeps/calibrate.yaml --clean all",
        "dusty sweep sweeps/calibrate.yaml --scheduler tcp://scheduler:8786",
    )(sweep_command)
