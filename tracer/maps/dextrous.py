"""Dextrous workspaces ``A[a - b]``: every value of one intermediate in ``[a, b]`` reachable.

Thesis section 2.6.4.4: the dextrous set is the intersection of all
fixed-orientation sets ``A[w]``, ``w in [a, b]``, and is approximated by the
two ends, ``A[a] ∩ A[b]`` (eq. 2.30), checked at the mid value (eq. 2.31).
:func:`map_dextrous` computes both that intersection and the exact set

    D = {u : every w in [a, b] is feasible at u},

whose boundary also holds *envelope* curves (an input at a limit at an
interior extreme over w, :mod:`tracer.tasks.envelope`).  D is the union of the faces
of the arrangement of all candidate curves that pass the exact membership
test (:mod:`tracer.maps.range_check`); where it differs from the two-set
intersection, the result says so and by how much.
"""

from __future__ import annotations

import math
import time
from typing import Mapping

import numpy as np
import shapely
from shapely.ops import unary_union

from tracer.base.checks import check_count, check_options
from tracer.base.errors import EmptyWorkspaceError, InvalidInputError
from tracer.base.mechanism import ParallelMechanism
from tracer.base.options import MapOptions
from tracer.base.result import WorkspaceMap
from tracer.base.units import format_intermediate
from tracer.geometry.regions import (
    EMPTY,
    Source,
    boundary_hausdorff,
    directed_distance,
    even_odd_region,
    faces,
    insert_point,
    largest_polygon,
    ring_ccw,
)
from tracer.maps.dextrous_pieces import DextrousResult, build_pieces
from tracer.maps.range_check import DEFAULT_SAMPLES, reaches_range
from tracer.maps.workspace import map_workspace
from tracer.tasks.envelope import (
    Envelope,
    EnvelopeTask,
    envelope_seeds,
    full_intermediates,
    trace_envelope,
)
from tracer.tasks.task import FixedIntermediate

__all__ = ["DextrousResult", "map_dextrous"]


def _check_range(mechanism: ParallelMechanism, w_range: tuple[float, float], index: int) -> tuple[float, float]:
    try:
        a, b = (float(x) for x in w_range)
    except (TypeError, ValueError):
        raise InvalidInputError(f"range {w_range!r} must be two numbers (min, max)") from None
    name = mechanism.intermediate_names[index] if 0 <= index < mechanism.n_intermediates else f"w[{index}]"
    if math.isnan(a) or math.isnan(b) or math.isinf(a) or math.isinf(b):
        raise InvalidInputError(f"range of {name} ({a!r}, {b!r}) holds NaN or infinity; give finite numbers")
    def show(x: float) -> str:
        return f"{x:g} rad ({format_intermediate(x, True, '.4g')})" if name in mechanism.angle_names else f"{x:g}"

    if a > b:
        raise InvalidInputError(f"range of {name}: min {show(a)} is greater than max {show(b)}; give min <= max")
    lim = mechanism.intermediate_limits
    if a < lim.lo[index] or b > lim.hi[index]:
        raise InvalidInputError(
            f"range of {name} [{show(a)}, {show(b)}] leaves the mechanism's limits [{lim.lo[index]:g}, {lim.hi[index]:g}]"
        )
    return a, b


def _fixed_map(mechanism: ParallelMechanism, index: int, w_base: np.ndarray, value: float,
               options: MapOptions) -> WorkspaceMap | None:
    """``A[value]``, or None when it is empty; raise when its boundary does not close."""
    nw = mechanism.n_intermediates
    vals = w_base.copy()
    vals[index] = value
    task = FixedIntermediate(mechanism, list(vals), list(range(nw)))
    try:
        wmap = map_workspace(task, options=options)
    except EmptyWorkspaceError:
        return None
    if wmap.boundary_status or not wmap.boundary:
        raise InvalidInputError(
            f"the boundary of A[{task.label_suffix.strip()}] did not close ({wmap.boundary_status or 'no boundary'}); "
            "the range may reach orientations the mechanism barely attains: try a narrower range "
            "or a smaller chord tolerance"
        )
    return wmap


def _entries(pairs: Mapping[int, int], nv: int) -> str:
    return "[" + " ".join("1" if pairs.get(i) == 1 else "0" if pairs.get(i) == 0 else "-" for i in range(nv)) + "]"


