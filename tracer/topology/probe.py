"""Global probes: multi-start ray problems that find every sheet reaching the boundary.

A projection's boundary may switch from one sheet of configurations to
another where the two cross in output space without sharing a configuration
(the 6-3 platform's free-orientation sections, thesis Appendix B).  Such a
sheet is not reached from the seed through events, so the map seeds it:
on a fan of rays from the radiating point the ray problem (Problem (i)) is
solved from many starts -- the previous ray's optimum and configurations
with random angles -- and the best feasible optimum of each ray is a point
of the global boundary.  Probe points the traced curves do not explain seed
new curves; afterwards every probe point must lie on the walked boundary
(`probe_gaps`), an independent check of the walk.

`push_out` is the matching local test of one boundary point: how far along
its outward normal a multi-start optimization still finds a reachable point.
"""

from __future__ import annotations

import logging
import math
import warnings
from typing import Sequence

import numpy as np
from scipy.optimize import minimize

from tracer.base.errors import InvalidInputError
from tracer.geometry.polygons import inside, polyline_distance
from tracer.topology.seed import LastEvaluation, Radiating, SeedPoint, _limit_constraints, _polish, active_set_of
from tracer.core.standard_form import StandardForm
from tracer.topology.slsqp import minimize_slsqp
from tracer.base.reading import DEFAULT_PROBE_RAYS
from tracer.core.standard_form import periods_of

__all__ = ["angle_mask", "random_starts", "farthest_seed", "probe_boundary", "push_out", "probe_gaps",
           "nearest_reachable"]

logger = logging.getLogger(__name__)

_FEASIBLE = 1e-7


def angle_mask(form: StandardForm) -> np.ndarray:
    """Which variables of ``z`` are angles (the mechanism's ``angle_names``), a boolean array."""
    mech = getattr(form, "mechanism", None)
    names = set(getattr(mech, "angle_names", ()) or ())
    return np.array([n in names for n in form.z_names], dtype=bool)


def random_starts(form: StandardForm, z_ref: np.ndarray, n: int, rng: np.random.Generator) -> list[np.ndarray]:
    """``n`` starting configurations: ``z_ref`` with its angle variables drawn uniformly in [-pi, pi).

    Variables that are not angles keep their values (the ray equality moves
    them); a form without angle variables gets small relative perturbations.
    A periodic variable (a joint that turns fully) is drawn over one period
    about its value in ``z_ref``.
    """
    z_ref = np.asarray(z_ref, float)
    mask = angle_mask(form)
    per = periods_of(form, z_ref.size)
    turning = np.zeros(z_ref.size, bool) if per is None else per > 0.0
    out = []
    for _ in range(n):
        z = z_ref.copy()
        if mask.any():
            z[mask] = rng.uniform(-math.pi, math.pi, int(mask.sum()))
        elif not turning.any():
            z = z + rng.normal(0.0, 0.1, z.size) * (1.0 + np.abs(z))
        if turning.any():  # a variable that turns fully: anywhere in a turn about its reference value
            z[turning] = z_ref[turning] + per[turning] * rng.uniform(-0.5, 0.5, int(turning.sum()))
        out.append(z)
    return out


