"""Analytic second derivatives of the built-in mechanisms, for the fold systems.

Independent check: central differences (step 1e-6) of the mechanisms' analytic
Jacobians, which the Hessians do not reuse; tolerance 1e-6 absolute (the
difference quotient's error is ~1e-10 times the third derivatives, its
rounding ~1e-10 / 1e-6).  A mechanism without second derivatives still maps,
by finite differences, to the same area.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import tracer
from tracer.base.active import ActiveSet
from tracer.base.mechanism import ParallelMechanism, SerialMechanism
from tracer.core.curves import FoldSystem
from tracer.mechanisms import PlanarStewart, Serial3R, Stewart63
from tracer.tasks.dedup import Deduplicated
from tracer.tasks.slices import vertical_plane
from tracer.tasks.task import Accessible, FixedIntermediate

EPS = 1e-6


def _fd_hessian(gradient, q: np.ndarray) -> np.ndarray:
    return np.array([(gradient(q + EPS * e) - gradient(q - EPS * e)) / (2 * EPS) for e in np.eye(q.size)])


@pytest.mark.parametrize("mech", [PlanarStewart(), Stewart63(), Stewart63(frame=0.7, mechanical=True, branch=2.0)],
                         ids=["planar", "6-3", "6-3-mechanical-branch"])
def test_parallel_hessians_match_differences(mech):
    rng = np.random.default_rng(1)
    nu = mech.n_outputs
    u0, w0 = mech.home()
    for _ in range(5):
        q = np.concatenate([u0, w0]) + rng.normal(0.0, 0.3, nu + mech.n_intermediates)
        weights = rng.normal(size=mech.n_inputs)
        grad = lambda x: weights @ np.hstack(mech.inputs_jacobian(x[:nu], x[nu:]))  # noqa: E731
        assert np.max(np.abs(mech.inputs_hessian(q[:nu], q[nu:], weights) - _fd_hessian(grad, q))) <= 1e-6
        if mech.constraint_names:
            cw = rng.normal(size=len(mech.constraint_names))
            cgrad = lambda x: cw @ np.hstack(mech.constraints(x[:nu], x[nu:])[1:])  # noqa: E731
            assert np.max(np.abs(mech.constraints_hessian(q[:nu], q[nu:], cw) - _fd_hessian(cgrad, q))) <= 1e-6
    assert mech.has_second_derivatives()


def test_serial_hessian_matches_differences():
    arm = Serial3R()
    rng = np.random.default_rng(2)
    for _ in range(5):
        v = rng.uniform(-1.0, 1.0, 3)
        weights = rng.normal(size=2)
        grad = lambda x: weights @ arm.outputs_jacobian(x, np.zeros(0))[0]  # noqa: E731
        assert np.max(np.abs(arm.outputs_hessian(v, np.zeros(0), weights) - _fd_hessian(grad, v))) <= 1e-6


def _fold_jacobians(form, active: ActiveSet, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The fold system's Jacobian with the analytic Hessian, and with finite differences."""
    analytic = FoldSystem(form, active)
    differenced = FoldSystem(form, active)
    differenced._analytic = False
    x = analytic.lift(z, None)
    ev = form.evaluate(z)
    return analytic.equations(ev, x)[1], differenced.equations(ev, x)[1]


@pytest.mark.parametrize("case", ["planar", "serial", "6-3 plane", "6-3 fixed plane", "6-3 deduplicated plane"])
def test_fold_jacobian_analytic_equals_differences(case):
    if case == "planar":
        form, active = Accessible(PlanarStewart()), ActiveSet.of({2: 1})
    elif case == "serial":
        form, active = Accessible(Serial3R()), ActiveSet.of({0: 0})
    elif case == "6-3 plane":
        form, active = vertical_plane(Accessible(Stewart63()), math.radians(20.0)), ActiveSet.of({0: 1, 1: 1, 2: 1})
    elif case == "6-3 fixed plane":
        form, active = vertical_plane(FixedIntermediate(Stewart63(), [0.0, 0.0], [0, 2]), 0.3), ActiveSet.of({0: 1})
    else:
        form, active = Deduplicated(vertical_plane(Accessible(Stewart63()), 0.0)), ActiveSet.of({0: 1, 1: 1})
    assert form.weighted_hessian(form.initial_guess(), np.ones(form.k), np.ones(form.p), np.ones(form.m)) is not None
    rng = np.random.default_rng(3)
    z = form.initial_guess() + rng.normal(0.0, 0.05, form.N)
    with_hessian, with_differences = _fold_jacobians(form, active, z)
    # forward differences of step 1e-7 (1 + |z|): error ~1e-6 relative to the second derivatives
    scale = 1.0 + float(np.max(np.abs(with_hessian)))
    assert np.max(np.abs(with_hessian - with_differences)) <= 2e-5 * scale


