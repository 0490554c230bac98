"""The corrector's QP backends: OSQP (default) and a qpsolvers solver give the same map.

Independent check: the corners are compared with the closed-form corners of
the planar platform (tests/oracles/planar_stewart_exact.py) as well as across
backends; the backends must agree on the area to 1e-9.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import qpsolvers

import tracer
from tracer.base.errors import InvalidInputError
from tracer.base.options import MapOptions, TraceOptions
from tracer.base.status import PointKind
from tracer.core.corrector import OSQPCorrector, QpsolversCorrector, make_corrector
from tracer.mechanisms import PlanarStewart

#: A qpsolvers solver other than OSQP when one is installed (quadprog is a dependency).
SOLVER = next((s for s in ("quadprog", "clarabel", "proxsuite", "daqp") if s in qpsolvers.available_solvers), "osqp")


def _map(backend: str) -> tracer.WorkspaceMap:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # qpsolvers' sparse-conversion notices when SOLVER is osqp
        return tracer.map_workspace(PlanarStewart(), options=MapOptions(trace=TraceOptions(qp_backend=backend)))


@pytest.fixture(scope="module")
def maps() -> dict[str, tracer.WorkspaceMap]:
    return {"osqp": _map("osqp"), "other": _map(f"qpsolvers:{SOLVER}")}


def _corners(wmap: tracer.WorkspaceMap) -> dict[str, np.ndarray]:
    return {p.active.key(): p.r for p in wmap.points if p.kind is PointKind.BIFURCATION}


def test_quadprog_is_installed():
    assert "quadprog" in qpsolvers.available_solvers


def test_a_step_beyond_a_limit_is_pulled_back_by_each_backend(maps):
    """Corrected from a point predicted past a corner, the QP (not the min-norm step) lands on the limit.

    The tracer caps its steps at limit crossings, so maps rarely need the QP;
    here it is forced: every edge curve that ends at a corner is predicted one
    step beyond it and corrected with the limits kept.  Both backends must
    keep the corner's limit (1e-10) and land at the same point (1e-9).
    """
    from tracer.core.trace import CurveTracer
    from tracer.tasks.task import Accessible

    form = Accessible(PlanarStewart())
    wmap = maps["osqp"]
    checked = 0
    for c in wmap.curves:
        if c.end is None or wmap.points[c.end].kind is not PointKind.BIFURCATION or c.n_points < 3:
            continue
        corner = wmap.points[c.end]
        (j,) = [i for i in corner.active.indices if i not in c.active.indices]
        side = corner.active.as_dict()[j]
        bound = form.hi[j] if side else form.lo[j]
        beyond = c.z[-1] + 0.5 * (c.z[-1] - c.z[-2])
        landed = []
        for backend in ("osqp", f"qpsolvers:{SOLVER}"):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                tracer_ = CurveTracer(form, c.active, TraceOptions(chord_tolerance=1e-5, qp_backend=backend))
                out = tracer_.correct(beyond, 1.0)
            assert tracer_.qp.qp_calls >= 1
            if not out.ok:  # e.g. OSQP's polishing failed: the tracer would halve the step
                break
            g_j = form.evaluate(out.x).g[j]
            # kept as a linearized bound: the limit holds (to 1e-10), and the point is next to it
            assert (g_j <= bound + 1e-10) if side else (g_j >= bound - 1e-10)
            assert abs(g_j - bound) <= 1e-4
            landed.append(out.x)
        if len(landed) == 2:
            assert np.max(np.abs(landed[0] - landed[1])) <= 1e-9
            checked += 1
    assert checked >= 4


def test_same_corners_and_area(maps):
    a, b = _corners(maps["osqp"]), _corners(maps["other"])
    assert set(a) == set(b) and len(a) == 8
    for key in a:
        assert np.max(np.abs(a[key] - b[key])) <= 1e-9
    assert maps["osqp"].area() == pytest.approx(maps["other"].area(), abs=1e-9)
    assert [p.on_boundary for p in maps["osqp"].points] == [p.on_boundary for p in maps["other"].points]


def test_corners_match_closed_form(maps):
    """Every corner has its three legs at their bounds by the oracle's own leg lengths (to 1e-10)."""
    import oracles.planar_stewart_exact as exact

    lo, hi = exact.STANDARD
    for p in maps["other"].points:
        if p.kind is not PointKind.BIFURCATION:
            continue
        lengths = exact.leg_lengths(*p.z)
        for i, side in zip(p.active.indices, p.active.sides):
            assert lengths[i] == pytest.approx(hi[i] if side else lo[i], abs=1e-10)


@pytest.mark.parametrize("bad", ["gurobi", "qpsolvers:", "qpsolvers:no-such-solver", 3])
def test_bad_backend_names_the_value(bad):
    with pytest.raises(InvalidInputError, match="qp_backend"):
        TraceOptions(qp_backend=bad)


def test_backends_solve_the_same_qp():
    """Random feasible QPs whose min-norm step breaks a limit: both backends give the same step (1e-7)."""
    rng = np.random.default_rng(0)
    solved = 0
    for _ in range(40):
        jac, res = rng.normal(size=(1, 3)), rng.normal(size=1)
        dg = rng.normal(size=(2, 3))
        low, high = np.array([-np.inf, -0.1]), np.array([0.05, np.inf])
        steps = [make_corrector(b, 3, 1, 2).solve(jac, res, dg, low, high) for b in ("osqp", f"qpsolvers:{SOLVER}")]
        assert steps[0].ok == steps[1].ok
        if steps[0].ok:
            solved += 1
            assert np.max(np.abs(steps[0].dz - steps[1].dz)) <= 1e-7
    assert solved >= 30
    assert isinstance(make_corrector("osqp", 3, 2, 2), OSQPCorrector)
    assert isinstance(make_corrector(f"qpsolvers:{SOLVER}", 3, 2, 2), QpsolversCorrector)
