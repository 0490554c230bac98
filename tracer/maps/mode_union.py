"""The map of every assembly mode: the union of one map per mode (``mode="all"``).

A mechanism's mode functions split its configurations into modes, one per
combination of their signs.  Each mode's workspace is mapped on its own, as
a home-mode map bounded by its singularity curves
(:meth:`~tracer.tasks.task.Accessible.in_mode`), and the map of all modes is
the union of those regions:

* :func:`mode_draws` finds feasible configurations of each mode by random
  draws of the configuration in a box (as the self-check's sampler does);
* :func:`union_map` joins the mode maps into one
  :class:`~tracer.base.result.WorkspaceMap`: every mode map's points and
  curves, the curves split where the union's boundary leaves them, the union's
  rings as its cycles.  A mode's singularity curve that lies inside the union
  becomes an interior curve (kind ``edge`` or ``fold``, its ``singular`` names
  kept for the label).

Everything here works on finished maps; the mapping itself is
:func:`tracer.maps.workspace.map_workspace`.
"""

from __future__ import annotations

import itertools
import logging
from dataclasses import dataclass, field, replace

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon
from shapely.ops import unary_union

from tracer.base.result import BoundaryPiece, MapCurve, MapPoint, WorkspaceMap
from tracer.base.status import CurveKind, PointKind
from tracer.core.standard_form import StandardForm
from tracer.geometry.regions import EMPTY, polygonal
from tracer.maps.selfcheck import map_region

__all__ = ["ModeDraws", "mode_combinations", "mode_draws", "union_map"]

logger = logging.getLogger(__name__)


def mode_combinations(n: int, first: np.ndarray | None = None) -> list[tuple[float, ...]]:
    """Every sign combination of ``n`` mode functions, ``first`` (the home mode) first.

    >>> mode_combinations(2, np.array([1.0, -1.0]))
    [(1.0, -1.0), (1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0)]
    """
    combos = [tuple(float(s) for s in c) for c in itertools.product((1.0, -1.0), repeat=n)]
    if first is not None:
        head = tuple(float(s) for s in np.sign(first))
        combos.remove(head)
        combos.insert(0, head)
    return combos


@dataclass
class ModeDraws:
    """Feasible configurations per mode (sign combination), most interior first."""

    drawn: int = 0
    #: signs -> list of z, sorted by decreasing margin
    found: dict[tuple[float, ...], list[np.ndarray]] = field(default_factory=dict)

    def count(self, signs: tuple[float, ...]) -> int:
        return len(self.found.get(signs, []))


def mode_draws(form: StandardForm, zlo: np.ndarray, zhi: np.ndarray, *, draws: int, seed: int,
               keep: int = 64) -> ModeDraws:
    """Random configurations ``z`` in the box ``[zlo, zhi]`` kept where every limit holds, sorted by mode.

    ``form`` maps all modes (its ``g`` has no mode functions); the mode of a
    kept draw is the sign combination of the mechanism's mode functions there
    (a draw on a singularity, a mode function exactly 0, is dropped).  At most
    ``keep`` draws per mode are kept, those farthest inside the limits first.
    """
    mech = form.mechanism
    rng = np.random.default_rng(seed)
    out = ModeDraws()
    lo, hi = form.lo, form.hi
    fin = np.isfinite(lo) & np.isfinite(hi)
    width = np.where(fin, hi - lo, 1.0)
    scored: dict[tuple[float, ...], list[tuple[float, np.ndarray]]] = {}
    nz = form.nz_main
    while out.drawn < draws:
        n = min(1024, draws - out.drawn)
        zs = zlo + (zhi - zlo) * rng.random((n, zlo.size))
        out.drawn += n
        for z in zs:
            _, g = form.values(z, False)
            if not np.all(np.isfinite(g)) or np.any(g < lo) or np.any(g > hi):
                continue
            mv = np.asarray(mech.mode_values(z[:nz], form._w(z)), float)
            if not np.all(np.isfinite(mv)) or np.any(mv == 0.0):
                continue
            slack = np.min(np.minimum(g - lo, hi - g)[fin] / width[fin]) if np.any(fin) else 1.0
            scored.setdefault(tuple(float(s) for s in np.sign(mv)), []).append((float(slack), z.copy()))
    for signs, items in scored.items():
        items.sort(key=lambda t: -t[0])
        out.found[signs] = [z for _, z in items[:keep]]
    return out


