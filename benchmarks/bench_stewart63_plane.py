"""Benchmark: the 6-3 Stewart platform's reachable section in the vertical plane theta = 0.

Thesis chapter 3, section 3.4 and Appendix B, in the thesis's reading: the
platform rotates about the y axis only (alpha = gamma = 0, beta free), the
working point moves in the (x, z) plane (y = 0), legs in [8, 15].

Two methods, in one run:

* **tracer** -- ``map_workspace(Deduplicated(vertical_plane(FixedIntermediate(
  Stewart63(), [0, 0], indices=[0, 2]), 0)))``: the closed CCW boundary in
  (rho, z) = (x, z);
* **ray sweep** (the thesis's method) -- radiating point ``u0 = (0, 7.804)``;
  rays over the full circle, on each ray SLSQP maximizes ``t`` over ``(t, beta)``
  with ``(x, z) = u0 + t (cos psi, sin psi)`` and all legs in [8, 15],
  warm-started from the previous ray.  Two sweeps: "ccw" starts straight down
  and turns counter-clockwise (the thesis's upward sweep on the x > 0 side),
  "cw" starts straight up and turns clockwise (the thesis's downward sweep on
  the x > 0 side).  A *jump* is a change of beta > 20 deg or of t by more than
  ``0.3 + 3 t dpsi`` between successive rays; on an infeasible result or a jump
  the ray is re-solved cold from ``(t, beta) = (0.1, 0)`` and the larger
  feasible ``t`` kept (the jump count is after that retry).

Accuracy, measured independently of both methods by a multi-start SLSQP
*push-out* (starts at beta in [-pi, pi) every 30 deg plus the point's own beta):

The same branch guard (see ``GUARD_K``) is imposed in every SLSQP problem.

* ray sweep: per ray point, how much further along its ray a point is still
  reachable (the global maximum of the ray problem minus the sweep's value):
  this measures the missed global optima -- the "near-global" boundary the
  thesis's sweep fell into (Appendix B);
* tracer: at ~100 boundary vertices, how far along the local outward normal
  (``curves[b.curve].normals``) the point can be pushed, in a window of
  ``PUSH_WINDOW`` (a line along the normal may re-enter the region across a
  bay further out; that is not an error).

Also: the largest distance of each polygon's vertices from the other method's
boundary (ray sweeps: from the tracer's polyline; tracer: from the finest ray
polygon), the shoelace areas, and the time ratios.

Run ``PYTHONPATH=. python benchmarks/bench_stewart63_plane.py`` (about 1-2
minutes), ``--quick`` (< 30 s: 72 rays only, fewer checks) or ``--fine`` (adds
1440 rays).  Threads are limited to one core.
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

from tracer.mechanisms import Stewart63  # noqa: E402

LO, HI = 8.0, 15.0
U0 = np.array([0.0, 7.804])
T_MAX = 30.0  #: upper bound of t on a ray (far outside the workspace)
PUSH_WINDOW = 1.0  #: tracer push-out: search s in [0, PUSH_WINDOW] along the normal
FEAS_TOL = 1e-7
#: Assembly-branch guard ``z - GUARD_K sin(beta) >= 0``.  The configuration space
#: (x, z, beta) has two components, the one through u0 and its mirror image
#: (x, -z, -beta) below the base; their projections overlap near z = 0, so without
#: a guard a multi-start "push-out" can land in the mirror (e.g. straight down from
#: (0, 2.65) to (0, -12.96)).  The guard is odd under the mirror and, on a 0.1 x 3 deg
#: grid of the whole configuration space, >= 2.56 on the u0 component and <= -2.56 on
#: the mirror, so it never binds on either: it only selects the branch.
GUARD_K = 3.0
START_BETAS = np.linspace(-math.pi, math.pi, 12, endpoint=False)

MECH = Stewart63()


# --- the line problem: maximize s with p + s d reachable ------------------------------------

def _legs(p: np.ndarray, d: np.ndarray, s: float, beta: float):
    xz = p + s * d
    u = np.array([xz[0], 0.0, xz[1]])
    w = np.array([0.0, beta, 0.0])
    v, dv_du, dv_dw = MECH.inputs_with_jacobian(u, w)
    dv_ds = dv_du[:, 0] * d[0] + dv_du[:, 2] * d[1]
    return v, np.column_stack([dv_ds, dv_dw[:, 1]])


def _cons(p, d):
    def fun(q):
        v, _ = _legs(p, d, q[0], q[1])
        z = p[1] + q[0] * d[1]
        return np.concatenate([v - LO, HI - v, [z - GUARD_K * math.sin(q[1])]])

    def jac(q):
        _, j = _legs(p, d, q[0], q[1])
        return np.vstack([j, -j, [d[1], -GUARD_K * math.cos(q[1])]])

    return [{"type": "ineq", "fun": fun, "jac": jac}], fun


def solve_line(p, d, s0, beta0, s_lo=0.0, s_hi=T_MAX):
    """Local SLSQP max of ``s`` from ``(s0, beta0)``; returns ``(s, beta, feasible)``."""
    cons, fun = _cons(p, d)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(lambda q: -q[0], np.array([s0, beta0]), jac=lambda q: np.array([-1.0, 0.0]),
                       constraints=cons, bounds=[(s_lo, s_hi), (-4 * math.pi, 4 * math.pi)],
                       method="SLSQP", options={"maxiter": 200, "ftol": 1e-12})
    ok = float(np.min(fun(res.x))) >= -FEAS_TOL
    return float(res.x[0]), float(res.x[1]), ok


def push_out(p, d, s_here, beta_here, s_hi=T_MAX):
    """Largest feasible ``s`` from multi-start SLSQP, minus ``s_here`` (>= 0)."""
    best = s_here
    for b in [beta_here, *START_BETAS]:
        s, _, ok = solve_line(p, d, s_here, b, s_lo=0.0, s_hi=s_hi)
        if ok and s > best:
            best = s
    return best - s_here


# --- geometry helpers -----------------------------------------------------------------------

def shoelace(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def dist_to_polyline(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance of each point to the closed polyline ``poly``."""
    a = poly
    b = np.roll(poly, -1, axis=0)
    ab = b - a
    l2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    out = np.empty(len(pts))
    for k, q in enumerate(pts):
        t = np.clip(np.einsum("ij,ij->i", q - a, ab) / l2, 0.0, 1.0)
        c = a + t[:, None] * ab
        out[k] = float(np.sqrt(np.min(np.einsum("ij,ij->i", q - c, q - c))))
    return out


