"""PNG drawings and RGB pixels, from dusty's own SVG, with matplotlib (the ``png`` extra).

matplotlib installs with pip alone on Linux, macOS and Windows and brings its own
DejaVu Sans font, so room names (accents, Greek, Cyrillic, …) render on a machine
without any system font. The SVG that ``dusty draw`` writes is the one source: this
module reads its rectangles, lines (with the arrowhead marker) and texts, which hold
no transform, and paints exactly those. The same SVG gives the same PNG bytes.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import itertools
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from dusty_cli.errors import DustyError

INSTALL_HINT = "pip install 'dusty[png]'"
_NS = "{http://www.w3.org/2000/svg}"
_PX_TO_PT = 72 / 100  # at 100 dots per inch one pixel of the SVG is 0.72 points
_FONT = "DejaVu Sans"
SHARP_UP_TO = 1200
"""Drawings up to this many SVG pixels wide and high get two PNG pixels per SVG pixel."""


class MissingExtra(DustyError):
    """An optional part of dusty is not installed."""


@dataclass(frozen=True)
class _Shapes:
    width: float
    height: float
    rects: list
    lines: list
    texts: list
    shapes: list = dataclasses.field(default_factory=list)
    """Filled paths of closed rings (a map drawing's rooms and walls), see ``mapsvg``."""


def render_rgb(scene_or_svg, scale: float = 1.0):
    """The drawing as a ``numpy`` uint8 array of shape (height, width, 3), ``scale`` pixels per SVG pixel.

    Takes a ``drawing.Scene`` or the SVG text dusty wrote (``svg.scene_svg``, ``chart.curve_svg``).
    """
    import numpy as np

    figure, canvas = _paint(_read(_svg_of(scene_or_svg)), scale)
    with _quiet():
        canvas.draw()
    pixels = np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
    figure.clear()
    return pixels


def render_png(scene_or_svg, scale: float | None = None) -> bytes:
    """The drawing as PNG bytes; same input, same bytes.

    ``scale`` pixels per SVG pixel; by default 2 for a drawing of normal size and 1 for a large
    one (over ``SHARP_UP_TO`` pixels), which would otherwise be slow to paint and big to store.
    """
    shapes = _read(_svg_of(scene_or_svg))
    if scale is None:
        scale = 2.0 if max(shapes.width, shapes.height) <= SHARP_UP_TO else 1.0
    figure, canvas = _paint(shapes, scale)
    out = io.BytesIO()
    with _quiet():
        canvas.print_png(out, metadata={"Software": None})
    figure.clear()
    return out.getvalue()


@contextlib.contextmanager
def _quiet():
    """Keep matplotlib's warnings (a glyph its font lacks, drawn as a box) off stderr."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def _svg_of(scene_or_svg) -> str:
    if isinstance(scene_or_svg, str):
        return scene_or_svg
    from dusty_cli.drawing.svg import scene_svg

    return scene_svg(scene_or_svg)


def require() -> None:
    """Fail with the one-line install hint when the png extra is missing."""
    _matplotlib()


def _matplotlib():
    try:
        # Figure and the Agg canvas directly: no pyplot, so the caller's matplotlib backend is left alone.
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection, PolyCollection
        from matplotlib.figure import Figure
    except ImportError:
        raise MissingExtra(f"PNG drawings need the png extra; install it with {INSTALL_HINT}") from None
    return Figure, FigureCanvasAgg, LineCollection, PolyCollection


def _paint(shapes: _Shapes, scale: float):
    Figure, FigureCanvasAgg, LineCollection, PolyCollection = _matplotlib()
    figure = Figure(figsize=(shapes.width / 100, shapes.height / 100), dpi=100 * scale)
    canvas = FigureCanvasAgg(figure)
    axes = figure.add_axes((0, 0, 1, 1))
    axes.set_xlim(0, shapes.width)
    axes.set_ylim(shapes.height, 0)
    axes.set_axis_off()
    import numpy as np

    rgba = _Colours()
    for depth, (kind, items) in enumerate(_layers(shapes), start=1):
        if kind == "rects":
            corners = np.array([[(x, y), (x + w, y), (x + w, y + h), (x, y + h)] for x, y, w, h, *_ in items])
            axes.add_collection(
                PolyCollection(
                    corners,
                    closed=True,
                    facecolors=rgba([r[4] for r in items]),
                    edgecolors=rgba([r[5] for r in items]),
                    linewidths=np.array([r[6] for r in items]) * _PX_TO_PT,
                    zorder=depth,
                )
            )
        elif kind == "lines":
            segments, heads, head_colours = [], [], []
            for x1, y1, x2, y2, colour, width, arrow, _ in items:
                if arrow:
                    line_end, head = _arrowhead(x1, y1, x2, y2, width)
                    heads.append(head)
                    head_colours.append(colour)
                    x2, y2 = line_end
                segments.append(((x1, y1), (x2, y2)))
            axes.add_collection(
                LineCollection(
                    np.array(segments),
                    colors=rgba([r[4] for r in items]),
                    linewidths=np.array([r[5] for r in items]) * _PX_TO_PT,
                    capstyle="butt",
                    zorder=depth,
                )
            )
            if heads:
                axes.add_collection(
                    PolyCollection(
                        np.array(heads), closed=True, facecolors=rgba(head_colours), edgecolors="none", zorder=depth
                    )
                )
        elif kind == "shapes":
            _paint_shapes(axes, items, rgba, depth)
        elif kind == "texts":
            for x, y, text, size, anchor, bold, colour in items:
                axes.text(
                    x,
                    y,
                    text,
                    fontsize=size * _PX_TO_PT,
                    ha=anchor,
                    va="baseline",
                    color=colour,
                    family=_FONT,
                    fontweight="bold" if bold else "normal",
                    zorder=depth,
                )
    return figure, canvas


def _layers(shapes: _Shapes):
    """Consecutive runs of one kind of shape, in document order (so what the SVG paints later is on top)."""
    order = sorted(
        [(i, "rects", r) for i, r in shapes.rects]
        + [(i, "lines", r) for i, r in shapes.lines]
        + [(i, "texts", r) for i, r in shapes.texts]
        + [(i, "shapes", r) for i, r in shapes.shapes],
        key=lambda e: e[0],
    )
    runs: list[tuple[str, list]] = []
    for _, kind, item in order:
        if runs and runs[-1][0] == kind:
            runs[-1][1].append(item)
        else:
            runs.append((kind, [item]))
    return runs


def _arrowhead(x1, y1, x2, y2, width):
    """The triangle of dusty's arrowhead marker (10 x 10 units, tip at 10, placed at 7, 4 stroke widths
    long) and where the line under it ends."""
    import math

    length = math.hypot(x2 - x1, y2 - y1) or 1.0
    ux, uy = (x2 - x1) / length, (y2 - y1) / length
    size = 4 * width
    tip = (x2 + ux * size * 0.3, y2 + uy * size * 0.3)
    base = (tip[0] - ux * size, tip[1] - uy * size)
    left = (base[0] - uy * size / 2, base[1] + ux * size / 2)
    right = (base[0] + uy * size / 2, base[1] - ux * size / 2)
    return (base[0] + ux * size * 0.5, base[1] + uy * size * 0.5), [tip, left, right]


def _read(svg: str) -> _Shapes:
    """The rectangles, lines and texts of an SVG written by dusty, with their document order."""
    root = ET.fromstring(svg)
    width, height = float(root.get("width")), float(root.get("height"))
    rects, lines, texts, shapes = [], [], [], []
    order = 0
    inherited_font = root.get("font-size")
    for element in root.iter():
        tag = element.tag.replace(_NS, "")
        order += 1
        if tag == "rect":
            rects.append(
                (
                    order,
                    (
                        float(element.get("x", 0)),
                        float(element.get("y", 0)),
                        float(element.get("width")),
                        float(element.get("height")),
                        _colour(element.get("fill", "#000000")),
                        _colour(element.get("stroke", "none")),
                        float(element.get("stroke-width", 0)) if element.get("stroke", "none") != "none" else 0.0,
                    ),
                )
            )
        elif tag == "line":
            lines.append(
                (
                    order,
                    (
                        float(element.get("x1")),
                        float(element.get("y1")),
                        float(element.get("x2")),
                        float(element.get("y2")),
                        _colour(element.get("stroke", "#000000")),
                        float(element.get("stroke-width", 1)),
                        element.get("marker-end") is not None,
                        element.get("stroke-dasharray"),
                    ),
                )
            )
        elif tag == "path" and element.get("fill") == "none":  # dusty's paths: M then L (a polyline) or one Q
            d = element.get("d", "")
            numbers = [float(v) for v in d.replace("M", " ").replace("L", " ").replace("Q", " ").split()]
            corners = list(zip(numbers[0::2], numbers[1::2]))
            if "Q" in d:  # a quadratic curve, as 24 straight pieces
                p0, p1, p2 = corners
                corners = [
                    tuple((1 - t) ** 2 * p0[i] + 2 * (1 - t) * t * p1[i] + t * t * p2[i] for i in (0, 1))
                    for t in (k / 24 for k in range(25))
                ]
            colour, stroke = _colour(element.get("stroke", "#000000")), float(element.get("stroke-width", 1))
            arrow = element.get("marker-end") is not None
            for k, ((x1, y1), (x2, y2)) in enumerate(itertools.pairwise(corners)):
                lines.append((order, (x1, y1, x2, y2, colour, stroke, arrow and k == len(corners) - 2, None)))
        elif tag == "path" and element.get("fill-rule") == "evenodd":  # closed rings: a map drawing's shapes
            shapes.append((order, _rings(element)))
        elif tag == "text" and element.text:
            anchor = {"middle": "center", "end": "right"}.get(element.get("text-anchor", "start"), "left")
            texts.append(
                (
                    order,
                    (
                        float(element.get("x")),
                        float(element.get("y")),
                        element.text,
                        float(element.get("font-size", inherited_font or 12)),
                        anchor,
                        element.get("font-weight") == "bold",
                        _colour(element.get("fill", "#000000")),
                    ),
                )
            )
    return _Shapes(width, height, rects, lines, texts, shapes)


def _rings(element: ET.Element) -> tuple:
    """A ``M x y L x y … Z`` path's rings, fill, stroke and stroke width."""
    rings = []
    for part in element.get("d", "").split("Z"):
        numbers = [float(v) for v in part.replace("M", " ").replace("L", " ").split()]
        if len(numbers) >= 6:
            rings.append(list(zip(numbers[0::2], numbers[1::2])))
    stroke = _colour(element.get("stroke", "none"))
    width = float(element.get("stroke-width", 0)) if stroke != "none" else 0.0
    return (rings, _colour(element.get("fill", "#000000")), stroke, width)


