"""Benchmark: the fixed-orientation workspace A[0,0,0] of the 6-3 Stewart platform.

Maps A[0,0,0] three ways and compares each with the exact reference of
``oracles.stewart63_exact`` (arc-geometry slices, quadrature to 1e-10):

* **tracer** -- ``map_spatial(FixedIntermediate(Stewart63(), [0, 0, 0]))``: all
  bifurcation points, lines, surfaces, the z range and the volume;
* **dense sampling** -- uniform random points in the exact bounding box, exact
  membership; volume = box * fraction with its standard error, at a sample
  count chosen for ~1e-3 relative error (no topology);
* **ray sweep** (thesis sections 3.4.1 / 4.2) -- ``N_p`` vertical half-planes
  ``theta_i = i/N_p * 120 deg`` (three-fold symmetry), each with a pencil of
  ``N_r`` rays from ``u0 = (0, 0, 7.804)`` from straight down to straight up;
  on each ray SLSQP maximizes the distance along the ray subject to the leg
  limits, with the plane (3.11) and the ray direction as equalities and the
  orientation fixed, warm-started from the previous ray.  The volume is that of
  the swept boundary: per plane ``M = int rho^2/2 dz`` along the boundary
  polyline (exact for the polyline: frustum formula), ``V = 3 * int M dtheta``
  (periodic trapezoid).  It assumes the region is star-shaped from ``u0`` in
  each plane.

Run ``python -m benchmarks.bench_stewart63`` (about 1-2 minutes) or with
``--quick``.  Threads are limited to one core.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

import oracles.stewart63_exact as ex  # noqa: E402
from tracer.mechanisms.stewart63 import Stewart63  # noqa: E402

LO, HI = 8.0, 15.0
W = [0.0, 0.0, 0.0]
U0 = np.array([0.0, 0.0, 7.804])
GOAL_SECONDS = 5.0


# ---------------------------------------------------------------------------------------------

def run_tracer(mech: Stewart63) -> dict:
    from tracer.maps.spatial import map_spatial
    from tracer.tasks.task import FixedIntermediate

    t, cpu = time.perf_counter(), time.process_time()
    sm = map_spatial(FixedIntermediate(mech, W))
    dt, dcpu = time.perf_counter() - t, time.process_time() - cpu
    return {"time": dt, "cpu": dcpu, "topology_time": sm.stats.get("topology_seconds", float("nan")),
            "volume": sm.volume, "z": (sm.z_min, sm.z_max),
            "counts": (len(sm.points), len(sm.lines), len(sm.surfaces)), "slices": len(sm.slices),
            "reused": sm.stats.get("slices_reused", 0)}


def run_exact(mech: Stewart63) -> dict:
    t = time.perf_counter()
    topo = ex.topology(mech, W, LO, HI)
    t_topo = time.perf_counter() - t
    z = ex.z_extent(mech, W, LO, HI)
    vol, info = ex.volume(mech, W, LO, HI, tol=1e-10, return_details=True)
    return {"time": time.perf_counter() - t, "topology_time": t_topo, "volume": vol, "error": info["error"],
            "z": z, "counts": (len(topo["points"]), len(topo["lines"]), len(topo["surfaces"])),
            "evaluations": info["evaluations"]}


def run_sampling(mech: Stewart63, target_rel: float, seed: int = 0, chunk: int = 1_000_000) -> dict:
    t = time.perf_counter()
    rng = np.random.default_rng(seed)
    xlo, xhi, _, _ = ex.extent(mech, W, (1.0, 0.0, 0.0), LO, HI)
    ylo, yhi, _, _ = ex.extent(mech, W, (0.0, 1.0, 0.0), LO, HI)
    zlo, zhi = ex.z_extent(mech, W, LO, HI)
    lo_b, hi_b = np.array([xlo, ylo, zlo]), np.array([xhi, yhi, zhi])
    box = float(np.prod(hi_b - lo_b))
    pilot = rng.uniform(lo_b, hi_b, (200_000, 3))
    p = float(np.mean(ex.is_inside(mech, W, pilot, LO, HI)))
    n = int(math.ceil((1.0 - p) / (p * target_rel**2)))
    hits, done = 0, 0
    while done < n:
        m = min(chunk, n - done)
        pts = rng.uniform(lo_b, hi_b, (m, 3))
        hits += int(np.count_nonzero(ex.is_inside(mech, W, pts, LO, HI)))
        done += m
    frac = hits / n
    return {"time": time.perf_counter() - t, "volume": box * frac,
            "stderr": box * math.sqrt(frac * (1 - frac) / n), "n": n, "box": box}


def _solve_ray(s: np.ndarray, cons: list, x0: np.ndarray):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return minimize(lambda u: -(s @ (u - U0)), x0, jac=lambda u: -s, constraints=cons,
                        method="SLSQP", options={"maxiter": 200, "ftol": 1e-12})


def _ok(res, ineq) -> bool:
    return bool(res.success) and float(np.min(ineq(res.x))) >= -1e-7 and res.x[2] >= -1e-9


def run_ray_sweep(mech: Stewart63, n_planes: int, n_rays: int) -> dict:
    """Thesis plane-by-plane ray sweep (see module docstring)."""
    t = time.perf_counter()
    c = ex.shell_centres(mech, W)

    def legs_and_jac(u):
        d = u - c
        length = np.linalg.norm(d, axis=1)
        return length, d / length[:, None]

    def ineq(u):
        length, _ = legs_and_jac(u)
        return np.concatenate([length - LO, HI - length])

    def ineq_jac(u):
        _, jac = legs_and_jac(u)
        return np.vstack([jac, -jac])

    thetas = np.arange(n_planes) * (2.0 * math.pi / 3.0) / n_planes
    psis = np.linspace(-0.5 * math.pi, 0.5 * math.pi, n_rays)
    moments, zmin, zmax, solves, failures = [], np.inf, -np.inf, 0, 0
    for th in thetas:
        horiz = np.array([math.cos(th), math.sin(th), 0.0])
        plane_n = np.array([-math.sin(th), math.cos(th), 0.0])  # eq. (3.11): y - x tan(theta) = 0
        x0 = U0.copy()
        rho, zz = [], []
        for psi in psis:
            s = math.cos(psi) * horiz + np.array([0.0, 0.0, math.sin(psi)])
            ray_n = -math.sin(psi) * horiz + np.array([0.0, 0.0, math.cos(psi)])
            cons = [
                {"type": "eq", "fun": lambda u, a=plane_n: np.array([a @ (u - U0)]), "jac": lambda u, a=plane_n: a[None, :]},
                {"type": "eq", "fun": lambda u, a=ray_n: np.array([a @ (u - U0)]), "jac": lambda u, a=ray_n: a[None, :]},
                {"type": "ineq", "fun": ineq, "jac": ineq_jac},
                # the "up" mode (platform above the base): without it a downward ray can
                # run through the empty gap into the mirror-image workspace below z = 0
                {"type": "ineq", "fun": lambda u: np.array([u[2]]), "jac": lambda u: np.array([[0.0, 0.0, 1.0]])},
            ]
            res = _solve_ray(s, cons, x0)
            solves += 1
            if not _ok(res, ineq):  # retry cold, from just off the radiating point
                res = _solve_ray(s, cons, U0 + 0.1 * s)
                solves += 1
                if not _ok(res, ineq):
                    failures += 1
            x0 = res.x
            rho.append(float(horiz @ res.x))
            zz.append(float(res.x[2]))
        rho_a, z_a = np.array(rho), np.array(zz)
        zmin, zmax = min(zmin, z_a.min()), max(zmax, z_a.max())
        # int rho^2/2 dz along the polyline (frustums), bottom (axis) -> top (axis)
        r1, r2, dz = rho_a[:-1], rho_a[1:], np.diff(z_a)
        # (counter-clockwise in the (rho, z) half-plane: Green's theorem gives int int rho drho dz)
        moments.append(float(np.sum(dz * (r1 * r1 + r1 * r2 + r2 * r2) / 6.0)))
    vol = 3.0 * float(np.sum(moments)) * (2.0 * math.pi / 3.0) / n_planes
    return {"time": time.perf_counter() - t, "volume": vol, "z": (zmin, zmax), "solves": solves,
            "failures": failures, "n_planes": n_planes, "n_rays": n_rays}


def exact_ray_volume(mech: Stewart63, n_planes: int, n_rays: int) -> float:
    """The same swept-polyline volume with exact first exits on the same rays (bisection on membership).

    Separates the sweep's discretization error from its optimizer's error.
    """
    thetas = np.arange(n_planes) * (2.0 * math.pi / 3.0) / n_planes
    psis = np.linspace(-0.5 * math.pi, 0.5 * math.pi, n_rays)
    total = 0.0
    for th in thetas:
        horiz = np.array([math.cos(th), math.sin(th), 0.0])
        s = np.cos(psis)[:, None] * horiz + np.sin(psis)[:, None] * np.array([0.0, 0.0, 1.0])
        a, b = np.zeros(n_rays), np.full(n_rays, 1e-3)
        while np.any(inside := ex.is_inside(mech, W, U0 + b[:, None] * s, LO, HI)):  # march out to bracket
            a = np.where(inside, b, a)
            b = np.where(inside, b + 0.05, b)
        for _ in range(55):
            mid = 0.5 * (a + b)
            ok = ex.is_inside(mech, W, U0 + mid[:, None] * s, LO, HI)
            a, b = np.where(ok, mid, a), np.where(ok, b, mid)
        pts = U0 + a[:, None] * s
        r, z = pts @ horiz, pts[:, 2]
        total += float(np.sum(np.diff(z) * (r[:-1] ** 2 + r[:-1] * r[1:] + r[1:] ** 2) / 6.0))
    return 3.0 * total * (2.0 * math.pi / 3.0) / n_planes


# ---------------------------------------------------------------------------------------------

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one coarse ray sweep and a 3e-3 sampling target")
    ap.add_argument("--no-tracer", action="store_true", help="skip the tracer run")
    args = ap.parse_args(argv)
    mech = Stewart63()

    ref = run_exact(mech)
    v_ref, (zlo, zhi) = ref["volume"], ref["z"]
    print(f"exact reference (arc slices + quad):  V = {v_ref:.10f} (+- {ref['error']:.1e})   "
          f"z = [{zlo:.10f}, {zhi:.10f}]   points/lines/surfaces {ref['counts']}   "
          f"{ref['time']:.2f} s ({ref['evaluations']} slices; topology {ref['topology_time']:.2f} s)")

    rows = []
    if not args.no_tracer:
        tr = run_tracer(mech)
        rows.append(("tracer", tr["time"], tr["volume"], tr["z"], f"{tr['counts']} {tr['slices']} slices, "
                     f"{tr['reused']} from templates, "
                     f"cpu {tr['cpu']:.2f} s, topology {tr['topology_time']:.2f} s"))
    target = 3e-3 if args.quick else 1e-3
    sp = run_sampling(mech, target)
    rows.append(("dense sampling", sp["time"], sp["volume"], None,
                 f"n = {sp['n']:,}, std err {sp['stderr'] / v_ref:.1e} rel, no topology"))
    sweeps = [(12, 46)] if args.quick else [(12, 46), (24, 91), (48, 181)]
    for n_p, n_r in sweeps:
        rs = run_ray_sweep(mech, n_p, n_r)
        v_rays = exact_ray_volume(mech, n_p, n_r)
        rows.append((f"ray sweep {n_p}x{n_r}", rs["time"], rs["volume"], rs["z"],
                     f"{rs['solves']} SLSQP solves, {rs['failures']} failed; exact exits on these rays: "
                     f"{(v_rays - v_ref) / v_ref:.2e} rel; no lines"))

    print(f"\n{'method':<22}{'time s':>9}{'volume':>16}{'vol rel err':>13}{'z_min err':>11}{'z_max err':>11}   notes")
    for name, dt, vol, z, note in rows:
        ze = ("-", "-") if z is None else (f"{z[0] - zlo:.1e}", f"{z[1] - zhi:.1e}")
        print(f"{name:<22}{dt:>9.2f}{vol:>16.8f}{(vol - v_ref) / v_ref:>13.2e}{ze[0]:>11}{ze[1]:>11}   {note}")
    if not args.no_tracer:
        t_tr, err_tr = rows[0][1], abs(rows[0][2] - v_ref) / v_ref
        print()
        for name, dt, vol, _, _ in rows[1:]:
            err = abs(vol - v_ref) / v_ref
            print(f"tracer vs {name:<20} time ratio {t_tr / dt:7.2f}   error ratio {err_tr / err if err else float('inf'):9.2e}")
        ok = t_tr < GOAL_SECONDS
        print(f"\ngoal: whole fixed-orientation topology + volume of A[0,0,0] in < {GOAL_SECONDS:.0f} s on one core: "
              f"{'MET' if ok else 'NOT MET'} ({t_tr:.2f} s wall; {rows[0][4].split('slices, ')[1]})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
