"""Locating events along a traced segment: E1 (a limit reached) and E2 (a multiplier zero).

Both locators take what they solve on -- the standard form and the curve
system -- and nothing of the tracer that calls them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from tracer.core.curves import CurveSystem
from tracer.core.newton import project, solve_on_curve
from tracer.core.standard_form import StandardForm

__all__ = ["Located", "locate_bound", "locate_sign_change"]


@dataclass
class Located:
    """An event point ``x`` (in the system's variables): the function ``index`` and its ``side``."""

    x: np.ndarray
    index: int
    side: int
    residual: float


def locate_bound(form: StandardForm, system: CurveSystem, x_a: np.ndarray, x_b: np.ndarray,
                 hits: Sequence[tuple[int, int]], tol: float = 1e-12) -> Located | None:
    """The first limit reached on the step from ``x_a`` (inside) to ``x_b``.

    ``hits`` are the ``(function, side)`` pairs that reached a bound on the
    step; each is located by Newton on the curve plus ``g_j = bound`` to
    ``tol``, and the nearest one that keeps every other limit wins.
    """
    g_a = form.evaluate(system.z_of(x_a)).g
    g_b = form.evaluate(system.z_of(x_b)).g
    span = float(np.linalg.norm(x_b - x_a))
    best: Located | None = None
    best_dist = np.inf
    for j, side in hits:
        target = form.hi[j] if side else form.lo[j]
        ga, gb = g_a[j] - target, g_b[j] - target
        tau = 1.0 if ga == gb else min(1.0, max(0.0, ga / (ga - gb)))
        out = solve_on_curve(form, system, x_a + tau * (x_b - x_a), (j, side), tol=tol)
        if not out.converged:
            continue
        x = out.x
        dist = float(np.linalg.norm(x - x_a))
        if dist > 2.0 * span + 1e-9:
            continue
        g = out.ev.g
        others = [int(i) for i in system.inactive if i != j]
        if others and (np.any(g[others] < form.lo[others] - 1e-9) or np.any(g[others] > form.hi[others] + 1e-9)):
            continue
        if dist < best_dist:
            best, best_dist = Located(x, j, side, out.residual), dist
    return best


def locate_sign_change(
    form: StandardForm,
    system: CurveSystem,
    x_a: np.ndarray,
    x_b: np.ndarray,
    crossed: Sequence[int],
    n_ref: np.ndarray,
    max_iter: int = 60,
) -> Located | None:
    """Where a multiplier vanishes between ``x_a`` and ``x_b`` (Illinois regula falsi).

    ``crossed`` are positions in the system's active set whose multipliers
    change sign on the step; ``n_ref`` orients the normal (and so the signs).
    """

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
            best = Located(x_mid, i, system.active.sides[i], 0.0)
    return best
