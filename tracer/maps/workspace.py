"""The public entry point: map a workspace, get points, curves and the boundary."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np
import shapely

from tracer.topology.corners import all_corners
from tracer.base.errors import InvalidInputError
from tracer.topology.boundary import walk_boundary
from tracer.topology.explore import Explorer
from tracer.base.mechanism import Mechanism
from tracer.base.options import MapOptions
from tracer.base.result import BoundaryPiece, MapCurve, MapPoint, WorkspaceMap
from tracer.base.rings import inside
from tracer.topology.loops import trace_missing_loops
from tracer.geometry.polygons import polyline_distance, shoelace_area
from tracer.topology.probe import angle_mask, farthest_seed, probe_boundary, probe_gaps, push_out
from tracer.core.newton import newton
from tracer.base.errors import TracerError
from tracer.maps.holes import WITNESSES, add_holes, reachable, starts_near
from tracer.core.standard_form import periodic_offset, periods_of
from tracer.geometry.regions import faces, even_odd_region, polygonal, ring_polygon
from tracer.topology.probe import nearest_reachable
from tracer.maps.selfcheck import checkable, map_region, self_check
from tracer.maps.check_draws import DrawSpace, draw, draw_box_of
from tracer.maps.all_modes import map_all_modes, union_applies
from tracer.topology.seed import Radiating, SeedPoint, active_set_of, locate_point, radiating_point, seed_boundary
from tracer.core.standard_form import StandardForm
from tracer.base.status import CurveKind, CurveStatus, PointKind
from tracer.tasks.task import Accessible
from tracer.base.checks import check_options

__all__ = ["map_workspace", "MAX_RELATIVE_CHORD"]

#: Key of a map's exploration in its ``stats`` while it is being checked (popped before the map is returned).
_EXPLORATION = "_exploration"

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
            if _mechanism_task(mode_form) and not wmap.boundary_status:
                add_holes(mode_form, wmap, 10.0 * options_r.trace.chord_tolerance + 1e-9, seed=options.check_seed)
            if options.check_samples and not wmap.boundary_status:
                _check_and_reseed(mode_form, wmap, probes, options, options_r, True)
            for key in ("radiating", _EXPLORATION, WITNESSES):
                wmap.stats.pop(key, None)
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
    for key in ("radiating", _EXPLORATION, WITNESSES):
        wmap.stats.pop(key, None)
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
        # the walk leaves a curve where another crosses it outward (an image changes sheet there);
        # where that misled it, the plain walk (only at the traced curves' ends) may do better
        rep = _remap_if_better(form, wmap, rep, options_r, all_components, kw, crossings=False)
    if rep.failing_corners:
        # corners outside the region lie on sheets of configurations the exploration never reached
        # (no traced curve joins them to the seed's): trace their curves too and walk again
        rep = _add_corners_if_better(form, wmap, rep, all_components, kw)
    if rep.infeasible and not all_components:
        # a face of the region no configuration reaches (a hole, an extra face): walk every component's cycles
        again = _rewalk(wmap, True, False)
        if again is None:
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
    again = _rewalk(wmap, all_components, crossings)
    if again is None:
        rad = wmap.stats.get("radiating")
        try:
            again, _, _ = _map_once(form, radiating_point(form) if rad is None else rad, options_r, (), all_components,
                                    time.perf_counter(), crossings=crossings)
        except TracerError as exc:
            logger.info("remap (crossings %s) failed: %s", crossings, exc)
            return rep
    return _keep_if_better(form, wmap, rep, again, kw, f"walked with crossings {crossings}")


def _rewalk(wmap: WorkspaceMap, all_components: bool, crossings: bool) -> WorkspaceMap | None:
    """The map's exploration walked again (no curve traced again); None without an exploration."""
    ex = wmap.stats.get(_EXPLORATION)
    if ex is None:
        return None
    return _walked_map(ex, all_components, crossings)