def _fixed_sources(wmap: WorkspaceMap, which: str, w0: float) -> list[list[Source]]:
    """The boundary pieces of a fixed map as sources sharing their ends exactly, one list per cycle
    (every component and hole)."""
    groups = []
    nv = len(wmap.label_indices)
    for cycle, ring in zip(wmap.cycles(), _cycle_rings(wmap)):
        parts = [piece.polyline(wmap.curves[piece.curve].r) for piece in cycle]
        start, group = 0, []
        for piece, part in zip(cycle, parts):
            c = wmap.curves[piece.curve]
            end = start + part.shape[0] - 1
            pairs = {i: c.active.side_of(g) for i, g in enumerate(wmap.label_indices) if c.active.side_of(g) is not None}
            i, side = next(iter(pairs.items())) if len(pairs) == 1 else (-1, -1)
            u = ring[start : end + 1].copy()
            group.append(Source(f"{which}:{c.index}", "fixed-orientation", i, side, u, np.full(len(u), w0),
                                _entries(pairs, nv) + wmap.label_suffix, which, c.index))
            start = end
        groups.append(group)
    return groups


def _groups_region(groups: list[list[Source]]):
    """The region of a fixed map's source cycles (after snapping): every component, holes removed (even-odd)."""
    return even_odd_region(np.vstack([s.u[:-1] for s in group] + [group[0].u[:1]]) for group in groups if group)


def _cycle_rings(wmap: WorkspaceMap) -> list[np.ndarray]:
    """Each cycle's closed ring of output points (the pieces' polylines, shared ends once)."""
    rings = []
    for cycle in wmap.cycles():
        parts = [piece.polyline(wmap.curves[piece.curve].r) for piece in cycle]
        rings.append(np.vstack([q[:-1] for q in parts] + [parts[0][:1]]))
    return rings


def _cycles_region(wmap: WorkspaceMap):
    """The region of a fixed map from its rings: every component, holes removed (the even-odd rule)."""
    return even_odd_region(_cycle_rings(wmap))


def _snap(sources: list[Source], p: np.ndarray, w_p: float, tol: float) -> None:
    """Insert the point ``p`` into the fixed-orientation source it lies on (within ``tol``)."""
    best, best_d = None, tol
    for s in sources:
        if s.kind != "fixed-orientation":
            continue
        d = float(s.line().distance(shapely.points(p)))
        if d <= best_d:
            best, best_d = s, d
    if best is not None:
        best.u, best.w = insert_point(best.u, best.w, p, w_p)


def _envelopes(mechanism: ParallelMechanism, index: int, w_base: np.ndarray, a: float, b: float,
               maps: dict[str, WorkspaceMap], sources: list[Source], options: MapOptions, tol: float) -> list[Envelope]:
    """Trace every envelope seeded on A[a] or A[b]; snap its ends into the fixed-orientation sources."""
    out: list[Envelope] = []
    chord = options.trace
    for i in range(mechanism.n_inputs):
        for side in (0, 1):
            task = EnvelopeTask(mechanism, i, side, a, b, index, {j: w_base[j] for j in range(len(w_base)) if j != index})
            seeds = envelope_seeds(task, maps["min"], "min", a) + envelope_seeds(task, maps["max"], "max", b)
            for seed in seeds:
                if any(np.min(np.linalg.norm(e.u - seed.u, axis=1)) <= tol for e in out):
                    continue  # already on a traced envelope (traced from its other end)
                env = trace_envelope(task, seed, chord)
                if env is None:
                    continue
                out.append(env)
                for row in (0, -1):
                    _snap(sources, env.u[row], float(env.w[row]), tol)
    return out