def _ray_problem(form: StandardForm, r0: np.ndarray, d: np.ndarray, start: np.ndarray, t0: float,
                 t_max: float = math.inf) -> tuple[np.ndarray, float] | None:
    """SLSQP on Problem (i) from one start (``t <= t_max``); the optimum if feasible.

    The variables are ``x = (z, t)``; the equalities ``h`` and the ray ``R(z) = r0 + t d`` are one
    block, the limits (and ``t <= t_max``) the other, both filled from one evaluation per point
    (:func:`tracer.topology.slsqp.minimize_slsqp`: scipy's SLSQP kernel without its wrapper).
    """
    n = form.N
    last = LastEvaluation(form)
    lo_mask, hi_mask = np.isfinite(form.lo), np.isfinite(form.hi)
    # every limit finite (the usual case): whole arrays, no masked copies (the same values)
    lo_sel = slice(None) if lo_mask.all() else lo_mask
    hi_sel = slice(None) if hi_mask.all() else hi_mask
    lo, hi = form.lo[lo_mask], form.hi[hi_mask]
    capped = math.isfinite(t_max)
    n_lo = int(lo_mask.sum())
    n_lim = n_lo + int(hi_mask.sum())
    n_h = form.m
    n_eq = form.m + form.k
    m = n_eq + n_lim + (1 if capped else 0)
    t_col = np.zeros(m)  #: the constraints' derivatives in t: -d for the ray, -1 for t <= t_max
    t_col[n_h:n_eq] = -d
    if capped:
        t_col[-1] = -1.0

    def values(x: np.ndarray, out: np.ndarray) -> None:
        ev = last(x[:n])
        out[:n_h] = ev.h
        out[n_h:n_eq] = ev.r - r0 - x[n] * d
        g = ev.g
        out[n_eq:n_eq + n_lo] = g[lo_sel] - lo
        out[n_eq + n_lo:n_eq + n_lim] = hi - g[hi_sel]
        if capped:
            out[-1] = t_max - x[n]

    def normals(x: np.ndarray, out: np.ndarray) -> None:
        ev = last(x[:n])
        out[:n_h, :n] = ev.dh
        out[n_h:n_eq, :n] = ev.dr
        out[n_eq:n_eq + n_lo, :n] = ev.dg[lo_sel]
        out[n_eq + n_lo:n_eq + n_lim, :n] = -ev.dg[hi_sel]
        if capped:
            out[-1, :n] = 0.0
        out[:, n] = t_col

    obj_jac = np.zeros(n + 1)
    obj_jac[n] = -1.0
    x_opt = minimize_slsqp(lambda x: -x[n], lambda x: obj_jac, values, normals, np.concatenate([start, [t0]]),
                           n_eq, m, maxiter=300, ftol=1e-12).x
    z, t = x_opt[:n], float(x_opt[n])
    ev = last(z)
    if not np.all(np.isfinite(x_opt)) or form.violation(ev.g) > _FEASIBLE:
        return None
    if ev.h.size and float(np.max(np.abs(ev.h))) > _FEASIBLE:
        return None
    if float(np.max(np.abs(ev.r - r0 - t * d))) > _FEASIBLE:
        return None
    return z, t


def farthest_seed(form: StandardForm, rad: Radiating, seed: SeedPoint, n_starts: int = 8,
                  rng_seed: int = 0) -> SeedPoint:
    """The seed's ray problem solved again from ``n_starts`` random-angle starts: its farthest optimum.

    The ray problem is not convex: at free orientation a point of the ray may be
    reached on several sheets of configurations, and the optimum found from the
    radiating configuration may be a local one, inside the workspace (its curve
    then fails the boundary-sign test at the first vertex, or bounds no face).
    An optimum farther along the ray than ``seed`` (by more than ``1e-7`` of the
    distance) replaces it; optima in another assembly mode (a task that does not
    bound its mode functions) are not taken.

    Examples
    --------
    >>> import numpy as np
    >>> from tracer.mechanisms import PlanarStewart
    >>> from tracer.tasks.task import Accessible
    >>> from tracer.topology.seed import radiating_point, seed_boundary
    >>> form = Accessible(PlanarStewart())
    >>> rad = radiating_point(form)
    >>> seed = seed_boundary(form, rad, np.array([1.0, 0.0]))
    >>> bool(abs(farthest_seed(form, rad, seed).distance - seed.distance) < 1e-9)
    True
    """
    if n_starts <= 0 or form.k != 2:
        return seed
    rng = np.random.default_rng(rng_seed)
    d = np.asarray(seed.direction, float)
    home_mode = form.mode(rad.z) if (not form.mode_indices and form.mode_selection == "home") else None
    best: tuple[np.ndarray, float] | None = None
    for z0 in random_starts(form, rad.z, int(n_starts), rng):
        with np.errstate(invalid="ignore", divide="ignore"):
            sol = _ray_problem(form, rad.r, d, z0, 0.0)
        if sol is None or (home_mode is not None and form.mode(sol[0]) != home_mode):
            continue
        if best is None or sol[1] > best[1]:
            best = sol
    if best is None or best[1] <= seed.distance + 1e-7 * max(1.0, abs(seed.distance)):
        return seed
    z, t = best
    with np.errstate(invalid="ignore", divide="ignore"):
        reached = _segment_reached(form, rad.r, d, seed.distance, t, z, rng)
    if not reached:
        # the farther optimum lies beyond a gap of the ray: another component's boundary, not this one's
        logger.info("seed: a start at random angles reaches %.6g along the ray, beyond a gap (another component)", t)
        return seed
    active = active_set_of(form, form.evaluate(z).g)
    z_p, t_p = _polish(form, z, t, active, rad.r, d)
    ev = form.evaluate(z_p)
    if form.violation(ev.g) > _FEASIBLE or t_p <= seed.distance:
        z_p, t_p = z, t
        ev = form.evaluate(z_p)
    logger.info("seed: a start at random angles reaches %.6g along the ray (the radiating configuration's optimum "
                "%.6g is a local one)", t_p, seed.distance)
    return SeedPoint(z_p, ev.r.copy(), active_set_of(form, ev.g, 1e-9) or active, t_p, d)