def _keep_if_better(form: StandardForm, wmap: WorkspaceMap, rep, again: WorkspaceMap, kw: dict, what: str):
    """Replace ``wmap`` by ``again`` (holes added) when its self-check fails fewer tests; the report kept."""
    if again.boundary_status:
        logger.info("map %s did not close: %s", what, again.boundary_status)
        return rep
    if again.boundary == wmap.boundary and again.extra_cycles == wmap.extra_cycles:
        logger.info("map %s walks the same cycles: kept the map", what)  # the same region: the same check
        return rep
    if _mechanism_task(form):
        add_holes(form, again, kw["tol"], seed=kw["seed"])
    rep_again = self_check(form, again, **kw)
    if _failures(rep_again) >= _failures(rep):
        logger.info("map %s fails %d tests, the map %d: kept the map", what, _failures(rep_again), _failures(rep))
        return rep
    logger.info("self-check: map %s (%d failures instead of %d)", what, _failures(rep_again), _failures(rep))
    _replace(wmap, again)
    return rep_again


def _add_corners_if_better(form: StandardForm, wmap: WorkspaceMap, rep, all_components: bool, kw: dict,
                           rounds: int = 3):
    """Trace the curves through the self-check's corners outside the region, walk again; keep what fails less.

    The corners are polished on their active limits and, for angle variables,
    brought within half a turn of the radiating configuration; a corner the
    exploration already holds (up to whole turns) is not added again.  Each
    round walks without and with crossings (the boundary may change sheet
    where curves of the new sheet cross the old ones).
    """
    ex = wmap.stats.get(_EXPLORATION)
    if ex is None:
        return rep
    explorer = ex.explorer
    turns = angle_mask(form)
    for _ in range(rounds):
        added = 0
        for z in rep.failing_corners:
            z = _polished_corner(form, np.asarray(z, float))
            if z is None:
                continue
            if turns.any():
                z[turns] = ex.rad.z[turns] + np.remainder(z[turns] - ex.rad.z[turns] + np.pi, 2 * np.pi) - np.pi
            if any(_same_configuration(z, p.z, turns) for p in explorer.points):
                continue
            n_before = len(explorer.points)
            explorer.add_point(z, active_set_of(form, form.evaluate(z).g, 1e-9), PointKind.BIFURCATION)
            added += len(explorer.points) - n_before
        if not added:
            return rep
        logger.info("self-check: %d corners outside the map added to its exploration", added)
        explorer.trace_interior(boundary_only=not ex.options.interior)
        best = rep
        for crossings in (False, True):
            best = _keep_if_better(form, wmap, best, _walked_map(ex, all_components, crossings), kw,
                                   f"with {added} more corners, crossings {crossings}")
        if best is rep:
            return rep
        rep = best
        if not rep.failing_corners:
            return rep
    return rep


def _polished_corner(form: StandardForm, z: np.ndarray) -> np.ndarray | None:
    """A corner (``N - m`` limits at their bounds) solved to full accuracy from ``z``; None if Newton fails."""
    active = active_set_of(form, form.evaluate(z).g, 1e-6)
    idx = list(active.indices)
    if len(idx) + form.m < form.N:
        return None
    targets = active.targets(form.lo, form.hi)

    def at_limits(ev, _z):
        return np.concatenate([ev.g[idx] - targets, ev.h]), np.vstack([ev.dg[idx], ev.dh])

    out = newton(form, at_limits, z)
    if not out.converged or form.violation(form.evaluate(out.z).g) > 1e-9:
        return None
    return out.z.copy()


def _same_configuration(a: np.ndarray, b: np.ndarray, turns: np.ndarray) -> bool:
    """Whether two configurations agree (angle variables up to whole turns), relative to 1e-7."""
    d = a - b
    if turns.any():
        d = d.copy()
        d[turns] = np.remainder(d[turns] + np.pi, 2 * np.pi) - np.pi
    return float(np.linalg.norm(d)) < 1e-7 * (1.0 + float(np.linalg.norm(a)))


def _replace(wmap: WorkspaceMap, other: WorkspaceMap) -> None:
    """Make ``wmap`` the map ``other``, keeping ``wmap``'s radiating configuration and notes."""
    stats = {k: wmap.stats[k] for k in ("radiating",) if k in wmap.stats}
    notes = wmap.notes
    wmap.__dict__.update(other.__dict__)
    wmap.stats.update(stats)
    wmap.notes = notes + [n for n in other.notes if n not in notes]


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


