"""Three-dimensional workspaces: points, lines and surfaces of a task with 3 outputs.

For a task whose outputs are its variables (a fixed-orientation workspace:
``R(z) = z``), every feasible point with a limit at its bound is on the
boundary, so the topology is: bifurcation points (three or more limits at
bounds), bifurcation lines (two limits at bounds, traced as 3-D curves by the
same tracer) and boundary surfaces (one limit at a bound, each bounded by the
lines that carry its limit).  The z range comes from a small optimization and
the volume from horizontal slices, each mapped as a planar workspace.
"""

from __future__ import annotations

import logging
import time
from dataclasses import replace
from typing import Any, Callable

import numpy as np

from tracer.base.active import ActiveSet
from tracer.topology.corners import all_corners
from tracer.base.errors import InvalidInputError
from tracer.topology.explore import Explorer
from tracer.topology.loops import trace_missing_loops
from tracer.base.options import MapOptions, TraceOptions
from tracer.base.parallel import Executor, run_all
from tracer.base.result import MapCurve, MapPoint
from tracer.topology.seed import radiating_point
from tracer.core.curves import curve_system
from tracer.topology.seed import active_set_of
from tracer.tasks.slices import horizontal_slice, vertical_plane
from tracer.base.status import CurveStatus
from tracer.core.trace import CurveTracer
from tracer.core.standard_form import StandardForm
from tracer.base.status import CurveKind, PointKind
from tracer.maps.selfcheck import checkable, self_check
from tracer.maps.workspace import _to_map as workspace_to_map
from tracer.maps.spatial_check import check_volume, empty_slice_check
from tracer.maps.spatial_result import SpatialMap, Surface
from tracer.maps.spatial_extremes import home_side, line_extremes, surface_poles, z_range
from tracer.maps.spatial_reuse import SliceTemplate, labeled_crossings, slice_from_template, slice_template
from tracer.base.checks import check_count, check_options, check_positive

__all__ = ["Surface", "SpatialMap", "map_spatial", "z_range"]

logger = logging.getLogger(__name__)


#: Slices traced from their interval's template (:mod:`tracer.maps.spatial_reuse`) use this multiple of the
#: chord tolerance: their areas integrate the traced tangents (Hermite), accurate far below the tolerance
#: (the Hermite error grows as the tolerance cubed: 3x gives ~2e-7 relative at the default 1e-4).
REUSED_COARSENING = 3.0
#: ... but never coarser than this fraction of the slices' size (their steps are not capped by ``max_step``).
REUSED_COARSEST = 3e-4

#: Longest step on a spatial map whose variables are all outputs (lengths), relative to its size.
LENGTH_STEP = 0.1

#: Intervals longer than this fraction of the z range get two more nodes and the smoothing substitution.
LONG_INTERVAL = 0.15


def _length_steps(form: StandardForm, options: MapOptions, size: float) -> MapOptions:
    """``options`` with steps up to ``LENGTH_STEP`` of the workspace's ``size`` where every variable is an output.

    ``max_step`` is in the configuration's units, which mix lengths and
    angles in general.  Where the configuration is the outputs (the lines of
    a fixed orientation in space), it is a length, and a cap of 0.1 would
    make a workspace 20 units across take a step every 0.5 % of it.  The
    lines' steps are then capped at the larger of ``max_step`` and
    ``LENGTH_STEP * size``; the chord tolerance and the Hermite check still
    set them where a line bends.  (The slices keep their own caps: the
    middle slice of each interval ``max_step``, the others a quarter of their
    size, see :func:`_volume`.)
    """
    if form.N != form.k or not size > 0.0:
        return options
    cap = max(options.trace.max_step, LENGTH_STEP * size)
    return replace(options, trace=replace(options.trace, max_step=cap))


