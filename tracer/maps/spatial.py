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
from dataclasses import dataclass, field, replace
from typing import Any, Callable

import numpy as np
from scipy.optimize import minimize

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
from tracer.core.newton import newton
from tracer.maps.selfcheck import checkable, self_check
from tracer.maps.workspace import _to_map as workspace_to_map
from tracer.base.checks import check_count, check_options, check_positive

__all__ = ["Surface", "SpatialMap", "map_spatial", "z_range"]

logger = logging.getLogger(__name__)


@dataclass
class Surface:
    """A boundary surface: one limit at one bound, with the lines and points on its rim."""

    active: ActiveSet
    lines: list[int]
    points: list[int]


@dataclass
class SpatialMap:
    """The topology, extent and volume of a 3-D workspace."""

    mechanism: dict[str, Any]
    workspace: str
    task: dict[str, Any]
    input_names: tuple[str, ...]
    label_indices: tuple[int, ...]
    lo: np.ndarray
    hi: np.ndarray
    radiating_point: np.ndarray
    mode: str
    label_suffix: str
    points: list[MapPoint] = field(default_factory=list)
    lines: list[MapCurve] = field(default_factory=list)
    surfaces: list[Surface] = field(default_factory=list)
    z_min: float = float("nan")
    z_max: float = float("nan")
    #: Configurations ``z`` where the z extremes are attained.
    z_argmin: np.ndarray | None = None
    z_argmax: np.ndarray | None = None
    volume: float = float("nan")
    #: ``(z, area)`` of the slices the volume was integrated from.
    slices: list[tuple[float, float]] = field(default_factory=list)
    #: Boundary of each slice: ``(z, [(active set of the piece, (n, 2) polyline in x, y), ...])``;
    #: the active set names the surface the piece lies on.
    contours: list[tuple[float, list[tuple[ActiveSet, np.ndarray]]]] = field(default_factory=list)
    stats: dict[str, Any] = field(default_factory=dict)
    #: ``""`` when every slice closed and the self-check passed (or did not run), else what failed,
    #: e.g. ``"not verified: 140 of 300 samples outside the z range [6.16, 12.9]"``.
    check_status: str = ""
    #: What the map could not check or changed on its own.
    notes: list[str] = field(default_factory=list)

    @property
    def status(self) -> str:
        """``""`` for a volume that closed and passed its self-check, else why not."""
        return self.check_status


def _limit_constraints(form: StandardForm) -> dict:
    lo_mask, hi_mask = np.isfinite(form.lo), np.isfinite(form.hi)
    return {
        "type": "ineq",
        "fun": lambda z: np.concatenate([form.evaluate(z).g[lo_mask] - form.lo[lo_mask],
                                         form.hi[hi_mask] - form.evaluate(z).g[hi_mask]]),
        "jac": lambda z: np.vstack([form.evaluate(z).dg[lo_mask], -form.evaluate(z).dg[hi_mask]]),
    }


def _extreme_z(form: StandardForm, starts: list[np.ndarray], sign: float,
               side: tuple[float, float] | None = None) -> tuple[float, np.ndarray]:
    """Minimize ``sign * z`` over the feasible set (SLSQP, several starts).

    ``side = (s, z_b)`` keeps ``s * (z - z_b) >= 0`` (the home side of the base plane): an optimizer may
    otherwise step over the gap to the mirror image, a separate component.
    """
    cons = [_limit_constraints(form)]
    if side is not None:
        s_side, z_b = side
        cons.append({"type": "ineq", "fun": lambda z: np.array([s_side * (form.evaluate(z).r[2] - z_b)]),
                     "jac": lambda z: s_side * form.evaluate(z).dr[2][None]})
    best_val, best_z = np.inf, starts[0]
    for z0 in starts:
        if side is not None and side[0] * (form.evaluate(z0).r[2] - side[1]) < 0.0:
            continue
        res = minimize(lambda z: sign * form.evaluate(z).r[2], z0, jac=lambda z: sign * form.evaluate(z).dr[2],
                       constraints=cons, method="SLSQP", options={"maxiter": 200, "ftol": 1e-14})
        ev = form.evaluate(res.x)
        if form.violation(ev.g) <= 1e-9 and sign * ev.r[2] < best_val:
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


