"""The modified planar Stewart platform (l3 in [1, 3]): fold A'C' on the boundary, F'D' inside (Fig. 2.10, 2.12)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import graphs
import tracer
from tracer.mechanisms import MODIFIED_LIMITS, PlanarStewart
import oracles.planar_stewart_exact as exact
from tracer.base.status import CurveKind, PointKind


@pytest.fixture(scope="module")
def wmap() -> tracer.WorkspaceMap:
    return tracer.map_workspace(PlanarStewart(*MODIFIED_LIMITS))


@pytest.fixture(scope="module")
def graph(wmap):
    return graphs.build_graph(wmap)


def _key(active):
    d = active.as_dict()
    return "[" + " ".join(str(d[i]) if i in d else "-" for i in range(3)) + "]"


def _collinear_cab(u, phi):
    """cross(A - C, B - C) for base joint C(-1, 0): zero when the platform is collinear with leg 1."""
    e = np.array([math.cos(phi), math.sin(phi)])
    a, b, c = np.asarray(u) - e, np.asarray(u) + e, np.array([-1.0, 0.0])
    return float((a - c)[0] * (b - c)[1] - (a - c)[1] * (b - c)[0])


def test_radiating_point(wmap):
    assert wmap.radiating_point == pytest.approx([0.95169, 1.69061], abs=1e-5)


def test_boundary_pieces_with_the_fold(wmap):
    assert wmap.boundary_status == ""
    labels = [(_key(wmap.curves[b.curve].active), wmap.curves[b.curve].kind) for b in wmap.boundary]
    assert sorted(l for l, _ in labels) == sorted(["[1 - 1]", "[1 - -]", "[1 0 -]", "[- 1 1]", "[0 1 -]", "[0 - 0]", "[- 0 0]"])
    assert dict(labels)["[1 - -]"] is CurveKind.FOLD
    # AA' [1 - 1], A'C' [1 - -] and C'C [1 0 -] join smoothly into one curve AC: five smooth curves
    smooth = 0
    pieces = wmap.boundary
    for prev, cur in zip(pieces[-1:] + pieces[:-1], pieces):
        a, b = wmap.curves[prev.curve], wmap.curves[cur.curve]
        t_in = a.r[prev.indices(a.n_points)[1]] - a.r[prev.indices(a.n_points)[1] - (1 if not prev.reversed else -1)]
        i0 = cur.indices(b.n_points)[0]
        t_out = b.r[i0 + (1 if not cur.reversed else -1)] - b.r[i0]
        cosang = t_in @ t_out / np.linalg.norm(t_in) / np.linalg.norm(t_out)
        smooth += cosang < 0.999
    assert smooth == 5


def test_transitions_a_prime_c_prime_are_collinear(wmap):
    trans = [p for p in wmap.points if p.kind is PointKind.TRANSITION and p.on_boundary]
    assert len(trans) == 2
    for p in trans:
        assert abs(_collinear_cab(p.u, p.w[0])) < 1e-9
        assert p.v[0] == pytest.approx(2.0, abs=1e-12)


def test_b_is_interior(wmap):
    b = next(p for p in wmap.points if p.kind is PointKind.BIFURCATION and p.active.sides == (1, 0, 1))
    assert not b.on_boundary


def test_fold_a_prime_c_prime_is_collinear_with_leg_1(wmap):
    (fold,) = [c for c in wmap.curves if c.on_boundary and c.kind is CurveKind.FOLD]
    assert max(abs(_collinear_cab(u, w[0])) for u, w in zip(fold.u, fold.w)) < 1e-9
    assert np.max(np.abs(np.linalg.norm(fold.u - [-1.0, 0.0], axis=1) - 3.0)) < 1e-9  # radius 2 + 1


def test_interior_fold_f_prime_d_prime(wmap):
    folds = [c for c in wmap.curves if not c.on_boundary and c.kind is CurveKind.FOLD]
    assert [_key(c.active) for c in folds] == ["[0 - -]"]
    (fd,) = folds
    assert np.max(np.abs(np.linalg.norm(fd.u - [-1.0, 0.0], axis=1) - (1 + math.sqrt(2)))) < 1e-9
    ends = [wmap.points[fd.start], wmap.points[fd.end]]
    assert all(p.kind is PointKind.TRANSITION and abs(_collinear_cab(p.u, p.w[0])) < 1e-9 for p in ends)
    # F' splits FH [0 - 1], D' splits HD [0 0 -]
    incident = {_key(c.active) for c in wmap.curves for e in (c.start, c.end) if e in (fd.start, fd.end) and c is not fd}
    assert incident == {"[0 - 1]", "[0 0 -]"}


def test_normal_steps_leave_and_enter(wmap):
    delta = 1e-4
    for b in wmap.boundary:
        c = wmap.curves[b.curve]
        for k in range(1, c.n_points - 1, 4):
            p, n = c.u[k], c.normals[k]
            if min(np.linalg.norm(p - c.u[0]), np.linalg.norm(p - c.u[-1])) < 2e-3:
                continue  # at a corner a normal step can leave through the neighbouring curve
            assert not exact.is_reachable(*(p + delta * n), wmap.lo, wmap.hi, mode="A+B-")
            assert exact.is_reachable(*(p - delta * n), wmap.lo, wmap.hi, mode="A+B-")


def test_area_against_sampling(wmap):
    area, se = exact.sample_area(wmap.lo, wmap.hi, mode="A+B-", n=300, reps=4, seed=2)
    assert wmap.area() == pytest.approx(area, abs=max(4 * se, 3e-3))


def test_traced_points_satisfy_limits(wmap):
    for c in wmap.curves:
        idx = list(c.active.indices)
        assert np.max(np.abs(c.g[:, idx] - c.active.targets(wmap.lo, wmap.hi))) < 1e-9
        assert np.all(c.g >= wmap.lo - 1e-9) and np.all(c.g <= wmap.hi + 1e-9)
