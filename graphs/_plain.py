"""Conversion of attribute values to plain, JSON-compatible Python data."""

from __future__ import annotations

import dataclasses
import math
from enum import Enum
from typing import Any

import numpy as np

__all__ = ["plain", "is_scalar", "vec", "rows"]


def plain(obj: Any) -> Any:
    """Return ``obj`` as plain data: lists, str-keyed dicts, ``float``/``int``/``bool``/``str``/``None``.

    numpy arrays become (nested) lists, numpy scalars Python scalars, tuples
    lists, enums their value, dataclasses dicts; anything else its ``str``.

    Examples
    --------
    >>> import numpy as np
    >>> plain({"a": np.array([1.5, 2.0]), 3: (np.int64(4), None)})
    {'a': [1.5, 2.0], '3': [4, None]}
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, Enum):
        return plain(obj.value)
    if isinstance(obj, (int, float)):
        return obj
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, dict):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    return str(obj)


def is_scalar(value: Any) -> bool:
    """True for the values GraphML stores natively: ``bool``, ``int``, finite ``float``, ``str``.

    Non-finite floats are not scalar here: GraphML readers disagree on them.

    Examples
    --------
    >>> [is_scalar(x) for x in (1, 2.5, float("nan"), "a", None, [1])]
    [True, True, False, True, False, False]
    """
    if isinstance(value, float):
        return math.isfinite(value)
    return isinstance(value, (bool, int, str))


def vec(a: Any) -> list[float]:
    """A flat list of floats."""
    return [float(x) for x in np.asarray(a, dtype=float).ravel()]


def rows(a: Any) -> list[list[float]]:
    """A list of rows of floats (a 1-D array becomes one column)."""
    arr = np.asarray(a, dtype=float)
    if arr.ndim == 1:
        arr = arr.reshape(-1, 1) if arr.size else arr.reshape(0, 0)
    return [[float(x) for x in row] for row in arr]
