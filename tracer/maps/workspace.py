"""The public entry point: map a workspace, get points, curves and the boundary."""

from __future__ import annotations

import logging
import time
from dataclasses import replace
from typing import Sequence

import numpy as np

from tracer.topology.corners import all_corners
from tracer.base.errors import InvalidInputError
from tracer.topology.boundary import walk_boundary
from tracer.topology.explore import Explorer
from tracer.base.mechanism import Mechanism
from tracer.base.options import MapOptions
from tracer.base.result import BoundaryPiece, MapCurve, MapPoint, WorkspaceMap
from tracer.base.rings import inside
from tracer.topology.loops import trace_missing_loops
from tracer.geometry.polygons import polyline_distance
from tracer.topology.probe import probe_boundary, probe_gaps, push_out
from tracer.base.errors import TracerError
from tracer.maps.holes import add_holes
from tracer.maps.selfcheck import checkable, map_region, self_check
from tracer.maps.all_modes import map_all_modes, union_applies
from tracer.topology.seed import Radiating, SeedPoint, active_set_of, locate_point, radiating_point, seed_boundary
from tracer.core.standard_form import StandardForm
from tracer.base.status import CurveKind, CurveStatus, PointKind
from tracer.tasks.task import Accessible
from tracer.base.checks import check_options

__all__ = ["map_workspace", "MAX_RELATIVE_CHORD"]

#: Coarsest chord tolerance, relative to the workspace's size; a coarser one is tightened (and said so).
MAX_RELATIVE_CHORD = 1e-3

logger = logging.getLogger(__name__)


def map_workspace(
    target: Mechanism | StandardForm,
    *,
    radiating_point_at: Sequence[float] | None = None,
    options: MapOptions | None = None,
    corners: Sequence[np.ndarray] = (),
    all_components: bool = False,
) -> WorkspaceMap:
    """Map a workspace: seed a boundary point, walk the boundary, trace the interior curves.

    Parameters
    ----------
    target : Mechanism or StandardForm
        A mechanism (its accessible workspace is mapped) or a task built on one
        (:class:`~tracer.tasks.task.Accessible`, :class:`~tracer.tasks.task.FixedIntermediate`).
    radiating_point_at : sequence of float, optional
        The radiating point in output coordinates; by default the outputs of the
        mid-range configuration (eq. 2.10-2.11).
    options : MapOptions, optional
    corners : sequence of arrays, optional
        Extra known corners (variables z), e.g. where a spatial map's lines cross a slice.
    all_components : bool
        Also walk the boundaries of other components reached through known
        corners (a slice that falls apart into several regions); their cycles
        are in ``WorkspaceMap.extra_cycles`` and count in the area.

    Returns
    -------
    WorkspaceMap

    Examples
    --------
    >>> from tracer.mechanisms import PlanarStewart
    >>> wmap = map_workspace(PlanarStewart())
    >>> len(wmap.boundary), sum(p.on_boundary for p in wmap.points), len(wmap.points)
    (6, 6, 8)
    >>> round(wmap.area(), 4)
    0.558
    """
    t0 = time.perf_counter()
    options = check_options(options, MapOptions) or MapOptions()
    if not isinstance(target, (StandardForm, Mechanism)):
        raise InvalidInputError(f"cannot map {target!r}: give a Mechanism (e.g. tracer.mechanisms.get_mechanism(name)) "
                                f"or a task built on one")
    form = target if isinstance(target, StandardForm) else Accessible(target, mode=options.mode)
    if form.k != 2:
        raise InvalidInputError(
            f"{form.k}-dimensional outputs: planar maps need 2 outputs; slice the task first"
        )
    if union_applies(form):
        # every assembly mode: one map per mode, joined (tracer.maps.all_modes)
        def map_mode(mode_form: StandardForm, rad: Radiating, mode_corners: list[np.ndarray]) -> WorkspaceMap:
            wmap, probes, options_r = _map_once(mode_form, rad, options, mode_corners, True, time.perf_counter())
            wmap.stats["radiating"] = rad
            if options.check_samples and not wmap.boundary_status:
                _check_and_reseed(mode_form, wmap, probes, options, options_r, True)
            wmap.stats.pop("radiating", None)
            return wmap

        return map_all_modes(form, options, radiating_point_at, corners, t0, map_mode=map_mode, merge=_merge)
    rad = radiating_point(form)
    if radiating_point_at is not None:
        rad = locate_point(form, np.asarray(radiating_point_at, dtype=float), rad.z)
    wmap, probes, options_r = _map_once(form, rad, options, corners, all_components, t0)
    wmap.stats["radiating"] = rad
    if _mechanism_task(form) and not wmap.boundary_status:
        # the faces of the curves' arrangement that no configuration reaches are holes
        add_holes(form, wmap, 10.0 * options_r.trace.chord_tolerance + 1e-9, seed=options.check_seed)
    if options.check_samples and not wmap.boundary_status:
        if _checkable(form):
            _check_and_reseed(form, wmap, probes, options, options_r, all_components)
        else:
            wmap.notes.append(f"not self-checked: {checkable(form)}")
    wmap.stats.pop("radiating", None)
    wmap.stats["seconds"] = time.perf_counter() - t0
    return wmap


