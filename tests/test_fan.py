"""The 6-3 platform's 3-D workspace from a fan of vertical planes (thesis eq. 3.12) and its volume (Pappus).

Reference: the exact fixed-orientation volume of A[0,0,0], 317.8772371
(``oracles.stewart63_exact``, tracer-independent).  The fan's
``M(theta) = \\iint |rho| dA`` has kinks at the mirror planes 0° and 60°, so
the periodic trapezoid rule converges like ``1 / N^2`` (measured relative
errors, planes over 120°: N = 12: 7.5e-3, 24: 1.9e-3, 32: 1.06e-3, 34: 9.4e-4,
36: 8.4e-4, 48: 4.7e-4, 96: 1.2e-4; an odd N is the fan of 2N planes modulo
60°, e.g. 17 like 34) and Richardson over every other plane (N a multiple
of 4) like ``1 / N^4`` (12: 2.0e-4, 24: 1.4e-5, 36: 2.7e-6, 48: 8.3e-7,
96: -1.2e-8).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import graphs
import tracer
from tracer.base.options import MapOptions
import tracer.maps.fan as fan_module
from tracer.geometry.cycles import boundary_cycles, hermite_points, polygon_moments
from tracer.tasks.dedup import Deduplicated
from tracer.base.errors import InvalidInputError
from tracer.maps.fan import (
    NUDGE,
    fan_angles,
    fan_volume,
    map_fan,
    map_reading_fan,
    plane_moments,
    reading_section,
)
from tracer.mechanisms import Stewart63
from tracer.mechanisms.stewart63 import THREE_FOLD
from tracer.tasks.readings import reading_plane
import oracles.stewart63_exact as ex
import oracles.stewart63_sections as sections
from tracer.mechanisms.stewart63 import rotation
from tracer.tasks.slices import vertical_plane
from tracer.tasks.task import FixedIntermediate

#: End-to-end maps of tens of seconds: outside the README's quick run, run by CI (`-m slow`).
pytestmark = pytest.mark.slow

def thesis_plane(theta, mechanical=False):
    """The 6-3 platform's thesis reading of the plane ``theta`` (the one ``--plane`` and ``--fan`` use)."""
    return reading_plane(Stewart63(mechanical=mechanical), "thesis", theta)


def stewart63_section(reading="thesis", orientation=None, mechanical=False):
    return reading_section(Stewart63(mechanical=mechanical), reading, orientation)


def map_stewart63_fan(reading="thesis", *, orientation=None, mechanical=False, n_planes=24, options=None):
    return map_reading_fan(Stewart63(mechanical=mechanical), reading, orientation=orientation,
                           n_planes=n_planes, options=options)


EXACT_A000 = 317.8772371
A000 = FixedIntermediate(Stewart63(), [0.0, 0.0, 0.0])


def fixed_plane(theta: float):
    return vertical_plane(A000, theta)


# ---------------------------------------------------------------------------------------------
# the turned frame
# ---------------------------------------------------------------------------------------------

def _angles(rot: np.ndarray) -> np.ndarray:
    """(alpha, beta, gamma) of ``R = Ry(beta) Rx(alpha) Rz(gamma)``."""
    return np.array([math.asin(-rot[1, 2]), math.atan2(rot[0, 2], rot[2, 2]), math.atan2(rot[1, 0], rot[1, 1])])