def _gauss_nodes(breaks: list[float], nodes: int,
                 blocks: list[range] | None = None) -> tuple[list[tuple[float, float]], list[int]]:
    """``(z, weight)`` of composite Gauss-Legendre with ``nodes`` per interval between ``breaks``.

    Where a piece of a slice appears or vanishes, at the intervals' ends, the
    area has terms like ``(b - z)^{3/2}``, which Gauss-Legendre integrates
    slowly.  A long interval (over ``LONG_INTERVAL`` of the range) gets
    ``nodes + 2`` nodes after the substitution ``z = a + (b - a)(3s^2 - 2s^3)``,
    whose derivative ``6 s (1 - s)`` smooths such terms at both ends.  On the
    6-3 platform's A[0,0,0] this takes the volume's error from 1.6e-5 to 2.3e-7
    with 28 slices instead of 24.

    Returns the nodes ``(z, weight)`` and, per interval, the index of its
    middle node (where the slices' full self-check runs); ``blocks`` (a list)
    receives each interval's range of node indices.

    >>> nodes, middles = _gauss_nodes([0.0, 0.1, 1.0], 3)  # a short interval (3 nodes), a long one (5, smoothed)
    >>> len(nodes), middles
    (8, [1, 5])
    >>> round(sum(w * z ** 3 for z, w in nodes), 9)
    0.25
    """
    span = breaks[-1] - breaks[0] if len(breaks) > 1 else 0.0
    out: list[tuple[float, float]] = []
    middles: list[int] = []
    for a, b in zip(breaks[:-1], breaks[1:]):
        if b - a <= 1e-12:
            continue
        long = b - a > LONG_INTERVAL * span
        middles.append(len(out) + (nodes + 2 if long else nodes) // 2)
        if blocks is not None:
            blocks.append(range(len(out), len(out) + (nodes + 2 if long else nodes)))
        if long:
            x, wts = np.polynomial.legendre.leggauss(nodes + 2)
            for xi, wi in zip(x, wts):
                t = 0.5 * (xi + 1.0)
                out.append((float(a + (b - a) * t * t * (3.0 - 2.0 * t)), float((b - a) * 0.5 * wi * 6.0 * t * (1.0 - t))))
            continue
        x, wts = np.polynomial.legendre.leggauss(nodes)
        for xi, wi in zip(x, wts):
            out.append((float(0.5 * (a + b) + 0.5 * (b - a) * xi), float(0.5 * (b - a) * wi)))
    return out, middles


def map_spatial(
    form: StandardForm,
    *,
    options: MapOptions | None = None,
    volume: bool = True,
    gauss_nodes: int = 6,
    slice_tolerance: float = 1e-4,
    progress: Callable[[str], None] | None = None,
    executor: Executor | None = None,
) -> SpatialMap:
    """Map a 3-D workspace: every bifurcation point, line and surface, its z range and volume.

    Parameters
    ----------
    form : StandardForm
        A task with three outputs (x, y, z), e.g. ``FixedIntermediate(Stewart63(), [0, 0, 0])``.
    volume : bool
        Integrate the volume from horizontal slices (composite Gauss-Legendre,
        ``gauss_nodes`` per interval between the z values of points and line extremes; two more,
        with a smoothing substitution, on intervals longer than 15 % of the z range).
    slice_tolerance : float
        Relative chord tolerance of the slices (their areas use the traced
        tangents, so a coarse tolerance still gives accurate areas).  The middle
        slice of each interval is mapped in full at this tolerance; the others
        trace its boundary's curves again from their corners
        (:mod:`tracer.maps.spatial_reuse`) at ``REUSED_COARSENING`` times it
        (at most ``REUSED_COARSEST`` of the size); ``stats["slices_reused"]``
        counts them.
    executor : Executor, optional
        Map the volume's slices there (a ``distributed.Client``, a
        ``concurrent.futures`` pool: :func:`tracer.base.parallel.run_all`).
        Each slice is mapped by the same function either way, so the volume
        equals the serial one.
    """
    t0 = time.perf_counter()
    if not isinstance(form, StandardForm):
        raise InvalidInputError(f"map_spatial needs a task with 3 outputs (e.g. FixedIntermediate(mechanism, angles)), "
                                f"not {form!r}")
    if form.k != 3:
        raise InvalidInputError(f"map_spatial needs a task with 3 outputs; this one has {form.k}")
    check_count("gauss_nodes", gauss_nodes)
    check_positive("slice_tolerance", slice_tolerance)
    options = check_options(options, MapOptions) or MapOptions()
    say = progress or (lambda msg: None)
    rad = radiating_point(form)
    mode = form.mode(rad.z)
    side = home_side(form, rad.r)
    z_lo, z_hi, arg_lo, arg_hi = z_range(form, [rad.z], side)
    size = 2.0 * max(float(np.linalg.norm(form.evaluate(z).r - rad.r)) for z in (arg_lo, arg_hi))
    options = _length_steps(form, options.resolved(size), size)
    ex = Explorer(form, options)
    for z_ext in (arg_hi, arg_lo):
        for active, z in _corners_near(form, z_ext, options):
            ex.add_point(z, active, PointKind.BIFURCATION)
    if not ex.points:
        # no corner reachable from the extremes: fall back to solving every combination
        for active, z in all_corners(form, rad.z, mode):
            ex.add_point(z, active, PointKind.BIFURCATION)
    say(f"{len(ex.points)} seed corners")
    ex.trace_interior()
    say(f"{len(ex.curves)} lines traced")
    points, lines = _points_and_lines(form, ex)
    surfaces = _surfaces(points, lines)
    starts = [rad.z, arg_lo, arg_hi] + [p.z for p in points]
    z_lo, z_hi, arg_lo, arg_hi = z_range(form, starts, side)
    out = SpatialMap(
        mechanism=getattr(form, "mechanism").describe() if getattr(form, "mechanism", None) else {},
        workspace=form.workspace, task=form.describe(),
        input_names=tuple(form.g_names[i] for i in form.label_indices), label_indices=tuple(form.label_indices),
        lo=form.lo.copy(), hi=form.hi.copy(), radiating_point=rad.r.copy(), mode=mode, label_suffix=form.label_suffix,
        points=points, lines=lines, surfaces=surfaces, z_min=z_lo, z_max=z_hi, z_argmin=arg_lo, z_argmax=arg_hi,
    )
    t_topology = time.perf_counter()
    slice_checks: list[dict[str, Any]] = []
    if volume:
        out.volume, out.slices, out.contours, slice_checks = _volume(form, out, gauss_nodes, slice_tolerance, say,
                                                                     executor, options.check_samples, options.check_seed)
    t_volume = time.perf_counter()
    out.stats.update({"seconds": time.perf_counter() - t0, "topology_seconds": t_topology - t0,
                      "points_traced": int(sum(c.n_points for c in lines)), "slices": len(out.slices)})
    if volume:
        check_volume(form, out, slice_checks, options)
        # the z range's samples and every slice's own check (run where the slice was mapped)
        out.stats["check_seconds"] = time.perf_counter() - t_volume + sum(c.get("seconds", 0.0) for c in slice_checks)
    out.stats["seconds"] = time.perf_counter() - t0
    return out


def _corners_near(form: StandardForm, z0: np.ndarray, options: MapOptions) -> list[tuple[ActiveSet, np.ndarray]]:
    """Corners reached from a boundary point: itself, or the ends of its line, or of a line
    met by following its surface in a vertical plane."""
    active = active_set_of(form, form.evaluate(z0).g, 1e-7)
    if len(active) + form.m >= form.N:
        return [(active, z0)]
    if len(active) + form.m == form.N - 1:
        out = []
        system = curve_system(form, active)
        ev = form.evaluate(z0)
        t, _ = system.tangent(ev, z0)
        for sign in (1.0, -1.0):
            res = CurveTracer(form, active, options.trace, system=system).trace(z0, sign * t)
            if res.status is CurveStatus.BOUND_REACHED and res.event.index is not None:
                out.append((res.active.plus(res.event.index, res.event.side or 0), res.z[-1]))
        return out
    if len(active) + form.m == form.N - 2 and form.k == 3:
        r = form.evaluate(z0).r
        theta = float(np.arctan2(r[1], r[0])) if np.hypot(r[0], r[1]) > 1e-9 else 0.0
        section = vertical_plane(form, theta)
        system = curve_system(section, active)
        ev = section.evaluate(z0)
        t, _ = system.tangent(ev, z0)
        res = CurveTracer(section, active, options.trace, system=system).trace(z0, t)
        if res.status is CurveStatus.BOUND_REACHED and res.event.index is not None:
            return _corners_near(form, res.z[-1], options)
    return []


def _points_and_lines(form: StandardForm, ex: Explorer) -> tuple[list[MapPoint], list[MapCurve]]:
    points = []
    for i, p in enumerate(ex.points):
        ev = form.evaluate(p.z)
        u, v, w = form.coordinates(p.z)
        idx = list(p.active.indices)
        resid = float(np.max(np.abs(ev.g[idx] - p.active.targets(form.lo, form.hi)))) if idx else 0.0
        points.append(MapPoint(i, p.kind, p.active, p.z.copy(), ev.r.copy(), u, v, w, ev.g.copy(), form.mode(p.z),
                               True, resid, p.reason))
    lines = []
    for i, c in enumerate(ex.curves):
        tr = c.trace
        coords = [form.coordinates(z) for z in tr.z]
        lines.append(MapCurve(
            i, CurveKind(tr.kind), c.label_active or tr.active, tr.z, tr.r,
            np.array([x[0] for x in coords]), np.array([x[1] for x in coords]), np.array([x[2] for x in coords]),
            tr.g, tr.normals, tr.lam, tr.status, tr.event.reason, c.start, c.end,
            form.mode(tr.z[tr.z.shape[0] // 2]), True, True,
        ))
    return points, lines


def _surfaces(points: list[MapPoint], lines: list[MapCurve]) -> list[Surface]:
    found: dict[tuple[int, int], Surface] = {}
    for li, c in enumerate(lines):
        for i, side in zip(c.active.indices, c.active.sides):
            s = found.setdefault((i, side), Surface(ActiveSet.of({i: side}), [], []))
            s.lines.append(li)
    for pi, p in enumerate(points):
        for i, side in zip(p.active.indices, p.active.sides):
            if (i, side) in found:
                found[(i, side)].points.append(pi)
    return [found[key] for key in sorted(found)]


def _crossings(section: StandardForm, lines: list[MapCurve], height: float) -> list[np.ndarray]:
    """Where the 3-D lines cross the plane: the corners of the slice, solved exactly."""
    return [z for _, z in labeled_crossings(section, lines, height)]


def _slice_map(section: StandardForm, corners: list[np.ndarray], opts: MapOptions, retries: int = 2,
               keep: list[Explorer] | None = None):
    """Map a slice from its known corners: trace its curves and walk every component.

    A walk that fails (features finer than the chord tolerance, e.g. islands
    1e-4 wide beside the main piece) is retried at a 30 times finer tolerance.
    ``keep`` (a list) receives the exploration of a walk that closed.
    """
    if not corners:
        return None
    wmap, failed = _slice_once(section, corners, opts, keep)
    if failed and retries > 0:
        finer = replace(opts, trace=replace(opts.trace, chord_tolerance=opts.trace.chord_tolerance / 30.0))
        return _slice_map(section, corners, finer, retries - 1, keep)
    if wmap is not None and failed:
        wmap.boundary_status = failed
    return wmap


def _slice_once(section: StandardForm, corners: list[np.ndarray], opts: MapOptions,
                keep: list[Explorer] | None = None):
    ex = Explorer(section, opts)
    for z in corners:
        ex.add_point(z, active_set_of(section, section.evaluate(z).g, 1e-9), PointKind.BIFURCATION)
    ex.trace_interior()
    tol = 10.0 * float(opts.trace.chord_tolerance) + 1e-9
    cycles, failed = ex.walk_unvisited(tol)
    if not failed:
        # closed curves of limits that no corner reaches (a leg's inner sphere inside the set: a hole)
        loops, problems = trace_missing_loops(ex, tol)
        cycles.extend(loops)
        failed = "; ".join(problems)
    if not cycles:
        return None, failed or "no cycle"
    ex.boundary, ex.extra_cycles = cycles[0], cycles[1:]
    if keep is not None and not failed:
        keep.append(ex)
    return workspace_to_map(section, ex, np.zeros(2), section.mode(corners[0])), failed


def _slice_task(form: StandardForm, lines: list[MapCurve], z: float, opts: MapOptions, check: int = 0,
                seed: int = 0, template: SliceTemplate | None = None,
                make_template: bool = False) -> tuple[float, list[tuple[ActiveSet, np.ndarray]] | None, dict[str, Any]]:
    """Map the slice at height ``z``: ``(area, boundary pieces, check)``, ``(0, None, check)`` if it failed.

    ``check`` (a sample count; 0: none) runs the planar self-check on the
    slice: random configurations in its plane must map into its region; a
    negative count also tests face points and corners.  A slice with no
    corner is tested for emptiness by the same samples.

    With a ``template`` (another slice of the same interval,
    :mod:`tracer.maps.spatial_reuse`) only its curves are traced, from their
    corners; if that fails the slice is mapped in full.  ``make_template``
    puts this slice's template (or None) in ``check["template"]``.
    """
    section = horizontal_slice(form, z)
    info: dict[str, Any] = {"z": float(z)}
    wmap = None
    if template is not None:
        wmap = slice_from_template(section, lines, z, opts, template)
        info["reused"] = wmap is not None
    if wmap is None:
        crossings = labeled_crossings(section, lines, z)
        keep: list[Explorer] = []
        wmap = _slice_map(section, [c for _, c in crossings], opts, keep=keep if make_template else None)
        if make_template:
            size = max((float(np.linalg.norm(section.evaluate(c).r)) for _, c in crossings), default=1.0)
            info["template"] = slice_template(keep[-1], crossings, size) if keep and wmap is not None \
                and not wmap.boundary_status else None
    n_check = abs(int(check))
    if wmap is not None and wmap.boundary_status:
        logger.warning("slice z = %.6g: %s", z, wmap.boundary_status)
        info["failed"] = wmap.boundary_status
        return 0.0, None, info
    t_check = time.perf_counter()
    why_not = checkable(section) if n_check else ""
    if why_not:
        info["unchecked"] = why_not
    elif n_check:
        tol = 10.0 * float(opts.trace.chord_tolerance) + 1e-9
        if wmap is None:
            info.update(empty_slice_check(section, lines, n_check, seed))
            if info.get("outside"):
                info["failed"] = f"no corner, but {info['outside']} feasible samples in the plane"
        else:
            full = check < 0
            # the light check: a fixed budget of draws in the plane; the full one also corners and face points
            rep = self_check(section, wmap, samples=n_check, seed=seed, tol=tol, outside_points=100 if full else 0,
                             corner_starts=4 if full else 0, face_points=full, max_draws=None if full else 1000)
            # a small slice may take no sample of the light budget: only what was found outside counts
            found = rep.outside or rep.infeasible or rep.probes_outside or rep.unreached
            info.update(samples=rep.samples, outside=rep.outside, status=rep.status if found else "", full=full)
    info["seconds"] = time.perf_counter() - t_check
    if wmap is None:
        logger.info("slice z = %.6g: no corner", z)
        return 0.0, None, info
    pieces = [(wmap.curves[b.curve].active, b.polyline(wmap.curves[b.curve].r))
              for cycle in [wmap.boundary, *wmap.extra_cycles] for b in cycle]
    return wmap.area(), pieces, info


def _volume(form: StandardForm, smap: SpatialMap, nodes: int, rel_tol: float, say: Callable[[str], None],
            executor: Executor | None = None, check_samples: int = 0, check_seed: int = 0):
    """Integrate slice areas between the z values where the slice topology can change."""
    breaks = {smap.z_min, smap.z_max}
    breaks.update(float(p.r[2]) for p in smap.points)
    for c in smap.lines:
        breaks.update(line_extremes(form, c))
    starts = [z for z in (smap.z_argmin, smap.z_argmax) if z is not None]
    poles = surface_poles(form, smap.lines, starts, smap.z_min, smap.z_max) if starts else []
    smap.stats["surface_poles"] = len(poles)
    breaks.update(poles)
    zs = sorted(z for z in breaks if smap.z_min - 1e-12 <= z <= smap.z_max + 1e-12)
    merged = [zs[0]]
    for z in zs[1:]:
        if z - merged[-1] > 1e-3 * (smap.z_max - smap.z_min):
            merged.append(z)
    size = 2.0 * max(float(np.linalg.norm(p.r[:2])) for p in smap.points) if smap.points else 1.0
    opts = MapOptions(trace=TraceOptions(), interior=False, relative_tolerance=rel_tol).resolved(size)
    contours: list[tuple[float, list[tuple[ActiveSet, np.ndarray]]]] = []
    blocks: list[range] = []
    gauss, middles = _gauss_nodes(merged, nodes, blocks)

    lines = smap.lines
    if executor is not None and hasattr(executor, "scatter"):
        # a Dask client: ship the lines to the workers once, not once per slice
        [lines] = executor.scatter([lines], broadcast=True)
    # every slice's own samples; the full planar check (face points, corners) at the middle node of each interval
    light = max(check_samples // 5, 50) if check_samples else 0
    results: list[tuple[float, list | None, dict] | None] = [None] * len(gauss)
    # slices traced from a template: coarser steps (their areas use the traced tangents), no step cap but the
    # chord tolerance; a slice mapped in full after a failed template falls back to these too
    chord = min(REUSED_COARSENING * opts.trace.chord_tolerance, REUSED_COARSEST * size)
    reused_opts = replace(opts, trace=replace(opts.trace, chord_tolerance=chord,
                                              max_step=max(opts.trace.max_step, 0.25 * size)))

    def run(todo: list[int], templates: dict[int, SliceTemplate | None] | None) -> None:
        def done(j: int, out: tuple[float, list | None, dict]) -> None:
            i = todo[j]
            results[i] = out
            if out[1] is not None:
                say(f"slice at z = {gauss[i][0]:.4f}: area {out[0]:.6f}")

        jobs = [(form, lines, gauss[i][0], opts if templates is None else reused_opts,
                 (-check_samples if templates is None and check_samples else light),
                 check_seed + i) + ((None, True) if templates is None else (templates.get(i),))
                for i in todo]
        run_all(_slice_task, jobs, executor, done)

    # the middle node of each interval in full (its template kept), then the others from their interval's template
    run(list(middles), None)
    kept = [results[m][2].pop("template", None) for m in middles]
    templates = {i: t for t, block in zip(kept, blocks) for i in block}
    run([i for i in range(len(gauss)) if i not in set(middles)], templates)
    for (z, _), out in zip(gauss, results):
        if out is not None and out[1] is not None:
            contours.append((z, out[1]))
    smap.stats["slices_reused"] = sum(1 for out in results if out is not None and out[2].get("reused"))
    total, samples, checks = 0.0, [], []
    for (z, weight), (val, _, info) in zip(gauss, results):
        samples.append((z, val))
        checks.append(info)
        total += weight * val
    return total, samples, contours, checks
