"""What ``dusty sweep`` prints: the summary table per settings combination, the plan of ``--check``, their JSON.

Renderers read the sweep's ``SweepReport`` and write through the Console they are given.
Nothing here depends on timings, so the same sweep prints the same bytes whatever engine ran it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from rich.console import Console
from rich.table import Table
from rich.text import Text

from dusty_cli.names import plural, printable
from dusty_cli.sweeps import CombinationSummary, SweepPlan, SweepReport
from dusty_cli.text.tables import column_blocks, print_matrix


def _value(value: Any) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)


def _number(value: float | None, digits: int = 4) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _count(value: float | None) -> str:
    return "-" if value is None else f"{value:g}"


def plan_text(report: SweepReport) -> str:
    """One line: how many apartments, combinations and seeds, and the runs they make."""
    plan = report.plan
    apartments, combinations = len(plan.apartments), len(plan.combinations)
    text = (
        f"Sweep {plan.source}: {plural(apartments, 'apartment')} x {plural(combinations, 'combination')} "
        f"x {plural(plan.seeds, 'seed')} = {plural(plan.runs, 'run')}"
    )
    if plan.duplicates:
        text += f" ({plural(plan.duplicates, 'apartment')} listed twice, run once)"
    return text + "."


def print_sweep_check(console: Console, report: SweepReport) -> None:
    """``dusty sweep --check``: what the file was understood to ask for; nothing ran."""
    plan = report.plan
    console.print(_line(plan_text(report)), soft_wrap=True)
    columns = ("from", "rooms", "doors", "sha256")
    rows = [
        (
            printable(place.name),
            [
                printable((place.path if place.path is not None else place.generated) or ""),
                str(place.rooms),
                str(place.doors),
                place.digest[:12],
            ],
        )
        for place in plan.apartments
    ]
    _print_table(console, "Apartments", "apartment", columns, rows, right=("rooms", "doors"))
    if plan.swept:
        console.print(
            _line("Settings swept (the rest come from each apartment file, then the defaults):"), soft_wrap=True
        )
        for name, values in zip(plan.swept, plan.values):
            console.print(_line(f"  {name}: {', '.join(_value(value) for value in values)}"), soft_wrap=True)
    else:
        console.print(
            _line("No settings swept: each apartment file's training section, then the defaults."), soft_wrap=True
        )
    console.print(
        _line(f"Results: {report.results} holds {report.skipped} of the {plan.runs} runs; nothing was run."),
        soft_wrap=True,
    )


def _varying(plan: SweepPlan) -> list[str]:
    """The swept settings with more than one value (the others are the same in every combination)."""
    return [name for name, values in zip(plan.swept, plan.values) if len(values) > 1]


def print_sweep(console: Console, report: SweepReport) -> None:
    """``dusty sweep``: the plan, then one row per combination, then where the results are."""
    plan = report.plan
    console.print(_line(plan_text(report)), soft_wrap=True)
    skipped = f"{report.skipped} {'was' if report.skipped == 1 else 'were'} in the results file already"
    console.print(_line(f"Ran {plural(report.ran, 'run')}; {skipped}."), soft_wrap=True)
    varying = _varying(plan)
    fixed = [name for name in plan.swept if name not in varying]
    if fixed:
        console.print(
            _line(
                "In every combination: "
                + ", ".join(f"{name}={_value(plan.combinations[0][name])}" for name in fixed)
                + "."
            ),
            soft_wrap=True,
        )
    columns = (*varying, "optimal", "max error", "min-max", "episodes")
    rows = []
    for number, summary in enumerate(report.summary or (), start=1):
        spread = "-" if summary.runs == 0 else f"{_number(summary.max_error_min)}-{_number(summary.max_error_max)}"
        cells = [
            *(_value(summary.settings[name]) for name in varying),
            f"{summary.optimal_runs}/{summary.runs}",
            _number(summary.max_error_median),
            spread,
            _count(summary.episodes_median),
        ]
        rows.append((str(number), cells))
    _print_table(console, "Per settings combination, over every apartment and seed", "#", columns, rows, right=columns)
    console.print(
        _line(
            "optimal: runs optimal from every room that can reach dust; max error: the median of the runs' largest "
            "error, min-max its spread; episodes: the median episodes run (with until_converged, until the table "
            "settled)."
        ),
        soft_wrap=True,
    )
    console.print(_line(f"Results: {report.results} (timings: {report.times})."), soft_wrap=True)


def _print_table(
    console: Console,
    title: str,
    label: str,
    columns: Sequence[str],
    rows: Sequence[tuple[str, Sequence[str]]],
    right: Sequence[str] = (),
) -> None:
    """A table whole when it fits the console (the label column left out when it is only a number), else in
    blocks of columns, each repeating the label column, like ``train``'s table: no value is ever cut."""
    numbered = label == "#"
    whole = _table(title, label, columns, rows, right, 0, len(columns), with_label=not numbered)
    if _fits(console, whole):
        console.print(whole)
        return
    tables, left_out = column_blocks(
        console, title, len(columns), lambda name, a, b: _table(name, label, columns, rows, right, a, b)
    )
    if left_out is None:
        print_matrix(console, tables, None)
        return
    # a value wider than the console: each row as lines of 'column: value', wrapped at spaces
    console.print(Text(title, style="bold"))
    for name, cells in rows:
        console.print(_line(f"{label} {name}" if numbered else name, style="bold"))
        for column, cell in zip(columns, cells):
            console.print(_line(f"  {column}: {cell}"))


