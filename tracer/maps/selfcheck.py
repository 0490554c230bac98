"""The self-check of a planar map: sampled configurations, face points and probes against the region.

A closed boundary is not yet a right map: it may have run on into another
assembly mode, missed a component or covered a hole.  The check tests the
region against the mechanism directly, without the traced curves:

(a) random configurations ``z`` drawn in a box (outputs or inputs, the
    intermediates over their limits or a full turn for angles) and kept where
    every limit and mode function holds must map into the region, within the
    chord tolerance (plus the distance the polyline's chords can cut);
(b) a point inside every face of the curves' arrangement that lies in the
    region must be reachable: a feasibility solve over the configuration with
    the outputs held there;
(c) every probe optimum must lie in the region;
(d) corners (as many limits active as there are variables) solved by least
    squares from random starts in the box must lie in the region (a missed
    component has corners too, however small it is).

The result is a :class:`CheckReport`; its ``status`` is ``""`` when all hold.
"""

from __future__ import annotations

import itertools
import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np
import shapely
from scipy.optimize import least_squares
from shapely.geometry import Point, Polygon
from shapely.ops import unary_union

from tracer.base.result import WorkspaceMap
from tracer.core.standard_form import StandardForm
from tracer.geometry.cycles import cycle_polyline
from tracer.geometry.regions import EMPTY, faces, polygonal

__all__ = ["CheckReport", "map_region", "self_check"]

logger = logging.getLogger(__name__)


@dataclass
class CheckReport:
    """What the self-check tested and found."""

    samples: int = 0  #: feasible configurations tested (a)
    drawn: int = 0  #: configurations drawn to find them
    seed: int = 0
    outside: int = 0  #: feasible configurations whose outputs lie outside the region
    largest_distance: float = 0.0
    faces: int = 0  #: face points tested (b)
    infeasible: int = 0  #: face points no configuration reaches
    probes: int = 0
    probes_outside: int = 0
    corners: int = 0  #: feasible corners found from random starts (d)
    corners_outside: int = 0
    seconds: float = 0.0
    status: str = ""
    #: Failing sample configurations (z), farthest first, to reseed the map from.
    failing: list[np.ndarray] = field(default_factory=list)
    #: Face points no configuration reaches.
    infeasible_points: list[np.ndarray] = field(default_factory=list)

    def as_dict(self) -> dict[str, object]:
        return {"samples": self.samples, "drawn": self.drawn, "seed": self.seed, "outside": self.outside,
                "largest_distance": self.largest_distance, "faces": self.faces, "infeasible": self.infeasible,
                "probes": self.probes, "probes_outside": self.probes_outside, "corners": self.corners,
                "corners_outside": self.corners_outside, "seconds": self.seconds,
                "status": self.status}


def map_region(wmap: WorkspaceMap):
    """The region of a closed planar map: the even-odd union of its cycles (outer cycles minus holes)."""
    if wmap.boundary_status or not wmap.boundary:
        return EMPTY
    region = EMPTY
    for cycle in [wmap.boundary, *wmap.extra_cycles]:
        ring = cycle_polyline(wmap, cycle, 1)
        if ring.shape[0] < 4:
            continue
        region = polygonal(region.symmetric_difference(polygonal(Polygon(ring))))
    return region