def _rz(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_turned_frame_keeps_the_leg_lengths():
    rng = np.random.default_rng(3)
    plain, mech_plain = Stewart63(), Stewart63(mechanical=True)
    for _ in range(20):
        t = float(rng.uniform(-4.0, 4.0))
        u = rng.uniform([-5.0, -5.0, 3.0], [5.0, 5.0, 12.0])
        w = rng.uniform(-0.8, 0.8, 3)
        q = _rz(-t)
        w_turned = _angles(q @ rotation(w) @ q.T)
        assert np.allclose(rotation(w_turned), q @ rotation(w) @ q.T, atol=1e-12)
        turned = Stewart63(frame=t)
        assert np.allclose(turned.inputs(q @ u, w_turned), plain.inputs(u, w), atol=1e-10)
        joints, joints_t = plain.joints(u, w), turned.joints(q @ u, w_turned)
        assert all(np.allclose(joints_t[k], q @ joints[k], atol=1e-10) for k in joints)
        heights, _, _ = Stewart63(frame=t, mechanical=True).constraints(q @ u, w_turned)
        assert np.allclose(heights, mech_plain.constraints(u, w)[0], atol=1e-10)


def test_turned_frame_jacobian_matches_finite_differences():
    m = Stewart63(frame=0.7)
    u, w = np.array([1.0, -2.0, 9.0]), np.array([0.1, -0.2, 0.3])
    dv_du, dv_dw = m.inputs_jacobian(u, w)
    eps = 1e-6
    for j in range(3):
        e = np.zeros(3)
        e[j] = eps
        assert np.allclose((m.inputs(u + e, w) - m.inputs(u - e, w)) / (2 * eps), dv_du[:, j], atol=1e-7)
        assert np.allclose((m.inputs(u, w + e) - m.inputs(u, w - e)) / (2 * eps), dv_dw[:, j], atol=1e-7)


@pytest.mark.parametrize("frame", [math.nan, math.inf, "x", None, True])
def test_turned_frame_rejects_bad_angles(frame):
    with pytest.raises(InvalidInputError, match="frame"):
        Stewart63(frame=frame)


def test_turned_frame_is_described():
    d = Stewart63(frame=0.5, mechanical=True).describe()
    assert d["frame"] == 0.5 and d["mechanical"] is True
    assert d["geometry"] == {"a": 10.0, "b": 15.0, "d": 1.0}
    assert Stewart63().describe()["frame"] == 0.0


# ---------------------------------------------------------------------------------------------
# moments of a plane
# ---------------------------------------------------------------------------------------------

def test_polygon_moments_by_hand():
    rect = np.array([[-1.0, 0.0], [2.0, 0.0], [2.0, 1.5], [-1.0, 1.5]])
    assert polygon_moments(rect) == pytest.approx((4.5, 1.5 * 2.5), abs=1e-14)
    assert polygon_moments(rect[::-1]) == pytest.approx((-4.5, -3.75), abs=1e-14)
    # triangle (-2, 0), (1, 0), (1, 3): |x| moment = int_{-2}^{1} |x| (x + 2) dx = 4/3 + 4/3
    tri = np.array([[-2.0, 0.0], [1.0, 0.0], [1.0, 3.0]])
    assert polygon_moments(tri) == pytest.approx((4.5, 8.0 / 3.0), abs=1e-14)


def _shapely_moments(poly: np.ndarray) -> tuple[float, float]:
    from shapely.geometry import Polygon, box

    p = Polygon(poly)
    big = 1e3
    right, left = p.intersection(box(0.0, -big, big, big)), p.intersection(box(-big, -big, 0.0, big))
    return p.area, right.area * right.centroid.x - left.area * left.centroid.x


def _fixed_oracle(deg: float) -> sections.Estimate:
    """A[0,0,0]'s plane at ``deg``, z > 0, by ``oracles.stewart63_sections``: exact leg-length membership,
    columns scanned every ~0.014 and bisected to 1e-12, the rho integral by 6 randomly shifted grids
    of 400 columns (unbiased).  Tolerance: 4 standard errors + the scan bound (``Estimate.area_tol``)."""
    key = ("fixed", deg)
    if key not in _ORACLE:
        member = sections.fixed_member(math.radians(deg), [0.0, 0.0, 0.0])
        (r0, r1), (_, z1) = sections.bounding_box(member)
        _ORACLE[key] = sections.area_shifted(member, (r0, r1), (0.0, z1), 400, 960, shifts=6)
    return _ORACLE[key]


_ORACLE: dict = {}


@pytest.fixture(scope="module")
def plane20() -> tracer.WorkspaceMap:
    return tracer.map_workspace(fixed_plane(math.radians(20.0)), all_components=True)


def test_plane_moments_against_shapely_and_the_hermite_area(plane20):
    assert plane20.boundary_status == ""
    (cycle,) = boundary_cycles(plane20)
    assert np.all(cycle[0] == cycle[-1])
    area, moment = plane_moments(plane20)
    # independent: exact membership, exact columns, 8 randomly shifted column grids (area_shifted)
    oracle = _fixed_oracle(20.0)
    assert area == pytest.approx(oracle.area, abs=oracle.area_tol)  # 52.1745
    assert moment == pytest.approx(oracle.moment, abs=oracle.moment_tol)  # 94.0856
    assert (area, moment) == pytest.approx(_shapely_moments(cycle), rel=1e-12)
    assert area == pytest.approx(plane20.area(), rel=1e-7)  # dense Hermite samples vs Green on the Hermite curves
    coarse = plane_moments(replace(plane20), subdivisions=1)
    assert abs(coarse[0] - plane20.area()) > abs(area - plane20.area())


def test_plane_moments_against_exact_membership(plane20):
    """Midpoint rule on a fine (rho, z) grid with the exact leg lengths (no tracer), z > 0."""
    theta = math.radians(20.0)
    h = 0.01
    rho = np.arange(-11.0, 11.0, h) + h / 2
    z = np.arange(0.0, 13.5, h) + h / 2
    R, Z = np.meshgrid(rho, z)
    pts = np.column_stack([R.ravel() * math.cos(theta), R.ravel() * math.sin(theta), Z.ravel()])
    inside = ex.is_inside(Stewart63(), [0.0, 0.0, 0.0], pts)
    area_grid = float(np.count_nonzero(inside)) * h * h
    moment_grid = float(np.sum(np.abs(R.ravel()[inside]))) * h * h
    area, moment = plane_moments(plane20)
    assert area == pytest.approx(area_grid, rel=5e-4)
    assert moment == pytest.approx(moment_grid, rel=5e-4)


def test_hermite_points_are_on_the_traced_points():
    r = np.array([[0.0, 0.0], [1.0, 0.5], [2.0, 0.0]])
    t = np.array([[1.0, 1.0], [1.0, 0.0], [1.0, -1.0]]) / np.array([[math.sqrt(2)], [1.0], [math.sqrt(2)]])
    pts = hermite_points(r, t, 4)
    assert pts.shape == (9, 2) and np.allclose(pts[::4], r)


def test_open_boundary_gives_nan(plane20):
    broken = replace(plane20, boundary_status="the walk did not close")
    assert boundary_cycles(broken) == []
    assert all(math.isnan(x) for x in plane_moments(broken))


# ---------------------------------------------------------------------------------------------
# fixed orientation A[0,0,0]: the fan's volume against the exact volume
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def fan24():
    """24 planes over 120° (every 5°); with the mirror and the 60° period only 7 are mapped."""
    return map_stewart63_fan("fixed", n_planes=24)


def test_fixed_orientation_fan_volume(fan24):
    assert fan24.failed == [] and sorted(set(fan24.sources)) == [0, 1, 2, 3, 4, 5, 6]
    assert fan24.sources[12] == 0  # 60°: the 0° plane's mirror image
    err = (fan24.volume - EXACT_A000) / EXACT_A000
    err12 = (fan_volume(fan24.thetas[::2], fan24.moments[::2], THREE_FOLD) - EXACT_A000) / EXACT_A000
    assert err12 == pytest.approx(7.50e-3, rel=0.01)
    assert err == pytest.approx(1.89e-3, rel=0.01)  # 1 / N^2
    assert abs(fan24.volume_extrapolated - EXACT_A000) < 2e-5 * EXACT_A000  # 1.4e-5
    # the 60° plane mapped on its own agrees with the 0° plane it was taken from, to the tracing accuracy
    # (the two planes are traced independently: their Hermite areas differ by ~1.5e-8 of the moment)
    assert plane_moments(tracer.map_workspace(fixed_plane(math.pi / 3)))[1] == pytest.approx(fan24.moments[0], rel=5e-8)


def _reduced_deg(theta: float) -> float:
    """The plane at ``theta`` is the plane at this angle in [0°, 30°]: the full plane at theta holds the
    half-planes theta and theta + 180°, the platform is three-fold (120°) and mirror symmetric."""
    t = math.degrees(theta) % 60.0
    return round(min(t, 60.0 - t), 9)


def _oracle_fan_volume(thetas, oracle) -> tuple[float, float]:
    """(V, tol): the periodic trapezoid rule over equal planes, V = (pi / N) sum M_i, on oracle moments."""
    counts: dict[float, int] = {}
    for t in thetas:
        counts[_reduced_deg(t)] = counts.get(_reduced_deg(t), 0) + 1
    n = len(thetas)
    vol = math.pi / n * sum(c * oracle(d).moment for d, c in counts.items())
    tol = math.pi / n * sum(c * oracle(d).moment_tol for d, c in counts.items())  # errors added, not in quadrature
    return vol, tol


def test_fixed_fan_convergence_errors_against_oracle_moments(fan24):
    """The fan's 1/N^2 errors (7.50e-3 at 12 planes, 1.89e-3 at 24) reproduced without the tracer: the
    trapezoid rule on the oracle's moments of the 7 distinct planes (0°, 5°, ... 30°), each with its
    error bar (4 standard errors + scan bound, added up), against the exact volume."""
    for k, theta in enumerate(fan24.thetas):
        d = _reduced_deg(theta)
        oracle = _fixed_oracle(d)
        assert fan24.moments[k] == pytest.approx(oracle.moment, abs=oracle.moment_tol), math.degrees(theta)
    v24, tol24 = _oracle_fan_volume(fan24.thetas, _fixed_oracle)
    v12, tol12 = _oracle_fan_volume(fan24.thetas[::2], _fixed_oracle)
    err24, err12 = (v24 - EXACT_A000) / EXACT_A000, (v12 - EXACT_A000) / EXACT_A000
    assert tol24 / EXACT_A000 < 1e-4  # ~4e-5: the pinned 1.89e-3 is reproduced to ~3 %, 7.50e-3 to ~1.5 %
    assert err24 == pytest.approx(1.89e-3, abs=0.01 * 1.89e-3 + tol24 / EXACT_A000)
    assert err12 == pytest.approx(7.50e-3, abs=0.01 * 7.50e-3 + tol12 / EXACT_A000)
    assert fan24.volume == pytest.approx(v24, abs=tol24)
    rich = (4.0 * v24 - v12) / 3.0
    assert fan24.volume_extrapolated == pytest.approx(rich, abs=(4 * tol24 + tol12) / 3)


def test_fixed_orientation_fan_of_36_planes_is_within_1e_3():
    fan = map_stewart63_fan("fixed", n_planes=36)
    assert fan.failed == [] and len(set(fan.sources)) == 10
    assert abs(fan.volume - EXACT_A000) < 1e-3 * EXACT_A000
    assert abs(fan.volume - EXACT_A000) > 5e-4 * EXACT_A000  # the 1/N^2 of the kinks at 0° and 60°
    assert abs(fan.volume_extrapolated - EXACT_A000) < 1e-5 * EXACT_A000


def test_fan_rules_on_known_moments():
    # constant M: V = pi M whatever the planes; the periods agree
    assert fan_volume([0.0, 0.3, 1.9], [2.0, 2.0, 2.0], math.pi) == pytest.approx(2 * math.pi)
    assert fan_volume(fan_angles(5, THREE_FOLD), np.full(5, 2.0), THREE_FOLD) == pytest.approx(2 * math.pi)
    # M = 1 + cos(6 theta) is integrated exactly by 7 or more equal planes over 120°
    th = fan_angles(7, THREE_FOLD)
    assert fan_volume(th, 1 + np.cos(6 * th), THREE_FOLD) == pytest.approx(math.pi, abs=1e-13)
    assert math.isnan(fan_volume([0.0, 1.0], [1.0, math.nan]))


# ---------------------------------------------------------------------------------------------
# the thesis reading: the platform tilts within each plane
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def thesis_fan():
    return map_stewart63_fan("thesis", n_planes=6)  # 0°, 20°, ... 100°: two planes mapped


@pytest.fixture(scope="module")
def mechanical_fan():
    return map_stewart63_fan("thesis", mechanical=True, n_planes=6)


@pytest.fixture(scope="module")
def thesis20(thesis_fan):
    return thesis_fan.maps[1]


def test_thesis_plane_at_0_is_the_old_plane(thesis_fan):
    old = Deduplicated(vertical_plane(FixedIntermediate(Stewart63(), [0.0, 0.0], indices=[0, 2]), 0.0))
    new = thesis_plane(0.0)
    assert old.groups == [[0, 5], [1, 4], [2, 3]] and new.groups == old.groups + [[6]]  # + the branch selector
    wmap = thesis_fan.maps[0]
    assert wmap.boundary_status == "" and wmap.task["theta"] == 0.0
    assert wmap.area() == pytest.approx(114.4134, abs=1e-3)
    oracle = sections.thesis_area(0.0)  # exact membership over beta, columns, shifted grids
    assert wmap.area() == pytest.approx(oracle.area, abs=oracle.area_tol)  # 114.406 +- 0.03
    # the fan maps boundaries only (probes); where the walk changes sheet at a crossing it bridges one
    # traced segment, so the two maps differ by < 1e-3 in area
    assert wmap.area() == pytest.approx(tracer.map_workspace(old).area(), abs=1e-3)
    assert new.label_suffix == old.label_suffix == " [0°, 0°] [theta_i = 0°]"


def test_thesis_plane_keeps_six_legs_off_the_symmetry_planes():
    assert thesis_plane(math.radians(20.0)).groups == [[i] for i in range(7)]  # six legs, the branch selector
    assert thesis_plane(math.radians(60.0)).groups == [[0, 1], [2, 5], [3, 4], [6]]
    assert thesis_plane(math.radians(120.0)).groups == [[0, 3], [1, 2], [4, 5], [6]]


def test_thesis_plane_labels_and_description(thesis20):
    d = thesis20.task
    assert d["section"] == "vertical" and d["theta_deg"] == pytest.approx(20.0) and d["frame"] == pytest.approx(d["theta"])
    assert d["fixed"] == {"alpha": 0.0, "gamma": 0.0} and d["reading"].startswith("thesis")
    assert thesis20.workspace == "reachable" and thesis20.mechanism["frame"] == pytest.approx(math.radians(20.0))
    labels = [data["label"] for _, data in graphs.build_graph(thesis20).nodes(data=True)]
    assert labels and all(lab.endswith("[theta_i = 20°]") for lab in labels)


@pytest.mark.parametrize("other", [140.0, -20.0, 80.0])
def test_thesis_plane_symmetries(thesis20, other):
    """Three-fold (140°), mirror (-20°) and three-fold with the same full plane (80° = 20° + 240° - 180°)."""
    assert thesis20.boundary_status == ""
    wmap = tracer.map_workspace(thesis_plane(math.radians(other)), options=MapOptions(interior=False, probe_rays=36))
    assert wmap.boundary_status == ""
    assert wmap.area() == pytest.approx(thesis20.area(), rel=2e-5)
    assert plane_moments(wmap)[1] == pytest.approx(plane_moments(thesis20)[1], rel=2e-5)


def test_thesis_plane_tilts_within_the_plane(thesis20):
    theta = math.radians(20.0)
    normal = np.array([-math.sin(theta), math.cos(theta), 0.0])
    plain = Stewart63()
    q = _rz(theta)  # turned-frame pose -> original frame
    checked = 0
    for c in thesis20.curves:
        if not c.on_boundary:
            continue
        for u, w, v in zip(c.u[::10], c.w[::10], c.v[::10]):
            assert w[0] == 0.0 and w[2] == 0.0
            rot = q @ rotation(w) @ q.T
            assert np.allclose(rot @ normal, normal, atol=1e-12)  # a rotation about the plane's normal
            p = q @ u
            assert abs(float(normal @ p)) < 1e-9  # on the plane at 20°
            assert np.allclose(plain.inputs(p, _angles(rot)), v, atol=1e-9)
            checked += 1
    assert checked > 20
    assert thesis20.area() > tracer.map_workspace(fixed_plane(theta)).area()  # tilting reaches further


def _feasible_points(theta: float, h: float = 0.25, n_beta: int = 720, margin: float = 0.05) -> np.ndarray:
    """(rho, z), z > 0, on a grid where some tilt beta about the plane's normal keeps every leg
    ``margin`` inside [8, 15] (brute force over beta, no tracer)."""
    m = Stewart63(frame=theta)
    rho, z = np.arange(-11.0, 11.0, h) + h / 2, np.arange(0.0, 13.5, h) + h / 2
    R, Z = np.meshgrid(rho, z)
    P = np.column_stack([R.ravel(), np.zeros(R.size), Z.ravel()])
    found = np.zeros(len(P), bool)
    for beta in np.linspace(-math.pi, math.pi, n_beta, endpoint=False):
        tops = m.platform @ rotation([0.0, beta, 0.0]).T
        ok = np.ones(len(P), bool)
        for leg, k in enumerate((0, 0, 1, 1, 2, 2)):
            length = np.linalg.norm(P + tops[k] - m.base[leg], axis=1)
            ok &= (length >= 8.0 + margin) & (length <= 15.0 - margin)
        found |= ok
    return P[found][:, [0, 2]]


def _outside(wmap, pts: np.ndarray) -> np.ndarray:
    from shapely import contains_xy
    from shapely.geometry import Polygon

    inside = np.zeros(len(pts), bool)
    for cycle in boundary_cycles(wmap):
        inside |= contains_xy(Polygon(cycle), pts[:, 0], pts[:, 1])
    return pts[~inside]


@pytest.mark.parametrize("index", [0, 1])
def test_thesis_planes_hold_every_feasible_point(thesis_fan, index):
    theta = float(thesis_fan.thetas[index])
    pts = _feasible_points(theta)
    assert len(pts) > 900
    assert len(_outside(thesis_fan.maps[index], pts)) == 0


@pytest.mark.parametrize("deg", [25.0, 29.0])
def test_thesis_plane_with_probes_holds_every_feasible_point(deg):
    """Without probes the walk misses a lobe of flipped poses near rho 1-6, z 2-7 (54.44 at 25°);
    the probes seed it (brute force 59.36 on the grid, which underestimates slightly)."""
    theta = math.radians(deg)
    wmap = tracer.map_workspace(thesis_plane(theta), options=MapOptions(interior=False, probe_rays=36))
    assert wmap.boundary_status == "" and wmap.stats["probe_gap"] < 1e-3
    assert len(_outside(wmap, _feasible_points(theta))) == 0
    oracle = sections.thesis_area(theta)
    assert wmap.area() == pytest.approx(oracle.area, abs=oracle.area_tol)  # 25°: 59.4246 +- 0.005
    if deg == 25.0:
        assert wmap.area() == pytest.approx(59.425, abs=2e-3)
    branch = thesis_plane(theta).p - 1  # the branch selector z - k sin(beta) >= 0 never binds
    assert all(branch not in c.active.indices for c in wmap.curves)
    assert min(float(np.min(c.g[:, branch])) for c in wmap.curves) > 2.0


def _selector_on_feasible_poses(theta: float, h: float = 0.3, n_beta: int = 240) -> np.ndarray:
    """``z - k sin(beta)`` on every sampled feasible pose (rho, z, beta) of the thesis plane at ``theta``
    (legs in [8, 15]; rho, z on a grid of step ``h``, beta on ``n_beta`` angles; no tracer)."""
    m = Stewart63(frame=theta)
    k = thesis_plane(theta).mechanism.branch
    assert k in (3.0, -3.0)
    rho, z = np.arange(-12.0, 12.0, h) + h / 2, np.arange(-15.0, 15.0, h) + h / 2  # |rho| < 12: legs <= 15
    R, Z = np.meshgrid(rho, z)
    P = np.column_stack([R.ravel(), np.zeros(R.size), Z.ravel()])
    out = []
    for beta in np.linspace(-math.pi, math.pi, n_beta, endpoint=False):
        tops = m.platform @ rotation([0.0, beta, 0.0]).T
        ok = np.ones(len(P), bool)
        for leg, j in enumerate((0, 0, 1, 1, 2, 2)):
            length = np.linalg.norm(P[ok] + tops[j] - m.base[leg], axis=1)
            keep = (length >= 8.0) & (length <= 15.0)
            ok[np.nonzero(ok)[0][~keep]] = False
        out.append(P[ok, 2] - k * math.sin(beta))
    return np.concatenate(out)


@pytest.mark.parametrize("deg", [float(d) for d in range(0, 120, 10)])
def test_branch_selector_never_binds_on_feasible_poses(deg):
    """The selector z - k sin(beta) of ``thesis_plane`` keeps |z - k sin beta| >= 2.5 on every sampled
    feasible pose, on a grid of planes every 10° over the 120° period: it separates a pose from its
    mirror image in the base plane and never binds.  Exact in beta too: the closed-form arc test finds
    no (rho, z) of a 0.15 grid with a feasible beta where |z - k sin beta| < 2.5.  (The docstring of
    ``thesis_plane`` says 2.6; the exact-in-beta minimum at 0° is 2.546, near (rho, z) = (2, -5.4).)"""
    theta = math.radians(deg)
    sel = _selector_on_feasible_poses(theta)
    assert len(sel) > 10_000
    assert np.min(np.abs(sel)) >= 2.5
    assert np.any(sel > 0) and np.any(sel < 0)  # both branches are feasible
    k = thesis_plane(theta).mechanism.branch
    R, Z = np.meshgrid(np.arange(-12.0, 12.0, 0.15) + 0.075, np.arange(-15.0, 15.0, 0.15) + 0.075)
    A, B, C = sections.thesis_constraints(theta, R, Z)
    z = Z.ravel()[:, None]
    assert sections.arc_member(A, B, C, 0.0).sum() > 2000  # the plane's feasible (rho, z), both branches
    band = [z + 2.5, 2.5 - z]  # -2.5 <= z - k sin(beta) <= 2.5
    A = np.hstack([A] + band)
    B = np.hstack([B, np.zeros((len(z), 2))])
    C = np.hstack([C, np.full((len(z), 1), -k), np.full((len(z), 1), k)])
    assert not sections.arc_member(A, B, C, 0.0).any()


@pytest.fixture(scope="module")
def nudged30():
    return map_fan(lambda t: thesis_plane(t), [math.radians(30.0)], period=THREE_FOLD, mirror=True,
                   options=MapOptions(interior=False, probe_rays=36))


def test_degenerate_plane_is_nudged(nudged30):
    """At 30° legs 5 and 6 do not depend on the in-plane tilt (T3 lies on the tilt axis): every
    point of leg 5's limit surface is a fold, the plane fails and is mapped at 30° + NUDGE."""
    fan = nudged30
    assert fan.failed == [] and fan.nudged == [0]
    assert fan.areas[0] == pytest.approx(51.3256, abs=1e-3)
    assert fan.summary()["nudged_deg"] == [pytest.approx(30.0)]
    # independent: the exact-membership oracle at 30° + NUDGE gives 51.3298 +- 0.004 (fine grids: +- 1e-4);
    # the map misses a sliver of ~0.0043 along the lower-left boundary, rho -5.3 .. -1, z 7.6 .. 4.7
    # (test_degenerate_plane_area_against_oracle_tight, xfail), so 5e-3 more is allowed here
    oracle = sections.thesis_area(math.radians(30.0) + NUDGE)
    assert fan.areas[0] == pytest.approx(oracle.area, abs=oracle.area_tol + 5e-3)
    assert fan.areas[0] < oracle.area + oracle.area_tol


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="known: the nudged 30° plane misses a sliver of area ~0.0043 (reported)")
def test_degenerate_plane_area_against_oracle_tight(nudged30):
    """The oracle on 400 columns: 51.3298, error bar ~4e-4 (4 standard errors + scan bound)."""
    oracle = sections.thesis_area(math.radians(30.0) + NUDGE, n_rho=400)
    assert oracle.area_tol < 1.5e-3
    assert nudged30.areas[0] == pytest.approx(oracle.area, abs=oracle.area_tol)