def map_dextrous(mechanism: ParallelMechanism, w_range: tuple[float, float], index: int = 0, *,
                 exact: bool = True, options: MapOptions | None = None,
                 fixed: Mapping[int, float] | None = None, samples: int = DEFAULT_SAMPLES) -> DextrousResult:
    """Map the dextrous set ``A[a - b]`` of intermediate ``index`` over ``w_range = (a, b)`` (radians for angles).

    Parameters
    ----------
    mechanism : ParallelMechanism
    w_range : (float, float)
        The range ``[a, b]`` every point of the set must reach in full.
    index : int
        Which intermediate is ranged; the others are held at ``fixed``.
    exact : bool
        Also compute the exact set (envelopes and membership test), not only eq. 2.30.
    options : MapOptions, optional
        Options of the fixed-orientation maps and of the envelope tracing.
    fixed : mapping of int to float, optional
        Values of the other intermediates (required when there are any).
    samples : int
        Grid points over the range in the exact membership test.

    Raises
    ------
    InvalidInputError
        For a range with NaN, ``a > b``, outside the intermediate's limits, a
        serial mechanism, or a fixed-orientation boundary that does not close.
        An empty dextrous set is not an error: its area is 0.

    Examples
    --------
    >>> import math
    >>> from tracer.mechanisms import PlanarStewart
    >>> res = map_dextrous(PlanarStewart(), (math.radians(-10), math.radians(10)))
    >>> round(res.area_exact, 4), round(res.area_intersection, 4), res.check_2_31, len(res.pieces)
    (0.0986, 0.0986, 0.0, 5)
    """
    t0 = time.perf_counter()
    if not isinstance(mechanism, ParallelMechanism):
        raise InvalidInputError(f"{getattr(mechanism, 'name', mechanism)!r}: dextrous sets need a parallel mechanism "
                                "(explicit inputs v(u, w))")
    if not 0 <= index < mechanism.n_intermediates:
        raise InvalidInputError(f"intermediate index {index} out of range for {mechanism.name}")
    check_count("samples", samples)
    check_options(options, MapOptions)
    a, b = _check_range(mechanism, w_range, index)
    w_base = full_intermediates(mechanism, index, fixed)
    options = options or MapOptions()
    maps: dict[str, WorkspaceMap] = {}
    empty = []
    for key, value in (("min", a), ("max", b), ("mid", 0.5 * (a + b))):
        wmap = _fixed_map(mechanism, index, w_base, value, options)
        if wmap is None:
            empty.append(f"A[{mechanism.intermediate_names[index]} = {_fmt(mechanism, index, value)}]")
        else:
            maps[key] = wmap
    t_maps = time.perf_counter()
    chord = float(max((m.stats.get("chord_tolerance", 1e-6) for m in maps.values()), default=1e-6))
    tol = 20.0 * chord
    size = max((float(np.ptp(m.boundary_polyline(), axis=0).max()) for m in maps.values()), default=1.0)
    res = DextrousResult(mechanism, index, (a, b), w_base, maps, EMPTY, EMPTY if exact else None,
                         0.0, *((0.0, 0.0, 0.0) if exact else (float("nan"),) * 3), 0.0)
    res.stats.update({"chord_tolerance": chord, "map_seconds": t_maps - t0})
    if "min" not in maps or "max" not in maps:
        res.note = f"{' and '.join(empty)} empty: no position reaches the whole range"
        res.stats["seconds"] = time.perf_counter() - t0
        return res
    groups_a, groups_b = _fixed_sources(maps["min"], "min", a), _fixed_sources(maps["max"], "max", b)
    sources = [s_ for group in groups_a + groups_b for s_ in group]
    envs: list[Envelope] = []
    if exact and b > a:
        envs = _envelopes(mechanism, index, w_base, a, b, maps, sources, options.resolved(size), tol)
    # every component of both ends (outer cycles minus holes), from the sources (with the envelopes' ends)
    inter = _groups_region(groups_a).intersection(_groups_region(groups_b))
    res.intersection = inter
    res.area_intersection = float(inter.area)
    step = 1e-3 * size
    res.check_2_31 = directed_distance(inter, _cycles_region(maps["mid"]) if "mid" in maps else EMPTY, step)
    for k, e in enumerate(envs):
        label = f"envelope of {mechanism.input_names[e.input_index]} {'max' if e.side else 'min'}"
        sources.append(Source(f"env:{k}", "envelope", e.input_index, e.side, e.u, e.w, label))
    res.envelopes = envs
    region = inter
    if exact:
        if b > a:
            kept = []
            for f in faces([s.u for s in sources]):
                p = f.representative_point()
                if inter.contains(p) and reaches_range(mechanism, np.array([p.x, p.y]), w_base, index, a, b, samples):
                    kept.append(f)
            region = unary_union(kept) if kept else EMPTY
        res.exact = region
        res.area_exact = float(region.area)
        res.difference_area = float(inter.symmetric_difference(region).area)
        res.hausdorff = boundary_hausdorff(inter, region, 1e-9 * size)
    poly = largest_polygon(region)
    if poly is not None:
        res.pieces = build_pieces(res, ring_ccw(poly), sources, tol)
        n_parts = len(getattr(region, "geoms", [region]))
        if n_parts > 1 or len(poly.interiors):
            res.note = f"the set has {n_parts} parts and {len(poly.interiors)} holes; pieces describe the largest part's outer boundary"
    else:
        res.note = "no position reaches the whole range: the dextrous set is empty"
    t_check = time.perf_counter()
    if options.check_samples:
        _check_dextrous(res, maps, region if exact else None, w_base, a, b, tol, options.check_samples,
                        options.check_seed, samples)
    res.stats.update({"seconds": time.perf_counter() - t0, "envelopes": len(envs), "sources": len(sources),
                      "check_seconds": time.perf_counter() - t_check})
    return res


