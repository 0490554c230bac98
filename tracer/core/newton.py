"""Newton solves of square and underdetermined systems (corners, projections)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from tracer.core.corrector import min_norm_step
from tracer.core.standard_form import Evaluation, StandardForm

__all__ = ["NewtonResult", "newton", "project_to_curve"]

System = Callable[[Evaluation], tuple[np.ndarray, np.ndarray]]


@dataclass
class NewtonResult:
    z: np.ndarray
    ev: Evaluation
    converged: bool
    residual: float
    iterations: int


def newton(
    form: StandardForm,
    system: System,
    z0: np.ndarray,
    tol: float = 1e-13,
    max_iter: int = 30,
    max_step: float | None = None,
) -> NewtonResult:
    """Gauss-Newton / minimum-norm Newton on ``F(z) = 0``.

    ``system(ev)`` returns ``(F, J)``.  Square systems converge quadratically;
    underdetermined ones converge to a nearby point of the solution set.
    ``max_step`` damps steps longer than it.
    """
    z = np.array(z0, dtype=float)
    ev = form.evaluate(z)
    res, jac = system(ev)
    err = float(np.max(np.abs(res), initial=0.0))
    for it in range(1, max_iter + 1):
        if err <= tol:
            return NewtonResult(z, ev, True, err, it - 1)
        dz = min_norm_step(jac, res)
        if not np.all(np.isfinite(dz)):
            break
        if max_step is not None:
            size = float(np.linalg.norm(dz))
            if size > max_step:
                dz *= max_step / size
        z = z + dz
        ev = form.evaluate(z)
        res, jac = system(ev)
        err = float(np.max(np.abs(res), initial=0.0))
    return NewtonResult(z, ev, err <= tol, err, max_iter)


def project_to_curve(form: StandardForm, system: System, z0: np.ndarray, tol: float = 1e-13) -> NewtonResult:
    """Minimum-norm Newton projection of ``z0`` onto the solution set of ``system``."""
    return newton(form, system, z0, tol=tol, max_iter=12)