# ---------------------------------------------------------------------------------------------
# thesis and mechanical fans
# ---------------------------------------------------------------------------------------------

def test_thesis_and_mechanical_fans(thesis_fan, mechanical_fan):
    for fan in (thesis_fan, mechanical_fan):
        assert fan.failed == [] and sorted(set(fan.sources)) == [0, 1]
        assert np.all(np.isfinite(fan.areas))
    assert thesis_fan.areas[0] == pytest.approx(114.4134, abs=1e-3)
    assert mechanical_fan.areas[0] == pytest.approx(90.3089, abs=2e-3)
    assert np.all(mechanical_fan.areas < thesis_fan.areas)
    assert mechanical_fan.volume < thesis_fan.volume
    assert thesis_fan.volume > 317.0  # more than the level platform's A[0,0,0]
    # independent: the oracle's areas and moments of the planes 0° and 20° (exact membership over beta,
    # with the joint heights for the mechanical option), and the 6-plane trapezoid rule on its moments
    for fan, mech in ((thesis_fan, False), (mechanical_fan, True)):
        for k, deg in ((0, 0.0), (1, 20.0)):
            oracle = sections.thesis_area(math.radians(deg), mechanical=mech)
            assert fan.areas[k] == pytest.approx(oracle.area, abs=oracle.area_tol), (mech, deg)
            assert fan.moments[k] == pytest.approx(oracle.moment, abs=oracle.moment_tol), (mech, deg)
        vol, tol = _oracle_fan_volume(fan.thetas, lambda d, mech=mech: sections.thesis_area(math.radians(d),
                                                                                          mechanical=mech))
        assert fan.volume == pytest.approx(vol, abs=tol)
    summary = thesis_fan.summary()
    assert summary["planes_mapped"] == 2 and summary["theta_deg"][1] == pytest.approx(20.0)


