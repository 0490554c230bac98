"""Plain-float helpers for the tracer's inner loop on vectors of a few entries.

numpy's reductions cost microseconds of call overhead on arrays of three
entries; these read the values once with ``tolist`` and work in Python floats.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["dist", "max_abs", "norm"]


def max_abs(v: np.ndarray) -> float:
    """``max |v_i|`` (0 for an empty vector, NaN if any entry is NaN).

    >>> max_abs(np.array([1.0, -3.0, 2.0])), max_abs(np.zeros(0))
    (3.0, 0.0)
    >>> math.isnan(max_abs(np.array([1.0, np.nan])))
    True
    """
    m = 0.0
    for x in v.tolist():
        if x > m:
            m = x
        elif -x > m:
            m = -x
        elif x != x:
            return math.nan
    return m


def norm(v: np.ndarray) -> float:
    """Euclidean norm of a small 1-D vector.

    >>> norm(np.array([3.0, 4.0]))
    5.0
    """
    return math.sqrt(float(v @ v))


def dist(a: np.ndarray, b: np.ndarray) -> float:
    """``|a - b|`` of two small 1-D vectors, in plain floats.

    >>> dist(np.array([1.0, 2.0]), np.array([4.0, 6.0]))
    5.0
    """
    return math.dist(a.tolist(), b.tolist())
