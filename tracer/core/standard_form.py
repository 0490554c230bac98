"""The standard form every workspace question is reduced to (docs/method.md, §1).

Variables ``z`` in R^N, outputs ``r = R(z)`` in R^k, bounded functions
``lo <= g(z) <= hi`` and equalities ``h(z) = 0``.  The tracer only ever sees
this interface.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Evaluation", "StandardForm", "periods_of", "wrap_difference", "periodic_offset"]


@dataclass
class Evaluation:
    """Values and Jacobians of a standard form at one point ``z``."""

    z: np.ndarray
    r: np.ndarray  #: (k,)
    dr: np.ndarray  #: (k, N)
    g: np.ndarray  #: (p,)
    dg: np.ndarray  #: (p, N)
    h: np.ndarray  #: (m,)
    dh: np.ndarray  #: (m, N)


class StandardForm(ABC):
    """A workspace question in standard form.

    Subclasses (the tasks) fill the attributes and implement :meth:`evaluate`,
    :meth:`coordinates` and :meth:`initial_guess`.
    """

    #: Free variables, outputs, bounded functions, equalities.
    N: int
    k: int
    p: int
    m: int
    lo: np.ndarray
    hi: np.ndarray
    z_names: tuple[str, ...]
    g_names: tuple[str, ...]
    #: Positions in ``g`` of the mechanism inputs, in input order (label entries).
    label_indices: tuple[int, ...]
    #: ``"accessible"``, ``"fixed-orientation"``, ...
    workspace: str = "accessible"
    #: Label suffix such as ``" phi = 0°"``.
    label_suffix: str = ""
    #: ``"home"`` (the home configuration's assembly mode) or ``"all"`` (the union over modes).
    mode_selection: str = "home"
    #: Positions in ``g`` of the assembly-mode functions (last in ``g``), bounded by 0 on the home side.
    mode_indices: tuple[int, ...] = ()
    mode_names: tuple[str, ...] = ()
    #: Period of each variable of ``z`` (0: not periodic), or None when no variable is periodic.
    #: A periodic variable has no limit; ``z`` and ``z + period`` are one configuration.
    periods: np.ndarray | None = None

    @abstractmethod
    def evaluate(self, z: np.ndarray) -> Evaluation:
        """Values and Jacobians of R, g and h at z."""

    @abstractmethod
    def coordinates(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The mechanism coordinates ``(u, v, w)`` of z."""

    def coordinates_many(self, zs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`coordinates` of the rows of ``zs``, stacked: ``(U, V, W)``, one row per point.

        A loop by default; tasks built on a mechanism use its array methods.
        """
        zs = np.atleast_2d(np.asarray(zs, float))
        parts = [self.coordinates(z) for z in zs]
        if not parts:
            return np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0))
        return tuple(np.array([np.asarray(p[i], float) for p in parts]) for i in range(3))  # type: ignore[return-value]

    @abstractmethod
    def initial_guess(self) -> np.ndarray:
        """A point z in the working assembly mode (not necessarily feasible)."""

    def mode(self, z: np.ndarray) -> str:
        """Assembly mode name of z."""
        return "default"

    def describe(self) -> dict[str, Any]:
        """Plain data describing the task (stored in the map)."""
        return {"workspace": self.workspace}

    def weighted_hessian(self, z: np.ndarray, r_weights: np.ndarray, g_weights: np.ndarray,
                         h_weights: np.ndarray) -> np.ndarray | None:
        """``sum a_k d^2 R_k + sum b_i d^2 g_i + sum c_j d^2 h_j`` at z, shape ``(N, N)``, or None.

        Optional second derivatives for the fold systems (their Jacobian is
        the derivative of ``dR^T n - dg_S^T lambda - dh^T nu``).  None (the
        default) makes the fold system take finite differences of the
        analytic Jacobians instead.
        """
        return None

    def violation(self, g: np.ndarray) -> float:
        """How far g is outside its bounds (0 when feasible)."""
        return float(max(0.0, np.max(self.lo - g, initial=0.0), np.max(g - self.hi, initial=0.0)))


def periods_of(form: StandardForm, n: int | None = None) -> np.ndarray | None:
    """The periods of ``form``'s variables padded with zeros to length ``n`` (None when none is periodic).

    >>> class F: periods = np.array([6.0, 0.0])
    >>> periods_of(F(), 4).tolist()
    [6.0, 0.0, 0.0, 0.0]
    """
    per = getattr(form, "periods", None)
    if per is None:
        return None
    per = np.asarray(per, float)
    if not np.any(per > 0.0):
        return None
    if n is not None and n > per.size:
        per = np.concatenate([per, np.zeros(n - per.size)])
    return per


def periodic_offset(periods: np.ndarray | None, dx: np.ndarray) -> np.ndarray:
    """The whole periods in ``dx``: ``dx - periodic_offset(periods, dx)`` is the shortest difference.

    >>> periodic_offset(np.array([2.0, 0.0]), np.array([4.9, 4.9])).tolist()
    [4.0, 0.0]
    """
    dx = np.asarray(dx, float)
    if periods is None:
        return np.zeros_like(dx)
    per = np.asarray(periods, float)[: dx.shape[-1]]
    safe = np.where(per > 0.0, per, 1.0)
    return np.where(per > 0.0, safe * np.round(dx / safe), 0.0)


def wrap_difference(periods: np.ndarray | None, dx: np.ndarray) -> np.ndarray:
    """``dx`` with each periodic entry reduced to ``[-period/2, period/2]`` (the same configurations' difference)."""
    return np.asarray(dx, float) - periodic_offset(periods, dx)
