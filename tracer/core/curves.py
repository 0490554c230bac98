"""Curve systems for a fixed active set: residual, Jacobian, tangent, multipliers.

For an active set S the *edge* system is ``g_S(z) = b_S, h(z) = 0``
(docs/method.md, §3); when ``s + m = N - 1`` its solution set is a curve.
The multiplier system ``dR^T n = dg_S^T lambda + dh^T nu, |n| = 1`` gives the
output normal and the boundary-sign test at every point (section 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tracer.base.active import ActiveSet
from tracer.core.standard_form import Evaluation, StandardForm

__all__ = [
    "CurveSystem",
    "EdgeSystem",
    "FoldSystem",
    "Multipliers",
    "curve_system",
    "fold_multipliers",
    "index_selector",
    "multipliers",
    "null_vector",
]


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
    >>> (v + 0.0).tolist(), c
    ([0.0, 0.0, 1.0], 1.0)
    """
    rows, cols = a.shape
    if rows != cols - 1:
        raise ValueError(f"null_vector needs an (n-1, n) matrix, got {a.shape}")
    if rows == 0:
        return np.ones(1), 1.0
    if rows == 2:
        return _null_2x3(a)
    if rows == 3:
        return _null_3x4(a)
    keep, signs = _minor_columns(cols)
    vec = np.linalg.det(np.transpose(a[:, keep], (1, 0, 2))) * signs
    size = float(np.sqrt(vec @ vec))
    scale = float(np.prod(np.sqrt(np.einsum("ij,ij->i", a, a))))
    if size == 0.0 or scale == 0.0:
        return np.zeros(cols), 0.0
    return vec / size, size / scale


def _null_2x3(a: np.ndarray) -> tuple[np.ndarray, float]:
    """The cross product of the two rows (the common case N = 3), without numpy overhead."""
    (a0, a1, a2), (b0, b1, b2) = a.tolist()
    c = (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)
    size = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) ** 0.5
    scale = ((a0 * a0 + a1 * a1 + a2 * a2) * (b0 * b0 + b1 * b1 + b2 * b2)) ** 0.5
    if size == 0.0 or scale == 0.0:
        return np.zeros(3), 0.0
    return np.array((c[0] / size, c[1] / size, c[2] / size)), size / scale


def _det3(r0: list, r1: list, r2: list, cols: tuple[int, int, int]) -> float:
    i, j, k = cols
    return (r0[i] * (r1[j] * r2[k] - r1[k] * r2[j]) - r0[j] * (r1[i] * r2[k] - r1[k] * r2[i])
            + r0[k] * (r1[i] * r2[j] - r1[j] * r2[i]))


def _null_3x4(a: np.ndarray) -> tuple[np.ndarray, float]:
    """Signed 3x3 minors of a (3, 4) matrix (the planar multiplier system)."""
    r0, r1, r2 = a.tolist()
    c = (_det3(r0, r1, r2, (1, 2, 3)), -_det3(r0, r1, r2, (0, 2, 3)),
         _det3(r0, r1, r2, (0, 1, 3)), -_det3(r0, r1, r2, (0, 1, 2)))
    size = (c[0] ** 2 + c[1] ** 2 + c[2] ** 2 + c[3] ** 2) ** 0.5
    scale = (sum(x * x for x in r0) * sum(x * x for x in r1) * sum(x * x for x in r2)) ** 0.5
    if size == 0.0 or scale == 0.0:
        return np.zeros(4), 0.0
    return np.array(c) / size, size / scale


_MINOR_COLUMNS: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _minor_columns(cols: int) -> tuple[np.ndarray, np.ndarray]:
    """Row j lists the columns kept when column j is deleted; and the minors' signs ``(-1)^j``."""
    if cols not in _MINOR_COLUMNS:
        _MINOR_COLUMNS[cols] = (np.array([[c for c in range(cols) if c != j] for j in range(cols)]),
                                np.where(np.arange(cols) % 2 == 0, 1.0, -1.0))
    return _MINOR_COLUMNS[cols]


