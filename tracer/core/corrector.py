"""The corrector: one small convex QP per Newton iteration, behind one interface.

Each iteration solves (docs/method.md, §7)::

    minimize    0.5 |dz|^2
    subject to  J dz = -F                        (linearized curve equations)
                lo - g_I <= dg_I dz <= hi - g_I  (linearized inactive limits)

When the minimum-norm Newton step already satisfies the linearized limits it
*is* the QP's solution (all inequality multipliers zero), and no QP solver is
called.  Otherwise a backend solves it:

- ``"osqp"`` (the default, :class:`OSQPCorrector`): the equality rows are
  stacked with the inequality rows as two-sided rows with ``l = u``; one
  :class:`osqp.OSQP` object is kept per curve (the sparsity pattern is dense
  and fixed), its data updated and warm-started, the result polished.
- ``"qpsolvers:<solver>"`` (:class:`QpsolversCorrector`): any solver that
  :mod:`qpsolvers` has installed (``qpsolvers.available_solvers``), e.g. the
  active-set ``quadprog``.

:func:`make_corrector` builds the one named by ``TraceOptions.qp_backend``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp
from scipy.linalg.lapack import dgesv as _dgesv, dposv as _dposv

from tracer.base.options import parse_qp_backend

__all__ = [
    "QPCorrector", "OSQPCorrector", "QpsolversCorrector", "QPStep", "make_corrector", "min_norm_step",
]

logger = logging.getLogger(__name__)


def min_norm_step(jac: np.ndarray, res: np.ndarray) -> np.ndarray:
    """The minimum-norm solution of ``jac dz = -res`` for a full-row-rank ``jac``."""
    rows, cols = jac.shape
    if rows == 0:
        return np.zeros(cols)
    if rows == 2 and cols == 3:
        # J^T (J J^T)^{-1} (-F) with the 2x2 inverse written out, in plain floats
        (p0, p1, p2), (q0, q1, q2) = jac.tolist()
        a, b, d = p0 * p0 + p1 * p1 + p2 * p2, p0 * q0 + p1 * q1 + p2 * q2, q0 * q0 + q1 * q1 + q2 * q2
        det = a * d - b * b
        if det > 1e-300 * max(a * d, 1.0):
            f0, f1 = res.tolist()
            f0, f1 = -f0, -f1
            y0, y1 = (d * f0 - b * f1) / det, (a * f1 - b * f0) / det
            return np.array((y0 * p0 + y1 * q0, y0 * p1 + y1 * q1, y0 * p2 + y1 * q2))
    elif rows == 2:
        # J^T (J J^T)^{-1} (-F) with the 2x2 inverse written out
        j0, j1 = jac[0], jac[1]
        a, b, d = float(j0 @ j0), float(j0 @ j1), float(j1 @ j1)
        det = a * d - b * b
        if det > 1e-300 * max(a * d, 1.0):
            f0, f1 = -float(res[0]), -float(res[1])
            y0, y1 = (d * f0 - b * f1) / det, (a * f1 - b * f0) / det
            return y0 * j0 + y1 * j1
    if rows == 3 and cols == 3:
        out = _solve_3x3(jac, res)
        if out is not None:
            return out
    if rows == 1:
        j0 = jac[0]
        a = float(j0 @ j0)
        if a > 0.0:
            return (-float(res[0]) / a) * j0
    # LAPACK directly (numpy.linalg.solve's checks cost more than the solve at these sizes):
    # LU for a square system, Cholesky of J J^T otherwise; lstsq where either finds no full rank
    if rows == cols:
        _, _, x, info = _dgesv(jac, -res)
        if info == 0 and np.all(np.isfinite(x)):
            return x
    else:
        _, y, info = _dposv(jac @ jac.T, -res)
        if info == 0 and np.all(np.isfinite(y)):
            return jac.T @ y
    return np.linalg.lstsq(jac, -res, rcond=None)[0]


def _solve_3x3(jac: np.ndarray, res: np.ndarray) -> np.ndarray | None:
    """``jac dz = -res`` by cofactors, or None when ``jac`` is poorly conditioned (then LU decides)."""
    (a, b, c), (d, e, f), (g, h, i) = jac.tolist()
    r0, r1, r2 = res.tolist()
    c0, c1, c2 = e * i - f * h, f * g - d * i, d * h - e * g  # cofactors of the first row
    det = a * c0 + b * c1 + c * c2
    scale = math.sqrt((a * a + b * b + c * c) * (d * d + e * e + f * f) * (g * g + h * h + i * i))
    if not abs(det) > 1e-6 * scale:  # also catches NaN
        return None
    # the inverse is the transposed cofactor matrix over det
    x0 = -(c0 * r0 + (c * h - b * i) * r1 + (b * f - c * e) * r2) / det
    x1 = -(c1 * r0 + (a * i - c * g) * r1 + (c * d - a * f) * r2) / det
    x2 = -(c2 * r0 + (b * g - a * h) * r1 + (a * e - b * d) * r2) / det
    return np.array((x0, x1, x2))


@dataclass
class QPStep:
    """Result of one corrector QP: the step ``dz``, or why it failed."""

    dz: np.ndarray
    ok: bool
    reason: str = ""


class QPCorrector:
    """The minimum-norm corrector QP; subclasses solve it when a linearized limit binds.

    Parameters
    ----------
    n_vars, n_eq, n_ineq : int
        Shape of the problem; fixed for the life of the object.
    eps : float
        Solver tolerance, for backends that take one.

    Attributes
    ----------
    qp_calls, fast_calls : int
        Solves that needed the QP solver, and those the minimum-norm step answered.
    """

    #: The backend's name as written in ``TraceOptions.qp_backend``.
    backend = ""

    def __init__(self, n_vars: int, n_eq: int, n_ineq: int, eps: float = 1e-9) -> None:
        self.n, self.me, self.mi = n_vars, n_eq, n_ineq
        self.eps = eps
        self.qp_calls = 0
        self.fast_calls = 0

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
        if _within(dg_inactive @ dz0, low, high):
            self.fast_calls += 1
            return QPStep(dz0, True)
        return self._checked_qp(jac, res, dg_inactive, low, high)

    def _checked_qp(self, jac: np.ndarray, res: np.ndarray, dg_inactive: np.ndarray, low: np.ndarray,
                    high: np.ndarray) -> QPStep:
        """The backend's solve where a linearized limit binds, its residuals checked."""
        self.qp_calls += 1
        step = self._solve_qp(jac, res, dg_inactive, low, high)
        if step.ok:
            # residual check: a solver can report success on a poor iterate (e.g. osqp #790)
            err = _violation(step.dz, jac, res, dg_inactive, low, high)
            if err > 1e-8 * (1.0 + float(np.max(np.abs(res), initial=0.0))):
                return QPStep(np.zeros(self.n), False, reason=f"{self.backend} residual {err:.1e}")
        return step

    def solve_at(self, jac: np.ndarray, res: np.ndarray, dg_inactive: np.ndarray, g_inactive: list[float],
                 lo: list[float], hi: list[float]) -> QPStep:
        """:meth:`solve` with the limits given as values and bounds: ``lo <= g + dg dz <= hi``.

        The tracer's form: when the minimum-norm step keeps every linearized
        limit (the common case) no array of bounds is formed at all.
        """
        dz0 = min_norm_step(jac, res)
        if self.mi == 0:
            self.fast_calls += 1
            return QPStep(dz0, True)
        ok = True
        for x, g, a, b in zip((dg_inactive @ dz0).tolist(), g_inactive, lo, hi):
            slack = 1e-14 + 1e-12 * abs(x)
            if not (x >= a - g - slack and x <= b - g + slack):
                ok = False
                break
        if ok:
            self.fast_calls += 1
            return QPStep(dz0, True)
        g_arr = np.array(g_inactive)
        return self._checked_qp(jac, res, dg_inactive, np.array(lo) - g_arr, np.array(hi) - g_arr)

    def _solve_qp(self, jac: np.ndarray, res: np.ndarray, dg_inactive: np.ndarray, low: np.ndarray,
                  high: np.ndarray) -> QPStep:
        raise NotImplementedError


