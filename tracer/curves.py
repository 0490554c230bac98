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


def null_vector(a: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Unit vector spanning the (numerical) null space of a wide matrix ``a``.

    Returns the vector, the smallest retained singular value and the gap
    (next singular value), both relative to the largest.
    """
    _, sv, vt = np.linalg.svd(a)
    top = sv[0] if sv.size and sv[0] > 0 else 1.0
    rows, cols = a.shape
    smallest = sv[-1] / top if sv.size == cols else 0.0
    # rank-deficiency beyond a one-dimensional null space
    weakest = sv[min(rows, cols) - 1] / top if sv.size else 0.0
    return vt[-1], float(smallest), float(weakest)


def multipliers(ev: Evaluation, active: ActiveSet) -> Multipliers:
    """Solve ``dR^T n - dg_S^T lambda - dh^T nu = 0`` for the normal and multipliers.

    The null vector is scaled to ``|n| = 1``; its sign is arbitrary (callers
    orient it).  Defined when the matrix has a one-dimensional null space and
    the null vector has a non-zero normal part.
    """
    idx = list(active.indices)
    k = ev.r.size
    mat = np.hstack([ev.dr.T, -ev.dg[idx].T, -ev.dh.T])
    if mat.shape[0] < mat.shape[1] - 1:
        # more unknowns than equations + 1: not unique (fold territory)
        return Multipliers(np.zeros(k), np.zeros(len(idx)), np.zeros(ev.h.size), False, 0.0)
    _, sv, vt = np.linalg.svd(mat)
    vec = vt[-1]
    cond = float(sv[-1] / sv[0]) if sv.size == mat.shape[1] and sv[0] > 0 else 0.0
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
        jac = self.jacobian(ev)
        _, sv, vt = np.linalg.svd(jac)
        cond = float(sv[-1] / sv[0]) if sv.size and sv[0] > 0 else 0.0
        return vt[-1], cond
