"""The self-check of a planar map: sampled configurations, face points and probes against the region.

A closed boundary is not yet a right map: it may have run on into another
assembly mode, missed a component or covered a hole.  The check tests the
region against the mechanism directly, without the traced curves:

(a) random configurations ``z`` drawn in a box (outputs or inputs, the
    intermediates over their limits or a full turn for angles) and kept where
    every limit and mode function holds must map into the region, within the
    chord tolerance (plus the distance the polyline's chords can cut); and
    where a parallel task has no free intermediate (a draw is the only
    configuration at its outputs), a draw inside the region, farther than the
    tolerance from its boundary, must hold every limit (a hole no traced curve
    bounds is caught here);
(b) a point inside every face of the curves' arrangement that lies in the
    region must be reachable: a feasibility solve over the configuration with
    the outputs held there;
(c) every probe optimum must lie in the region;
(d) corners (as many limits active as there are variables) solved from
    random starts in the box must lie in the region (a missed component has
    corners too, however small it is).

Configurations are evaluated in batches (the task's ``values_many``) and the
solves of (a'), (b) and (d) run as one batched Levenberg-Marquardt each; every
budget is a count, never a time.  Plane sections of parallel tasks (slices,
vertical planes, also deduplicated) are drawn in their plane (:func:`checkable`).

The result is a :class:`CheckReport`; its ``status`` is ``""`` when all hold.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Point
from shapely.ops import polygonize, unary_union

from tracer.base.result import WorkspaceMap
from tracer.core.standard_form import StandardForm
from tracer.geometry.cycles import cycle_polyline
from tracer.geometry.regions import EMPTY, even_odd_region
from tracer.maps.check_draws import DrawSpace, checkable, draw, draw_box
from tracer.maps.check_solves import feasible_many, random_corners
from tracer.maps.holes import WITNESSES

__all__ = ["CheckReport", "checkable", "map_region", "self_check"]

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
    #: of those, faces holding a configuration the hole search found (verified here by evaluation, not solved again)
    witnessed: int = 0
    infeasible: int = 0  #: face points no configuration reaches
    probes: int = 0
    probes_outside: int = 0
    corners: int = 0  #: feasible corners found from random starts (d)
    #: feasible configurations beyond the base plane of a spatial mechanism (its mirror image, not mapped)
    mirror: int = 0
    corners_outside: int = 0
    #: Tasks without free intermediates (a configuration is its outputs): draws inside the region, farther than
    #: ``tol`` from its boundary, that break a limit (the region claims what nothing reaches: a missed hole)
    unreached: int = 0
    seconds: float = 0.0
    status: str = ""
    #: Failing sample configurations (z), farthest first, to reseed the map from.
    failing: list[np.ndarray] = field(default_factory=list)
    #: Face points no configuration reaches.
    infeasible_points: list[np.ndarray] = field(default_factory=list)
    #: Corners of (d) outside the region (z), farthest first: points of sheets the map did not explore.
    failing_corners: list[np.ndarray] = field(default_factory=list)

    def as_dict(self) -> dict[str, object]:
        return {"samples": self.samples, "drawn": self.drawn, "seed": self.seed, "outside": self.outside,
                "largest_distance": self.largest_distance, "faces": self.faces, "infeasible": self.infeasible, "witnessed": self.witnessed,
                "probes": self.probes, "probes_outside": self.probes_outside, "corners": self.corners,
                "corners_outside": self.corners_outside, "unreached": self.unreached, "mirror": self.mirror, "seconds": self.seconds,
                "status": self.status}


def map_region(wmap: WorkspaceMap):
    """The region of a closed planar map: the even-odd union of its cycles (outer cycles minus holes)."""
    if wmap.boundary_status or not wmap.boundary:
        return EMPTY
    return even_odd_region(cycle_polyline(wmap, cycle, 1) for cycle in [wmap.boundary, *wmap.extra_cycles])


def self_check(form: StandardForm, wmap: WorkspaceMap, *, samples: int, seed: int, tol: float,
               probes: list | None = None, max_draws: int | None = None, outside_points: int = 100,
               corner_starts: int = 16, face_points: bool = True) -> CheckReport:
    """Check a closed planar map against its mechanism (see the module docstring).

    Every budget is a count (draws, starts, iterations), never a time, so the
    check gives the same answer on every machine.

    Parameters
    ----------
    form : StandardForm
        The task the map was made of (a mechanism task, or a plane section of a
        parallel one: see :func:`checkable`).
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
        Budget of draws for (a); ``20 * samples`` by default.
    outside_points : int
        Parallel tasks: random outputs outside the region tested by a feasibility
        solve over the intermediates (counted in the samples).
    corner_starts : int
        Random starts per corner system in (d) (0: no corners).
    face_points : bool
        Test a point of every face (b).
    """
    t0 = time.perf_counter()
    rep = CheckReport(seed=seed)
    why_not = checkable(form)
    if why_not:
        rep.status = f"not verified: the self-check cannot test this task ({why_not})"
        return rep
    region = map_region(wmap)
    if region.is_empty:
        rep.status = "not verified: the map has no closed region"
        return rep
    space = DrawSpace(form)
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = region.bounds
    size = max(x1 - x0, y1 - y0)
    free = space.nw > 0
    margin = (0.5 if free else 2.0) * size  # without free intermediates a draw is cheap: a wider box
    box_r = np.array([[x0 - margin, y0 - margin], [x1 + margin, y1 + margin]])
    mech = form.mechanism
    own = mech.output_box() if hasattr(mech, "output_box") and space.section is None else None
    if own is not None and form.workspace == "accessible":
        box_r = np.array([np.minimum(box_r[0], own[0]), np.maximum(box_r[1], own[1])])
    zlo, zhi = draw_box(space, wmap, box_r)
    nz = space.nz
    space.set_home_side(np.vstack([c.z for c in wmap.curves if c.n_points]))
    phases: dict[str, float] = {}
    # (a) random feasible configurations, drawn and tested in batches
    zs_all = np.vstack([c.z for c in wmap.curves if c.n_points])
    budget = max_draws if max_draws is not None else 20 * samples
    far: list[tuple[float, np.ndarray]] = []
    while rep.samples < samples and rep.drawn < budget:
        n = min(4096, budget - rep.drawn)
        zs = draw(space, rng, n, box_r, zlo, zhi)
        if free:
            # half the draws take their intermediates near a traced configuration's (plus noise), so that
            # the outputs, drawn over the whole box, meet feasible orientations more often
            half = n // 2
            pick = zs_all[rng.integers(0, zs_all.shape[0], half), nz:]
            zs[:half, nz:] = pick + 0.1 * (zhi[nz:] - zlo[nz:]) * rng.standard_normal(pick.shape)
        rep.drawn += n
        ok, r = space.feasible(zs)
        if space.parallel and not free:
            # without free intermediates a draw is the only configuration at its outputs: one that breaks a
            # limit inside the region (away from its boundary) is a point the map claims and nothing reaches
            bad = np.flatnonzero(~ok)
            bad = bad[np.all(np.isfinite(r[bad]), axis=1)]
            if bad.size:
                bad = bad[shapely.contains_xy(region, r[bad, 0], r[bad, 1])]
            if bad.size:
                depth = shapely.distance(region.boundary, shapely.points(r[bad]))
                rep.unreached += int(np.sum(depth > tol))
        if space.half is not None:
            side = space.home_side(zs)
            rep.mirror += int(np.sum(ok & ~side))
            ok &= side
        idx = np.flatnonzero(ok)[: samples - rep.samples]
        rep.samples += idx.size
        if not idx.size:
            continue
        inside = shapely.contains_xy(region, r[idx, 0], r[idx, 1])
        out_idx = idx[~inside]
        if out_idx.size:
            d = shapely.distance(region, shapely.points(r[out_idx]))
            far.extend((float(di), zs[i].copy()) for di, i in zip(d, out_idx) if di > tol)
    t_a = time.perf_counter()
    phases["a"] = t_a - t0
    # (a') parallel tasks: random outputs outside the region, each with a feasibility solve over the
    # intermediates (catches thin or far-away parts of the set that uniform draws rarely hit)
    if space.parallel and free and outside_points:
        near_box = np.array([[x0 - 0.25 * size, y0 - 0.25 * size], [x1 + 0.25 * size, y1 + 0.25 * size]])
        cand = []
        for attempt in range(50):  # a bounded number of rounds (count-based)
            m = 4 * outside_points
            boxes = np.where((np.arange(m) % 2 == 1)[:, None, None], near_box[None], box_r[None])
            rr = boxes[:, 0] + (boxes[:, 1] - boxes[:, 0]) * rng.random((m, 2))
            d = shapely.distance(region, shapely.points(rr))
            side = space.home_side(space.embed(rr, np.zeros((1, space.nw))))
            cand.extend((float(di), ri) for di, ri, sd in zip(d, rr, side) if di > tol and sd)
            if len(cand) >= outside_points:
                break
        cand = cand[:outside_points]
        rep.samples += len(cand)
        if cand:
            far.extend(_outside_feasible(space, cand, zlo, zhi, rng))
    t_a2 = time.perf_counter()
    phases["a'"] = t_a2 - t_a
    # (d) corners solved from random starts: a component the map missed has corners too
    if corner_starts:
        def starts_of(n: int) -> np.ndarray:
            return draw(space, rng, n, box_r, zlo, zhi)

        for z_c in random_corners(space, starts_of, rng, corner_starts):
            if not space.home_side(z_c)[0]:
                rep.mirror += 1
                continue
            rr = space.values(z_c[None], modes=False)[0][0]
            d = float(region.distance(Point(float(rr[0]), float(rr[1]))))
            rep.corners += 1
            if d > tol:
                rep.corners_outside += 1
                far.append((d, z_c))
                rep.failing_corners.append((d, z_c))
    t_d = time.perf_counter()
    phases["d"] = t_d - t_a2
    rep.outside = len(far)
    far.sort(key=lambda t: -t[0])
    rep.largest_distance = far[0][0] if far else 0.0
    rep.failing = [z for _, z in far]
    rep.failing_corners = [z for _, z in sorted(rep.failing_corners, key=lambda t: -t[0])]
    # (b) a point in every face inside the region
    lines = [c.r for c in wmap.curves if c.n_points >= 2]
    rs_all = np.vstack([c.r for c in wmap.curves if c.n_points])
    depth = max(20.0 * tol, 1e-4 * size)
    grid = max(1e-3 * tol, 1e-12 * size)
    face_r, face_starts = [], []
    arrangement = []
    witnessed = _verified_witnesses(form, wmap.stats.get(WITNESSES) or [])
    if face_points:
        # the curves simplified within ``tol`` (the face points lie 20 tol inside their faces): fewer segments
        noded = shapely.set_precision(unary_union([shapely.LineString(x).simplify(tol) for x in lines]), grid)
        # the faces of the curves' arrangement with the region's rings (one union of the noded lines)
        arrangement = [f for f in polygonize(unary_union([noded, region.boundary])) if f.area > 0.0]
    for face in arrangement:
        if face.area < (depth * 4) ** 2:
            continue
        core = face.buffer(-depth)
        if core.is_empty:
            continue
        p = core.representative_point()
        if not region.contains(p):
            continue
        if witnessed.shape[0] and bool(np.any(shapely.contains_xy(face, witnessed[:, 0], witnessed[:, 1]))):
            rep.witnessed += 1  # a feasible configuration reaches a point of this face: it is reached
            continue
        r = np.array([p.x, p.y])
        near = np.argsort(np.linalg.norm(rs_all - r, axis=1))[:3]
        starts = [zs_all[k].copy() for k in near]
        for t in (np.arange(8) + rng.random()) / 8.0:  # intermediates over their box
            starts.append(zlo + (zhi - zlo) * t)
        if space.parallel:
            starts = [space.embed(r, z0[nz:])[0] for z0 in starts]
        face_r.append(r)
        face_starts.append(starts)
    rep.faces = len(face_r) + rep.witnessed
    if face_r:
        n_st = len(face_starts[0])
        found = feasible_many(space, np.repeat(np.array(face_r), n_st, axis=0), np.vstack(face_starts), 1e-9)
        reached = np.all(np.isfinite(found), axis=1).reshape(len(face_r), n_st).any(axis=1)
        for r, hit in zip(face_r, reached):
            if not hit:
                rep.infeasible += 1
                rep.infeasible_points.append(r)
    t_b = time.perf_counter()
    phases["b"] = t_b - t_d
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
    if rep.unreached:
        problems.append(f"{rep.unreached} draws inside the region break a limit (farther than {tol:.3g} from "
                        "its boundary)")
    if rep.probes_outside:
        problems.append(f"{rep.probes_outside} of {rep.probes} probe optima outside")
    if rep.samples == 0 and samples > 0:
        problems.append(f"no feasible sample in {rep.drawn} draws")
    rep.status = ("not verified: " + "; ".join(problems)) if problems else ""
    logger.info("self-check: %d samples (%d drawn), %d outside, %d/%d faces unreachable, %.3f s (%s)%s",
                rep.samples, rep.drawn, rep.outside, rep.infeasible, rep.faces, rep.seconds,
                ", ".join(f"{k} {v:.3f}" for k, v in phases.items()), f" -- {rep.status}" if rep.status else "")
    return rep


def _verified_witnesses(form: StandardForm, witnesses: list[tuple[np.ndarray, np.ndarray]],
                        tol: float = 1e-8) -> np.ndarray:
    """The outputs ``r`` (rows) of the witnesses ``(r, z)`` whose configuration ``z`` holds, evaluated here:
    ``R(z) = r``, every limit and mode function and every equality within ``tol`` (relative)."""
    out = []
    for r, z in witnesses:
        try:
            ev = form.evaluate(np.asarray(z, float))
        except (ValueError, FloatingPointError, np.linalg.LinAlgError):
            continue
        r = np.asarray(r, float)
        g = np.asarray(ev.g, float)
        slack = tol * (1.0 + np.abs(g))
        if (ev.r.shape == r.shape and np.all(np.abs(ev.r - r) <= tol * (1.0 + np.abs(r)))
                and np.all(g >= form.lo - slack) and np.all(g <= form.hi + slack)
                and np.all(np.abs(np.asarray(ev.h, float)) <= tol)):
            out.append(r)
    return np.array(out, float).reshape(-1, 2)


def _outside_feasible(space: DrawSpace, cand: list[tuple[float, np.ndarray]], zlo: np.ndarray, zhi: np.ndarray,
                      rng: np.random.Generator) -> list[tuple[float, np.ndarray]]:
    """Feasible configurations at outputs outside the region (``cand``: ``(distance, r)``), as ``(distance, z)``.

    Each output's intermediates are screened on a grid (one free intermediate:
    a regular grid with a random offset; more: random points) in one batch; a
    feasibility solve starts from the least violating grid point.  With one
    free intermediate the grid is fine enough to skip the solve where the
    least violation exceeds what the functions' slopes between grid points
    allow (twice the largest change between neighbours): no feasible
    intermediate can be there.
    """
    nz, nw = space.nz, space.nw
    wlo, whi = zlo[nz:], zhi[nz:]
    n_grid = 128 if nw == 1 else 48
    if nw == 1:
        grid = wlo + (whi - wlo) * ((np.arange(n_grid)[:, None] + rng.random()) / n_grid)
    else:
        grid = wlo + (whi - wlo) * rng.random((n_grid, nw))
    rs = np.array([r for _, r in cand])
    zs = np.hstack([np.repeat(space.embed(rs, np.zeros((1, nw)))[:, :nz], n_grid, axis=0),
                    np.tile(grid, (len(cand), 1))])
    _, g = space.values(zs, modes=True)
    form = space.form
    with np.errstate(invalid="ignore"):
        viol = np.max(np.maximum(form.lo - g, g - form.hi), axis=1, initial=0.0)
    viol = np.where(np.isfinite(viol), np.maximum(viol, 0.0), np.inf).reshape(len(cand), n_grid)
    gg = g.reshape(len(cand), n_grid, -1)
    out, todo = [], []
    for k, (d, r) in enumerate(cand):
        j = int(np.argmin(viol[k]))
        z_best = zs[k * n_grid + j]
        if viol[k, j] <= 0.0:
            out.append((d, z_best.copy()))
            continue
        if nw == 1:
            with np.errstate(invalid="ignore"):
                step = np.abs(np.diff(gg[k], axis=0))
                step = step[np.all(np.isfinite(step), axis=1)]
            slope = float(np.max(step)) if step.size else math.inf
            if viol[k, j] > 2.0 * slope:
                continue
        todo.append((k, z_best))
    if todo:
        found = feasible_many(space, rs[[k for k, _ in todo]], np.array([z for _, z in todo]), 0.0, iterations=20)
        for (k, _), z in zip(todo, found):
            if np.all(np.isfinite(z)):
                out.append((cand[k][0], z))
    return out
