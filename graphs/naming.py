"""Letters for the points of a map, in the order the thesis's figures use.

Boundary corners (bifurcation points on the boundary) come first, in the
order of the boundary cycle, starting from the corner whose label is all
``1`` (thesis: ``A (1 1 1)``) when there is one; then interior bifurcation
points, ordered by the first-lettered corner a curve joins them to; then the
remaining (degenerate) points, all lettered ``A, B, C, ...`` (``A1, B1, ...``
after ``Z``).  Transition points are named ``T1, T2, ...``.  Names the tracer
already gave are kept and never reused.

The thesis letters its figures clockwise: Fig. 2.9 has ``A (1 1 1)``,
``B (1 0 1)`` joined by ``AB [1 - 1]``, and interior points ``G (1 1 0)``
(joined to A) and ``H (0 0 1)`` (joined to B).  The tracer's cycle is
counter-clockwise, so by default (``clockwise=True``) it is walked backwards
for naming; ``clockwise=False`` letters counter-clockwise.
"""

from __future__ import annotations

import itertools
import string
from collections.abc import Iterator

import numpy as np

from tracer.result import WorkspaceMap
from tracer.status import PointKind

from .labels import label_entries

__all__ = ["letters", "reverses_cycle", "naming_order", "point_names"]


def letters() -> Iterator[str]:
    """The infinite sequence ``A, ..., Z, A1, ..., Z1, A2, ...``.

    Examples
    --------
    >>> seq = letters()
    >>> [next(seq) for _ in range(28)][-3:]
    ['Z', 'A1', 'B1']
    """
    for round_ in itertools.count():
        for ch in string.ascii_uppercase:
            yield ch if round_ == 0 else f"{ch}{round_}"


def reverses_cycle(wmap: WorkspaceMap, clockwise: bool = True) -> bool:
    """Whether naming walks ``wmap.boundary`` backwards to go the requested way round.

    The direction is measured (signed shoelace area of the boundary
    polyline); a cycle whose orientation cannot be measured counts as
    counter-clockwise, the tracer's convention.

    Examples
    --------
    >>> from graphs.demo import square_map
    >>> reverses_cycle(square_map()), reverses_cycle(square_map(), clockwise=False)
    (True, False)
    """
    p = np.asarray(wmap.boundary_polyline(), dtype=float) if wmap.boundary else np.zeros((0, 2))
    ccw = True
    if p.ndim == 2 and p.shape[0] >= 3 and p.shape[1] >= 2:
        x, y = p[:, 0], p[:, 1]
        ccw = float(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1])) >= 0.0
    return ccw == clockwise


def _cycle_points(wmap: WorkspaceMap, clockwise: bool) -> list[int]:
    """Point positions met walking the boundary cycle, each once, in order."""
    walk: list[int] = []
    for piece in wmap.boundary:
        c = wmap.curves[piece.curve]
        walk += [pos for pos in ((c.end, c.start) if piece.reversed else (c.start, c.end)) if pos is not None]
    if walk and reverses_cycle(wmap, clockwise):
        walk = [walk[0]] + walk[:0:-1]  # same start, other direction
    return list(dict.fromkeys(walk))


def naming_order(wmap: WorkspaceMap, clockwise: bool = True) -> list[int]:
    """Positions of ``wmap.points`` in naming order (every point exactly once).

    Parameters
    ----------
    wmap : WorkspaceMap
    clockwise : bool, optional
        Letter the corners clockwise, as the thesis does (the tracer's cycle
        runs counter-clockwise and is then walked backwards); ``False`` for
        counter-clockwise.

    Returns
    -------
    list of int
        Boundary corners in cycle order (rotated to start at the all-``1``
        corner), other boundary bifurcation points, interior bifurcation
        points (by the earliest corner they are joined to), degenerate points,
        then transition points (those on the cycle in cycle order first).
        Remaining ties are broken by position.

    Examples
    --------
    >>> from graphs.demo import square_map
    >>> naming_order(square_map()), naming_order(square_map(), clockwise=False)
    ([0, 1, 2, 3, 4, 5], [0, 3, 2, 1, 4, 5])
    """
    pts = wmap.points
    n_in = len(wmap.label_indices)
    cycle = _cycle_points(wmap, clockwise)

    def is_corner(pos: int) -> bool:
        return pts[pos].kind is PointKind.BIFURCATION and pts[pos].on_boundary

    corners = [pos for pos in cycle if is_corner(pos)]
    ones = [
        k for k, pos in enumerate(corners)
        if all(e == "1" for e in label_entries(pts[pos].active, wmap.label_indices, n_in))
    ]
    if ones:
        corners = corners[ones[0]:] + corners[: ones[0]]
    rest = [pos for pos in range(len(pts)) if pos not in corners]
    corners += [pos for pos in rest if is_corner(pos)]
    rank = {pos: k for k, pos in enumerate(corners)}
    joined: dict[int, int] = {}
    for c in wmap.curves:
        for a, b in ((c.start, c.end), (c.end, c.start)):
            if a is not None and b in rank:
                joined[a] = min(joined.get(a, len(rank)), rank[b])
    interior = [pos for pos in rest if pts[pos].kind is PointKind.BIFURCATION and not pts[pos].on_boundary]
    groups = [
        corners,
        sorted(interior, key=lambda pos: (joined.get(pos, len(rank)), pos)),
        [pos for pos in rest if pts[pos].kind not in (PointKind.BIFURCATION, PointKind.TRANSITION)],
        [pos for pos in cycle if pts[pos].kind is PointKind.TRANSITION]
        + [pos for pos in rest if pts[pos].kind is PointKind.TRANSITION and pos not in cycle],
    ]
    return [pos for group in groups for pos in group]


def point_names(wmap: WorkspaceMap, clockwise: bool = True) -> dict[int, str]:
    """A unique name for every point position: the tracer's name, else a letter or ``T<k>``.

    Parameters
    ----------
    wmap : WorkspaceMap
    clockwise : bool, optional
        See :func:`naming_order`.

    Returns
    -------
    dict of int to str
        Position in ``wmap.points`` -> name.

    Examples
    --------
    >>> from graphs.demo import square_map
    >>> point_names(square_map())
    {0: 'A', 1: 'B', 2: 'C', 3: 'D', 4: 'T1', 5: 'T2'}
    """
    used = {p.name for p in wmap.points if p.name}
    letter_seq = (x for x in letters() if x not in used)
    trans_seq = (f"T{k}" for k in itertools.count(1) if f"T{k}" not in used)
    names: dict[int, str] = {}
    for pos in naming_order(wmap, clockwise):
        p = wmap.points[pos]
        if p.name:
            names[pos] = p.name
            continue
        name = next(trans_seq) if p.kind is PointKind.TRANSITION else next(letter_seq)
        used.add(name)
        names[pos] = name
    return dict(sorted(names.items()))
