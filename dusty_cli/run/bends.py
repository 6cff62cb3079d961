"""Where the lines of a plan go: arrows from box to box, and lines bent around the boxes they would cross.

A door or arrow whose straight centre line would cross a third room's box is bent into a
quadratic curve that crosses fewer boxes, tried at growing offsets on either side. The boxes
are kept in a uniform grid of buckets (``BoxIndex``), so a line is tested only against the boxes
near it: bending costs about the lines' length, not lines times boxes. Plans with more than
``BEND_UP_TO`` rooms or ``BEND_LINES_UP_TO`` doors are drawn with straight lines only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

Point = tuple[float, float]
Box = tuple[float, float, float, float]
"""x, y (top left), width, height."""

BEND_UP_TO = 4000
"""Lines that would cross another room's box are bent around it in plans of up to this many rooms ..."""
BEND_LINES_UP_TO = 10_000
"""... and up to this many lines (each pair of rooms once; the best moves run along doors, so: doors)."""
MARGIN = 3.0
"""A line this close to a box (in pixels) counts as crossing it."""
_OFFSETS = (0.2, -0.2, 0.35, -0.35, 0.5, -0.5, 0.7, -0.7, 0.9, -0.9)


def rounded(value: float) -> float:
    """Rounded to 2 decimals, and never -0.0: every number of a scene."""
    return round(float(value), 2) + 0.0


class BoxIndex:
    """Boxes bucketed by their centre on a grid of cells a little larger than the largest box: a point within
    ``MARGIN`` of a box lies in the box's bucket or a neighbouring one, so a line is tested only against the
    boxes in the buckets along it (and two around)."""

    def __init__(self, boxes: Sequence[Box]) -> None:
        self.rects: NDArray[np.float64] = np.asarray(boxes, dtype=np.float64).reshape(len(boxes), 4)
        if not len(boxes):
            self.rects = np.zeros((1, 4))  # one box far away, so the arrays below are never empty
            self.rects[0, :2] = -1e9
        self.size = np.maximum(self.rects[:, 2:].max(axis=0) + 2 * MARGIN + 1, 1.0)
        keys = np.floor((self.rects[:, :2] + self.rects[:, 2:] / 2) / self.size).astype(np.int64)
        self.low = keys.min(axis=0) - 2
        self.shape = keys.max(axis=0) + 3 - self.low  # columns, rows, with two empty around
        flat = (keys[:, 1] - self.low[1]) * self.shape[0] + (keys[:, 0] - self.low[0])
        self.members = np.argsort(flat, kind="stable")  # box numbers, bucket by bucket
        self.starts = np.searchsorted(flat[self.members], np.arange(int(self.shape[0] * self.shape[1]) + 1))

    def near(self, line: Sequence[Point]) -> NDArray[np.intp]:
        """The boxes that the polyline ``line`` may come within ``MARGIN`` of, in index order (a few more)."""
        points = np.asarray(line, dtype=np.float64) / self.size
        steps = points[1:] - points[:-1]
        counts = np.ceil(np.abs(steps).max(axis=1) * 2).astype(np.int64) + 1  # samples at most half a bucket apart
        piece = np.repeat(np.arange(len(steps)), counts)
        at = np.arange(len(piece)) - np.repeat(np.cumsum(counts) - counts, counts)
        samples = points[:-1][piece] + steps[piece] * (at / np.maximum(counts - 1, 1)[piece])[:, None]
        cells = np.unique(np.floor(samples).astype(np.int64) - self.low, axis=0)
        around = (cells[:, None, :] + _AROUND[None, :, :]).reshape(-1, 2)
        around = around[(around >= 0).all(axis=1) & (around < self.shape).all(axis=1)]
        buckets = np.unique(around[:, 1] * self.shape[0] + around[:, 0])
        first, last = self.starts[buckets], self.starts[buckets + 1]
        sizes = last - first
        offsets = np.arange(int(sizes.sum())) - np.repeat(np.cumsum(sizes) - sizes, sizes)
        found: NDArray[np.intp] = np.sort(self.members[np.repeat(first, sizes) + offsets])
        return found