# ---------------------------------------------------------------------------------------------
# failures and bad input
# ---------------------------------------------------------------------------------------------

def test_failed_planes_are_named_and_make_the_volume_nan(monkeypatch):
    real = fan_module.map_workspace
    calls = []

    def flaky(form, **kwargs):  # plane 0.1 raises, plane 0.2 does not close, also when nudged
        calls.append(form)
        theta = form.describe()["theta"]
        if abs(theta - 0.1) < 1e-3:
            raise RuntimeError("corrector diverged")
        wmap = real(form, **kwargs)
        if abs(theta - 0.2) < 1e-3:
            wmap.boundary_status = "the boundary walk returned to curve 4 without closing"
        return wmap

    monkeypatch.setattr(fan_module, "map_workspace", flaky)
    fan = map_fan(fixed_plane, [0.0, 0.1, 0.2], period=math.pi)
    assert math.isnan(fan.volume) and math.isnan(fan.volume_extrapolated)
    assert [t for t, _ in fan.failed] == [0.1, 0.2]
    assert fan.statuses[1] == "RuntimeError: corrector diverged" and fan.maps[1] is None
    assert "without closing" in fan.statuses[2] and math.isnan(fan.moments[2])
    assert fan.statuses[0] == "" and np.isfinite(fan.moments[0]) and fan.maps[0].boundary_status == ""