def _interp(a: np.ndarray, j: int, t: float) -> np.ndarray:
    return (1.0 - t) * a[j] + t * a[j + 1]


def _slice_curve(c: MapCurve, cuts: list[tuple[int, float]], a: int, b: int) -> dict:
    """Arrays of curve ``c`` between cut ``a`` and cut ``b`` (a cut: segment index and fraction)."""
    (ja, ta), (jb, tb) = cuts[a], cuts[b]

    def part(x: np.ndarray) -> np.ndarray:
        if x.ndim != 2 or x.shape[0] != c.n_points:
            return x.copy()
        head = [_interp(x, ja, ta)] if ta > 0.0 else [x[ja]]
        mid = list(x[ja + 1 : jb + 1])
        tail = [_interp(x, jb, tb)] if tb > 0.0 else []
        return np.array(head + mid + tail)

    fields = {name: part(getattr(c, name)) for name in ("z", "r", "u", "v", "w", "g", "normals", "multipliers",
                                                         "tangents")}
    t = fields["tangents"]
    if t.ndim == 2 and t.shape[0] == fields["r"].shape[0] and t.size:
        norm = np.linalg.norm(t, axis=1, keepdims=True)
        fields["tangents"] = np.divide(t, norm, out=np.zeros_like(t), where=norm > 0)
    return fields


def _curve_kind(c: MapCurve, inside: bool) -> CurveKind:
    """A singularity curve inside the union is an interior curve: edge (N - 1 active functions) or fold."""
    if c.kind is not CurveKind.SINGULAR or not inside:
        return c.kind
    return CurveKind.EDGE if len(c.active.indices) >= c.z.shape[1] - 1 else CurveKind.FOLD


