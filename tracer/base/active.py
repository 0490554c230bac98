"""Active sets: which bounded functions sit at which bound."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

import numpy as np

__all__ = ["ActiveSet"]


@dataclass(frozen=True)
class ActiveSet:
    """A sorted set of ``(index, side)`` pairs, side 0 = at min, 1 = at max.

    Examples
    --------
    >>> s = ActiveSet.of({0: 1, 2: 0})
    >>> s.indices, s.sides
    ((0, 2), (1, 0))
    >>> s.plus(1, 1).minus(0)
    ActiveSet(indices=(1, 2), sides=(1, 0))
    """

    indices: tuple[int, ...] = ()
    sides: tuple[int, ...] = ()

    @staticmethod
    def of(pairs: dict[int, int] | Iterable[tuple[int, int]]) -> "ActiveSet":
        items = sorted(dict(pairs).items())
        return ActiveSet(tuple(int(i) for i, _ in items), tuple(int(s) for _, s in items))

    def __len__(self) -> int:
        return len(self.indices)

    def as_dict(self) -> dict[int, int]:
        return dict(zip(self.indices, self.sides))

    def plus(self, index: int, side: int) -> "ActiveSet":
        d = self.as_dict()
        d[index] = side
        return ActiveSet.of(d)

    def minus(self, index: int) -> "ActiveSet":
        d = self.as_dict()
        d.pop(index)
        return ActiveSet.of(d)

    def side_of(self, index: int) -> int | None:
        return self.as_dict().get(index)

    def targets(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """The bound values of the active functions, in index order."""
        return np.array([hi[i] if s else lo[i] for i, s in zip(self.indices, self.sides)], dtype=float)

    def signs(self) -> np.ndarray:
        """+1 at an upper bound, -1 at a lower bound (the multiplier sign convention)."""
        return np.array([1.0 if s else -1.0 for s in self.sides])

    def key(self) -> str:
        return ",".join(f"{i}:{s}" for i, s in zip(self.indices, self.sides))
