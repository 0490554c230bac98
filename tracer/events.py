"""Locating events along a traced segment: E1 (a limit reached) and E2 (a multiplier zero)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .curves import EdgeSystem, multipliers
from .newton import newton, project_to_curve
from .options import TraceOptions
from .standard_form import Evaluation, StandardForm

if TYPE_CHECKING:
    from .trace import CurveTracer

__all__ = ["Located", "locate_bound", "locate_sign_change", "solve_corner"]


@dataclass
class Located:
    z: np.ndarray
    index: int
    side: int
    residual: float


def solve_corner(
    form: StandardForm, system: EdgeSystem, j: int, side: int, z0: np.ndarray, tol: float = 1e-13
) -> tuple[np.ndarray, bool, float]:
    """Solve the square system ``[g_S - b_S; h; g_j - b_j] = 0`` from ``z0``."""
    target = form.hi[j] if side else form.lo[j]

    def sq(ev: Evaluation) -> tuple[np.ndarray, np.ndarray]:
        res = np.concatenate([system.residual(ev), [ev.g[j] - target]])
        jac = np.vstack([system.jacobian(ev), ev.dg[j : j + 1]])
        return res, jac

    out = newton(form, sq, z0, tol=tol, max_iter=40)
    return out.z, out.converged, out.residual


def locate_bound(
    form: StandardForm,
    system: EdgeSystem,
    z_a: np.ndarray,
    z_b: np.ndarray,
    hits: Sequence[tuple[int, int]],
    options: TraceOptions,
) -> Located | None:
    """The first limit reached on the step from ``z_a`` (inside) to ``z_b``."""
    ev_a = form.evaluate(z_a)
    ev_b = form.evaluate(z_b)
    span = float(np.linalg.norm(z_b - z_a))
    best: Located | None = None
    best_dist = np.inf
    for j, side in hits:
        target = form.hi[j] if side else form.lo[j]
        ga, gb = ev_a.g[j] - target, ev_b.g[j] - target
        tau = 1.0 if ga == gb else min(1.0, max(0.0, ga / (ga - gb)))
        z0 = z_a + tau * (z_b - z_a)
        z, ok, res = solve_corner(form, system, j, side, z0, tol=options.event_tolerance)
        if not ok:
            continue
        dist = float(np.linalg.norm(z - z_a))
        if dist > 2.0 * span + 1e-9:
            continue
        ev = form.evaluate(z)
        others = [int(i) for i in system.inactive if i != j]
        if others and (
            np.any(ev.g[others] < form.lo[others] - 1e-9) or np.any(ev.g[others] > form.hi[others] + 1e-9)
        ):
            continue
        if dist < best_dist:
            best, best_dist = Located(z, j, side, res), dist
    return best


def locate_sign_change(
    tracer: "CurveTracer",
    z_a: np.ndarray,
    z_b: np.ndarray,
    crossed: Sequence[int],
    n_ref: np.ndarray,
    max_iter: int = 60,
) -> Located | None:
    """Where a multiplier vanishes between ``z_a`` and ``z_b`` (Illinois regula falsi)."""
    form, system = tracer.form, tracer.system

    def sys_fn(ev: Evaluation) -> tuple[np.ndarray, np.ndarray]:
        return system.residual(ev), system.jacobian(ev)

    def point(tau: float) -> tuple[np.ndarray, np.ndarray]:
        out = project_to_curve(form, sys_fn, z_a + tau * (z_b - z_a))
        mult = multipliers(out.ev, system.active)
        lam = mult.lam if float(mult.normal @ n_ref) >= 0 else -mult.lam
        return out.z, lam

    best: Located | None = None
    for i in crossed:
        a, b = 0.0, 1.0
        za, la = point(a)
        zb, lb = point(b)
        fa, fb = la[i], lb[i]
        if fa * fb > 0:
            continue
        z_mid = za
        for _ in range(max_iter):
            c = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
            z_mid, lm = point(c)
            fc = lm[i]
            if abs(fc) < 1e-14 or abs(b - a) < 1e-15:
                break
            if fc * fb < 0:
                a, fa = b, fb
            else:
                fa *= 0.5
            b, fb = c, fc
        loc = Located(z_mid, i, tracer.active.sides[i], 0.0)
        if best is None or np.linalg.norm(loc.z - z_a) < np.linalg.norm(best.z - z_a):
            best = loc
    return best
