"""The planar serial nR family: Jacobians, the thesis's 3R as a case, a 2R arm against its closed form,
a 3R arm of other links against exact membership sampling, a 4R arm against dense joint sampling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import MultiPoint, Polygon

import tracer
from tracer.base.errors import InvalidInputError, InvalidLimitsError
from tracer.mechanisms import Serial3R
from tracer.mechanisms.planar_serial import PlanarSerial
import oracles.serial3r_exact as ex


def _fd(f, x, h=1e-6):
    return np.column_stack([(f(x + e) - f(x - e)) / (2 * h) for e in np.eye(x.size) * h])


@pytest.mark.parametrize("n", [2, 3, 5])
def test_jacobian_matches_finite_differences(n):
    rng = np.random.default_rng(n)
    arm = PlanarSerial(rng.uniform(0.5, 3.0, n), [-2.0] * n, [2.0] * n)
    v = rng.uniform(-2, 2, n)
    u, du_dv, du_dw = arm.outputs_with_jacobian(v, np.zeros(0))
    np.testing.assert_allclose(u, arm.outputs(v, np.zeros(0)), atol=1e-13)
    np.testing.assert_allclose(du_dv, _fd(lambda x: arm.outputs(x, np.zeros(0)), v), atol=1e-8)
    assert du_dw.shape == (2, 0) and arm.outputs_jacobian(v, np.zeros(0))[0].shape == (2, n)


def _labels(wmap):
    return sorted((tuple(sorted(p.active.as_dict().items())), p.on_boundary) for p in wmap.points)


def test_thesis_3r_maps_as_the_builtin():
    ref = tracer.map_workspace(Serial3R())
    got = tracer.map_workspace(PlanarSerial.from_degrees([4, 2, 1], [[-60, 60]] * 3))
    assert got.boundary_status == ""
    assert _labels(got) == _labels(ref)
    assert len(got.curves) == len(ref.curves)
    assert got.area() == pytest.approx(ref.area(), abs=1e-9)


def test_2r_arm_against_its_closed_form():
    """With ``t2`` in ``[20, 150]`` degrees (never stretched or folded) the map is one-to-one and the area is
    ``L1 L2 (b1 - a1)(cos a2 - cos b2)``: agree to 1e-9 relative."""
    arm = PlanarSerial.from_degrees([3, 2], [[-60, 90], [20, 150]])
    wmap = tracer.map_workspace(arm)
    assert wmap.boundary_status == ""
    exact = 3 * 2 * math.radians(150) * (math.cos(math.radians(20)) - math.cos(math.radians(150)))
    assert wmap.area() == pytest.approx(exact, rel=1e-9)


def test_3r_arm_of_other_links_against_exact_membership_sampling():
    """Links (2, 2, 1.5): shifted-grid sampling with exact membership (oracles.serial3r_exact); within 4 sigma.
    Measured: tracer 36.138880 against 36.1432 +- 0.0031 (6 replicates of 250 x 250)."""
    links, lim = [2.0, 2.0, 1.5], [[-30, 120], [-90, 30], [-45, 90]]
    wmap = tracer.map_workspace(PlanarSerial.from_degrees(links, lim))
    assert wmap.boundary_status == ""
    rad = np.radians(lim)
    area, se = ex.sample_area(rad[:, 0], rad[:, 1], links, n=200, reps=4, n_t1=128)
    assert abs(wmap.area() - area) < 4 * se + 1e-9
    assert se < 0.05


def test_4r_arm_contains_dense_joint_samples():
    """Every image of a 20^4 joint grid lies in the traced region within the chord tolerance (the region is
    the polygon of the curves' chords: measured largest distance 5.4e-5, tolerance 1e-5 x size = 8e-5), and
    the images' convex hull covers at least 95 % of the region."""
    arm = PlanarSerial.from_degrees([3, 2, 1, 0.5], [[-30, 60], [-60, 60], [-45, 45], [-30, 30]])
    wmap = tracer.map_workspace(arm)
    assert wmap.boundary_status == ""
    region = Polygon(wmap.boundary_polyline())
    grids = np.meshgrid(*[np.linspace(lo, hi, 20) for lo, hi in zip(arm.input_limits.lo, arm.input_limits.hi)])
    phi = np.cumsum(np.stack([g.ravel() for g in grids]), axis=0)
    x, y = arm.links @ np.cos(phi), arm.links @ np.sin(phi)
    grown = region.buffer(1e-4)
    from shapely import contains_xy
    assert bool(np.all(contains_xy(grown, x, y)))
    hull = MultiPoint(np.column_stack([x, y])).convex_hull
    assert hull.intersection(region).area >= 0.95 * wmap.area()
    assert wmap.area() == pytest.approx(region.area, rel=1e-3)


@pytest.mark.parametrize(
    "args, error, message",
    [
        (([1.0], [0.0], [1.0]), InvalidInputError, "at least two positive lengths"),
        (([1.0, -2.0], [0.0, 0.0], [1.0, 1.0]), InvalidInputError, "at least two positive lengths"),
        (([1.0, 2.0], [0.0], [1.0]), InvalidInputError, "2 links need 2 joint limits"),
        (([1.0, 2.0], [0.0, 1.0], [1.0, 0.5]), InvalidLimitsError, "t2: min 1 is greater than max 0.5"),
    ],
)
def test_bad_arms_are_refused(args, error, message):
    with pytest.raises(error, match=message):
        PlanarSerial(*args)
