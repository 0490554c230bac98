"""Plain-float helpers for the tracer's inner loop on vectors of a few entries.

numpy's reductions cost microseconds of call overhead on arrays of three
entries; these read the values once with ``tolist`` and work in Python floats.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["compact_index", "dist", "max_abs", "norm"]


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


def compact_index(indices) -> slice | np.ndarray:
    """``indices`` as a slice when they step evenly upwards (a view, no fancy-index copy), else an index array.

    Selecting with either gives the same entries; the slice costs a fraction
    of the index array on the small arrays of one evaluation.

    >>> compact_index([0, 1, 2]), compact_index([1, 3, 5]), compact_index([2])
    (slice(0, 3, 1), slice(1, 6, 2), slice(2, 3, 1))
    >>> compact_index([0, 2, 3]).tolist(), compact_index([]).tolist()
    ([0, 2, 3], [])
    """
    idx = [int(i) for i in indices]
    if not idx or idx[0] < 0:
        return np.array(idx, dtype=np.intp)
    step = idx[1] - idx[0] if len(idx) > 1 else 1
    if step > 0 and all(b - a == step for a, b in zip(idx, idx[1:])):
        return slice(idx[0], idx[-1] + 1, step)
    return np.array(idx, dtype=np.intp)