@dataclass
class _Exploration:
    """One map's exploration before its walk: the traced curves and points, the seed's first vertex.

    The walk (:func:`_walked_map`) may run again on it (with crossings, or after
    more points were added) without tracing the curves again.
    """

    form: StandardForm
    rad: Radiating
    options: MapOptions  #: resolved (absolute chord tolerance)
    explorer: Explorer
    first: int | None
    d_in: np.ndarray | None
    probes: list
    mode: str
    size: float
    tightened: tuple[float, float] | None
    t0: float
    t_boundary: float
    #: push-out results of the walks' vertices, by their inputs: a walk run again (:func:`_rewalk`) over the
    #: same vertices gets them without solving again (``push_out`` is a function of its inputs alone)
    pushed: dict = field(default_factory=dict)


def _map_once(form: StandardForm, rad: Radiating, options: MapOptions, corners, all_components: bool,
              t0: float, crossings: bool = True) -> tuple[WorkspaceMap, list, MapOptions]:
    """One map from one radiating configuration (the seed, the walk, the interior curves).

    With ``crossings`` (the default) the walk leaves a curve where another
    crosses it outward (the boundary of an image changes sheet there); without,
    it turns only at the curves' ends, and crossings are its fallback.
    The exploration is kept in ``wmap.stats[_EXPLORATION]`` (removed before the map is returned to the user).
    """
    ex = _explore(form, rad, options, corners, t0)
    wmap = _walked_map(ex, all_components, crossings)
    return wmap, ex.probes, ex.options


def _explore(form: StandardForm, rad: Radiating, options: MapOptions, corners, t0: float) -> _Exploration:
    """The seed, the corners and every curve through them (the map before its walk)."""
    mode = form.mode(rad.z) if form.mode_selection == "home" else "all"
    seed = seed_boundary(form, rad, np.asarray(options.seed_direction, dtype=float))
    if not options.probe_rays:
        # the ray problem is not convex: the farthest optimum from random-angle starts is the boundary point
        # (with probes, the probe on the seed's ray solves it from as many starts and replaces the seed)
        seed = farthest_seed(form, rad, seed, options.seed_starts, options.probe_seed)
    probes: list[SeedPoint] = []
    if options.probe_rays:
        probes = probe_boundary(form, rad, options.probe_rays, options.probe_starts, options.probe_seed,
                                options.seed_direction)
        if probes and float(probes[0].direction @ seed.direction) > 1 - 1e-12 and probes[0].distance > seed.distance + 1e-9:
            seed = probes[0]
    if not probes and periods_of(form) is not None:
        # a joint that turns fully may leave a hole on the seed ray: its optimum from the radiating
        # configuration can be a local one on the hole's boundary; the ray from more starts
        best = probe_boundary(form, rad, 1, 8, options.probe_seed, options.seed_direction)
        if best and best[0].distance > seed.distance + 1e-9:
            logger.info("seed ray: a farther optimum from another start (%.6g instead of %.6g)",
                        best[0].distance, seed.distance)
            seed = best[0]
    logger.info("seed on [%s] at r = %s", seed.active.key(), form.evaluate(seed.z).r)
    extra = [np.asarray(z, float) for z in corners]
    corners = all_corners(form, rad.z, mode) if options.interior else []
    r_seed = form.evaluate(seed.z).r
    known = np.array([form.evaluate(z).r for _, z in corners] + [r_seed, rad.r] + _turned(form, seed.z))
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
        if not options.probe_rays:
            again = farthest_seed(form, rad, again, options.seed_starts, options.probe_seed)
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
    return _Exploration(form, rad, options, explorer, first, d_in, probes, mode, size, tightened, t0,
                        time.perf_counter())


