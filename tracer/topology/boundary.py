"""The outer boundary as a counter-clockwise walk over the traced curves.

After every curve through every known point has been traced, the boundary is
walked in output space from the seed's first vertex.  At each vertex the
candidates are the curves incident to it and the curves that pass through
its output position in another configuration (coinciding curves, such as the
serial arm's inner arc ``[- 1 1]`` over ``[- 0 0]``).  The walk takes the
candidate that satisfies the boundary-sign test, keeps the outward normal on
its right and turns least to the left.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from tracer.base.hermite import HermiteCurve
from tracer.core.trace import TraceResult
from tracer.geometry.polygons import segment_distances

__all__ = ["Exit", "BoundaryWalk", "walk_boundary"]

logger = logging.getLogger(__name__)


@dataclass
class Exit:
    """A way out of a vertex: along traced curve ``curve`` from polyline index ``index``."""

    curve: int
    index: int
    step: int  #: +1 along the polyline, -1 against it
    direction: np.ndarray
    consistent: bool
    coincident: bool = False


@dataclass
class BoundaryWalk:
    """The boundary pieces (curve, first index, last index) and why the walk stopped."""

    pieces: list[tuple[int, int, int]]
    vertices: list[int]
    status: str


def _sign_test(res: TraceResult, index: int, step: int, direction: np.ndarray) -> bool:
    """Multipliers of one sign and the outward normal on the right of the walk."""
    n_pts = res.z.shape[0]
    probe = min(max(index + step, 0), n_pts - 1)
    lam = res.lam[probe] if res.lam.ndim == 2 and res.lam.shape[1] else np.zeros(0)
    if lam.size == 0:
        return True
    signed = res.active.signs() * lam
    if np.all(signed >= -1e-12):
        n_out = res.normals[probe]
    elif np.all(signed <= 1e-12):
        n_out = -res.normals[probe]
    else:
        return False
    return float(direction[0] * n_out[1] - direction[1] * n_out[0]) < 0.0


def _turn(d_in: np.ndarray, d: np.ndarray) -> float:
    angle = math.atan2(d_in[0] * d[1] - d_in[1] * d[0], float(d_in @ d))
    return math.pi if angle <= -math.pi + 1e-2 else angle


def _hermite_distance(res: TraceResult, k: int, r_v: np.ndarray) -> float:
    """Distance from ``r_v`` to the cubic Hermite curve through the traced points near segment ``k``."""
    curve = HermiteCurve(res.r, res.tangents)
    return min((curve.segment_distance(j, r_v) for j in range(max(k - 1, 0), min(k + 2, curve.n_segments))),
               default=np.inf)


def _exits_at(vertex: int, r_v: np.ndarray, curves: list, tol: float, exact_tol: float) -> list[Exit]:
    exits: list[Exit] = []
    for ci, c in enumerate(curves):
        res: TraceResult = c.trace
        n_pts = res.z.shape[0]
        if n_pts < 2:
            continue
        incident = False
        if c.start == vertex:
            exits.append(Exit(ci, 0, 1, res.tangents[0], _sign_test(res, 0, 1, res.tangents[0])))
            incident = True
        if c.end == vertex:
            d = -res.tangents[-1]
            exits.append(Exit(ci, n_pts - 1, -1, d, _sign_test(res, n_pts - 1, -1, d)))
            incident = True
        if incident:
            continue
        # a curve through the vertex's output position in another configuration (none farther than tol from
        # the vertex's box: most curves, at the cost of two reductions instead of a distance to every segment)
        if np.any(res.r.min(axis=0) > r_v + tol) or np.any(res.r.max(axis=0) < r_v - tol):
            continue
        dist = segment_distances(r_v, res.r[:-1], res.r[1:])
        k = int(np.argmin(dist))
        if dist[k] > tol or _hermite_distance(res, k, r_v) > exact_tol:
            continue
        fwd, back = res.tangents[min(k + 1, n_pts - 1)], -res.tangents[k]
        if k + 1 <= n_pts - 1:
            exits.append(Exit(ci, k + 1, 1, fwd, _sign_test(res, k + 1, 1, fwd), True))
        exits.append(Exit(ci, k, -1, back, _sign_test(res, k, -1, back), True))
    return exits


#: Turns closer than this (radians) are a tie: coincident curves, decided by `_least_turn`'s order.
_TIE = 1e-9


def _least_turn(exits: list[Exit], d_in: np.ndarray) -> Exit:
    """The exit that turns least to the left; ties (coincident curves) go to the lowest (curve, index, step).

    Coincident curves leave a vertex in the same direction up to rounding, so
    a plain minimum would pick one by the last bits of the tangents; the walk
    must not depend on them.
    """
    turns = [_turn(d_in, e.direction) for e in exits]
    least = min(turns)
    tied = [e for e, t in zip(exits, turns) if t <= least + _TIE]
    return min(tied, key=lambda e: (e.curve, e.index, e.step))


#: Segments per chunk of :func:`_segment_crossings` (chunks whose boxes are apart are not compared).
_CHUNK = 24


def _segment_crossings(a: np.ndarray, b: np.ndarray) -> list[tuple[int, int, float]]:
    """Proper crossings of polylines ``a`` and ``b``: (segment of a, segment of b, parameter on a's segment).

    The polylines are cut into chunks of :data:`_CHUNK` segments; only chunks
    whose bounding boxes meet are compared segment by segment, so long curves
    far apart or meeting once cost little.  Sorted by (segment of a, segment of b).
    """
    if a.shape[0] < 2 or b.shape[0] < 2:
        return []
    lo_a, hi_a = a.min(axis=0), a.max(axis=0)
    lo_b, hi_b = b.min(axis=0), b.max(axis=0)
    if np.any(hi_a < lo_b) or np.any(hi_b < lo_a):
        return []
    na, nb = a.shape[0] - 1, b.shape[0] - 1
    if na <= _CHUNK and nb <= _CHUNK:
        return _crossings_dense(a, b, 0, 0)
    starts_a, starts_b = range(0, na, _CHUNK), range(0, nb, _CHUNK)
    box_a = np.array([np.concatenate([a[i:i + _CHUNK + 1].min(axis=0), a[i:i + _CHUNK + 1].max(axis=0)]) for i in starts_a])
    box_b = np.array([np.concatenate([b[j:j + _CHUNK + 1].min(axis=0), b[j:j + _CHUNK + 1].max(axis=0)]) for j in starts_b])
    apart = ((box_a[:, None, 2] < box_b[None, :, 0]) | (box_b[None, :, 2] < box_a[:, None, 0])
             | (box_a[:, None, 3] < box_b[None, :, 1]) | (box_b[None, :, 3] < box_a[:, None, 1]))
    out: list[tuple[int, int, float]] = []
    for ia, ib in zip(*np.nonzero(~apart)):
        i0, j0 = int(ia) * _CHUNK, int(ib) * _CHUNK
        out += _crossings_dense(a[i0:i0 + _CHUNK + 1], b[j0:j0 + _CHUNK + 1], i0, j0)
    out.sort(key=lambda h: (h[0], h[1]))
    return out


def _crossings_dense(a: np.ndarray, b: np.ndarray, off_a: int, off_b: int) -> list[tuple[int, int, float]]:
    """:func:`_segment_crossings` of two short polylines, every segment pair at once (indices offset)."""
    p, r = a[:-1], a[1:] - a[:-1]
    q, sv = b[:-1], b[1:] - b[:-1]
    cross = r[:, None, 0] * sv[None, :, 1] - r[:, None, 1] * sv[None, :, 0]
    qp = q[None, :, :] - p[:, None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[..., 0] * sv[None, :, 1] - qp[..., 1] * sv[None, :, 0]) / cross
        u = (qp[..., 0] * r[:, None, 1] - qp[..., 1] * r[:, None, 0]) / cross
    hit = (np.abs(cross) > 1e-300) & (t > 1e-9) & (t < 1 - 1e-9) & (u > 1e-9) & (u < 1 - 1e-9)
    ii, jj = np.nonzero(hit)
    return [(int(i) + off_a, int(j) + off_b, float(t[i, j])) for i, j in zip(ii, jj)]


def _switch_at_crossing(curves: list, ci: int, start: int, step: int, taken: set, tol: float = 0.0,
                        exact_tol: float | None = None, cache: dict | None = None) -> tuple | None:
    """The first crossing along curve ``ci`` (from ``start`` in direction ``step``) where another
    boundary-consistent curve turns further right (outward); ``None`` if there is none.

    A curve that runs along this one (both ends of its crossing segment within
    ``tol`` of it, and, given ``exact_tol``, within ``exact_tol`` of its cubic
    Hermite curve: the same output curve traced in another configuration) does
    not cross it: the polylines only weave about each other.  A curve of another
    sheet that leaves a vertex close to this one at a small angle stays within
    ``tol`` for a segment or two but is not on its Hermite curve: it crosses."""
    res: TraceResult = curves[ci].trace
    n_pts = res.r.shape[0]
    dense = None
    if exact_tol is not None and n_pts >= 2:
        if cache is None or ci not in cache:
            dense = HermiteCurve(res.r, res.tangents).sample(_DENSE)
            if cache is not None:
                cache[ci] = dense
        else:
            dense = cache[ci]
    order = np.arange(start, n_pts) if step > 0 else np.arange(start, -1, -1)
    path = res.r[order]
    hits = []
    for oc, c in enumerate(curves):
        if oc == ci or c.trace.r.shape[0] < 2:
            continue
        for k, j, t in _segment_crossings(path, c.trace.r):
            hits.append((k + t, k, oc, j, t))
    for _, k, oc, j, t in sorted(hits):
        if k == 0 and t < 1e-6:
            continue
        if tol > 0.0 and _weaves(res, curves[oc].trace.r[j : j + 2], tol, exact_tol, dense):
            continue
        point = path[k] + t * (path[k + 1] - path[k])
        other: TraceResult = curves[oc].trace
        if tol > 0.0 and _near_vertex(point, path, other, tol):
            continue  # two curves meeting at a vertex: the walk turns there, at the vertex
        i_here = int(order[k])
        d_here = res.tangents[i_here] * (1.0 if step > 0 else -1.0)
        best = None
        for jj, way in ((j + 1, 1), (j, -1)):
            d = other.tangents[jj] * (1.0 if way > 0 else -1.0)
            if (oc, jj, way) in taken or not _sign_test(other, jj, way, d):
                continue
            turn = _turn(d_here, d)
            if turn < -1e-6 and (best is None or turn < best[0] - _TIE):
                best = (turn, jj, way, d)
        if best is not None:
            return int(order[k]), oc, best[1], best[2], best[3], point
    return None


#: Parameter steps per segment of the sampled Hermite curves that :func:`_weaves` measures against (the sampled
#: polyline is within ~chord_tol / 256 of the Hermite curve).
_DENSE = 16


def _weaves(res: TraceResult, seg: np.ndarray, tol: float, exact_tol: float | None,
            dense: np.ndarray | None = None) -> bool:
    """Whether both ends of another curve's segment ``seg`` lie on the output curve of ``res`` (see
    :func:`_switch_at_crossing`): within ``tol`` of its polyline and within ``exact_tol`` of its Hermite curve
    (``dense``: that curve sampled at ``_DENSE`` steps per segment, computed when not given)."""
    dist = segment_distances(seg, res.r[:-1], res.r[1:])
    if float(np.max(dist.min(axis=1))) > tol:
        return False
    if exact_tol is None:
        return True
    if dense is None:
        dense = HermiteCurve(res.r, res.tangents).sample(_DENSE)
    n_seg = res.r.shape[0] - 1
    for row, point in zip(dist, seg):
        k = int(np.argmin(row))
        a, b = max(k - 1, 0) * _DENSE, min(k + 2, n_seg) * _DENSE
        if float(segment_distances(point, dense[a:b], dense[a + 1 : b + 1]).min()) > exact_tol:
            return False
    return True


def _near_vertex(point: np.ndarray, path: np.ndarray, other: TraceResult, tol: float) -> bool:
    """Whether a crossing is two curves meeting at a vertex (the walk turns there, at the vertex).

    The vertex is an end of the walked path that the other curve passes
    through (within ``tol``: at one of its ends, or on the way, as a
    coincident copy of a curve does).  Near it, two curves leaving almost
    tangentially may cross within a segment or two; that is no change of sheet.
    """
    other_r = other.r
    for v, seg_path in ((path[0], float(np.linalg.norm(path[1] - path[0]))),
                        (path[-1], float(np.linalg.norm(path[-1] - path[-2])))):
        if float(np.linalg.norm(point - v)) > max(tol, 4.0 * seg_path):
            continue
        dist = segment_distances(v, other_r[:-1], other_r[1:])
        k = int(np.argmin(dist))
        if dist[k] > tol:
            continue
        seg_other = float(np.linalg.norm(other_r[k + 1] - other_r[k]))
        if float(np.linalg.norm(point - v)) <= max(tol, 2.0 * max(seg_path, seg_other)):
            return True
    return False


def _closes_at(pieces: list[tuple[int, int, int]], curve: int, index: int, step: int) -> tuple[int, tuple[int, int, int]] | None:
    """The earlier piece that entering ``curve`` at ``index`` (direction ``step``) walks again, trimmed to start there."""
    for k, (ci, first, last) in enumerate(pieces[:-1]):
        if ci != curve or (last - first) * step < 0 or first == last:
            continue
        if min(first, last) <= index <= max(first, last):
            return k, (ci, index, last)
    return None


def _passes_first(curves: list, piece: tuple[int, int, int], r_first: np.ndarray, d_first: np.ndarray | None,
                  tol: float) -> int | None:
    """The index where ``piece`` passes through the cycle's first vertex, leaving as the cycle's first piece does.

    A curve coincident with the cycle's first piece (the same output curve
    traced in another configuration) runs through the first vertex without
    ending there; the cycle closes at that index.  None when it does not.
    """
    if d_first is None:
        return None
    ci, a, b = piece
    res: TraceResult = curves[ci].trace
    step = 1 if b >= a else -1
    idx = np.arange(a, b + step, step)
    if idx.size < 2:
        return None
    pts = res.r[idx]
    seg = segment_distances(r_first, pts[:-1], pts[1:])
    s_k = int(np.argmin(seg))
    if seg[s_k] > tol:
        return None
    k = s_k if float(np.linalg.norm(pts[s_k] - r_first)) <= float(np.linalg.norm(pts[s_k + 1] - r_first)) else s_k + 1
    if k == 0:
        return None
    i = int(idx[k])
    direction = res.tangents[i] * float(step)
    if float(direction @ d_first) < 0.9:
        return None
    return i


def walk_boundary(curves: list, points: list, first: int, d_in: np.ndarray, tol: float, budget: int = 200,
                  crossings: bool = False) -> BoundaryWalk:
    """Walk counter-clockwise from vertex ``first``, arriving with direction ``d_in``.

    ``curves`` are explorer curves (``trace``, ``start``, ``end``); ``points``
    explorer points (``z``) with outputs ``r`` given by the traces.  With
    ``crossings`` the walk also leaves a curve where another curve crosses it
    and turns outward: the boundary of a projection changes sheet there
    (the 6-3 platform's free-orientation sections).
    """

    r_of = {}
    for c in curves:
        if c.start is not None:
            r_of[c.start] = c.trace.r[0]
        if c.end is not None:
            r_of[c.end] = c.trace.r[-1]
    pieces: list[tuple[int, int, int]] = []
    vertices = [first]
    vertex = first
    arrived: tuple[int, int] | None = None  # (curve, end index) we came in on
    scale = max((float(np.linalg.norm(r)) for r in r_of.values()), default=1.0)
    # the Hermite curve through the traced points is within ~chord_tol^2 / R of the true curve
    chord = tol / 10.0
    exact_tol = max(1e-7 * (1.0 + scale), chord * chord)
    taken: set[tuple[int, int, int]] = set()
    dense: dict[int, np.ndarray] = {}  # sampled Hermite curves of the walked curves (crossings)
    n_vertices_at: list[int] = []  # per piece: how many vertices the walk had when the piece began
    d_first: np.ndarray | None = None  # direction in which the first piece leaves the first vertex
    for _ in range(budget):
        r_v = r_of.get(vertex)
        if r_v is None:
            return BoundaryWalk(pieces, vertices, f"vertex {vertex} has no traced curve")
        exits = [
            e for e in _exits_at(vertex, r_v, curves, tol, exact_tol)
            if not (arrived is not None and e.curve == arrived[0] and e.index == arrived[1])
        ]
        good = [e for e in exits if e.consistent]
        if not good:
            return BoundaryWalk(pieces, vertices, f"no boundary-consistent curve leaves point {vertex}")
        chosen = _least_turn(good, d_in)
        if (chosen.curve, chosen.index, chosen.step) in taken:
            return BoundaryWalk(pieces, vertices, f"the boundary walk returned to curve {chosen.curve} without closing")
        taken.add((chosen.curve, chosen.index, chosen.step))
        c = curves[chosen.curve]
        n_pts = c.trace.z.shape[0]
        last = n_pts - 1 if chosen.step > 0 else 0
        begin = chosen.index if not chosen.coincident else chosen.index - chosen.step
        switch = (_switch_at_crossing(curves, chosen.curve, begin, chosen.step, taken, tol, 10.0 * exact_tol, dense)
                  if crossings else None)
        while switch is not None:
            i_cross, oc, j_start, way, d_new, _ = switch
            pieces.append((chosen.curve, begin, i_cross))
            n_vertices_at.append(len(vertices))
            closed = _closes_at(pieces, oc, j_start, way)
            if closed is not None:
                # the walk crossed back onto a piece it already walked: the cycle starts there
                # (the first vertex itself may lie inside, on a sheet the boundary left)
                k, trimmed = closed
                cycle = [trimmed] + pieces[k + 1 :]
                return BoundaryWalk(cycle, vertices[n_vertices_at[k] :], "")
            taken.add((oc, j_start, way))
            chosen = Exit(oc, j_start, way, d_new, True)
            c = curves[oc]
            n_pts = c.trace.z.shape[0]
            last = n_pts - 1 if way > 0 else 0
            begin = j_start
            switch = _switch_at_crossing(curves, oc, begin, way, taken, tol, 10.0 * exact_tol, dense)
            if len(pieces) > budget:
                return BoundaryWalk(pieces, vertices, "the boundary did not close within the curve budget")
        if d_first is None and pieces:
            ci0, a0, b0 = pieces[0]
            d_first = curves[ci0].trace.tangents[a0] * (1.0 if b0 >= a0 else -1.0)
        if len(pieces) >= 2 and d_first is not None:
            through = _passes_first(curves, (chosen.curve, begin, last), r_of[first], d_first, chord)
            if through is not None:
                # the walk came back along a curve coincident with the first piece: the cycle closes here
                pieces.append((chosen.curve, begin, through))
                return BoundaryWalk(pieces, vertices, "")
        pieces.append((chosen.curve, begin, last))
        n_vertices_at.append(len(vertices))
        nxt = c.end if chosen.step > 0 else c.start
        if nxt is None:
            return BoundaryWalk(pieces, vertices, f"boundary curve {chosen.curve} ends without a point ({c.trace.status.value})")
        d_in = c.trace.tangents[last] * (1.0 if chosen.step > 0 else -1.0)
        arrived = (chosen.curve, last)
        vertex = nxt
        if vertex == first:
            return BoundaryWalk(pieces, vertices, "")
        vertices.append(vertex)
    return BoundaryWalk(pieces, vertices, "the boundary did not close within the curve budget")
