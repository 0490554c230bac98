"""Accuracy of a boundary polyline, measured with the exact membership test.

Points are resampled densely along the polyline; along each segment's unit
normal the nearest change of membership (reachable / not reachable) is found
by a coarse scan of ``[-search, search]`` and then bisection.  Its distance is
the point's error.  Membership comes from
:func:`oracles.planar_stewart_exact.reachable_points`, which shares
no code with the tracer or the ray sweep.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from oracles.planar_stewart_exact import reachable_points

__all__ = ["boundary_distances", "boundary_error", "resample_polyline"]


def resample_polyline(polyline: np.ndarray, per_segment: int = 20,
                      closed: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Points ``per_segment`` to a segment along a polyline and each segment's unit normal.

    Zero-length segments are skipped; ``closed`` adds the segment from the
    last vertex back to the first.

    Examples
    --------
    >>> pts, nrm = resample_polyline(np.array([[0.0, 0.0], [1.0, 0.0]]), per_segment=2, closed=False)
    >>> pts.tolist(), nrm.tolist()
    ([[0.0, 0.0], [0.5, 0.0]], [[-0.0, 1.0], [-0.0, 1.0]])
    """
    p = np.asarray(polyline, float)
    q = np.roll(p, -1, axis=0) if closed else p[1:]
    p = p if closed else p[:-1]
    d = q - p
    length = np.hypot(d[:, 0], d[:, 1])
    keep = length > 0.0
    p, d, length = p[keep], d[keep], length[keep]
    t = np.arange(per_segment) / per_segment
    pts = (p[:, None, :] + t[None, :, None] * d[:, None, :]).reshape(-1, 2)
    nrm = np.stack([-d[:, 1], d[:, 0]], axis=1) / length[:, None]
    return pts, np.repeat(nrm, per_segment, axis=0)


def boundary_distances(polyline: np.ndarray, lo: Sequence[float], hi: Sequence[float],
                       mode: str | None = "A+B-", per_segment: int = 20, search: float = 0.05,
                       n_scan: int = 201, tol: float = 1e-10, closed: bool = True) -> np.ndarray:
    """Distance along the local normal from each resampled point to the nearest membership change.

    Parameters
    ----------
    polyline : ndarray, shape (n, 2)
        Boundary estimate (vertices in order).
    lo, hi : sequence of float
        Leg limits.
    mode : str or None
        Assembly mode of the component (``None``: any mode).
    per_segment : int
        Points per segment.
    search : float
        Half-length of the normal search; points with no change within it get ``search``.
    n_scan : int
        Points of the coarse scan of ``[-search, search]``.
    tol : float
        Bisection tolerance.
    closed : bool
        Whether the polyline closes on itself.

    Returns
    -------
    ndarray
        One distance per resampled point.
    """
    pts, nrm = resample_polyline(polyline, per_segment, closed)
    ts = np.linspace(-search, search, n_scan)
    grid = pts[:, None, :] + ts[None, :, None] * nrm[:, None, :]
    inside = reachable_points(grid[..., 0], grid[..., 1], lo, hi, mode)
    change = inside[:, 1:] != inside[:, :-1]
    near = np.minimum(np.abs(ts[:-1]), np.abs(ts[1:]))
    score = np.where(change, near, np.inf)
    k = np.argmin(score, axis=1)
    found = np.isfinite(score[np.arange(len(k)), k])
    a, b = ts[k].copy(), ts[k + 1].copy()
    side_a = inside[np.arange(len(k)), k]
    while np.any(b - a > tol):
        m = 0.5 * (a + b)
        mp = pts + m[:, None] * nrm
        same = reachable_points(mp[:, 0], mp[:, 1], lo, hi, mode) == side_a
        a, b = np.where(same, m, a), np.where(same, b, m)
    return np.where(found, np.abs(0.5 * (a + b)), search)


def boundary_error(polyline: np.ndarray, lo: Sequence[float], hi: Sequence[float],
                   mode: str | None = "A+B-", **kwargs: float) -> float:
    """Largest distance of a boundary polyline from the true boundary (see :func:`boundary_distances`).

    Examples
    --------
    >>> import math
    >>> lo, hi = (math.sqrt(2), math.sqrt(2), 1.0), (2.0, 2.0, math.sqrt(3))
    >>> square = np.array([[0.9, 1.3], [1.1, 1.3], [1.1, 1.5], [0.9, 1.5]])  # well inside
    >>> boundary_error(square, lo, hi) == 0.05
    True
    """
    return float(np.max(boundary_distances(polyline, lo, hi, mode, **kwargs)))
