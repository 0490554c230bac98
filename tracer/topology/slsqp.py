"""SLSQP without the wrapper: scipy's SLSQP kernel driven directly, for the many small probe problems.

The probes (Problem (i) on a fan of rays, the push-out test of the boundary
vertices) solve hundreds of small nonlinear programs from many starts.  About
half of each ``scipy.optimize.minimize(method="SLSQP")`` call is the wrapper:
checking and triaging the constraint dicts, one Python call per constraint
block per iterate, ``ScalarFunction``'s copies and array comparisons.
:func:`run_slsqp` drives the same compiled kernel
(``scipy.optimize._slsqplib.slsqp``) through the same reverse-communication
loop as scipy's ``_minimize_slsqp`` (same workspace sizes, same state, the
values and normals filled in place, equalities first), so it takes the same
iterates and returns the same point bit for bit; only the overhead goes.

The kernel is a private scipy interface (scipy >= 1.16).  Before its first
use in a process the driver solves a small test program both ways and keeps
the kernel only if the points are identical.  When the kernel is missing,
refuses the call or fails that test, :func:`run_slsqp` returns ``None`` and the
caller uses ``scipy.optimize.minimize`` instead (:func:`minimize_slsqp` does either);
``tests/test_slsqp.py`` checks that both give the identical point on the probe problems.
"""

from __future__ import annotations

import logging
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import minimize

__all__ = ["SlsqpOutcome", "run_slsqp", "minimize_slsqp", "kernel_available"]

logger = logging.getLogger(__name__)

try:  # the compiled kernel of scipy >= 1.16 (a dict of state, reverse communication)
    from scipy.optimize._slsqplib import slsqp as _kernel
except ImportError:  # pragma: no cover - older or newer scipy: the caller falls back to minimize
    _kernel = None

#: False after the kernel refused a call (an interface this driver does not know): use ``minimize``.
_usable = _kernel is not None
#: True once :func:`_self_test` compared the driver with ``minimize`` in this process.
_checked = False


def kernel_available() -> bool:
    """Whether :func:`run_slsqp` drives scipy's kernel (False: callers use ``scipy.optimize.minimize``)."""
    return _usable


@dataclass
class SlsqpOutcome:
    """The last iterate ``x`` of one SLSQP run, its exit ``mode`` (0: converged) and its iterations."""

    x: np.ndarray
    mode: int
    iterations: int


def run_slsqp(objective: Callable[[np.ndarray], float], gradient: Callable[[np.ndarray], np.ndarray],
              values: Callable[[np.ndarray, np.ndarray], None], normals: Callable[[np.ndarray, np.ndarray], None],
              x0: np.ndarray, meq: int, m: int, maxiter: int = 100, ftol: float = 1e-6) -> SlsqpOutcome | None:
    """Minimize ``objective`` subject to ``m`` constraints (the first ``meq`` equalities, then ``>= 0``).

    The same iterates as ``minimize(objective, x0, jac=gradient, constraints=...,
    method="SLSQP", options={"maxiter": maxiter, "ftol": ftol})`` without bounds.

    Parameters
    ----------
    objective, gradient : callable
        ``f(x)`` (a float) and its gradient (an array of ``x.size``; not kept).
    values : callable
        ``values(x, out)`` writes the ``m`` constraint values at ``x`` into ``out``
        (equalities first).
    normals : callable
        ``normals(x, out)`` writes their ``(m, x.size)`` Jacobian into ``out``.
    x0 : numpy.ndarray
        The start (not modified).
    meq, m : int
        Equalities, and all constraints.
    maxiter, ftol : int, float
        As SLSQP's options.

    Returns
    -------
    SlsqpOutcome or None
        ``None`` when scipy's kernel is not usable here: solve with
        ``scipy.optimize.minimize`` instead.

    Examples
    --------
    Nearest point of the unit circle's upper half to ``(2, 1)``:

    >>> import numpy as np
    >>> def values(x, out):
    ...     out[0] = x @ x - 1.0
    ...     out[1] = x[1]
    >>> def normals(x, out):
    ...     out[0] = 2.0 * x
    ...     out[1] = (0.0, 1.0)
    >>> res = run_slsqp(lambda x: float((x[0] - 2) ** 2 + (x[1] - 1) ** 2), lambda x: 2 * (x - (2.0, 1.0)),
    ...                 values, normals, np.array([1.0, 0.5]), meq=1, m=2, ftol=1e-12)
    >>> res is None or bool(np.allclose(res.x, np.array([2.0, 1.0]) / np.sqrt(5.0)))
    True
    """
    global _usable
    if not _usable or (not _checked and not _self_test()):
        return None
    x = np.array(x0, dtype=float).reshape(-1)  # a copy: the kernel moves it in place
    n = x.size
    state = {"acc": float(ftol), "alpha": 0.0, "f0": 0.0, "gs": 0.0, "h1": 0.0, "h2": 0.0, "h3": 0.0, "h4": 0.0,
             "t": 0.0, "t0": 0.0, "tol": 10.0 * float(ftol), "exact": 0, "inconsistent": 0, "reset": 0, "iter": 0,
             "itermax": int(maxiter), "line": 0, "m": m, "meq": meq, "mode": 0, "n": n}
    # the workspace sizes of scipy's _minimize_slsqp
    indices = np.zeros([max(m + 2 * n + 2, 1)], dtype=np.int32)
    size = n * (n + 1) // 2 + 3 * m * n - (m + 5 * n + 7) * meq + 9 * m + 8 * n * n + 35 * n + meq * meq + 28
    if m - meq == 0:
        size += 2 * n * (n + 1)
    buffer = np.zeros(max(size, 1), dtype=np.float64)
    mult = np.zeros([max(1, m + 2 * n + 2)], dtype=np.float64)
    xl = np.full(n, np.nan)
    xu = np.full(n, np.nan)
    jac = np.zeros([max(1, m), n], dtype=np.float64, order="F")
    val = np.zeros([max(1, m)], dtype=np.float64)
    fx = objective(x.copy())
    g = np.array(gradient(x.copy()), dtype=float)
    normals(x, jac)
    values(x, val)
    while True:
        try:
            _kernel(state, fx, g, jac, val, x, mult, xl, xu, buffer, indices)
        except (TypeError, KeyError, ValueError, AttributeError) as exc:  # another kernel interface
            logger.warning("scipy's SLSQP kernel refused the call (%s); using scipy.optimize.minimize", exc)
            _usable = False
            return None
        mode = state["mode"]
        if mode == 1:  # values of the objective and the constraints at the new x
            fx = objective(x.copy())
            values(x, val)
        elif mode == -1:  # their gradients
            g = np.array(gradient(x.copy()), dtype=float)
            normals(x, jac)
        if abs(mode) != 1:
            break
    return SlsqpOutcome(x, int(state["mode"]), int(state["iter"]))