# --- methods --------------------------------------------------------------------------------

def run_tracer():
    import tracer
    from tracer.tasks.dedup import Deduplicated
    from tracer.tasks.slices import vertical_plane
    from tracer.tasks.task import FixedIntermediate

    t = time.perf_counter()
    form = Deduplicated(vertical_plane(FixedIntermediate(Stewart63(), [0.0, 0.0], indices=[0, 2]), 0.0))
    wmap = tracer.map_workspace(form)
    dt = time.perf_counter() - t
    poly = wmap.boundary_polyline()
    # vertices with outward normals and beta, in boundary order
    pts, nrm, beta = [], [], []
    for b in wmap.boundary:
        c = wmap.curves[b.curve]
        i0, i1 = b.indices(c.n_points)
        idx = range(i0, i1 + 1) if i0 <= i1 else range(i0, i1 - 1, -1)
        for i in idx:
            pts.append(c.r[i])
            nrm.append(c.normals[i])
            beta.append(c.w[i, 1])
    return {"time": dt, "wmap": wmap, "poly": poly[:-1] if np.allclose(poly[0], poly[-1]) else poly,
            "area_hermite": wmap.area(), "pts": np.array(pts), "normals": np.array(nrm), "beta": np.array(beta),
            "status": wmap.boundary_status}


def run_ray_sweep(n_rays: int, direction: str) -> dict:
    """Thesis ray sweep, full circle, warm-started from the previous ray."""
    t0 = time.perf_counter()
    dpsi = 2.0 * math.pi / n_rays
    if direction == "ccw":
        psis = -0.5 * math.pi + dpsi * np.arange(n_rays)
    else:
        psis = 0.5 * math.pi - dpsi * np.arange(n_rays)
    s_prev, b_prev = 0.1, 0.0
    ts, bs, fails, jumps = [], [], 0, 0
    for k, psi in enumerate(psis):
        d = np.array([math.cos(psi), math.sin(psi)])
        s, b, ok = solve_line(U0, d, s_prev, b_prev)
        jumped = k > 0 and (abs(b - b_prev) > math.radians(20.0) or abs(s - s_prev) > 0.3 + 3.0 * s_prev * dpsi)
        if not ok or jumped:  # retry cold from just off the radiating point (level platform); keep the better
            s2, b2, ok2 = solve_line(U0, d, 0.1, 0.0)
            if ok2 and (not ok or s2 > s):
                s, b, ok = s2, b2, ok2
            fails += 0 if ok else 1
        if k and (abs(b - b_prev) > math.radians(20.0) or abs(s - s_prev) > 0.3 + 3.0 * s_prev * dpsi):
            jumps += 1
        ts.append(s)
        bs.append(b)
        s_prev, b_prev = s, b
    dt = time.perf_counter() - t0
    ts, bs = np.array(ts), np.array(bs)
    pts = U0 + ts[:, None] * np.column_stack([np.cos(psis), np.sin(psis)])
    order = np.argsort(np.mod(psis, 2 * math.pi))  # CCW polygon
    return {"time": dt, "psis": psis, "t": ts, "beta": bs, "pts": pts, "poly": pts[order],
            "fails": fails, "jumps": jumps, "n": n_rays, "dir": direction}