@pytest.mark.parametrize("call, match", [
    (lambda: map_fan(fixed_plane, 0), "n_planes = 0"),
    (lambda: map_fan(fixed_plane, []), "no plane angles"),
    (lambda: map_fan(fixed_plane, [0.0, math.nan]), "nan"),
    (lambda: map_fan(fixed_plane, 3, period=-1.0), "period"),
    (lambda: map_fan(fixed_plane, 3, period=math.inf), "period"),
    (lambda: fan_angles(2.5), "n_planes = 2.5"),
    (lambda: map_stewart63_fan("sideways"), "reading 'sideways'"),
    (lambda: stewart63_section("fixed", [0.0, math.nan, 0.0]), "orientation"),
    (lambda: stewart63_section("thesis", [0.0, 0.0, 0.0]), "no orientation"),
    (lambda: thesis_plane(math.inf), "plane angle inf"),
])
def test_bad_input_is_named(call, match):
    with pytest.raises(InvalidInputError, match=match):
        call()


def test_section_symmetry_defaults():
    assert stewart63_section("thesis")[1:] == (THREE_FOLD, True)
    assert stewart63_section("fixed")[1:] == (THREE_FOLD, True)
    assert stewart63_section("fixed", [0.0, 0.0, 0.3])[1:] == (THREE_FOLD, False)
    assert stewart63_section("fixed", [0.2, 0.0, 0.0])[1:] == (math.pi, False)