class _NoHessianArm(Serial3R):
    """The serial arm as a user's mechanism that gives only values and Jacobians."""

    outputs_hessian = SerialMechanism.outputs_hessian


class _NoHessianPlatform(PlanarStewart):
    inputs_hessian = ParallelMechanism.inputs_hessian


@pytest.mark.parametrize("plain, full", [(_NoHessianArm, Serial3R), (_NoHessianPlatform, PlanarStewart)])
def test_values_and_jacobians_only_still_map(plain, full):
    """Finite-difference Hessians (the fallback) and analytic ones give the same map (area to 1e-8 relative)."""
    assert not plain().has_second_derivatives() and full().has_second_derivatives()
    a, b = tracer.map_workspace(plain()), tracer.map_workspace(full())
    assert a.boundary_status == b.boundary_status == ""
    assert len(a.points) == len(b.points) and len(a.boundary) == len(b.boundary)
    assert a.area() == pytest.approx(b.area(), rel=1e-8)


def _general_3rpr():
    from tracer.mechanisms.planar_parallel import PlanarParallel
    return PlanarParallel([[0, 0], [10, 0], [4, 8]], [[-2, 0], [2, 0.5], [0, 2]], [4.0, 4.0, 4.0], [9.0, 9.0, 9.0])


def _hexapod():
    from tracer.mechanisms.gough_stewart import GoughStewart, circular_layout
    return GoughStewart(circular_layout(10, [-12, 12, 108, 132, 228, 252]),
                        circular_layout(5, [-48, 48, 72, 168, 192, 288]), [8.0] * 6, [15.0] * 6)


@pytest.mark.parametrize("make", [_general_3rpr, _hexapod], ids=["3-rpr", "6-6"])
def test_general_mechanisms_hessians_match_differences(make):
    # each leg's Hessian (inputs_hessians) and the weighted sum (inputs_hessian) against differences of the Jacobian
    mech = make()
    rng = np.random.default_rng(4)
    nu = mech.n_outputs
    u0, w0 = mech.home()
    for _ in range(5):
        q = np.concatenate([u0, w0]) + rng.normal(0.0, 0.3, nu + mech.n_intermediates)
        each = mech.inputs_hessians(q[:nu], q[nu:])
        for i in range(mech.n_inputs):
            fd = _fd_hessian(lambda x: np.hstack(mech.inputs_jacobian(x[:nu], x[nu:]))[i], q)
            np.testing.assert_allclose(each[i], fd, atol=1e-6)
        wts = rng.normal(size=mech.n_inputs)
        np.testing.assert_allclose(mech.inputs_hessian(q[:nu], q[nu:], wts), np.tensordot(wts, each, axes=1), atol=1e-12)


@pytest.mark.parametrize("make", [_general_3rpr, _hexapod], ids=["3-rpr", "6-6"])
def test_default_mode_function_gradient_is_analytic_and_right(make):
    # det J / prod |J_i|: its analytic gradient (from the Hessians, through the adjugate) against central
    # differences of its value, also next to a singular configuration
    mech = make()
    rng = np.random.default_rng(5)
    nu = mech.n_outputs
    u0, w0 = mech.home()
    value = lambda x: float(ParallelMechanism._hadamard(mech, x[:nu], x[nu:]))  # noqa: E731
    for k in range(6):
        q = np.concatenate([u0, w0]) + rng.normal(0.0, 0.3 if k < 5 else 0.0, nu + mech.n_intermediates)
        m, dm_du, dm_dw = mech.mode_functions(q[:nu], q[nu:])
        assert m[0] == pytest.approx(value(q), abs=1e-14)
        fd = np.array([(value(q + EPS * e) - value(q - EPS * e)) / (2 * EPS) for e in np.eye(q.size)])
        np.testing.assert_allclose(np.concatenate([dm_du[0], dm_dw[0]]), fd, atol=1e-7)
    # the adjugate is exact where J is singular: a rank-deficient Jacobian gives a finite, nonzero gradient
    from tracer.base.mechanism import _adjugate
    a = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 5.0]])
    b = a + 1e-9 * np.eye(3)
    np.testing.assert_allclose(_adjugate(a), np.linalg.det(b) * np.linalg.inv(b), atol=1e-5)
    assert np.abs(_adjugate(a)).max() > 1.0
