"""A traced curve's points, and the Hermite fill that brings them to the chord tolerance.

:class:`Polyline` accumulates what the tracer records at each point.  With
Hermite step control (:attr:`~tracer.base.options.TraceOptions.hermite_steps`)
the tracer's steps are several times longer than the chord tolerance allows;
:class:`HermiteFill` puts points of each step's cubic Hermite segment between
them, each projected back onto the curve, so every point of the returned
polyline satisfies the curve's equations like a traced one.
"""

from __future__ import annotations

import numpy as np

from tracer.base.hermite import hermite_basis
from tracer.base.options import TraceOptions
from tracer.base.smallvec import max_abs
from tracer.base.smallvec import norm as _norm
from tracer.core.corrector import min_norm_step
from tracer.core.curves import CurveSystem, Multipliers, null_vector
from tracer.core.standard_form import Evaluation, StandardForm

__all__ = ["HermiteFill", "Polyline"]


class Polyline:
    """Accumulates the traced points."""

    def __init__(self) -> None:
        self.z: list[np.ndarray] = []
        self.r: list[np.ndarray] = []
        self.g: list[np.ndarray] = []
        self.n: list[np.ndarray] = []
        self.lam: list[np.ndarray] = []
        self.t: list[np.ndarray] = []
        self.x: list[np.ndarray] = []
        self.tx: list[np.ndarray] = []
        self.speed: list[float] = []
        self.jac: list[np.ndarray | None] = []

    def add(self, ev: Evaluation, mult: Multipliers, t_out: np.ndarray, x: np.ndarray, tx: np.ndarray,
            speed: float, jac: np.ndarray | None = None) -> None:
        # references, not copies: the tracer makes new arrays for every point and changes none in place,
        # and the result stacks these lists into new arrays before it leaves the tracer
        self.x.append(x)
        self.tx.append(tx)
        self.t.append(t_out)
        self.z.append(ev.z)
        self.r.append(ev.r)
        self.g.append(ev.g)
        self.n.append(mult.normal)
        self.lam.append(mult.lam)
        self.speed.append(speed)
        self.jac.append(jac)


