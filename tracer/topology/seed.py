"""The radiating point (eq. 2.10-2.11) and the seeding ray problem (Problem (i)/(ii)).

One optimization seeds the map: from the radiating point ``r0`` maximize the
distance along a ray subject to the limits (section 2.3).  The optimum is a
boundary point; its active set names the boundary curve it lies on.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, minimize

from tracer.base.active import ActiveSet
from tracer.base.errors import EmptyWorkspaceError, InvalidInputError, UnreachablePointError
from tracer.core.newton import newton
from tracer.core.standard_form import Evaluation, StandardForm

__all__ = ["LastEvaluation", "Radiating", "radiating_point", "locate_point", "SeedPoint", "seed_boundary", "active_set_of"]

logger = logging.getLogger(__name__)

_ACTIVE_TOL = 1e-6


@dataclass
class Radiating:
    """The radiating point ``r`` and a configuration ``z`` reaching it."""

    z: np.ndarray
    r: np.ndarray
    given: bool


def _bounded(form: StandardForm) -> np.ndarray:
    return np.isfinite(form.lo) & np.isfinite(form.hi)


def radiating_point(form: StandardForm) -> Radiating:
    """Solve ``g(z) = (lo + hi) / 2`` in least squares from the task's initial guess (eq. 2.11)."""
    z0 = form.initial_guess()
    mask = _bounded(form)
    mid = np.where(mask, 0.5 * (np.where(mask, form.lo, 0.0) + np.where(mask, form.hi, 0.0)), 0.0)

    def fun(z: np.ndarray) -> np.ndarray:
        ev = form.evaluate(z)
        return np.concatenate([ev.g[mask] - mid[mask], ev.h])

    def jac(z: np.ndarray) -> np.ndarray:
        ev = form.evaluate(z)
        return np.vstack([ev.dg[mask], ev.dh])

    sol = least_squares(fun, z0, jac=jac, xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200)
    z = sol.x
    ev = form.evaluate(z)
    if form.violation(ev.g) > 1e-9 or (ev.h.size and np.max(np.abs(ev.h)) > 1e-9):
        z = _feasible_near(form, z)
        ev = form.evaluate(z)
    logger.debug("radiating point %s (z = %s)", ev.r, z)
    return Radiating(z, ev.r.copy(), False)


def _feasible_near(form: StandardForm, z0: np.ndarray) -> np.ndarray:
    """Any feasible configuration near ``z0``, or raise :class:`EmptyWorkspaceError`."""
    cons = _limit_constraints(form, offset=0)
    res = minimize(lambda z: 0.5 * float((z - z0) @ (z - z0)), z0, jac=lambda z: z - z0,
                   constraints=cons, method="SLSQP", options={"maxiter": 300, "ftol": 1e-14})
    ev = form.evaluate(res.x)
    if form.violation(ev.g) > 1e-8:
        # z0 may be a point of symmetry between small components (the axis of a slice whose pieces lie
        # around it), where SLSQP stalls and which way it leaves depends on rounding: least squares on the
        # limits' violations from deterministic starts around z0 finds a feasible configuration
        x = _violation_descent(form, z0)
        if x is not None:
            res.x = x
            ev = form.evaluate(x)
    if form.violation(ev.g) > 1e-8:
        raise EmptyWorkspaceError(
            f"the limits min={form.lo.tolist()} max={form.hi.tolist()} of {list(form.g_names)} admit no "
            f"configuration near the working mode (violation {form.violation(ev.g):.3g}); widen the limits"
        )
    return res.x


