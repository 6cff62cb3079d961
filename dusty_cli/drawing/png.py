"""PNG drawings and RGB pixels, from dusty's own SVG, with matplotlib (the ``png`` extra).

matplotlib installs with pip alone on Linux, macOS and Windows and brings its own
DejaVu Sans font, so room names (accents, Greek, Cyrillic, …) render on a machine
without any system font. The SVG that ``dusty draw`` writes is the one source: this
module reads its rectangles, lines (with the arrowhead marker) and texts, which hold
no transform, and paints exactly those, layer by layer (each top-level group of the SVG:
its rectangles, then its lines, then its texts). The same SVG gives the same PNG bytes.

Pictures are bounded: no side over ``MAX_SIDE`` pixels (a larger drawing is scaled down),
and text that would come out smaller than ``SMALLEST_TEXT`` pixels is left out.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import math
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from dusty_cli.errors import DustyError

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from dusty_cli.run.scene import Scene

INSTALL_HINT = "pip install 'dusty[png]'"
_NS = "{http://www.w3.org/2000/svg}"
_PX_TO_PT = 72 / 100  # at 100 dots per inch one pixel of the SVG is 0.72 points
_FONT = "DejaVu Sans"
SHARP_UP_TO = 1200
"""Drawings up to this many SVG pixels wide and high get two PNG pixels per SVG pixel."""
MAX_SIDE = 8000
"""No PNG or RGB picture is wider or higher than this many pixels: a larger drawing is scaled down to fit."""
SMALLEST_TEXT = 4.0
"""Text that a scaled-down picture would draw less than this many pixels high is left out: no one could read it."""


class MissingExtra(DustyError):
    """An optional part of dusty is not installed."""


@dataclass(frozen=True)
class _Rect:
    x: float
    y: float
    width: float
    height: float
    fill: str
    stroke: str
    stroke_width: float


@dataclass(frozen=True)
class _Segment:
    x1: float
    y1: float
    x2: float
    y2: float
    colour: str
    width: float
    arrow: bool


@dataclass(frozen=True)
class _Label:
    x: float
    y: float
    text: str
    size: float
    anchor: str
    bold: bool
    colour: str


@dataclass(frozen=True)
class _Fill:
    """A filled path of closed rings (``M x y L … Z``, holes as further rings): a map drawing's room or walls."""

    rings: list[list[tuple[float, float]]]
    fill: str
    stroke: str
    stroke_width: float


@dataclass
class _Layer:
    """One top-level group of the SVG, painted filled rings and rectangles first, then lines, then dots
    (circles, as a chart's median marks), then texts."""

    fills: list[_Fill] = field(default_factory=list)
    rects: list[_Rect] = field(default_factory=list)
    segments: list[_Segment] = field(default_factory=list)
    labels: list[_Label] = field(default_factory=list)
    dots: list[_Fill] = field(default_factory=list)


@dataclass(frozen=True)
class _Shapes:
    width: float
    height: float
    layers: list[_Layer]


def render_rgb(scene_or_svg: Scene | str, scale: float = 1.0) -> NDArray[np.uint8]:
    """The drawing as a ``numpy`` uint8 array of shape (height, width, 3), ``scale`` pixels per SVG pixel
    (less for a drawing that would exceed ``MAX_SIDE`` pixels).

    Takes a ``drawing.Scene`` or the SVG text dusty wrote (``svg.scene_svg``, ``chart.curve_svg``).
    """
    import numpy as np

    shapes = _read(_svg_of(scene_or_svg))
    figure, canvas = _paint(shapes, fitted_scale(shapes.width, shapes.height, scale))
    with _quiet():
        canvas.draw()
    pixels: NDArray[np.uint8] = np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
    figure.clear()
    return pixels


def render_png(scene_or_svg: Scene | str, scale: float | None = None) -> bytes:
    """The drawing as PNG bytes; same input, same bytes.

    ``scale`` pixels per SVG pixel; by default 2 for a drawing of normal size and 1 for a large
    one (over ``SHARP_UP_TO`` pixels), which would otherwise be slow to paint and big to store;
    less for one that would exceed ``MAX_SIDE`` pixels.
    """
    shapes = _read(_svg_of(scene_or_svg))
    if scale is None:
        scale = 2.0 if max(shapes.width, shapes.height) <= SHARP_UP_TO else 1.0
    figure, canvas = _paint(shapes, fitted_scale(shapes.width, shapes.height, scale))
    out = io.BytesIO()
    with _quiet():
        canvas.print_png(out, metadata={"Software": None})
    figure.clear()
    return out.getvalue()


def fitted_scale(width: float, height: float, scale: float) -> float:
    """``scale``, or less where a picture of ``width`` x ``height`` SVG pixels would exceed ``MAX_SIDE`` pixels."""
    longest = max(width, height, 1.0)
    return scale if longest * scale <= MAX_SIDE else MAX_SIDE / longest