def _table(
    title: str,
    label: str,
    columns: Sequence[str],
    rows: Sequence[tuple[str, Sequence[str]]],
    right: Sequence[str],
    start: int,
    stop: int,
    *,
    with_label: bool = True,
) -> Table:
    table = Table(title=title, title_justify="left")
    if with_label:
        table.add_column(label, justify="right" if label == "#" else "left", no_wrap=True)
    for column in columns[start:stop]:
        table.add_column(column, justify="right" if column in right else "left", no_wrap=True)
    for name, cells in rows:
        table.add_row(*((name,) if with_label else ()), *cells[start:stop])
    return table


def _fits(console: Console, table: Table) -> bool:
    from rich.measure import Measurement

    unbounded = console.options.update_width(10**6)  # the table's own width, not the console's
    return Measurement.get(console, unbounded, table).maximum <= console.width


def plot_line(report: SweepReport, plot: str) -> Text:
    """What ``sweep --plot`` says on stderr once the chart is written, as ``draw`` does."""
    return _line(f"dusty sweep: drew the summary of {report.plan.source} to {plot}")


def _plan_json(report: SweepReport) -> dict[str, Any]:
    plan = report.plan
    return {
        "sweep": plan.source,
        "apartments": [place.record for place in plan.apartments],
        "swept": list(plan.swept),
        "combinations": len(plan.combinations),
        "seeds": plan.seeds,
        "runs": plan.runs,
        "results": report.results,
    }


def sweep_check_json(report: SweepReport) -> dict[str, Any]:
    """The object ``dusty sweep --check --json`` prints."""
    return {**_plan_json(report), "done": report.skipped}


def sweep_json(report: SweepReport) -> dict[str, Any]:
    """The object ``dusty sweep --json`` prints: the plan and the summary per combination."""
    summaries = ran(report)
    return {
        **_plan_json(report),
        "ran": report.ran,
        "skipped": report.skipped,
        "summary": [
            {
                "settings": {name: _plain(value) for name, value in summary.settings.items()},
                "runs": summary.runs,
                "optimal_runs": summary.optimal_runs,
                "max_error": {
                    "median": _finite(summary.max_error_median),
                    "min": _finite(summary.max_error_min),
                    "max": _finite(summary.max_error_max),
                },
                "episodes_median": _finite(summary.episodes_median),
            }
            for summary in summaries
        ],
    }


def ran(report: SweepReport) -> tuple[CombinationSummary, ...]:
    """The summary of a sweep that ran (``--check`` makes none)."""
    assert report.summary is not None, "only a sweep that ran has a summary"
    return report.summary


def _finite(value: float | None) -> float | None:
    """A number for strict JSON: never NaN or an infinity (null instead)."""
    return value if value is not None and math.isfinite(value) else None


def _plain(value: Any) -> Any:
    return str(value) if hasattr(value, "value") and isinstance(value, str) else value


def _line(text: str, style: str = "") -> Text:
    """A line for a terminal: control characters and escapes in names and paths shown escaped."""
    return Text(printable(text), style=style)


# ----------------------------------------------------------------------------
# dusty sweep --plot: the summary as an SVG chart