def check_rays(rs: dict, every: int = 1) -> tuple[float, float, int]:
    """Multi-start push-out along each (every-th) ray: (max improvement, its psi in deg, rays checked)."""
    worst, at, n = 0.0, float("nan"), 0
    for k in range(0, rs["n"], every):
        d = np.array([math.cos(rs["psis"][k]), math.sin(rs["psis"][k])])
        gain = push_out(U0, d, rs["t"][k], rs["beta"][k])
        n += 1
        if gain > worst:
            worst, at = gain, math.degrees(rs["psis"][k])
    return worst, at, n


def check_tracer(tr: dict, n_samples: int) -> tuple[float, np.ndarray, int]:
    """Multi-start push-out along the outward normal at ~n_samples boundary vertices."""
    pts, nrm, beta = tr["pts"], tr["normals"], tr["beta"]
    idx = np.unique(np.linspace(0, len(pts) - 1, n_samples).round().astype(int))
    worst, at = 0.0, pts[idx[0]]
    for i in idx:
        d = nrm[i] / np.linalg.norm(nrm[i])
        gain = push_out(pts[i], d, 0.0, beta[i], s_hi=PUSH_WINDOW)
        if gain > worst:
            worst, at = gain, pts[i]
    return worst, at, len(idx)


# --------------------------------------------------------------------------------------------

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="72 rays only, every 2nd ray and 40 tracer points checked")
    ap.add_argument("--fine", action="store_true", help="add 1440-ray sweeps (push-out on every 4th ray)")
    args = ap.parse_args(argv)

    load0 = os.getloadavg()
    print(f"machine load (1/5/15 min) at start: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}   cpus: {os.cpu_count()}")

    tr = run_tracer()
    print(f"tracer: {len(tr['pts'])} boundary vertices, {len(tr['wmap'].boundary)} pieces, "
          f"boundary status {tr['status'] or 'closed'}, area (Hermite) {tr['area_hermite']:.6f}")

    sizes = [72] if args.quick else [72, 360]
    if args.fine:
        sizes.append(1440)
    sweeps = [run_ray_sweep(n, dr) for n in sizes for dr in ("ccw", "cw")]

    t_chk = time.perf_counter()
    n_tr = 40 if args.quick else 100
    tr_push, tr_push_at, tr_checked = check_tracer(tr, n_tr)
    finest = max(sweeps, key=lambda r: r["n"])
    tr_dist = float(np.max(dist_to_polyline(tr["pts"], finest["poly"])))
    rows = [("tracer", tr["time"], tr_push, f"{tr_checked} pts, window {PUSH_WINDOW:g}", tr_dist,
             f"to ray {finest['n']} {finest['dir']}", shoelace(tr["poly"]), "")]
    for rs in sweeps:
        every = {72: 2 if args.quick else 1, 360: 1, 1440: 4}[rs["n"]]
        push, at, n_chk = check_rays(rs, every)
        dist = float(np.max(dist_to_polyline(rs["pts"], tr["poly"])))
        note = f"{rs['jumps']} jumps, {rs['fails']} failed"
        rows.append((f"rays {rs['n']} {rs['dir']}", rs["time"], push,
                     f"{n_chk} rays, worst at psi {at:.0f}" if push > 0 else f"{n_chk} rays", dist,
                     "to tracer", shoelace(rs["poly"]), note))
    t_chk = time.perf_counter() - t_chk

    print(f"\n{'method':<16}{'time s':>8}{'max push-out':>14}  {'(checked)':<27}{'max dist':>10}  "
          f"{'(to)':<16}{'area':>12}{'t_tracer/t':>12}  notes")
    for name, dt, push, chk, dist, to, area, note in rows:
        ratio = tr["time"] / dt
        print(f"{name:<16}{dt:>8.3f}{push:>14.2e}  {chk:<27}{dist:>10.2e}  {to:<16}{area:>12.5f}{ratio:>12.2f}  {note}")
    print(f"\ntracer area: Hermite {tr['area_hermite']:.6f}, shoelace of its polyline {rows[0][6]:.6f}")
    print(f"tracer worst push-out at (x, z) = ({tr_push_at[0]:.4f}, {tr_push_at[1]:.4f})")
    print(f"accuracy checks took {t_chk:.1f} s (not in the method times)")
    load1 = os.getloadavg()
    print(f"machine load (1/5/15 min) at end: {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