def _walked_map(ex: _Exploration, all_components: bool, crossings: bool) -> WorkspaceMap:
    """Walk an exploration's boundary (again: earlier walks' marks are cleared) and make its map."""
    explorer, form, options, first, d_in, probes = ex.explorer, ex.form, ex.options, ex.first, ex.d_in, ex.probes
    t_walk = time.perf_counter()
    probe_gap = None
    n_pushed = 0
    if first is not None:
        for p in explorer.points:
            p.on_boundary = False
        for c in explorer.curves:
            c.on_boundary = False
        explorer.boundary, explorer.extra_cycles, explorer.boundary_status = [], [], ""
        if d_in is None and explorer.curves and explorer.curves[-1].start == first and explorer.curves[-1].end == first:
            explorer.boundary = [(len(explorer.curves) - 1, 0, explorer.curves[-1].trace.z.shape[0] - 1)]
            explorer.points[first].on_boundary = True
            explorer.curves[-1].on_boundary = True
        else:
            tol = 10.0 * options.trace.chord_tolerance + 1e-9
            start_dir = d_in if d_in is not None else np.zeros(2)
            walk, gaps = _walk(explorer, first, start_dir, tol, probes, crossings)
            if probes and not walk.status:
                # push the walk's vertices out along their outward bisectors (multi-start); a sheet
                # beyond one (no probe ray reached it) is seeded there and the boundary walked again
                pushed = _push_vertices(explorer, walk, options, 0.05 * ex.size, ex.pushed)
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
                explorer.extra_cycles, _ = explorer.walk_unvisited(
                    tol, keep=lambda cycles: _not_local(explorer, cycles, tol))
            if not walk.status and periods_of(form) is None and not _mechanism_task(form):
                # a plane section's closed curves of limits no corner reaches (a periodic joint's: below)
                _add_missing_loops(explorer, walk.pieces, tol, ex.rad.z, all_components)
        if explorer.boundary and not explorer.boundary_status and periods_of(form) is not None:
            # a joint that turns fully: a boundary curve may close on itself without any corner
            # (the inner circle of an annulus), so no event leads to it; unreached faces seed it
            _seed_unreached(explorer, 10.0 * options.trace.chord_tolerance + 1e-9, options)
    t_end = time.perf_counter()
    wmap = _to_map(form, explorer, ex.rad.r, ex.mode)
    if ex.tightened is not None:
        wmap.stats["tolerance_tightened"] = {"given": ex.tightened[0], "used": ex.tightened[1]}
        wmap.notes.append(f"chord tolerance {ex.tightened[0]:.3g} tightened to {ex.tightened[1]:.3g} "
                          f"({MAX_RELATIVE_CHORD:g} of the workspace size)")
    if probes:
        wmap.stats["probe_rays"] = len(probes)
        wmap.stats["probe_gap"] = probe_gap
        wmap.stats["pushed_vertices"] = n_pushed
    wmap.stats.update(
        {
            "seconds": (ex.t_boundary - ex.t0) + (t_end - t_walk),
            "boundary_seconds": ex.t_boundary - ex.t0,
            "curves": len(wmap.curves),
            "points_traced": int(sum(c.n_points for c in wmap.curves)),
            "chord_tolerance": options.trace.chord_tolerance,
            "qp_calls": int(sum(c.trace.stats.get("qp_calls", 0) for c in explorer.curves)),
        }
    )
    wmap.stats[_EXPLORATION] = ex
    logger.info("mapped %s in %.3f s: %d points, %d curves", form.workspace, wmap.stats["seconds"], len(wmap.points),
                len(wmap.curves))
    return wmap


def _turned(form: StandardForm, z: np.ndarray) -> list[np.ndarray]:
    """Outputs of ``z`` with each periodic variable turned by a third of its period either way.

    A periodic variable has no limit, so these are configurations of the
    workspace too: they spread the known points over it (the workspace's size
    sets the chord tolerance; without corners the seed and the radiating point
    may lie close together).
    """
    per = periods_of(form)
    if per is None:
        return []
    out = []
    for j in np.flatnonzero(per > 0.0):
        for sign in (1.0, -1.0):
            zt = np.array(z, float)
            zt[j] += sign * per[j] / 3.0
            out.append(form.evaluate(zt).r)
    return out


def _add_missing_loops(explorer: Explorer, pieces, tol: float, z_rad: np.ndarray, all_components: bool) -> None:
    """Closed curves of limits that no corner reaches (:mod:`tracer.topology.loops`): holes of the walked region
    (or, with ``all_components``, any); a curve found but not closed makes the boundary fail, with the reason.

    Run on plane sections (a slice's hole cut by a leg's inner sphere).  On tasks built on a mechanism the
    holes search and the self-check's reseeds do this: there a closed curve of a limit inside the region may
    be a fold between two sheets, no hole, and tracing it misled the walks of free-orientation 3-RPR maps.
    """
    n_cycles = len(explorer.extra_cycles)
    found, problems = trace_missing_loops(explorer, tol, extra_starts=[z_rad], explore=all_components)
    # a walk again (the fallbacks) finds the loops traced before carried: they are kept on the explorer
    explorer.missing_loops.extend(found)
    loops = explorer.missing_loops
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


