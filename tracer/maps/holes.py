"""Holes of a planar map: the faces of the traced curves' arrangement that no configuration reaches.

The boundary walk follows the outer boundary of a component.  A hole inside it
(the disc around the base of a serial arm whose joints cannot fold the arm back
onto it) is bounded by traced curves too, but the walk never meets them: they
are left as interior curves and the outer cycle's area counts the hole.

Every boundary of the workspace is a traced curve, so the workspace is a union
of faces of the arrangement of the traced output polylines, and a face is in
the workspace exactly when one point of its interior is.  :func:`find_holes`
tests one point deep inside every face of the region by a feasibility solve
(least squares over the configuration with the outputs held there, every limit
as a one-sided residual), unites the faces nobody reaches, and returns each
connected union that lies strictly inside the region as a hole cycle made of
pieces of the traced curves (:class:`~tracer.base.result.BoundaryPiece`).
:func:`add_holes` appends them to a map's ``extra_cycles``, so that
:meth:`~tracer.base.result.WorkspaceMap.cycle_roles` calls them holes and the
area is the outer cycles' minus the holes'.

Nothing here knows a mechanism: only the task's ``evaluate``, limits and the
traced curves are used.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
import shapely
from scipy.optimize import least_squares
from shapely.geometry import LineString, Polygon
from shapely.ops import unary_union

from tracer.base.result import BoundaryPiece, WorkspaceMap
from tracer.core.standard_form import StandardForm
from tracer.geometry.cycles import cycle_polyline
from tracer.geometry.regions import even_odd_region, faces_of, polygonal

__all__ = ["HoleReport", "find_holes", "add_holes", "reachable", "starts_near", "WITNESSES"]

#: Key in ``WorkspaceMap.stats`` of the reached faces' ``(r, z)`` (the map removes it before it is returned).
WITNESSES = "_face_witnesses"

logger = logging.getLogger(__name__)


@dataclass
class HoleReport:
    """What :func:`find_holes` tested and found."""

    faces: int = 0  #: faces of the region tested
    unreachable: int = 0  #: faces no configuration reaches
    holes: list[list[BoundaryPiece]] = field(default_factory=list)
    #: Unreachable faces that touch the region's outer boundary (not holes: the outer cycle is wrong there).
    outer_faces: int = 0
    seconds: float = 0.0
    #: ``(r, z)`` of every reached face: its test point and the configuration that reaches it.
    witnesses: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)


def _is_parallel(form: StandardForm) -> bool:
    mech = getattr(form, "mechanism", None)
    return mech is not None and getattr(mech.case, "value", "") == "i"


def reachable(form: StandardForm, r: np.ndarray, starts: list[np.ndarray], tol: float = 1e-9,
              max_nfev: int = 40, least_squares_starts: int | None = None) -> np.ndarray | None:
    """A configuration ``z`` with outputs ``r`` and every limit held (within ``tol``), or None.

    A parallel task (outputs among the variables) holds the outputs at ``r``
    and solves over the other variables; any other task solves over every
    variable with ``R(z) - r`` among the residuals.  Each start is tried in
    turn by Gauss-Newton, then the first ``least_squares_starts`` (all by
    default) by scipy's least squares with the exact Jacobian.

    Examples
    --------
    >>> from tracer.mechanisms.planar_serial import PlanarSerial
    >>> from tracer.tasks.task import Accessible
    >>> form = Accessible(PlanarSerial([2, 1], [-1, 0.5], [1, 2.5]))
    >>> reachable(form, np.array([2.5, 0.5]), [np.zeros(2)]) is not None
    True
    >>> reachable(form, np.array([0.2, 0.0]), [np.zeros(2), np.ones(2)]) is None  # inside the hole
    True
    """
    lo, hi = form.lo, form.hi
    parallel = _is_parallel(form)
    k = form.k
    r = np.asarray(r, float)

    def full(x: np.ndarray) -> np.ndarray:
        return np.concatenate([r, x]) if parallel else x

    def fun(x: np.ndarray) -> np.ndarray:
        ev = form.evaluate(full(x))
        viol = np.concatenate([np.maximum(lo - ev.g, 0.0), np.maximum(ev.g - hi, 0.0), ev.h])
        return viol if parallel else np.concatenate([ev.r - r, viol])

    def jac(x: np.ndarray) -> np.ndarray:
        ev = form.evaluate(full(x))
        dg = ev.dg[:, k:] if parallel else ev.dg
        dh = ev.dh[:, k:] if parallel else ev.dh
        rows = np.vstack([(lo - ev.g > 0.0)[:, None] * -dg, (ev.g - hi > 0.0)[:, None] * dg, dh])
        return rows if parallel else np.vstack([ev.dr, rows])

    def newton(x: np.ndarray, iters: int = 12) -> np.ndarray | None:
        """Gauss-Newton with step halving: the quick way from a nearby configuration."""
        f = fun(x)
        nf = float(f @ f)
        for _ in range(iters):
            if float(np.max(np.abs(f))) <= tol:
                return x
            dx = np.linalg.lstsq(jac(x), -f, rcond=None)[0]
            for _ in range(6):
                x_new = x + dx
                f_new = fun(x_new)
                if np.all(np.isfinite(f_new)) and float(f_new @ f_new) < nf:
                    break
                dx = 0.5 * dx
            else:
                return None
            x, f, nf = x_new, f_new, float(f_new @ f_new)
        return x if float(np.max(np.abs(f))) <= tol else None

    for z0 in starts:
        x0 = np.array(z0[k:] if parallel else z0, float)
        if x0.size == 0:
            return full(x0) if float(np.max(np.abs(fun(x0)), initial=0.0)) <= tol else None
        x_ok = newton(x0)
        if x_ok is not None:
            return full(x_ok)
    for z0 in starts[:least_squares_starts]:
        x0 = np.array(z0[k:] if parallel else z0, float)
        try:
            sol = least_squares(fun, x0, jac=jac, xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=max_nfev)
        except (ValueError, np.linalg.LinAlgError):
            continue
        if np.all(np.isfinite(sol.fun)) and float(np.max(np.abs(sol.fun))) <= tol:
            return full(sol.x)
    return None


def _region(wmap: WorkspaceMap):
    """The even-odd union of the map's closed cycles (as the self-check's region)."""
    return even_odd_region(cycle_polyline(wmap, cycle, 1) for cycle in wmap.cycles())


def starts_near(form: StandardForm, r: np.ndarray, zs: np.ndarray, rs: np.ndarray, rng: np.random.Generator,
            n_near: int = 4, n_random: int = 12) -> list[np.ndarray]:
    """Starting configurations for a feasibility solve at ``r``: the nearest traced ones, then random ones."""
    near = np.argsort(np.linalg.norm(rs - r, axis=1))[:n_near]
    out = []
    parallel = _is_parallel(form)
    for kk in near:
        z0 = zs[kk].copy()
        if parallel:
            z0[: form.k] = r
        out.append(z0)
    lo, hi = zs.min(axis=0), zs.max(axis=0)
    for _ in range(n_random):
        z0 = lo + (hi - lo) * rng.random(lo.size)
        if parallel:
            z0[: form.k] = r
        out.append(z0)
    return out


def _ring_pieces(ring: np.ndarray, wmap: WorkspaceMap, eps: float) -> list[BoundaryPiece] | None:
    """A closed ring lying on traced curves as pieces of those curves (None if a stretch lies on none).

    Each edge of the ring belongs to the curve nearest its midpoint (ties kept
    with the previous edge's curve, so coincident curves do not alternate);
    runs of edges on one curve, split where the curve's segment index jumps,
    become one piece each, from the curve vertex nearest the run's first point
    to the one nearest its last.
    """
    ring = np.asarray(ring, float)[:, :2]
    if np.allclose(ring[0], ring[-1]):
        ring = ring[:-1]
    n = ring.shape[0]
    if n < 3:
        return None
    a, b = ring, np.roll(ring, -1, axis=0)
    mids = shapely.points(0.5 * (a + b))
    curves = [c for c in wmap.curves if c.n_points >= 2]
    dist = np.column_stack([shapely.distance(mids, LineString(c.r)) for c in curves])
    best = dist.min(axis=1)
    if float(best.max()) > eps:
        logger.info("hole ring: an edge lies %.3g from every traced curve", float(best.max()))
        return None
    owner = np.empty(n, int)
    prev = -1
    for i in range(n):
        tied = np.nonzero(dist[i] <= best[i] + eps)[0]
        owner[i] = prev if prev in tied else int(tied[0])
        prev = owner[i]
    # start at a change of curve, so that no run wraps around the ring's first vertex
    change = [i for i in range(n) if owner[i] != owner[i - 1]]
    shift = change[0] if change else 0
    order = [(shift + i) % n for i in range(n)]
    runs: list[list[int]] = []
    for i in order:
        if runs and owner[runs[-1][-1]] == owner[i]:
            runs[-1].append(i)
        else:
            runs.append([i])
    pieces: list[BoundaryPiece] = []
    for run in runs:
        c = curves[owner[run[0]]]
        seg_a, seg_b = c.r[:-1], c.r[1:]
        segs = []
        for i in run:
            m = 0.5 * (a[i] + b[i])
            d = _point_segment_distances(m, seg_a, seg_b)
            segs.append(int(np.argmin(d)))
        # split where the segment index jumps (a closed curve's seam)
        parts, cur = [], [0]
        for j in range(1, len(run)):
            if abs(segs[j] - segs[j - 1]) > max(2, c.n_points // 4):
                parts.append(cur)
                cur = [j]
            else:
                cur.append(j)
        parts.append(cur)
        for part in parts:
            p_first, p_last = a[run[part[0]]], b[run[part[-1]]]
            s0, s1 = segs[part[0]], segs[part[-1]]
            forward = s1 > s0 or (s1 == s0 and float((p_last - p_first) @ (c.r[s0 + 1] - c.r[s0])) >= 0.0)
            cand0 = (s0, s0 + 1)
            cand1 = (s1, s1 + 1)
            first = min(cand0, key=lambda k: float(np.linalg.norm(c.r[k] - p_first)))
            last = min(cand1, key=lambda k: float(np.linalg.norm(c.r[k] - p_last)))
            if forward and last < first or not forward and last > first:
                last = first
            if first == last:
                continue  # a stretch shorter than one traced segment: the closing segment covers it
            pieces.append(BoundaryPiece(wmap.curves.index(c), last < first, first, last))
    return pieces if len(pieces) >= 1 else None


def _point_segment_distances(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    den = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / den, 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab - p, axis=1)


def find_holes(form: StandardForm, wmap: WorkspaceMap, tol: float, seed: int = 0) -> HoleReport:
    """The holes of a closed planar map: unions of unreachable faces strictly inside its region.

    Parameters
    ----------
    form : StandardForm
        The task the map was made of (a planar mechanism task).
    wmap : WorkspaceMap
        Its map, with a closed boundary.
    tol : float
        Distance that counts as on a curve (ten chord tolerances); faces are
        tested at a point at least ``20 tol`` inside them.
    seed : int
        Seed of the random starting configurations.

    Returns
    -------
    HoleReport
        ``holes`` lists one cycle of pieces per hole found.
    """
    t0 = time.perf_counter()
    rep = HoleReport()
    region = _region(wmap)
    if region.is_empty:
        return rep
    x0, y0, x1, y1 = region.bounds
    size = max(x1 - x0, y1 - y0)
    lines = [c.r for c in wmap.curves if c.n_points >= 2]
    zs = np.vstack([c.z for c in wmap.curves if c.n_points])
    rs = np.vstack([c.r for c in wmap.curves if c.n_points])
    grid = max(1e-4 * tol, 1e-12 * size)
    rings = [np.asarray(r.coords) for poly in getattr(region, "geoms", [region]) for r in [poly.exterior, *poly.interiors]]
    # the curves and the region's rings snapped to one grid together: a ring runs along curves, and snapped
    # apart the two would leave a sliver face between every pair of their segments; the lines simplified
    # within a tenth of tol (faces are tested 20 tol inside) have fewer vertices to node
    noded = shapely.set_precision(unary_union([LineString(x).simplify(0.1 * tol) for x in lines + rings]), grid)
    depth = max(20.0 * tol, 1e-4 * size)
    rng = np.random.default_rng(seed)
    lost = []
    for face in faces_of([noded]):
        if face.area < depth * depth:
            continue  # holds no disc of radius depth: a sliver between coincident polylines
        core = face.buffer(-depth)
        if core.is_empty:
            continue  # a sliver (e.g. where a cycle's piece ends at the traced vertex past a crossing)
        p = core.representative_point()
        if not region.contains(p):
            continue
        rep.faces += 1
        r = np.array([p.x, p.y])
        z_r = reachable(form, r, starts_near(form, r, zs, rs, rng), least_squares_starts=3)
        if z_r is None:
            # confirm with many more starts before calling a face unreachable (holes are rare, errors costly)
            z_r = reachable(form, r, starts_near(form, r, zs, rs, rng, 8, 48), least_squares_starts=12)
        if z_r is None:
            lost.append(face)
        else:
            rep.witnesses.append((r, np.asarray(z_r, float)))
    rep.unreachable = len(lost)
    if lost:
        union = polygonal(unary_union([f.buffer(grid) for f in lost]).buffer(-grid))
        outer = unary_union([Polygon(r).exterior for r in rings])
        for hole in getattr(union, "geoms", [union]):
            if hole.is_empty or hole.area < (4.0 * tol) ** 2:
                continue
            # a hole touches the region's rings at most at points; along a stretch it is an extra face
            if hole.exterior.intersection(outer.buffer(2.0 * tol)).length > 4.0 * tol or hole.interiors:
                rep.outer_faces += 1
                continue
            ring = np.asarray(shapely.geometry.polygon.orient(hole, sign=-1.0).exterior.coords)
            pieces = _ring_pieces(ring, wmap, 2.0 * tol)
            if pieces:
                rep.holes.append(pieces)
    rep.seconds = time.perf_counter() - t0
    logger.info("holes: %d faces, %d unreachable, %d holes (%.3f s)", rep.faces, rep.unreachable, len(rep.holes),
                rep.seconds)
    return rep


def add_holes(form: StandardForm, wmap: WorkspaceMap, tol: float, seed: int = 0) -> HoleReport:
    """Find the holes of a closed map (:func:`find_holes`) and append them to its ``extra_cycles``.

    The hole cycles' curves and the points on them are marked ``on_boundary``;
    ``wmap.stats["holes"]`` records the faces tested, the unreachable ones and
    the holes found.
    """
    rep = find_holes(form, wmap, tol, seed)
    # the reached faces' configurations: the self-check verifies them instead of solving its face points again
    wmap.stats[WITNESSES] = list(wmap.stats.get(WITNESSES, [])) + rep.witnesses
    for cycle in rep.holes:
        wmap.extra_cycles.append(cycle)
        for piece in cycle:
            wmap.curves[piece.curve].on_boundary = True
        ring = np.vstack([p.polyline(wmap.curves[p.curve].r) for p in cycle])
        for pt in wmap.points:
            if not pt.on_boundary and float(np.min(np.linalg.norm(ring - pt.r[:2], axis=1))) <= tol:
                pt.on_boundary = True
    wmap.stats["holes"] = {"faces": rep.faces, "unreachable": rep.unreachable, "holes": len(rep.holes),
                           "outer_faces": rep.outer_faces, "seconds": rep.seconds}
    return rep
