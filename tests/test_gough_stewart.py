"""The Gough-Stewart (6-6) family: Jacobians, the thesis's 6-3 as a case, fixed-orientation maps of
other geometries against an intersection of spherical shells by exact slices (tests/oracles/annuli.py),
and passive-joint limits checked against closed-form cones and by sampling poses."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import tracer
from tracer.base.errors import InvalidInputError
from tracer.maps.spatial import map_spatial
from tracer.mechanisms import Stewart63, load_mechanism
from tracer.mechanisms.gough_stewart import GoughStewart, circular_layout, rotation_and_derivatives
from tracer.tasks.slices import horizontal_slice
from oracles.annuli import annuli_area, annuli_region, shell_slice, shell_slice_area, shell_z_support

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: Two geometries of our own (not the thesis's): a classic hexapod and a wide base with a small platform.
GEOMETRIES = {
    "hexapod": dict(base=circular_layout(10.0, [-10, 10, 110, 130, 230, 250]),
                    platform=circular_layout(5.0, [-50, 50, 70, 170, 190, 290]), lo=[10.0] * 6, hi=[16.0] * 6),
    "wide": dict(base=circular_layout(12.0, [-15, 15, 105, 135, 225, 255]),
                 platform=circular_layout(4.0, [-40, 40, 80, 160, 200, 280]), lo=[11.0] * 6, hi=[17.0] * 6),
}


def _fd(f, x, h=1e-6):
    return np.column_stack([(f(x + e) - f(x - e)) / (2 * h) for e in np.eye(x.size) * h])


def _centres(g, w):
    return np.asarray(g["base"], float) - np.asarray(g["platform"], float) @ rotation_and_derivatives(w)[0].T


@pytest.mark.parametrize("seed", range(4))
def test_jacobians_match_finite_differences(seed):
    g = GEOMETRIES["hexapod"]
    m = GoughStewart(**g, base_max_deg=[35, 40, 35, 40, 35, 40], platform_max_deg=38,
                     platform_axes=[0.1, 0.0, -1.0], base_axes=[[0.0, 0.1, 1.0]] * 6)
    rng = np.random.default_rng(seed)
    u, w = np.array([0.0, 0.0, 11.0]) + rng.uniform(-1, 1, 3), rng.uniform(-0.3, 0.3, 3)
    v, dv_du, dv_dw = m.inputs_with_jacobian(u, w)
    np.testing.assert_allclose(v, m.inputs(u, w), atol=1e-13)
    np.testing.assert_allclose(dv_du, _fd(lambda x: m.inputs(x, w), u), atol=1e-8)
    np.testing.assert_allclose(dv_dw, _fd(lambda x: m.inputs(u, x), w), atol=1e-8)
    c, dc_du, dc_dw = m.constraints(u, w)
    assert c.shape == (12,) and len(m.constraint_names) == 12
    np.testing.assert_allclose(dc_du, _fd(lambda x: m.constraints(x, w)[0], u), atol=1e-8)
    np.testing.assert_allclose(dc_dw, _fd(lambda x: m.constraints(u, x)[0], w), atol=1e-8)
    tb, tp = m.joint_angles_deg(u, w)
    np.testing.assert_allclose(c, np.cos(np.radians(np.concatenate([tb, tp]))), atol=1e-12)


def _thesis_family() -> GoughStewart:
    s = Stewart63()
    return GoughStewart(s.base, s.platform[[0, 0, 1, 1, 2, 2]], lo=[8.0] * 6, hi=[15.0] * 6, home=[0, 0, 10, 0, 0, 0])


def test_thesis_6_3_kinematics_are_the_builtin():
    fam, builtin = _thesis_family(), Stewart63()
    rng = np.random.default_rng(5)
    for _ in range(20):
        u, w = np.array([0.0, 0.0, 10.0]) + rng.uniform(-3, 3, 3), rng.uniform(-1, 1, 3)
        for a, b in zip(fam.inputs_with_jacobian(u, w), builtin.inputs_with_jacobian(u, w)):
            np.testing.assert_allclose(a, b, atol=1e-12)


@pytest.mark.slow
def test_thesis_6_3_volume_at_level_orientation_is_the_builtin():
    """examples/stewart_6_3.toml gives the built-in's volume to 1e-8 (here the same 2-node quadrature on both,
    to keep the test short; the default 6-node volumes agree too: 317.87207989513 both, 1.7e-13 apart)."""
    kw = dict(gauss_nodes=2, slice_tolerance=1e-3)
    fam = load_mechanism(EXAMPLES / "stewart_6_3.toml")
    assert isinstance(fam, GoughStewart)
    ref = map_spatial(tracer.FixedIntermediate(Stewart63(), [0.0, 0.0, 0.0]), **kw)
    got = map_spatial(tracer.FixedIntermediate(fam, [0.0, 0.0, 0.0]), **kw)
    # 1e-8: the two kinematics agree to rounding, and the Hermite step control turns rounding into other steps
    assert got.volume == pytest.approx(ref.volume, rel=1e-8)
    assert (len(got.points), len(got.lines)) == (len(ref.points), len(ref.lines))
    assert (got.z_min, got.z_max) == pytest.approx((ref.z_min, ref.z_max), abs=1e-9)


@pytest.mark.parametrize("name, w", [("hexapod", (0.0, 0.0, 0.0)), ("wide", (0.0, 0.0, 0.0))])
def test_fixed_orientation_slices_are_intersections_of_shells(name, w):
    """Every slice the volume integrates, and the z range, against the shells: slices to 1e-6 relative
    (or 1e-6 absolute for the slivers at the ends of the z range), z to 1e-4."""
    g = GEOMETRIES[name]
    sm = map_spatial(tracer.FixedIntermediate(GoughStewart(**g), list(w)), gauss_nodes=2, slice_tolerance=1e-3)
    c = _centres(g, w)
    z0, z1 = shell_z_support(c, g["lo"], g["hi"], scan=30, quad_segs=512, iterations=30)
    assert (sm.z_min, sm.z_max) == pytest.approx((z0, z1), abs=1e-4)
    assert len(sm.slices) >= 6
    for z, area in sm.slices:
        assert area == pytest.approx(shell_slice_area(c, g["lo"], g["hi"], z), rel=1e-6, abs=1e-6), z


@pytest.mark.slow
def test_passive_joint_limits_shrink_a_slice_by_the_measured_amount():
    """At a level platform the cone ``angle(leg, z) <= theta`` cuts a horizontal slice in a disc of radius
    ``h tan(theta)`` about each shell centre: the limited slice is exact with shapely, and sampled poses agree."""
    g, z = GEOMETRIES["hexapod"], 12.5
    free = GoughStewart(**g)
    limited = GoughStewart(**g, base_max_deg=38.0, platform_max_deg=40.0)
    a_free = tracer.map_workspace(horizontal_slice(tracer.FixedIntermediate(free, [0, 0, 0]), z)).area()
    wmap = tracer.map_workspace(horizontal_slice(tracer.FixedIntermediate(limited, [0, 0, 0]), z))
    assert wmap.boundary_status == ""
    a_lim = wmap.area()
    # exact: annuli of the legs, then discs of the cones (the platform cone at 40 deg is the same cone, wider)
    c = _centres(g, (0, 0, 0))
    cxy, lo, hi = shell_slice(c, g["lo"], g["hi"], z)
    radius = (z - c[:, 2]) * math.tan(math.radians(38.0))

    def exact(q):
        region = annuli_region(cxy, lo, hi, q)
        for (x, y), r in zip(cxy, radius):
            region = region.intersection(annuli_region(np.array([[x, y]]), [0.0], [r], q))
        return region.area

    ref = (4 * exact(1024) - exact(512)) / 3
    assert a_free == pytest.approx(annuli_area(cxy, lo, hi), rel=1e-6)
    assert a_lim == pytest.approx(ref, rel=1e-6)
    assert 0.1 < 1 - a_lim / a_free < 0.2  # measured: 32.0211 -> 27.5884, 13.8 % smaller
    # sampled poses: legs within the strokes and both joint angles within their limits
    rng = np.random.default_rng(0)
    n, half = 200_000, 8.0
    pts = np.column_stack([rng.uniform(-half, half, n), rng.uniform(-half, half, n), np.full(n, z)])
    legs = pts[:, None, :] + np.asarray(g["platform"])[None] - np.asarray(g["base"])[None]
    length = np.linalg.norm(legs, axis=2)
    cos_t = legs[..., 2] / length
    ok = np.all((length >= 10.0) & (length <= 16.0), axis=1)
    ok_lim = ok & np.all(cos_t >= math.cos(math.radians(38.0)), axis=1)
    box = (2 * half) ** 2
    for frac, area in ((ok.mean(), a_free), (ok_lim.mean(), a_lim)):
        sigma = box * math.sqrt(frac * (1 - frac) / n)
        assert abs(box * frac - area) < 4 * sigma


def test_home_is_mid_stroke():
    for g in GEOMETRIES.values():
        m = GoughStewart(**g)
        u, w = m.home()
        np.testing.assert_allclose(m.inputs(u, w), m.input_limits.mid, atol=1e-9)
        assert u[2] > 0


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(base=[[0, 0, 0]] * 5), "base = .* must hold 6 points"),
        (dict(platform=circular_layout(5.0, [0, 0, 120, 120, 240, 240]), base=circular_layout(10.0, [0, 0, 120, 130, 230, 250])),
         "legs 1 and 2 have coincident"),
        (dict(platform=[[float(i), 0.0, 0.0] for i in range(6)]), "on one line"),
        (dict(base_max_deg=0.0), "base_max_deg"),
        (dict(platform_max_deg=[30, 30]), "platform_max_deg"),
        (dict(base_axes=[0.0, 0.0, 0.0]), "zero axis"),
        (dict(home=[0, 0, 50, 0, 0, 0]), "outside the strokes"),
    ],
)
def test_bad_geometry_is_refused(kwargs, message):
    with pytest.raises(InvalidInputError, match=message):
        GoughStewart(**dict(GEOMETRIES["hexapod"], **kwargs))
