"""Mechanism kinematics: analytic Jacobians, closed forms and the thesis's figures."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.optimize import fsolve

from tracer.base.errors import InvalidInputError, InvalidLimitsError
from tracer.base.mechanism import ParallelMechanism
from tracer.mechanisms import REGISTRY, PlanarStewart, Serial3R, Stewart63, get_mechanism

__all__: list[str] = []

ZERO = np.zeros(0)
LEVEL = np.zeros(3)
H = 1e-6


def _fd(f, x: np.ndarray) -> np.ndarray:
    """Central finite-difference Jacobian of ``f`` at ``x``."""
    cols = []
    for j in range(x.size):
        e = np.zeros_like(x)
        e[j] = H
        cols.append((f(x + e) - f(x - e)) / (2 * H))
    return np.column_stack(cols) if cols else np.zeros((f(x).size, 0))


def _close(analytic: np.ndarray, numeric: np.ndarray) -> None:
    scale = max(1.0, float(np.max(np.abs(analytic), initial=0.0)))
    np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-6 * scale)


def _check_parallel(m: ParallelMechanism, u: np.ndarray, w: np.ndarray) -> None:
    dv_du, dv_dw = m.inputs_jacobian(u, w)
    assert dv_du.shape == (m.n_inputs, m.n_outputs) and dv_dw.shape == (m.n_inputs, m.n_intermediates)
    _close(dv_du, _fd(lambda x: m.inputs(x, w), u))
    _close(dv_dw, _fd(lambda x: m.inputs(u, x), w))


def _check_serial(m: Serial3R, v: np.ndarray) -> None:
    du_dv, du_dw = m.outputs_jacobian(v, ZERO)
    assert du_dv.shape == (2, 3) and du_dw.shape == (2, 0)
    _close(du_dv, _fd(lambda x: m.outputs(x, ZERO), v))


# --- Jacobians at seeded random configurations -------------------------------------------

@pytest.mark.parametrize("seed", range(10))
def test_planar_stewart_jacobian(seed: int) -> None:
    rng = np.random.default_rng(seed)
    u = rng.uniform([-1.0, 1.5], [3.0, 3.0])  # y >= 1.5 keeps every leg non-zero
    _check_parallel(PlanarStewart(), u, rng.uniform(-np.pi, np.pi, 1))


@pytest.mark.parametrize("seed", range(10))
def test_serial3r_jacobian(seed: int) -> None:
    rng = np.random.default_rng(seed)
    links = tuple(rng.uniform(0.5, 5.0, 3))
    _check_serial(Serial3R(links=links), rng.uniform(-np.pi, np.pi, 3))


@pytest.mark.parametrize("seed", range(10))
def test_stewart63_jacobian(seed: int) -> None:
    rng = np.random.default_rng(seed)
    u = rng.uniform([-5.0, -5.0, 6.0], [5.0, 5.0, 14.0])  # z > r keeps every leg non-zero
    _check_parallel(Stewart63(), u, rng.uniform(-np.pi, np.pi, 3))


_angle = st.floats(-math.pi, math.pi, allow_nan=False)


@settings(max_examples=50)
@given(st.tuples(_angle, _angle, _angle))
def test_serial3r_jacobian_property(t: tuple[float, float, float]) -> None:
    _check_serial(Serial3R(), np.array(t))


@given(
    st.tuples(st.floats(-6, 6), st.floats(-6, 6), st.floats(6, 14)),
    st.tuples(_angle, _angle, _angle),
)
def test_stewart63_jacobian_property(u: tuple[float, ...], w: tuple[float, ...]) -> None:
    _check_parallel(Stewart63(), np.array(u), np.array(w))


@given(st.tuples(st.floats(-1, 3), st.floats(1.5, 3)), _angle)
def test_planar_stewart_jacobian_property(u: tuple[float, float], phi: float) -> None:
    _check_parallel(PlanarStewart(), np.array(u), np.array([phi]))


# --- serial arm closed forms (section 2.5) -------------------------------------------------

def test_serial3r_closed_forms() -> None:
    arm = Serial3R()
    third = math.pi / 3
    np.testing.assert_allclose(arm.outputs(np.full(3, third), ZERO), [0.0, 3 * math.sqrt(3)], atol=1e-12)
    np.testing.assert_allclose(arm.outputs(np.array([third, 0, 0]), ZERO), [3.5, 6.0622], atol=5e-5)
    assert np.linalg.norm(arm.outputs(np.zeros(3), ZERO)) == pytest.approx(7.0)
    # point A's radius is the inner arc 5.1962 (eq. 2.16 at the maxima)
    assert np.linalg.norm(arm.outputs(np.full(3, third), ZERO)) == pytest.approx(5.1962, abs=5e-5)


def test_serial3r_joints_and_description() -> None:
    arm = Serial3R()
    v = np.array([0.3, -0.7, 1.1])
    pts = arm.joints(v)
    assert list(pts) == ["J1", "J2", "J3", "P"]
    np.testing.assert_allclose(pts["P"], arm.outputs(v, ZERO))
    steps = np.diff(np.array(list(pts.values())), axis=0)
    np.testing.assert_allclose(np.linalg.norm(steps, axis=1), [4.0, 2.0, 1.0])
    assert arm.describe()["links"] == [4.0, 2.0, 1.0]
    assert arm.intermediate_names == () and arm.n_intermediates == 0
    v0, w0 = arm.home()
    assert v0.tolist() == [0.0, 0.0, 0.0] and w0.shape == (0,)


# --- 6-3 platform figures (chapters 3-4) -----------------------------------------------------

def test_stewart63_axis_range_level() -> None:
    m = Stewart63()
    # on the axis with a level platform all six legs are equal: l^2 = 57 + z^2
    np.testing.assert_allclose(m.inputs(np.array([0, 0, 2.646]), LEVEL), 8.0, atol=2e-3)
    np.testing.assert_allclose(m.inputs(np.array([0, 0, 12.961]), LEVEL), 15.0, atol=2e-3)
    np.testing.assert_allclose(m.inputs(np.array([0, 0, math.sqrt(7)]), LEVEL), 8.0, atol=1e-12)
    np.testing.assert_allclose(m.inputs(np.array([0, 0, math.sqrt(168)]), LEVEL), 15.0, atol=1e-12)


def test_stewart63_point_b_fixed_orientation() -> None:
    m = Stewart63()
    legs = m.inputs(np.array([6.197, 0.0, 6.613]), LEVEL)
    np.testing.assert_allclose(legs, [8.0, 15.0, 11.331, 11.331, 15.0, 8.0], atol=1e-3)
    # exact B (0 1 - - 1 0): l1 = 8, l2 = 15 in the plane y = 0
    x, z = fsolve(lambda q: m.inputs(np.array([q[0], 0, q[1]]), LEVEL)[:2] - [8, 15], [6.2, 6.6])
    assert (x, z) == pytest.approx((6.197, 6.613), abs=1e-3)
    assert m.inputs(np.array([x, 0, z]), LEVEL)[2] == pytest.approx(11.331, abs=1e-3)


def test_stewart63_point_a_free_orientation() -> None:
    m = Stewart63()
    # A (- 0 0 0 0 -): on the axis, alpha = gamma = 0, legs 2..5 at their minimum
    z, beta = fsolve(lambda q: m.inputs(np.array([0, 0, q[0]]), np.array([0, q[1], 0]))[1:3] - 8, [2.4, -0.95])
    assert z == pytest.approx(2.369, abs=1e-3)
    assert math.degrees(beta) == pytest.approx(-54.3, abs=0.05)
    legs = m.inputs(np.array([0, 0, z]), np.array([0, beta, 0]))
    np.testing.assert_allclose(legs, [9.759, 8, 8, 8, 8, 9.759], atol=1e-3)


def _plane_point(m: Stewart63, legs: list[float], guess: list[float]) -> np.ndarray:
    """(x, z, beta) in the plane y = 0 with alpha = gamma = 0 and legs 1..3 given."""
    f = lambda q: m.inputs(np.array([q[0], 0, q[1]]), np.array([0, q[2], 0]))[:3] - legs  # noqa: E731
    q = fsolve(f, guess, xtol=1e-13)
    assert np.max(np.abs(f(q))) < 1e-9
    return q


def test_stewart63_tilted_bifurcation_points() -> None:
    m = Stewart63()
    # E (1 1 1 1 1 1), flipped: beta = -118 deg
    assert math.degrees(_plane_point(m, [15, 15, 15], [4, 10, -2.0])[2]) == pytest.approx(-118, abs=0.1)
    # D (0 1 1 1 1 0): beta = -82.36 deg
    assert math.degrees(_plane_point(m, [8, 15, 15], [8.7, 3.7, -1.4])[2]) == pytest.approx(-82.36, abs=0.01)
    # G (0 1 1 1 1 0): exact beta = 31.77 deg; the thesis prints 31.9 (penalty-method value)
    assert math.degrees(_plane_point(m, [8, 15, 15], [6.6, 8.1, 0.55])[2]) == pytest.approx(31.766, abs=1e-3)
    # B (0 0 0 0 0 0): exact beta = -37.50 deg at (0.5965, 0, 0.8884); the thesis prints -42.4
    x, z, beta = _plane_point(m, [8, 8, 8], [0.6, 0.9, -0.65])
    assert (x, z, math.degrees(beta)) == pytest.approx((0.5965, 0.8884, -37.50), abs=1e-3)


def test_stewart63_gamma_30_axis_range() -> None:
    m = Stewart63()
    w = np.array([0.0, 0.0, math.radians(-30.0)])
    assert m.inputs(np.array([0, 0, 6.535]), w).min() == pytest.approx(8.0, abs=1e-3)
    assert m.inputs(np.array([0, 0, 10.82]), w).max() == pytest.approx(15.0, abs=2e-3)


def test_stewart63_rotation_convention() -> None:
    m = Stewart63()
    a, b, g = 0.3, -0.4, 0.7
    w = np.array([a, b, g])
    # eq. (3.4) for T1, written out
    r = 10 / math.sqrt(3)
    g60 = g + math.pi / 3
    t1 = r * np.array([
        math.sin(a) * math.sin(b) * math.sin(g60) + math.cos(b) * math.cos(g60),
        math.cos(a) * math.sin(g60),
        math.sin(a) * math.cos(b) * math.sin(g60) - math.sin(b) * math.cos(g60),
    ])
    u = np.array([0.5, -0.2, 9.0])
    np.testing.assert_allclose(m.joints(u, w)["T1"], u + t1, atol=1e-12)
    np.testing.assert_allclose(m.normal(w), [math.sin(b) * math.cos(a), -math.sin(a), math.cos(a) * math.cos(b)])


def test_stewart63_joints_home_mode() -> None:
    m = Stewart63()
    u, w = m.home()
    assert u.tolist() == [0.0, 0.0, 10.0] and w.tolist() == [0.0, 0.0, 0.0]
    v = m.inputs(u, w)
    assert np.all((v >= 8) & (v <= 15))
    assert m.mode(u, v, w) == "up"
    assert m.mode(u, v, np.array([0, math.radians(-118), 0])) == "flipped"
    assert m.mode(-u, v, w) == "below"
    pts = m.joints(u, np.array([0.1, 0.2, 0.3]))
    legs = [np.linalg.norm(pts[f"T{k}"] - pts[f"B{i}"]) for i, k in zip(range(1, 7), (1, 1, 2, 2, 3, 3))]
    np.testing.assert_allclose(legs, m.inputs(u, np.array([0.1, 0.2, 0.3])))
    tops = np.array([pts[f"T{k}"] for k in (1, 2, 3)])
    np.testing.assert_allclose(np.linalg.norm(tops - np.roll(tops, 1, axis=0), axis=1), 10.0)
    np.testing.assert_allclose(tops.mean(axis=0), u, atol=1e-12)
    # custom limits that exclude z = 10: home falls back to mid-range legs
    m2 = Stewart63(lo=[8.0] * 6, hi=[9.0] * 6)
    u2, w2 = m2.home()
    np.testing.assert_allclose(m2.inputs(u2, w2), 8.5)


# --- limits and registry -------------------------------------------------------------------

def test_limits_validation_names_the_coordinate() -> None:
    with pytest.raises(InvalidLimitsError, match="l6"):
        Stewart63(lo=[8.0] * 5 + [16.0], hi=[15.0] * 6)
    with pytest.raises(InvalidLimitsError, match="l2.*positive"):
        Stewart63(lo=[8.0, 0.0, 8, 8, 8, 8], hi=[15.0] * 6)
    with pytest.raises(InvalidLimitsError, match="t2"):
        Serial3R(lo=[0.0, 1.0, 0.0], hi=[1.0, 0.5, 1.0])
    with pytest.raises(InvalidLimitsError, match="l3"):
        PlanarStewart(lo=[1.5, 1.5, 2.0], hi=[2.0, 2.0, 1.0])
    Serial3R(lo=[-1.0, -2.0, -3.0], hi=[0.0, 0.0, 0.0])  # negative angle limits are fine
    with pytest.raises(InvalidInputError, match="links"):
        Serial3R(links=(4.0, -2.0, 1.0))
    with pytest.raises(InvalidInputError, match="dimension b"):
        Stewart63(b=0.0)


def test_registry() -> None:
    assert REGISTRY["serial-3r"] is Serial3R and REGISTRY["stewart-6-3"] is Stewart63
    assert get_mechanism("serial-3r", links=(1.0, 1.0, 1.0)).describe()["links"] == [1.0, 1.0, 1.0]
    m = get_mechanism("stewart-6-3")
    assert m.name == "stewart-6-3" and m.case.value == "i"
    assert m.describe()["geometry"] == {"a": 10.0, "b": 15.0, "d": 1.0}