def union_map(form: StandardForm, parts: list[WorkspaceMap], names: list[str], home: int = 0) -> WorkspaceMap:
    """One map of the union of the closed mode maps ``parts`` (see the module docstring).

    Parameters
    ----------
    form : StandardForm
        The task of every mode (mode ``"all"``): its description goes into the map.
    parts : list of WorkspaceMap
        The mode maps, closed and verified.
    names : list of str
        Each part's mode name (for the crossing points' reasons).
    home : int
        The part whose radiating point is the map's.
    """
    regions = [map_region(m) for m in parts]
    union = polygonal(unary_union([g for g in regions if not g.is_empty])) if parts else EMPTY
    base = parts[home]
    # every part's points and curves, indices shifted
    points: list[MapPoint] = []
    curves: list[MapCurve] = []
    owner: list[int] = []
    for k, m in enumerate(parts):
        p0 = len(points)
        for p in m.points:
            points.append(replace(p, index=len(points)))
        for c in m.curves:
            curves.append(replace(c, index=len(curves), start=None if c.start is None else c.start + p0,
                                  end=None if c.end is None else c.end + p0))
            owner.append(k)
    wmap = WorkspaceMap(mechanism=base.mechanism, workspace=base.workspace, task=form.describe(),
                        input_names=base.input_names, label_indices=base.label_indices, g_names=base.g_names,
                        lo=base.lo.copy(), hi=base.hi.copy(), radiating_point=base.radiating_point.copy(),
                        mode="all", points=points, curves=[], label_suffix=base.label_suffix)
    if union.is_empty:
        wmap.curves = curves
        wmap.boundary_status = "the mode maps have no closed region"
        return wmap
    x0, y0, x1, y1 = union.bounds
    size = max(x1 - x0, y1 - y0, 1e-12)
    union = _without_specks(union, (1e-6 * size) ** 2)
    eps = 1e-8 * size
    border = union.boundary
    near = border.buffer(eps, quad_segs=2)
    shapely.prepare(near)
    merge_radius = 1e-5 * size
    cut_nodes: list[int] = []  # indices into points of the crossing nodes

    def node_at(c: MapCurve, fields_r: np.ndarray, fields: dict, row: int, other: str) -> int:
        r = fields_r[row]
        for i in cut_nodes:
            if float(np.linalg.norm(points[i].r - r)) <= merge_radius:
                return i
        z, u, v, w, g = (fields[name][row] for name in ("z", "u", "v", "w", "g"))
        idx = len(points)
        points.append(MapPoint(idx, PointKind.BIFURCATION, c.active, z.copy(), r.copy(), u.copy(), v.copy(), w.copy(),
                               g.copy(), c.mode, True, 0.0, f"the union's boundary leaves curve {c.index} ({other})"))
        cut_nodes.append(idx)
        return idx

    new_curves: list[MapCurve] = []
    on_flags: list[bool] = []
    for c, k in zip(curves, owner):
        if c.n_points < 2:
            new_curves.append(replace(c, index=len(new_curves), on_boundary=False, kind=_curve_kind(c, True)))
            on_flags.append(False)
            continue
        line = LineString(c.r)
        length = float(line.length)
        inter = line.intersection(near)
        spans = []
        for g in getattr(inter, "geoms", [inter]):
            if g.is_empty or g.geom_type != "LineString" or g.length <= 100.0 * eps:
                continue
            a, b = line.project(shapely.Point(g.coords[0])), line.project(shapely.Point(g.coords[-1]))
            spans.append((min(a, b), max(a, b)))
        spans.sort()
        if not spans:
            new_curves.append(replace(c, index=len(new_curves), on_boundary=False, kind=_curve_kind(c, True)))
            on_flags.append(False)
            continue
        # arc-length positions where the curve passes between the boundary and the inside
        merged: list[list[float]] = []
        for a, b in spans:
            if merged and a <= merged[-1][1] + 100.0 * eps:
                merged[-1][1] = max(merged[-1][1], b)
            else:
                merged.append([a, b])
        tol_s = 100.0 * eps
        marks = sorted({s for span in merged for s in span if tol_s < s < length - tol_s})
        if not marks:
            inside = not (merged[0][0] <= tol_s and merged[-1][1] >= length - tol_s)
            new_curves.append(replace(c, index=len(new_curves), on_boundary=not inside, kind=_curve_kind(c, inside)))
            on_flags.append(not inside)
            continue
        cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(c.r, axis=0), axis=1))])
        cuts = [(0, 0.0)]
        for s in marks:
            j = int(min(max(np.searchsorted(cum, s, side="right") - 1, 0), c.n_points - 2))
            seg = cum[j + 1] - cum[j]
            t = float((s - cum[j]) / seg) if seg > 0 else 0.0
            if t >= 1.0 - 1e-12:
                j, t = j + 1, 0.0
            cuts.append((j, t))
        cuts.append((c.n_points - 1, 0.0))  # the curve's last vertex
        bounds = [0.0, *marks, length]
        prev_end = c.start
        for q in range(len(cuts) - 1):
            fields = _slice_curve(c, cuts, q, q + 1)
            mid_s = 0.5 * (bounds[q] + bounds[q + 1])
            on = any(a - tol_s <= mid_s <= b + tol_s for a, b in merged)
            end_node = c.end if q + 1 == len(cuts) - 1 else node_at(c, fields["r"], fields, -1,
                                                                     f"mode {names[k]}")
            new_curves.append(replace(c, index=len(new_curves), on_boundary=on, kind=_curve_kind(c, not on),
                                      start=prev_end, end=end_node, **fields))
            on_flags.append(on)
            prev_end = end_node
    # the union's rings as cycles of pieces
    cycles = []
    polys = list(getattr(union, "geoms", [union]))
    home_r = shapely.Point(*np.asarray(base.radiating_point, float)[:2])
    polys.sort(key=lambda pg: (not pg.contains(home_r), -pg.area))
    candidates = [i for i, on in enumerate(on_flags) if on]
    lines = [LineString(new_curves[i].r) for i in candidates]
    used: set[int] = set()
    problem = ""
    for pg in polys:
        pg = shapely.geometry.polygon.orient(pg, sign=1.0)
        for ring in [pg.exterior, *pg.interiors]:
            coords = np.asarray(ring.coords, float)[:, :2]
            cyc, why = _ring_cycle(coords, candidates, lines, new_curves, 10.0 * eps + 1e-15, 0.02 * size)
            if why:
                problem = problem or why
                continue
            used.update(p.curve for p in cyc)
            cycles.append(cyc)
    for i in candidates:
        if i not in used:  # a duplicate of a boundary stretch another curve carries
            new_curves[i] = replace(new_curves[i], on_boundary=False, kind=_curve_kind(new_curves[i], True))
    wmap.curves = new_curves
    wmap.points = points
    if problem or not cycles:
        wmap.boundary_status = problem or "the union of the mode maps has no boundary"
        return wmap
    wmap.boundary, wmap.extra_cycles = cycles[0], cycles[1:]
    ends = set()
    for cyc in cycles:
        for p in cyc:
            c = new_curves[p.curve]
            first, last = p.indices(c.n_points)
            for row, node in ((0, c.start), (c.n_points - 1, c.end)):
                if node is not None and row in (first, last):
                    ends.add(node)
    for p in points:
        p.on_boundary = p.index in ends or bool(near.contains(shapely.Point(float(p.r[0]), float(p.r[1]))))
    wmap.stats["union_area_polygon"] = float(union.area)
    return wmap


