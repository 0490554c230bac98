"""Locating events along a traced segment: E1 (a limit reached) and E2 (a multiplier zero)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

from tracer.core.corrector import min_norm_step
from tracer.core.curves import CurveSystem
from tracer.core.standard_form import StandardForm

if TYPE_CHECKING:
    from tracer.core.trace import CurveTracer

__all__ = ["Located", "locate_bound", "locate_sign_change", "solve_on_system", "project"]


@dataclass
class Located:
    x: np.ndarray
    index: int
    side: int
    residual: float


def solve_on_system(
    form: StandardForm,
    system: CurveSystem,
    x0: np.ndarray,
    extra: tuple[int, int] | None = None,
    tol: float = 1e-13,
    max_iter: int = 40,
) -> tuple[np.ndarray, bool, float]:
    """Newton on the curve system, plus ``g_j = bound`` when ``extra = (j, side)``.

    With the extra equation the system is square (a corner or a fold-edge
    meeting); without it this is the minimum-norm projection onto the curve.
    """
    x = np.array(x0, dtype=float)
    err = np.inf
    for _ in range(max_iter):
        ev = form.evaluate(system.z_of(x))
        res, jac = system.equations(ev, x)
        if extra is not None:
            j, side = extra
            target = form.hi[j] if side else form.lo[j]
            res = np.concatenate([res, [ev.g[j] - target]])
            jac = np.vstack([jac, system.pad(ev.dg[j : j + 1])])
        err = float(np.max(np.abs(res), initial=0.0))
        if err <= tol:
            return x, True, err
        dx = min_norm_step(jac, res)
        if not np.all(np.isfinite(dx)):
            break
        x = x + dx
    return x, err <= tol, err


def project(form: StandardForm, system: CurveSystem, x0: np.ndarray) -> np.ndarray:
    """Minimum-norm Newton projection onto the curve (best effort)."""
    return solve_on_system(form, system, x0, None, tol=1e-13, max_iter=12)[0]


def locate_bound(tracer: "CurveTracer", x_a: np.ndarray, x_b: np.ndarray, hits: Sequence[tuple[int, int]]) -> Located | None:
    """The first limit reached on the step from ``x_a`` (inside) to ``x_b``."""
    form, system, options = tracer.form, tracer.system, tracer.options
    g_a = form.evaluate(system.z_of(x_a)).g
    g_b = form.evaluate(system.z_of(x_b)).g
    span = float(np.linalg.norm(x_b - x_a))
    best: Located | None = None
    best_dist = np.inf
    for j, side in hits:
        target = form.hi[j] if side else form.lo[j]
        ga, gb = g_a[j] - target, g_b[j] - target
        tau = 1.0 if ga == gb else min(1.0, max(0.0, ga / (ga - gb)))
        x, ok, res = solve_on_system(form, system, x_a + tau * (x_b - x_a), (j, side), tol=options.event_tolerance)
        if not ok:
            continue
        dist = float(np.linalg.norm(x - x_a))
        if dist > 2.0 * span + 1e-9:
            continue
        g = form.evaluate(system.z_of(x)).g
        others = [int(i) for i in system.inactive if i != j]
        if others and (np.any(g[others] < form.lo[others] - 1e-9) or np.any(g[others] > form.hi[others] + 1e-9)):
            continue
        if dist < best_dist:
            best, best_dist = Located(x, j, side, res), dist
    return best


def locate_sign_change(
    tracer: "CurveTracer",
    x_a: np.ndarray,
    x_b: np.ndarray,
    crossed: Sequence[int],
    n_ref: np.ndarray,
    max_iter: int = 60,
) -> Located | None:
    """Where a multiplier vanishes between ``x_a`` and ``x_b`` (Illinois regula falsi)."""
    form, system = tracer.form, tracer.system

    def point(tau: float) -> tuple[np.ndarray, np.ndarray]:
        x = project(form, system, x_a + tau * (x_b - x_a))
        mult = system.multipliers_at(form.evaluate(system.z_of(x)), x)
        lam = mult.lam if float(mult.normal @ n_ref) >= 0 else -mult.lam
        return x, lam

    best: Located | None = None
    xa, la = point(0.0)
    xb, lb = point(1.0)
    for i in crossed:
        a, b, fa, fb = 0.0, 1.0, la[i], lb[i]
        if fa * fb > 0:
            continue
        x_mid = xa
        for _ in range(max_iter):
            c = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
            x_mid, lm = point(c)
            fc = lm[i]
            if abs(fc) < 1e-14 or abs(b - a) < 1e-15:
                break
            if fc * fb < 0:
                a, fa = b, fb
            else:
                fa *= 0.5
            b, fb = c, fc
        if best is None or np.linalg.norm(x_mid - x_a) < np.linalg.norm(best.x - x_a):
            best = Located(x_mid, i, tracer.active.sides[i], 0.0)
    return best