_AROUND = np.array([(dx, dy) for dy in range(-2, 3) for dx in range(-2, 3)], dtype=np.int64)
"""The buckets two around a sample: a point between two samples is within one bucket of one of them."""


def bends(
    boxes: Sequence[Box], pairs: Sequence[tuple[int, int]], page: tuple[float, float, float, float]
) -> dict[tuple[int, int], Point]:
    """For each pair of rooms whose straight centre line would cross a third room's box, the control
    point of a quadratic curve that crosses fewer boxes (tried at growing offsets, on either side),
    staying on the ``page`` (left, top, right, bottom). Keys are ``(min, max)`` of the pair."""
    keys = list(dict.fromkeys((min(a, b), max(a, b)) for a, b in pairs))  # each pair once, in order
    if len(boxes) > BEND_UP_TO or len(boxes) < 3 or len(keys) > BEND_LINES_UP_TO:
        return {}
    index = BoxIndex(boxes)
    out: dict[tuple[int, int], Point] = {}
    for key in keys:
        (ax, ay), (bx, by) = middle(boxes[key[0]]), middle(boxes[key[1]])
        fewest = _crossed(index, [(ax, ay), (bx, by)], key)
        if not fewest:
            continue
        length = math.hypot(bx - ax, by - ay)
        nx, ny = -(by - ay) / length, (bx - ax) / length
        mx, my = (ax + bx) / 2, (ay + by) / 2
        for offset in _OFFSETS:
            control = (mx + nx * offset * length, my + ny * offset * length)
            line = _sample((ax, ay), control, (bx, by))
            if not all(page[0] <= x <= page[2] and page[1] <= y <= page[3] for x, y in line):
                continue
            crossed = _crossed(index, line, key)
            if crossed < fewest:
                fewest, out[key] = crossed, control
                if not crossed:
                    break
    return out


def between(a: Box, b: Box, shift: float) -> tuple[Point, Point]:
    """An arrow from box ``a`` to box ``b``: along their centre line (over the door), shifted ``shift``
    to its right (so two opposite moves stay apart), from the edge of ``a`` to just inside the edge of ``b``."""
    ax, ay = a[0] + a[2] / 2, a[1] + a[3] / 2
    bx, by = b[0] + b[2] / 2, b[1] + b[3] / 2
    dx, dy = bx - ax, by - ay
    length = math.hypot(dx, dy) or 1.0
    ux, uy = dx / length, dy / length
    sx, sy = ax - uy * shift, ay + ux * shift
    ex, ey = bx - uy * shift, by + ux * shift
    t_out = _exit(sx, sy, ux, uy, a)
    t_in = length - _exit(ex, ey, -ux, -uy, b)
    start = (sx + ux * (t_out - 0.5), sy + uy * (t_out - 0.5))
    end = (sx + ux * (t_in + 0.5), sy + uy * (t_in + 0.5))
    return ((rounded(start[0]), rounded(start[1])), (rounded(end[0]), rounded(end[1])))


def curve(a: Box, b: Box, control: Point, shift: float) -> tuple[Point, Point, Point]:
    """The part of the quadratic curve from the middle of box ``a`` to the middle of box ``b`` (bent
    through ``control``, moved ``shift`` to its right) that runs from the edge of ``a`` to just inside ``b``."""
    p0, p2 = middle(a), middle(b)
    length = math.hypot(p2[0] - p0[0], p2[1] - p0[1]) or 1.0
    nx, ny = -(p2[1] - p0[1]) / length * shift, (p2[0] - p0[0]) / length * shift
    p0, p1, p2 = (p0[0] + nx, p0[1] + ny), (control[0] + nx, control[1] + ny), (p2[0] + nx, p2[1] + ny)

    def inside(point: Point, box: Box) -> bool:
        return box[0] < point[0] < box[0] + box[2] and box[1] < point[1] < box[1] + box[3]

    def edge(box: Box, start_inside: bool, lo: float, hi: float) -> float:
        for _ in range(40):  # the last t still inside (start_inside) or the first t inside (not)
            mid = (lo + hi) / 2
            if inside(_bezier(p0, p1, p2, mid), box) == start_inside:
                lo = mid
            else:
                hi = mid
        return lo if start_inside else hi

    t0 = edge(a, True, 0.0, 1.0)
    t1 = edge(b, False, t0, 1.0)
    # the piece of the curve between t0 and t1 is itself a quadratic curve (its blossom is the control point)
    start, end = _bezier(p0, p1, p2, t0), _bezier(p0, p1, p2, t1)
    mid = [(1 - t0) * (1 - t1) * p0[i] + ((1 - t0) * t1 + t0 * (1 - t1)) * p1[i] + t0 * t1 * p2[i] for i in (0, 1)]
    return (
        (rounded(start[0]), rounded(start[1])),
        (rounded(mid[0]), rounded(mid[1])),
        (rounded(end[0]), rounded(end[1])),
    )


