"""Where rooms touch: the pixel edges between two rooms' pixels, which make their doors.

Two rooms touch along an edge where a pixel of one is the left, right, upper or lower neighbour
of a pixel of the other; the length of their contact is the number of such edges times the pixel
size. They share a door when that length is at least the door width.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Contacts:
    """Every pair of labels that touch, as arrays in order of (a, b)."""

    pairs: np.ndarray
    """int64 (m, 2): labels a < b."""
    edges: np.ndarray
    """int64 (m,): how many pixel edges they share."""
    midpoints: np.ndarray
    """float (m, 2): the mean of the edges' midpoints, in array pixels (x, y); a pixel's centre is at +0.5."""
    lines: np.ndarray
    """float (m, 4): x1, y1, x2, y2, the contact as one straight line along its longer extent."""


def contacts(labels: np.ndarray) -> Contacts:
    """The contacts between the labels (> 0) of ``labels``."""
    keys, xs, ys = [], [], []
    top = int(labels.max(initial=0)) + 1
    for left, right, dx, dy in (
        (labels[:, :-1], labels[:, 1:], 1.0, 0.5),  # side by side: a vertical edge at x = column + 1
        (labels[:-1, :], labels[1:, :], 0.5, 1.0),  # one above the other: a horizontal edge at y = row + 1
    ):
        touching = (left > 0) & (right > 0) & (left != right)
        rows, columns = np.nonzero(touching)
        a, b = left[touching].astype(np.int64), right[touching].astype(np.int64)
        keys.append(np.minimum(a, b) * top + np.maximum(a, b))
        xs.append(columns + dx)
        ys.append(rows + dy)
    key = np.concatenate(keys)
    if not len(key):
        empty = np.zeros((0, 2))
        return Contacts(np.zeros((0, 2), dtype=np.int64), np.zeros(0, dtype=np.int64), empty, np.zeros((0, 4)))
    x, y = np.concatenate(xs).astype(np.float64), np.concatenate(ys).astype(np.float64)
    order = np.argsort(key, kind="stable")
    key, x, y = key[order], x[order], y[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    counts = np.diff(np.r_[starts, len(key)])
    mean_x, mean_y = np.add.reduceat(x, starts) / counts, np.add.reduceat(y, starts) / counts
    low_x, high_x = np.minimum.reduceat(x, starts), np.maximum.reduceat(x, starts)
    low_y, high_y = np.minimum.reduceat(y, starts), np.maximum.reduceat(y, starts)
    across = (high_x - low_x) >= (high_y - low_y)
    lines = np.where(
        across[:, None],
        np.column_stack([low_x - 0.5, mean_y, high_x + 0.5, mean_y]),
        np.column_stack([mean_x, low_y - 0.5, mean_x, high_y + 0.5]),
    )
    pair = key[starts]
    return Contacts(
        np.column_stack([pair // top, pair % top]), counts.astype(np.int64), np.column_stack([mean_x, mean_y]), lines
    )
