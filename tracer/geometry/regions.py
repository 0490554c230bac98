"""Planar regions from traced polylines (shapely): rings, faces, distances, sources.

The dextrous set is assembled from curves: boundary polylines of the
fixed-orientation maps and envelope polylines.  This module turns those
polylines into shapely geometry, nodes them into faces, and measures how two
regions differ.  Everything here is plain 2-D geometry; no mechanism appears.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import polygonize, unary_union

from tracer.geometry.polygons import segment_distances, segment_projections

__all__ = [
    "even_odd_region", "Source", "polygonal", "ring_polygon", "insert_point", "faces", "boundary_hausdorff",
           "directed_distance", "largest_polygon", "attribute_ring", "ring_ccw", "EMPTY"]

#: The empty region.
EMPTY = Polygon()


@dataclass
class Source:
    """One candidate boundary curve: a polyline ``u`` (n, 2) with the intermediate ``w`` (n,) per point."""

    key: str
    kind: str  #: "fixed-orientation" or "envelope"
    input_index: int
    side: int
    u: np.ndarray
    w: np.ndarray
    label: str = ""
    #: For fixed-orientation sources: "min" or "max" and the curve of that map.
    which: str = ""
    curve: int = -1
    info: dict = field(default_factory=dict)

    def line(self) -> LineString:
        return LineString(self.u)


def polygonal(geom: BaseGeometry) -> BaseGeometry:
    """The polygonal part of ``geom`` (valid, possibly empty or a MultiPolygon)."""
    if geom.is_empty:
        return EMPTY
    if not geom.is_valid:
        geom = shapely.make_valid(geom)
    if isinstance(geom, (Polygon, MultiPolygon)):
        return geom
    parts = [g for g in getattr(geom, "geoms", []) if isinstance(g, (Polygon, MultiPolygon)) and not g.is_empty]
    return unary_union(parts) if parts else EMPTY


def ring_polygon(ring: np.ndarray) -> BaseGeometry:
    """The region enclosed by a closed polyline (repaired if it touches itself)."""
    ring = np.asarray(ring, float)
    if ring.shape[0] < 4:
        return EMPTY
    return polygonal(Polygon(ring[:, :2]))


def even_odd_region(rings) -> BaseGeometry:
    """The region of closed polylines by the even-odd rule: the outer rings minus the holes inside them.

    Examples
    --------
    >>> import numpy as np
    >>> square = lambda a: np.array([[-a, -a], [a, -a], [a, a], [-a, a], [-a, -a]], float)
    >>> even_odd_region([square(2.0), square(1.0)]).area
    12.0
    """
    rings = list(rings)
    if len(rings) == 1:
        return ring_polygon(rings[0])
    region = EMPTY
    for ring in rings:
        region = polygonal(region.symmetric_difference(ring_polygon(ring)))
    return region


def insert_point(poly: np.ndarray, w: np.ndarray, p: np.ndarray, w_p: float) -> tuple[np.ndarray, np.ndarray]:
    """``poly`` with the point ``p`` inserted into its nearest segment (or replacing a coincident vertex)."""
    dist, tau = segment_projections(p, poly[:-1], poly[1:])
    s = int(np.argmin(dist))
    near = np.linalg.norm(poly - p, axis=1)
    k = int(np.argmin(near))
    if near[k] <= 1e-12 * (1.0 + float(np.abs(p).max())):
        if 0 < k < poly.shape[0] - 1:  # never move an end: ends are shared with the neighbours
            poly, w = poly.copy(), w.copy()
            poly[k], w[k] = p, w_p
        return poly, w
    if tau[s] <= 0.0 or tau[s] >= 1.0:
        return poly, w  # projects onto an end: leave the shared end alone
    return np.insert(poly, s + 1, p, axis=0), np.insert(w, s + 1, w_p)


def faces(polylines: list[np.ndarray]) -> list[Polygon]:
    """The faces of the arrangement of ``polylines`` (noded at every crossing)."""
    return faces_of([LineString(p) for p in polylines if len(p) >= 2])


def faces_of(lines: list[BaseGeometry]) -> list[Polygon]:
    """The faces of the arrangement of line geometries (noded at every crossing).

    Give already-noded linework as one geometry: it is united as it is,
    without being split into a line per piece first.
    """
    if not lines:
        return []
    return [f for f in polygonize(unary_union(lines)) if f.area > 0.0]


def _boundary_points(geom: BaseGeometry, step: float, boundary: bool = True) -> np.ndarray:
    if geom.is_empty:
        return np.zeros((0, 2))
    dense = shapely.segmentize(geom.boundary if boundary else geom, max(step, 1e-12))
    return shapely.get_coordinates(dense)


def directed_distance(geom: BaseGeometry, region: BaseGeometry, step: float) -> float:
    """Largest distance by which ``geom``'s boundary leaves ``region`` (0 when inside)."""
    pts = _boundary_points(geom, step)
    if not len(pts):
        return 0.0
    if region.is_empty:
        return float("inf")
    return float(np.max(shapely.distance(shapely.points(pts), region)))