def _violation_descent(form: StandardForm, z0: np.ndarray, n_starts: int = 12) -> np.ndarray | None:
    """A feasible configuration by least squares on the limits' violations, from ``z0`` and starts around it."""
    lo, hi = form.lo, form.hi

    def fun(z: np.ndarray) -> np.ndarray:
        ev = form.evaluate(z)
        return np.concatenate([np.maximum(lo - ev.g, 0.0), np.maximum(ev.g - hi, 0.0), ev.h])

    def jac(z: np.ndarray) -> np.ndarray:
        ev = form.evaluate(z)
        below, above = (lo - ev.g > 0.0).astype(float)[:, None], (ev.g - hi > 0.0).astype(float)[:, None]
        return np.vstack([-below * ev.dg, above * ev.dg, ev.dh])

    rng = np.random.default_rng(0)
    scale = 0.1 * (1.0 + float(np.linalg.norm(z0)))
    for k in range(n_starts):
        # farther and farther out (the components may lie well away from z0)
        start = z0 if k == 0 else z0 + scale * 2.0 ** ((k - 1) // 3) * rng.standard_normal(z0.size)
        with np.errstate(all="ignore"):
            sol = least_squares(fun, start, jac=jac, xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=100)
        ev = form.evaluate(sol.x)
        if np.all(np.isfinite(sol.x)) and form.violation(ev.g) <= 1e-9 and (not ev.h.size or np.max(np.abs(ev.h)) <= 1e-9):
            return sol.x
    return None


class LastEvaluation:
    """``form.evaluate`` keeping its last result: SLSQP asks for the constraints' values and their
    gradients, lower and upper bounds and the ray equation, all at one point in turn."""

    def __init__(self, form: StandardForm) -> None:
        self.form = form
        self._key: bytes | None = None
        self._ev: Evaluation | None = None

    def __call__(self, z: np.ndarray) -> Evaluation:
        key = np.asarray(z, dtype=float).tobytes()
        if key != self._key or self._ev is None:
            self._ev = self.form.evaluate(z)
            self._key = key
        return self._ev


def _limit_constraints(form: StandardForm, offset: int, evaluate: LastEvaluation | None = None) -> list[dict]:
    """SLSQP constraint dicts for ``lo <= g(z) <= hi`` and ``h(z) = 0`` on ``x[offset:offset+N]``."""
    n = form.N
    evaluate = evaluate or LastEvaluation(form)
    lo_mask, hi_mask = np.isfinite(form.lo), np.isfinite(form.hi)

    def z_of(x: np.ndarray) -> np.ndarray:
        return x[offset : offset + n]

    def pad(d: np.ndarray, total: int) -> np.ndarray:
        out = np.zeros((d.shape[0], total))
        out[:, offset : offset + n] = d
        return out

    cons: list[dict] = [
        {
            "type": "ineq",
            "fun": lambda x: np.concatenate([
                evaluate(z_of(x)).g[lo_mask] - form.lo[lo_mask],
                form.hi[hi_mask] - evaluate(z_of(x)).g[hi_mask],
            ]),
            "jac": lambda x: pad(np.vstack([evaluate(z_of(x)).dg[lo_mask], -evaluate(z_of(x)).dg[hi_mask]]), x.size),
        }
    ]
    if form.m:
        cons.append({"type": "eq", "fun": lambda x: evaluate(z_of(x)).h,
                     "jac": lambda x: pad(evaluate(z_of(x)).dh, x.size)})
    return cons


def locate_point(form: StandardForm, r0: np.ndarray, z_guess: np.ndarray) -> Radiating:
    """A feasible configuration with outputs ``r0``, or raise :class:`UnreachablePointError`."""
    r0 = np.asarray(r0, dtype=float)
    if r0.shape != (form.k,) or not np.all(np.isfinite(r0)):
        raise InvalidInputError(f"radiating point {r0.tolist()} must be {form.k} finite numbers")
    last = LastEvaluation(form)
    cons = _limit_constraints(form, offset=0, evaluate=last) + [
        {"type": "eq", "fun": lambda z: last(z).r - r0, "jac": lambda z: last(z).dr}
    ]
    best = None
    for start in (z_guess, form.initial_guess()):
        res = minimize(lambda z: 0.5 * float((z - start) @ (z - start)), start, jac=lambda z: z - start,
                       constraints=cons, method="SLSQP", options={"maxiter": 300, "ftol": 1e-14})
        ev = form.evaluate(res.x)
        gap = float(np.max(np.abs(ev.r - r0)))
        if form.violation(ev.g) <= 1e-8 and gap <= 1e-8:
            best = res.x
            break
    if best is None:
        raise UnreachablePointError(
            f"radiating point {r0.tolist()} is not reachable within the limits (no configuration found); "
            "give a point inside the workspace or omit it to use the mid-range configuration"
        )
    return Radiating(best, r0.copy(), True)


def active_set_of(form: StandardForm, g: np.ndarray, tol: float = _ACTIVE_TOL) -> ActiveSet:
    """Functions within ``tol`` (relative to the range) of a bound."""
    pairs = {}
    span = np.where(np.isfinite(form.hi - form.lo), form.hi - form.lo, 1.0)
    for i in range(form.p):
        t = tol * max(1.0, span[i])
        if np.isfinite(form.hi[i]) and abs(g[i] - form.hi[i]) <= t:
            pairs[i] = 1
        elif np.isfinite(form.lo[i]) and abs(g[i] - form.lo[i]) <= t:
            pairs[i] = 0
    return ActiveSet.of(pairs)


@dataclass
class SeedPoint:
    """A boundary point found by the ray problem: the seed of a map, or one global probe.

    ``r = r0 + distance * direction`` are its outputs on the ray from the
    radiating point ``r0``; ``active`` names the boundary curve it lies on.
    """

    z: np.ndarray
    r: np.ndarray
    active: ActiveSet
    distance: float
    direction: np.ndarray


def seed_boundary(form: StandardForm, rad: Radiating, direction: np.ndarray) -> SeedPoint:
    """Problem (i)/(ii): maximize ``t`` with ``R(z) = r0 + t d`` inside the limits."""
    d = np.asarray(direction, dtype=float)
    if d.shape != (form.k,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) == 0:
        raise InvalidInputError(f"seed direction {d.tolist()} must be {form.k} finite numbers, not all zero")
    d = d / np.linalg.norm(d)
    n = form.N
    r0 = rad.r
    last = LastEvaluation(form)
    cons = _limit_constraints(form, offset=0, evaluate=last) + [
        {
            "type": "eq",
            "fun": lambda x: last(x[:n]).r - r0 - x[n] * d,
            "jac": lambda x: np.hstack([last(x[:n]).dr, -d[:, None]]),
        }
    ]
    x0 = np.concatenate([rad.z, [0.0]])
    obj_jac = np.zeros(n + 1)
    obj_jac[n] = -1.0
    res = minimize(lambda x: -x[n], x0, jac=lambda x: obj_jac, constraints=cons, method="SLSQP",
                   options={"maxiter": 500, "ftol": 1e-13})
    z, t = res.x[:n], float(res.x[n])
    ev = form.evaluate(z)
    active = active_set_of(form, ev.g)
    z, t = _polish(form, z, t, active, r0, d)
    ev = form.evaluate(z)
    return SeedPoint(z, ev.r.copy(), active_set_of(form, ev.g, 1e-9) or active, t, d)


def _polish(form: StandardForm, z: np.ndarray, t: float, active: ActiveSet, r0: np.ndarray, d: np.ndarray):
    """Newton on the active limits (and the ray, for a curve point) to full accuracy."""
    idx = list(active.indices)
    targets = active.targets(form.lo, form.hi)
    s = len(idx) + form.m
    if s >= form.N:

        def at_limits(ev: Evaluation, _z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return np.concatenate([ev.g[idx] - targets, ev.h]), np.vstack([ev.dg[idx], ev.dh])

        out = newton(form, at_limits, z)
        return (out.z, t) if out.converged else (z, t)
    if s == form.N - 1:
        # unknowns (z, t): k ray equations + s limits = N + 1 when k = 2
        x = np.concatenate([z, [t]])
        for _ in range(30):
            ev = form.evaluate(x[: form.N])
            res = np.concatenate([ev.r - r0 - x[-1] * d, ev.g[idx] - targets, ev.h])
            if np.max(np.abs(res)) < 1e-14:
                break
            jac = np.vstack([
                np.hstack([ev.dr, -d[:, None]]),
                np.hstack([ev.dg[idx], np.zeros((len(idx), 1))]),
                np.hstack([ev.dh, np.zeros((form.m, 1))]),
            ])
            x = x + np.linalg.lstsq(jac, -res, rcond=None)[0]
        return x[: form.N], float(x[-1])
    return z, t