def _segment_reached(form: StandardForm, r0: np.ndarray, d: np.ndarray, t_near: float, t_far: float,
                     z_far: np.ndarray, rng: np.random.Generator, n: int = 12, n_starts: int = 3) -> bool:
    """Whether the outputs ``r0 + t d`` for ``t`` from ``t_far`` down to ``t_near`` (``n`` points) are all reached.

    Each point is solved from the previous point's configuration (continuation
    down the ray), then from ``n_starts`` random-angle starts.
    """
    cons_of = _limit_constraints(form, offset=0)
    z_prev = np.asarray(z_far, float)
    for t in np.linspace(t_far, t_near, n + 1)[1:]:
        r = r0 + t * d
        cons = cons_of + [{"type": "eq", "fun": lambda z, r=r: form.evaluate(z).r - r,
                           "jac": lambda z: form.evaluate(z).dr}]
        found = None
        for z0 in [z_prev] + random_starts(form, z_prev, n_starts, rng):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = minimize(lambda z, z0=z0: 0.5 * float((z - z0) @ (z - z0)), z0, jac=lambda z, z0=z0: z - z0,
                               constraints=cons, method="SLSQP", options={"maxiter": 100, "ftol": 1e-12})
            ev = form.evaluate(res.x)
            if np.all(np.isfinite(res.x)) and form.violation(ev.g) <= _FEASIBLE and \
                    float(np.max(np.abs(ev.r - r))) <= _FEASIBLE and (not ev.h.size or float(np.max(np.abs(ev.h))) <= _FEASIBLE):
                found = res.x
                break
        if found is None:
            return False
        z_prev = found
    return True


def probe_boundary(form: StandardForm, rad: Radiating, n_rays: int = DEFAULT_PROBE_RAYS, n_starts: int = 8, seed: int = 0,
                   first_direction: Sequence[float] = (1.0, 0.0)) -> list[SeedPoint]:
    """The global optimum of the ray problem on ``n_rays`` rays from the radiating point.

    Parameters
    ----------
    form : StandardForm
        A task with two outputs.
    rad : Radiating
        The radiating point and a configuration reaching it.
    n_rays : int
        Rays at equal angles, counter-clockwise from ``first_direction``.
    n_starts : int
        Random-angle starts per ray, besides the radiating configuration and
        the previous ray's optimum.
    seed : int
        Seed of the random starts (maps are deterministic).

    Returns
    -------
    list of SeedPoint
        One per ray that has a feasible optimum.

    Examples
    --------
    >>> from tracer.mechanisms import PlanarStewart
    >>> from tracer.tasks.task import Accessible
    >>> from tracer.topology.seed import radiating_point
    >>> form = Accessible(PlanarStewart())
    >>> pts = probe_boundary(form, radiating_point(form), n_rays=4, n_starts=2)
    >>> len(pts), all(p.distance > 0 for p in pts)
    (4, True)
    """
    if form.k != 2:
        raise InvalidInputError(f"probes need a task with 2 outputs, not {form.k}")
    if int(n_rays) < 1 or int(n_starts) < 0:
        raise InvalidInputError(f"probe rays {n_rays!r} must be >= 1 and starts {n_starts!r} >= 0")
    d0 = np.asarray(first_direction, float)
    phi0 = math.atan2(d0[1], d0[0])
    rng = np.random.default_rng(seed)
    out: list[SeedPoint] = []
    prev: np.ndarray | None = None
    prev_t = 0.0
    for j in range(int(n_rays)):
        phi = phi0 + 2.0 * math.pi * j / int(n_rays)
        d = np.array([math.cos(phi), math.sin(phi)])
        starts = [(rad.z, 0.0)] + ([(prev, prev_t)] if prev is not None else [])
        starts += [(z, 0.0) for z in random_starts(form, rad.z, int(n_starts), rng)]
        best: tuple[np.ndarray, float] | None = None
        for z0, t0 in starts:
            sol = _ray_problem(form, rad.r, d, z0, t0)
            if sol is not None and (best is None or sol[1] > best[1] + 1e-9):
                best = sol
        if best is None:
            logger.debug("probe ray %d (%.1f°): no feasible optimum", j, math.degrees(phi))
            prev = None
            continue
        z, t = best
        active = active_set_of(form, form.evaluate(z).g)
        z, t = _polish(form, z, t, active, rad.r, d)
        ev = form.evaluate(z)
        if form.violation(ev.g) > _FEASIBLE:
            z, t = best
            ev = form.evaluate(z)
        out.append(SeedPoint(z, ev.r.copy(), active_set_of(form, ev.g, 1e-9) or active, t, d))
        prev, prev_t = z, t
    logger.info("probed %d rays (%d starts each): %d optima", n_rays, n_starts + 2, len(out))
    return out


