"""What ``dusty compare`` shows: one table, a row per learner, and the same as data for ``--json``.

Reads a ``run.CompareReport``; the Console is passed in, as everywhere in dusty.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from rich import box
from rich.console import Console
from rich.table import Table

from dusty_cli.model.settings import Learner
from dusty_cli.names import plural
from dusty_cli.text.lines import print_wrapped
from dusty_cli.text.render import min_median_max
from dusty_cli.text.summary import settings_text
from dusty_cli.text.tables import column_blocks, print_matrix

if TYPE_CHECKING:
    import numpy as np

    from dusty_cli.run import CompareReport


def spread(values: np.ndarray) -> dict[str, float]:
    """Min, median and max of an array of numbers, by name (for JSON)."""
    low, middle, high = min_median_max(values)
    return {"min": low, "median": middle, "max": high}


def _range(values: np.ndarray, digits: int = 4) -> str:
    low, _, high = min_median_max(values)
    return f"{low:,.{digits}f} – {high:,.{digits}f}"  # spaces: a narrow column wraps at the dash, not in a number


MEDIANS = ("optimal runs", "error vs own ref", "error vs Q*", "episodes", "return")
SPREADS = ("error vs own ref", "error vs Q*", "episodes", "return")


def compare_tables(console: Console, report: CompareReport) -> list[tuple[list[Table], str | None]]:
    """A row per learner: the medians over the runs (with the optimal runs), then the spreads (min – max).

    Each is split into column blocks where the console is too narrow, so every number is printed whole.
    """
    medians, spreads = [], []
    for runs in report.learners:
        middle = [min_median_max(values)[1] for values in (runs.max_error, runs.max_error_q_star, runs.mean_return)]
        medians.append(
            [
                f"{report.optimal_runs(runs)} of {report.count}",
                f"{middle[0]:.4f}",
                f"{middle[1]:.4f}",
                f"{min_median_max(runs.episodes_run)[1]:,.0f}",
                f"{middle[2]:.4f}",
            ]
        )
        spreads.append(
            [
                _range(runs.max_error),
                _range(runs.max_error_q_star),
                _range(runs.episodes_run, 0),
                _range(runs.mean_return),
            ]
        )
    learners = [runs.learner for runs in report.learners]

    def maker(columns: tuple[str, ...], rows: list[list[str]]) -> Callable[[str, int, int], Table]:
        return lambda name, start, stop: _table(name, learners, columns, rows, start, stop)

    return [
        column_blocks(console, title, len(columns), maker(columns, rows))
        for title, columns, rows in (
            ("Medians over the runs", MEDIANS, medians),
            ("Spread over the runs (min – max)", SPREADS, spreads),
        )
    ]


def _table(
    title: str, learners: list[str], columns: tuple[str, ...], rows: list[list[str]], start: int, stop: int
) -> Table:
    table = Table(box=box.SIMPLE_HEAD, show_edge=False, pad_edge=False, collapse_padding=True)
    table.title = title  # print_matrix prints it above the table
    table.add_column("learner", no_wrap=True)
    for column in columns[start:stop]:
        table.add_column(column, justify="right", min_width=max(len(word) for word in column.split()))
    for learner, row in zip(learners, rows):
        table.add_row(learner, *row[start:stop])
    return table


def print_compare(console: Console, report: CompareReport) -> None:
    """The text output of ``dusty compare``."""
    settings = report.settings
    shared = replace(settings, learner=Learner.Q)  # every learner runs them; the table names the learners
    print_wrapped(console, settings_text(report.apartment, shared, report.window))
    print_wrapped(
        console,
        f"{plural(report.count, 'run')} per learner, the same streams for each: SeedSequence({settings.seed})"
        f".spawn({report.count}); nothing saved.",
    )
    console.print()
    for index, (tables, left_out) in enumerate(compare_tables(console, report)):
        if index:
            console.print()
        print_matrix(console, tables, left_out)
    console.print()
    every = "every room that can reach dust" if report.cannot_reach else "every room"
    print_wrapped(
        console,
        f"Optimal runs: the greedy route is optimal (against Q*) from {every}. Errors: the largest "
        "difference of the final normalized table from the learner's own reference (own ref) and from Q*.",
    )
    for runs in report.learners:
        if runs.reference != "Q*":
            print_wrapped(console, f"{runs.learner}'s own reference: {runs.reference}.")
    print_wrapped(
        console,
        "Episodes: episodes run (fewer than the cap when --until-converged stopped early). Return: the "
        "discounted reward per training episode, gamma^(t-1) for dust found at move t, on average.",
    )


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
                "rooms": report.reaching_rooms,
                "cannot_reach": report.cannot_reach,
                "max_error": spread(runs.max_error),
                "max_error_q_star": spread(runs.max_error_q_star),
                "episodes_run": spread(runs.episodes_run),
                "mean_return": spread(runs.mean_return),
                "per_run": [runs.numbers(index) for index in range(report.count)],
            }
            for runs in report.learners
        ],
    }