def index_selector(positions: np.ndarray) -> slice | np.ndarray:
    """``positions`` as a slice when they are contiguous and increasing, else as they are.

    >>> index_selector(np.array([2, 3, 4])), index_selector(np.array([0, 2]))
    (slice(2, 5, None), array([0, 2]))
    """
    pos = [int(i) for i in positions]
    if pos and pos == list(range(pos[0], pos[0] + len(pos))):
        return slice(pos[0], pos[0] + len(pos))
    if not pos:
        return slice(0, 0)
    return np.asarray(positions, dtype=int)


def multipliers(ev: Evaluation, active: ActiveSet, selector: slice | np.ndarray | None = None) -> Multipliers:
    """Solve ``dR^T n - dg_S^T lambda - dh^T nu = 0`` for the normal and multipliers.

    The null vector is scaled to ``|n| = 1``; its sign is arbitrary (callers
    orient it).  Defined when the matrix has a one-dimensional null space and
    the null vector has a non-zero normal part.
    """
    idx = list(active.indices)
    sel = idx if selector is None else selector
    k = ev.r.size
    if ev.z.size == 3 and k + len(idx) + ev.h.size == 4:
        return _multipliers_3x4(ev, sel, k, len(idx))
    # rows dR, -dg_S, -dh stacked, transposed: the (N, k + s + m) matrix
    mat = (np.concatenate((ev.dr, -ev.dg[sel], -ev.dh)) if ev.h.size else np.concatenate((ev.dr, -ev.dg[sel]))).T
    if mat.shape[0] != mat.shape[1] - 1:
        # not a single null direction: unique multipliers need N = k + s + m - 1
        return Multipliers(np.zeros(k), np.zeros(len(idx)), np.zeros(ev.h.size), False, 0.0)
    vec, cond = null_vector(mat)
    n = vec[:k]
    nn = math.sqrt(float(n @ n))
    if nn < 1e-10:
        return Multipliers(np.zeros(k), np.zeros(len(idx)), np.zeros(ev.h.size), False, cond)
    vec = vec / nn
    s = len(idx)
    return Multipliers(vec[:k], vec[k : k + s], vec[k + s :], True, cond)


def _multipliers_3x4(ev: Evaluation, sel: slice | np.ndarray | list, k: int, s: int) -> Multipliers:
    """:func:`multipliers` for ``N = 3`` (the planar curves) in plain floats.

    The columns of the (3, 4) matrix ``[dR^T, -dg_S^T, -dh^T]`` are the rows
    ``a, b, c, d`` below; the null vector is the signed 3x3 minors.
    """
    cols = ev.dr.tolist() + ev.dg[sel].tolist()
    if ev.h.size:
        cols += ev.dh.tolist()
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2), (d0, d1, d2) = cols
    # negate the limit (and equality) columns
    if k == 2:
        c0, c1, c2, d0, d1, d2 = -c0, -c1, -c2, -d0, -d1, -d2
    else:  # k == 1 (not used by the planar maps): every column after the first
        b0, b1, b2, c0, c1, c2, d0, d1, d2 = -b0, -b1, -b2, -c0, -c1, -c2, -d0, -d1, -d2
    # 2x2 minors of the component pairs (rows 1, 2), then the 3x3 minors deleting each column
    bc, bd, cd = b1 * c2 - b2 * c1, b1 * d2 - b2 * d1, c1 * d2 - c2 * d1
    ac, ad, ab = a1 * c2 - a2 * c1, a1 * d2 - a2 * d1, a1 * b2 - a2 * b1
    v0 = b0 * cd - c0 * bd + d0 * bc
    v1 = -(a0 * cd - c0 * ad + d0 * ac)
    v2 = a0 * bd - b0 * ad + d0 * ab
    v3 = -(a0 * bc - b0 * ac + c0 * ab)
    size = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2 + v3 * v3)
    scale = math.sqrt((a0 * a0 + b0 * b0 + c0 * c0 + d0 * d0) * (a1 * a1 + b1 * b1 + c1 * c1 + d1 * d1)
                      * (a2 * a2 + b2 * b2 + c2 * c2 + d2 * d2))
    m = 4 - k - s
    if size == 0.0 or scale == 0.0:
        return Multipliers(np.zeros(k), np.zeros(s), np.zeros(m), False, 0.0)
    cond = size / scale
    v0, v1, v2, v3 = v0 / size, v1 / size, v2 / size, v3 / size
    nn = math.sqrt(v0 * v0 + v1 * v1) if k == 2 else abs(v0)
    if nn < 1e-10:
        return Multipliers(np.zeros(k), np.zeros(s), np.zeros(m), False, cond)
    out = np.array((v0 / nn, v1 / nn, v2 / nn, v3 / nn))
    return Multipliers(out[:k], out[k : k + s], out[k + s :], True, cond)