def middle(box: Box) -> Point:
    return box[0] + box[2] / 2, box[1] + box[3] / 2


def _sample(p0: Point, p1: Point, p2: Point, steps: int = 16) -> list[Point]:
    return [_bezier(p0, p1, p2, i / steps) for i in range(steps + 1)]


def _bezier(p0: Point, p1: Point, p2: Point, t: float) -> Point:
    u = 1 - t
    return (u * u * p0[0] + 2 * u * t * p1[0] + t * t * p2[0], u * u * p0[1] + 2 * u * t * p1[1] + t * t * p2[1])


def _crossed(index: BoxIndex, line: list[Point], ends: tuple[int, int]) -> int:
    """How many boxes besides those of ``ends`` the polyline passes through (with a margin of ``MARGIN``)."""
    candidates = index.near(line)
    if not len(candidates):
        return 0
    rects = index.rects[candidates]
    xs, ys = [p[0] for p in line], [p[1] for p in line]
    keep = (
        (rects[:, 0] - MARGIN < max(xs))
        & (rects[:, 0] + rects[:, 2] + MARGIN > min(xs))
        & (rects[:, 1] - MARGIN < max(ys))
        & (rects[:, 1] + rects[:, 3] + MARGIN > min(ys))
        & (candidates != ends[0])
        & (candidates != ends[1])
    )
    if not keep.any():
        return 0
    rects = rects[keep]
    x0, y0 = rects[:, 0] - MARGIN, rects[:, 1] - MARGIN
    x1, y1 = rects[:, 0] + rects[:, 2] + MARGIN, rects[:, 1] + rects[:, 3] + MARGIN
    points = np.asarray(line, dtype=np.float64)
    start, step = points[:-1, None, :], (points[1:] - points[:-1])[:, None, :]  # segments x rectangles
    # Liang-Barsky: the part of each segment inside each rectangle, all at once
    low = np.zeros((len(points) - 1, len(rects)))
    high = np.ones_like(low)
    hit = np.ones(low.shape, dtype=bool)
    for axis, lo_edge, hi_edge in ((0, x0, x1), (1, y0, y1)):
        p = np.broadcast_to(step[:, :, axis], low.shape)
        q_low, q_high = start[:, :, axis] - lo_edge, hi_edge - start[:, :, axis]
        flat = np.abs(p) < 1e-12
        hit &= ~flat | ((q_low >= 0) & (q_high >= 0))
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = -q_low / p, q_high / p
        low = np.where(flat, low, np.maximum(low, np.minimum(t1, t2)))
        high = np.where(flat, high, np.minimum(high, np.maximum(t1, t2)))
    crossed = (hit & (low < high)).any(axis=0)
    return int(crossed.sum())


def _exit(px: float, py: float, ux: float, uy: float, box: Box) -> float:
    """How far from (px, py), inside ``box``, a ray along (ux, uy) goes before it leaves the box."""
    x, y, w, h = box
    limits = []
    if ux > 1e-12:
        limits.append((x + w - px) / ux)
    elif ux < -1e-12:
        limits.append((x - px) / ux)
    if uy > 1e-12:
        limits.append((y + h - py) / uy)
    elif uy < -1e-12:
        limits.append((y - py) / uy)
    return max(0.0, min(limits)) if limits else 0.0
