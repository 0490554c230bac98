"""SLSQP driven without scipy's wrapper (tracer.topology.slsqp) gives scipy's own iterates, bit for bit.

The independent check is ``scipy.optimize.minimize(method="SLSQP")`` itself, on
the probes' ray problem (Problem (i)) from the starts the probes use: the
driver must return the identical point (``np.array_equal``, no tolerance), and
the fallback (``minimize`` on the same values and normals) must too.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.optimize import minimize

from tracer.mechanisms import PlanarStewart, Stewart63
from tracer.tasks.dedup import Deduplicated
from tracer.tasks.slices import vertical_plane
from tracer.tasks.task import Accessible, FixedIntermediate
from tracer.topology import probe, slsqp
from tracer.topology.seed import LastEvaluation, radiating_point


def _reference(form, r0, d, start, t0, t_max=math.inf):
    """Problem (i) through scipy.optimize.minimize with dict constraints (the probes' former code)."""
    n = form.N
    last = LastEvaluation(form)
    lo_mask, hi_mask = np.isfinite(form.lo), np.isfinite(form.hi)
    lo, hi = form.lo[lo_mask], form.hi[hi_mask]
    capped = math.isfinite(t_max)

    def ineq(x):
        g = last(x[:n]).g
        vals = np.concatenate((g[lo_mask] - lo, hi - g[hi_mask]))
        return np.append(vals, t_max - x[n]) if capped else vals

    def ineq_d(x):
        dg = last(x[:n]).dg
        rows = [np.hstack([dg[lo_mask], np.zeros((int(lo_mask.sum()), 1))]),
                np.hstack([-dg[hi_mask], np.zeros((int(hi_mask.sum()), 1))])]
        if capped:
            rows.append(np.eye(1, n + 1, n) * -1.0)
        return np.vstack(rows)

    def eq(x):
        ev = last(x[:n])
        return np.concatenate((ev.h, ev.r - r0 - x[n] * d))

    def eq_d(x):
        ev = last(x[:n])
        return np.vstack([np.hstack([ev.dh, np.zeros((form.m, 1))]), np.hstack([ev.dr, -d[:, None]])])

    obj_jac = np.eye(1, n + 1, n)[0] * -1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(lambda x: -x[n], np.concatenate([start, [t0]]), jac=lambda x: obj_jac,
                       constraints=[{"type": "ineq", "fun": ineq, "jac": ineq_d}, {"type": "eq", "fun": eq, "jac": eq_d}],
                       method="SLSQP", options={"maxiter": 300, "ftol": 1e-12})
    return res.x


def _cases():
    planar = Accessible(PlanarStewart())
    free = Deduplicated(vertical_plane(Accessible(Stewart63()), 0.0))
    thesis = Deduplicated(vertical_plane(FixedIntermediate(Stewart63(), [0.0, 0.0], indices=[0, 2]), math.radians(25)))
    return [("planar", planar), ("free", free), ("thesis", thesis)]


@pytest.mark.parametrize("name,form", _cases(), ids=[c[0] for c in _cases()])
def test_ray_problem_same_point_as_minimize(name, form, monkeypatch):
    """From the radiating configuration and random-angle starts, on rays all round: the identical point."""
    rad = radiating_point(form)
    rng = np.random.default_rng(3)
    starts = [rad.z] + probe.random_starts(form, rad.z, 3, rng)
    calls = {"n": 0}
    kernel = slsqp._kernel

    def counted(*args):
        calls["n"] += 1
        return kernel(*args)

    monkeypatch.setattr(slsqp, "_kernel", counted)
    for j in range(4):
        phi = 2.0 * math.pi * j / 4 + 0.1
        d = np.array([math.cos(phi), math.sin(phi)])
        for z0 in starts:
            for t_max in (math.inf, 0.5):
                x_ref = _reference(form, rad.r, d, z0, 0.0, t_max)
                sol = probe._ray_problem(form, rad.r, d, z0, 0.0, t_max)
                fin = probe._FEASIBLE
                if sol is None:  # infeasible there: minimize's point is infeasible too
                    ev = form.evaluate(x_ref[:-1])
                    assert (not np.all(np.isfinite(x_ref)) or form.violation(ev.g) > fin
                            or (ev.h.size and np.max(np.abs(ev.h)) > fin)
                            or np.max(np.abs(ev.r - rad.r - x_ref[-1] * d)) > fin)
                    continue
                assert np.array_equal(sol[0], x_ref[:-1]) and sol[1] == float(x_ref[-1])
    assert calls["n"] > 0  # the kernel was driven directly


def test_fallback_gives_the_same_point(monkeypatch):
    """Without the kernel (another scipy), minimize on the same values and normals: the same optimum."""
    form = Deduplicated(vertical_plane(Accessible(Stewart63()), 0.0))
    rad = radiating_point(form)
    z0 = probe.random_starts(form, rad.z, 1, np.random.default_rng(1))[0]
    d = np.array([0.6, 0.8])
    fast = probe._ray_problem(form, rad.r, d, z0, 0.0)
    monkeypatch.setattr(slsqp, "_usable", False)
    assert not slsqp.kernel_available()
    assert slsqp.run_slsqp(lambda x: 0.0, lambda x: np.zeros(x.size), lambda x, o: None, lambda x, o: None,
                           np.zeros(2), 0, 0) is None
    slow = probe._ray_problem(form, rad.r, d, z0, 0.0)
    assert fast is not None and slow is not None
    assert np.array_equal(fast[0], slow[0]) and fast[1] == slow[1]


def test_refused_kernel_falls_back(monkeypatch, caplog):
    """A kernel with another interface (it raises TypeError) is left for minimize, with a warning."""
    def refuse(*args):
        raise TypeError("slsqp() takes 12 positional arguments")

    monkeypatch.setattr(slsqp, "_kernel", refuse)
    monkeypatch.setattr(slsqp, "_usable", True)

    def values(x, out):
        out[0] = 1.0 - x @ x

    def normals(x, out):
        out[0] = -2.0 * x

    with caplog.at_level("WARNING", logger="tracer.topology.slsqp"):
        res = slsqp.minimize_slsqp(lambda x: -float(x[0] + x[1]), lambda x: -np.ones(2), values, normals,
                                   np.array([0.1, 0.0]), meq=0, m=1, ftol=1e-12)
    assert not slsqp.kernel_available()
    assert "refused" in caplog.text
    assert np.allclose(res.x, math.sqrt(0.5), atol=1e-9)  # the optimum of x + y on the unit disc


def test_self_test_mismatch_falls_back(monkeypatch, caplog):
    """A kernel whose iterates differ from minimize's (another scipy's wrapper) is not used at all."""
    kernel = slsqp._kernel

    def other(state, *args):
        state["acc"] = 1e-3  # a looser stopping test than the wrapper's
        return kernel(state, *args)

    monkeypatch.setattr(slsqp, "_kernel", other)
    monkeypatch.setattr(slsqp, "_usable", True)
    monkeypatch.setattr(slsqp, "_checked", False)
    with caplog.at_level("WARNING", logger="tracer.topology.slsqp"):
        objective, gradient, values, normals, x0 = slsqp._test_problem()
        res = slsqp.minimize_slsqp(objective, gradient, values, normals, x0, 1, 3, ftol=1e-12)
    assert not slsqp.kernel_available() and "does not give minimize's point" in caplog.text
    ref = slsqp._minimize(objective, gradient, values, normals, x0, 1, 3, 100, 1e-12)
    assert np.array_equal(res.x, ref.x)


def test_push_out_results_reused_by_a_rewalk(monkeypatch):
    """A walk run again over the same exploration solves no push-out again, and walks the same boundary."""
    from tracer.base.options import MapOptions
    from tracer.maps import workspace as ws

    form = Accessible(PlanarStewart())
    rad = radiating_point(form)
    wmap, _, _ = ws._map_once(form, rad, MapOptions(interior=False, probe_rays=8), (), True, 0.0)
    ex = wmap.stats[ws._EXPLORATION]
    assert ex.pushed  # the first walk pushed its vertices out
    calls = {"n": 0}
    real = ws.push_out

    def counted(*args, **kwargs):
        calls["n"] += 1
        return real(*args, **kwargs)

    monkeypatch.setattr(ws, "push_out", counted)
    again = ws._rewalk(wmap, True, True)
    assert calls["n"] == 0
    assert again.boundary == wmap.boundary and again.area() == wmap.area()