class CurveSystem:
    """Defining equations of a curve with a fixed active set, in variables X.

    Edge systems use ``X = z``; fold systems augment it with the normal and
    multipliers, ``X = (z, n, lambda_S, nu)``.  The tracer works on X and reads
    z, outputs and limits through this interface.
    """

    kind: str = "edge"
    #: Whether the Jacobian costs more than the residual (then the corrector freezes it).
    expensive_jacobian: bool = False

    def __init__(self, form: StandardForm, active: ActiveSet) -> None:
        self.form = form
        self.active = active
        self.idx = np.array(active.indices, dtype=int)
        self.targets = active.targets(form.lo, form.hi)
        act = set(active.indices)
        self.inactive = np.array([i for i in range(form.p) if i not in act], dtype=int)
        #: The same positions as a slice when they are contiguous (indexing by a slice is a view, and cheap).
        self.idx_sel = index_selector(self.idx)
        self.inactive_sel = index_selector(self.inactive)
        self.n_vars = form.N

    @property
    def n_equations(self) -> int:
        raise NotImplementedError

    @property
    def dimension(self) -> int:
        """Dimension of the solution set (1 for a curve, 0 for a point)."""
        return self.n_vars - self.n_equations

    def z_of(self, x: np.ndarray) -> np.ndarray:
        return x[: self.form.N]

    def equations(self, ev: Evaluation, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residual ``F(X)`` and its Jacobian with respect to X."""
        raise NotImplementedError

    def residual(self, ev: Evaluation, x: np.ndarray) -> np.ndarray:
        """Residual ``F(X)`` alone."""
        return self.equations(ev, x)[0]

    def pad(self, rows: np.ndarray) -> np.ndarray:
        """Rows given with respect to z, extended by zeros to X."""
        extra = self.n_vars - self.form.N
        if extra == 0:
            return rows
        return np.hstack([rows, np.zeros((rows.shape[0], extra))])

    def multipliers_at(self, ev: Evaluation, x: np.ndarray) -> Multipliers:
        raise NotImplementedError

    def lift(self, z: np.ndarray, mult: Multipliers | None) -> np.ndarray:
        """The variables X of a point z (with its multipliers, for folds)."""
        return np.array(z, dtype=float)

    def tangent(self, ev: Evaluation, x: np.ndarray) -> tuple[np.ndarray, float]:
        """Unit tangent in X and the conditioning of the Jacobian (0 = rank lost)."""
        return null_vector(self.equations(ev, x)[1])


class EdgeSystem(CurveSystem):
    """The plain system of an active set: ``F(z) = [g_S(z) - b_S; h(z)]``."""

    kind = "edge"

    @property
    def n_equations(self) -> int:
        return len(self.active) + self.form.m

    def residual(self, ev: Evaluation, x: np.ndarray | None = None) -> np.ndarray:
        if not ev.h.size:
            return ev.g[self.idx_sel] - self.targets
        return np.concatenate((ev.g[self.idx_sel] - self.targets, ev.h))

    def jacobian(self, ev: Evaluation) -> np.ndarray:
        if not ev.h.size:
            return ev.dg[self.idx_sel]
        return np.concatenate((ev.dg[self.idx_sel], ev.dh))

    def equations(self, ev: Evaluation, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if not ev.h.size:
            return ev.g[self.idx_sel] - self.targets, ev.dg[self.idx_sel]
        return self.residual(ev), self.jacobian(ev)

    def multipliers_at(self, ev: Evaluation, x: np.ndarray) -> Multipliers:
        form = self.form
        if form.k != 2:
            # a line of a k >= 3 dimensional set has a cone of normals: not tracked
            return Multipliers(np.zeros(form.k), np.zeros(len(self.active)), np.zeros(form.m), True, 1.0)
        if form.N == 3 and len(self.idx) + form.m == 2:  # the planar curves: plain floats
            return _multipliers_3x4(ev, self.idx_sel, 2, len(self.idx))
        return multipliers(ev, self.active, self.idx_sel)


class FoldSystem(CurveSystem):
    """The augmented (multiplier) system of section 2 for ``s + m < N - 1``.

    Unknowns ``X = (z, n, lambda_S, nu)``; equations ``g_S = b_S``, ``h = 0``,
    ``dR^T n - dg_S^T lambda - dh^T nu = 0`` and ``(|n|^2 - 1) / 2 = 0``.
    The z-derivative of the multiplier equation (second derivatives of the
    mechanism) is the form's :meth:`~tracer.core.standard_form.StandardForm.weighted_hessian`
    when it has one; otherwise forward differences of the analytic Jacobians
    (then the Jacobian is expensive and the corrector freezes it).  The
    residual itself is exact, so located points are exact either way.
    """

    kind = "fold"

    def __init__(self, form: StandardForm, active: ActiveSet) -> None:
        super().__init__(form, active)
        self.s = len(active)
        self.n_vars = form.N + form.k + self.s + form.m
        #: None until known: whether the form gives analytic second derivatives.
        self._analytic: bool | None = None
        #: The limits' weights in the Hessian (-lambda on the active ones), reused: zero off the active set.
        self._g_weights = np.zeros(form.p)
        #: Variables frozen at their start value (columns on which no output, active limit or
        #: constraint depends: their stationarity rows vanish identically), and those values.
        self.frozen = np.zeros(0, dtype=int)
        self.frozen_values = np.zeros(0)

    @property
    def expensive_jacobian(self) -> bool:  # type: ignore[override]
        """True when the second derivatives are finite differences (N extra evaluations)."""
        return self._analytic is not True

    @property
    def n_equations(self) -> int:
        return self.s + self.form.m + self.form.N + 1

    def _parts(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        n_, k, s = self.form.N, self.form.k, self.s
        return x[:n_], x[n_ : n_ + k], x[n_ + k : n_ + k + s], x[n_ + k + s :]

    def _stationarity(self, ev: Evaluation, n: np.ndarray, lam: np.ndarray, nu: np.ndarray) -> np.ndarray:
        return ev.dr.T @ n - ev.dg[self.idx].T @ lam - ev.dh.T @ nu

    def residual(self, ev: Evaluation, x: np.ndarray) -> np.ndarray:
        _, n, lam, nu = self._parts(x)
        res = np.concatenate([
            ev.g[self.idx] - self.targets, ev.h, self._stationarity(ev, n, lam, nu), [0.5 * (float(n @ n) - 1.0)]
        ])
        if self.frozen.size:
            res[self.s + self.form.m + self.frozen] = x[self.frozen] - self.frozen_values
        return res

    def equations(self, ev: Evaluation, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        form = self.form
        big_n, k, s, m = form.N, form.k, self.s, form.m
        z, n, lam, nu = x[:big_n], x[big_n : big_n + k], x[big_n + k : big_n + k + s], x[big_n + k + s :]
        dg_s = ev.dg[self.idx_sel]
        row = s + m
        res = np.empty(self.n_equations)
        res[:s] = ev.g[self.idx_sel] - self.targets
        stat = ev.dr.T @ n - dg_s.T @ lam
        if m:
            res[s:row] = ev.h
            stat -= ev.dh.T @ nu
        res[row : row + big_n] = stat
        res[-1] = 0.5 * (float(n @ n) - 1.0)
        jac = np.zeros((self.n_equations, self.n_vars))
        jac[:s, :big_n] = dg_s
        if m:
            jac[s:row, :big_n] = ev.dh
        hess = None
        if self._analytic is not False:
            g_weights = self._g_weights
            g_weights[self.idx] = -lam
            hess = form.weighted_hessian(z, n, g_weights, -nu)
            self._analytic = hess is not None
        if hess is not None:
            jac[row : row + big_n, :big_n] = hess
        else:
            eps = 1e-7 * (1.0 + float(np.max(np.abs(z))))
            base = res[row : row + big_n].copy()
            for j in range(big_n):
                zp = z.copy()
                zp[j] += eps
                jac[row : row + big_n, j] = (self._stationarity(form.evaluate(zp), n, lam, nu) - base) / eps
        jac[row : row + big_n, big_n : big_n + k] = ev.dr.T
        jac[row : row + big_n, big_n + k : big_n + k + s] = -dg_s.T
        if m:
            jac[row : row + big_n, big_n + k + s :] = -ev.dh.T
        jac[-1, big_n : big_n + k] = n
        if self.frozen.size:
            # the stationarity rows of variables nothing active depends on are 0 = 0: hold them instead
            rows_f = row + self.frozen
            res[rows_f] = x[self.frozen] - self.frozen_values
            jac[rows_f] = 0.0
            jac[rows_f, self.frozen] = 1.0
        return res, jac

    def free_columns(self, z: np.ndarray, probes: int = 3, rel: float = 1e-12) -> np.ndarray:
        """Variables on which no output, active limit or constraint depends, at ``z`` and near it.

        Along a fold of such an active set the variable is free (e.g. the
        orientation where the only active leg's length does not depend on it):
        the fold's stationarity row for it vanishes identically and the system
        loses rank.  The test is made at ``z`` and at ``probes`` points around it
        (a fixed pseudo-random offset of 1e-3 relative), so that a derivative
        that vanishes only at ``z`` is not taken for one that vanishes everywhere.
        """
        form = self.form
        z = np.asarray(z, float)
        rng = np.random.default_rng(12345)
        keep = None
        for k in range(probes + 1):
            zk = z if k == 0 else z + 1e-3 * (1.0 + np.abs(z)) * rng.standard_normal(z.size)
            ev = form.evaluate(zk)
            rows = np.vstack([ev.dr, ev.dg[self.idx], ev.dh])
            scale = max(float(np.max(np.abs(rows))), 1e-300)
            zero = np.max(np.abs(rows), axis=0) <= rel * scale
            keep = zero if keep is None else keep & zero
            if not keep.any():
                break
        return np.nonzero(keep)[0]

    def multipliers_at(self, ev: Evaluation, x: np.ndarray) -> Multipliers:
        _, n, lam, nu = self._parts(x)
        return Multipliers(n.copy(), lam.copy(), nu.copy(), True, 1.0)

    def lift(self, z: np.ndarray, mult: Multipliers | None) -> np.ndarray:
        """The variables X at a start point z; variables free along the fold are frozen at their value there."""
        z = np.asarray(z, float)
        self.frozen = self.free_columns(z)
        self.frozen_values = z[self.frozen].copy()
        if mult is None:
            mult = fold_multipliers(self.form.evaluate(z), self.active)
        return np.concatenate([z, mult.normal, mult.lam, mult.nu])


def fold_multipliers(ev: Evaluation, active: ActiveSet) -> Multipliers:
    """Best multipliers at a point near a fold: the smallest singular vector of the square matrix."""
    idx = list(active.indices)
    k = ev.r.size
    mat = np.hstack([ev.dr.T, -ev.dg[idx].T, -ev.dh.T])
    _, sv, vt = np.linalg.svd(mat)
    vec = vt[-1]
    nn = float(np.linalg.norm(vec[:k]))
    if nn < 1e-12:
        return Multipliers(np.zeros(k), np.zeros(len(idx)), np.zeros(ev.h.size), False, 0.0)
    vec = vec / nn
    s = len(idx)
    return Multipliers(vec[:k], vec[k : k + s], vec[k + s :], True, float(sv[-1] / sv[0]) if sv[0] > 0 else 0.0)


def curve_system(form: StandardForm, active: ActiveSet) -> CurveSystem:
    """The edge system when it is one-dimensional, else the fold system."""
    if len(active) + form.m == form.N - 1:
        return EdgeSystem(form, active)
    if len(active) + form.m < form.N - 1 and form.k == 2:
        return FoldSystem(form, active)
    raise ValueError(f"active set {active.key()} defines no curve (N={form.N}, m={form.m}, k={form.k})")
