"""The learning curve as an SVG chart: the largest error against the exact table per check window.

The y axis is logarithmic (decades), the x axis counts episodes. With several runs
(``train --seeds N``) every run is drawn thin and their median thick; the median at an
episode is taken over the runs that reached it (a run stopped early by
``--until-converged`` has no point beyond its last window). An error of exactly 0 is
drawn on the bottom edge, at the lowest decade shown.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from xml.sax.saxutils import escape

from dusty_cli.drawing.numbers import number_text as _n

WIDTH, HEIGHT = 720.0, 420.0
LEFT, RIGHT, TOP, BOTTOM = 84.0, 24.0, 64.0, 56.0
RUN = "#7a9cc6"
MEDIAN = "#c62828"
SINGLE = "#1f5fa6"
AXIS = "#37474f"
GRID = "#e3e7ea"
INK = "#1b1b1b"

Curve = Sequence[tuple[int, float]]
At = Callable[[float, float], tuple[float, float]]
"""Where an (episode, error) point goes on the chart, in pixels."""


LEARNER_COLOURS = ("#1f5fa6", "#c62828", "#2e7d32", "#6a1b9a", "#ef6c00", "#00838f")
"""One colour per learner of a comparison, distinct in print and for the common colour blindnesses."""


def curve_svg(curves: Sequence[Curve], title: str) -> str:
    """The chart of one learning curve, or of several runs and their median; same data, same bytes.

    ``curves`` holds one ``[(episode, max_error), ...]`` per run (``Training.curve``).
    """
    curves = [list(c) for c in curves]
    out, at = _frame(curves, title, "largest error vs the exact table (log scale)")
    several = len(curves) > 1
    out.append('<g class="runs">')
    for number, curve in enumerate(curves, start=1):
        colour, width = (RUN, 1.0) if several else (SINGLE, 2.0)
        out.append(_path(curve, at, colour, width, f"run {number}"))
    out.append("</g>")
    if several:
        out.append('<g class="median">')
        out.append(_path(median_curve(curves), at, MEDIAN, 2.5, "median"))
        out.append("</g>")
        out += _legend([(f"each of {len(curves)} runs", RUN, 1.0), ("median", MEDIAN, 2.5)])
    out.append("</svg>")
    return "\n".join(out) + "\n"


def learners_svg(learners: Sequence[tuple[str, Sequence[Curve]]], title: str) -> str:
    """The median learning curve of each learner (its runs' curves), side by side on one chart.

    Each learner's error is measured against its own reference table (``dusty compare``).
    """
    medians = [(name, median_curve([list(c) for c in curves])) for name, curves in learners]
    top = TOP + 22  # a row for the legend between the title and the axis label
    out, at = _frame([curve for _, curve in medians], title, "median largest error vs own reference (log scale)", top)
    out.append('<g class="medians">')
    for (name, curve), colour in zip(medians, _cycle(LEARNER_COLOURS, len(medians))):
        out.append(_path(curve, at, colour, 2.5, name))
    out.append("</g>")
    colours = _cycle(LEARNER_COLOURS, len(medians))
    out += _legend([(name, colour, 2.5) for (name, _), colour in zip(medians, colours)], baseline=48, left=True)
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _cycle(colours: Sequence[str], count: int) -> list[str]:
    return [colours[i % len(colours)] for i in range(count)]


def _frame(curves: Sequence[Curve], title: str, y_label: str, top: float = TOP) -> tuple[list[str], At]:
    """The chart's opening, title and axes for ``curves`` (the plot starting ``top`` px down); returns the SVG
    lines so far and the point mapping."""
    points = [p for c in curves for p in c]
    errors = [e for _, e in points if e > 0]
    low = math.floor(math.log10(min(errors))) if errors else -4
    high = math.ceil(math.log10(max(errors))) if errors else 0
    if high <= low:
        high = low + 1
    last = max((ep for ep, _ in points), default=1) or 1
    plot_w, plot_h = WIDTH - LEFT - RIGHT, HEIGHT - top - BOTTOM

    def at(episode: float, error: float) -> tuple[float, float]:
        x = LEFT + episode / last * plot_w
        level = math.log10(error) if error > 0 else low
        y = top + (high - min(max(level, low), high)) / (high - low) * plot_h
        return x, y

    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{_n(WIDTH)}" height="{_n(HEIGHT)}" '
        f'viewBox="0 0 {_n(WIDTH)} {_n(HEIGHT)}" font-family="DejaVu Sans, Verdana, Arial, sans-serif" '
        'class="dusty-curve">',
        f"<title>{escape(title)}</title>",
        f'<rect class="background" x="0" y="0" width="{_n(WIDTH)}" height="{_n(HEIGHT)}" fill="#ffffff"/>',
        f'<text x="{_n(LEFT)}" y="26" font-size="15" font-weight="bold" fill="{INK}">{escape(title)}</text>',
        '<g class="axes">',
    ]
    for power in range(low, high + 1):
        _, y = at(1, 10.0**power)
        out.append(
            f'<line x1="{_n(LEFT)}" y1="{_n(y)}" x2="{_n(WIDTH - RIGHT)}" y2="{_n(y)}" stroke="{GRID}" '
            'stroke-width="1"/>'
        )
        out.append(
            f'<text x="{_n(LEFT - 8)}" y="{_n(y + 4)}" font-size="11" text-anchor="end" fill="{INK}">'
            f"{decade(power)}</text>"
        )
    for tick in _ticks(last):
        x, _ = at(tick, 1.0)
        out.append(
            f'<line x1="{_n(x)}" y1="{_n(HEIGHT - BOTTOM)}" x2="{_n(x)}" y2="{_n(HEIGHT - BOTTOM + 5)}" '
            f'stroke="{AXIS}" stroke-width="1"/>'
        )
        out.append(
            f'<text x="{_n(x)}" y="{_n(HEIGHT - BOTTOM + 18)}" font-size="11" text-anchor="middle" '
            f'fill="{INK}">{tick:,}</text>'
        )
    out.append(
        f'<line x1="{_n(LEFT)}" y1="{_n(top)}" x2="{_n(LEFT)}" y2="{_n(HEIGHT - BOTTOM)}" stroke="{AXIS}" '
        'stroke-width="1.5"/>'
    )
    out.append(
        f'<line x1="{_n(LEFT)}" y1="{_n(HEIGHT - BOTTOM)}" x2="{_n(WIDTH - RIGHT)}" y2="{_n(HEIGHT - BOTTOM)}" '
        f'stroke="{AXIS}" stroke-width="1.5"/>'
    )
    out.append(
        f'<text x="{_n(LEFT + plot_w / 2)}" y="{_n(HEIGHT - 14)}" font-size="12" text-anchor="middle" '
        f'fill="{INK}">episodes</text>'
    )
    out.append(f'<text x="{_n(LEFT)}" y="{_n(top - 12)}" font-size="12" fill="{INK}">{escape(y_label)}</text>')
    out.append("</g>")
    return out, at


def _legend(entries: Sequence[tuple[str, str, float]], baseline: float = TOP - 12, left: bool = False) -> list[str]:
    """A row of (line sample, label) pairs on ``baseline``, right-aligned (or from the left edge of the plot):
    about 7 px per character of an 11 px label."""
    widths = [30 + 7 * len(label) + 16 for label, _, _ in entries]
    x = LEFT if left else WIDTH - RIGHT - sum(widths)
    out = ['<g class="legend">']
    for (label, colour, width), room in zip(entries, widths):
        out.append(
            f'<line x1="{_n(x)}" y1="{_n(baseline - 4)}" x2="{_n(x + 24)}" y2="{_n(baseline - 4)}" '
            f'stroke="{colour}" stroke-width="{_n(width)}"/>'
        )
        out.append(f'<text x="{_n(x + 30)}" y="{_n(baseline)}" font-size="11" fill="{INK}">{escape(label)}</text>')
        x += room
    out.append("</g>")
    return out


def median_curve(curves: Sequence[Curve]) -> list[tuple[int, float]]:
    """At each episode any run checked, the median error of the runs that checked there."""
    by_episode: dict[int, list[float]] = {}
    for curve in curves:
        for episode, error in curve:
            by_episode.setdefault(episode, []).append(error)
    out = []
    for episode in sorted(by_episode):
        values = sorted(by_episode[episode])
        middle = len(values) // 2
        value = values[middle] if len(values) % 2 else (values[middle - 1] + values[middle]) / 2
        out.append((episode, value))
    return out


def _path(curve: Curve, at: At, colour: str, width: float, name: str) -> str:
    if not curve:
        return f"<!-- {name}: no checks -->"
    coords = [at(ep, err) for ep, err in curve]
    if len(coords) == 1:  # one check: a dot
        ((x, y),) = coords
        return (
            f'<path class="curve" data-name="{name}" d="M {_n(x - 3)} {_n(y)} L {_n(x + 3)} {_n(y)}" '
            f'fill="none" stroke="{colour}" stroke-width="{_n(max(width, 3))}"/>'
        )
    d = "M " + " L ".join(f"{_n(x)} {_n(y)}" for x, y in coords)
    return f'<path class="curve" data-name="{name}" d="{d}" fill="none" stroke="{colour}" stroke-width="{_n(width)}"/>'


def _ticks(last: int) -> list[int]:
    """About five round episode numbers from 0 to ``last``."""
    raw = last / 5
    magnitude = 10 ** math.floor(math.log10(raw)) if raw >= 1 else 1
    step = next(m * magnitude for m in (1, 2, 2.5, 5, 10) if m * magnitude >= raw)
    step = max(1, int(step))
    return list(range(0, last + 1, step))


def decade(power: int) -> str:
    """The label of the log axis at 10**power: 0.01, 1, 1000, 1e-4."""
    return f"1e{power}" if power < -3 or power > 3 else f"{10.0**power:g}"