def _mechanism_task(form: StandardForm) -> bool:
    """A task built directly on a mechanism (not a plane section): its faces are tested for holes."""
    return getattr(form, "mechanism", None) is not None and hasattr(form, "nz_main") and form.k == 2


def _checkable(form: StandardForm) -> bool:
    """The self-check needs a mechanism task or a plane section of a parallel one (it draws configurations)."""
    return not checkable(form)


def _check_and_reseed(form: StandardForm, wmap: WorkspaceMap, probes, options: MapOptions, options_r: MapOptions,
                      all_components: bool) -> None:
    """Self-check the map; seed further components from failing samples; record what still fails."""
    t0 = time.perf_counter()
    tol = 10.0 * options_r.trace.chord_tolerance + 1e-9
    kw = dict(samples=options.check_samples, seed=options.check_seed, tol=tol, probes=probes)
    rep = self_check(form, wmap, **kw)
    reseeds = 0
    if rep.status and (rep.outside or rep.corners_outside or rep.infeasible):
        # the boundary of an image may change sheet where two curves cross (a serial arm's arcs,
        # whose joint box folds over itself): walk again, leaving curves at outward crossings
        rep = _remap_if_better(form, wmap, rep, options_r, all_components, kw, crossings=True)
    if rep.infeasible and not all_components:
        # a face of the region no configuration reaches (a hole, an extra face): walk every component's cycles
        try:
            again, _, _ = _map_once(form, radiating_point(form) if wmap.stats.get("radiating") is None else
                                    wmap.stats["radiating"], options_r, (), True, time.perf_counter())
        except TracerError as exc:
            again = None
            logger.info("remap with every component failed: %s", exc)
        if again is not None and not again.boundary_status:
            rep_again = self_check(form, again, **kw)
            if not rep_again.status or (rep_again.infeasible < rep.infeasible and not rep_again.outside):
                logger.info("self-check: remapped with every component's cycles (%d cycles)", len(again.cycles()))
                wmap.__dict__.update(again.__dict__)
                rep = rep_again
    while rep.failing and reseeds < options.max_reseeds:
        z = rep.failing[0]
        reseeds += 1
        region = map_region(wmap)
        try:
            sub, _, _ = _map_once(form, Radiating(z.copy(), form.evaluate(z).r.copy(), True), options_r, (),
                                  all_components, time.perf_counter())
        except TracerError as exc:
            logger.info("reseed from a failing sample failed: %s", exc)
            break
        sub_region = map_region(sub)
        if sub.boundary_status or sub_region.is_empty:
            logger.info("reseed from a failing sample did not close: %s", sub.boundary_status)
            break
        if sub_region.intersection(region).area > 1e-6 * max(region.area, sub_region.area):
            logger.info("reseeded component overlaps the map: not a new component")
            break
        logger.info("self-check: a further component (area %.6g) seeded from a failing sample", sub_region.area)
        _merge(wmap, sub)
        rep = self_check(form, wmap, **kw)
    wmap.check_status = rep.status
    if rep.mirror:
        wmap.notes.append(f"the mirror image beyond the base plane is not mapped ({rep.mirror} feasible samples "
                          "there): the map is the home side's, as the thesis's")
    wmap.stats["check"] = rep.as_dict() | {"reseeds": reseeds}
    wmap.stats["check_seconds"] = time.perf_counter() - t0


