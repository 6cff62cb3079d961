"""Walks over an apartment's doors: the one breadth-first search every stage uses.

A graph is given as CSR arrays: the neighbours of room ``i`` are
``targets[indptr[i]:indptr[i + 1]]`` (``Rewards`` holds its moves this way; ``adjacency``
builds them from doors, which go both ways). Reversing the arrays walks a directed
graph backwards (see ``reverse``).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

Array = np.ndarray


def adjacency(n_rooms: int, doors: Sequence[tuple[int, int]] | Array) -> tuple[Array, Array]:
    """CSR arrays of the undirected graph of ``doors`` (pairs of room indices), neighbours in door order."""
    pairs = np.asarray(doors, dtype=np.int64).reshape(-1, 2)
    source = np.concatenate([pairs[:, 0], pairs[:, 1]])
    target = np.concatenate([pairs[:, 1], pairs[:, 0]])
    order = np.argsort(source, kind="stable")
    indptr = np.zeros(n_rooms + 1, dtype=np.int64)
    np.cumsum(np.bincount(source, minlength=n_rooms), out=indptr[1:])
    return indptr, target[order]


def reverse(indptr: Array, targets: Array) -> tuple[Array, Array]:
    """The CSR arrays of the same moves taken backwards (from each move's target to its source)."""
    n_rooms = len(indptr) - 1
    source = np.repeat(np.arange(n_rooms, dtype=np.int64), np.diff(indptr))
    order = np.argsort(targets, kind="stable")
    into = np.zeros(n_rooms + 1, dtype=np.int64)
    np.cumsum(np.bincount(targets, minlength=n_rooms), out=into[1:])
    return into, source[order]


def distances(indptr: Array, targets: Array, starts: Iterable[int]) -> Array:
    """Breadth-first: the fewest moves from any of ``starts`` to each room, -1 where none leads (int64)."""
    distance = [-1] * (len(indptr) - 1)
    _walk(indptr.tolist(), targets.tolist(), distance, list(starts), None)
    return np.array(distance, dtype=np.int64)


def reached(indptr: Array, targets: Array, starts: Iterable[int]) -> Array:
    """Per room: can it be reached from one of ``starts`` (bool)?"""
    return distances(indptr, targets, starts) >= 0


def labels(n_rooms: int, a: Array, b: Array) -> Array:
    """Per room, the smallest room of its connected part, for the undirected doors ``a[i]``-``b[i]``.

    Vectorised (hooking each part's root under the smaller one across every door, then halving the
    paths to the roots until each points at its root), in a few passes over the doors whatever the
    graph's diameter: a 1000 x 1000 grid takes two.
    """
    root = np.arange(n_rooms, dtype=np.int64)
    while a.size:
        ra, rb = root[a], root[b]
        low, high = np.minimum(ra, rb), np.maximum(ra, rb)
        apart = low != high
        if not apart.any():
            break
        np.minimum.at(root, high[apart], low[apart])  # roots only point at smaller roots: no cycle
        while True:
            jumped = root[root]
            if np.array_equal(jumped, root):
                break
            root = jumped
    return root


def components(indptr: Array, targets: Array) -> list[list[int]]:
    """The connected parts of an undirected graph, each in room order, ordered by their first room."""
    begin, following = indptr.tolist(), targets.tolist()
    label = [-1] * (len(begin) - 1)
    parts: list[list[int]] = []
    for start in range(len(label)):
        if label[start] < 0:
            part = _walk(begin, following, label, [start], len(parts))
            parts.append(sorted(part))
    return parts


def _walk(begin: list[int], following: list[int], value: list[int], starts: list[int], label: int | None) -> list[int]:
    """Breadth-first from ``starts`` over the rooms whose ``value`` is -1: each room reached gets its
    distance (``label`` None) or ``label``; returns the rooms reached, in the order they were reached."""
    frontier = []
    for room in starts:
        if value[room] < 0:
            value[room] = 0 if label is None else label
            frontier.append(room)
    order = list(frontier)
    level = 0
    while frontier:
        level += 1
        mark = level if label is None else label
        next_frontier = []
        for room in frontier:
            for other in following[begin[room] : begin[room + 1]]:
                if value[other] < 0:
                    value[other] = mark
                    next_frontier.append(other)
        order.extend(next_frontier)
        frontier = next_frontier
    return order
