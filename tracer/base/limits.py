"""Lower and upper bounds of a set of bounded coordinates."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from tracer.base.errors import InvalidLimitsError

__all__ = ["Limits", "parse_limit_pairs"]


@dataclass(frozen=True)
class Limits:
    """Bounds ``lo <= q <= hi`` for named coordinates.

    Parameters
    ----------
    lo, hi : array_like
        Lower and upper bounds, one per coordinate.  ``-inf``/``inf`` mean
        unbounded on that side.
    names : sequence of str
        The coordinates' names, used in error messages and labels.
    positive : bool
        Whether the coordinates are lengths that must be strictly positive.

    Examples
    --------
    >>> lim = Limits([1.0, 1.0], [2.0, 3.0], names=("l1", "l2"))
    >>> lim.mid.tolist()
    [1.5, 2.0]
    >>> Limits([2.0], [1.0], names=("l1",))
    Traceback (most recent call last):
    ...
    tracer.base.errors.InvalidLimitsError: limit of l1: min 2 is greater than max 1; give min <= max
    """

    lo: np.ndarray
    hi: np.ndarray
    names: tuple[str, ...]
    positive: bool = False

    def __post_init__(self) -> None:
        lo = np.atleast_1d(np.asarray(self.lo, dtype=float)).copy()
        hi = np.atleast_1d(np.asarray(self.hi, dtype=float)).copy()
        names = tuple(self.names)
        if lo.shape != hi.shape or lo.ndim != 1 or len(names) != lo.size:
            raise InvalidLimitsError(
                f"limits need one (min, max) pair per coordinate {names}; "
                f"got {lo.size} minima and {hi.size} maxima"
            )
        for i, name in enumerate(names):
            a, b = lo[i], hi[i]
            if np.isnan(a) or np.isnan(b):
                raise InvalidLimitsError(f"limit of {name}: min {a:g} / max {b:g} is NaN; give numbers")
            if a > b:
                raise InvalidLimitsError(
                    f"limit of {name}: min {a:g} is greater than max {b:g}; give min <= max"
                )
            if self.positive and a <= 0.0:
                raise InvalidLimitsError(
                    f"limit of {name}: min {a:g} must be positive for a length; give min > 0"
                )
        lo.setflags(write=False)
        hi.setflags(write=False)
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        object.__setattr__(self, "names", names)

    @property
    def size(self) -> int:
        """Number of bounded coordinates."""
        return int(self.lo.size)

    @property
    def mid(self) -> np.ndarray:
        """Mid-range values (eq. 2.10); 0 where a side is unbounded."""
        mid = 0.5 * (self.lo + self.hi)
        return np.where(np.isfinite(mid), mid, 0.0)

    def bound(self, index: int, side: int) -> float:
        """The bound of coordinate ``index`` on ``side`` (0 = min, 1 = max)."""
        return float(self.hi[index] if side else self.lo[index])


def parse_limit_pairs(pairs: Sequence[str], names: Sequence[str]) -> tuple[list[float], list[float]]:
    """Parse CLI pairs like ``"1.41421356,2"`` into lists of minima and maxima.

    >>> parse_limit_pairs(["1,2", "3,4"], ["a", "b"])
    ([1.0, 3.0], [2.0, 4.0])
    """
    if len(pairs) != len(names):
        raise InvalidLimitsError(
            f"expected {len(names)} min,max pairs (one per {', '.join(names)}); got {len(pairs)}"
        )
    lo: list[float] = []
    hi: list[float] = []
    for name, pair in zip(names, pairs):
        parts = pair.split(",")
        if len(parts) != 2:
            raise InvalidLimitsError(f"limit of {name}: {pair!r} is not of the form min,max")
        try:
            a, b = float(parts[0]), float(parts[1])
        except ValueError:
            raise InvalidLimitsError(f"limit of {name}: {pair.strip()!r} is not two numbers") from None
        if not (np.isfinite(a) and np.isfinite(b)):
            raise InvalidLimitsError(f"limit of {name}: {pair.strip()!r} holds NaN or infinity; give finite min,max")
        lo.append(a)
        hi.append(b)
    return lo, hi