def _failures(rep) -> int:
    """How many tests of a self-check failed (samples, corners and face points)."""
    return rep.outside + rep.corners_outside + rep.infeasible + rep.probes_outside


def _remap_if_better(form: StandardForm, wmap: WorkspaceMap, rep, options_r: MapOptions, all_components: bool,
                     kw: dict, crossings: bool):
    """Map again (walk with ``crossings``); keep the new map when its self-check fails fewer tests."""
    rad = wmap.stats.get("radiating")
    try:
        again, _, _ = _map_once(form, radiating_point(form) if rad is None else rad, options_r, (), all_components,
                                time.perf_counter(), crossings=crossings)
    except TracerError as exc:
        logger.info("remap (crossings %s) failed: %s", crossings, exc)
        return rep
    if again.boundary_status:
        logger.info("remap (crossings %s) did not close: %s", crossings, again.boundary_status)
        return rep
    if _mechanism_task(form):
        add_holes(form, again, 10.0 * options_r.trace.chord_tolerance + 1e-9, seed=kw["seed"])
    rep_again = self_check(form, again, **kw)
    if _failures(rep_again) >= _failures(rep):
        logger.info("remap (crossings %s) fails %d tests, the map %d: kept the map", crossings,
                    _failures(rep_again), _failures(rep))
        return rep
    logger.info("self-check: remapped with crossings %s (%d failures instead of %d)", crossings,
                _failures(rep_again), _failures(rep))
    stats = {k: wmap.stats[k] for k in ("radiating",) if k in wmap.stats}
    notes = wmap.notes
    wmap.__dict__.update(again.__dict__)
    wmap.stats.update(stats)
    wmap.notes = notes + [n for n in again.notes if n not in notes]
    return rep_again


def _merge(wmap: WorkspaceMap, sub: WorkspaceMap) -> None:
    """Append another component's map: its points, curves and cycles (as extra cycles)."""
    p0, c0 = len(wmap.points), len(wmap.curves)
    for p in sub.points:
        p.index += p0
        wmap.points.append(p)
    for c in sub.curves:
        c.index += c0
        c.start = None if c.start is None else c.start + p0
        c.end = None if c.end is None else c.end + p0
        wmap.curves.append(c)

    def shift(cycle: list[BoundaryPiece]) -> list[BoundaryPiece]:
        return [BoundaryPiece(b.curve + c0, b.reversed, b.first, b.last) for b in cycle]

    wmap.extra_cycles.extend([shift(sub.boundary)] + [shift(c) for c in sub.extra_cycles])


