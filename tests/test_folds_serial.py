"""Fold curves and Case (ii): the serial 3R arm of thesis section 2.5 (Fig. 2.5-2.7)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import graphs
import tracer
from tracer.mechanisms import Serial3R
from tracer.base.status import PointKind

S3 = math.sqrt(3.0)
S7 = math.sqrt(7.0)


@pytest.fixture(scope="module")
def wmap() -> tracer.WorkspaceMap:
    return tracer.map_workspace(Serial3R())


@pytest.fixture(scope="module")
def graph(wmap):
    return graphs.build_graph(wmap)


def _edges(graph, label):
    return [d for _, _, d in graph.edges(data=True) if d["label"] == label]


def _radius(points, centre):
    return np.linalg.norm(np.asarray(points) - np.asarray(centre), axis=1)


def test_boundary_closes_both_halves(wmap):
    assert wmap.boundary_status == ""
    poly = wmap.boundary_polyline()
    assert poly[:, 1].max() > 6.0 and poly[:, 1].min() < -6.0  # no symmetry assumed


def test_corner_a_and_point_c(wmap):
    a = next(p for p in wmap.points if p.kind is PointKind.BIFURCATION and p.active.sides == (1, 1, 1))
    assert a.u == pytest.approx([0.0, 3 * S3], abs=1e-12) and a.on_boundary
    c = next(p for p in wmap.points if p.kind is PointKind.TRANSITION and np.allclose(p.u, [3.5, 3.5 * S3], atol=1e-9))
    assert c.v == pytest.approx([math.pi / 3, 0.0, 0.0], abs=1e-9) and c.on_boundary


def test_outer_arc_radius_7_is_the_stretched_fold(graph):
    (e,) = _edges(graph, "[- 0.0 0.0]")
    assert e["kind"] == "fold" and e["on_boundary"]
    assert np.max(np.abs(_radius(e["u"], (0, 0)) - 7.0)) < 1e-9
    assert np.max(np.abs(np.asarray(e["v"])[:, 1:])) < 1e-9


@pytest.mark.parametrize("label, centre, radius", [
    ("[1 - 0.0]", (2.0, 2 * S3), 3.0), ("[0 - 0.0]", (2.0, -2 * S3), 3.0),
    ("[1 1 -]", (1.0, 3 * S3), 1.0), ("[0 0 -]", (1.0, -3 * S3), 1.0),
])
def test_boundary_arcs_about_the_joints(graph, label, centre, radius):
    on = [e for e in _edges(graph, label) if e["on_boundary"]]
    assert on
    for e in on:
        assert np.max(np.abs(_radius(e["u"], centre) - radius)) < 1e-9


def test_inner_boundary_two_coinciding_curves(graph):
    for label in ("[- 1 1]", "[- 0 0]"):
        (e,) = _edges(graph, label)
        assert e["on_boundary"] and e["kind"] == "edge"
        assert np.max(np.abs(_radius(e["u"], (0, 0)) - math.sqrt(27.0))) < 1e-9


def test_four_interior_corners(wmap):
    inside = sorted(p.active.sides for p in wmap.points if p.kind is PointKind.BIFURCATION and not p.on_boundary)
    assert inside == [(0, 0, 1), (0, 1, 0), (1, 0, 1), (1, 1, 0)]
    on = sorted(p.active.sides for p in wmap.points if p.kind is PointKind.BIFURCATION and p.on_boundary)
    assert on == [(0, 0, 0), (0, 1, 1), (1, 0, 0), (1, 1, 1)]


@pytest.mark.parametrize("label, radius, col, value", [
    ("[- -0.3335 1]", 4 + S7, 1, -math.atan(S3 / 5)),
    ("[- 0.3335 0]", 4 + S7, 1, math.atan(S3 / 5)),
    ("[- 1 -0.7137]", 1 + 2 * S7, 2, -math.atan(S3 / 2)),
    ("[- 0 0.7137]", 1 + 2 * S7, 2, math.atan(S3 / 2)),
])
def test_interior_arcs_closed_forms(graph, label, radius, col, value):
    (e,) = _edges(graph, label)
    assert e["kind"] == "fold" and not e["on_boundary"]
    assert np.max(np.abs(_radius(e["u"], (0, 0)) - radius)) < 1e-8
    v = np.asarray(e["v"])[:, col]
    assert np.max(np.abs(v - value)) < 1e-8


def test_fold_constants_are_the_closed_forms():
    """tan t2 = -sqrt3/5 (t3 = pi/3) and tan t3 = -sqrt3/2 (t2 = pi/3), radii 4 + sqrt7 and 1 + 2 sqrt7:
    checked against the arm's own forward kinematics (not the closed form |u|^2 = 21 + 16 cos t2 + ...),
    by a bounded scalar optimiser of the radius over the free joint (the folds are its maxima)."""
    from scipy.optimize import minimize_scalar

    arm = Serial3R()

    def radius(free: int, t: float) -> float:
        v = np.array([0.3, math.pi / 3, math.pi / 3])  # t1 does not change the radius
        v[free] = t
        return float(np.linalg.norm(arm.outputs(v, np.zeros(0))))

    for free, t_star, r_star in ((1, -math.atan(S3 / 5), 4 + S7), (2, -math.atan(S3 / 2), 1 + 2 * S7)):
        res = minimize_scalar(lambda t: -radius(free, t), bounds=(-math.pi / 3, math.pi / 3), method="bounded",
                              options={"xatol": 1e-12})
        assert res.x == pytest.approx(t_star, abs=1e-6)  # a stationary point is flat: x to ~sqrt(eps)
        assert -res.fun == pytest.approx(r_star, abs=1e-12)
        ts = np.linspace(-math.pi / 3, math.pi / 3, 401)
        assert max(radius(free, t) for t in ts) <= r_star + 1e-12  # the largest over the joint range


def test_cg_interior_fold(graph):
    interior = [e for e in _edges(graph, "[1 - 0.0]") if not e["on_boundary"]]
    assert len(interior) == 1
    assert np.max(np.abs(_radius(interior[0]["u"], (2.0, 2 * S3)) - 3.0)) < 1e-9


def test_every_traced_point_satisfies_limits(wmap):
    for c in wmap.curves:
        idx = list(c.active.indices)
        if idx:
            assert np.max(np.abs(c.g[:, idx] - c.active.targets(wmap.lo, wmap.hi))) < 1e-9
        assert np.all(c.g >= wmap.lo - 1e-9) and np.all(c.g <= wmap.hi + 1e-9)
        fk = np.array([Serial3R().outputs(v, np.zeros(0)) for v in c.v])
        assert np.max(np.abs(fk - c.u)) < 1e-12


def test_area_closed_form(wmap):
    # Green's formula on the exact arcs (radii 7, 3, 1 and sqrt 27): 37 pi / 6 + 7 sqrt 3
    assert wmap.area() == pytest.approx(37 * math.pi / 6 + 7 * S3, abs=1e-5)


@pytest.mark.parametrize("relative", [1e-4, 1e-3])
def test_coarse_tolerances_still_close_the_boundary(relative):
    coarse = tracer.map_workspace(Serial3R(), options=tracer.MapOptions(relative_tolerance=relative))
    assert coarse.boundary_status == ""
    assert coarse.area() == pytest.approx(37 * math.pi / 6 + 7 * S3, rel=1e-4)


def test_normal_steps_leave_and_enter_the_set(wmap):
    """Exact membership (closed-form 2R sub-arm over a refined scan of t1) across the boundary."""
    import oracles.serial3r_exact as exact

    delta, checked = 1e-4, 0
    for b in wmap.boundary:
        c = wmap.curves[b.curve]
        first, last = sorted(b.indices(c.n_points))
        for k in range(first + 1, last, 9):
            p, n = c.u[k], c.normals[k]
            if min(np.linalg.norm(p - c.u[first]), np.linalg.norm(p - c.u[last])) < 2e-2:
                continue  # corners: a normal step can leave through the neighbouring curve
            out = exact.margin(*(p + delta * n))
            inside = exact.margin(*(p - delta * n))
            if c.active.indices:  # edges and folds with a limit carry an outward normal
                assert out < 0 < inside
            else:  # the stretched-arm fold has no multiplier to orient its normal
                assert min(out, inside) < 0 < max(out, inside)
            checked += 1
    assert checked > 40
