"""Fixed-orientation workspaces A[0,0,0] and A[0,0,-30 deg] of the 6-3 Stewart platform.

The tracer's spatial map (``tracer.maps.spatial.map_spatial``) is checked against the
exact, tracer-independent geometry of ``oracles.stewart63_exact``
(spherical shells, exact arc-geometry slice areas, critical-point extremes and
closed-form bifurcation lines) and against the thesis (chapter 4, appendix C).

Exact reference values (computed by ``stewart63_exact``):

* A[0,0,0]: z in [sqrt 7, sqrt 168] = [2.6457513111, 12.9614813968];
  volume 317.877237138 (quad to 1e-8 relative, error estimate 6e-7);
  8 points, 18 lines, 12 surfaces, as in the thesis.
  Point B (0 1 - - 1 0) = (6.196892890, 0, 6.613006264) with l3 = l4 = 11.331372.
* A[0,0,-30]: z in [6.468839406, 10.821591197], volume 48.283245083.
  Exact topology: **8 points, 12 lines, 6 surfaces**, where the thesis reports
  5 points, 9 lines, 6 surfaces (z 6.535 to 10.82, read off its vertical planes):

  - the lowest point is not C' on the axis (z = 6.53524, legs 1, 3, 5 at min)
    but three off-axis points (0 1 0 - - -), (0 - - - 0 1), (- - 0 1 0 -) at
    z = 6.468839, so the thesis's 6.535 is the on-axis C', not the minimum;
  - each thesis point B', D', E' with four legs at bounds, e.g. B' (0 1 0 1 - -),
    is really two points with three legs at bounds, (0 1 0 - - -) at z = 6.468839
    and (- 1 0 1 - -) at z = 6.519900, joined by a short extra line
    [- 1 0 - - -] of length 0.1744 (appendix D's B'' hints at this); hence
    3 + 3 + 1 + 1 = 8 points and 9 + 3 = 12 lines;
  - below z = 6.93051 the slices are not connected: three lobes for
    z < 6.53524, then three lobes plus a central piece up to z = 6.93051
    (where they merge; circle tangency).

  A[0,0,0] has disconnected slices too, in the thin layer
  6.613006 < z < 6.614378: three tiny islands (area ~1e-4 each) next to the
  points B, D, F besides the main piece.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

import oracles.stewart63_exact as ex
import tracer
from tracer.mechanisms.stewart63 import Stewart63

LO, HI = 8.0, 15.0
W0 = [0.0, 0.0, 0.0]
W30 = [0.0, 0.0, math.radians(-30.0)]


@pytest.fixture(scope="module")
def mech():
    return Stewart63()


def _map(w):
    from tracer.maps.spatial import map_spatial
    from tracer.tasks.task import FixedIntermediate

    return map_spatial(FixedIntermediate(Stewart63(), w))


@pytest.fixture(scope="module")
def sm0():
    return _map(W0)


@pytest.fixture(scope="module")
def sm30():
    return _map(W30)


@pytest.fixture(scope="module")
def exact_volume0(mech):
    return ex.volume(mech, W0, LO, HI, tol=1e-10)


@pytest.fixture(scope="module")
def exact_volume30(mech):
    return ex.volume(mech, W30, LO, HI, tol=1e-10)


def _active_pairs(active) -> tuple:
    return tuple(zip(active.indices, active.sides))


def _rotz(deg: float) -> np.ndarray:
    t = math.radians(deg)
    return np.array([[math.cos(t), -math.sin(t), 0.0], [math.sin(t), math.cos(t), 0.0], [0.0, 0.0, 1.0]])


# ---------------------------------------------------------------------------------------------
# the exact reference itself
# ---------------------------------------------------------------------------------------------

def test_shell_centres_reproduce_leg_lengths(mech):
    rng = np.random.default_rng(1)
    for _ in range(5):
        w = rng.uniform(-0.4, 0.4, 3)
        u = rng.uniform([-3, -3, 5], [3, 3, 11])
        assert np.allclose(ex.leg_lengths(mech, w, u), mech.inputs(u, w), rtol=0, atol=1e-12)


def test_single_annulus_area_is_exact(mech):
    """With five legs unconstrained the slice is one annulus: pi (R^2 - r^2)."""
    lo = np.array([8.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    hi = np.array([15.0, 1e3, 1e3, 1e3, 1e3, 1e3])
    z = 5.0
    expect = math.pi * ((225.0 - z * z) - (64.0 - z * z))
    assert ex.slice_area(mech, W0, z, lo, hi) == pytest.approx(expect, rel=1e-13)


def test_slice_area_against_polygons_with_richardson(mech):
    """Arc geometry vs shapely polygons of 2^13 and 2^14 segments per circle, Richardson-extrapolated."""
    import shapely.geometry as shapely  # a hard dependency of the package: a missing shapely fails here
    c = ex.shell_centres(mech, W0)

    def poly_area(z: float, n: int) -> float:
        reg = None
        for i in range(6):
            dz2 = (z - c[i, 2]) ** 2
            g = shapely.Point(c[i, 0], c[i, 1]).buffer(math.sqrt(HI * HI - dz2), n // 4)
            if LO * LO > dz2:
                g = g.difference(shapely.Point(c[i, 0], c[i, 1]).buffer(math.sqrt(LO * LO - dz2), n // 4))
            reg = g if reg is None else reg.intersection(g)
        return reg.area

    for z in (3.0, 6.0, 7.0, 9.5, 12.5):
        a1, a2 = poly_area(z, 2**13), poly_area(z, 2**14)
        rich = a2 + (a2 - a1) / 3.0  # polygon deficit ~ n^-2
        assert ex.slice_area(mech, W0, z) == pytest.approx(rich, rel=1e-8, abs=1e-10)


def test_exact_z_extent_cross_checked_by_bisection(mech):
    for w in (W0, W30):
        a = ex.z_extent(mech, w)
        b = ex.z_extent_bisect(mech, w)
        assert a == pytest.approx(b, abs=1e-7)
    assert ex.z_extent(mech, W0) == pytest.approx((math.sqrt(7.0), math.sqrt(168.0)), abs=1e-12)


def test_exact_volume_converged(mech, exact_volume0):
    v, info = ex.volume(mech, W0, LO, HI, tol=1e-8, return_details=True)
    assert v == pytest.approx(exact_volume0, rel=1e-8)
    assert info["error"] < 1e-8 * v * 10
    # independent check: Monte Carlo in the bounding cylinder (4 sigma)
    rng = np.random.default_rng(7)
    zlo, zhi = ex.z_extent(mech, W0)
    xlo, xhi, _, _ = ex.extent(mech, W0, (1.0, 0.0, 0.0))
    ylo, yhi, _, _ = ex.extent(mech, W0, (0.0, 1.0, 0.0))
    n = 400_000
    pts = rng.uniform([xlo, ylo, zlo], [xhi, yhi, zhi], (n, 3))
    frac = np.mean(ex.is_inside(mech, W0, pts))
    box = (xhi - xlo) * (yhi - ylo) * (zhi - zlo)
    sigma = box * math.sqrt(frac * (1 - frac) / n)
    assert abs(box * frac - exact_volume0) < 4 * sigma


def test_exact_topology_a0_matches_thesis(mech):
    topo = ex.topology(mech, W0)
    assert (len(topo["points"]), len(topo["lines"]), len(topo["surfaces"])) == (8, 18, 12)


def test_exact_topology_a30(mech):
    topo = ex.topology(mech, W30)
    assert (len(topo["points"]), len(topo["lines"]), len(topo["surfaces"])) == (8, 12, 6)
    assert sorted(len(a) for _, a in topo["points"]) == [3] * 8
    lengths = sorted(float(np.sum(np.linalg.norm(np.diff(ln["points"], axis=0), axis=1))) for ln in topo["lines"])
    assert lengths[:3] == pytest.approx([0.17440570] * 3, abs=1e-7)


# ---------------------------------------------------------------------------------------------
# A[0, 0, 0]
# ---------------------------------------------------------------------------------------------

def test_a0_counts(sm0):
    assert (len(sm0.points), len(sm0.lines), len(sm0.surfaces)) == (8, 18, 12)


def test_a0_z_range(sm0, mech):
    assert sm0.z_min == pytest.approx(math.sqrt(7.0), abs=1e-7)
    assert sm0.z_max == pytest.approx(math.sqrt(168.0), abs=1e-7)
    assert sm0.z_min == pytest.approx(2.6457513, abs=1e-7)
    assert sm0.z_max == pytest.approx(12.9614814, abs=1e-7)
    zlo, zhi = ex.z_extent(mech, W0)
    assert (sm0.z_min, sm0.z_max) == pytest.approx((zlo, zhi), abs=1e-7)


def test_a0_point_b_thesis_appendix_c(sm0, mech):
    """B (0 1 - - 1 0) = (6.197, 0.0, 6.613), l3 = l4 = 11.331 in the thesis (rounded)."""
    c = ex.shell_centres(mech, W0)
    targets = {0: LO, 1: HI, 4: HI, 5: LO}

    def eqs(p):  # three of the four sphere equations (appendix C), the fourth checked below
        return [np.linalg.norm(p - c[i]) - targets[i] for i in (0, 1, 4)]

    b = fsolve(eqs, [6.197, 0.0, 6.613], xtol=1e-12)
    legs = ex.leg_lengths(mech, W0, b)
    assert legs[5] == pytest.approx(LO, abs=1e-10)
    assert legs[2] == pytest.approx(legs[3], abs=1e-10)
    assert b == pytest.approx([6.197, 0.0, 6.613], abs=5e-4)
    assert legs[2] == pytest.approx(11.331, abs=5e-4)
    want = ((0, 0), (1, 1), (4, 1), (5, 0))
    hits = [p for p in sm0.points if _active_pairs(p.active) == want]
    assert len(hits) == 1
    assert hits[0].r == pytest.approx(b, abs=1e-8)
    assert hits[0].v[2] == pytest.approx(legs[2], abs=1e-8)
    assert hits[0].v[3] == pytest.approx(legs[3], abs=1e-8)


def test_a0_three_fold_symmetry(sm0):
    pts = np.array([p.r for p in sm0.points])
    for deg in (120.0, 240.0):
        rot = pts @ _rotz(deg).T
        d = np.linalg.norm(rot[:, None, :] - pts[None, :, :], axis=2)
        assert np.max(np.min(d, axis=1)) < 1e-7


def _check_lines(sm, mech, w):
    for c in sm.lines:
        legs = ex.leg_lengths(mech, w, c.r)
        act = _active_pairs(c.active)
        assert len(act) == 2
        for i, side in act:
            assert np.max(np.abs(legs[:, i] - (LO if side == 0 else HI))) <= 1e-9, (act, i)
        others = [i for i in range(6) if i not in dict(act)]
        assert np.all(legs[:, others] >= LO - 1e-9) and np.all(legs[:, others] <= HI + 1e-9), act


def test_a0_lines_on_their_limits(sm0, mech):
    _check_lines(sm0, mech, W0)


def _match_topology(sm, mech, w):
    """Tracer points/lines == exact points/lines (positions, active sets, line ends)."""
    topo = ex.topology(mech, w)
    exact_pts = np.array([p for p, _ in topo["points"]])
    index = {}
    for k, p in enumerate(sm.points):
        d = np.linalg.norm(exact_pts - p.r, axis=1)
        j = int(np.argmin(d))
        assert d[j] < 1e-7, p.r
        assert _active_pairs(p.active) == topo["points"][j][1]
        index[k] = j
    assert sorted(index.values()) == list(range(len(exact_pts)))
    exact_lines = sorted((ln["active"], tuple(sorted(ln["ends"]))) for ln in topo["lines"])
    traced = []
    for c in sm.lines:
        ends = []
        for end in (c.r[0], c.r[-1]):
            d = np.linalg.norm(exact_pts - end, axis=1)
            assert np.min(d) < 1e-6
            ends.append(int(np.argmin(d)))
        traced.append((_active_pairs(c.active), tuple(sorted(ends))))
    assert sorted(traced) == exact_lines


def test_a0_topology_equals_exact(sm0, mech):
    _match_topology(sm0, mech, W0)


def test_a0_slice_areas(sm0, mech):
    """Every slice area the tracer integrated equals the exact arc-geometry area (1e-6 relative).

    (Currently ~5e-9.  The tracer's breakpoint merging, 1e-3 of the z range, puts no
    Gauss node in the island layer 6.613006 < z < 6.614378; see the next test.)
    """
    c = ex.shell_centres(mech, W0)
    bad = []
    for z, area in sm0.slices:
        want = ex.slice_area(mech, W0, z, centres=c)
        if abs(area - want) > 1e-6 * want:
            bad.append((round(z, 6), area, want))
    assert not bad, bad


@pytest.mark.parametrize(("w", "z"), [
    (W0, 6.6131), (W0, 6.6141), (W0, 6.61425), (W0, 6.61437),
    (W30, 6.47), (W30, 6.52), (W30, 6.6), (W30, 6.9),
])
def test_disconnected_slices(sm0, sm30, mech, w, z):
    """The tracer's slice mapper (the one ``map_spatial`` integrates) on disconnected slices.

    A[0,0,0] in 6.613006 < z < 6.614378: a main piece and three islands (~1e-4 each) that
    merge with it at 6.614378; A[0,0,-30] below 6.93051: three lobes (plus a central piece
    above 6.53524).  Uses the private helpers of ``tracer.maps.spatial``: if they are renamed this
    test fails (AttributeError) and must follow the rename; the public route is checked in
    :func:`test_disconnected_slices_public`.

    Known failure (reported): for about 6.6141 < z < 6.6143 the mapper returns only the
    three islands (2.96e-4 instead of 37.8633 at z = 6.61425) with an empty status.
    """
    from tracer.maps import spatial
    from tracer.base.options import MapOptions, TraceOptions
    from tracer.tasks.slices import horizontal_slice
    from tracer.tasks.task import FixedIntermediate

    sm = sm0 if w is W0 else sm30
    form = FixedIntermediate(Stewart63(), w)
    size = 2.0 * max(float(np.linalg.norm(p.r[:2])) for p in sm.points)
    opts = MapOptions(trace=TraceOptions(), interior=False, relative_tolerance=1e-4).resolved(size)
    section = horizontal_slice(form, z)
    wmap = spatial._slice_map(section, spatial._crossings(section, sm.lines, z), opts)
    assert wmap is not None and not wmap.boundary_status
    assert wmap.area() == pytest.approx(ex.slice_area(mech, w, z), rel=1e-6)


@pytest.mark.parametrize(("w", "z"), [(W0, 6.61425), (W30, 6.47)])
def test_disconnected_slices_public(mech, w, z):
    """The same disconnected slices through public names only: ``tracer.map_workspace`` of the
    horizontal slice with ``all_components=True`` against the exact arc-geometry area."""
    from tracer.tasks.slices import horizontal_slice

    wmap = tracer.map_workspace(horizontal_slice(tracer.FixedIntermediate(Stewart63(), w), z), all_components=True)
    assert not wmap.boundary_status
    assert wmap.area() == pytest.approx(ex.slice_area(mech, w, z), rel=1e-6)


def test_a0_volume(sm0, exact_volume0):
    assert exact_volume0 == pytest.approx(317.877237138, rel=1e-10)
    assert sm0.volume == pytest.approx(exact_volume0, rel=1e-4)


# ---------------------------------------------------------------------------------------------
# A[0, 0, -30 deg]
# ---------------------------------------------------------------------------------------------

def test_a30_z_range(sm30, mech):
    """Exact z range [6.468839406, 10.821591197]; the thesis read 6.535 (the on-axis C') and 10.82."""
    zlo, zhi = ex.z_extent(mech, W30)
    assert zlo == pytest.approx(6.468839406, abs=1e-8)
    assert zhi == pytest.approx(10.821591197, abs=1e-8)
    assert sm30.z_min == pytest.approx(zlo, abs=1e-6)
    assert sm30.z_max == pytest.approx(zhi, abs=1e-6)
    assert zlo < 6.535 - 0.06  # the thesis's lowest point is not the minimum
    assert zhi == pytest.approx(10.82, abs=5e-3)


def test_a30_counts(sm30):
    """Exact topology 8 / 12 / 6 (thesis: 5 points, 9 lines, 6 surfaces; see module docstring)."""
    assert (len(sm30.points), len(sm30.lines), len(sm30.surfaces)) == (8, 12, 6)


def test_a30_points_independently(sm30, mech):
    for p in sm30.points:
        legs = ex.leg_lengths(mech, W30, p.r)
        at_bound = np.sum((np.abs(legs - LO) <= 1e-9) | (np.abs(legs - HI) <= 1e-9))
        assert at_bound >= 3, (p.r, legs)
        assert np.all(legs >= LO - 1e-9) and np.all(legs <= HI + 1e-9)
        for i, side in _active_pairs(p.active):
            assert legs[i] == pytest.approx(LO if side == 0 else HI, abs=1e-9)
    pts = np.array([p.r for p in sm30.points])
    rot = pts @ _rotz(120.0).T
    assert np.max(np.min(np.linalg.norm(rot[:, None] - pts[None], axis=2), axis=1)) < 1e-7


def test_a30_lines_on_their_limits(sm30, mech):
    _check_lines(sm30, mech, W30)


def test_a30_topology_equals_exact(sm30, mech):
    _match_topology(sm30, mech, W30)


def test_a30_volume(sm30, exact_volume30):
    """Exact 48.283245083.

    (Before commit b51ae19 the slices kept only the piece around the radiating point,
    losing the three lobes below z = 6.93051: 47.982827, -0.622 %.)
    """
    assert exact_volume30 == pytest.approx(48.283245083, rel=1e-9)
    assert sm30.volume == pytest.approx(exact_volume30, rel=1e-4)