def _map_once(form: StandardForm, rad: Radiating, options: MapOptions, corners, all_components: bool,
              t0: float, crossings: bool = False) -> tuple[WorkspaceMap, list, MapOptions]:
    """One map from one radiating configuration (the seed, the walk, the interior curves).

    With ``crossings`` the walk leaves a curve where another crosses it outward
    first (the boundary of an image changes sheet there), not only as a fallback.
    """
    mode = form.mode(rad.z) if form.mode_selection == "home" else "all"
    seed = seed_boundary(form, rad, np.asarray(options.seed_direction, dtype=float))
    probes: list[SeedPoint] = []
    if options.probe_rays:
        probes = probe_boundary(form, rad, options.probe_rays, options.probe_starts, options.probe_seed,
                                options.seed_direction)
        if probes and float(probes[0].direction @ seed.direction) > 1 - 1e-12 and probes[0].distance > seed.distance + 1e-9:
            seed = probes[0]
    logger.info("seed on [%s] at r = %s", seed.active.key(), form.evaluate(seed.z).r)
    extra = [np.asarray(z, float) for z in corners]
    corners = all_corners(form, rad.z, mode) if options.interior else []
    r_seed = form.evaluate(seed.z).r
    known = np.array([form.evaluate(z).r for _, z in corners] + [r_seed, rad.r])
    size = max(float(np.max(np.linalg.norm(known[:, None, :] - known[None, :, :], axis=2))),
               2.0 * float(np.linalg.norm(r_seed - rad.r)))
    if size <= 1e-9:  # the radiating point is on the boundary (the stretched serial arm): use the outputs' scale
        size = max(float(np.linalg.norm(r_seed)), 1.0)
    options = options.resolved(size)
    tightened = None
    coarsest = MAX_RELATIVE_CHORD * size
    if options.trace.chord_tolerance > coarsest:
        # a chord tolerance near the workspace's size cannot resolve it (corners are cut, curves skipped)
        tightened = (options.trace.chord_tolerance, coarsest)
        logger.warning("chord tolerance %.3g is too coarse for a workspace of size %.3g: tightened to %.3g",
                       options.trace.chord_tolerance, size, coarsest)
        options = replace(options, trace=replace(options.trace, chord_tolerance=coarsest))
    explorer = Explorer(form, options)
    first, d_in = explorer.trace_seed(seed.z, seed.active, seed.direction)
    singular_start = first is None and CurveStatus.STEP_SIZE_TOO_SMALL.value in explorer.boundary_status
    for turn in (3.0, -5.0, 11.0, -17.0) if singular_start else ():
        # the seed may sit on a singular point of its curve (two branches of a fold crossing):
        # seed again on a slightly turned ray
        c, s_ = np.cos(np.radians(turn)), np.sin(np.radians(turn))
        d0 = np.asarray(options.seed_direction, dtype=float)
        again = seed_boundary(form, rad, np.array([c * d0[0] - s_ * d0[1], s_ * d0[0] + c * d0[1]]))
        explorer.boundary_status = ""
        first, d_in = explorer.trace_seed(again.z, again.active, again.direction)
        if first is not None:
            logger.info("seed curve failed; seeded again on a ray turned by %g°", turn)
            break
    for other in probes[1:] if first is None else []:
        # the seed's curve failed (e.g. a singular start): walk from another probe's optimum instead
        explorer.boundary_status = ""
        first, d_in = explorer.trace_seed(other.z, other.active, other.direction)
        if first is not None:
            logger.info("seed curve failed; seeded again on ray %s", other.direction)
            break
    for z in extra:
        explorer.add_point(z, active_set_of(form, form.evaluate(z).g, 1e-9), PointKind.BIFURCATION)
    if options.interior:
        for active, z in corners:
            explorer.add_point(z, active, PointKind.BIFURCATION)
    explorer.trace_interior(boundary_only=not options.interior)
    if probes:
        _seed_probes(explorer, probes, 10.0 * options.trace.chord_tolerance + 1e-9)
    t_boundary = time.perf_counter()
    probe_gap = None
    n_pushed = 0
    if first is not None:
        if d_in is None and explorer.curves and explorer.curves[-1].start == first and explorer.curves[-1].end == first:
            explorer.boundary = [(len(explorer.curves) - 1, 0, explorer.curves[-1].trace.z.shape[0] - 1)]
        else:
            tol = 10.0 * options.trace.chord_tolerance + 1e-9
            start_dir = d_in if d_in is not None else np.zeros(2)
            walk, gaps = _walk(explorer, first, start_dir, tol, probes, crossings)
            if probes and not walk.status:
                # push the walk's vertices out along their outward bisectors (multi-start); a sheet
                # beyond one (no probe ray reached it) is seeded there and the boundary walked again
                pushed = _push_vertices(explorer, walk, options, 0.05 * size)
                for z_out, direction in pushed:
                    if explorer.add_probe(z_out, active_set_of(form, form.evaluate(z_out).g), direction) is not None:
                        explorer.trace_interior(boundary_only=not options.interior)
                if pushed:
                    walk, gaps = _walk(explorer, first, start_dir, tol, probes, crossings)
                    n_pushed = len(pushed)
            if gaps.size and not walk.status and float(gaps.max()) > tol:
                walk.status = (f"the walked boundary misses {int(np.sum(gaps > tol))} of {gaps.size} probe points "
                               f"(largest gap {float(gaps.max()):.3g})")
            probe_gap = float(gaps.max()) if gaps.size else None
            explorer.boundary = walk.pieces
            explorer.boundary_status = walk.status
            for v in walk.vertices:
                explorer.points[v].on_boundary = True
            for ci, _, _ in walk.pieces:
                explorer.curves[ci].on_boundary = True
            _mark_points_on_boundary(explorer, tol)
            if all_components:
                explorer.extra_cycles, _ = explorer.walk_unvisited(tol)
            if not walk.status:
                _add_missing_loops(explorer, walk.pieces, tol, rad.z, all_components)
    t_end = time.perf_counter()
    wmap = _to_map(form, explorer, rad.r, mode)
    if tightened is not None:
        wmap.stats["tolerance_tightened"] = {"given": tightened[0], "used": tightened[1]}
        wmap.notes.append(f"chord tolerance {tightened[0]:.3g} tightened to {tightened[1]:.3g} "
                          f"({MAX_RELATIVE_CHORD:g} of the workspace size)")
    if probes:
        wmap.stats["probe_rays"] = len(probes)
        wmap.stats["probe_gap"] = probe_gap
        wmap.stats["pushed_vertices"] = n_pushed
    wmap.stats.update(
        {
            "seconds": t_end - t0,
            "boundary_seconds": t_boundary - t0,
            "curves": len(wmap.curves),
            "points_traced": int(sum(c.n_points for c in wmap.curves)),
            "chord_tolerance": options.trace.chord_tolerance,
            "qp_calls": int(sum(c.trace.stats.get("qp_calls", 0) for c in explorer.curves)),
        }
    )
    logger.info("mapped %s in %.3f s: %d points, %d curves", form.workspace, t_end - t0, len(wmap.points), len(wmap.curves))
    return wmap, probes, options


