"""Benchmark: the 6-3 platform's reachable section theta = 0 in the truly free reading (alpha, beta, gamma free).

Two methods, in one run:

* **tracer** -- ``map_workspace(Deduplicated(vertical_plane(Accessible(Stewart63()), 0)),
  MapOptions(interior=False, probe_rays=36))``: boundary curves seeded by the
  36 global probes, walked counter-clockwise (crossing sheets where needed);
* **ray sweep** (the thesis's method, made global) -- radiating point
  ``u0 = (0, 7.804)``; on each of ``N`` rays over the full circle SLSQP maximizes
  ``t`` over ``(t, alpha, beta, gamma)``, from the previous ray's optimum and
  ``STARTS`` random orientations (a single warm start falls onto local sheets).

Accuracy, independent of both: for the sweep, the largest distance of its
points from the tracer's boundary (positive = outside it, i.e. the tracer
missed area; inside = the sweep missed the global optimum); for the tracer,
a multi-start push-out along the outward normal at sampled boundary points.

Run ``PYTHONPATH=. python benchmarks/bench_stewart63_free.py`` (about 1-3 minutes; ``--quick``: 36 rays only).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import graphs  # noqa: E402
import tracer  # noqa: E402
from graphs.readings import outside_distance  # noqa: E402
from tracer.tasks.dedup import Deduplicated  # noqa: E402
from tracer.mechanisms import Stewart63  # noqa: E402
from tracer.base.options import MapOptions  # noqa: E402
from tracer.tasks.slices import vertical_plane  # noqa: E402
from tracer.tasks.task import Accessible  # noqa: E402

MECH = Stewart63()
U0 = np.array([0.0, 7.804])
STARTS = 8


def _legs(q: np.ndarray, d: np.ndarray) -> np.ndarray:
    x, z = U0 + q[0] * d
    return MECH.inputs(np.array([x, 0.0, z]), q[1:])


def ray_sweep(n_rays: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    pts, prev = [], None
    for j in range(n_rays):
        psi = -math.pi / 2 + 2 * math.pi * j / n_rays
        d = np.array([math.cos(psi), math.sin(psi)])
        cons = [{"type": "ineq", "fun": lambda q, d=d: _legs(q, d) - 8.0},
                {"type": "ineq", "fun": lambda q, d=d: 15.0 - _legs(q, d)}]
        starts = [np.array([0.5, 0.0, 0.0, 0.0])] + ([prev] if prev is not None else [])
        starts += [np.concatenate([[0.5], rng.uniform(-math.pi, math.pi, 3)]) for _ in range(STARTS)]
        best = None
        for q0 in starts:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = minimize(lambda q: -q[0], q0, constraints=cons, method="SLSQP",
                               options={"maxiter": 300, "ftol": 1e-12})
            v = _legs(res.x, d)
            if np.all(v > 8 - 1e-7) and np.all(v < 15 + 1e-7) and (best is None or res.x[0] > best[0]):
                best = res.x
        prev = best
        pts.append(U0 + best[0] * d)
    return np.array(pts)


def _signed_gaps(points: np.ndarray, ring: np.ndarray) -> tuple[float, float]:
    """(largest distance outside the ring, largest distance inside it) of ``points``."""
    out = outside_distance(points, ring)
    inside = 0.0
    a, b = ring, np.roll(ring, -1, axis=0)
    for p in points:
        ab = b - a
        tau = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
        dist = float(np.min(np.linalg.norm(a + tau[:, None] * ab - p, axis=1)))
        if outside_distance(p[None, :], ring) == 0.0:
            inside = max(inside, dist)
    return out, inside


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    form = Deduplicated(vertical_plane(Accessible(MECH), 0.0))
    t0, cpu = time.perf_counter(), time.process_time()
    wmap = tracer.map_workspace(form, options=MapOptions(interior=False, probe_rays=36))
    t_tracer, cpu = time.perf_counter() - t0, time.process_time() - cpu
    ring = graphs.boundary_polyline(graphs.build_graph(wmap))[:, :2]
    print(f"tracer (36 probes): {t_tracer:.2f} s (cpu {cpu:.2f} s), status {wmap.boundary_status!r}, area {wmap.area():.4f}, "
          f"{len(wmap.curves)} curves, probe gap {wmap.stats['probe_gap']:.2g}")
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))
    from test_stewart63_free_reading import _reachable_further, _window  # the tests' independent check

    rng = np.random.default_rng(5)
    pushes = []
    for piece in wmap.boundary:
        c = wmap.curves[piece.curve]
        lo, hi = sorted((piece.first, piece.last))
        for k in np.linspace(lo, hi, 4).astype(int)[1:-1]:
            n = c.normals[k]
            if outside_distance((c.r[k] + 1e-3 * n)[None, :], ring) == 0.0:
                n = -n
            pushes.append(_reachable_further(c.r[k], n, rng, _window(c.r[k], n, ring)))
    print(f"tracer push-out at {len(pushes)} boundary points: largest {max(pushes):.2g}")
    for n_rays in ((36,) if args.quick else (36, 72, 144)):
        t0 = time.perf_counter()
        pts = ray_sweep(n_rays)
        t_sweep = time.perf_counter() - t0
        out, inside = _signed_gaps(pts, ring)
        print(f"ray sweep {n_rays:4d} rays x {STARTS + 2} starts: {t_sweep:6.2f} s ({t_sweep / t_tracer:.2f} x tracer), "
              f"polygon area {graphs.polyline_area(pts):.4f}, points outside the tracer's boundary by <= {out:.2g}, "
              f"inside by <= {inside:.2g}")


if __name__ == "__main__":
    main()