def _check_dextrous(res: DextrousResult, maps: dict[str, WorkspaceMap], region, w_base: np.ndarray, a: float,
                    b: float, tol: float, n_samples: int, seed: int, range_samples: int, grid: int = 65) -> None:
    """The dextrous set's self-check: its fixed maps verified, random outputs tested for membership.

    Random outputs over the box of ``A[min] ∩ A[max]`` (widened) are tested on
    a grid of the ranged intermediate in one batch: a point of the set (deeper
    than ``tol``) that some grid value takes outside the limits means the set
    is too large; a point outside the set that every grid value keeps within
    the limits is tested exactly (:func:`~tracer.maps.range_check.reaches_range`)
    and, when it reaches the whole range, means a part of the set is missing.
    """
    problems = [f"A[{key}] {maps[key].check_status.removeprefix('not verified: ')}" for key in ("min", "max", "mid")
                if key in maps and maps[key].check_status]
    mech, index = res.mechanism, res.index
    check = {"samples": 0, "outside": 0, "inside_not_reaching": 0, "seed": seed}
    if region is None:
        res.note = (res.note + "; " if res.note else "") + "the eq. 2.30 intersection alone is not self-checked"
    elif not res.intersection.is_empty:
        rng = np.random.default_rng(seed)
        # the box of every component of the fixed maps (the set lies in A[min] ∩ A[max], all of their parts)
        x0, y0, x1, y1 = unary_union([_cycles_region(maps[k]) for k in ("min", "max")] + [res.intersection]).bounds
        pad = 0.25 * max(x1 - x0, y1 - y0)
        us = np.array([x0 - pad, y0 - pad]) + np.array([x1 - x0 + 2 * pad, y1 - y0 + 2 * pad]) * rng.random((n_samples, 2))
        ws = np.linspace(a, b, grid) if b > a else np.array([a])
        w_rows = np.tile(np.asarray(w_base, float), (ws.size, 1))
        w_rows[:, index] = ws
        vals = mech.inputs_many(np.repeat(us, ws.size, axis=0), np.tile(w_rows, (n_samples, 1)))
        lim = mech.input_limits
        with np.errstate(invalid="ignore"):
            viol = np.max(np.maximum(lim.lo - vals, vals - lim.hi), axis=1).reshape(n_samples, ws.size).max(axis=1)
        viol = np.where(np.isfinite(viol), viol, np.inf)
        d_out = shapely.distance(region, shapely.points(us)) if not region.is_empty else np.full(n_samples, np.inf)
        inside = shapely.contains_xy(region, us[:, 0], us[:, 1])
        deep = inside & (shapely.distance(region.boundary, shapely.points(us)) > tol) if not region.is_empty else inside
        check["samples"] = int(n_samples)
        bad_in = int(np.sum(deep & (viol > 1e-9)))
        cand = np.flatnonzero(~inside & (d_out > tol) & (viol <= 0.0))
        bad_out = sum(1 for k in cand if reaches_range(mech, us[k], w_base, index, a, b, range_samples))
        check.update(outside=int(bad_out), inside_not_reaching=bad_in)
        if bad_out:
            problems.append(f"{bad_out} of {n_samples} sampled positions reach the whole range outside the set")
        if bad_in:
            problems.append(f"{bad_in} of {n_samples} sampled positions inside the set do not reach the whole range")
    res.stats["check"] = check
    res.check_status = ("not verified: " + "; ".join(problems)) if problems else ""


def _fmt(mechanism: ParallelMechanism, index: int, value: float) -> str:
    return format_intermediate(value, mechanism.intermediate_names[index] in mechanism.angle_names)