def _line_extremes(form: StandardForm, line: MapCurve) -> tuple[float, float]:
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
    eq = {"type": "eq", "fun": lambda z: form.evaluate(z).g[idx] - targets,
          "jac": lambda z: form.evaluate(z).dg[idx]}
    cons = [_limit_constraints(form), eq] + ([{"type": "eq", "fun": lambda z: form.evaluate(z).h,
                                               "jac": lambda z: form.evaluate(z).dh}] if form.m else [])
    for j, (k, sign) in enumerate(((int(np.argmin(r[:, 2])), 1.0), (int(np.argmax(r[:, 2])), -1.0))):
        if k in (0, n - 1):
            continue  # at an end point (a corner): exact already
        res = minimize(lambda z: sign * form.evaluate(z).r[2], line.z[k], jac=lambda z: sign * form.evaluate(z).dr[2],
                       constraints=cons, method="SLSQP", options={"maxiter": 50, "ftol": 1e-14})
        ev = form.evaluate(res.x)
        zz = float(ev.r[2])
        # the same piece of the line: near the traced extreme, every limit held, the line's at their bounds
        near = float(np.linalg.norm(ev.r - r[k])) <= 4.0 * float(np.max(np.linalg.norm(np.diff(r, axis=0), axis=1)))
        if (near and form.violation(ev.g) <= 1e-9 and float(np.max(np.abs(ev.g[idx] - targets))) <= 1e-9
                and sign * (zz - out[j]) <= 0.0):
            out[j] = zz
    return out[0], out[1]


