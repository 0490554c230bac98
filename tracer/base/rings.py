"""Closed plane polygons (rings): signed area and the even-odd inside test.

They live in the base layer because the result types need them (areas of
components, nesting of cycles); :mod:`tracer.geometry.polygons` re-exports them.
"""

from __future__ import annotations

import numpy as np

__all__ = ["inside", "shoelace_area"]


def shoelace_area(poly: np.ndarray) -> float:
    """Signed area of the closed polygon ``poly`` (positive counter-clockwise; a repeated last vertex is harmless).

    >>> shoelace_area(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]))
    2.0
    """
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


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