def _within(lin: np.ndarray, low: np.ndarray, high: np.ndarray) -> bool:
    """Whether ``low <= lin <= high`` up to a relative slack of 1e-12 (plain floats; NaN fails)."""
    for x, lo, hi in zip(lin.tolist(), low.tolist(), high.tolist()):
        slack = 1e-14 + 1e-12 * abs(x)
        if not (x >= lo - slack and x <= hi + slack):
            return False
    return True


def _violation(dz: np.ndarray, jac: np.ndarray, res: np.ndarray, dg: np.ndarray, low: np.ndarray,
               high: np.ndarray) -> float:
    eq_err = float(np.max(np.abs(jac @ dz + res), initial=0.0))
    lin = dg @ dz
    return max(eq_err, float(np.max(low - lin, initial=0.0)), float(np.max(lin - high, initial=0.0)))


class OSQPCorrector(QPCorrector):
    """The corrector QP with a persistent, warm-started OSQP workspace (the default backend).

    Examples
    --------
    >>> import numpy as np
    >>> qp = OSQPCorrector(2, 1, 1)
    >>> step = qp.solve(np.array([[1.0, 1.0]]), np.array([-2.0]),
    ...                 np.array([[1.0, 0.0]]), np.array([-np.inf]), np.array([0.5]))
    >>> step.dz.round(9).tolist(), qp.qp_calls
    ([0.5, 1.5], 1)
    """

    backend = "osqp"

    def __init__(self, n_vars: int, n_eq: int, n_ineq: int, eps: float = 1e-9) -> None:
        super().__init__(n_vars, n_eq, n_ineq, eps)
        self._solver: osqp.OSQP | None = None
        rows = n_eq + n_ineq
        self._rows = np.tile(np.arange(rows), n_vars)
        self._cols = np.repeat(np.arange(n_vars), rows)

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

    def _solve_qp(self, jac: np.ndarray, res: np.ndarray, dg_inactive: np.ndarray, low: np.ndarray,
                  high: np.ndarray) -> QPStep:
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
        return QPStep(np.asarray(out.x, dtype=float), True)


