"""Benchmark: the dextrous set A[(-10°) - (10°)] of the planar Stewart platform, tracer vs dense sampling.

The tracer (:func:`tracer.map_dextrous`, exact set: fixed-orientation maps,
envelope search, face membership) is timed (median of ``--repeat`` runs after a
warm-up) and its boundary error measured.  In the same run the baseline samples
a grid of working points ``u`` (``n x n`` over the set's box) times a grid of
``m`` platform angles and keeps the points at which every sampled angle is
feasible (:func:`~oracles.planar_stewart_exact.fixed_orientation_reachable`).
Its boundary estimate is the midpoints between neighbouring grid points of
different membership.  The angle grid is matched to the point grid: missing an
interior extreme by half an angle step ``d`` moves the boundary by about
``d^2 / 8``, so ``m`` is chosen with ``d^2 / 8 <= h / 2``.

Accuracy of both is measured by one independent closed-form test of dextrous
membership (the range of ``cos(phi - beta_i)`` over the interval, per leg):
for every (resampled) boundary point, the distance to the nearest membership
change along a fan of 16 lines, refined by bisection (an upper bound of the
Euclidean distance to the true boundary).

The grid is refined (n = 100, 200, ..., 3200; ``--quick``: up to 400) until the
work gets large; the time the grid would need to reach the tracer's accuracy is
extrapolated from the finest run (error ~ h, time ~ n^2 m), and, measured
directly, the tracer is also run at a coarse tolerance matched to the finest
grid's accuracy.

Usage::

    PYTHONPATH=. python benchmarks/bench_dextrous.py [--repeat N] [--quick]
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time

import numpy as np

if __package__ in (None, ""):  # run as a script: make the repository importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import benchmarks  # noqa: E402,F401  (puts tests/oracles on the path)
import tracer  # noqa: E402
from tracer.mechanisms import PlanarStewart  # noqa: E402
from oracles.planar_stewart_exact import ATTACH, BASE, STANDARD, fixed_orientation_reachable  # noqa: E402
from tracer.base.options import MapOptions  # noqa: E402

A, B = math.radians(-10.0), math.radians(10.0)
LO, HI = (np.asarray(x, float) for x in STANDARD)
TWO_PI = 2.0 * math.pi


def dextrous_points(x: np.ndarray, y: np.ndarray, a: float = A, b: float = B) -> np.ndarray:
    """Closed-form membership: every phi in ``[a, b]`` keeps every leg within its limits."""
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    ok = np.ones(x.shape, bool)
    for i in range(3):
        qx, qy = x - BASE[i, 0], y - BASE[i, 1]
        rho = np.hypot(qx, qy)
        beta = np.arctan2(qy, qx) + (math.pi if ATTACH[i] > 0 else 0.0)
        # l^2 = rho^2 + 1 - 2 rho cos(phi - beta): bound the cosine over theta in [a - beta, b - beta]
        t0, t1 = a - beta, b - beta
        c_end = np.stack([np.cos(t0), np.cos(t1)])
        cmax = np.where(np.mod(-t0, TWO_PI) <= b - a, 1.0, c_end.max(axis=0))
        cmin = np.where(np.mod(math.pi - t0, TWO_PI) <= b - a, -1.0, c_end.min(axis=0))
        with np.errstate(divide="ignore", invalid="ignore"):
            ca = (rho**2 + 1.0 - HI[i] ** 2) / (2.0 * rho)
            cb = (rho**2 + 1.0 - LO[i] ** 2) / (2.0 * rho)
        ok &= (cmin >= ca) & (cmax <= cb)
    return ok


def error_of(points: np.ndarray, search: float, n_lines: int = 16, n_scan: int = 21, tol: float = 1e-11) -> float:
    """Largest distance of ``points`` to the true boundary (fan of lines, scan, bisection)."""
    ang = math.pi * np.arange(n_lines) / n_lines
    dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    ts = np.linspace(-search, search, n_scan)
    grid = points[:, None, None, :] + ts[None, None, :, None] * dirs[None, :, None, :]  # (N, L, S, 2)
    inside = dextrous_points(grid[..., 0], grid[..., 1])
    change = inside[..., 1:] != inside[..., :-1]
    score = np.where(change, np.minimum(np.abs(ts[:-1]), np.abs(ts[1:])), np.inf)
    k = np.argmin(score, axis=2)  # (N, L) nearest change per line
    found = np.isfinite(np.take_along_axis(score, k[..., None], axis=2)[..., 0])
    lo_t, hi_t = ts[k], ts[k + 1]
    side = np.take_along_axis(inside, k[..., None], axis=2)[..., 0]
    while np.any(hi_t - lo_t > tol):
        mid = 0.5 * (lo_t + hi_t)
        p = points[:, None, :] + mid[..., None] * dirs[None, :, :]
        same = dextrous_points(p[..., 0], p[..., 1]) == side
        lo_t, hi_t = np.where(same, mid, lo_t), np.where(same, hi_t, mid)
    dist = np.where(found, np.abs(0.5 * (lo_t + hi_t)), search)
    return float(np.max(dist.min(axis=1)))


def resample(ring: np.ndarray, per_segment: int = 10) -> np.ndarray:
    p, q = ring[:-1], ring[1:]
    t = np.arange(per_segment) / per_segment
    return (p[:, None, :] + t[None, :, None] * (q - p)[:, None, :]).reshape(-1, 2)


def run_tracer(options: MapOptions | None, repeat: int):
    mech = PlanarStewart()
    tracer.map_dextrous(mech, (A, B), options=options)  # warm-up
    times, res = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = tracer.map_dextrous(mech, (A, B), options=options)
        times.append(time.perf_counter() - t0)
    ring = np.asarray(res.exact.exterior.coords, float)
    return statistics.median(times), res, error_of(resample(ring), search=2e-3)


def run_sampling(n: int, box: tuple[float, float, float, float]):
    """Grid of n x n points times m angles (matched); returns time, area, error, m."""
    x0, y0, x1, y1 = box
    hx, hy = (x1 - x0) / n, (y1 - y0) / n
    h = max(hx, hy)
    m = max(2, math.ceil((B - A) / math.sqrt(4.0 * h)) + 1)  # (d/2)^2 / 2 <= h / 2 with d = (B - A) / (m - 1)
    t0 = time.perf_counter()
    xs, ys = x0 + (np.arange(n) + 0.5) * hx, y0 + (np.arange(n) + 0.5) * hy
    X, Y = np.meshgrid(xs, ys)
    ok = np.ones(X.shape, bool)
    idx = np.nonzero(ok.ravel())[0]
    for phi in np.linspace(A, B, m):
        keep = fixed_orientation_reachable(X.ravel()[idx], Y.ravel()[idx], phi, LO, HI)
        idx = idx[keep]
    ok = np.zeros(X.size, bool)
    ok[idx] = True
    ok = ok.reshape(X.shape)
    elapsed = time.perf_counter() - t0
    mids = [np.column_stack([0.5 * (X[:, :-1] + X[:, 1:])[ok[:, :-1] != ok[:, 1:]], Y[:, :-1][ok[:, :-1] != ok[:, 1:]]]),
            np.column_stack([X[:-1, :][ok[:-1, :] != ok[1:, :]], 0.5 * (Y[:-1, :] + Y[1:, :])[ok[:-1, :] != ok[1:, :]]])]
    pts = np.vstack(mids)
    err = error_of(pts, search=2.0 * h) if len(pts) else float("inf")
    return elapsed, float(ok.sum() * hx * hy), err, m


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="grids up to 400 x 400 only (default: up to 3200 x 3200)")
    args = ap.parse_args(argv)
    t_tr, res, err_tr = run_tracer(None, args.repeat)
    x0, y0, x1, y1 = res.exact.bounds
    pad = 0.02 * max(x1 - x0, y1 - y0)
    box = (x0 - pad, y0 - pad, x1 + pad, y1 + pad)
    print(f"dextrous set A[(-10°) - (10°)] of the planar Stewart platform, {os.cpu_count()} CPUs")
    print(f"{'method':<34} {'time s':>9} {'area':>10} {'boundary err':>13}")
    print(f"{'tracer (exact, default tol)':<34} {t_tr:>9.3f} {res.area_exact:>10.6f} {err_tr:>13.2e}"
          f"   (chord tol {res.stats['chord_tolerance']:.1e}; eq. 2.30 area {res.area_intersection:.6f}, "
          f"difference {res.difference_area:.1e})")
    last = None
    for n in (100, 200, 400) + (() if args.quick else (800, 1600, 3200)):
        t_s, area_s, err_s, m = run_sampling(n, box)
        last = (n, t_s, err_s, m)
        print(f"{f'sampling {n}x{n} u x {m} phi':<34} {t_s:>9.3f} {area_s:>10.6f} {err_s:>13.2e}")
    n, t_s, err_s, m = last
    scale = err_s / err_tr  # error ~ h ~ 1 / n
    n_star = n * scale
    h_star = (box[2] - box[0]) / n_star
    m_star = max(2, math.ceil((B - A) / math.sqrt(4.0 * h_star)) + 1)
    t_star = t_s * scale**2 * (m_star / m)
    print(f"\nsampling at the tracer's accuracy ({err_tr:.1e}): n ~ {n_star:,.0f}, m ~ {m_star}, "
          f"extrapolated {t_star:,.0f} s = {t_star / t_tr:,.0f} x the tracer")
    rel = max(1e-5 * err_s / max(err_tr, 1e-300), 1e-5)
    t_c, res_c, err_c = run_tracer(MapOptions(relative_tolerance=min(rel, 1e-2)), args.repeat)
    print(f"tracer at the finest grid's accuracy (relative tol {min(rel, 1e-2):.1e}): {t_c:.3f} s, "
          f"error {err_c:.2e}, area {res_c.area_exact:.6f}; sampling {n}x{n} took {t_s:.3f} s "
          f"(error {err_s:.2e}): {t_s / t_c:.3g} x the tracer")
    return 0


if __name__ == "__main__":
    sys.exit(main())
