"""The standard planar Stewart platform, end to end (thesis section 2.6, Fig. 2.9 and 2.11)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tracer
from tracer.mechanisms import PlanarStewart
import oracles.planar_stewart_exact as exact
from tracer.base.status import CurveStatus, PointKind


def _label(active, n=3):
    d = active.as_dict()
    return "(" + " ".join(str(d[i]) if i in d else "-" for i in range(n)) + ")"


def _curve_label(active, n=3):
    return "[" + _label(active, n)[1:-1] + "]"


@pytest.fixture(scope="module")
def wmap() -> tracer.WorkspaceMap:
    return tracer.map_workspace(PlanarStewart())


def test_radiating_point_matches_thesis(wmap):
    assert wmap.radiating_point == pytest.approx([0.99996, 1.374791], abs=5e-6)


def test_eight_corners_six_on_boundary(wmap):
    corners = [p for p in wmap.points if p.kind is PointKind.BIFURCATION]
    assert len(corners) == 8
    labels = {_label(p.active): p for p in corners}
    assert set(labels) == {f"({a} {b} {c})" for a in (0, 1) for b in (0, 1) for c in (0, 1)}
    inside = {lab for lab, p in labels.items() if not p.on_boundary}
    assert inside == {"(1 1 0)", "(0 0 1)"}
    assert all(p.mode == "A+B-" for p in corners)


@pytest.mark.parametrize(
    "label, x, y, phi",
    [("(1 1 0)", 0.92857151, 1.3608971, -0.38025119), ("(0 0 1)", 0.93166249, 1.363325, 0.37183426)],
)
def test_interior_corners_g_h_match_thesis(wmap, label, x, y, phi):
    p = next(p for p in wmap.points if _label(p.active) == label)
    assert p.u == pytest.approx([x, y], abs=1e-7)
    assert p.w == pytest.approx([phi], abs=1e-7)
    assert p.residual < 1e-10


def test_top_corner_closed_form(wmap):
    # A (1 1 1): l1 = l2 = 2 puts the left joint at (0, sqrt 3); the platform is level.
    p = next(p for p in wmap.points if _label(p.active) == "(1 1 1)")
    assert p.u == pytest.approx([1.0, math.sqrt(3.0)], abs=1e-12)
    assert p.w[0] == pytest.approx(0.0, abs=1e-12)


def test_boundary_cycle_six_curves_labeled_as_fig_2_9(wmap):
    assert wmap.boundary_status == ""
    labels = [_curve_label(wmap.curves[b.curve].active) for b in wmap.boundary]
    assert sorted(labels) == sorted(["[1 - 1]", "[- 1 1]", "[0 1 -]", "[0 - 0]", "[- 0 0]", "[1 0 -]"])
    # consecutive pieces share a corner and the cycle closes
    ends = []
    for b in wmap.boundary:
        c = wmap.curves[b.curve]
        ends.append((c.end, c.start) if b.reversed else (c.start, c.end))
    for (s0, e0), (s1, e1) in zip(ends, ends[1:] + ends[:1]):
        assert e0 == s1
    assert all(wmap.curves[b.curve].boundary_consistent for b in wmap.boundary)


def test_six_interior_curves_to_g_and_h(wmap):
    interior = [c for c in wmap.curves if not c.on_boundary]
    assert len(interior) == 6
    by_end = {}
    for c in interior:
        ends = {_label(wmap.points[c.start].active), _label(wmap.points[c.end].active)}
        by_end[_curve_label(c.active)] = ends
        assert c.status is CurveStatus.BOUND_REACHED
        assert not c.boundary_consistent
    assert by_end == {
        "[1 1 -]": {"(1 1 1)", "(1 1 0)"},
        "[1 - 0]": {"(1 0 0)", "(1 1 0)"},
        "[- 1 0]": {"(0 1 0)", "(1 1 0)"},
        "[0 0 -]": {"(0 0 0)", "(0 0 1)"},
        "[0 - 1]": {"(0 1 1)", "(0 0 1)"},
        "[- 0 1]": {"(1 0 1)", "(0 0 1)"},
    }


def test_every_traced_point_satisfies_its_limits(wmap):
    lo, hi = wmap.lo, wmap.hi
    for c in wmap.curves:
        targets = c.active.targets(lo, hi)
        assert np.max(np.abs(c.g[:, list(c.active.indices)] - targets)) < 1e-9
        assert np.all(c.g >= lo - 1e-9) and np.all(c.g <= hi + 1e-9)
        # independent recomputation of the legs from (x, y, phi)
        legs = np.array([exact.leg_lengths(x, y, phi) for (x, y), (phi,) in zip(c.u, c.w)])
        assert np.max(np.abs(legs - c.v)) < 1e-12


def test_normal_steps_leave_and_enter_the_set(wmap):
    """Exact membership (interval test on phi) a small step across the boundary."""
    lo, hi = wmap.lo, wmap.hi
    delta = 1e-4
    checked = 0
    for b in wmap.boundary:
        c = wmap.curves[b.curve]
        for k in range(2, c.n_points - 2, 3):
            p, n = c.u[k], c.normals[k]
            assert not exact.is_reachable(*(p + delta * n), lo, hi, mode="A+B-")
            assert exact.is_reachable(*(p - delta * n), lo, hi, mode="A+B-")
            checked += 1
    assert checked > 100


def test_area_agrees_with_independent_estimate(wmap):
    area, se = exact.sample_area(wmap.lo, wmap.hi, mode="A+B-", n=300, reps=4, seed=1)
    assert wmap.area() == pytest.approx(area, abs=max(4 * se, 2e-3))


def test_outputs_are_ccw_with_outward_normals(wmap):
    poly = wmap.boundary_polyline()
    x, y = poly[:, 0], poly[:, 1]
    signed = 0.5 * (np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1]))
    assert signed > 0
    assert signed == pytest.approx(wmap.area())


def test_no_local_boundaries_in_the_standard_platform(wmap):
    import graphs

    kinds = sorted(d["boundary_kind"] for _, _, d in graphs.build_graph(wmap).edges(data=True))
    assert kinds == ["global"] * 6 + ["interior"] * 6


def test_boundary_only_traces_just_the_boundary(wmap):
    only = tracer.map_workspace(PlanarStewart(), options=tracer.MapOptions(interior=False))
    assert only.boundary_status == "" and len(only.curves) == 6
    assert only.area() == pytest.approx(wmap.area(), abs=1e-9)
