"""The z extent of a 3-D map: the set's lowest and highest points, and the lines' and surfaces' extremes.

The volume integrates slices between the z values where a slice's topology
can change: the set's z range (:func:`z_range`, on the home side of the base
plane), the extremes of its lines (:func:`line_extremes`) and of the limit
surfaces inside it (:func:`surface_poles`).  Each is an SLSQP optimum,
accepted only where it holds every limit (and, for the range, the home side).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from tracer.base.result import MapCurve
from tracer.core.standard_form import StandardForm
from tracer.topology.seed import LastEvaluation
from tracer.topology.slsqp import minimize_slsqp

__all__ = ["home_side", "line_extremes", "surface_poles", "z_range"]


def _limit_constraints(form: StandardForm, last: LastEvaluation | None = None) -> dict:
    """The SLSQP constraint ``lo <= g(z) <= hi`` (each point evaluated once, through ``last``)."""
    lo_mask, hi_mask = np.isfinite(form.lo), np.isfinite(form.hi)
    last = last or LastEvaluation(form)
    return {
        "type": "ineq",
        "fun": lambda z: np.concatenate([last(z).g[lo_mask] - form.lo[lo_mask],
                                         form.hi[hi_mask] - last(z).g[hi_mask]]),
        "jac": lambda z: np.vstack([last(z).dg[lo_mask], -last(z).dg[hi_mask]]),
    }


def _extreme_z(form: StandardForm, starts: list[np.ndarray], sign: float,
               side: tuple[float, float] | None = None) -> tuple[float, np.ndarray]:
    """Minimize ``sign * z`` over the feasible set (SLSQP, several starts).

    ``side = (s, z_b)`` keeps ``s * (z - z_b) >= 0`` (the home side of the base plane): an optimizer may
    otherwise step over the gap to the mirror image, a separate component.
    """
    last = LastEvaluation(form)
    cons = [_limit_constraints(form, last)]
    if side is not None:
        s_side, z_b = side
        cons.append({"type": "ineq", "fun": lambda z: np.array([s_side * (last(z).r[2] - z_b)]),
                     "jac": lambda z: s_side * last(z).dr[2][None]})
    best_val, best_z = np.inf, starts[0]
    for z0 in starts:
        if side is not None and side[0] * (form.evaluate(z0).r[2] - side[1]) < 0.0:
            continue
        res = minimize(lambda z: sign * last(z).r[2], z0, jac=lambda z: sign * last(z).dr[2],
                       constraints=cons, method="SLSQP", options={"maxiter": 200, "ftol": 1e-14})
        ev = form.evaluate(res.x)
        # SLSQP may stop beyond an inequality it was given: the side of the base plane is tested here too
        # (a start that ran to the mirror image below the base gave the home side's bottom at z = -5.13)
        on_side = side is None or side[0] * (float(ev.r[2]) - side[1]) >= -1e-9 * (1.0 + abs(side[1]))
        if form.violation(ev.g) <= 1e-9 and on_side and sign * ev.r[2] < best_val:
            best_val, best_z = sign * float(ev.r[2]), res.x
    return sign * best_val, best_z


def home_side(form: StandardForm, r0: np.ndarray) -> tuple[float, float] | None:
    """``(s, z_b)``: the side of the base plane the point ``r0`` lies on (``s = 1`` above every base joint at
    ``z_b``, ``-1`` below them), or ``None`` (no 3-D base joints, or ``r0`` between their heights)."""
    joints = np.asarray(getattr(getattr(form, "mechanism", None), "base", np.zeros((0, 3))), float)
    if joints.ndim != 2 or joints.shape[1] != 3 or not joints.shape[0]:
        return None
    if r0[2] > float(joints[:, 2].max()):
        return 1.0, float(joints[:, 2].max())
    if r0[2] < float(joints[:, 2].min()):
        return -1.0, float(joints[:, 2].min())
    return None


def z_range(form: StandardForm, starts: list[np.ndarray],
            side: tuple[float, float] | None = None) -> tuple[float, float, np.ndarray, np.ndarray]:
    """Lowest and highest output z of the whole set (not only on the axis).

    With ``side`` (see :func:`home_side`) the extremes are those of the home side of the base plane; an extreme
    on the plane itself means the set crosses it there (one component), and the search goes on beyond.
    """
    lo, z_lo = _extreme_z(form, starts, 1.0, side)
    hi, z_hi = _extreme_z(form, starts, -1.0, side)
    if side is not None and np.isfinite(lo) and np.isfinite(hi):
        s_side, z_b = side
        tol = 1e-7 * max(1.0, abs(z_b), hi - lo)
        if s_side > 0 and lo - z_b <= tol:
            # the set crosses the base plane (one component): its lowest point lies beyond it
            val, arg = _extreme_z(form, [z_lo], 1.0)
            if val < lo:
                lo, z_lo = val, arg
        elif s_side < 0 and z_b - hi <= tol:
            val, arg = _extreme_z(form, [z_hi], -1.0)
            if val > hi:
                hi, z_hi = val, arg
    return lo, hi, z_lo, z_hi


def line_extremes(form: StandardForm, line: MapCurve) -> tuple[float, float]:
    """The lowest and highest z of a line; an extreme between two traced points is solved exactly.

    A slice's area has a singularity where it passes a line's top or bottom (two curves of the slice become
    tangent and a pair of corners appears); the traced polyline's extreme lies below the true one by up to
    the chord tolerance, and a break there leaves the singularity inside a quadrature interval.  SLSQP
    maximizes (minimizes) z with the line's limits held at their bounds, from the traced extreme.
    """
    r = line.r
    out = [float(r[:, 2].min()), float(r[:, 2].max())]
    n = r.shape[0]
    idx = list(line.active.indices)
    if n < 3 or not idx:
        return out[0], out[1]
    targets = line.active.targets(form.lo, form.hi)
    last = LastEvaluation(form)
    eq = {"type": "eq", "fun": lambda z: last(z).g[idx] - targets, "jac": lambda z: last(z).dg[idx]}
    cons = [_limit_constraints(form, last), eq] + ([{"type": "eq", "fun": lambda z: last(z).h,
                                                     "jac": lambda z: last(z).dh}] if form.m else [])
    for j, (k, sign) in enumerate(((int(np.argmin(r[:, 2])), 1.0), (int(np.argmax(r[:, 2])), -1.0))):
        if k in (0, n - 1):
            continue  # at an end point (a corner): exact already
        res = minimize(lambda z: sign * last(z).r[2], line.z[k], jac=lambda z: sign * last(z).dr[2],
                       constraints=cons, method="SLSQP", options={"maxiter": 50, "ftol": 1e-14})
        ev = form.evaluate(res.x)
        zz = float(ev.r[2])
        # the same piece of the line: near the traced extreme, every limit held, the line's at their bounds
        near = float(np.linalg.norm(ev.r - r[k])) <= 4.0 * float(np.max(np.linalg.norm(np.diff(r, axis=0), axis=1)))
        if (near and form.violation(ev.g) <= 1e-9 and float(np.max(np.abs(ev.g[idx] - targets))) <= 1e-9
                and sign * (zz - out[j]) <= 0.0):
            out[j] = zz
    return out[0], out[1]


def surface_poles(form: StandardForm, lines: list[MapCurve], starts: list[np.ndarray], z_lo: float,
                   z_hi: float) -> list[float]:
    """The z extremes of limit surfaces that lie inside the set: where a slice's area has a kink.

    At the top or bottom of a surface inside the set (a leg's inner sphere whose pole lies within every other
    shell) a closed curve of the slice appears or vanishes, and the area's derivative jumps there.  For each
    limit at each bound, SLSQP finds the highest and lowest point of its level set (the other limits free)
    from points on it near the task's starts and the lines on it; an extreme that keeps every other limit
    strictly within its bounds is a break.  (An extreme of the surface piece on its rim is a line's extreme,
    a break already.)
    """
    from tracer.topology.loops import on_limit

    out: list[float] = []
    span = np.where(np.isfinite(form.hi - form.lo), form.hi - form.lo, 1.0)
    last = LastEvaluation(form)  # SLSQP asks for values and gradients at each point in turn
    for i in range(form.p):
        for side in (0, 1):
            bound = form.hi[i] if side else form.lo[i]
            if not np.isfinite(bound):
                continue
            seeds = list(starts)
            for c in lines:
                if (i, side) in zip(c.active.indices, c.active.sides) and c.n_points:
                    seeds.append(c.z[c.n_points // 2])
            def values(z: np.ndarray, out: np.ndarray, i: int = i, b: float = bound) -> None:
                ev = last(z)
                out[0] = ev.g[i] - b
                out[1:1 + form.m] = ev.h

            def normals(z: np.ndarray, out: np.ndarray, i: int = i) -> None:
                ev = last(z)
                out[0] = ev.dg[i]
                out[1:1 + form.m] = ev.dh

            on = []
            for z0 in seeds[:4]:
                z = on_limit(form, i, side, z0)
                if z is not None:
                    on.append(z)
                if len(on) >= 2:
                    break
            for sign in (1.0, -1.0):
                for z0 in on:
                    with np.errstate(all="ignore"):
                        res = minimize_slsqp(lambda z, s=sign: s * float(last(z).r[2]),
                                             lambda z, s=sign: s * last(z).dr[2], values, normals, z0,
                                             meq=1 + form.m, m=1 + form.m, maxiter=60, ftol=1e-13)
                    if not np.all(np.isfinite(res.x)):
                        continue
                    ev = form.evaluate(res.x)
                    if not np.all(np.isfinite(ev.g)) or abs(ev.g[i] - bound) > 1e-9 * (1.0 + abs(bound)):
                        continue
                    slack = np.minimum(ev.g - form.lo, form.hi - ev.g) / np.maximum(span, 1e-300)
                    slack[i] = np.inf
                    zz = float(ev.r[2])
                    if float(np.min(slack)) > 1e-6 and z_lo < zz < z_hi:
                        out.append(zz)
                        break
    return out
