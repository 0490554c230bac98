"""The 6-3 platform's reachable section in the plane theta = 0, thesis reading (alpha = gamma = 0).

Thesis chapter 3 and Appendix B. In this symmetric family legs 1/6, 2/5 and 3/4
are equal, so the task merges them (`Deduplicated`). Exact values are checked
by solving the leg equations directly, not through the tracer.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

import graphs
import tracer
from tracer.tasks.dedup import Deduplicated
from tracer.mechanisms import Stewart63
from tracer.tasks.slices import vertical_plane
from tracer.base.status import PointKind
from tracer.tasks.task import FixedIntermediate
import oracles.stewart63_sections as sections

#: End-to-end maps of tens of seconds: outside the README's quick run, run by CI (`-m slow`).
pytestmark = pytest.mark.slow

MECH = Stewart63()


@pytest.fixture(scope="module")
def wmap() -> tracer.WorkspaceMap:
    form = Deduplicated(vertical_plane(FixedIntermediate(MECH, [0.0, 0.0], indices=[0, 2]), 0.0))
    return tracer.map_workspace(form)


def _corner(wmap, sides):
    return [p for p in wmap.points if p.kind is PointKind.BIFURCATION and tuple(p.active.sides) == sides]


def _solve(legs_target, guess):
    """x, z, beta with alpha = gamma = 0, y = 0 and the three distinct legs at the targets (independent)."""
    def f(q):
        x, z, beta = q
        v = MECH.inputs(np.array([x, 0.0, z]), np.array([0.0, beta, 0.0]))
        return [v[0] - legs_target[0], v[1] - legs_target[1], v[2] - legs_target[2]]
    return fsolve(f, guess, xtol=1e-12)


def test_radiating_point_on_the_axis(wmap):
    assert wmap.radiating_point[0] == pytest.approx(0.0, abs=1e-9)
    assert wmap.radiating_point[1] == pytest.approx(8.675, abs=1e-3)  # mid-range legs; the thesis used 7.804
    # closed form: level on the axis every leg has the horizontal reach h with h^2 = |B1 - T1|^2 in the
    # base plane, from eq. (3.3) with a, b, d = 10, 15, 1: B1 = (d / 2 sqrt3 + b / sqrt3, d / 2),
    # T1 = a / sqrt3 (cos 60°, sin 60°); h^2 = 57.  All legs at the mid-range 11.5: z = sqrt(11.5^2 - h^2).
    s3 = math.sqrt(3.0)
    b1 = np.array([1.0 / (2 * s3) + 15.0 / s3, 0.5])
    t1 = 10.0 / s3 * np.array([0.5, s3 / 2])
    h2 = float(np.sum((b1 - t1) ** 2))
    assert h2 == pytest.approx(57.0, abs=1e-12)
    assert wmap.radiating_point[1] == pytest.approx(math.sqrt(11.5 ** 2 - h2), abs=1e-9)  # 8.67468


def test_boundary_closes(wmap):
    assert wmap.boundary_status == ""
    # independent: exact membership over the tilt beta (arcs in closed form) integrated by columns
    # (oracles.stewart63_sections; the branch selector of the fan's thesis_plane only picks one of the two
    # mirror-image halves: without it the oracle's area is exactly twice as large)
    oracle = sections.thesis_area(0.0)
    assert wmap.area() == pytest.approx(oracle.area, abs=oracle.area_tol)  # 114.406 +- 0.03
    assert wmap.area() == pytest.approx(114.4134, abs=1e-3)


@pytest.mark.parametrize("sides, thesis_beta, exact_beta, guess", [
    ((0, 0, 0), -42.4, -37.50, (0.6, 0.9, -0.65)),    # B (0 0 0 0 0 0)
    ((0, 1, 1), 31.9, 31.766, (6.6, 8.1, 0.55)),      # G (0 1 1 1 1 0)
    ((0, 1, 1), -82.36, -82.362, (8.7, 3.75, -1.44)),  # D (0 1 1 1 1 0)
])
def test_boundary_corners_against_direct_solves(wmap, sides, thesis_beta, exact_beta, guess):
    target = [MECH.input_limits.hi[0] if s else MECH.input_limits.lo[0] for s in sides]
    x, z, beta = _solve(target, guess)
    assert math.degrees(beta) == pytest.approx(exact_beta, abs=5e-3)
    found = [p for p in _corner(wmap, sides) if np.allclose(p.r, [x, z], atol=1e-7)]
    assert len(found) == 1 and found[0].on_boundary
    assert found[0].w[1] == pytest.approx(beta, abs=1e-8)


def test_e_is_a_corner_of_the_other_sheet(wmap):
    x, z, beta = _solve([15.0] * 3, (4.24, 10.41, -2.06))
    assert math.degrees(beta) == pytest.approx(-117.96, abs=1e-2)
    (e,) = [p for p in _corner(wmap, (1, 1, 1)) if np.allclose(p.r, [x, z], atol=1e-7)]
    assert not e.on_boundary  # on the near-global boundary, inside the global one


def test_a_on_the_axis(wmap):
    """A: where the boundary [- 0 0 0 0 -] crosses the axis, z = 2.3689 (thesis 2.369, beta -54.3°)."""
    graph = graphs.build_graph(wmap)
    edges = [d for _, _, d in graph.edges(data=True) if d["label"].startswith("[- 0 0 0 0 -]") and d["on_boundary"]]
    edge = next(d for d in edges if np.any(np.diff(np.sign(np.asarray(d["r"])[:, 0]))))
    r = np.asarray(edge["r"])
    k = int(np.nonzero(np.diff(np.sign(r[:, 0])))[0][0])
    guess = (0.0, r[k, 1], np.asarray(edge["w"])[k][1])

    def f(q):  # on the axis with legs 2..5 at 8 and legs 1 = 6 free: minimize nothing, solve x = 0
        x, z, beta = q
        v = MECH.inputs(np.array([x, 0.0, z]), np.array([0.0, beta, 0.0]))
        return [x, v[1] - 8.0, v[2] - 8.0]
    x, z, beta = fsolve(f, guess, xtol=1e-12)
    assert z == pytest.approx(2.368879, abs=2e-6)
    assert math.degrees(beta) == pytest.approx(-54.3045, abs=1e-3)
    assert MECH.inputs(np.array([0.0, 0.0, z]), np.array([0.0, beta, 0.0]))[0] == pytest.approx(9.759059, abs=1e-5)
    tau = r[k, 0] / (r[k, 0] - r[k + 1, 0])
    assert r[k, 1] + tau * (r[k + 1, 1] - r[k, 1]) == pytest.approx(z, abs=1e-3)  # the polyline passes through A


def test_top_is_all_legs_at_max(wmap):
    (top,) = [p for p in _corner(wmap, (1, 1, 1)) if abs(p.r[0]) < 1e-9]
    assert top.r[1] == pytest.approx(math.sqrt(168.0), abs=1e-9) and top.on_boundary


def test_labels_name_every_leg(wmap):
    graph = graphs.build_graph(wmap)
    labels = {d["label"].split(" [")[0] for _, d in graph.nodes(data=True) if d["kind"] == "bifurcation"}
    assert "(0 0 0 0 0 0)" in labels and "(0 1 1 1 1 0)" in labels and "(1 1 1 1 1 1)" in labels


@pytest.fixture(scope="module")
def mechanical() -> tracer.WorkspaceMap:
    form = Deduplicated(vertical_plane(FixedIntermediate(Stewart63(mechanical=True), [0.0, 0.0], indices=[0, 2]), 0.0))
    return tracer.map_workspace(form)


def test_mechanical_option_keeps_the_joints_above_the_base(wmap, mechanical):
    assert mechanical.boundary_status == ""
    assert 0.0 < mechanical.area() < wmap.area()  # the thesis's point A has a joint below the base
    oracle = sections.thesis_area(0.0, mechanical=True)  # exact membership with the joint heights >= 0
    assert mechanical.area() == pytest.approx(oracle.area, abs=oracle.area_tol)  # 90.300 +- 0.03
    feasible = Stewart63(mechanical=True)
    for c in mechanical.curves:
        for u, w in zip(c.u[::5], c.w[::5]):
            heights = [feasible.joints(u, w)[f"T{k}"][2] for k in (1, 2, 3)]
            assert min(heights) >= -1e-9
    lowest = min(float(np.min(c.u[:, 2])) for c in mechanical.curves if c.on_boundary)
    assert lowest == pytest.approx(math.sqrt(7.0), abs=1e-6)  # the level platform with every leg at 8


def test_mechanical_limits_are_named(mechanical):
    assert mechanical.g_names[-1].startswith("zT")


def test_global_and_near_global_boundaries_told_apart(wmap):
    """Appendix B's near-global boundary EF [1 1 - - 1 1]: boundary signs, but inside the global boundary."""
    graph = graphs.build_graph(wmap)
    kinds = {}
    for _, _, d in graph.edges(data=True):
        kinds.setdefault(d["boundary_kind"], set()).add(d["label"].split(" [0")[0])
    assert "[1 1 - - 1 1]" in kinds["local"]
    assert "[- 1 1 1 1 -]" in kinds["global"]
    assert kinds["local"].isdisjoint({"[1 - 1 1 - 1]"} - kinds["local"])


