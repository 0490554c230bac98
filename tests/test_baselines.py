"""The thesis's ray sweep (PLANSTEW) and the sampling baseline, checked against the exact test."""

from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.baselines import boundary_error, sampling_baseline
from benchmarks.baselines.ray_sweep import ray_sweep
from tracer.mechanisms import MODIFIED_LIMITS, STANDARD_LIMITS, PlanarStewart
from oracles.planar_stewart_exact import reachable_points

__all__: list[str] = []

MODE = "A+B-"
BOUNDARY = {"(1 1 1)", "(1 0 1)", "(0 0 0)", "(1 0 0)", "(0 1 0)", "(0 1 1)"}


def _shoelace(p: np.ndarray) -> float:
    x, y = p.T
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


@pytest.fixture(scope="module")
def standard():
    return ray_sweep(*STANDARD_LIMITS)


def test_ray_sweep_standard_corners(standard) -> None:
    r = standard
    assert len(r.corners) == 6
    assert set(r.labels) == BOUNDARY  # A (1 1 1), B (1 0 1), C (0 0 0) and three more
    assert "(1 1 0)" not in r.labels and "(0 0 1)" not in r.labels  # G and H are interior
    # in ray order, counter-clockwise from theta = 0
    assert r.labels == ["(1 0 1)", "(1 1 1)", "(0 1 1)", "(0 1 0)", "(0 0 0)", "(1 0 0)"]
    lo, hi = (np.asarray(t) for t in STANDARD_LIMITS)
    m = PlanarStewart(lo, hi)
    for c in r.corners:
        want = np.where(np.array(c.bits) == 1, hi, lo)
        np.testing.assert_allclose(m.inputs(c.u, c.w), want, atol=1e-10)
        assert c.residual < 1e-10 and c.mode == MODE
    by = {c.label: c for c in r.corners}
    np.testing.assert_allclose(by["(1 1 1)"].u, [1.0, math.sqrt(3.0)], atol=1e-9)  # A
    np.testing.assert_allclose(by["(0 0 0)"].u, [1.0, 1.0], atol=1e-9)


def test_ray_sweep_standard_boundary(standard) -> None:
    r = standard
    np.testing.assert_allclose(r.u0, [0.99996, 1.374791], atol=1e-4)
    assert len(r.boundary) == 72 and r.success.all() and set(r.modes) == {MODE}
    np.testing.assert_allclose(r.thetas[:2], [0.0, math.radians(5.0)])
    lo, hi = (np.asarray(t) for t in STANDARD_LIMITS)
    m = PlanarStewart(lo, hi)
    v = np.array([m.inputs(u, w) for u, w in zip(r.boundary, r.boundary_w)])
    assert np.all(v >= lo - 1e-6) and np.all(v <= hi + 1e-6)
    assert np.all(np.sum(r.ids != 2, axis=1) >= 1)  # every boundary point has an active limit
    # each boundary point is on the ray and on the exact boundary: inside just before, outside just after
    rel = r.boundary - r.u0
    s = np.stack([np.cos(r.thetas), np.sin(r.thetas)], axis=1)
    np.testing.assert_allclose(rel[:, 0] * s[:, 1] - rel[:, 1] * s[:, 0], 0.0, atol=1e-12)
    assert reachable_points(*(r.boundary - 1e-7 * s).T, lo, hi, MODE).all()
    assert not reachable_points(*(r.boundary + 1e-7 * s).T, lo, hi, MODE).any()
    # and it is the farthest point of the component along its ray (the set is star-shaped from u0)
    t = np.linspace(1e-6, 3.0, 600)
    beyond = r.boundary[:, None, :] + t[None, :, None] * s[:, None, :]
    assert not reachable_points(beyond[..., 0], beyond[..., 1], lo, hi, MODE).any()
    assert len(r.polygon) == 72 + 6


def test_ray_sweep_standard_accuracy(standard) -> None:
    err = boundary_error(standard.polygon, *STANDARD_LIMITS, mode=MODE, per_segment=10, n_scan=101)
    assert 1e-4 < err < 3e-3  # chord error of 5-degree rays (measured 2.1e-3)
    without_corners = boundary_error(standard.boundary, *STANDARD_LIMITS, mode=MODE, per_segment=10, n_scan=101)
    assert without_corners > 5 * err  # Fig. A.5: rays alone cut the corners
    assert abs(_shoelace(standard.polygon) - 0.558093) < 1e-3  # exact area by sample_area(n=1000)


def test_ray_sweep_modified() -> None:
    r = ray_sweep(*MODIFIED_LIMITS)
    np.testing.assert_allclose(r.u0, [0.95169, 1.69061], atol=1e-4)
    assert sorted(r.labels) == sorted(BOUNDARY - {"(1 0 1)"})  # B (1 0 1) is interior here
    assert any(tuple(i) == (1, 2, 2) for i in r.ids)  # rays end on the fold A'C' [1 - -]
    assert r.success.all() and set(r.modes) == {MODE}


def test_sampling_baseline() -> None:
    lo, hi = STANDARD_LIMITS
    r = sampling_baseline(lo, hi, n=20_000, sectors=72, seed=0)
    again = sampling_baseline(lo, hi, n=20_000, sectors=72, seed=0)
    np.testing.assert_array_equal(r.points, again.points)
    np.testing.assert_allclose(r.center, [0.99996, 1.374791], atol=1e-4)
    assert r.acceptance == 1.0 and len(r.boundary) == 72
    assert reachable_points(*r.points[:2000].T, lo, hi, MODE).all()
    # the sector hull lies inside and underestimates the area
    assert _shoelace(r.boundary) < 0.558093
    assert boundary_error(r.boundary, lo, hi, mode=MODE, per_segment=5) > 0.01
