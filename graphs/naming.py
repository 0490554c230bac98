"""Letters for the points of a map, in the order the thesis's figures use.

Boundary corners (bifurcation points on the boundary) come first, ordered by
their position along the boundary polyline (the arc length of the nearest
point on it, see :func:`boundary_positions`), walked clockwise from the corner
whose label is all ``1`` (thesis: ``A (1 1 1)``) when there is one, else from
the first corner met; then interior bifurcation points, ordered by the
first-lettered corner a curve joins them to; then the remaining (degenerate)
points, all lettered ``A, B, C, ...`` (``A1, B1, ...`` after ``Z``).
Transition points get lowercase letters ``a, b, c, ...``: those on the
boundary in the same walking order, then interior ones by the earliest-named
point a curve joins them to (ties by point index).  A corner that the
boundary walk passes along another curve (the serial arm's ``(1 0 0)``, on
the inner arc where two curves coincide) is placed where it lies on the
polyline, not where the cycle's vertices put it.  Names the tracer already
gave are kept and never reused.

The thesis letters its planar-platform figures clockwise: Fig. 2.9 has
``A (1 1 1)``, ``B (1 0 1)`` joined by ``AB [1 - 1]``, and interior points
``G (1 1 0)`` (joined to A) and ``H (0 0 1)`` (joined to B).  The tracer's
cycle is counter-clockwise, so by default (``clockwise=True``) it is walked
backwards for naming; ``clockwise=False`` letters counter-clockwise, which is
the order of the serial arm's figures (Fig. 2.5-2.7: ``A (1 1 1)``,
``B (1 0 0)``, ``C (0 1 1)``, ``D (0 0 0)`` down the inner arc, ``c``, ``d``
on the far boundary next to A).
"""

from __future__ import annotations

import itertools
import string
from collections.abc import Iterator

import numpy as np

from tracer import WorkspaceMap
from tracer import PointKind

from graphs.labels import label_entries

__all__ = ["letters", "lowercase_letters", "reverses_cycle", "boundary_positions", "naming_order", "point_names"]


def letters(alphabet: str = string.ascii_uppercase) -> Iterator[str]:
    """The infinite sequence ``A, ..., Z, A1, ..., Z1, A2, ...`` (over ``alphabet``).

    Examples
    --------
    >>> seq = letters()
    >>> [next(seq) for _ in range(28)][-3:]
    ['Z', 'A1', 'B1']
    """
    for round_ in itertools.count():
        for ch in alphabet:
            yield ch if round_ == 0 else f"{ch}{round_}"


def lowercase_letters() -> Iterator[str]:
    """The infinite sequence ``a, ..., z, a1, ..., z1, a2, ...`` (transition points).

    Examples
    --------
    >>> seq = lowercase_letters()
    >>> [next(seq) for _ in range(27)][::13]
    ['a', 'n', 'a1']
    """
    return letters(string.ascii_lowercase)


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


def _arc_position(poly: np.ndarray, cum: np.ndarray, q: np.ndarray) -> float:
    """Arc length, from the polyline's start, of the point of ``poly`` nearest to ``q``."""
    a, b = poly[:-1], poly[1:]
    d = b - a
    len2 = np.einsum("ij,ij->i", d, d)
    t = np.divide(np.einsum("ij,ij->i", q - a, d), len2, out=np.zeros_like(len2), where=len2 > 0)
    t = np.clip(t, 0.0, 1.0)
    dist = np.linalg.norm(a + t[:, None] * d - q, axis=1)
    k = int(np.argmin(dist))
    return float(cum[k] + t[k] * np.sqrt(len2[k]))


def boundary_positions(wmap: WorkspaceMap, clockwise: bool = True) -> dict[int, float]:
    """Where each on-boundary point lies along the boundary polyline, in walking order.

    For every point with ``on_boundary`` set, the nearest point of
    ``wmap.boundary_polyline()`` (the polyline of
    :func:`graphs.measures.boundary_polyline`) to the point's ``r`` is found;
    its arc length is measured from the polyline's start in the naming
    direction (see :func:`reverses_cycle`) and reduced to ``[0, L)``, ``L``
    being the polyline's length.

    Parameters
    ----------
    wmap : WorkspaceMap
    clockwise : bool, optional
        Measure clockwise (the default) or counter-clockwise.

    Returns
    -------
    dict of int to float
        Position in ``wmap.points`` -> arc length.  Empty when the polyline
        has fewer than two vertices; points whose ``r`` is not finite or has
        another dimension are left out.

    Examples
    --------
    >>> from graphs.demo import square_map
    >>> {pos: round(s, 3) for pos, s in boundary_positions(square_map()).items()}
    {0: 0.0, 1: 1.0, 2: 2.0, 3: 3.0, 4: 1.75, 5: 3.25}
    """
    poly = np.asarray(wmap.boundary_polyline(), dtype=float) if wmap.boundary else np.zeros((0, 2))
    if poly.ndim != 2 or poly.shape[0] < 2:
        return {}
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(poly, axis=0), axis=1))])
    total = float(cum[-1])
    backwards = reverses_cycle(wmap, clockwise)
    out: dict[int, float] = {}
    for pos, p in enumerate(wmap.points):
        q = np.asarray(p.r, dtype=float).ravel()
        if not p.on_boundary or q.shape != poly.shape[1:] or not np.all(np.isfinite(q)):
            continue
        s = _arc_position(poly, cum, q)
        s = total - s if backwards else s
        out[pos] = s % total if total > 0 else 0.0
    return out