class HermiteFill:
    """Fills a traced polyline on its Hermite segments to the chord error ``tol``.

    Parameters
    ----------
    form : StandardForm
    system : CurveSystem
        The traced curve's system (its equations put the points back on it).
    options : TraceOptions
        ``newton_tolerance`` and ``max_newton`` bound the projections.
    tol : float
        Chord error of the filled polyline.
    """

    def __init__(self, form: StandardForm, system: CurveSystem, options: TraceOptions, tol: float) -> None:
        self.form, self.system, self.options, self.tol = form, system, options, float(tol)
        #: X is z (an edge)
        self.edge_vars = system.n_vars == form.N

    def fill(self, line: Polyline) -> tuple[np.ndarray, ...]:
        """The traced points with points of their Hermite segments between, to the chord tolerance.

        A segment whose chord error ``chord * turn / 8`` (output chord, change
        of the unit output tangent) exceeds half the chord tolerance (the
        density chord-controlled steps had) gets ``ceil(sqrt(err / tol)) - 1``
        points at equal parameter steps (at most 64) of its cubic Hermite
        segment in X.  The step control kept that
        segment within its share of the tolerance of the curve
        (:meth:`tracer.core.trace.CurveTracer._hermite_error`), so one Newton step puts each point on the
        curve (a step with the point's own Jacobian; chord steps with the
        nearer end's where Jacobians are expensive, repeated to the Newton
        tolerance): every point of the polyline satisfies the curve's
        equations like a traced one.  Outputs and limits follow the step to
        first order, normals and multipliers are interpolated linearly,
        tangents are those of the Hermite segments.  A point whose projection
        fails is left out.  Returns ``(z, r, g, n, lam, t)``.
        """
        r, t = np.array(line.r), np.array(line.t)
        z, g, nrm, lam = np.array(line.z), np.array(line.g), np.array(line.n), np.array(line.lam)
        if len(r) < 2:
            return z, r, g, nrm, lam, t
        tol = self.tol
        dr, dt = np.diff(r, axis=0), np.diff(t, axis=0)
        err = np.sqrt(np.einsum("ij,ij->i", dr, dr) * np.einsum("ij,ij->i", dt, dt)) / 8.0
        # every segment to the chord-controlled steps' density: on a step that was not checked (its chord error
        # below the tolerance less the interpolant's share) the interpolant is far more accurate than the chord
        big = err > tol
        if not big.any():
            return z, r, g, nrm, lam, t
        extra = np.zeros(len(err), dtype=int)
        extra[big] = np.minimum(64, np.ceil(np.sqrt(err[big] / tol)).astype(int) - 1)
        seg = np.repeat(np.arange(len(err)), extra)
        if seg.size == 0:
            return z, r, g, nrm, lam, t
        first = np.cumsum(extra) - extra  # each segment's first new point
        s = ((np.arange(seg.size) - first[seg] + 1) / (extra[seg] + 1))[:, None]
        x, tx = np.array(line.x), np.array(line.tx)
        dx = np.diff(x, axis=0)
        length = np.sqrt(np.einsum("ij,ij->i", dx, dx))[seg][:, None]
        a, b = seg, seg + 1
        h00, h10, h01, h11 = hermite_basis(s)
        x_new = h00 * x[a] + h10 * length * tx[a] + h01 * x[b] + h11 * length * tx[b]
        d00, d10, d01, d11 = hermite_basis(s, 1)
        v = t * np.array(line.speed)[:, None]
        vel = d00 * r[a] + d10 * length * v[a] + d01 * r[b] + d11 * length * v[b]
        keep, z_f, r_f, g_f, t_f = [], [], [], [], []
        near = np.where(s[:, 0] <= 0.5, a, b).tolist()
        d_x = d00 * x[a] + d10 * length * tx[a] + d01 * x[b] + d11 * length * tx[b]
        for j, xj in enumerate(x_new):
            got = self._project(xj, line.jac[near[j]], d_x[j])
            if got is not None:
                keep.append(j)
                z_f.append(got[0]); r_f.append(got[1]); g_f.append(got[2]); t_f.append(got[3])
        if not keep:
            return z, r, g, nrm, lam, t
        k = np.array(keep)
        s, a, b, vel = s[k], a[k], b[k], vel[k]
        speed = np.sqrt(np.einsum("ij,ij->i", vel, vel))[:, None]
        t_new = np.where(speed > 0, vel / np.where(speed > 0, speed, 1.0), (1.0 - s) * t[a] + s * t[b])
        # the curve's own tangent where the point's Jacobian gave it (the areas integrate on the tangents)
        own = np.array([tj is not None for tj in t_f])
        if own.any():
            t_new[own] = np.array([tj for tj in t_f if tj is not None])
        n_new = (1.0 - s) * nrm[a] + s * nrm[b]
        n_len = np.sqrt(np.einsum("ij,ij->i", n_new, n_new))[:, None]
        n_new = np.where(n_len > 0, n_new / np.where(n_len > 0, n_len, 1.0), n_new)
        # every traced point keeps its place; a segment's new points follow its first end
        order = np.argsort(np.concatenate([np.arange(len(r), dtype=float), a + s[:, 0]]), kind="stable")

        def merged(old: np.ndarray, new: np.ndarray) -> np.ndarray:
            return np.concatenate([old, new])[order]

        return (merged(z, np.array(z_f)), merged(r, np.array(r_f)), merged(g, np.array(g_f)),
                merged(nrm, n_new), merged(lam, (1.0 - s) * lam[a] + s * lam[b]), merged(t, t_new))

    def _project(self, x: np.ndarray, jac_near: np.ndarray | None,
                 direction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None] | None:
        """``(z, r, g, t_out)`` of the curve's point a minimum-norm Newton projection reaches from ``x``.

        Where the Jacobian comes with the evaluation, one Newton step from a
        point within the interpolant's tolerance leaves an error of its square
        (the step is accepted when it is below ``1e-5``), and the Jacobian's
        null vector (oriented along ``direction``) gives the unit output
        tangent ``t_out``; otherwise chord steps with ``jac_near`` repeat until
        the residual meets the Newton tolerance, and ``t_out`` is None.  None
        when the projection fails.
        """
        form, system = self.form, self.system
        # second derivatives by finite differences: chord steps with the nearer end's Jacobian
        frozen = system.expensive_jacobian and jac_near is not None
        tol = self.options.newton_tolerance
        for _ in range(self.options.max_newton):
            z = x if self.edge_vars else system.z_of(x)
            ev = form.evaluate(z)
            if frozen:
                res, jac = system.residual(ev, x), jac_near
                if max_abs(res) <= tol:
                    return ev.z, ev.r, ev.g, self._fold_tangent(ev, direction)
            else:
                res, jac = system.equations(ev, x)
            dx = min_norm_step(jac, res)
            step = _norm(dx)
            if not step <= 1e-3:  # also NaN: not near the curve
                return None
            dz = dx if self.edge_vars else system.z_of(dx)
            if frozen and step <= 1e-12 * (1.0 + _norm(x)):  # converged below rounding: the residual is its floor
                return ev.z + dz, ev.r + ev.dr @ dz, ev.g + ev.dg @ dz, self._fold_tangent(ev, direction)
            if not frozen and step <= 1e-5:
                tan, _ = null_vector(jac)
                v = ev.dr @ (tan if self.edge_vars else system.z_of(tan))
                speed = _norm(v)
                t_out = None
                if speed > 0:
                    t_out = v * ((1.0 if float(tan @ direction) >= 0.0 else -1.0) / speed)
                return ev.z + dz, ev.r + ev.dr @ dz, ev.g + ev.dg @ dz, t_out
            x = x + dx
        return None

    def _fold_tangent(self, ev: Evaluation, direction: np.ndarray) -> np.ndarray | None:
        """The unit output tangent of a fold's image at ``ev`` from first derivatives only (planar outputs).

        At a fold the outputs restricted to the active limits and the
        constraints lose rank: the image of the null space of their rows is
        the fold image's tangent line, its leading left singular vector.
        Oriented along ``direction`` (a vector in X); None for other outputs
        or where the image has no clear direction.
        """
        if self.form.k != 2:
            return None
        sel = self.system.idx_sel
        rows = np.vstack([ev.dg[sel], ev.dh]) if ev.h.size else ev.dg[sel]
        if rows.shape[0] >= rows.shape[1]:
            return None
        basis = np.linalg.svd(rows)[2][rows.shape[0]:].T
        u, sv, _ = np.linalg.svd(ev.dr @ basis)
        if not sv[0] > 0.0 or (sv.size > 1 and sv[1] > 1e-3 * sv[0]):
            return None
        t_out = u[:, 0]
        along = ev.dr @ direction[: self.form.N]
        return -t_out if float(t_out @ along) < 0.0 else t_out