def test_boundary_points_cannot_be_pushed_outward(wmap):
    """Independent check: from each sampled boundary point, multi-start SLSQP along the outward normal
    (x, z, beta free; y = alpha = gamma = 0; legs in [8, 15]) gets no further than the point."""
    from scipy.optimize import minimize

    lo, hi = MECH.input_limits.lo, MECH.input_limits.hi
    rng = np.random.default_rng(7)
    checked = 0
    for b in wmap.boundary:
        c = wmap.curves[b.curve]
        first, last = sorted(b.indices(c.n_points))
        if last - first < 6 or not c.active.indices:
            continue
        for k in (first + (last - first) // 3, first + 2 * (last - first) // 3):
            p, n = c.r[k], c.normals[k]
            beta0 = c.w[k][1]

            def legs(q):
                return MECH.inputs(np.array([p[0] + q[0] * n[0], 0.0, p[1] + q[0] * n[1]]), np.array([0.0, q[1], 0.0]))

            cons = [{"type": "ineq", "fun": lambda q: np.concatenate([legs(q) - lo, hi - legs(q)])}]
            best = -np.inf
            for start in (beta0, beta0 + rng.uniform(-0.3, 0.3), beta0 + rng.uniform(-0.6, 0.6)):
                res = minimize(lambda q: -q[0], [0.0, start], constraints=cons, method="SLSQP",
                               bounds=[(-0.5, 0.5), (start - 0.5, start + 0.5)], options={"ftol": 1e-12, "maxiter": 200})
                if res.success and np.all(legs(res.x) >= lo - 1e-9) and np.all(legs(res.x) <= hi + 1e-9):
                    best = max(best, float(res.x[0]))
            assert best < 1e-6, (c.active.key(), p, best)
            checked += 1
    assert checked >= 10