def _box(form: StandardForm, wmap: WorkspaceMap, rng_box: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A box in z: outputs over ``rng_box``, bounded coordinates over their limits, angles over a full turn."""
    zs = np.vstack([c.z for c in wmap.curves if c.n_points] + [p.z[None] for p in wmap.points])
    zlo, zhi = zs.min(axis=0), zs.max(axis=0)
    width = np.maximum(zhi - zlo, 1e-3 * (1.0 + np.abs(zs).max(axis=0)))
    lo, hi = zlo - width, zhi + width  # unknown coordinates: the traced range widened on both sides
    mech = getattr(form, "mechanism", None)
    if mech is None:
        return lo, hi
    nz = getattr(form, "nz_main", 0)
    if mech.case.value == "i":  # parallel: z = (u, free w)
        lo[:nz], hi[:nz] = rng_box[0], rng_box[1]
    else:  # serial: z = (v, free w)
        il = mech.input_limits
        fin = np.isfinite(il.lo) & np.isfinite(il.hi)
        lo[:nz] = np.where(fin, il.lo, lo[:nz])
        hi[:nz] = np.where(fin, il.hi, hi[:nz])
    wl = mech.intermediate_limits
    for k, j in enumerate(getattr(form, "free_w", ())):
        i = nz + k
        if math.isfinite(wl.lo[j]) and math.isfinite(wl.hi[j]):
            lo[i], hi[i] = wl.lo[j], wl.hi[j]
        elif mech.intermediate_names[j] in mech.angle_names:
            mid = 0.5 * (zlo[i] + zhi[i])
            lo[i], hi[i] = mid - math.pi, mid + math.pi
    return lo, hi


def _feasible_at(form: StandardForm, r: np.ndarray, starts: list[np.ndarray], tol: float,
                 max_nfev: int = 60) -> np.ndarray | None:
    """A configuration with outputs ``r`` within every limit (least squares from ``starts``), or None.

    A parallel task holds the outputs at ``r`` and solves over the intermediates
    only; a serial one solves over every variable with ``R(z) = r`` as residuals.
    """
    lo, hi = form.lo, form.hi
    parallel = getattr(form, "mechanism", None) is not None and form.mechanism.case.value == "i"
    k = form.k

    def full(x: np.ndarray) -> np.ndarray:
        return np.concatenate([r, x]) if parallel else x

    def fun(x: np.ndarray) -> np.ndarray:
        ev = form.evaluate(full(x))
        viol = np.concatenate([np.maximum(lo - ev.g, 0.0), np.maximum(ev.g - hi, 0.0)])
        return viol if parallel else np.concatenate([ev.r - r, viol])

    def jac(x: np.ndarray) -> np.ndarray:
        ev = form.evaluate(full(x))
        dg = ev.dg[:, k:] if parallel else ev.dg
        low = (lo - ev.g > 0.0)[:, None] * -dg
        high = (ev.g - hi > 0.0)[:, None] * dg
        rows = np.vstack([low, high])
        return rows if parallel else np.vstack([ev.dr, rows])

    for z0 in starts:
        x0 = z0[k:] if parallel else z0
        if parallel and x0.size == 0:
            ev = form.evaluate(z0)
            if form.violation(ev.g) <= tol:
                return z0
            return None
        if float(np.max(np.abs(fun(x0)))) <= tol:
            return full(x0)
        try:
            sol = least_squares(fun, x0, jac=jac, xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=max_nfev)
        except (ValueError, np.linalg.LinAlgError):
            continue
        if np.all(np.isfinite(sol.fun)) and float(np.max(np.abs(sol.fun))) <= tol:
            return full(sol.x)
    return None


def _random_corners(form: StandardForm, zlo: np.ndarray, zhi: np.ndarray, rng: np.random.Generator,
                    starts: int, max_systems: int = 64) -> list[np.ndarray]:
    """Feasible corners (N limited functions at a bound) solved by least squares from random starts in the box."""
    n_act = form.N - form.m
    limited = [i for i in range(form.p) if np.isfinite(form.lo[i]) or np.isfinite(form.hi[i])]
    systems = []
    for combo in itertools.combinations(limited, n_act):
        for sides in itertools.product((0, 1), repeat=n_act):
            tg = np.array([form.hi[i] if sd else form.lo[i] for i, sd in zip(combo, sides)])
            if np.all(np.isfinite(tg)):
                systems.append((list(combo), tg))
    if len(systems) > max_systems:
        systems = [systems[i] for i in rng.choice(len(systems), max_systems, replace=False)]
    out = []
    for idx, tg in systems:
        def fun(z: np.ndarray, idx=idx, tg=tg) -> np.ndarray:
            ev = form.evaluate(z)
            return np.concatenate([ev.g[idx] - tg, ev.h])

        def jac(z: np.ndarray, idx=idx) -> np.ndarray:
            ev = form.evaluate(z)
            return np.vstack([ev.dg[idx], ev.dh])

        for _ in range(starts):
            z0 = zlo + (zhi - zlo) * rng.random(zlo.size)
            try:
                sol = least_squares(fun, z0, jac=jac, xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=40)
            except (ValueError, np.linalg.LinAlgError):
                continue
            if not np.all(np.isfinite(sol.fun)) or float(np.max(np.abs(sol.fun))) > 1e-10:
                continue
            g = form.evaluate(sol.x).g
            if form.violation(g) <= 1e-9:
                out.append(sol.x)
    return out


def self_check(form: StandardForm, wmap: WorkspaceMap, *, samples: int, seed: int, tol: float,
               probes: list | None = None, max_draws: int | None = None, outside_points: int = 100,
               corner_starts: int = 4) -> CheckReport:
    """Check a closed planar map against its mechanism (see the module docstring).

    Parameters
    ----------
    form : StandardForm
        The task the map was made of.
    wmap : WorkspaceMap
        Its map (closed boundary).
    samples : int
        Feasible configurations to test in (a).
    seed : int
        Seed of the draws.
    tol : float
        Distance outside the region that still counts as inside.
    probes : list of ProbePoint, optional
        Probe optima to test in (c).
    max_draws : int, optional
        Budget of draws for (a); ``10 * samples`` by default.
    outside_points : int
        Parallel tasks: random outputs outside the region tested by a feasibility
        solve over the intermediates (counted in the samples).
    """
    t0 = time.perf_counter()
    rep = CheckReport(seed=seed)
    region = map_region(wmap)
    if region.is_empty:
        rep.status = "not verified: the map has no closed region"
        return rep
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = region.bounds
    size = max(x1 - x0, y1 - y0)
    free = len(getattr(form, "free_w", ())) > 0
    margin = (0.5 if free else 2.0) * size  # without free intermediates a draw is cheap: a wider box
    box_r = np.array([[x0 - margin, y0 - margin], [x1 + margin, y1 + margin]])
    mech = getattr(form, "mechanism", None)
    own = mech.output_box() if mech is not None and hasattr(mech, "output_box") else None
    if own is not None and form.workspace == "accessible":
        box_r = np.array([np.minimum(box_r[0], own[0]), np.maximum(box_r[1], own[1])])

    n_lim = form.p - len(form.mode_indices)

    def values(z: np.ndarray, modes: bool) -> tuple[np.ndarray, np.ndarray]:
        if hasattr(form, "values"):
            return form.values(z, modes)
        ev = form.evaluate(z)
        return ev.r, ev.g

    zlo, zhi = _box(form, wmap, box_r)
    prep = shapely.prepared.prep(region) if hasattr(shapely, "prepared") else None
    # (a) random feasible configurations
    zs_all = np.vstack([c.z for c in wmap.curves if c.n_points])
    nz = getattr(form, "nz_main", zlo.size)
    budget = max_draws if max_draws is not None else 10 * samples
    far: list[tuple[float, np.ndarray]] = []
    while rep.samples < samples and rep.drawn < budget:
        n = min(512, budget - rep.drawn)
        zs = zlo + (zhi - zlo) * rng.random((n, zlo.size))
        if nz < zlo.size:
            # half the draws take their intermediates near a traced configuration's (plus noise), so that
            # the outputs, drawn over the whole box, meet feasible orientations more often
            half = n // 2
            pick = zs_all[rng.integers(0, zs_all.shape[0], half), nz:]
            zs[:half, nz:] = pick + 0.1 * (zhi[nz:] - zlo[nz:]) * rng.standard_normal(pick.shape)
        rep.drawn += n
        for z in zs:
            r, g = values(z, False)
            if np.any(g[:n_lim] < form.lo[:n_lim]) or np.any(g[:n_lim] > form.hi[:n_lim]) or not np.all(np.isfinite(g)):
                continue
            if n_lim < form.p:  # the mode functions only where the limits hold
                _, g = values(z, True)
                if np.any(g[n_lim:] < form.lo[n_lim:]) or np.any(g[n_lim:] > form.hi[n_lim:]):
                    continue
            rep.samples += 1
            pt = Point(float(r[0]), float(r[1]))
            if (prep.contains(pt) if prep is not None else region.contains(pt)):
                continue
            d = float(region.distance(pt))
            if d > tol:
                far.append((d, z.copy()))
            if rep.samples >= samples:
                break
    # (a') parallel tasks: random outputs outside the region, each with a feasibility solve over the
    # intermediates (catches thin or far-away parts of the set that uniform draws rarely hit)
    if getattr(form, "mechanism", None) is not None and form.mechanism.case.value == "i" and nz < zlo.size:
        near_box = np.array([[x0 - 0.25 * size, y0 - 0.25 * size], [x1 + 0.25 * size, y1 + 0.25 * size]])
        tried = 0
        n_grid = 32
        while tried < outside_points:
            box = near_box if tried % 2 else box_r  # half near the region, half over the whole box
            r = box[0] + (box[1] - box[0]) * rng.random(2)
            pt = Point(float(r[0]), float(r[1]))
            d = float(region.distance(pt))
            if d <= tol:
                continue
            tried += 1
            rep.samples += 1
            # screen the intermediates on a grid (random offset), solve from the least violating one
            grid = zlo[nz:] + (zhi[nz:] - zlo[nz:]) * ((np.arange(n_grid)[:, None] + rng.random(zlo.size - nz)) / n_grid
                                                      if zlo.size - nz == 1 else rng.random((n_grid, zlo.size - nz)))
            best, best_v = None, math.inf
            for wv in grid:
                z0 = np.concatenate([r, wv])
                _, g = values(z0, True)
                v = float(np.max(np.concatenate([form.lo - g, g - form.hi, [0.0]])))
                if v < best_v:
                    best, best_v = z0, v
            z_ok = best if best_v <= 0.0 else _feasible_at(form, r, [best], 0.0, max_nfev=40)
            if z_ok is not None:
                far.append((d, z_ok))
    # (d) corners solved from random starts: a component the map missed has corners too
    if corner_starts:
        for z_c in _random_corners(form, zlo, zhi, rng, corner_starts):
            rr = values(z_c, False)[0]
            d = float(region.distance(Point(float(rr[0]), float(rr[1]))))
            rep.corners += 1
            if d > tol:
                rep.corners_outside += 1
                far.append((d, z_c))
    rep.outside = len(far)
    far.sort(key=lambda t: -t[0])
    rep.largest_distance = far[0][0] if far else 0.0
    rep.failing = [z for _, z in far]
    # (b) a point in every face inside the region
    lines = [c.r for c in wmap.curves if c.n_points >= 2]
    zs_all = np.vstack([c.z for c in wmap.curves if c.n_points])
    rs_all = np.vstack([c.r for c in wmap.curves if c.n_points])
    depth = max(20.0 * tol, 1e-4 * size)
    grid = max(1e-3 * tol, 1e-12 * size)
    noded = shapely.set_precision(unary_union([shapely.LineString(x) for x in lines]), grid)
    for face in faces([np.asarray(g.coords) for g in getattr(noded, "geoms", [noded])] + [
            np.asarray(r.coords) for poly in getattr(region, "geoms", [region]) for r in [poly.exterior, *poly.interiors]]):
        if face.area < (depth * 4) ** 2:
            continue
        core = face.buffer(-depth)
        if core.is_empty:
            continue
        p = core.representative_point()
        if not region.contains(p):
            continue
        rep.faces += 1
        r = np.array([p.x, p.y])
        near = np.argsort(np.linalg.norm(rs_all - r, axis=1))[:3]
        starts = []
        for k in near:
            z0 = zs_all[k].copy()
            if getattr(form, "mechanism", None) is not None and form.mechanism.case.value == "i":
                z0[: form.k] = r
            starts.append(z0)
        for t in (np.arange(8) + rng.random()) / 8.0:  # intermediates over their box, outputs at the point
            z0 = zlo + (zhi - zlo) * t
            if nz < zlo.size and getattr(form, "mechanism", None) is not None and form.mechanism.case.value == "i":
                z0[:nz] = r
            starts.append(z0)
        if _feasible_at(form, r, starts, 1e-9) is None:
            rep.infeasible += 1
            rep.infeasible_points.append(r)
    # (c) probe optima
    for pr in probes or []:
        rep.probes += 1
        rr = form.evaluate(pr.z).r
        if region.distance(Point(float(rr[0]), float(rr[1]))) > tol:
            rep.probes_outside += 1
    rep.seconds = time.perf_counter() - t0
    problems = []
    n_samples_out = rep.outside - rep.corners_outside
    if n_samples_out:
        problems.append(f"{n_samples_out} of {rep.samples} samples outside, largest distance {rep.largest_distance:.3g}")
    if rep.infeasible:
        problems.append(f"{rep.infeasible} of {rep.faces} face points unreachable")
    if rep.corners_outside:
        problems.append(f"{rep.corners_outside} of {rep.corners} corners outside")
    if rep.probes_outside:
        problems.append(f"{rep.probes_outside} of {rep.probes} probe optima outside")
    if rep.samples == 0 and samples > 0:
        problems.append(f"no feasible sample in {rep.drawn} draws")
    rep.status = ("not verified: " + "; ".join(problems)) if problems else ""
    logger.info("self-check: %d samples (%d drawn), %d outside, %d/%d faces unreachable, %.3f s%s",
                rep.samples, rep.drawn, rep.outside, rep.infeasible, rep.faces, rep.seconds,
                f" -- {rep.status}" if rep.status else "")
    return rep
