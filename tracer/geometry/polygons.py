"""Point-in-polygon and point-to-polyline distances in the output plane (numpy, no dependencies)."""

from __future__ import annotations

import numpy as np

__all__ = ["inside", "polyline_distance"]


def inside(point: np.ndarray, ring: np.ndarray) -> bool:
    """Even-odd test of ``point`` against the closed polygon ``ring`` (first vertex not repeated, or repeated).

    >>> square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    >>> inside(np.array([0.5, 0.5]), square), inside(np.array([1.5, 0.5]), square)
    (True, False)
    """
    x, y = float(point[0]), float(point[1])
    a, b = ring, np.roll(ring, -1, axis=0)
    cond = (a[:, 1] > y) != (b[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xs = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return bool(np.count_nonzero(cond & (xs > x)) % 2)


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
    ab = b - a
    denom = np.einsum("ij,ij->i", ab, ab)
    tau = np.clip(np.einsum("ij,ij->i", point - a, ab) / np.where(denom > 0, denom, 1.0), 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + tau[:, None] * ab - point, axis=1)))
