"""The feasibility solve of :mod:`tracer.topology.loops` (a configuration with one limit at its bound).

Checked against closed forms: the point found satisfies the limit and the
others exactly; a problem without a root is given up as soon as Gauss-Newton
stalls at its least-squares minimum; a root where the Jacobian is singular
(linear convergence) is still reached.
"""

from __future__ import annotations

import numpy as np

from tracer.mechanisms import PlanarStewart
from tracer.tasks.task import FixedIntermediate
from tracer.topology.loops import _gauss_newton, on_limit


def _counted(fun_jac):
    calls = [0]

    def wrapped(z):
        calls[0] += 1
        return fun_jac(z)

    return wrapped, calls


def test_on_limit_puts_the_limit_at_its_bound_and_holds_the_others():
    form = FixedIntermediate(PlanarStewart(), [0.0])
    for i in range(3):  # the three legs (the mode functions that follow bound the singularity, not met here)
        for side in (0, 1):
            z = on_limit(form, i, side, form.initial_guess())
            assert z is not None
            g = form.evaluate(z).g
            bound = form.hi[i] if side else form.lo[i]
            assert abs(g[i] - bound) <= 1e-9 * (1 + abs(bound))
            assert form.violation(g) <= 1e-9


def test_gauss_newton_gives_up_at_a_least_squares_minimum_that_is_no_root():
    # f = (z0^2 + 1, z1): the least-squares minimum is z = 0 with |f| = 1; 30 iterations were spent before
    fun, calls = _counted(lambda z: (np.array([z[0] ** 2 + 1.0, z[1]]), np.array([[2.0 * z[0], 0.0], [0.0, 1.0]])))
    assert _gauss_newton(fun, np.array([0.7, 0.3]), 30, 1e-10) is None
    assert calls[0] <= 40  # each stalled step's line search has up to 8 trials: two stalled steps, not 30


def test_gauss_newton_still_reaches_a_root_with_a_singular_jacobian():
    # f = z0^2: the Jacobian vanishes at the root, Gauss-Newton halves z each step (|f|^2 falls by 1/16)
    z = _gauss_newton(lambda z: (np.array([z[0] ** 2]), np.array([[2.0 * z[0]]])), np.array([1.0]), 30, 1e-10)
    assert z is not None and z[0] ** 2 <= 1e-10
    assert abs(z[0]) == 2.0 ** -17  # 17 halvings: the first z with z^2 <= 1e-10