def _not_local(explorer: Explorer, cycles: list, tol: float) -> list[bool]:
    """Which further cycles bound a component, not a sheet lying inside the walked region (a local boundary).

    A cycle walked from a corner the outer walk did not visit may go round a
    sheet of configurations whose image lies inside the region already walked
    (the 6-3 platform's thesis planes: a lobe of flipped poses inside the
    level ones'): walked the same way round as the outer boundary and inside
    its region, minus the holes walked the other way round, it bounds nothing
    new.  Counted as a cycle of the region (even-odd), its inside would be
    taken for a hole.  Such a cycle is left out (up to slivers along the
    pieces it shares with the region's cycles: ``tol`` times its length, and
    a hundredth of its area, so that no small component outside the region is
    left out); holes, and components in them or outside the region, are kept.
    """
    rings = [np.vstack(_polyline_of(explorer, c)) for c in cycles]
    outer = np.vstack(_polyline_of(explorer, explorer.boundary)) if explorer.boundary else np.zeros((0, 2))
    if outer.shape[0] < 4:
        return [True] * len(cycles)
    turn = np.sign(shoelace_area(outer))
    signs = [np.sign(shoelace_area(r)) for r in rings]
    region = ring_polygon(outer)
    holes = [ring_polygon(r) for r, s in zip(rings, signs) if s == -turn]
    if holes:
        region = polygonal(region.difference(shapely.union_all(holes)))
    keep = []
    for r, s in zip(rings, signs):
        if s != turn or r.shape[0] < 4:
            keep.append(True)
            continue
        poly = ring_polygon(r)
        beyond = poly.difference(region).area if not poly.is_empty else 0.0
        length = float(np.sum(np.linalg.norm(np.diff(r, axis=0), axis=1)))
        local = beyond <= min(tol * length, 0.01 * poly.area)  # slivers along shared pieces, not a small component
        if local:
            logger.info("a further cycle of area %.6g lies inside the walked region (%.3g beyond it): a local "
                        "boundary, left out", poly.area, beyond)
        keep.append(not local)
    return keep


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