def test_thesis_fan_of_twelve_planes_closes_and_matches_brute_force_within_its_discretisation():
    """12 planes (0°, 10°, 20°, 30° mapped; 30° nudged): trapezoid 607.20, Richardson 590.14.
    24 planes give 599.194 / 596.525 (test_thesis_fan_of_24_planes_closes_and_matches_the_oracle_moments)
    against the brute-force 596-597 of the (rho, z, beta) grid; the trapezoid error falls like 1/N^2
    (kinks at 0° and 60°)."""
    res = map_stewart63_fan("thesis", n_planes=12)
    assert res.failed == [] and res.summary()["nudged_deg"] == [pytest.approx(30.0)]  # 90° reuses it
    assert res.volume == pytest.approx(607.205, abs=0.05)
    assert res.volume_extrapolated == pytest.approx(590.136, abs=0.05)
    assert res.areas[0] == pytest.approx(114.414, abs=2e-3) and res.areas[3] == pytest.approx(51.3256, abs=1e-3)
    # independent: the same rules on the oracle's moments of 0°, 10°, 20° and 30° + NUDGE (+ 0.03 for the
    # sliver the nudged plane misses, test_degenerate_plane_is_nudged: moment ~3 x 0.0043, twice in 12 planes)
    def oracle(d: float) -> sections.Estimate:
        return sections.thesis_area(math.radians(d) + (NUDGE if d == 30.0 else 0.0))

    for k in range(4):
        assert res.moments[k] == pytest.approx(oracle(10.0 * k).moment, abs=oracle(10.0 * k).moment_tol + 0.015)
    v12, tol12 = _oracle_fan_volume(res.thetas, oracle)
    v6, tol6 = _oracle_fan_volume(res.thetas[::2], oracle)
    assert res.volume == pytest.approx(v12, abs=tol12 + 0.01)
    assert res.volume_extrapolated == pytest.approx((4 * v12 - v6) / 3, abs=(4 * tol12 + tol6) / 3 + 0.015)


