"""Checks of arguments where they enter the public API: each names the parameter and the value."""

from __future__ import annotations

import math
from typing import Any

from tracer.base.errors import InvalidInputError

__all__ = ["check_count", "check_positive", "check_options"]


def check_count(name: str, value: Any, least: int = 1) -> int:
    """A whole number ``>= least`` (not a bool, not a float).

    >>> check_count("gauss_nodes", 0)
    Traceback (most recent call last):
    ...
    tracer.base.errors.InvalidInputError: gauss_nodes = 0; give a whole number >= 1
    """
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise InvalidInputError(f"{name} = {value!r}; give a whole number >= {least}")
    return int(value)


def check_positive(name: str, value: Any) -> float:
    """A positive finite number.

    >>> check_positive("slice_tolerance", -1)
    Traceback (most recent call last):
    ...
    tracer.base.errors.InvalidInputError: slice_tolerance = -1; give a positive finite number
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise InvalidInputError(f"{name} = {value!r}; give a positive finite number")
    return float(value)


def check_options(value: Any, kind: type, name: str = "options") -> Any:
    """``None`` or an instance of ``kind`` (e.g. :class:`~tracer.base.options.MapOptions`)."""
    if value is not None and not isinstance(value, kind):
        raise InvalidInputError(f"{name} = {value!r}; give a {kind.__name__} or None")
    return value
