"""Predictor-corrector tracing of one curve with a fixed active set.

Layered as in HomotopyContinuation.jl: :meth:`CurveTracer.correct` (one
corrector solve), :meth:`CurveTracer.step` (one adaptive predictor-corrector
step), :meth:`CurveTracer.trace` (iterate until an event or a failure).
Events: E1 a limit reached (located exactly), E2 a multiplier crossing zero
(located exactly), E3 closure, E4 degeneracy -- each a :class:`CurveStatus`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from .active import ActiveSet
from .corrector import QPCorrector
from .curves import EdgeSystem, Multipliers, multipliers
from .events import locate_bound, locate_sign_change
from .options import TraceOptions
from .standard_form import Evaluation, StandardForm
from .status import CurveStatus

__all__ = ["CurveTracer", "TraceResult", "TraceEvent", "Corrected"]

logger = logging.getLogger(__name__)


@dataclass
class Corrected:
    """A corrected point, or why correction failed."""

    z: np.ndarray
    ev: Evaluation | None
    ok: bool
    #: Inactive-function indices (into g) whose limit the corrector landed on.
    landed: tuple[tuple[int, int], ...] = ()
    reason: str = ""


@dataclass
class TraceEvent:
    """The event that ended a curve."""

    status: CurveStatus
    z: np.ndarray
    #: E1: the function that reached a limit and its side; E2: the active
    #: function whose multiplier vanished (side = its active side).
    index: int | None = None
    side: int | None = None
    reason: str = ""


@dataclass
class TraceResult:
    """A traced curve in standard-form terms."""

    active: ActiveSet
    z: np.ndarray
    r: np.ndarray
    g: np.ndarray
    normals: np.ndarray
    lam: np.ndarray
    event: TraceEvent
    stats: dict[str, int] = field(default_factory=dict)

    @property
    def status(self) -> CurveStatus:
        return self.event.status


@dataclass
class _State:
    z: np.ndarray
    ev: Evaluation
    t: np.ndarray  # unit tangent in z
    t_out: np.ndarray  # unit tangent in outputs
    mult: Multipliers
    h: float


class CurveTracer:
    """Follows the edge curve of one active set.

    Parameters
    ----------
    form : StandardForm
    active : ActiveSet
        Must define a curve: ``len(active) + form.m == form.N - 1``.
    options : TraceOptions
    """

    def __init__(self, form: StandardForm, active: ActiveSet, options: TraceOptions | None = None) -> None:
        self.form = form
        self.system = EdgeSystem(form, active)
        self.active = active
        self.options = options or TraceOptions()
        if self.system.dimension != 1:
            raise ValueError(f"active set {active.key()} defines a {self.system.dimension}-dimensional set, not a curve")
        inactive = self.system.inactive
        self.qp = QPCorrector(form.N, self.system.n_equations, inactive.size, eps=self.options.osqp_eps)
        self._lo_i = form.lo[inactive]
        self._hi_i = form.hi[inactive]
        self.signs = active.signs()

    # -- layer 1: one corrector solve ---------------------------------------------
    def correct(self, z_pred: np.ndarray, h: float) -> Corrected:
        """Newton iterations, each a QP keeping the inactive limits as linear bounds."""
        opts, sysm, form = self.options, self.system, self.form
        inactive = sysm.inactive
        z = z_pred
        moved = 0.0
        for _ in range(opts.max_newton + 1):
            ev = form.evaluate(z)
            res = sysm.residual(ev)
            if float(np.max(np.abs(res), initial=0.0)) <= opts.newton_tolerance:
                return Corrected(z, ev, True)
            g_i = ev.g[inactive]
            step = self.qp.solve(sysm.jacobian(ev), res, ev.dg[inactive], self._lo_i - g_i, self._hi_i - g_i)
            if not step.ok:
                return Corrected(z, None, False, reason=step.reason)
            z = z + step.dz
            moved += float(np.linalg.norm(step.dz))
            if moved > 0.5 * h + 1e-10:
                return Corrected(z, None, False, reason="corrector moved farther than half the step")
        return Corrected(z, None, False, reason="corrector did not converge")

    def _landed(self, ev: Evaluation, rows: tuple[int, ...]) -> tuple[tuple[int, int], ...]:
        out = []
        for row in rows:
            j = int(self.system.inactive[row])
            g = ev.g[j]
            side = 1 if abs(g - self.form.hi[j]) < abs(g - self.form.lo[j]) else 0
            out.append((j, side))
        return tuple(out)

    # -- helpers ------------------------------------------------------------------
    def _frame(self, ev: Evaluation, t_prev: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, float, float]:
        t, cond = self.system.tangent(ev)
        if t_prev is not None and float(t @ t_prev) < 0.0:
            t = -t
        v_out = ev.dr @ t
        speed = float(np.linalg.norm(v_out))
        t_out = v_out / speed if speed > 0 else v_out
        return t, t_out, cond, speed

    def _mult(self, ev: Evaluation, n_prev: np.ndarray | None) -> Multipliers:
        mult = multipliers(ev, self.active)
        if mult.ok and n_prev is not None and float(mult.normal @ n_prev) < 0.0:
            mult = Multipliers(-mult.normal, -mult.lam, -mult.nu, True, mult.conditioning)
        return mult

    def _reached(self, g_old: np.ndarray, g_new: np.ndarray) -> list[tuple[int, int]]:
        """Inactive functions that reached (or passed) a bound on this step."""
        inactive = self.system.inactive
        old, new = g_old[inactive], g_new[inactive]
        tol = 1e-10 * (1.0 + np.abs(new))
        out = [(int(inactive[r]), 1) for r in np.nonzero((new >= self._hi_i - tol) & (old < self._hi_i - tol))[0]]
        out += [(int(inactive[r]), 0) for r in np.nonzero((new <= self._lo_i + tol) & (old > self._lo_i + tol))[0]]
        return out

    # -- layer 2: one adaptive step -------------------------------------------------
    def step(self, st: _State) -> tuple[_State | None, Corrected | None, str]:
        """Advance by one accepted step; returns the new state and the corrected point."""
        opts = self.options
        h = st.h
        while h >= opts.min_step:
            z_pred = st.z + h * st.t
            corr = self.correct(z_pred, h)
            if not corr.ok or corr.ev is None:
                h *= 0.5
                continue
            t, t_out, cond, speed = self._frame(corr.ev, st.t)
            chord = float(np.linalg.norm(corr.ev.r - st.ev.r))
            turn = float(np.linalg.norm(t_out - st.t_out)) if speed > 0 else 0.0
            err = chord * turn / 8.0
            if err > opts.chord_tolerance or turn > 0.35:
                h *= 0.5
                continue
            factor = 2.0 if err <= 0 else min(2.0, max(0.25, float(np.sqrt(0.5 * opts.chord_tolerance / err))))
            h_next = min(opts.max_step, h * factor)
            mult = self._mult(corr.ev, st.mult.normal if st.mult.ok else None)
            return _State(corr.z, corr.ev, t, t_out, mult, h_next), corr, ""
        return None, None, "step size fell below min_step without a converged corrector"

    # -- layer 3: iterate --------------------------------------------------------------
    def trace(self, z0: np.ndarray, direction: np.ndarray, start_is_known: bool = True) -> TraceResult:
        """Trace from ``z0`` (on the curve) with the tangent oriented along ``direction``.

        ``direction`` is a vector in z; only its sign relative to the tangent matters.
        """
        opts, form = self.options, self.form
        ev0 = form.evaluate(np.asarray(z0, float))
        t0, cond0 = self.system.tangent(ev0)
        if float(t0 @ direction) < 0:
            t0 = -t0
        t, t_out, cond, speed = self._frame(ev0, t0)
        mult0 = self._mult(ev0, None)
        zs, rs, gs, ns, ls = [ev0.z.copy()], [ev0.r.copy()], [ev0.g.copy()], [mult0.normal], [mult0.lam]
        if cond < 1e-10:
            return self._result(zs, rs, gs, ns, ls, TraceEvent(CurveStatus.DEGENERATE, ev0.z, reason="the curve's Jacobian has lost rank at its start"))
        st = _State(ev0.z.copy(), ev0, t, t_out, mult0, opts.initial_step)
        far = 0.0
        for n_step in range(opts.max_steps):
            new, corr, why = self.step(st)
            if new is None or corr is None:
                return self._result(zs, rs, gs, ns, ls, TraceEvent(CurveStatus.STEP_SIZE_TOO_SMALL, st.z, reason=why))
            # E1: a limit reached (landed on by the QP, or overshot)
            hit = self._reached(st.ev.g, corr.ev.g)
            if hit:
                loc = locate_bound(form, self.system, st.z, corr.z, hit, opts)
                if loc is not None:
                    ev_e = form.evaluate(loc.z)
                    mult = self._mult(ev_e, st.mult.normal if st.mult.ok else None)
                    self._append(zs, rs, gs, ns, ls, ev_e, mult)
                    return self._result(zs, rs, gs, ns, ls, TraceEvent(CurveStatus.BOUND_REACHED, loc.z, loc.index, loc.side))
                return self._result(zs, rs, gs, ns, ls, TraceEvent(CurveStatus.DEGENERATE, corr.z, reason="a limit was crossed but its corner could not be located"))
            # E4: degeneracy
            if new.mult.ok is False:
                self._append(zs, rs, gs, ns, ls, new.ev, new.mult)
                return self._result(zs, rs, gs, ns, ls, TraceEvent(CurveStatus.DEGENERATE, new.z, reason="normal and multipliers undefined (constraint Jacobian rank lost)"))
            # E2: a multiplier crossing zero
            if st.mult.ok:
                crossed = [i for i in range(len(self.active)) if st.mult.lam[i] * new.mult.lam[i] < 0.0]
                if crossed:
                    loc = locate_sign_change(self, st.z, new.z, crossed, st.mult.normal)
                    if loc is not None:
                        ev_e = form.evaluate(loc.z)
                        mult = self._mult(ev_e, st.mult.normal)
                        self._append(zs, rs, gs, ns, ls, ev_e, mult)
                        i_act = self.active.indices[loc.index]
                        return self._result(zs, rs, gs, ns, ls, TraceEvent(CurveStatus.TRANSITION, loc.z, i_act, self.active.sides[loc.index]))
            # E3: closure
            d_start = _segment_distance(zs[0], st.z, new.z)
            far = max(far, float(np.linalg.norm(new.z - zs[0])))
            if n_step >= 2 and far > 4.0 * opts.initial_step and d_start < 0.25 * max(new.h, opts.initial_step):
                ev_s = form.evaluate(zs[0])
                self._append(zs, rs, gs, ns, ls, ev_s, self._mult(ev_s, new.mult.normal))
                return self._result(zs, rs, gs, ns, ls, TraceEvent(CurveStatus.CLOSED, zs[0].copy()))
            self._append(zs, rs, gs, ns, ls, new.ev, new.mult)
            st = new
        return self._result(zs, rs, gs, ns, ls, TraceEvent(CurveStatus.MAX_STEPS_REACHED, st.z, reason=f"no event within {opts.max_steps} steps"))

    @staticmethod
    def _append(zs: list, rs: list, gs: list, ns: list, ls: list, ev: Evaluation, mult: Multipliers) -> None:
        zs.append(ev.z.copy())
        rs.append(ev.r.copy())
        gs.append(ev.g.copy())
        ns.append(mult.normal)
        ls.append(mult.lam)

    def _result(self, zs: list, rs: list, gs: list, ns: list, ls: list, event: TraceEvent) -> TraceResult:
        stats = {"points": len(zs), "osqp_calls": self.qp.osqp_calls, "fast_calls": self.qp.fast_calls}
        return TraceResult(
            self.active, np.array(zs), np.array(rs), np.array(gs), np.array(ns), np.array(ls), event, stats
        )


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    denom = float(ab @ ab)
    tau = 0.0 if denom == 0 else min(1.0, max(0.0, float((p - a) @ ab) / denom))
    return float(np.linalg.norm(a + tau * ab - p))
