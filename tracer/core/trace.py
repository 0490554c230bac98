"""Predictor-corrector tracing of one curve with a fixed active set.

Layered as in HomotopyContinuation.jl: :meth:`CurveTracer.correct` (one
corrector solve), :meth:`CurveTracer.step` (one adaptive predictor-corrector
step), :meth:`CurveTracer.trace` (iterate until an event or a failure).
Events: E1 a limit reached (located exactly), E2 a multiplier crossing zero
(located exactly), E3 closure, E4 degeneracy -- each a :class:`CurveStatus`.
The same code follows edge curves (``X = z``) and fold curves
(``X = (z, n, lambda, nu)``) through :class:`~tracer.core.curves.CurveSystem`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field, replace

import numpy as np

from tracer.base.active import ActiveSet
from tracer.base.hermite import HermiteCurve
from tracer.base.smallvec import dist as _dist, max_abs, norm
from tracer.core.corrector import make_corrector, min_norm_step
from tracer.core.curves import CurveSystem, Multipliers, curve_system, null_vector
from tracer.core.events import locate_bound, locate_sign_change
from tracer.core.fill import HermiteFill, Polyline
from tracer.core.newton import solve_on_curve
from tracer.base.options import TraceOptions
from tracer.core.standard_form import Evaluation, StandardForm, periodic_offset, periods_of
from tracer.base.status import CurveStatus
from tracer.geometry.polygons import segment_distance

__all__ = ["CurveTracer", "TraceResult", "TraceEvent", "Corrected"]

logger = logging.getLogger(__name__)

_norm = norm


#: A step capped at a linearized limit crossing goes this fraction beyond it.
_OVERSHOOT = 0.02
#: ``step``'s reason when the output tangent turned back within the step (a cusp of the image).
_CUSP = "cusp"


@dataclass
class Corrected:
    """A corrected point, or why correction failed."""

    x: np.ndarray
    ev: Evaluation | None
    ok: bool
    reason: str = ""
    #: Jacobian of the curve system at ``x`` when it was computed there (reused by the step).
    jac: np.ndarray | None = None


@dataclass
class TraceEvent:
    """The event that ended a curve."""

    status: CurveStatus
    x: np.ndarray
    #: E1: the function that reached a limit and its side; E2: the active
    #: function whose multiplier vanished (side = its active side).
    index: int | None = None
    side: int | None = None
    reason: str = ""
    #: Normal and multipliers at the event point (of the traced curve).
    mult: Multipliers | None = None


@dataclass
class TraceResult:
    """A traced curve in standard-form terms."""

    active: ActiveSet
    kind: str
    z: np.ndarray
    r: np.ndarray
    g: np.ndarray
    normals: np.ndarray
    lam: np.ndarray
    event: TraceEvent
    #: (n, k) unit output tangents in the direction of travel.
    tangents: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    stats: dict[str, int] = field(default_factory=dict)

    @property
    def status(self) -> CurveStatus:
        return self.event.status


@dataclass
class _State:
    x: np.ndarray
    ev: Evaluation
    t: np.ndarray  # unit tangent in X
    t_out: np.ndarray  # unit tangent in outputs
    mult: Multipliers
    h: float
    jac: np.ndarray  # Jacobian of the curve system at x
    #: Change of the X tangent per unit step on the step that led here (second-order predictor).
    bend: np.ndarray | None = None
    #: The inactive functions' values as floats (read by the limit tests; filled on first use).
    g_in: list[float] | None = None
    #: Length in X of the step that led here.
    length: float = 0.0
    #: Output speed per unit length in X along ``t`` (``dr t = speed t_out``).
    speed: float = 0.0


class CurveTracer:
    """Follows the curve (edge or fold) of one active set.

    Parameters
    ----------
    form : StandardForm
    active : ActiveSet
    options : TraceOptions
    system : CurveSystem, optional
        Defaults to :func:`~tracer.core.curves.curve_system` of ``active``.
    """

    def __init__(
        self,
        form: StandardForm,
        active: ActiveSet,
        options: TraceOptions | None = None,
        system: CurveSystem | None = None,
    ) -> None:
        self.form = form
        self.system = system or curve_system(form, active)
        self.active = active
        options = options or TraceOptions()
        if options.chord_tolerance is None:
            options = replace(options, chord_tolerance=1e-5)
        self.options = options
        self._step_tol = float(options.chord_tolerance) * float(options.coarsening)
        self._hermite = bool(options.hermite_steps)
        #: the Hermite interpolant's share of the step tolerance; the fill's chord error, half the tolerance
        #: (where chord-controlled steps end on average: the polylines keep their density)
        self._hermite_tol = float(options.hermite_fraction) * self._step_tol
        self._fill_tol = 0.5 * float(options.chord_tolerance)
        #: a step whose chord error is below this is a chord-controlled step: not checked, not filled
        self._chord_ok = (1.0 - float(options.hermite_fraction)) * float(options.chord_tolerance)
        self._filler = HermiteFill(form, self.system, options, self._fill_tol)
        if self.system.dimension != 1:
            raise ValueError(f"active set {active.key()} defines a {self.system.dimension}-dimensional set, not a curve")
        inactive = self.system.inactive
        self.qp = make_corrector(options.qp_backend, self.system.n_vars, self.system.n_equations, inactive.size,
                                 eps=options.osqp_eps)
        self._lo_i = form.lo[inactive]
        self._hi_i = form.hi[inactive]
        self._inactive_list = [int(i) for i in inactive]
        self._lo_list, self._hi_list = self._lo_i.tolist(), self._hi_i.tolist()
        #: X is z (an edge): no slicing of X into z in the inner loop
        self._edge_vars = self.system.n_vars == form.N
        #: periods of the curve's variables X (its z first), None when none is periodic
        self._periods = periods_of(form, self.system.n_vars)

    # -- layer 1: one corrector solve ---------------------------------------------
    def correct(self, x_pred: np.ndarray, h: float, frozen: np.ndarray | None = None,
                released: np.ndarray | None = None) -> Corrected:
        """Newton iterations, each a QP keeping the inactive limits as linear bounds.

        ``frozen`` is a Jacobian to reuse in every iteration (a chord method,
        for systems whose Jacobian is expensive); the residual is always exact.
        ``released`` marks (in the inactive rows) limits the step is meant to
        cross: they are not kept, the step ends beyond them and the event
        locator finds the crossing exactly.
        """
        opts, system, form = self.options, self.system, self.form
        inactive = system.inactive_sel
        x = x_pred
        moved = 0.0
        iters = opts.max_newton + 1 if frozen is None else 2 * opts.max_newton + 1
        lo_i, hi_i = self._lo_list, self._hi_list
        if released is not None and released.any():
            lo_i = [-math.inf if r else b for r, b in zip(released.tolist(), lo_i)]
            hi_i = [math.inf if r else b for r, b in zip(released.tolist(), hi_i)]
        tol, limit = opts.newton_tolerance, 0.5 * h + 1e-10
        padded = system.n_vars != form.N
        for _ in range(iters):
            ev = form.evaluate(system.z_of(x) if padded else x)
            if frozen is None:
                res, jac = system.equations(ev, x)
            else:
                res, jac = system.residual(ev, x), frozen
            if max_abs(res) <= tol:
                return Corrected(x, ev, True, jac=jac if frozen is None else None)
            dg_i = ev.dg[inactive]
            step = self.qp.solve_at(jac, res, system.pad(dg_i) if padded else dg_i, ev.g[inactive].tolist(), lo_i, hi_i)
            if not step.ok:
                return Corrected(x, None, False, reason=step.reason)
            x = x + step.dz
            moved += _norm(step.dz)
            if moved > limit:
                return Corrected(x, None, False, reason="corrector moved farther than half the step")
        return Corrected(x, None, False, reason="corrector did not converge")

    # -- helpers ------------------------------------------------------------------
    def _frame(self, ev: Evaluation, x: np.ndarray, t_prev: np.ndarray | None,
               jac: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, float, float, np.ndarray]:
        if jac is None:
            jac = self.system.equations(ev, x)[1]
        t, cond = null_vector(jac)
        if t_prev is not None and float(t @ t_prev) < 0.0:
            t = -t
        v_out = ev.dr @ self.system.z_of(t)
        if v_out.size == 2:  # planar outputs: the unit tangent in floats
            v0, v1 = v_out.tolist()
            speed = math.sqrt(v0 * v0 + v1 * v1)
            t_out = np.array((v0 / speed, v1 / speed)) if speed > 0 else v_out
            return t, t_out, cond, speed, jac
        speed = _norm(v_out)
        t_out = v_out / speed if speed > 0 else v_out
        return t, t_out, cond, speed, jac

    def _mult(self, ev: Evaluation, x: np.ndarray, n_prev: np.ndarray | None) -> Multipliers:
        mult = self.system.multipliers_at(ev, x)
        if mult.ok and n_prev is not None and float(mult.normal @ n_prev) < 0.0:
            mult = Multipliers(-mult.normal, -mult.lam, -mult.nu, True, mult.conditioning)
        return mult

    def _g_in(self, state: _State) -> list[float]:
        if state.g_in is None:
            state.g_in = state.ev.g[self.system.inactive_sel].tolist()
        return state.g_in

    def _reached(self, old_state: _State, new_state: _State) -> list[tuple[int, int]]:
        """Inactive functions that reached (or passed) a bound on this step (upper bounds first)."""
        old, new = self._g_in(old_state), self._g_in(new_state)
        ups, downs = [], []
        for i, a, b, lo, hi in zip(self._inactive_list, old, new, self._lo_list, self._hi_list):
            tol = 1e-10 * (1.0 + abs(b))
            if b >= hi - tol and a < hi - tol:
                ups.append((i, 1))
            if b <= lo + tol and a > lo + tol:
                downs.append((i, 0))
        return ups + downs

    def _crossing(self, state: _State) -> tuple[float, list[float]]:
        """Step length at which the linearized inactive limits are first reached, and each limit's.

        Along ``x + h t`` the inactive ``g_i`` change by ``h dg_i t`` to first
        order; a limit already within the event tolerance of its bound is
        not counted (the event test would not report it).
        """
        if self.system.inactive.size == 0:
            return math.inf, []
        g = self._g_in(state)
        rate = (state.ev.dg[self.system.inactive_sel] @ (state.t if self._edge_vars else self.system.z_of(state.t))).tolist()
        dist = []
        for gi, ri, lo, hi in zip(g, rate, self._lo_list, self._hi_list):
            tol = 1e-10 * (1.0 + abs(gi))
            if ri > 0.0 and gi < hi - tol:
                dist.append((hi - gi) / ri)
            elif ri < 0.0 and gi > lo + tol:
                dist.append((lo - gi) / ri)
            else:
                dist.append(math.inf)
        return min(dist), dist

    def _hermite_error(self, state: _State, corr: Corrected, t1: np.ndarray, v1: np.ndarray,
                       jac1: np.ndarray) -> float:
        """Output distance from the step's Hermite midpoint to the curve (``inf``: a limit passed inside).

        The cubic Hermite segment in X between the step's ends (unit tangents
        scaled by the chord) has its midpoint ``x_m``; the output Hermite
        segment (end derivatives ``dr dx/ds``) has ``r_m``.  One min-norm
        Newton step from ``x_m`` (with the end's Jacobian) gives the curve's
        point there and its output; their distance to ``r_m`` is the error of
        the points :class:`~tracer.core.fill.HermiteFill` puts on the segment.  An inactive limit (or
        mode function) beyond its bound at the curve's midpoint point though
        not at the step's end was crossed and left within the step: ``inf``,
        so the step is cut and the event is found.
        """
        form, system = self.form, self.system
        x0, x1 = state.x, corr.x
        q = 0.125 * _dist(x0, x1)
        x_m = 0.5 * (x0 + x1) + q * (state.t - t1)
        z_m = x_m if self._edge_vars else system.z_of(x_m)
        ev = form.evaluate(z_m)
        dx = min_norm_step(jac1, system.residual(ev, x_m))
        dz = dx if self._edge_vars else system.z_of(dx)
        r_m = 0.5 * (state.ev.r + corr.ev.r) + q * (state.t_out * state.speed - v1)
        err = _dist(r_m, ev.r + ev.dr @ dz)
        if self._inactive_list:
            sel = system.inactive_sel
            g_mid = (ev.g[sel] + ev.dg[sel] @ dz).tolist()
            g_end = corr.ev.g[sel].tolist()
            for gm, ge, lo, hi in zip(g_mid, g_end, self._lo_list, self._hi_list):
                tol = 1e-10 * (1.0 + abs(gm))
                if (gm > hi + tol and ge < hi - tol) or (gm < lo - tol and ge > lo + tol):
                    return math.inf
        return err

    # -- layer 2: one adaptive step -------------------------------------------------
    def step(self, state: _State) -> tuple[_State | None, str]:
        """Advance by one accepted step, with the chord error below the tolerance.

        With ``hermite_steps`` (the default) a step whose chord error exceeds
        the tolerance less the interpolant's share is accepted when its cubic
        Hermite interpolant is within that share of the curve
        (:meth:`_hermite_error`); the result's polyline is then filled on the
        interpolant (:class:`~tracer.core.fill.HermiteFill`).

        The step is capped where the linearized inactive limits are first
        reached (plus a small overshoot), and that limit is released in the
        corrector: the step lands just beyond it and the event locator finds
        the crossing exactly, so approaching a limit costs no rejected steps
        and no QP solves.  The predictor is of second order, with the change
        of tangent of the previous step as curvature, so one corrector
        iteration usually suffices.
        """
        opts = self.options
        h = state.h
        h_cross, dist = self._crossing(state)
        frozen = state.jac if self.system.expensive_jacobian else None
        while h >= opts.min_step:
            released = None
            if h >= h_cross:
                h = max(h_cross * (1.0 + _OVERSHOOT), 4.0 * opts.min_step)
                released = np.array([d <= h_cross * (1.0 + 1e-9) for d in dist])
            if state.bend is not None:
                x_pred = state.x + h * (state.t + (0.5 * h) * state.bend)
            else:
                x_pred = state.x + h * state.t
            corr = self.correct(x_pred, h, frozen, released)
            if not corr.ok or corr.ev is None:
                h *= 0.5
                continue
            t, t_out, cond, speed, jac = self._frame(corr.ev, corr.x, state.t, corr.jac)
            turn = _dist(t_out, state.t_out) if speed > 0 else 0.0
            chord_err = _dist(corr.ev.r, state.ev.r) * turn / 8.0
            if self._hermite and chord_err > self._chord_ok:
                err = self._hermite_error(state, corr, t, t_out * speed, jac)
                over = err > self._hermite_tol
            elif self._hermite:
                # the chord alone meets the tolerance (a step capped by max_step or a limit): no point goes
                # between, so the interpolant is not checked -- a chord-controlled step
                err, over = 0.0, False
            else:
                err = chord_err
                over = err > self._step_tol
            if over or turn > 0.35:
                if (self.system.kind == "edge" and speed > 0 and float(t_out @ state.t_out) < -0.5
                        and float(t @ state.t) > 0.5):
                    # the z tangent goes on but the output tangent turned back: the edge's image has a
                    # cusp inside this step (where an active limit's multiplier vanishes identically)
                    self._beyond_cusp = corr.x
                    return None, _CUSP
                h *= 0.5
                continue
            if err <= 0:
                factor = 2.0
            elif self._hermite:  # the interpolant's error goes as the fourth power of the step
                factor = min(2.0, max(0.25, math.sqrt(math.sqrt(0.5 * self._hermite_tol / err))))
            else:
                factor = min(2.0, max(0.25, math.sqrt(0.5 * self._step_tol / err)))
            mult = self._mult(corr.ev, corr.x, state.mult.normal if state.mult.ok else None)
            length = _dist(corr.x, state.x)
            bend = (t - state.t) * (1.0 / length) if length > 0 else None
            return _State(corr.x, corr.ev, t, t_out, mult, min(opts.max_step, h * factor), jac, bend, length=length,
                          speed=speed), ""
        return None, "step size fell below min_step without a converged corrector"

    # -- layer 3: iterate --------------------------------------------------------------
    def trace(self, x0: np.ndarray, direction: np.ndarray) -> TraceResult:
        """Trace from ``x0`` (on the curve, in X) with the tangent oriented along ``direction``.

        ``direction`` is a vector in z (or X); only its sign against the tangent matters.
        """
        opts, form, system = self.options, self.form, self.system
        x0 = np.asarray(x0, float)
        ev0 = form.evaluate(system.z_of(x0))
        t0, _ = system.tangent(ev0, x0)
        d = np.asarray(direction, float)
        if float(t0[: d.size] @ d) < 0:
            t0 = -t0
        t, t_out, cond, speed0, jac0 = self._frame(ev0, x0, t0)
        mult0 = self._mult(ev0, x0, None)
        line = Polyline()
        line.add(ev0, mult0, t_out, x0, t, speed0, jac0)
        if cond < 1e-10:
            return self._result(line, TraceEvent(CurveStatus.DEGENERATE, x0, reason="the curve's Jacobian has lost rank at its start"))
        state = _State(x0.copy(), ev0, t, t_out, mult0, opts.initial_step, jac0, speed=speed0)
        far = 0.0
        for n_step in range(opts.max_steps):
            new, why = self.step(state)
            if new is None and why == _CUSP:
                event = self._cusp_event(state, self._beyond_cusp, line)
                if event is not None:
                    return self._result(line, event)
                if state.h * 0.5 >= opts.min_step:
                    # not a cusp (the output only turned fast): shorter steps
                    state = replace(state, h=state.h * 0.5)
                    continue
                why = "the curve's image turns back and the turning point could not be located"
            if new is None:
                return self._result(line, TraceEvent(CurveStatus.STEP_SIZE_TOO_SMALL, state.x, reason=why))
            event = self._event(state, new, line)
            if event is not None:
                return self._result(line, event)
            # a periodic variable (a joint that turns fully) closes the curve modulo its period
            turns = periodic_offset(self._periods, new.x - x0) if self._periods is not None else None
            x_new = new.x if turns is None else new.x - turns
            from_start = _dist(x_new, x0)
            far = max(far, from_start)
            close = 0.25 * max(new.h, opts.initial_step)
            # the segment's distance to x0 is at least |new - x0| - |new - old|: skip the exact test when that is far
            if (n_step >= 2 and far > 4.0 * opts.initial_step
                    and from_start - new.length < 1.01 * close + 1e-12
                    and segment_distance(x0, state.x if turns is None else state.x - turns, x_new) < close):
                if turns is None or not np.any(turns):
                    line.add(ev0, self._mult(ev0, x0, new.mult.normal), t_out, x0, t, speed0, jac0)
                else:  # the start again, whole turns on: the curve's variables stay continuous
                    x_end = x0 + turns
                    ev_end = form.evaluate(system.z_of(x_end))
                    line.add(ev_end, self._mult(ev_end, x_end, new.mult.normal), t_out, x_end, t, speed0)
                return self._result(line, TraceEvent(CurveStatus.CLOSED, x0.copy()))
            line.add(new.ev, new.mult, new.t_out, new.x, new.t, new.speed, new.jac)
            state = new
        return self._result(line, TraceEvent(CurveStatus.MAX_STEPS_REACHED, state.x, reason=f"no event within {opts.max_steps} steps"))

    def _cusp_event(self, state: _State, x_beyond: np.ndarray, line: Polyline) -> TraceEvent | None:
        """The turning point of the image between ``state`` and ``x_beyond``, as a transition event.

        The output velocity along the last output direction changes sign
        between the two points; it is bisected on the curve (chord points
        projected back by Newton) to the Newton tolerance.  The released limit
        is the active one whose multiplier is smallest (it vanishes along the
        curve), the multipliers are those of the last regular point.
        """
        form, system = self.form, self.system
        d_ref = state.t_out

        def on_curve(tau: float) -> tuple[np.ndarray, Evaluation, np.ndarray] | None:
            solved = solve_on_curve(form, system, state.x + tau * (x_beyond - state.x),
                                    tol=self.options.newton_tolerance, max_iter=15)
            if not solved.converged:
                return None
            ev = form.evaluate(system.z_of(solved.x))
            t, _ = null_vector(system.equations(ev, solved.x)[1])
            if float(t @ state.t) < 0.0:
                t = -t
            return solved.x, ev, t

        a, b = 0.0, 1.0
        best = None
        for _ in range(50):
            m = 0.5 * (a + b)
            got = on_curve(m)
            if got is None:
                return None
            x_m, ev_m, t_m = got
            if float((ev_m.dr @ system.z_of(t_m)) @ d_ref) > 0.0:
                a = m
            else:
                b = m
            best = got
            if (b - a) * _norm(x_beyond - state.x) < 1e-12:
                break
        if best is None or not state.mult.ok or not state.mult.lam.size:
            return None
        x_c, ev_c, t_c = best
        speed0 = _norm(state.ev.dr @ system.z_of(state.t))
        if _norm(ev_c.dr @ system.z_of(t_c)) > 1e-3 * max(speed0, 1e-300):
            return None  # the output velocity does not vanish there: a fast turn, not a cusp
        k = int(np.argmin(np.abs(state.mult.lam)))
        line.add(ev_c, state.mult, d_ref, x_c, t_c, 0.0)  # the image's velocity vanishes at its cusp
        return TraceEvent(CurveStatus.TRANSITION, x_c.copy(), self.active.indices[k], self.active.sides[k],
                          reason="the curve's image turns back (a limit's multiplier vanishes along it)",
                          mult=state.mult)

    def _event(self, state: _State, new: _State, line: Polyline) -> TraceEvent | None:
        """E1, E4 or E2 on the step from ``state`` to ``new`` (None if none)."""
        form, system = self.form, self.system
        hit = self._reached(state, new)
        if hit:
            loc = locate_bound(form, system, state.x, new.x, hit, tol=self.options.event_tolerance)
            if loc is None:
                return TraceEvent(CurveStatus.DEGENERATE, new.x, reason="a limit was crossed but its corner could not be located")
            ev_e = form.evaluate(system.z_of(loc.x))
            mult = self._mult(ev_e, loc.x, state.mult.normal if state.mult.ok else None)
            fr = self._frame(ev_e, loc.x, state.t)
            line.add(ev_e, mult, fr[1], loc.x, fr[0], fr[3], fr[4])
            return TraceEvent(CurveStatus.BOUND_REACHED, loc.x, loc.index, loc.side, mult=mult)
        if not new.mult.ok:
            line.add(new.ev, new.mult, new.t_out, new.x, new.t, new.speed)
            return TraceEvent(CurveStatus.DEGENERATE, new.x, reason="normal and multipliers undefined (constraint Jacobian rank lost)")
        if state.mult.ok:
            crossed = [
                i for i, (a, b) in enumerate(zip(state.mult.lam.tolist(), new.mult.lam.tolist()))
                if a * b < 0.0 and abs(a) > 1e-9
            ]
            if crossed:
                loc = locate_sign_change(form, system, state.x, new.x, crossed, state.mult.normal)
                if loc is not None:
                    ev_e = form.evaluate(system.z_of(loc.x))
                    mult = self._mult(ev_e, loc.x, state.mult.normal)
                    fr = self._frame(ev_e, loc.x, state.t)
                    line.add(ev_e, mult, fr[1], loc.x, fr[0], fr[3], fr[4])
                    return TraceEvent(CurveStatus.TRANSITION, loc.x, self.active.indices[loc.index],
                                      self.active.sides[loc.index], mult=mult)
        return None

    def _densify(self, line: Polyline) -> Polyline:
        """Insert points between the traced ones so the chord error meets the tolerance.

        The steps were taken at ``coarsening`` times the chord tolerance; each
        inserted point is the cubic Hermite interpolant in X (through the two
        neighbours with their tangents) projected back onto the curve by Newton,
        so it satisfies the curve's equations like a traced point.
        """
        tol = float(self.options.chord_tolerance)
        if self.options.coarsening <= 1.0 or len(line.z) < 2:
            return line
        out = Polyline()
        form, system = self.form, self.system
        n = len(line.z)
        for i in range(n):
            if i > 0:
                chord = float(np.linalg.norm(line.r[i] - line.r[i - 1]))
                err = chord * float(np.linalg.norm(line.t[i] - line.t[i - 1])) / 8.0
                extra = min(64, int(np.ceil(np.sqrt(err / tol))) - 1) if err > tol else 0
                segment = HermiteCurve(np.array([line.x[i - 1], line.x[i]]), np.array([line.tx[i - 1], line.tx[i]]))
                for j in range(1, extra + 1):
                    xh = segment.value(0, j / (extra + 1))
                    solved = solve_on_curve(form, system, xh, tol=self.options.newton_tolerance, max_iter=7)
                    if not solved.converged:
                        continue
                    xp, ev = solved.x, solved.ev
                    tx, t_out, _, speed, _ = self._frame(ev, xp, line.tx[i - 1])
                    mult = self._mult(ev, xp, line.n[i - 1] if np.any(line.n[i - 1]) else None)
                    out.add(ev, mult, t_out, xp, tx, speed)
            out.z.append(line.z[i]); out.r.append(line.r[i]); out.g.append(line.g[i])
            out.n.append(line.n[i]); out.lam.append(line.lam[i]); out.t.append(line.t[i])
            out.x.append(line.x[i]); out.tx.append(line.tx[i]); out.speed.append(line.speed[i])
            out.jac.append(line.jac[i])
        return out

    def _result(self, line: Polyline, event: TraceEvent) -> TraceResult:
        traced = len(line.z)
        if self._hermite:
            z, r, g, n, lam, t = self._filler.fill(line)
        else:
            line = self._densify(line)
            z, r, g, n, lam, t = (np.array(line.z), np.array(line.r), np.array(line.g), np.array(line.n),
                                  np.array(line.lam), np.array(line.t))
        stats = {"points": len(z), "traced": traced, "qp_calls": self.qp.qp_calls, "fast_calls": self.qp.fast_calls}
        return TraceResult(self.active, self.system.kind, z, r, g, n, lam, event, t, stats)