# ---------------------------------------------------------------------------------------------
# the thesis plane at 25° (and its copies): a local boundary inside the region is no component
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def thesis25():
    """The plane at 25° as the fan maps it: every component, boundary only, the reading's probes."""
    section, _, _ = stewart63_section("thesis")
    options = MapOptions(interior=False, probe_rays=Stewart63().plane_reading("thesis", 0.0).probe_rays)
    return fan_module._plane_task(section, math.radians(25.0), options, True)


def test_thesis_plane_25_closes_with_every_component(thesis25):
    """A corner inside the region (where the lobe of flipped poses meets the level poses' curves) once
    started a further cycle round the lobe (area 10.84, inside the region): the self-check's even-odd
    region took it for a hole (86 of 702 samples outside) and refused the plane.  Independent: the
    exact-membership oracle on 400 columns (59.42475, error bar 0.0017 = 4 standard errors + scan bound;
    moment 113.9536 +- 0.009) and the brute-force grid over beta (every feasible point inside)."""
    wmap, status, nudged, _ = thesis25
    assert status == "" and not nudged and wmap.check_status == "" and wmap.extra_cycles == []
    oracle = sections.thesis_area(math.radians(25.0), n_rho=400)
    assert oracle.area_tol < 2e-3
    area, moment = plane_moments(wmap)
    assert wmap.area() == pytest.approx(oracle.area, abs=oracle.area_tol)
    assert area == pytest.approx(oracle.area, abs=oracle.area_tol)
    assert moment == pytest.approx(oracle.moment, abs=oracle.moment_tol)
    assert len(_outside(wmap, _feasible_points(math.radians(25.0)))) == 0