def _push_vertices(explorer: Explorer, walk, options: MapOptions, window: float,
                   known: dict | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
    """Configurations found beyond the walk's vertices along their outward bisectors (independent of the walk).

    ``known`` keeps each push-out's result by its inputs (the vertex, the
    bisector, the window, the starts and their seed), for walks run again.
    """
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
        key = (tr.z[b].tobytes(), normal.tobytes(), window, options.probe_starts, options.probe_seed + k)
        hit = known.get(key) if known is not None else None
        if hit is None:
            hit = push_out(form, tr.z[b], normal, window, n_starts=options.probe_starts, seed=options.probe_seed + k,
                           configuration=True)
            if known is not None:
                known[key] = hit
        s, z_out = hit[0], (None if hit[1] is None else hit[1].copy())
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


def _seed_unreached(explorer: Explorer, tol: float, options: MapOptions, rounds: int = 3,
                    per_face: int = 8, n_draws: int = 4096) -> int:
    """Seed the boundary curves around unreached parts of the walked region; the number of curves seeded.

    A curve that closes on itself without any corner or event (possible when
    a variable is periodic: the inner circle of an arm whose first joint turns
    fully) is met by no exploration from known points.  Points inside each face
    of the traced curves' arrangement within the walked boundary (one deep
    inside, ``per_face`` at random) are tested by a feasibility solve; from each
    unreachable one the nearest reachable output (:func:`nearest_reachable`, from
    the nearest traced configurations and the nearest of ``n_draws`` feasible
    ones drawn over the self-check's box) lies on a boundary curve, which is seeded there and explored.  The holes
    are then found among the faces as usual (:func:`tracer.maps.holes.add_holes`).
    """
    form = explorer.form
    ring = np.vstack(_polyline_of(explorer, explorer.boundary))
    region = even_odd_region([ring])
    if region.is_empty:
        return 0
    x0, y0, x1, y1 = region.bounds
    depth = max(20.0 * tol, 1e-4 * max(x1 - x0, y1 - y0))
    rng = np.random.default_rng(options.check_seed)
    seeded = 0
    space = DrawSpace(form) if not checkable(form) else None
    for _ in range(rounds):
        traced = [c.trace for c in explorer.curves if c.trace.r.shape[0] >= 2]
        zs, rs = np.vstack([t.z for t in traced]), np.vstack([t.r for t in traced])
        # feasible configurations drawn over the whole box: starts near the global optimum of each
        # nearest-point problem (its distance has local minima on the joints' limits)
        z_drawn, r_drawn = np.zeros((0, form.N)), np.zeros((0, 2))
        if space is not None:
            size = max(x1 - x0, y1 - y0)
            zlo, zhi = draw_box_of(space, zs, np.array([[x0 - size, y0 - size], [x1 + size, y1 + size]]))
            z_drawn = draw(space, rng, n_draws, np.array([[x0, y0], [x1, y1]]), zlo, zhi)
            ok, r_drawn = space.feasible(z_drawn)
            z_drawn, r_drawn = z_drawn[ok], r_drawn[ok]
        points = []
        grid = max(1e-4 * tol, 1e-12 * max(x1 - x0, y1 - y0))
        noded = shapely.set_precision(shapely.union_all([shapely.LineString(t.r) for t in traced]), grid)
        rings = [np.asarray(r.coords) for poly in getattr(region, "geoms", [region])
                 for r in [poly.exterior, *poly.interiors]]
        for face in faces([np.asarray(g.coords) for g in getattr(noded, "geoms", [noded])] + rings):
            core = face.buffer(-depth) if face.area >= depth * depth else None
            if core is None or core.is_empty or not region.contains(core.representative_point()):
                continue
            p = core.representative_point()
            points.append(np.array([p.x, p.y]))
            fx0, fy0, fx1, fy1 = core.bounds
            tries = rng.random((16 * per_face, 2)) * [fx1 - fx0, fy1 - fy0] + [fx0, fy0]
            inside = tries[shapely.contains_xy(core, tries[:, 0], tries[:, 1])][:per_face]
            points.extend(inside)
        new = 0
        for q in points:
            starts = starts_near(form, q, zs, rs, rng)
            if reachable(form, q, starts, least_squares_starts=2) is not None:
                continue
            best = np.argsort(np.linalg.norm(r_drawn - q, axis=1))[:8] if r_drawn.shape[0] else []
            near = nearest_reachable(form, q, starts[:4] + [z_drawn[k] for k in best])
            if near is None or near[1] <= tol:
                continue
            z, _ = near
            ev = form.evaluate(z)
            if min(polyline_distance(ev.r, t.r) for t in traced) <= tol:
                continue  # a traced curve bounds this unreached part already (a hole)
            logger.info("unreached point %s: seeding the boundary at %s", q, ev.r)
            if explorer.add_probe(z, active_set_of(form, ev.g), q - ev.r) is not None:
                new += 1
                explorer.trace_interior(boundary_only=not explorer.options.interior)
                traced = [c.trace for c in explorer.curves if c.trace.r.shape[0] >= 2]
        seeded += new
        if not new:
            break
    return seeded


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
    periods = periods_of(form)
    z_home = form.initial_guess() if periods is not None else None

    def near_home(z: np.ndarray) -> np.ndarray:
        """Whole turns of the periodic variables off ``z``: within half a turn of the home configuration."""
        return z if periods is None else z - periodic_offset(periods, z - z_home)

    points = []
    for i, p in enumerate(ex.points):
        p.z = near_home(p.z)
        ev = form.evaluate(p.z)
        u, v, w = form.coordinates(p.z)
        idx = list(p.active.indices)
        resid = float(np.max(np.abs(ev.g[idx] - p.active.targets(form.lo, form.hi)))) if idx else 0.0
        points.append(MapPoint(i, p.kind, p.active, p.z.copy(), ev.r.copy(), u, v, w, ev.g[:n_lim].copy(), form.mode(p.z),
                               p.on_boundary, resid, p.reason))
    curves = []
    for i, c in enumerate(ex.curves):
        tr = c.trace
        if periods is not None and tr.z.shape[0]:  # the whole curve by the same turns: it stays continuous
            tr.z = tr.z - periodic_offset(periods, tr.z[0] - z_home)
        u, v, w = form.coordinates_many(tr.z)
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