class QpsolversCorrector(QPCorrector):
    """The corrector QP solved by a :mod:`qpsolvers` solver (a fresh dense problem each call).

    Parameters
    ----------
    solver : str
        One of ``qpsolvers.available_solvers``.

    Examples
    --------
    >>> import numpy as np
    >>> qp = QpsolversCorrector(2, 1, 1, solver="quadprog")
    >>> step = qp.solve(np.array([[1.0, 1.0]]), np.array([-2.0]),
    ...                 np.array([[1.0, 0.0]]), np.array([-np.inf]), np.array([0.5]))
    >>> step.dz.round(6).tolist()
    [0.5, 1.5]
    """

    def __init__(self, n_vars: int, n_eq: int, n_ineq: int, eps: float = 1e-9, solver: str = "quadprog") -> None:
        super().__init__(n_vars, n_eq, n_ineq, eps)
        parse_qp_backend(f"qpsolvers:{solver}")
        self.solver = solver
        self.backend = f"qpsolvers:{solver}"
        self._kwargs: dict = {"eps_abs": eps, "eps_rel": eps, "polishing": True} if solver == "osqp" else {}

    def _solve_qp(self, jac: np.ndarray, res: np.ndarray, dg_inactive: np.ndarray, low: np.ndarray,
                  high: np.ndarray) -> QPStep:
        import qpsolvers

        up, dn = np.isfinite(high), np.isfinite(low)
        g_mat = np.vstack([dg_inactive[up], -dg_inactive[dn]])
        h_vec = np.concatenate([high[up], -low[dn]])
        problem = qpsolvers.Problem(np.eye(self.n), np.zeros(self.n), g_mat if h_vec.size else None,
                                    h_vec if h_vec.size else None, jac, -res)
        try:
            out = qpsolvers.solve_problem(problem, solver=self.solver, **self._kwargs)
        except Exception as exc:  # solver-specific failures (infeasible, singular) become a status
            return QPStep(np.zeros(self.n), False, reason=f"{self.backend} failed: {exc}")
        if not out.found or out.x is None or not np.all(np.isfinite(out.x)):
            return QPStep(np.zeros(self.n), False, reason=f"{self.backend} found no solution")
        return QPStep(np.asarray(out.x, dtype=float), True)


def make_corrector(backend: str, n_vars: int, n_eq: int, n_ineq: int, eps: float = 1e-9) -> QPCorrector:
    """The corrector of ``backend`` (``"osqp"`` or ``"qpsolvers:<solver>"``) for one curve.

    >>> make_corrector("osqp", 3, 2, 1).backend
    'osqp'
    """
    kind, solver = parse_qp_backend(backend)
    if kind == "osqp":
        return OSQPCorrector(n_vars, n_eq, n_ineq, eps)
    assert solver is not None
    return QpsolversCorrector(n_vars, n_eq, n_ineq, eps, solver=solver)
