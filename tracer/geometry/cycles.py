"""Closed boundary cycles of a planar map as dense polylines, and their exact polygon moments.

:meth:`WorkspaceMap.area <tracer.base.result.WorkspaceMap.area>` integrates Green's
formula on the cubic Hermite curves through the traced points (with the traced
tangents).  :func:`boundary_cycles` samples the same Hermite curves, so the
dense polylines carry that accuracy into any other integral over the region:
:func:`polygon_moments` gives the area and ``\\iint |x| dA`` of a polygon
exactly (split at ``x = 0``), which the fan of vertical planes
(:mod:`tracer.maps.fan`) needs for Pappus's volume.
"""

from __future__ import annotations

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.base.hermite import HermiteCurve
from tracer.base.junctions import cycle_pieces
from tracer.base.result import BoundaryPiece, WorkspaceMap
from tracer.geometry.polygons import shoelace_area

__all__ = ["boundary_cycles", "cycle_polyline", "cycles_problem", "hermite_points", "polygon_moments"]


def hermite_points(r: np.ndarray, t: np.ndarray, subdivisions: int) -> np.ndarray:
    """Points of the cubic Hermite curve through ``r`` (n, 2) with unit tangents ``t`` (n, 2).

    Each segment ``r[i] -> r[i+1]`` of the :class:`~tracer.base.hermite.HermiteCurve`
    (tangents scaled by the chord length, as in ``WorkspaceMap.area``) is sampled at ``subdivisions`` equal parameter
    steps; the result starts at ``r[0]`` and ends at ``r[-1]``.

    >>> r = np.array([[1.0, 0.0], [0.0, 1.0]])
    >>> t = np.array([[0.0, 1.0], [-1.0, 0.0]])
    >>> hermite_points(r, t, 2).round(3).tolist()
    [[1.0, 0.0], [0.677, 0.677], [0.0, 1.0]]
    """
    if subdivisions < 1:
        raise InvalidInputError(f"subdivisions = {subdivisions!r}: give at least 1")
    return HermiteCurve(r, t).sample(subdivisions)


def cycle_polyline(wmap: WorkspaceMap, cycle: list[BoundaryPiece], subdivisions: int = 8) -> np.ndarray:
    """One boundary cycle as a closed dense ``(n, 2)`` polyline, counter-clockwise, first point repeated last.

    Pieces with traced tangents are sampled on their Hermite curves
    (:func:`hermite_points`); pieces without are kept as traced.  Consecutive
    pieces that meet only approximately are joined by a straight segment, as
    in ``WorkspaceMap.area``.
    """
    parts = []
    for r, t in cycle_pieces(wmap.curves, cycle):
        if t is not None and subdivisions > 1:
            r = hermite_points(r, t, subdivisions)
        parts.append(r)
    if not parts:
        return np.zeros((0, 2))
    pts = np.vstack(parts)
    keep = np.ones(pts.shape[0], bool)
    keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)  # drop the repeated joints of consecutive pieces
    pts = pts[keep]
    if pts.shape[0] > 1 and np.all(pts[0] == pts[-1]):
        pts = pts[:-1]
    if shoelace_area(pts) < 0.0:
        pts = pts[::-1]
    return np.vstack([pts, pts[:1]])


def boundary_cycles(wmap: WorkspaceMap, subdivisions: int = 8) -> list[np.ndarray]:
    """The closed boundary cycles of a planar map (outer boundary first, then ``extra_cycles``).

    Parameters
    ----------
    wmap : WorkspaceMap
        A planar map.
    subdivisions : int
        Hermite samples per traced segment (1: the traced points only).

    Returns
    -------
    list of ndarray
        One closed ``(n, 2)`` polyline per cycle, counter-clockwise, first
        point repeated last; empty when the boundary did not close.

    Examples
    --------
    >>> import tracer
    >>> from tracer.mechanisms import PlanarStewart
    >>> wmap = tracer.map_workspace(PlanarStewart())
    >>> (outer,) = boundary_cycles(wmap)
    >>> area, _ = polygon_moments(outer)
    >>> bool(abs(area - wmap.area()) < 1e-6 * wmap.area())
    True
    """
    if wmap.boundary_status or not wmap.boundary:
        return []
    return [cycle_polyline(wmap, cycle, subdivisions) for cycle in [wmap.boundary, *wmap.extra_cycles]]


def polygon_moments(poly: np.ndarray) -> tuple[float, float]:
    """Signed area and signed ``\\iint |x| dA`` of a closed polygon (positive when counter-clockwise).

    Green's theorem with ``Q = x |x| / 2`` (``dQ/dx = |x|``) integrated exactly
    on every straight edge, edges crossing ``x = 0`` split there:
    ``\\int x^2/2 dy = (y1 - y0)(x0^2 + x0 x1 + x1^2) / 6`` on each part.

    Parameters
    ----------
    poly : array_like, shape (n, 2)
        Vertices; the polygon is closed whether or not the first is repeated last.

    Examples
    --------
    The rectangle ``[-1, 2] x [0, 1]``: area 3, ``\\iint |x| dA = 1/2 + 2``.

    >>> polygon_moments(np.array([[-1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [-1.0, 1.0]]))
    (3.0, 2.5)
    """
    p = np.asarray(poly, float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise InvalidInputError(f"a polygon needs (n, 2) vertices, not shape {p.shape}")
    if p.shape[0] < 3:
        return 0.0, 0.0
    x0, y0 = p[:, 0], p[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    area = shoelace_area(p)
    cross = (x0 * x1) < 0.0
    # split the edges that cross x = 0 at (0, yc)
    with np.errstate(divide="ignore", invalid="ignore"):
        yc = np.where(cross, y0 + (y1 - y0) * x0 / np.where(cross, x0 - x1, 1.0), y1)
    xe = np.where(cross, 0.0, x1)

    def part(xa, ya, xb, yb):
        sign = np.sign(xa + xb)
        return sign * (yb - ya) * (xa * xa + xa * xb + xb * xb) / 6.0

    moment = float(np.sum(part(x0, y0, xe, yc)) + np.sum(np.where(cross, part(0.0 * x0, yc, x1, y1), 0.0)))
    return area, moment


def cycles_problem(cycles: list[np.ndarray], rel_tol: float = 1e-7) -> str:
    """Why closed cycles do not bound disjoint regions (``""`` when they do).

    The area of a map is the sum of its cycles' areas, which is right only when
    no cycle crosses itself and no two overlap (an extra cycle walked over part
    of the outer one counts that part twice).  Overlaps below ``rel_tol`` times
    the total area (cycles touching at a corner) are ignored.

    >>> square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]])
    >>> cycles_problem([square, square + [2.0, 0.0]])
    ''
    >>> cycles_problem([square, square + [0.5, 0.0]])
    'boundary cycles 0 and 1 overlap (area 0.5)'
    """
    from shapely.geometry import Polygon

    polys = [Polygon(c) for c in cycles if len(c) >= 4]
    total = sum(abs(polygon_moments(c)[0]) for c in cycles)
    tol = rel_tol * max(total, 1e-300)
    for k, (c, poly) in enumerate(zip(cycles, polys)):
        if abs(poly.buffer(0).area - abs(polygon_moments(c)[0])) > tol:
            return f"boundary cycle {k} crosses itself"
    for i in range(len(polys)):
        for j in range(i + 1, len(polys)):
            shared = polys[i].buffer(0).intersection(polys[j].buffer(0)).area
            if shared > tol:
                return f"boundary cycles {i} and {j} overlap (area {shared:.6g})"
    return ""
