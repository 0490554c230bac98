"""The planar parallel (3-RPR) family: Jacobians, the thesis's planar Stewart as a case, and
fixed-orientation maps of other geometries against an intersection of annuli (tests/oracles/annuli.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tracer
from tracer.base.errors import InvalidInputError, InvalidLimitsError
from tracer.mechanisms import PlanarStewart
from tracer.mechanisms.planar_parallel import PlanarParallel
from oracles.annuli import annuli_area

R2, R3 = math.sqrt(2.0), math.sqrt(3.0)
THESIS = dict(base=[[-1, 0], [1, 0], [2, 0]], platform=[[-1, 0], [-1, 0], [1, 0]], lo=[R2, R2, 1.0], hi=[2.0, 2.0, R3])
#: Two geometries of our own whose fixed-orientation workspaces are single regions without holes.
GEOMETRIES = {
    "kite": dict(base=[[0, 0], [10, 0], [5, 12]], platform=[[-1, 0], [1, 0], [0, 1.5]], lo=[6, 6, 4], hi=[10, 10, 8]),
    "skew": dict(base=[[0, 0], [9, -1], [4, 10]], platform=[[0, 0], [3, 0], [1.5, 2]], lo=[5, 4, 3], hi=[9, 8, 6]),
}


def _fd(f, x, h=1e-6):
    cols = []
    for j in range(x.size):
        e = np.zeros_like(x)
        e[j] = h
        cols.append((f(x + e) - f(x - e)) / (2 * h))
    return np.column_stack(cols)


@pytest.mark.parametrize("name", sorted(GEOMETRIES))
@pytest.mark.parametrize("seed", range(4))
def test_jacobian_matches_finite_differences(name, seed):
    m = PlanarParallel(**GEOMETRIES[name])
    rng = np.random.default_rng(seed)
    u, w = rng.uniform(2.0, 6.0, 2), rng.uniform(-math.pi, math.pi, 1)
    v, dv_du, dv_dw = m.inputs_with_jacobian(u, w)
    assert v == pytest.approx(m.inputs(u, w), abs=1e-14)
    np.testing.assert_allclose(dv_du, _fd(lambda x: m.inputs(x, w), u), atol=1e-8)
    np.testing.assert_allclose(dv_dw, _fd(lambda x: m.inputs(u, x), w), atol=1e-8)
    a_u, a_w = m.inputs_jacobian(u, w)
    np.testing.assert_array_equal(a_u, dv_du)
    np.testing.assert_array_equal(a_w, dv_dw)


def test_thesis_geometry_is_the_builtin_planar_stewart():
    fam = PlanarParallel(**THESIS)
    builtin = PlanarStewart()
    rng = np.random.default_rng(3)
    for _ in range(20):
        u, w = rng.uniform([-1, 0.5], [3, 3]), rng.uniform(-3, 3, 1)
        for a, b in zip(fam.inputs_with_jacobian(u, w), builtin.inputs_with_jacobian(u, w)):
            np.testing.assert_allclose(a, b, atol=1e-13)


def _labels(wmap):
    return sorted((tuple(sorted(p.active.as_dict().items())), p.on_boundary) for p in wmap.points)


def _curve_labels(wmap):
    return sorted((tuple(sorted(c.active.as_dict().items())), c.on_boundary) for c in wmap.curves)


@pytest.mark.parametrize("home", [None, (1.0, 1.2, 0.0)])
def test_thesis_geometry_maps_as_the_builtin(home):
    """Same corners (labels, on/off boundary), same curves, area to 1e-9, with the default and the thesis's home."""
    ref = tracer.map_workspace(PlanarStewart())
    # the family's default mode function (det J) has the same sign on A+B- and on its mirror A-B+ below the
    # base, so the self-check finds and adds the mirror; without it the map is the home component alone
    got = tracer.map_workspace(PlanarParallel(**THESIS, home=home), options=tracer.MapOptions(check_samples=0))
    assert got.boundary_status == ""
    assert _labels(got) == _labels(ref)
    assert _curve_labels(got) == _curve_labels(ref)
    assert got.area() == pytest.approx(ref.area(), abs=1e-9)


@pytest.mark.parametrize("name, phi", [("kite", 0.0), ("kite", 0.25), ("skew", -0.2)])
def test_fixed_orientation_area_is_the_intersection_of_annuli(name, phi):
    """The tracer's A[phi] against shapely annuli (Richardson, ~1e-10): agree to 1e-7 relative."""
    g = GEOMETRIES[name]
    m = PlanarParallel(**g)
    wmap = tracer.map_workspace(tracer.FixedIntermediate(m, [phi]))
    assert wmap.boundary_status == ""
    c, s = math.cos(phi), math.sin(phi)
    rot = np.array([[c, -s], [s, c]])
    centres = np.asarray(g["base"], float) - np.asarray(g["platform"], float) @ rot.T
    exact = annuli_area(centres, g["lo"], g["hi"])
    assert wmap.area() == pytest.approx(exact, rel=1e-7)


def test_home_is_mid_stroke_and_within_limits():
    for g in GEOMETRIES.values():
        m = PlanarParallel(**g)
        u, w = m.home()
        np.testing.assert_allclose(m.inputs(u, w), m.input_limits.mid, atol=1e-9)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(base=[[0, 0], [1, 0]]), "base = .* must hold 3 points"),
        (dict(platform=[[0, 0], [1, 0], [0, float("nan")]]), "NaN"),
        (dict(base=[[0, 0], [0, 0], [5, 12]], platform=[[0, 0], [0, 0], [0, 1.5]]), "legs 1 and 2 have coincident"),
        (dict(platform=[[1, 1], [1, 1], [1, 1]]), "every platform joint at one point"),
        (dict(home=(50.0, 0.0, 0.0)), "outside the limits"),
    ],
)
def test_bad_geometry_is_refused(kwargs, message):
    g = dict(GEOMETRIES["kite"], **kwargs)
    with pytest.raises(InvalidInputError, match=message):
        PlanarParallel(**g)


def test_bad_strokes_are_refused():
    with pytest.raises(InvalidLimitsError, match="l2: min 9 is greater than max 5"):
        PlanarParallel(**dict(GEOMETRIES["kite"], lo=[6, 9, 4], hi=[10, 5, 8]))