def _directed_hausdorff(x: np.ndarray, ya: np.ndarray, yb: np.ndarray, tol: float) -> float:
    """``max over the polyline x of the distance to the segments [ya, yb]``, by branch and bound.

    Along a segment ``[a, b]`` of x the distance to one segment of y is convex,
    so the distance to y is at most ``min_j max(d(a, y_j), d(b, y_j))``; pieces
    of x whose bound beats the best value found by more than ``tol`` are halved.
    """
    a, b = x[:-1], x[1:]
    da, db = segment_distances(a, ya, yb), segment_distances(b, ya, yb)
    best = float(max(da.min(axis=1).max(), db.min(axis=1).max()))
    for _ in range(80):
        keep = np.min(np.maximum(da, db), axis=1) > best + tol
        if not keep.any():
            break
        a, b, da, db = a[keep], b[keep], da[keep], db[keep]
        m = 0.5 * (a + b)
        dm = segment_distances(m, ya, yb)
        best = max(best, float(dm.min(axis=1).max()))
        a, b = np.vstack([a, m]), np.vstack([m, b])
        da, db = np.vstack([da, dm]), np.vstack([dm, db])
    return best


def _rings(geom: BaseGeometry) -> list[np.ndarray]:
    return [np.asarray(line.coords, float)[:, :2] for line in getattr(geom.boundary, "geoms", [geom.boundary])]


def boundary_hausdorff(a: BaseGeometry, b: BaseGeometry, tol: float) -> float:
    """Hausdorff distance between the boundaries of two regions, to within ``tol``."""
    if a.is_empty and b.is_empty:
        return 0.0
    if a.is_empty or b.is_empty:
        return float("inf")
    out = 0.0
    for x, y in ((a, b), (b, a)):
        ys = _rings(y)
        ya, yb = np.vstack([r[:-1] for r in ys]), np.vstack([r[1:] for r in ys])
        for ring in _rings(x):
            out = max(out, _directed_hausdorff(ring, ya, yb, tol))
    return out


def largest_polygon(geom: BaseGeometry) -> Polygon | None:
    """The polygon of largest area in ``geom`` (None when empty)."""
    if geom.is_empty:
        return None
    polys = list(geom.geoms) if isinstance(geom, MultiPolygon) else [geom]
    return max(polys, key=lambda g: g.area)


def attribute_ring(ring: np.ndarray, sources: list[Source]) -> list[tuple[int, int, int]]:
    """Split a closed ring into runs of segments lying on one source each.

    Returns ``(source, first, last)`` vertex ranges of ``ring`` (``ring[-1] == ring[0]``),
    covering the ring in order; the ring is read from a vertex where the
    source changes (so the first run starts at a corner) when there is one.
    """
    mids = 0.5 * (ring[:-1] + ring[1:])
    pts = shapely.points(mids)
    dist = np.column_stack([shapely.distance(pts, s.line()) for s in sources])
    owner = np.argmin(dist, axis=1)
    n = owner.size
    change = [k for k in range(n) if owner[k] != owner[k - 1]]
    if not change:
        return [(int(owner[0]), 0, n)]
    runs = []
    for c0, c1 in zip(change, change[1:] + [change[0] + n]):
        runs.append((int(owner[c0]), c0, c1))
    return runs


def ring_ccw(poly: Polygon) -> np.ndarray:
    """The exterior of ``poly`` as a counter-clockwise closed ``(n, 2)`` array."""
    ext = shapely.geometry.polygon.orient(poly, sign=1.0).exterior
    return np.asarray(ext.coords, float)[:, :2]
