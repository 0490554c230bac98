"""The boundary of a dextrous set as labeled pieces, and as a :class:`~tracer.base.result.WorkspaceMap`.

A piece is a stretch of the boundary lying on one candidate curve: a
fixed-orientation curve of ``A[a]`` or ``A[b]`` (labeled as the thesis does,
``[1 - -] phi = -10°``) or an envelope (``envelope of l1 max, phi from -3.2° to
10°``: l1 is at its maximum at an orientation inside the range).  Corners,
where the source changes, are refined by Newton on the two sources' equations,
so their active limits (``(1 0 -)``) are read off to full accuracy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from tracer.base.active import ActiveSet
from shapely.geometry.base import BaseGeometry

from tracer.tasks.envelope import Envelope, EnvelopeTask
from tracer.base.mechanism import ParallelMechanism
from tracer.maps.range_check import range_extremes
from tracer.geometry.regions import Source, attribute_ring
from tracer.base.result import BoundaryPiece, MapCurve, MapPoint, WorkspaceMap
from tracer.base.status import CurveKind, CurveStatus, PointKind
from tracer.base.units import format_intermediate


__all__ = ["DextrousPiece", "DextrousResult", "build_pieces", "range_suffix", "to_workspace_map"]


@dataclass
class DextrousPiece:
    """One stretch of the dextrous boundary: outputs ``u`` (n, k) and the critical intermediate ``w`` (n,)."""

    label: str
    source: str  #: "fixed-orientation" or "envelope"
    input_index: int
    side: int
    u: np.ndarray
    w: np.ndarray
    key: str = ""

    def length(self) -> float:
        return float(np.sum(np.linalg.norm(np.diff(self.u, axis=0), axis=1)))


def _value(mech: ParallelMechanism, index: int, value: float) -> str:
    name = mech.intermediate_names[index]
    return format_intermediate(value, True, ".3g") if name in mech.angle_names else format_intermediate(value, False, ".4g")


def range_suffix(mech: ParallelMechanism, index: int, w_range: tuple[float, float]) -> str:
    """Label suffix of a range, e.g. ``" phi = (-10°) - (10°)"`` (thesis notation)."""
    name = mech.intermediate_names[index]
    lo, hi = (format_intermediate(x, name in mech.angle_names) for x in w_range)
    return f" {name} = ({lo}) - ({hi})"


def _w_along(src: Source, u: np.ndarray) -> np.ndarray:
    if src.kind != "envelope":
        return np.full(len(u), float(src.w[0]))
    line = src.line()
    s = shapely.line_locate_point(line, shapely.points(u))
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(src.u, axis=0), axis=1))])
    return np.interp(s, cum, src.w)


def _refine_corner(res: "DextrousResult", s1: Source, s2: Source, u0: np.ndarray, w1: float, w2: float,
                   tol: float) -> tuple[np.ndarray, float, float]:
    """The corner of two sources and their intermediates there, to full accuracy.

    Returns ``(u0, w1, w2)`` unchanged when Newton does not settle within ``100 tol``.
    """
    mech, (a, b) = res.mechanism, res.w_range
    keep = (u0, w1, w2)
    if s1.input_index < 0 or s2.input_index < 0:
        return keep
    others = {j: res.w_base[j] for j in range(res.w_base.size) if j != res.index}
    t1 = EnvelopeTask(mech, s1.input_index, s1.side, a, b, res.index, others)
    t2 = EnvelopeTask(mech, s2.input_index, s2.side, a, b, res.index, others)
    if (s1.input_index, s1.side) == (s2.input_index, s2.side) and "envelope" in (s1.kind, s2.kind):
        fixed = s1 if s1.kind != "envelope" else s2  # tangential join: the envelope's seed
        if fixed.kind == "envelope":
            return keep
        w0 = float(fixed.w[0])
        u = t1.solve_on_level(u0, w0)
        return (u, w0, w0) if u is not None and np.linalg.norm(u - u0) <= 100 * tol else keep
    nu = u0.size
    env = [k for k, s in enumerate((s1, s2)) if s.kind == "envelope"]
    x = np.concatenate([u0, [[w1, w2][k] for k in env]]) if env else u0.copy()
    for _ in range(30):
        rows, jac = [], []
        for k, (s, t) in enumerate(((s1, t1), (s2, t2))):
            col = nu + env.index(k) if k in env else None
            w = float(x[col]) if col is not None else float(s.w[0])
            ev = t.evaluate(np.concatenate([x[:nu], [w]]))
            bound = t.hi[0] if s.side else t.lo[0]
            r = np.zeros(x.size)
            r[:nu] = ev.dg[0, :nu]
            if col is not None:
                r[col] = ev.dg[0, -1]
            rows.append(ev.g[0] - bound)
            jac.append(r)
            if col is not None:
                r2 = np.zeros(x.size)
                r2[:nu], r2[col] = ev.dh[0, :nu], ev.dh[0, -1]
                rows.append(ev.h[0])
                jac.append(r2)
        f = np.asarray(rows)
        if float(np.max(np.abs(f))) <= 1e-12:
            break
        x = x + np.linalg.lstsq(np.asarray(jac), -f, rcond=None)[0]
    else:
        return keep
    if np.linalg.norm(x[:nu] - u0) > 100 * tol:
        return keep
    ws = [float(x[nu + env.index(k)]) if k in env else float(s.w[0]) for k, s in enumerate((s1, s2))]
    return x[:nu], ws[0], ws[1]


def _piece_label(res: "DextrousResult", src: Source, w: np.ndarray) -> str:
    if src.kind != "envelope":
        return src.label
    mech = res.mechanism
    name = mech.intermediate_names[res.index]
    return (f"envelope of {mech.input_names[src.input_index]} {'max' if src.side else 'min'}, "
            f"{name} from {_value(mech, res.index, float(w.min()))} to {_value(mech, res.index, float(w.max()))}")


def build_pieces(res: "DextrousResult", ring: np.ndarray, sources: list[Source], tol: float) -> list[DextrousPiece]:
    """Split the counter-clockwise ``ring`` into pieces by source; refine the corners between them."""
    n = ring.shape[0] - 1
    runs = attribute_ring(ring, sources)
    pieces = []
    for sidx, c0, c1 in runs:
        src = sources[sidx]
        u = ring[np.arange(c0, c1 + 1) % n].copy()
        w = _w_along(src, u)
        pieces.append(DextrousPiece(_piece_label(res, src, w), src.kind, src.input_index, src.side, u, w, src.key))
    if len(pieces) > 1:
        by_key = {s.key: s for s in sources}
        for k, piece in enumerate(pieces):
            prev = pieces[k - 1]
            u, w_prev, w_next = _refine_corner(res, by_key[prev.key], by_key[piece.key], piece.u[0],
                                               float(prev.w[-1]), float(piece.w[0]), tol)
            prev.u[-1] = piece.u[0] = u
            prev.w[-1], piece.w[0] = w_prev, w_next
        for piece in pieces:
            piece.label = _piece_label(res, by_key[piece.key], piece.w)
    return pieces


def _outward_normals(u: np.ndarray) -> np.ndarray:
    t = np.gradient(u, axis=0) if len(u) > 1 else np.zeros_like(u)
    n = np.column_stack([t[:, 1], -t[:, 0]])
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)


def to_workspace_map(res: "DextrousResult") -> WorkspaceMap:
    """The dextrous set as a WorkspaceMap (workspace ``"dextrous"``) that :mod:`graphs` reads."""
    mech, index, (a, b) = res.mechanism, res.index, res.w_range
    lim = mech.input_limits
    nv = mech.n_inputs

    def full_w(t: float) -> np.ndarray:
        w = res.w_base.copy()
        w[index] = t
        return w

    points: list[MapPoint] = []
    pieces = res.pieces
    for k, piece in enumerate(pieces):
        u = piece.u[0]
        ext = range_extremes(mech, u, res.w_base, index, a, b)
        pairs = ext.active(lim.lo, lim.hi, 1e-7)
        for p in (pieces[k - 1], piece) if len(pieces) > 1 else ():
            if p.input_index >= 0:
                pairs.setdefault(p.input_index, p.side)
        active = ActiveSet.of(pairs)
        resid = max((abs((ext.vmax if s else ext.vmin)[i] - (lim.hi if s else lim.lo)[i]) for i, s in pairs.items()),
                    default=0.0)
        w = full_w(float(piece.w[0]))
        v = mech.inputs(u, w)
        kind = PointKind.BIFURCATION if len(pieces) > 1 else PointKind.DEGENERATE
        reason = "" if len(pieces) > 1 else "start of the single closed boundary curve"
        points.append(MapPoint(k, kind, active, u.copy(), u.copy(), u.copy(), v, w, v.copy(), mech.mode(u, v, w),
                               True, float(resid), reason))
        if len(pieces) == 1:
            break
    curves: list[MapCurve] = []
    for k, piece in enumerate(pieces):
        ws = np.array([full_w(float(t)) for t in piece.w])
        vs = np.array([mech.inputs(u, w) for u, w in zip(piece.u, ws)])
        mid = len(piece.u) // 2
        status = CurveStatus.CLOSED if len(pieces) == 1 else CurveStatus.BOUND_REACHED
        active = ActiveSet.of({piece.input_index: piece.side}) if piece.input_index >= 0 else ActiveSet()
        end = (k + 1) % len(pieces) if len(pieces) > 1 else 0
        curves.append(MapCurve(k, CurveKind.EDGE, active, piece.u.copy(), piece.u.copy(), piece.u.copy(), vs, ws,
                               vs.copy(), _outward_normals(piece.u), np.zeros((len(piece.u), 1)), status,
                               f"{piece.source}: {piece.label}", k if len(pieces) > 1 else 0, end,
                               mech.mode(piece.u[mid], vs[mid], ws[mid]), True, True))
    name = mech.intermediate_names[index]
    task = {"workspace": "dextrous", "intermediate": name, "range": [float(a), float(b)],
            "fixed": {mech.intermediate_names[j]: float(res.w_base[j]) for j in range(res.w_base.size) if j != index},
            "method": "exact" if res.exact is not None else "intersection (eq. 2.30)",
            "pieces": [{"label": p.label, "source": p.source, "w": [float(p.w.min()), float(p.w.max())]} for p in pieces]}
    if name in mech.angle_names:
        task["range_deg"] = [math.degrees(a), math.degrees(b)]
    region = res.exact if res.exact is not None else res.intersection
    rp = np.array(region.representative_point().coords[0]) if not region.is_empty else np.zeros(mech.n_outputs)
    stats = {key: (float(val) if math.isfinite(val) else None) for key, val in (
        ("area_intersection", res.area_intersection), ("area_exact", res.area_exact),
        ("difference_area", res.difference_area), ("hausdorff", res.hausdorff), ("check_2_31", res.check_2_31))}
    stats.update({"note": res.note, **{k: v for k, v in res.stats.items() if isinstance(v, (int, float, str))}})
    first = next(iter(res.fixed.values()), None)
    return WorkspaceMap(
        mechanism=mech.describe(), workspace="dextrous", task=task, input_names=tuple(mech.input_names),
        label_indices=tuple(range(nv)), g_names=tuple(mech.input_names), lo=lim.lo.copy(), hi=lim.hi.copy(),
        radiating_point=rp, mode=first.mode if first is not None else "default", points=points, curves=curves,
        boundary=[BoundaryPiece(k, False, 0, len(p.u) - 1) for k, p in enumerate(pieces)],
        boundary_status="", label_suffix=res.label_suffix, stats=stats, check_status=res.check_status,
    )


@dataclass
class DextrousResult:
    """The dextrous set of one intermediate range, both as eq. 2.30 and exactly.

    ``fixed`` holds the maps ``A[a]``, ``A[b]`` and ``A[(a + b) / 2]`` under the
    keys ``"min"``, ``"max"``, ``"mid"`` (a key is missing when that set is empty).
    ``intersection`` and ``exact`` are shapely geometries (``exact`` is None when
    not computed).  ``check_2_31`` is the largest distance by which the
    intersection's boundary leaves ``A[mid]`` (0 when inside, eq. 2.31 holds).
    ``difference_area`` is the area of the symmetric difference of the
    intersection and the exact set, ``hausdorff`` the Hausdorff distance of their
    boundaries.  ``pieces`` are the boundary pieces of the exact set (of the
    intersection when the exact set was not computed), counter-clockwise.
    """

    mechanism: ParallelMechanism
    index: int
    w_range: tuple[float, float]
    w_base: np.ndarray
    fixed: dict[str, WorkspaceMap]
    intersection: BaseGeometry
    exact: BaseGeometry | None
    area_intersection: float
    area_exact: float
    difference_area: float
    hausdorff: float
    check_2_31: float
    pieces: list[DextrousPiece] = field(default_factory=list)
    envelopes: list[Envelope] = field(default_factory=list)
    #: Why the set is empty, or other remarks for the reader.
    note: str = ""
    stats: dict[str, Any] = field(default_factory=dict)
    #: ``""`` when the self-check passed (or did not run), else what it found (:func:`map_dextrous`).
    check_status: str = ""

    @property
    def status(self) -> str:
        """``""`` for a verified dextrous set, else why it is not."""
        return self.check_status

    @property
    def label_suffix(self) -> str:
        """e.g. ``" phi = (-10°) - (10°)"``."""
        return range_suffix(self.mechanism, self.index, self.w_range)

    @property
    def differs(self) -> bool:
        """Whether the exact set differs from the two-set intersection by more than the tracing accuracy."""
        tol = 100.0 * float(self.stats.get("chord_tolerance", 1e-6))
        return self.exact is not None and self.hausdorff > tol

    def to_workspace_map(self) -> WorkspaceMap:
        """The exact set (else the intersection) as a :class:`~tracer.base.result.WorkspaceMap`."""
        return to_workspace_map(self)