@pytest.mark.parametrize("deg", [35.0, 85.0, 95.0])
def test_thesis_plane_25_copies_close_with_every_component(thesis25, deg):
    """Mirror (35°), three-fold and mirror (85° = 180° - 95°), three-fold (95° = 25° + 120° - 180° + ...)."""
    section, _, _ = stewart63_section("thesis")
    options = MapOptions(interior=False, probe_rays=Stewart63().plane_reading("thesis", 0.0).probe_rays)
    wmap, status, nudged, _ = fan_module._plane_task(section, math.radians(deg), options, True)
    assert status == "" and not nudged
    assert wmap.area() == pytest.approx(thesis25[0].area(), rel=2e-5)
    assert plane_moments(wmap)[1] == pytest.approx(plane_moments(thesis25[0])[1], rel=2e-5)


def test_thesis_fan_of_24_planes_closes_and_matches_the_oracle_moments():
    """24 planes over 120° (0°, 5°, ... 30° mapped; 30° nudged): every plane closes, the volume is finite
    (599.194, Richardson 596.525).  Independent: the same rules on the oracle's moments of the 7 planes
    (30° + NUDGE for the nudged one), each with its error bar, + 0.01 for the sliver the nudged plane
    misses (test_degenerate_plane_is_nudged: moment ~3 x 0.0043, at 30° and 90°)."""
    res = map_stewart63_fan("thesis", n_planes=24)
    assert res.failed == [] and sorted(set(res.sources)) == [0, 1, 2, 3, 4, 5, 6]
    assert res.summary()["nudged_deg"] == [pytest.approx(30.0)]
    assert math.isfinite(res.volume) and math.isfinite(res.volume_extrapolated)

    def oracle(d: float) -> sections.Estimate:
        return sections.thesis_area(math.radians(d) + (NUDGE if d == 30.0 else 0.0))

    for k in range(7):
        est = oracle(5.0 * k)
        assert res.moments[k] == pytest.approx(est.moment, abs=est.moment_tol + (0.015 if k == 6 else 0.0)), 5 * k
    v24, tol24 = _oracle_fan_volume(res.thetas, oracle)
    v12, tol12 = _oracle_fan_volume(res.thetas[::2], oracle)
    assert res.volume == pytest.approx(v24, abs=tol24 + 0.01)
    assert res.volume_extrapolated == pytest.approx((4 * v24 - v12) / 3, abs=(4 * tol24 + tol12) / 3 + 0.015)
    assert res.volume == pytest.approx(599.194, abs=0.05)
    assert res.volume_extrapolated == pytest.approx(596.525, abs=0.05)