def require() -> None:
    """Fail with the one-line install hint when the png extra is missing."""
    _matplotlib()


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Keep matplotlib's warnings (a glyph its font lacks, drawn as a box) off stderr."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def _svg_of(scene_or_svg: Scene | str) -> str:
    if isinstance(scene_or_svg, str):
        return scene_or_svg
    from dusty_cli.drawing.svg import scene_svg

    return scene_svg(scene_or_svg)


def _matplotlib() -> tuple[Any, Any, Any, Any]:
    try:
        # Figure and the Agg canvas directly: no pyplot, so the caller's matplotlib backend is left alone.
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection, PolyCollection
        from matplotlib.figure import Figure
    except ImportError:
        raise MissingExtra(f"PNG drawings need the png extra; install it with {INSTALL_HINT}") from None
    return Figure, FigureCanvasAgg, LineCollection, PolyCollection


def _paint(shapes: _Shapes, scale: float) -> tuple[Any, Any]:
    figure_class, canvas_class, line_collection, poly_collection = _matplotlib()
    import numpy as np

    figure = figure_class(figsize=(shapes.width / 100, shapes.height / 100), dpi=100 * scale)
    canvas = canvas_class(figure)
    axes = figure.add_axes((0, 0, 1, 1))
    axes.set_xlim(0, shapes.width)
    axes.set_ylim(shapes.height, 0)
    axes.set_axis_off()
    rgba = _Colours()
    depth = 0
    for layer in shapes.layers:
        if layer.fills:
            depth += 1
            _paint_fills(axes, layer.fills, rgba, depth)
        if layer.rects:
            depth += 1
            corners = np.array(
                [
                    [(r.x, r.y), (r.x + r.width, r.y), (r.x + r.width, r.y + r.height), (r.x, r.y + r.height)]
                    for r in layer.rects
                ]
            )
            axes.add_collection(
                poly_collection(
                    corners,
                    closed=True,
                    facecolors=rgba([r.fill for r in layer.rects]),
                    edgecolors=rgba([r.stroke for r in layer.rects]),
                    linewidths=np.array([r.stroke_width for r in layer.rects]) * _PX_TO_PT,
                    zorder=depth,
                )
            )
        if layer.segments:
            depth += 1
            pieces, heads, head_colours = [], [], []
            for s in layer.segments:
                x2, y2 = s.x2, s.y2
                if s.arrow:
                    (x2, y2), head = _arrowhead(s.x1, s.y1, s.x2, s.y2, s.width)
                    heads.append(head)
                    head_colours.append(s.colour)
                pieces.append(((s.x1, s.y1), (x2, y2)))
            axes.add_collection(
                line_collection(
                    np.array(pieces),
                    colors=rgba([s.colour for s in layer.segments]),
                    linewidths=np.array([s.width for s in layer.segments]) * _PX_TO_PT,
                    capstyle="butt",
                    zorder=depth,
                )
            )
            if heads:
                axes.add_collection(
                    poly_collection(
                        np.array(heads), closed=True, facecolors=rgba(head_colours), edgecolors="none", zorder=depth
                    )
                )
        if layer.dots:
            depth += 1
            _paint_fills(axes, layer.dots, rgba, depth)
        readable = [label for label in layer.labels if label.size * scale >= SMALLEST_TEXT]
        if readable:
            depth += 1
        for label in readable:
            axes.text(
                label.x,
                label.y,
                label.text,
                fontsize=label.size * _PX_TO_PT,
                ha=label.anchor,
                va="baseline",
                color=label.colour,
                family=_FONT,
                fontweight="bold" if label.bold else "normal",
                zorder=depth,
                parse_math=False,  # a name is drawn as written: '$5 and $10' is not mathtext
                usetex=False,  # whatever the caller's matplotlibrc says
            )
    return figure, canvas


Point = tuple[float, float]


def _fill(get: Any) -> _Fill:
    """The rings, fill and stroke of a ``M x y L x y … Z`` path."""
    rings = []
    for part in get("d", "").split("Z"):
        numbers = [float(v) for v in part.replace("M", " ").replace("L", " ").split()]
        if len(numbers) >= 6:
            rings.append(list(zip(numbers[0::2], numbers[1::2])))
    stroke = get("stroke", "none")
    return _Fill(rings, get("fill", "#000000"), stroke, float(get("stroke-width", 0)) if stroke != "none" else 0.0)


