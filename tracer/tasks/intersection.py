"""The intersection of tasks that share their variables: ``A[w_a] ∩ A[w_b]`` (eq. 2.30).

Each member keeps its own limits; the intersection's bounded functions are all
of them, so its boundary, corners and lines are traced like any other set.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.core.standard_form import Evaluation, StandardForm

__all__ = ["Intersection"]


class Intersection(StandardForm):
    """Points feasible for every member task (same variables ``z`` and outputs).

    Parameters
    ----------
    members : sequence of StandardForm
        Tasks with equal ``N`` and ``k`` whose outputs agree for equal ``z``
        (e.g. fixed-orientation tasks of one mechanism at several orientations).
    suffix : str
        Label suffix of the intersection, e.g. ``" [0°, 0°, (-30°) - (30°)]"``.
    names : sequence of str
        A short tag per member, used in the names of its limits (``l1@-30°``).

    Examples
    --------
    >>> import math
    >>> from tracer.mechanisms import PlanarStewart
    >>> from tracer.tasks.task import FixedIntermediate
    >>> m = PlanarStewart()
    >>> both = Intersection([FixedIntermediate(m, [math.radians(-10)]), FixedIntermediate(m, [math.radians(10)])],
    ...                     " phi = (-10°) - (10°)", ["-10°", "10°"])
    >>> (both.N, both.k, both.p), both.g_names[5]  # three legs and two mode functions per orientation
    ((2, 2, 10), 'l1@10°')
    """

    def __init__(self, members: Sequence[StandardForm], suffix: str, names: Sequence[str]) -> None:
        if len(members) < 2:
            raise InvalidInputError("an intersection needs at least two tasks")
        first = members[0]
        for other in members[1:]:
            if (other.N, other.k, other.m) != (first.N, first.k, first.m):
                raise InvalidInputError("intersected tasks must share their variables, outputs and equalities")
        if len(names) != len(members):
            raise InvalidInputError("give one name per intersected task")
        self.members = list(members)
        self.mechanism = getattr(first, "mechanism", None)
        self.N, self.k, self.m = first.N, first.k, first.m
        self.p = sum(f.p for f in members)
        self.lo = np.concatenate([f.lo for f in members])
        self.hi = np.concatenate([f.hi for f in members])
        self.z_names = first.z_names
        self.periods = getattr(first, "periods", None)
        self.g_names = tuple(f"{g}@{tag}" for f, tag in zip(members, names) for g in f.g_names)
        offsets = np.cumsum([0] + [f.p for f in members])
        self.offsets = offsets
        self.label_indices = tuple(int(o + i) for f, o in zip(members, offsets) for i in f.label_indices)
        self.workspace = "dextrous"
        self.label_suffix = suffix
        self.member_names = list(names)

    def evaluate(self, z: np.ndarray) -> Evaluation:
        evs = [f.evaluate(z) for f in self.members]
        first = evs[0]
        return Evaluation(z, first.r, first.dr, np.concatenate([e.g for e in evs]),
                          np.vstack([e.dg for e in evs]), first.h, first.dh)

    def coordinates(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        parts = [f.coordinates(z) for f in self.members]
        return parts[0][0], np.concatenate([p[1] for p in parts]), np.concatenate([p[2] for p in parts])

    def initial_guess(self) -> np.ndarray:
        return self.members[0].initial_guess()

    def mode(self, z: np.ndarray) -> str:
        return self.members[0].mode(z)

    def describe(self) -> dict[str, Any]:
        return {"workspace": self.workspace, "members": [f.describe() for f in self.members],
                "member_names": self.member_names}