def summary_svg(report: SweepReport) -> str:
    """The summary as a chart: per combination, the runs' largest error on a log axis (a dot at the median,
    a whisker from min to max) and how many runs are optimal. The same summary gives the same bytes."""
    from xml.sax.saxutils import escape

    from dusty_cli.drawing.chart import AXIS, GRID, INK, MEDIAN, RUN, decade
    from dusty_cli.drawing.numbers import number_text as _n

    plan = report.plan
    varying = _varying(plan)
    rows = list(ran(report))
    labels = [", ".join(f"{name}={_value(s.settings[name])}" for name in varying) or "every run" for s in rows]
    errors = [v for s in rows for v in (s.max_error_min, s.max_error_max) if v is not None and v > 0]
    low = math.floor(math.log10(min(errors))) if errors else -4
    high = math.ceil(math.log10(max(errors))) if errors else 0
    high = max(high, low + 1)
    label_width = min(360.0, 24.0 + 6.6 * max((len(label) for label in labels), default=8))
    left, right, top, row_height, bottom = label_width, 150.0, 70.0, 26.0, 50.0
    width, height = 760.0 + max(0.0, label_width - 200.0), top + row_height * max(1, len(rows)) + bottom
    plot_w = width - left - right

    def x_at(error: float) -> float:
        level = math.log10(error) if error > 0 else low
        return left + (min(max(level, low), high) - low) / (high - low) * plot_w

    title = plan_text(report).removeprefix("Sweep ").removesuffix(".")
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{_n(width)}" height="{_n(height)}" '
        f'viewBox="0 0 {_n(width)} {_n(height)}" font-family="DejaVu Sans, Verdana, Arial, sans-serif" class="dusty-sweep">',
        f"<title>{escape(title)}</title>",
        f'<rect class="background" x="0" y="0" width="{_n(width)}" height="{_n(height)}" fill="#ffffff"/>',
        f'<text x="16" y="26" font-size="15" font-weight="bold" fill="{INK}">{escape(title)}</text>',
        f'<text x="{_n(left)}" y="{_n(top - 14)}" font-size="12" fill="{INK}">largest error of the runs (log scale): '
        "dot the median, line min to max</text>",
        f'<text x="{_n(width - right + 12)}" y="{_n(top - 14)}" font-size="12" fill="{INK}">optimal runs</text>',
        '<g class="axes">',
    ]
    bottom_y = top + row_height * max(1, len(rows))
    for power in range(low, high + 1):
        x = x_at(10.0**power)
        out.append(
            f'<line x1="{_n(x)}" y1="{_n(top)}" x2="{_n(x)}" y2="{_n(bottom_y)}" stroke="{GRID}" stroke-width="1"/>'
        )
        out.append(
            f'<text x="{_n(x)}" y="{_n(bottom_y + 18)}" font-size="11" text-anchor="middle" fill="{INK}">'
            f"{decade(power)}</text>"
        )
    out.append(
        f'<line x1="{_n(left)}" y1="{_n(bottom_y)}" x2="{_n(width - right)}" y2="{_n(bottom_y)}" '
        f'stroke="{AXIS}" stroke-width="1.5"/>'
    )
    out.append("</g>")
    out.append('<g class="combinations">')
    for number, (summary, label) in enumerate(zip(rows, labels)):
        y = top + row_height * (number + 0.5)
        out.append(f'<g class="combination" data-runs="{summary.runs}">')
        out.append(
            f'<text x="{_n(left - 10)}" y="{_n(y + 4)}" font-size="12" text-anchor="end" fill="{INK}">'
            f"{escape(label)}</text>"
        )
        low_error, high_error, median = summary.max_error_min, summary.max_error_max, summary.max_error_median
        if summary.runs:
            assert low_error is not None and high_error is not None and median is not None, "a run has an error"
            x1, x2, xm = x_at(low_error), x_at(high_error), x_at(median)
            out.append(f'<line x1="{_n(x1)}" y1="{_n(y)}" x2="{_n(x2)}" y2="{_n(y)}" stroke="{RUN}" stroke-width="3"/>')
            out.append(f'<circle cx="{_n(xm)}" cy="{_n(y)}" r="5" fill="{MEDIAN}"/>')
        out.append(
            f'<text x="{_n(width - right + 12)}" y="{_n(y + 4)}" font-size="12" fill="{INK}">'
            f"{summary.optimal_runs} of {summary.runs}</text>"
        )
        out.append("</g>")
    out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"
