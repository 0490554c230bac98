"""Polygon and polyline measures in the output plane (numpy, no dependencies).

The one place for point-to-segment distances, the shoelace area and the
even-odd membership test; the topology, the regions and the cycles use these.
"""

from __future__ import annotations

import numpy as np

from tracer.base.rings import inside, shoelace_area  # re-exported: one definition, below the layers that use it

__all__ = [
    "inside", "polyline_distance", "segment_distance", "segment_distances", "segment_projections", "shoelace_area",
]


def segment_projections(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distances and clipped projection parameters of ``points`` (m, d) on the segments ``[a_j, b_j]`` (k, d).

    Returns two ``(m, k)`` arrays (``(k,)`` for a single point of shape ``(d,)``):
    the distances and the parameters ``tau`` in ``[0, 1]`` of the nearest points
    ``a + tau (b - a)``.

    >>> dist, tau = segment_projections(np.array([0.5, 2.0]), np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]]))
    >>> dist.tolist(), tau.tolist()
    ([2.0], [0.5])
    """
    p = np.asarray(points, float)
    single = p.ndim == 1
    p = np.atleast_2d(p)
    ab = b - a
    den = np.einsum("ij,ij->i", ab, ab)
    ap = p[:, None, :] - a[None, :, :]
    tau = np.clip(np.einsum("mkj,kj->mk", ap, ab) / np.where(den > 0, den, 1.0), 0.0, 1.0)
    dist = np.linalg.norm(ap - tau[:, :, None] * ab[None, :, :], axis=2)
    return (dist[0], tau[0]) if single else (dist, tau)


def segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances ``(m, k)`` of the points ``points`` (m, d) to the segments ``[a_j, b_j]`` (k, d).

    A single point (shape ``(d,)``) gives the ``(k,)`` distances to every segment.

    >>> segment_distances(np.array([0.5, 2.0]), np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]])).tolist()
    [2.0]
    """
    return segment_projections(points, a, b)[0]


def segment_distance(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance from ``point`` to the segment ``[a, b]`` (any dimension).

    >>> segment_distance(np.array([2.0, 1.0]), np.array([0.0, 0.0]), np.array([1.0, 0.0]))
    1.4142135623730951
    """
    ab = b - a
    denom = float(ab @ ab)
    tau = 0.0 if denom == 0 else min(1.0, max(0.0, float((point - a) @ ab) / denom))
    return float(np.linalg.norm(a + tau * ab - point))


def polyline_distance(point: np.ndarray, poly: np.ndarray, closed: bool = False) -> float:
    """Distance from ``point`` to the polyline ``poly`` (to the closed polygon with ``closed``).

    >>> polyline_distance(np.array([0.5, 2.0]), np.array([[0.0, 0.0], [1.0, 0.0]]))
    2.0
    """
    if poly.shape[0] < 2:
        return float(np.linalg.norm(poly[0] - point)) if poly.shape[0] else np.inf
    a = poly
    b = np.roll(poly, -1, axis=0) if closed else poly[1:]
    if not closed:
        a = poly[:-1]
    return float(np.min(segment_distances(point, a, b)))
