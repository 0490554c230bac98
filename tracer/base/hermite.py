"""Cubic Hermite curves through traced points: the one interpolant the library uses.

A traced curve is a polyline of points with unit tangents.  Between two
consecutive points ``p0``, ``p1`` (unit tangents ``t0``, ``t1``) the curve is
replaced by the cubic Hermite segment with end derivatives ``m = t |p1 - p0|``
(the tangents scaled by the chord), parametrized by ``s`` in ``[0, 1]``::

    H(s) = h00(s) p0 + h10(s) m0 + h01(s) p1 + h11(s) m1

It is within ``O(chord^4)`` of a smooth curve, so areas, distances and
densified points taken on it are far more accurate than the polyline.  Without
tangents (``tangents=None``) every segment is the straight chord.

The type lives in :mod:`tracer.base` because the results
(:meth:`tracer.base.result.WorkspaceMap.area`) integrate on it; the geometry,
the tracer and the topology use the same type.
"""

from __future__ import annotations

import numpy as np

__all__ = ["HermiteCurve", "hermite_basis"]

_GX, _GW = np.polynomial.legendre.leggauss(3)
_GX = 0.5 * (_GX + 1.0)
_GW = 0.5 * _GW


def hermite_basis(s: float | np.ndarray, order: int = 0) -> tuple:
    """The four cubic Hermite basis functions ``(h00, h10, h01, h11)`` at ``s`` (or their derivatives).

    Parameters
    ----------
    s : float or ndarray
        Segment parameter(s) in ``[0, 1]``.
    order : {0, 1, 2}
        0 for the values, 1 for the first and 2 for the second derivatives.

    Examples
    --------
    >>> [float(h) for h in hermite_basis(0.5)]
    [0.5, 0.125, 0.5, -0.125]
    >>> [float(h) for h in hermite_basis(0.0, order=1)]
    [0.0, 1.0, 0.0, 0.0]
    """
    if order == 0:
        return (2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2)
    if order == 1:
        return (6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s)
    if order == 2:
        return (12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2)
    raise ValueError(f"order = {order!r}: give 0, 1 or 2")


class HermiteCurve:
    """The piecewise cubic Hermite curve through ``points`` with unit ``tangents``.

    Parameters
    ----------
    points : array_like, shape (n, d)
        The traced points, in order.
    tangents : array_like, shape (n, d), optional
        Unit tangents in the direction of the polyline; ``None`` (or a shape
        that does not match ``points``) gives straight chords.

    Examples
    --------
    A quarter of the unit circle from two points:

    >>> curve = HermiteCurve([[1.0, 0.0], [0.0, 1.0]], [[0.0, 1.0], [-1.0, 0.0]])
    >>> curve.value(0, 0.5).round(4).tolist()
    [0.6768, 0.6768]
    >>> round(curve.length(), 4)  # the arc is 1.5708: chord-scaled tangents are short on a 90 degree turn
    1.5369
    """

    def __init__(self, points, tangents=None) -> None:
        self.points = np.asarray(points, dtype=float)
        n = self.points.shape[0]
        p0, p1 = self.points[:-1], self.points[1:]
        chord = p1 - p0
        #: True when every segment is its straight chord (no tangents given)
        self.straight = tangents is None or np.shape(tangents) != self.points.shape
        if self.straight:
            self.m0 = self.m1 = chord
        else:
            t = np.asarray(tangents, dtype=float)
            length = np.sqrt(np.einsum("ij,ij->i", chord, chord))[:, None] if n > 1 else np.zeros((0, 1))
            self.m0, self.m1 = t[:-1] * length, t[1:] * length

    @property
    def n_segments(self) -> int:
        return max(self.points.shape[0] - 1, 0)

    def _combine(self, segment, basis) -> np.ndarray:
        return (basis[0] * self.points[segment] + basis[1] * self.m0[segment]
                + basis[2] * self.points[segment + 1] + basis[3] * self.m1[segment])

    def value(self, segment: int, s: float) -> np.ndarray:
        """The point at parameter ``s`` of segment ``segment``."""
        return self._combine(segment, hermite_basis(s))

    def derivative(self, segment: int, s: float, order: int = 1) -> np.ndarray:
        """The ``order``-th derivative (1 or 2) with respect to ``s`` on segment ``segment``."""
        return self._combine(segment, hermite_basis(s, order))

    def sample(self, subdivisions: int) -> np.ndarray:
        """Every segment at ``subdivisions`` equal parameter steps, from the first point to the last.

        >>> HermiteCurve([[0.0, 0.0], [1.0, 0.0]]).sample(4)[:, 0].tolist()
        [0.0, 0.25, 0.5, 0.75, 1.0]
        """
        if self.points.shape[0] < 2 or subdivisions <= 1:
            return self.points.copy()
        s = (np.arange(subdivisions) / subdivisions)[None, :, None]
        h = hermite_basis(s)
        pts = (h[0] * self.points[:-1, None] + h[1] * self.m0[:, None]
               + h[2] * self.points[1:, None] + h[3] * self.m1[:, None])
        return np.vstack([pts.reshape(-1, self.points.shape[1]), self.points[-1:]])

    def length(self) -> float:
        """Arc length (3-point Gauss on every segment)."""
        if self.n_segments == 0:
            return 0.0
        total = 0.0
        for s, wt in zip(_GX, _GW):
            d = hermite_basis(s, 1)
            vel = d[0] * self.points[:-1] + d[1] * self.m0 + d[2] * self.points[1:] + d[3] * self.m1
            total += wt * float(np.sum(np.sqrt(np.einsum("ij,ij->i", vel, vel))))
        return float(total)

    def green_area(self) -> float:
        """``(1/2) \\int x dy - y dx`` along the curve (planar curves; exact for cubics, 3-point Gauss).

        On straight chords this is the shoelace sum of the polyline.

        >>> square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]]
        >>> HermiteCurve(square).green_area()
        1.0
        """
        if self.n_segments == 0:
            return 0.0
        p0, p1 = self.points[:-1], self.points[1:]
        if self.straight:  # the shoelace sum, exactly
            return 0.5 * float(np.dot(p0[:, 0], p1[:, 1]) - np.dot(p1[:, 0], p0[:, 1]))
        total = 0.0
        for s, wt in zip(_GX, _GW):
            h, d = hermite_basis(s), hermite_basis(s, 1)
            pos = h[0] * p0 + h[1] * self.m0 + h[2] * p1 + h[3] * self.m1
            vel = d[0] * p0 + d[1] * self.m0 + d[2] * p1 + d[3] * self.m1
            total += wt * float(np.sum(pos[:, 0] * vel[:, 1] - pos[:, 1] * vel[:, 0]))
        return float(0.5 * total)

    def segment_distance(self, segment: int, point: np.ndarray, grid: int = 21) -> float:
        """Distance from ``point`` to segment ``segment`` (a grid, then Newton on ``(H - p) . H' = 0``)."""
        point = np.asarray(point, float)
        s_grid = np.linspace(0.0, 1.0, grid)
        s = float(s_grid[np.argmin([np.linalg.norm(self.value(segment, g) - point) for g in s_grid])])
        for _ in range(8):
            gap = self.value(segment, s) - point
            vel = self.derivative(segment, s)
            acc = self.derivative(segment, s, 2)
            f, df = float(gap @ vel), float(vel @ vel + gap @ acc)
            if df <= 0:
                break
            s = min(1.0, max(0.0, s - f / df))
        return float(np.linalg.norm(self.value(segment, s) - point))