def _add_missing_loops(explorer: Explorer, pieces, tol: float, z_rad: np.ndarray, all_components: bool) -> None:
    """Closed curves of limits that no corner reaches (:mod:`tracer.topology.loops`): holes of the walked region
    (or, with ``all_components``, any); a curve found but not closed makes the boundary fail, with the reason."""
    n_cycles = len(explorer.extra_cycles)
    loops, problems = trace_missing_loops(explorer, tol, extra_starts=[z_rad], explore=all_components)
    ring = np.vstack(_polyline_of(explorer, pieces)) if pieces else np.zeros((0, 2))
    for cycle in loops:
        ci, a, b = cycle[0]
        r = explorer.curves[ci].trace.r
        if all_components or (ring.shape[0] >= 3 and inside(r[r.shape[0] // 2], ring)):
            explorer.extra_cycles.append(cycle)
            for c, _, _ in cycle:
                explorer.curves[c].on_boundary = True
    if len(explorer.extra_cycles) > n_cycles:
        logger.info("%d closed curves no corner reaches: holes of the region", len(explorer.extra_cycles) - n_cycles)
    if problems:
        explorer.boundary_status = "; ".join(problems)


def _walk(explorer: Explorer, first: int, start_dir: np.ndarray, tol: float, probes: list[SeedPoint],
          crossings: bool = False):
    """The boundary walk from ``first`` (again with crossings toggled when it fails or misses probe points)."""
    walk = walk_boundary(explorer.curves, explorer.points, first, start_dir, tol, crossings=crossings)
    gaps = _gaps(explorer, walk, probes)
    if walk.status or (gaps.size and float(gaps.max()) > tol):
        # the boundary may change sheet where curves cross: walk again seeing crossings (or not)
        again = walk_boundary(explorer.curves, explorer.points, first, start_dir, tol, crossings=not crossings)
        again_gaps = _gaps(explorer, again, probes)
        if not again.status and (walk.status or float(again_gaps.max()) < float(gaps.max())):
            walk, gaps = again, again_gaps
    return walk, gaps


def _push_vertices(explorer: Explorer, walk, options: MapOptions, window: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """Configurations found beyond the walk's vertices along their outward bisectors (independent of the walk)."""
    form = explorer.form
    tol = 10.0 * options.trace.chord_tolerance + 1e-9
    out: list[tuple[np.ndarray, np.ndarray]] = []
    pieces = walk.pieces
    for k, (ci, a, b) in enumerate(pieces):
        nxt_ci, nxt_a, nxt_b = pieces[(k + 1) % len(pieces)]
        tr, tr_next = explorer.curves[ci].trace, explorer.curves[nxt_ci].trace
        if tr.r.shape[0] < 2 or tr_next.r.shape[0] < 2:
            continue
        d_in = tr.r[b] - tr.r[b - 1 if b > a else b + 1] if a != b else np.zeros(2)
        d_out = tr_next.r[nxt_a + 1 if nxt_b > nxt_a else nxt_a - 1] - tr_next.r[nxt_a] if nxt_a != nxt_b else np.zeros(2)
        normal = np.zeros(2)
        for d in (d_in, d_out):
            nd = float(np.linalg.norm(d))
            if nd > 0:
                normal += np.array([d[1], -d[0]]) / nd  # the outward side is on the right of the walk
        nn = float(np.linalg.norm(normal))
        if nn < 1e-9:
            continue
        normal /= nn
        s, z_out = push_out(form, tr.z[b], normal, window, n_starts=options.probe_starts, seed=options.probe_seed + k,
                            configuration=True)
        if s > 10.0 * tol and z_out is not None:
            logger.info("walk vertex at %s pushes out by %.3g: seeding there", tr.r[b], s)
            out.append((z_out, normal))
    return out


def _polyline_of(explorer: Explorer, pieces) -> list[np.ndarray]:
    """The walked pieces' output polylines, each in the direction of the walk."""
    out = []
    for ci, a, b in pieces:
        r = explorer.curves[ci].trace.r[min(a, b) : max(a, b) + 1]
        out.append(r if b >= a else r[::-1])
    return out


def _gaps(explorer: Explorer, walk, probes: list[SeedPoint]) -> np.ndarray:
    """Distances of the probe points from a walk's pieces (infinite where the walk failed)."""
    if not probes:
        return np.zeros(0)
    if walk.status or not walk.pieces:
        return np.full(len(probes), np.inf)
    return probe_gaps(probes, _polyline_of(explorer, walk.pieces), closed=True)


def _seed_probes(explorer: Explorer, probes: list[SeedPoint], tol: float, rounds: int = 3) -> None:
    """Seed every probe point no traced curve passes through, then explore from the new points."""
    for _ in range(rounds):
        gaps = probe_gaps(probes, [c.trace.r for c in explorer.curves])
        known, new = len(explorer.curves), 0
        for p, gap in zip(probes, gaps):
            if gap <= tol:
                continue
            added = [c.trace.r for c in explorer.curves[known:]]
            if added and probe_gaps([p], added)[0] <= tol:
                continue  # explained by a curve seeded in this round
            if explorer.add_probe(p.z, p.active, p.direction) is not None:
                new += 1
                explorer.trace_interior(boundary_only=not explorer.options.interior)
        logger.info("probes: %d unexplained, %d seeded", int(np.sum(gaps > tol)), new)
        if not new:
            return


def _mark_points_on_boundary(ex: Explorer, tol: float) -> None:
    """Points whose outputs lie on the walked boundary (e.g. a corner of a coinciding curve)."""
    parts = []
    for ci, first, last in ex.boundary:
        r = ex.curves[ci].trace.r
        parts.append(r[min(first, last) : max(first, last) + 1])
    if not parts:
        return
    for p in ex.points:
        if p.on_boundary:
            continue
        r_p = ex.form.evaluate(p.z).r
        if any(poly.shape[0] > 1 and polyline_distance(r_p, poly) <= tol for poly in parts):
            p.on_boundary = True


def _to_map(form: StandardForm, ex: Explorer, r0: np.ndarray, mode: str) -> WorkspaceMap:
    mech = getattr(form, "mechanism", None)
    n_lim = form.p - len(form.mode_indices)  # the map's g, lo, hi: the limited functions, not the mode functions
    mode_set = set(form.mode_indices)
    points = []
    for i, p in enumerate(ex.points):
        ev = form.evaluate(p.z)
        u, v, w = form.coordinates(p.z)
        idx = list(p.active.indices)
        resid = float(np.max(np.abs(ev.g[idx] - p.active.targets(form.lo, form.hi)))) if idx else 0.0
        points.append(MapPoint(i, p.kind, p.active, p.z.copy(), ev.r.copy(), u, v, w, ev.g[:n_lim].copy(), form.mode(p.z),
                               p.on_boundary, resid, p.reason))
    curves = []
    for i, c in enumerate(ex.curves):
        tr = c.trace
        coords = [form.coordinates(z) for z in tr.z]
        u = np.array([x[0] for x in coords])
        v = np.array([x[1] for x in coords])
        w = np.array([x[2] for x in coords])
        signs = tr.active.signs()
        sl = tr.lam * signs if tr.lam.size else tr.lam
        normals, lam = tr.normals.copy(), tr.lam.copy()
        consistent = bool(sl.size and (np.all(sl >= -1e-9) or np.all(sl <= 1e-9)))
        if sl.size and np.sum(sl) < 0:
            normals, lam = -normals, -lam
        mid = tr.z[tr.z.shape[0] // 2]
        active = c.label_active or tr.active
        kind = CurveKind.SINGULAR if mode_set & set(tr.active.indices) else CurveKind(tr.kind)
        curves.append(MapCurve(i, kind, active, tr.z, tr.r, u, v, w, tr.g[:, :n_lim], normals, lam, tr.status,
                               tr.event.reason, c.start, c.end, form.mode(mid), c.on_boundary, consistent,
                               tangents=tr.tangents,
                               singular=tuple(form.g_names[j] for j in tr.active.indices if j in mode_set)))
    return WorkspaceMap(
        mechanism=mech.describe() if mech is not None else {"name": type(form).__name__},
        workspace=form.workspace,
        task=form.describe(),
        input_names=tuple(form.g_names[i] for i in form.label_indices),
        label_indices=tuple(form.label_indices),
        g_names=tuple(form.g_names[:n_lim]),
        lo=form.lo[:n_lim].copy(),
        hi=form.hi[:n_lim].copy(),
        radiating_point=np.asarray(r0, float).copy(),
        mode=mode,
        points=points,
        curves=curves,
        boundary=[BoundaryPiece(ci, last < first, first, last) for ci, first, last in ex.boundary],
        extra_cycles=[[BoundaryPiece(ci, last < first, first, last) for ci, first, last in cyc]
                      for cyc in getattr(ex, "extra_cycles", [])],
        boundary_status=ex.boundary_status,
        label_suffix=form.label_suffix,
    )
