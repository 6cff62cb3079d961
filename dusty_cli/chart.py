"""The learning curve as an SVG chart: the largest error against the exact table per check window.

The y axis is logarithmic (decades), the x axis counts episodes. With several runs
(``train --seeds N``) every run is drawn thin and their median thick; the median at an
episode is taken over the runs that reached it (a run stopped early by
``--until-converged`` has no point beyond its last window). An error of exactly 0 is
drawn on the bottom edge, at the lowest decade shown.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from xml.sax.saxutils import escape

WIDTH, HEIGHT = 720.0, 420.0
LEFT, RIGHT, TOP, BOTTOM = 84.0, 24.0, 64.0, 56.0
RUN = "#7a9cc6"
MEDIAN = "#c62828"
SINGLE = "#1f5fa6"
AXIS = "#37474f"
GRID = "#e3e7ea"
INK = "#1b1b1b"

Curve = Sequence[tuple[int, float]]


def curve_svg(curves: Sequence[Curve], title: str) -> str:
    """The chart of one learning curve, or of several runs and their median; same data, same bytes.

    ``curves`` holds one ``[(episode, max_error), ...]`` per run (``Training.curve``).
    """
    curves = [list(c) for c in curves]
    points = [p for c in curves for p in c]
    errors = [e for _, e in points if e > 0]
    low = math.floor(math.log10(min(errors))) if errors else -4
    high = math.ceil(math.log10(max(errors))) if errors else 0
    if high <= low:
        high = low + 1
    last = max((ep for ep, _ in points), default=1) or 1
    plot_w, plot_h = WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM

    def at(episode: float, error: float) -> tuple[float, float]:
        x = LEFT + episode / last * plot_w
        level = math.log10(error) if error > 0 else low
        y = TOP + (high - min(max(level, low), high)) / (high - low) * plot_h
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
    for decade in range(low, high + 1):
        _, y = at(1, 10.0**decade)
        out.append(f'<line x1="{_n(LEFT)}" y1="{_n(y)}" x2="{_n(WIDTH - RIGHT)}" y2="{_n(y)}" stroke="{GRID}" '
                   'stroke-width="1"/>')  # fmt: skip
        out.append(f'<text x="{_n(LEFT - 8)}" y="{_n(y + 4)}" font-size="11" text-anchor="end" fill="{INK}">'
                   f"{_decade(decade)}</text>")  # fmt: skip
    for tick in _ticks(last):
        x, _ = at(tick, 1.0)
        out.append(f'<line x1="{_n(x)}" y1="{_n(HEIGHT - BOTTOM)}" x2="{_n(x)}" y2="{_n(HEIGHT - BOTTOM + 5)}" '
                   f'stroke="{AXIS}" stroke-width="1"/>')  # fmt: skip
        out.append(f'<text x="{_n(x)}" y="{_n(HEIGHT - BOTTOM + 18)}" font-size="11" text-anchor="middle" '
                   f'fill="{INK}">{tick:,}</text>')  # fmt: skip
    out.append(f'<line x1="{_n(LEFT)}" y1="{_n(TOP)}" x2="{_n(LEFT)}" y2="{_n(HEIGHT - BOTTOM)}" stroke="{AXIS}" '
               'stroke-width="1.5"/>')  # fmt: skip
    out.append(f'<line x1="{_n(LEFT)}" y1="{_n(HEIGHT - BOTTOM)}" x2="{_n(WIDTH - RIGHT)}" y2="{_n(HEIGHT - BOTTOM)}" '
               f'stroke="{AXIS}" stroke-width="1.5"/>')  # fmt: skip
    out.append(f'<text x="{_n(LEFT + plot_w / 2)}" y="{_n(HEIGHT - 14)}" font-size="12" text-anchor="middle" '
               f'fill="{INK}">episodes</text>')  # fmt: skip
    out.append(f'<text x="{_n(LEFT)}" y="{_n(TOP - 12)}" font-size="12" fill="{INK}">'
               "largest error vs the exact table (log scale)</text>")  # fmt: skip
    out.append("</g>")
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
        x = WIDTH - RIGHT - 230
        out.append(f'<line x1="{_n(x)}" y1="{_n(TOP - 16)}" x2="{_n(x + 24)}" y2="{_n(TOP - 16)}" stroke="{RUN}" '
                   'stroke-width="1"/>')  # fmt: skip
        out.append(f'<text x="{_n(x + 30)}" y="{_n(TOP - 12)}" font-size="11" fill="{INK}">'
                   f"each of {len(curves)} runs</text>")  # fmt: skip
        out.append(f'<line x1="{_n(x + 130)}" y1="{_n(TOP - 16)}" x2="{_n(x + 154)}" y2="{_n(TOP - 16)}" '
                   f'stroke="{MEDIAN}" stroke-width="2.5"/>')  # fmt: skip
        out.append(f'<text x="{_n(x + 160)}" y="{_n(TOP - 12)}" font-size="11" fill="{INK}">median</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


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


def _path(curve, at, colour: str, width: float, name: str) -> str:
    if not curve:
        return f"<!-- {name}: no checks -->"
    coords = [at(ep, err) for ep, err in curve]
    if len(coords) == 1:  # one check: a dot
        (x, y), = coords
        return (f'<path class="curve" data-name="{name}" d="M {_n(x - 3)} {_n(y)} L {_n(x + 3)} {_n(y)}" '
                f'fill="none" stroke="{colour}" stroke-width="{_n(max(width, 3))}"/>')  # fmt: skip
    d = "M " + " L ".join(f"{_n(x)} {_n(y)}" for x, y in coords)
    return f'<path class="curve" data-name="{name}" d="{d}" fill="none" stroke="{colour}" stroke-width="{_n(width)}"/>'


def _ticks(last: int) -> list[int]:
    """About five round episode numbers from 0 to ``last``."""
    raw = last / 5
    magnitude = 10 ** math.floor(math.log10(raw)) if raw >= 1 else 1
    step = next(m * magnitude for m in (1, 2, 2.5, 5, 10) if m * magnitude >= raw)
    step = max(1, int(step))
    return list(range(0, last + 1, step))


def _decade(power: int) -> str:
    return f"1e{power}" if power < -3 or power > 3 else f"{10.0**power:g}"


def _n(value: float) -> str:
    text = f"{value:.2f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text