def _without_specks(region, min_area: float):
    """``region`` without the polygons and holes of area below ``min_area`` (zero-area overlay fragments)."""
    keep = []
    for pg in getattr(region, "geoms", [region]):
        if pg.area < min_area:
            continue
        holes = [h for h in pg.interiors if Polygon(h).area >= min_area]
        keep.append(Polygon(pg.exterior, holes))
    return polygonal(unary_union(keep)) if keep else EMPTY


def _ring_cycle(coords: np.ndarray, candidates: list[int], lines: list[LineString], curves: list[MapCurve],
                tol: float, max_gap: float) -> tuple[list[BoundaryPiece], str]:
    """The ring ``coords`` (closed) as boundary pieces of the candidate curves, or ``([], why)``."""
    n = coords.shape[0] - 1
    if n < 3 or not candidates:
        return [], "a ring of the union lies on no traced curve"
    mids = shapely.points(0.5 * (coords[:-1] + coords[1:]))
    dist = np.column_stack([shapely.distance(mids, ln) for ln in lines])
    owner = np.argmin(dist, axis=1)
    # a segment on no curve is a straight join where a mode map's pieces meet only approximately
    # (its walk changed curve near a crossing); it stays a join, as in the mode map's own area
    off = dist[np.arange(n), owner] > 1e3 * tol
    owner[off] = -1
    seg_len = np.linalg.norm(np.diff(coords, axis=0), axis=1)
    if np.any(off):
        longest, run = 0.0, 0.0
        for q in list(range(n)) * 2:
            run = run + seg_len[q] if off[q] else 0.0
            longest = max(longest, run)
        if longest > max_gap:
            return [], (f"a stretch of the union's boundary of length {longest:.3g} lies on no traced curve")
    change = [q for q in range(n) if owner[q] != owner[q - 1]]
    runs = []
    if not change:
        runs.append((int(owner[0]), 0, n))
    else:
        for q0, q1 in zip(change, change[1:] + [change[0] + n]):
            runs.append((int(owner[q0 % n]), q0, q1))
    cyc = []
    for cand, q0, q1 in runs:
        if cand < 0:
            continue
        ci = candidates[cand]
        r = curves[ci].r
        a = int(np.argmin(np.linalg.norm(r - coords[q0 % n], axis=1)))
        b = int(np.argmin(np.linalg.norm(r - coords[q1 % n], axis=1)))
        if not change:  # one closed curve: the whole of it
            a, b = 0, r.shape[0] - 1
            seg = coords[1] - coords[0]
            if float(np.dot(r[1] - r[0], seg)) < 0.0:
                a, b = b, a
        if a == b:
            continue
        cyc.append(BoundaryPiece(ci, b < a, a, b))
    if not cyc:
        return [], "a ring of the union has no piece"
    return cyc, ""