def minimize_slsqp(objective: Callable[[np.ndarray], float], gradient: Callable[[np.ndarray], np.ndarray],
                   values: Callable[[np.ndarray, np.ndarray], None], normals: Callable[[np.ndarray, np.ndarray], None],
                   x0: np.ndarray, meq: int, m: int, maxiter: int = 100, ftol: float = 1e-6) -> SlsqpOutcome:
    """:func:`run_slsqp`, or ``scipy.optimize.minimize`` on the same problem where the kernel is not usable.

    Warnings of either (a trial point where the functions overflow) are
    silenced; the caller tests the returned point.

    Examples
    --------
    >>> import numpy as np
    >>> def values(x, out):
    ...     out[0] = 1.0 - x @ x
    >>> def normals(x, out):
    ...     out[0] = -2.0 * x
    >>> res = minimize_slsqp(lambda x: -float(x[0] + x[1]), lambda x: -np.ones(2), values, normals,
    ...                      np.array([0.1, 0.0]), meq=0, m=1, ftol=1e-12)
    >>> bool(np.allclose(res.x, np.sqrt(0.5)))
    True
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = run_slsqp(objective, gradient, values, normals, x0, meq, m, maxiter, ftol)
        if out is not None:
            return out
        return _minimize(objective, gradient, values, normals, x0, meq, m, maxiter, ftol)


def _minimize(objective: Callable[[np.ndarray], float], gradient: Callable[[np.ndarray], np.ndarray],
              values: Callable[[np.ndarray, np.ndarray], None], normals: Callable[[np.ndarray, np.ndarray], None],
              x0: np.ndarray, meq: int, m: int, maxiter: int, ftol: float) -> SlsqpOutcome:
    """``scipy.optimize.minimize(method="SLSQP")`` on the problem of :func:`run_slsqp` (two constraint dicts)."""
    x0 = np.array(x0, dtype=float).reshape(-1)
    n = x0.size

    def val(x: np.ndarray) -> np.ndarray:
        buf = np.zeros(max(1, m))
        values(x, buf)
        return buf[:m]

    def jac(x: np.ndarray) -> np.ndarray:
        buf = np.zeros((max(1, m), n))
        normals(x, buf)
        return buf[:m]

    cons = []
    if meq:
        cons.append({"type": "eq", "fun": lambda x: val(x)[:meq], "jac": lambda x: jac(x)[:meq]})
    if m > meq:
        cons.append({"type": "ineq", "fun": lambda x: val(x)[meq:], "jac": lambda x: jac(x)[meq:]})
    res = minimize(objective, x0, jac=gradient, constraints=cons, method="SLSQP",
                   options={"maxiter": int(maxiter), "ftol": float(ftol)})
    return SlsqpOutcome(np.asarray(res.x, float), int(res.status), int(res.nit))


def _test_problem() -> tuple:
    """A small program with both kinds of constraints and a few iterations (the self-test's)."""

    def values(x: np.ndarray, out: np.ndarray) -> None:
        out[0] = x[0] - x[1] * x[1] - 0.1 * x[2]
        out[1] = 1.0 - x @ x
        out[2] = x[2] + 0.5

    def normals(x: np.ndarray, out: np.ndarray) -> None:
        out[0] = (1.0, -2.0 * x[1], -0.1)
        out[1] = -2.0 * x
        out[2] = (0.0, 0.0, 1.0)

    grad = np.array([-1.0, -2.0, 0.5])
    return (lambda x: float(grad @ x)), (lambda x: grad), values, normals, np.array([0.3, -0.2, 0.4])


def _self_test() -> bool:
    """Whether the driver takes ``minimize``'s iterates on :func:`_test_problem` (bit for bit); once per process.

    A scipy whose wrapper does something this driver does not (another
    scaling, another stopping test) fails it, and every later call goes to
    ``minimize``.
    """
    global _checked, _usable
    _checked = True
    objective, gradient, values, normals, x0 = _test_problem()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mine = run_slsqp(objective, gradient, values, normals, x0, 1, 3, maxiter=100, ftol=1e-12)
        ref = _minimize(objective, gradient, values, normals, x0, 1, 3, 100, 1e-12)
    same = mine is not None and np.array_equal(mine.x, ref.x) and mine.mode == ref.mode
    if not same:
        logger.warning("scipy's SLSQP kernel, driven directly, does not give minimize's point here; using minimize")
        _usable = False
    return same
