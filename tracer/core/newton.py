"""The one Newton loop: square and underdetermined systems (corners, events, projections).

:func:`newton` runs Gauss-Newton with minimum-norm steps on any system given
as ``equations(ev, x) -> (F, J)`` of the standard form's evaluation at
``z_of(x)``.  :func:`curve_equations` makes that callable for a curve system,
optionally with one more equation ``g_j = bound`` (a corner or a fold meeting
a limit); :func:`project` is the minimum-norm projection onto a curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from tracer.base.smallvec import max_abs, norm
from tracer.core.corrector import min_norm_step
from tracer.core.curves import CurveSystem
from tracer.core.standard_form import Evaluation, StandardForm

__all__ = ["Equations", "NewtonResult", "newton", "curve_equations", "solve_on_curve", "project"]

#: ``equations(ev, x)`` returns the residual ``F`` and its Jacobian ``J`` with respect to ``x``.
Equations = Callable[[Evaluation, np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass
class NewtonResult:
    """The last iterate ``x``, its evaluation, and whether the residual reached the tolerance."""

    x: np.ndarray
    ev: Evaluation
    converged: bool
    residual: float
    iterations: int

    @property
    def z(self) -> np.ndarray:
        """Alias of ``x`` for systems in the standard-form variables."""
        return self.x


def newton(
    form: StandardForm,
    equations: Equations,
    x0: np.ndarray,
    tol: float = 1e-13,
    max_iter: int = 30,
    max_step: float | None = None,
    z_of: Callable[[np.ndarray], np.ndarray] | None = None,
) -> NewtonResult:
    """Gauss-Newton / minimum-norm Newton on ``F(x) = 0``.

    Parameters
    ----------
    form : StandardForm
        Evaluated at ``z_of(x)`` before every call of ``equations``.
    equations : callable
        ``equations(ev, x) -> (F, J)``.
    x0 : ndarray
        Start.
    tol : float
        Converged when ``max |F| <= tol``.
    max_iter : int
        Most Newton steps (``max_iter + 1`` evaluations).
    max_step : float, optional
        Steps longer than this are shortened to it.
    z_of : callable, optional
        The standard-form variables of ``x`` (identity by default).

    Square systems converge quadratically; underdetermined ones converge to a
    nearby point of the solution set.

    Examples
    --------
    >>> from tracer.mechanisms import PlanarStewart
    >>> from tracer.tasks.task import Accessible
    >>> form = Accessible(PlanarStewart())
    >>> def legs_at(ev, x):  # all three legs at length 1.5 (g also holds the two mode functions)
    ...     return ev.g[:3] - 1.5, ev.dg[:3]
    >>> out = newton(form, legs_at, form.initial_guess())
    >>> out.converged, bool(np.allclose(form.evaluate(out.x).g[:3], 1.5))
    (True, True)
    """
    z_of = z_of or (lambda x: x)
    x = np.array(x0, dtype=float)
    ev = form.evaluate(z_of(x))
    res, jac = equations(ev, x)
    err = max_abs(res)
    for it in range(1, max_iter + 1):
        if err <= tol:
            return NewtonResult(x, ev, True, err, it - 1)
        dx = min_norm_step(jac, res)
        size = norm(dx)
        if not math.isfinite(size):
            break
        if max_step is not None:
            if size > max_step:
                dx *= max_step / size
        x = x + dx
        ev = form.evaluate(z_of(x))
        res, jac = equations(ev, x)
        err = max_abs(res)
    return NewtonResult(x, ev, err <= tol, err, max_iter)


def curve_equations(system: CurveSystem, extra: tuple[int, int] | None = None) -> Equations:
    """The equations of a curve system, plus ``g_j = bound`` when ``extra = (j, side)``.

    With the extra equation the system is square (a corner, or a fold meeting
    a limit); without it :func:`newton` projects onto the curve.
    """
    if extra is None:
        return system.equations
    j, side = extra
    target = system.form.hi[j] if side else system.form.lo[j]

    def equations(ev: Evaluation, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        res, jac = system.equations(ev, x)
        return np.concatenate([res, [ev.g[j] - target]]), np.vstack([jac, system.pad(ev.dg[j : j + 1])])

    return equations


def solve_on_curve(form: StandardForm, system: CurveSystem, x0: np.ndarray, extra: tuple[int, int] | None = None,
                   tol: float = 1e-13, max_iter: int = 39) -> NewtonResult:
    """:func:`newton` on a curve system (with the optional limit equation ``extra``)."""
    return newton(form, curve_equations(system, extra), x0, tol=tol, max_iter=max_iter, z_of=system.z_of)


def project(form: StandardForm, system: CurveSystem, x0: np.ndarray) -> np.ndarray:
    """Minimum-norm Newton projection onto the curve (best effort: the last iterate if not converged)."""
    return solve_on_curve(form, system, x0, tol=1e-13, max_iter=11).x