def _transitions_by_neighbour(wmap: WorkspaceMap, todo: list[int], rank: dict[int, int]) -> list[int]:
    """Interior transitions, each next by the lowest rank of a point joined to it, then index."""
    pts = wmap.points
    nbrs: dict[int, set[int]] = {pos: set() for pos in todo}
    for c in wmap.curves:
        if c.start is not None and c.end is not None:
            for a, b in ((c.start, c.end), (c.end, c.start)):
                if a in nbrs and b != a:
                    nbrs[a].add(b)
    rank = dict(rank)

    def key(pos: int) -> tuple[float, int, int]:
        return (min((rank[n] for n in nbrs[pos] if n in rank), default=float("inf")), pts[pos].index, pos)

    out: list[int] = []
    left = set(todo)
    while left:
        pos = min(left, key=key)
        out.append(pos)
        rank[pos] = len(rank)
        left.remove(pos)
    return out


def naming_order(wmap: WorkspaceMap, clockwise: bool = True) -> list[int]:
    """Positions of ``wmap.points`` in naming order (every point exactly once).

    Parameters
    ----------
    wmap : WorkspaceMap
    clockwise : bool, optional
        Letter the boundary clockwise, as the thesis's planar-platform figures
        do (the tracer's cycle runs counter-clockwise and is then walked
        backwards); ``False`` for counter-clockwise.

    Returns
    -------
    list of int
        Boundary corners by their position along the boundary walk (see
        :func:`boundary_positions`), starting at the first all-``1`` corner,
        else at the first corner; interior bifurcation points (by the earliest
        corner they are joined to); degenerate points; transition points on the
        boundary in the walking order, starting after that corner; then interior
        transition points, each next by the earliest point joined to it (ties by
        ``MapPoint.index``).  Points flagged ``on_boundary`` that cannot be
        placed on the polyline follow the placed ones of their group.
        Remaining ties are broken by position.

    Examples
    --------
    >>> from graphs.demo import square_map
    >>> naming_order(square_map()), naming_order(square_map(), clockwise=False)
    ([0, 1, 2, 3, 4, 5], [0, 3, 2, 1, 5, 4])
    """
    pts = wmap.points
    n_in = len(wmap.label_indices)
    where = boundary_positions(wmap, clockwise)

    def is_kind(pos: int, kind: PointKind, on_boundary: bool) -> bool:
        return pts[pos].kind is kind and pts[pos].on_boundary == on_boundary

    everyone = range(len(pts))
    corners = [pos for pos in everyone if is_kind(pos, PointKind.BIFURCATION, True)]
    placed = sorted((pos for pos in corners if pos in where), key=lambda pos: (where[pos], pos))
    ones = [pos for pos in placed if all(e == "1" for e in label_entries(pts[pos].active, wmap.label_indices, n_in))]
    origin = where[(ones or placed)[0]] if placed else 0.0
    span = max(where.values(), default=0.0) + 1.0  # beyond every position: shifted ones keep their order

    def after_origin(pos: int) -> float:
        shift = where[pos] - origin
        return 0.0 if abs(shift) <= 1e-12 * span else shift % span

    def walk(group: list[int]) -> list[int]:
        on = sorted((pos for pos in group if pos in where), key=lambda pos: (after_origin(pos), pos))
        return on + [pos for pos in group if pos not in where]

    corners = walk(corners)
    rank = {pos: k for k, pos in enumerate(corners)}
    joined: dict[int, int] = {}
    for c in wmap.curves:
        for a, b in ((c.start, c.end), (c.end, c.start)):
            if a is not None and b in rank:
                joined[a] = min(joined.get(a, len(rank)), rank[b])
    interior = [pos for pos in everyone if is_kind(pos, PointKind.BIFURCATION, False)]
    order = corners + sorted(interior, key=lambda pos: (joined.get(pos, len(rank)), pos))
    order += [pos for pos in everyone if pts[pos].kind not in (PointKind.BIFURCATION, PointKind.TRANSITION)]
    order += walk([pos for pos in everyone if is_kind(pos, PointKind.TRANSITION, True)])
    inner = [pos for pos in everyone if is_kind(pos, PointKind.TRANSITION, False)]
    return order + _transitions_by_neighbour(wmap, inner, {pos: k for k, pos in enumerate(order)})


def point_names(wmap: WorkspaceMap, clockwise: bool = True) -> dict[int, str]:
    """A unique name for every point position: the tracer's name, else a letter.

    Bifurcation and degenerate points get ``A, B, ...``; transition points
    ``a, b, ...``, both in :func:`naming_order`.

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
    {0: 'A', 1: 'B', 2: 'C', 3: 'D', 4: 'a', 5: 'b'}
    """
    used = {p.name for p in wmap.points if p.name}
    upper = (x for x in letters() if x not in used)
    lower = (x for x in lowercase_letters() if x not in used)
    names: dict[int, str] = {}
    for pos in naming_order(wmap, clockwise):
        p = wmap.points[pos]
        names[pos] = p.name or next(lower if p.kind is PointKind.TRANSITION else upper)
    return dict(sorted(names.items()))