def _surface_poles(form: StandardForm, lines: list[MapCurve], starts: list[np.ndarray], z_lo: float,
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
    for i in range(form.p):
        for side in (0, 1):
            bound = form.hi[i] if side else form.lo[i]
            if not np.isfinite(bound):
                continue
            seeds = list(starts)
            for c in lines:
                if (i, side) in zip(c.active.indices, c.active.sides) and c.n_points:
                    seeds.append(c.z[c.n_points // 2])
            cons = [{"type": "eq", "fun": lambda z, i=i, b=bound: np.array([form.evaluate(z).g[i] - b]),
                     "jac": lambda z, i=i: form.evaluate(z).dg[i][None]}]
            if form.m:
                cons.append({"type": "eq", "fun": lambda z: form.evaluate(z).h, "jac": lambda z: form.evaluate(z).dh})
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
                        res = minimize(lambda z: sign * form.evaluate(z).r[2], z0,
                                       jac=lambda z: sign * form.evaluate(z).dr[2], constraints=cons,
                                       method="SLSQP", options={"maxiter": 60, "ftol": 1e-13})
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


def _gauss_nodes(breaks: list[float], nodes: int) -> list[tuple[float, float]]:
    """``(z, weight)`` of composite Gauss-Legendre with ``nodes`` per interval between ``breaks``."""
    x, wts = np.polynomial.legendre.leggauss(nodes)
    out = []
    for a, b in zip(breaks[:-1], breaks[1:]):
        if b - a <= 1e-12:
            continue
        for xi, wi in zip(x, wts):
            out.append((float(0.5 * (a + b) + 0.5 * (b - a) * xi), float(0.5 * (b - a) * wi)))
    return out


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
        ``gauss_nodes`` per interval between the z values of points and line extremes).
    slice_tolerance : float
        Relative chord tolerance of the slices (their areas use the traced
        tangents, so a coarse tolerance still gives accurate areas).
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
    options = options.resolved(size)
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
        _check_volume(form, out, slice_checks, options)
        # the z range's samples and every slice's own check (run where the slice was mapped)
        out.stats["check_seconds"] = time.perf_counter() - t_volume + sum(c.get("seconds", 0.0) for c in slice_checks)
    out.stats["seconds"] = time.perf_counter() - t0
    return out


def _check_volume(form: StandardForm, smap: SpatialMap, slice_checks: list[dict[str, Any]], options: MapOptions) -> None:
    """The volume's self-check: every slice closed and checked, and random feasible configurations within the z range.

    Each slice was checked where it was mapped (:func:`_slice_task`): random
    configurations in its plane must map into its region, and at one slice
    per interval between the breakpoints also face points and corners (the
    planar self-check).  Here random configurations of the whole task
    (outputs over the mechanism's reach) must lie within ``[z_min, z_max]``:
    a component above, below or between the traced ones is caught.
    """
    problems = []
    failed = [c for c in slice_checks if c.get("failed")]
    if failed:
        problems.append(f"{len(failed)} of {len(slice_checks)} slices did not close (first at z = {failed[0]['z']:.6g}: "
                        f"{failed[0]['failed']})")
    bad = [c for c in slice_checks if c.get("status")]
    if bad:
        problems.append(f"{len(bad)} of {len(slice_checks)} slices failed their self-check (first at z = "
                        f"{bad[0]['z']:.6g}: {bad[0]['status'].removeprefix('not verified: ')})")
    unchecked = [c for c in slice_checks if c.get("unchecked")]
    if unchecked:
        smap.notes.append(f"{len(unchecked)} slices not self-checked: {unchecked[0]['unchecked']}")
    samples, outside, largest, mirror = 0, 0, 0.0, 0
    if options.check_samples and hasattr(form, "values_many") and getattr(form, "mechanism", None) is not None:
        samples, outside, largest, mirror = _z_range_samples(form, smap, options.check_samples, options.check_seed)
        if mirror:
            smap.notes.append(f"the mirror image beyond the base plane is not mapped ({mirror} of {samples} samples "
                              "there): the volume is the home side's, as the thesis's")
        if outside:
            problems.append(f"{outside} of {samples} samples outside the z range [{smap.z_min:.6g}, {smap.z_max:.6g}], "
                            f"largest distance {largest:.3g}")
        elif samples == 0:
            problems.append("no feasible sample of the task was drawn")
    elif options.check_samples:
        smap.notes.append("the z range is not self-checked: the task cannot draw configurations")
    smap.stats["check"] = {"samples": samples, "outside": outside, "largest_distance": largest, "seed": options.check_seed,
                           "mirror": mirror if options.check_samples else 0,
                           "slices_checked": sum(1 for c in slice_checks if c.get("samples")),
                           "slices_failed": len(failed), "slices_outside": len(bad),
                           "slice_samples": int(sum(c.get("samples", 0) for c in slice_checks)),
                           "slice_outside": int(sum(c.get("outside", 0) for c in slice_checks))}
    smap.check_status = ("not verified: " + "; ".join(problems)) if problems else ""
    if smap.check_status:
        logger.warning("volume: %s", smap.check_status)


def _z_range_samples(form: StandardForm, smap: SpatialMap, samples: int, seed: int) -> tuple[int, int, float, int]:
    """``(samples, outside, largest distance, mirror)``: feasible random configurations, those beyond the z range
    on the map's side of the base plane, and those on the other side (the mirror image, which a map of the home
    side does not include: the thesis's volumes are the platform above the base)."""
    rng = np.random.default_rng(seed + 7919)
    mech = form.mechanism
    pts = [p.r for p in smap.points] + [c.r for c in smap.lines if c.n_points]
    rs = np.vstack([np.atleast_2d(x) for x in pts]) if pts else np.zeros((0, 3))
    height = max(smap.z_max - smap.z_min, 1e-9)
    if rs.shape[0]:
        lo3, hi3 = rs.min(axis=0), rs.max(axis=0)
    else:
        lo3, hi3 = np.array([-1.0, -1.0, smap.z_min]), np.array([1.0, 1.0, smap.z_max])
    span = max(float(np.max(hi3[:2] - lo3[:2])), height)
    lo3, hi3 = lo3 - span, hi3 + span
    lo3[2], hi3[2] = min(lo3[2], smap.z_min - 2.0 * height), max(hi3[2], smap.z_max + 2.0 * height)
    own = mech.output_box() if hasattr(mech, "output_box") else None
    if own is not None and np.asarray(own).shape == (2, 3):
        lo3, hi3 = np.asarray(own[0], float), np.asarray(own[1], float)  # every feasible pose lies in the reach
    nz = getattr(form, "nz_main", 3)
    zs_known = np.vstack([p.z for p in smap.points] + [c.z for c in smap.lines if c.n_points]) if pts else None
    wlo = whi = np.zeros(0)
    if form.N > nz:
        wl = mech.intermediate_limits
        free = list(getattr(form, "free_w", ()))
        wlo = np.array([wl.lo[j] if np.isfinite(wl.lo[j]) else -np.pi for j in free], float)
        whi = np.array([wl.hi[j] if np.isfinite(wl.hi[j]) else np.pi for j in free], float)
        if zs_known is not None:  # unbounded angles: a full turn about the traced ones
            mid = 0.5 * (zs_known[:, nz:].min(axis=0) + zs_known[:, nz:].max(axis=0))
            unb = ~(np.isfinite([wl.lo[j] for j in free]) & np.isfinite([wl.hi[j] for j in free]))
            wlo = np.where(unb, mid - np.pi, wlo)
            whi = np.where(unb, mid + np.pi, whi)
    tol = 1e-6 * max(1.0, span)
    n_ok, n_out, largest, n_mirror = 0, 0, 0.0, 0
    drawn, budget = 0, 20 * samples
    joints = np.asarray(getattr(mech, "base", np.zeros((0, 3))), float)
    base_z = home_z = None
    if joints.ndim == 2 and joints.shape[1] == 3 and joints.shape[0]:
        home_z = 0.5 * (smap.z_min + smap.z_max)
        if home_z > float(joints[:, 2].max()):
            base_z = float(joints[:, 2].max())
        elif home_z < float(joints[:, 2].min()):
            base_z = float(joints[:, 2].min())
    n_lim = form.p - len(getattr(form, "mode_indices", ()))
    while n_ok < samples and drawn < budget:
        n = min(4096, budget - drawn)
        drawn += n
        u = lo3 + (hi3 - lo3) * rng.random((n, 3))
        zs = np.hstack([u, wlo + (whi - wlo) * rng.random((n, wlo.size))]) if form.N > nz else u
        _, g = form.values_many(zs, modes=True)
        with np.errstate(invalid="ignore"):
            ok = np.all((g >= form.lo) & (g <= form.hi), axis=1)
        idx = np.flatnonzero(ok)[: samples - n_ok]
        n_ok += idx.size
        zval = zs[idx, 2]
        d = np.maximum(smap.z_min - zval, zval - smap.z_max)
        far = d > tol
        if base_z is not None:
            other = (zval - base_z) * (home_z - base_z) < 0.0
            n_mirror += int(np.sum(far & other))
            far &= ~other
        n_out += int(np.sum(far))
        if np.any(far):
            largest = max(largest, float(np.max(d[far])))
    del n_lim
    return n_ok, n_out, largest, n_mirror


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
    out = []
    for c in lines:
        dz = c.r[:, 2] - height
        for k in np.nonzero(dz[:-1] * dz[1:] <= 0.0)[0]:
            if dz[k] == dz[k + 1]:
                continue
            tau = dz[k] / (dz[k] - dz[k + 1])
            z0 = c.z[k] + tau * (c.z[k + 1] - c.z[k])
            idx = list(c.active.indices)
            targets = c.active.targets(section.lo, section.hi)

            def at_limits(ev, _z, idx=idx, targets=targets):
                return np.concatenate([ev.g[idx] - targets, ev.h]), np.vstack([ev.dg[idx], ev.dh])

            res = newton(section, at_limits, z0, tol=1e-12, max_iter=20)
            if res.converged and section.violation(res.ev.g) <= 1e-9:
                out.append(res.z)
    return out


def _slice_map(section: StandardForm, corners: list[np.ndarray], opts: MapOptions, retries: int = 2):
    """Map a slice from its known corners: trace its curves and walk every component.

    A walk that fails (features finer than the chord tolerance, e.g. islands
    1e-4 wide beside the main piece) is retried at a 30 times finer tolerance.
    """
    if not corners:
        return None
    wmap, failed = _slice_once(section, corners, opts)
    if failed and retries > 0:
        finer = replace(opts, trace=replace(opts.trace, chord_tolerance=opts.trace.chord_tolerance / 30.0))
        return _slice_map(section, corners, finer, retries - 1)
    if wmap is not None and failed:
        wmap.boundary_status = failed
    return wmap


def _slice_once(section: StandardForm, corners: list[np.ndarray], opts: MapOptions):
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
    return workspace_to_map(section, ex, np.zeros(2), section.mode(corners[0])), failed


def _slice_task(form: StandardForm, lines: list[MapCurve], z: float, opts: MapOptions, check: int = 0,
                seed: int = 0) -> tuple[float, list[tuple[ActiveSet, np.ndarray]] | None, dict[str, Any]]:
    """Map the slice at height ``z``: ``(area, boundary pieces, check)``, ``(0, None, check)`` if it failed.

    ``check`` (a sample count; 0: none) runs the planar self-check on the
    slice: random configurations in its plane must map into its region; a
    negative count also tests face points and corners.  A slice with no
    corner is tested for emptiness by the same samples.
    """
    section = horizontal_slice(form, z)
    info: dict[str, Any] = {"z": float(z)}
    wmap = _slice_map(section, _crossings(section, lines, z), opts)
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
            info.update(_empty_slice_check(section, lines, n_check, seed))
            if info.get("outside"):
                info["failed"] = f"no corner, but {info['outside']} feasible samples in the plane"
        else:
            full = check < 0
            # the light check: a fixed budget of draws in the plane; the full one also corners and face points
            rep = self_check(section, wmap, samples=n_check, seed=seed, tol=tol, outside_points=100 if full else 0,
                             corner_starts=4 if full else 0, face_points=full, max_draws=None if full else 1000)
            # a small slice may take no sample of the light budget: only what was found outside counts
            found = rep.outside or rep.infeasible or rep.probes_outside
            info.update(samples=rep.samples, outside=rep.outside, status=rep.status if found else "", full=full)
    info["seconds"] = time.perf_counter() - t_check
    if wmap is None:
        logger.info("slice z = %.6g: no corner", z)
        return 0.0, None, info
    pieces = [(wmap.curves[b.curve].active, b.polyline(wmap.curves[b.curve].r))
              for cycle in [wmap.boundary, *wmap.extra_cycles] for b in cycle]
    return wmap.area(), pieces, info


def _empty_slice_check(section: StandardForm, lines: list[MapCurve], samples: int, seed: int) -> dict[str, Any]:
    """Random configurations in a slice with no corner: ``{"samples": drawn, "outside": feasible ones}``."""
    mech = section.mechanism
    own = mech.output_box() if hasattr(mech, "output_box") else None
    if own is None or np.asarray(own).shape != (2, 3) or section.N != 3:
        return {}
    rng = np.random.default_rng(seed)
    n = 20 * samples
    xy = own[0][:2] + (own[1][:2] - own[0][:2]) * rng.random((n, 2))
    zs = np.hstack([xy, np.full((n, 1), section.offset)])
    _, g = section.values_many(zs, modes=True)
    with np.errstate(invalid="ignore"):
        ok = np.all((g >= section.lo) & (g <= section.hi), axis=1)
    return {"samples": n, "outside": int(np.sum(ok))}


#: An interval between breaks longer than this share of the z range is split near both ends.
LONG_INTERVAL = 0.125
#: Where a long interval is split: this share of its length from each end.
GRADE = 0.1


def _graded(breaks: list[float], height: float) -> list[float]:
    """Breaks with every long interval split at :data:`GRADE` of its length from both ends.

    A slice's area may have an algebraic singularity at a break (its derivative grows like the inverse square
    root of the distance where a curve of the slice appears), which Gauss-Legendre over a long interval resolves
    poorly: measured on a 6-6 at fixed orientation whose set crosses the base plane, 6 nodes over an interval of
    0.3 of the z range were 8e-5 of the volume off; with the split, 7e-6.

    >>> _graded([0.0, 1.0, 10.0], 10.0)
    [0.0, 1.0, 1.9, 9.1, 10.0]
    """
    out = [breaks[0]]
    for a, b in zip(breaks[:-1], breaks[1:]):
        if b - a > LONG_INTERVAL * height:
            out += [a + GRADE * (b - a), b - GRADE * (b - a)]
        out.append(b)
    return out


def _volume(form: StandardForm, smap: SpatialMap, nodes: int, rel_tol: float, say: Callable[[str], None],
            executor: Executor | None = None, check_samples: int = 0, check_seed: int = 0):
    """Integrate slice areas between the z values where the slice topology can change."""
    breaks = {smap.z_min, smap.z_max}
    breaks.update(float(p.r[2]) for p in smap.points)
    for c in smap.lines:
        breaks.update(_line_extremes(form, c))
    starts = [z for z in (smap.z_argmin, smap.z_argmax) if z is not None]
    poles = _surface_poles(form, smap.lines, starts, smap.z_min, smap.z_max) if starts else []
    smap.stats["surface_poles"] = len(poles)
    breaks.update(poles)
    zs = sorted(z for z in breaks if smap.z_min - 1e-12 <= z <= smap.z_max + 1e-12)
    merged = [zs[0]]
    for z in zs[1:]:
        if z - merged[-1] > 1e-3 * (smap.z_max - smap.z_min):
            merged.append(z)
    merged = _graded(merged, smap.z_max - smap.z_min)
    size = 2.0 * max(float(np.linalg.norm(p.r[:2])) for p in smap.points) if smap.points else 1.0
    opts = MapOptions(trace=TraceOptions(), interior=False, relative_tolerance=rel_tol).resolved(size)
    contours: list[tuple[float, list[tuple[ActiveSet, np.ndarray]]]] = []
    gauss = _gauss_nodes(merged, nodes)

    def done(i: int, out: tuple[float, list | None, dict]) -> None:
        if out[1] is not None:
            contours.append((gauss[i][0], out[1]))
            say(f"slice {len(contours)} at z = {gauss[i][0]:.4f}: area {out[0]:.6f}")

    lines = smap.lines
    if executor is not None and hasattr(executor, "scatter"):
        # a Dask client: ship the lines to the workers once, not once per slice
        [lines] = executor.scatter([lines], broadcast=True)
    # every slice's own samples; the full planar check (face points, corners) at the middle node of each interval
    light = max(check_samples // 5, 50) if check_samples else 0
    full = {i * nodes + nodes // 2 for i in range(len(gauss) // max(nodes, 1))} if check_samples else set()
    jobs = [(form, lines, z, opts, (-check_samples if i in full else light), check_seed + i)
            for i, (z, _) in enumerate(gauss)]
    results = run_all(_slice_task, jobs, executor, done)
    total, samples, checks = 0.0, [], []
    for (z, weight), (val, _, info) in zip(gauss, results):
        samples.append((z, val))
        checks.append(info)
        total += weight * val
    return total, samples, contours, checks