def _paint_fills(axes: Any, fills: list[_Fill], rgba: _Colours, depth: int) -> None:
    """Filled rings as matplotlib paths (holes run the other way round, so they stay empty)."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    for shape in fills:
        vertices: list[Point] = []
        codes: list[np.uint8] = []
        for ring in shape.rings:
            vertices.extend([*ring, ring[0]])
            codes.extend([MplPath.MOVETO] + [MplPath.LINETO] * (len(ring) - 1) + [MplPath.CLOSEPOLY])
        if vertices:
            face, edge = rgba([shape.fill, shape.stroke])
            axes.add_patch(
                PathPatch(
                    MplPath(vertices, codes),
                    facecolor=face,
                    edgecolor=edge,
                    linewidth=shape.stroke_width * _PX_TO_PT,
                    zorder=depth,
                )
            )


def _arrowhead(x1: float, y1: float, x2: float, y2: float, width: float) -> tuple[Point, list[Point]]:
    """The triangle of dusty's arrowhead marker (10 x 10 units, tip at 10, placed at 7, 4 stroke widths
    long) and where the line under it ends."""
    length = math.hypot(x2 - x1, y2 - y1) or 1.0
    ux, uy = (x2 - x1) / length, (y2 - y1) / length
    size = 4 * width
    tip = (x2 + ux * size * 0.3, y2 + uy * size * 0.3)
    base = (tip[0] - ux * size, tip[1] - uy * size)
    left = (base[0] - uy * size / 2, base[1] + ux * size / 2)
    right = (base[0] + uy * size / 2, base[1] - ux * size / 2)
    return (base[0] + ux * size * 0.5, base[1] + uy * size * 0.5), [tip, left, right]


def _read(svg: str) -> _Shapes:
    """The rectangles, lines and texts of an SVG written by dusty, by top-level group in document order."""
    root = ET.fromstring(svg)
    inherited_font = root.get("font-size")
    layers = []
    for top in root:
        layer = _Layer()
        for element in top.iter():
            _add(layer, element, inherited_font)
        if layer.fills or layer.rects or layer.segments or layer.labels or layer.dots:
            layers.append(layer)
    return _Shapes(float(root.get("width", 0)), float(root.get("height", 0)), layers)


def _add(layer: _Layer, element: ET.Element, inherited_font: str | None) -> None:
    """The shape of one SVG element, if it is one dusty paints, added to ``layer``."""
    tag = element.tag.replace(_NS, "")
    get = element.get
    if tag == "rect":
        stroke = get("stroke", "none")
        layer.rects.append(
            _Rect(
                float(get("x", 0)),
                float(get("y", 0)),
                float(get("width", 0)),
                float(get("height", 0)),
                get("fill", "#000000"),
                stroke,
                float(get("stroke-width", 0)) if stroke != "none" else 0.0,
            )
        )
    elif tag == "line":
        layer.segments.append(
            _Segment(
                float(get("x1", 0)),
                float(get("y1", 0)),
                float(get("x2", 0)),
                float(get("y2", 0)),
                get("stroke", "#000000"),
                float(get("stroke-width", 1)),
                get("marker-end") is not None,
            )
        )
    elif tag == "path" and get("fill") == "none":  # dusty's paths: M then L (a polyline) or one Q
        d = get("d", "")
        numbers = [float(v) for v in d.replace("M", " ").replace("L", " ").replace("Q", " ").split()]
        corners = list(zip(numbers[0::2], numbers[1::2]))
        if "Q" in d:  # a quadratic curve, as 24 straight pieces
            p0, p1, p2 = corners
            corners = [
                (
                    (1 - t) ** 2 * p0[0] + 2 * (1 - t) * t * p1[0] + t * t * p2[0],
                    (1 - t) ** 2 * p0[1] + 2 * (1 - t) * t * p1[1] + t * t * p2[1],
                )
                for t in (k / 24 for k in range(25))
            ]
        colour, width = get("stroke", "#000000"), float(get("stroke-width", 1))
        arrow = get("marker-end") is not None
        for k, ((x1, y1), (x2, y2)) in enumerate(itertools.pairwise(corners)):
            layer.segments.append(_Segment(x1, y1, x2, y2, colour, width, arrow and k == len(corners) - 2))
    elif tag == "path" and get("fill-rule") == "evenodd":  # closed rings: a map drawing's shapes (mapsvg)
        layer.fills.append(_fill(get))
    elif tag == "circle":  # a dot, as a polygon of 32 corners
        cx, cy, r = float(get("cx", 0)), float(get("cy", 0)), float(get("r", 0))
        ring = [(cx + r * math.cos(k * math.pi / 16), cy + r * math.sin(k * math.pi / 16)) for k in range(32)]
        stroke = get("stroke", "none")
        width = float(get("stroke-width", 0)) if stroke != "none" else 0.0
        layer.dots.append(_Fill([ring], get("fill", "#000000"), stroke, width))
    elif tag == "text" and element.text:
        anchor = {"middle": "center", "end": "right"}.get(get("text-anchor", "start"), "left")
        layer.labels.append(
            _Label(
                float(get("x", 0)),
                float(get("y", 0)),
                element.text,
                float(get("font-size", inherited_font or 12)),
                anchor,
                get("font-weight") == "bold",
                get("fill", "#000000"),
            )
        )


class _Colours:
    """SVG colours ('#rrggbb' or 'none') as an RGBA array, each colour converted once."""

    def __init__(self) -> None:
        self.known: dict[str, tuple[float, float, float, float]] = {"none": (0.0, 0.0, 0.0, 0.0)}

    def __call__(self, colours: list[str]) -> NDArray[np.float64]:
        import numpy as np

        out = []
        for colour in colours:
            if colour not in self.known:
                red, green, blue = (int(colour[i : i + 2], 16) / 255 for i in (1, 3, 5))
                self.known[colour] = (red, green, blue, 1.0)
            out.append(self.known[colour])
        return np.array(out, dtype=np.float64)
