"""Curve systems for a fixed active set: residual, Jacobian, tangent, multipliers.

For an active set S the *edge* system is ``g_S(z) = b_S, h(z) = 0``
(design note, section 3); when ``s + m = N - 1`` its solution set is a curve.
The multiplier system ``dR^T n = dg_S^T lambda + dh^T nu, |n| = 1`` gives the
output normal and the boundary-sign test at every point (section 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .active import ActiveSet
from .standard_form import Evaluation, StandardForm

__all__ = ["EdgeSystem", "Multipliers", "multipliers", "null_vector"]


@dataclass
class Multipliers:
    """Normal and multipliers at a point; ``ok`` is False where they are undefined."""

    normal: np.ndarray  #: (k,) unit output normal
    lam: np.ndarray  #: (s,) multipliers of the active functions
    nu: np.ndarray  #: (m,)
    ok: bool
    #: Smallest singular value of the multiplier matrix relative to the largest.
    conditioning: float


def null_vector(a: np.ndarray) -> tuple[np.ndarray, float]:
    """Unit vector spanning the null space of an ``(n - 1, n)`` matrix, and its conditioning.

    The components are the signed maximal minors (a generalized cross
    product), computed as one batch of determinants.  The conditioning is
    the norm of that minor vector over the product of the row norms: 1 for
    orthogonal rows, 0 when the rows lose rank.

    >>> v, c = null_vector(np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]))
    >>> v.tolist(), c
    ([0.0, 0.0, 1.0], 1.0)
    """
    rows, cols = a.shape
    if rows != cols - 1:
        raise ValueError(f"null_vector needs an (n-1, n) matrix, got {a.shape}")
    if rows == 0:
        return np.ones(1), 1.0
    keep = _minor_columns(cols)
    minors = np.transpose(a[:, keep], (1, 0, 2))
    vec = np.linalg.det(minors) * np.where(np.arange(cols) % 2 == 0, 1.0, -1.0)
    size = float(np.sqrt(vec @ vec))
    scale = float(np.prod(np.sqrt(np.einsum("ij,ij->i", a, a))))
    if size == 0.0 or scale == 0.0:
        return np.zeros(cols), 0.0
    return vec / size, size / scale


_MINOR_COLUMNS: dict[int, np.ndarray] = {}


def _minor_columns(cols: int) -> np.ndarray:
    """Row j lists the columns kept when column j is deleted."""
    if cols not in _MINOR_COLUMNS:
        _MINOR_COLUMNS[cols] = np.array([[c for c in range(cols) if c != j] for j in range(cols)])
    return _MINOR_COLUMNS[cols]


def multipliers(ev: Evaluation, active: ActiveSet) -> Multipliers:
    """Solve ``dR^T n - dg_S^T lambda - dh^T nu = 0`` for the normal and multipliers.

    The null vector is scaled to ``|n| = 1``; its sign is arbitrary (callers
    orient it).  Defined when the matrix has a one-dimensional null space and
    the null vector has a non-zero normal part.
    """
    idx = list(active.indices)
    k = ev.r.size
    mat = np.hstack([ev.dr.T, -ev.dg[idx].T, -ev.dh.T])
    if mat.shape[0] != mat.shape[1] - 1:
        # not a single null direction: unique multipliers need N = k + s + m - 1
        return Multipliers(np.zeros(k), np.zeros(len(idx)), np.zeros(ev.h.size), False, 0.0)
    vec, cond = null_vector(mat)
    n = vec[:k]
    nn = float(np.linalg.norm(n))
    if nn < 1e-10:
        return Multipliers(np.zeros(k), np.zeros(len(idx)), np.zeros(ev.h.size), False, cond)
    vec = vec / nn
    s = len(idx)
    return Multipliers(vec[:k], vec[k : k + s], vec[k + s :], True, cond)


class EdgeSystem:
    """The plain system of an active set: ``F(z) = [g_S(z) - b_S; h(z)]``.

    Parameters
    ----------
    form : StandardForm
    active : ActiveSet
    """

    def __init__(self, form: StandardForm, active: ActiveSet) -> None:
        self.form = form
        self.active = active
        self.idx = np.array(active.indices, dtype=int)
        self.targets = active.targets(form.lo, form.hi)
        inactive = [i for i in range(form.p) if i not in set(active.indices)]
        self.inactive = np.array(inactive, dtype=int)
        self.n_equations = len(active) + form.m

    @property
    def dimension(self) -> int:
        """Dimension of the solution set (1 for a curve, 0 for a corner)."""
        return self.form.N - self.n_equations

    def residual(self, ev: Evaluation) -> np.ndarray:
        return np.concatenate([ev.g[self.idx] - self.targets, ev.h])

    def jacobian(self, ev: Evaluation) -> np.ndarray:
        return np.vstack([ev.dg[self.idx], ev.dh])

    def tangent(self, ev: Evaluation) -> tuple[np.ndarray, float]:
        """Unit tangent of a curve system and its conditioning (0 = rank lost)."""
        return null_vector(self.jacobian(ev))
