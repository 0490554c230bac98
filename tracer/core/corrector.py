"""The corrector: one small convex QP per Newton iteration, solved with OSQP.

Each iteration solves (docs/method.md, §7)::

    minimize    0.5 |dz|^2
    subject to  J dz = -F                        (linearized curve equations)
                lo - g_I <= dg_I dz <= hi - g_I  (linearized inactive limits)

The equality rows are stacked with the inequality rows as two-sided rows with
``l = u``.  One :class:`osqp.OSQP` object is kept per curve (the sparsity
pattern is dense and fixed), its data updated and warm-started.  When the
minimum-norm Newton step already satisfies the linearized limits it *is* the
QP's solution (all inequality multipliers zero), and OSQP is skipped.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

__all__ = ["QPCorrector", "QPStep", "min_norm_step"]

logger = logging.getLogger(__name__)


def min_norm_step(jac: np.ndarray, res: np.ndarray) -> np.ndarray:
    """The minimum-norm solution of ``jac dz = -res`` for a full-row-rank ``jac``."""
    rows, cols = jac.shape
    if rows == 0:
        return np.zeros(cols)
    if rows == 2:
        # J^T (J J^T)^{-1} (-F) with the 2x2 inverse written out
        j0, j1 = jac[0], jac[1]
        a, b, d = float(j0 @ j0), float(j0 @ j1), float(j1 @ j1)
        det = a * d - b * b
        if det > 1e-300 * max(a * d, 1.0):
            f0, f1 = -float(res[0]), -float(res[1])
            y0, y1 = (d * f0 - b * f1) / det, (a * f1 - b * f0) / det
            return y0 * j0 + y1 * j1
    try:
        if rows == cols:
            return np.linalg.solve(jac, -res)
        return jac.T @ np.linalg.solve(jac @ jac.T, -res)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(jac, -res, rcond=None)[0]


@dataclass
class QPStep:
    """Result of one corrector QP."""

    dz: np.ndarray
    ok: bool
    #: Positions (in the inequality rows) of limits the step lands on.
    active_rows: tuple[int, ...] = ()
    used_osqp: bool = False
    reason: str = ""


class QPCorrector:
    """Minimum-norm corrector QP with a persistent OSQP workspace.

    Parameters
    ----------
    n_vars, n_eq, n_ineq : int
        Shape of the problem; fixed for the life of the object.
    eps : float
        OSQP absolute/relative tolerance (polishing makes the result exact).

    Examples
    --------
    >>> import numpy as np
    >>> qp = QPCorrector(2, 1, 1)
    >>> step = qp.solve(np.array([[1.0, 1.0]]), np.array([-2.0]),
    ...                 np.array([[1.0, 0.0]]), np.array([-np.inf]), np.array([0.5]))
    >>> step.dz.round(9).tolist(), step.active_rows
    ([0.5, 1.5], (0,))
    """

    def __init__(self, n_vars: int, n_eq: int, n_ineq: int, eps: float = 1e-9) -> None:
        self.n, self.me, self.mi = n_vars, n_eq, n_ineq
        self.eps = eps
        self._solver: osqp.OSQP | None = None
        rows = n_eq + n_ineq
        self._rows = np.tile(np.arange(rows), n_vars)
        self._cols = np.repeat(np.arange(n_vars), rows)
        self.osqp_calls = 0
        self.fast_calls = 0

    def _setup(self, a: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
        mat = sp.csc_matrix((a.ravel(order="F"), (self._rows, self._cols)), shape=a.shape)
        self._solver = osqp.OSQP()
        self._solver.setup(
            sp.identity(self.n, format="csc"),
            np.zeros(self.n),
            mat,
            lo,
            hi,
            verbose=False,
            polishing=True,
            warm_starting=True,
            eps_abs=self.eps,
            eps_rel=self.eps,
            max_iter=20000,
        )

    def solve(
        self,
        jac: np.ndarray,
        res: np.ndarray,
        dg_inactive: np.ndarray,
        low: np.ndarray,
        high: np.ndarray,
    ) -> QPStep:
        """One corrector QP: ``jac dz = -res``, ``low <= dg_inactive dz <= high``."""
        dz0 = min_norm_step(jac, res)
        if self.mi == 0:
            self.fast_calls += 1
            return QPStep(dz0, True)
        lin = dg_inactive @ dz0
        slack = 1e-14 + 1e-12 * np.abs(lin)
        if np.all(lin >= low - slack) and np.all(lin <= high + slack):
            self.fast_calls += 1
            return QPStep(dz0, True)
        return self._solve_osqp(jac, res, dg_inactive, low, high)

    def _solve_osqp(
        self,
        jac: np.ndarray,
        res: np.ndarray,
        dg_inactive: np.ndarray,
        low: np.ndarray,
        high: np.ndarray,
    ) -> QPStep:
        self.osqp_calls += 1
        a = np.vstack([jac, dg_inactive])
        lo = np.concatenate([-res, low])
        hi = np.concatenate([-res, high])
        if self._solver is None:
            self._setup(a, lo, hi)
        else:
            self._solver.update(Ax=a.ravel(order="F"), l=lo, u=hi)
        assert self._solver is not None
        out = self._solver.solve(raise_error=False)
        info = out.info
        if info.status_val != 1 or info.status_polish != 1:
            return QPStep(np.zeros(self.n), False, reason=f"OSQP status {info.status} (polish {info.status_polish})")
        dz = np.asarray(out.x, dtype=float)
        # residual check: polishing can report success on a poor iterate (osqp #790)
        eq_err = float(np.max(np.abs(jac @ dz + res), initial=0.0))
        lin = dg_inactive @ dz
        scale = 1.0 + float(np.max(np.abs(res), initial=0.0))
        tol = 1e-8 * scale
        bound_err = float(max(np.max(low - lin, initial=0.0), np.max(lin - high, initial=0.0)))
        if eq_err > tol or bound_err > tol:
            return QPStep(np.zeros(self.n), False, reason=f"OSQP residual {max(eq_err, bound_err):.1e}")
        y = np.asarray(out.y, dtype=float)[self.me :]
        near = (np.abs(lin - low) <= tol) | (np.abs(lin - high) <= tol)
        active = tuple(int(i) for i in np.nonzero(near & (np.abs(y) > 1e-12))[0])
        return QPStep(dz, True, active, used_osqp=True)
