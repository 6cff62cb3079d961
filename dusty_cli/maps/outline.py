"""Outlines traced from pixels: closed rings around a mask, simplified to a bounded number of points.

The rings run between the pixels' centres where the mask changes (marching squares,
``skimage.measure.find_contours`` at level 0.5), so two rooms side by side share their edge; then
Douglas-Peucker (``skimage.measure.approximate_polygon``) drops points, with a tolerance that grows
until the rings hold at most ``limit`` points. Outer rings and holes run in opposite directions, so a
renderer fills them right with either fill rule. Coordinates are array pixels, a pixel's centre at +0.5.
"""

from __future__ import annotations

import numpy as np

from dusty_cli.maps.needs import skimage

Ring = tuple[tuple[float, float], ...]

MAX_POINTS = 300
"""The most points of one room's outline."""
TOLERANCES = (0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0)
"""Douglas-Peucker tolerances tried in turn, in pixels."""


def outline(mask: np.ndarray, limit: int = MAX_POINTS, smallest: float = 1.0) -> tuple[Ring, ...]:
    """The rings around the True pixels of ``mask``; rings enclosing less than ``smallest`` pixels are dropped."""
    measure = skimage("measure")
    rows = np.flatnonzero(mask.any(axis=1))
    if not len(rows):
        return ()
    columns = np.flatnonzero(mask.any(axis=0))
    top, left = int(rows[0]), int(columns[0])
    part = np.pad(mask[top : int(rows[-1]) + 1, left : int(columns[-1]) + 1], 1).astype(np.float64)
    contours = [c for c in measure.find_contours(part, 0.5) if abs(_area(c)) >= smallest]
    rings: list[np.ndarray] = []
    for tolerance in TOLERANCES:
        rings = [measure.approximate_polygon(c, tolerance) for c in contours]
        rings = [r for r in rings if len(r) >= 4]
        if sum(len(r) - 1 for r in rings) <= limit:
            break
    else:  # still too many: keep the largest rings that fit
        rings.sort(key=lambda r: -abs(_area(r)))
        kept, total = [], 0
        for ring in rings:
            if total + len(ring) - 1 <= limit:
                kept.append(ring)
                total += len(ring) - 1
        rings = kept
    out = []
    for ring in rings:
        points = ring[:-1]  # find_contours closes each ring by repeating its first point
        out.append(tuple((float(c) - 1 + left + 0.5, float(r) - 1 + top + 0.5) for r, c in points))
    return tuple(out)


def _area(contour: np.ndarray) -> float:
    """The signed area of a closed (row, column) contour."""
    y, x = contour[:, 0], contour[:, 1]
    return float(0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