def push_out(form: StandardForm, z: np.ndarray, normal: np.ndarray, window: float, n_starts: int = 12,
             seed: int = 0, extra_starts: Sequence[np.ndarray] = (), configuration: bool = False):
    """How far along ``normal`` from the outputs of ``z`` a reachable point is found (0 if none).

    Maximizes ``s`` in ``[0, window]`` subject to ``R(z') = R(z) + s n`` and the
    limits, from ``z``, ``extra_starts`` and ``n_starts`` random-angle starts.
    A boundary point of the global boundary gives ~0.  With ``configuration``
    returns ``(s, z')`` (``z'`` None when nothing was found beyond ``z``).
    """
    r0 = form.evaluate(z).r
    nrm = np.asarray(normal, float) / float(np.linalg.norm(normal))
    rng = np.random.default_rng(seed)
    best, best_z = 0.0, None
    for z0 in [np.asarray(z, float)] + [np.asarray(s, float) for s in extra_starts] + random_starts(form, z, n_starts, rng):
        sol = _ray_problem(form, r0, nrm, z0, 0.0, t_max=window)
        if sol is not None and min(sol[1], window) > best:
            best, best_z = min(sol[1], window), sol[0]
    return (best, best_z) if configuration else best


def probe_gaps(probes: Sequence[SeedPoint], polylines: Sequence[np.ndarray], closed: bool = False) -> np.ndarray:
    """Distance of each probe point from the nearest boundary polyline (an independent check of the walk).

    With ``closed`` the polylines are the pieces of one closed boundary in
    order, and a probe point inside it counts 0: its rays' starts missed the
    global optimum, which does not contradict the walk.
    """
    ring = np.vstack([p for p in polylines if p.shape[0]]) if closed and polylines else None
    gaps = []
    for p in probes:
        if ring is not None and ring.shape[0] >= 3 and inside(p.r, ring):
            gaps.append(0.0)
            continue
        gaps.append(min((polyline_distance(p.r, poly) for poly in polylines if poly.shape[0] >= 2), default=np.inf))
    return np.array(gaps)


def nearest_reachable(form: StandardForm, q: np.ndarray, starts: Sequence[np.ndarray]) -> tuple[np.ndarray, float] | None:
    """The reachable output nearest ``q``: ``(z, distance)`` of the best local optimum over ``starts``, or None.

    Minimizes ``|R(z) - q|^2 / 2`` subject to the limits (SLSQP) from each
    start.  For an unreachable ``q`` the optimum lies on the boundary of the
    workspace (a hole's, when ``q`` is in one), and its active set names the
    boundary curve through it: a seed of that curve, found without any corner.

    Examples
    --------
    >>> from tracer.mechanisms.planar_serial import PlanarSerial
    >>> from tracer.tasks.task import Accessible
    >>> form = Accessible(PlanarSerial([2, 1], [-math.pi, 0.6], [math.pi, 2.4]))
    >>> z, d = nearest_reachable(form, np.zeros(2), [np.array([0.0, 1.5])])
    >>> round(d, 6) == round(math.sqrt(5 + 4 * math.cos(2.4)), 6)  # the inner circle's radius
    True
    """
    q = np.asarray(q, float)
    cons = _limit_constraints(form, offset=0)

    def fun(z: np.ndarray) -> float:
        d = form.evaluate(z).r - q
        return 0.5 * float(d @ d)

    def jac(z: np.ndarray) -> np.ndarray:
        ev = form.evaluate(z)
        return ev.dr.T @ (ev.r - q)

    best: tuple[np.ndarray, float] | None = None
    for z0 in starts:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(fun, np.asarray(z0, float), jac=jac, constraints=cons, method="SLSQP",
                           options={"maxiter": 300, "ftol": 1e-15})
        if not np.all(np.isfinite(res.x)):
            continue
        ev = form.evaluate(res.x)
        if form.violation(ev.g) > _FEASIBLE or (ev.h.size and float(np.max(np.abs(ev.h))) > _FEASIBLE):
            continue
        d = float(np.linalg.norm(ev.r - q))
        if best is None or d < best[1]:
            best = (res.x.copy(), d)
    return best