def _paint_shapes(axes, items, rgba, depth: int) -> None:
    """Filled rings as matplotlib paths (holes run the other way round, so they stay empty)."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    for rings, fill, stroke, width in items:
        vertices, codes = [], []
        for ring in rings:
            vertices.extend([*ring, ring[0]])
            codes.extend([MplPath.MOVETO] + [MplPath.LINETO] * (len(ring) - 1) + [MplPath.CLOSEPOLY])
        if not vertices:
            continue
        face, edge = rgba([fill, stroke])
        axes.add_patch(
            PathPatch(
                MplPath(vertices, codes), facecolor=face, edgecolor=edge, linewidth=width * _PX_TO_PT, zorder=depth
            )
        )


class _Colours:
    """SVG colours ('#rrggbb' or 'none') as an RGBA array, each colour converted once."""

    def __init__(self) -> None:
        self.known: dict[str, tuple[float, float, float, float]] = {"none": (0.0, 0.0, 0.0, 0.0)}

    def __call__(self, colours: list[str]):
        import numpy as np

        out = []
        for colour in colours:
            if colour not in self.known:
                self.known[colour] = (*tuple(int(colour[i : i + 2], 16) / 255 for i in (1, 3, 5)), 1.0)
            out.append(self.known[colour])
        return np.array(out)


def _colour(value: str):
    return "none" if value == "none" else value
