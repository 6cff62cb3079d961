"""What ``dusty compare`` shows: one table, a row per learner, and the same as data for ``--json``.

Reads a ``run.CompareReport``; the Console is passed in, as everywhere in dusty.
"""

from __future__ import annotations

import statistics
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from rich import box
from rich.console import Console
from rich.table import Table
from rich.text import Text

from dusty_cli.render import plural, settings_text

if TYPE_CHECKING:
    from dusty_cli.run import CompareReport


def spread(values) -> dict[str, float]:
    """Min, median and max of an array of numbers."""
    return {"min": float(values.min()), "median": float(statistics.median(values.tolist())), "max": float(values.max())}


def _errors(values) -> str:
    low, middle, high = spread(values).values()
    return f"{middle:.4f} ({low:.4f}–{high:.4f})"


def _episodes(values) -> str:
    low, middle, high = spread(values).values()
    return f"{middle:,.0f} ({low:,.0f}–{high:,.0f})" if low != high else f"{middle:,.0f}"


def compare_table(report: CompareReport) -> Table:
    """A row per learner: optimal runs, final errors against its own reference and against Q*, episodes, return."""
    table = Table(box=box.SIMPLE_HEAD, show_edge=False, pad_edge=False)
    table.add_column("learner")
    table.add_column("optimal runs", justify="right")
    table.add_column("error vs own reference", justify="right")
    table.add_column("error vs Q*", justify="right")
    table.add_column("episodes run", justify="right")
    table.add_column("return per episode", justify="right")
    for runs in report.learners:
        table.add_row(
            runs.learner,
            f"{report.optimal_runs(runs)} of {report.count}",
            _errors(runs.max_error),
            _errors(runs.max_error_q_star),
            _episodes(runs.episodes_run),
            _errors(runs.mean_return),
        )
    return table


def print_compare(console: Console, report: CompareReport) -> None:
    """The text output of ``dusty compare``."""
    settings = report.settings
    shared = replace(settings, learner="q")  # every learner runs them; the table names the learners
    console.print(Text(settings_text(report.apartment, shared, report.window)), soft_wrap=True)
    console.print(
        Text(f"{plural(report.count, 'run')} per learner, the same streams for each: SeedSequence({settings.seed})"
             f".spawn({report.count}); nothing saved."),
        soft_wrap=True,
    )  # fmt: skip
    console.print()
    console.print(compare_table(report))
    console.print()
    every = "every room that can reach dust" if report.cannot_reach else "every room"
    console.print(
        Text(f"Each cell is the median over the runs, with (min–max). Optimal runs: the greedy route is optimal "
             f"(against Q*) from {every}. Errors: the largest difference of the final normalized table."),
        soft_wrap=True,
    )  # fmt: skip
    for runs in report.learners:
        if runs.reference != "Q*":
            console.print(Text(f"{runs.learner}'s own reference: {runs.reference}."), soft_wrap=True)
    console.print(
        Text("Return per episode: the discounted reward the training episodes earned, gamma^(t-1) for dust found at "
             "move t, on average."),
        soft_wrap=True,
    )  # fmt: skip


def compare_json(report: CompareReport) -> dict[str, Any]:
    """The object ``dusty compare --json`` prints: each learner's summary and every run."""
    settings = {name: value for name, value in report.settings.as_dict().items() if name != "learner"}
    return {
        "apartment": report.apartment.name,
        "rooms": list(report.apartment.rooms),
        "settings": settings,
        "slip": report.apartment.slip if isinstance(report.apartment.slip, float) else list(report.apartment.slip),
        "spawned_from": report.settings.seed,
        "runs": report.count,
        "learners": [
            {
                "learner": runs.learner,
                "reference": runs.reference,
                "optimal_runs": report.optimal_runs(runs),
                "rooms": report.rooms,
                "cannot_reach": report.cannot_reach,
                "max_error": spread(runs.max_error),
                "max_error_q_star": spread(runs.max_error_q_star),
                "episodes_run": spread(runs.episodes_run),
                "mean_return": spread(runs.mean_return),
                "per_run": [runs.run(index) for index in range(report.count)],
            }
            for runs in report.learners
        ],
    }
