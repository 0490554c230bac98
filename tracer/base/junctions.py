"""Where two consecutive pieces of a boundary cycle meet between traced points.

The boundary walk of a projection changes curve where another curve crosses
it (:func:`tracer.topology.boundary.walk_boundary` with ``crossings``).  Its
pieces end and begin at traced points, one on each side of the crossing, so
joining them by a straight segment cuts the corner between the two curves.
:func:`cycle_pieces` puts the crossing itself at the end of the one piece and
at the start of the next: the point where the cubic Hermite segments beyond
the first piece's end and before the second piece's start meet, with each
curve's tangent there.  Where a walk closes along the curve it started on a
few traced points short of its start (a coincident curve, a closed curve met
again), the points between are walked instead of the chord.  Areas (:meth:`tracer.base.result.WorkspaceMap.area`)
and sampled cycles (:func:`tracer.geometry.cycles.cycle_polyline`) integrate
and sample the same pieces.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from tracer.base.hermite import HermiteCurve

__all__ = ["cycle_pieces", "segment_crossing"]

#: Two segments closer to parallel than this (the sine of their angle) are not intersected: coincident curves.
_MIN_SINE = 1e-3


def _segment(seg: tuple[np.ndarray, ...]) -> HermiteCurve:
    """The Hermite segment ``(p0, p1, t0, t1)`` (unit tangents, scaled by the chord as everywhere)."""
    return HermiteCurve(np.array([seg[0], seg[1]]), np.array([seg[2], seg[3]]))


def segment_crossing(a: tuple[np.ndarray, ...], b: tuple[np.ndarray, ...]) -> tuple[float, float] | None:
    """Parameters ``(u, v)`` where the Hermite segments ``a`` and ``b`` (each ``(p0, p1, t0, t1)``) meet.

    The straight chords give the start, Newton on ``H_a(u) = H_b(v)`` the
    crossing; None where the chords are nearly parallel or the crossing lies
    off either segment.

    Examples
    --------
    Two straight segments crossing at their midpoints:

    >>> e0, e1 = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    >>> a = (np.array([0.0, 0.0]), np.array([2.0, 0.0]), e0, e0)
    >>> b = (np.array([1.0, -1.0]), np.array([1.0, 1.0]), e1, e1)
    >>> [round(s, 12) for s in segment_crossing(a, b)]
    [0.5, 0.5]
    """
    ha, hb = _segment(a), _segment(b)
    da, db = a[1] - a[0], b[1] - b[0]
    cross = float(da[0] * db[1] - da[1] * db[0])
    scale = float(np.linalg.norm(da) * np.linalg.norm(db))
    if not scale > 0.0 or abs(cross) < _MIN_SINE * scale:
        return None
    w = b[0] - a[0]
    u = float(w[0] * db[1] - w[1] * db[0]) / cross
    v = float(w[0] * da[1] - w[1] * da[0]) / cross
    for _ in range(12):
        gap = ha.value(0, u) - hb.value(0, v)
        if float(np.max(np.abs(gap))) <= 1e-14 * (1.0 + float(np.max(np.abs(a[0])))):
            break
        ja, jb = ha.derivative(0, u), -hb.derivative(0, v)
        det = float(ja[0] * jb[1] - ja[1] * jb[0])
        if det == 0.0 or not math.isfinite(det):
            return None
        du = -(gap[0] * jb[1] - gap[1] * jb[0]) / det
        dv = -(ja[0] * gap[1] - ja[1] * gap[0]) / det
        u, v = u + float(du), v + float(dv)
        if not (-0.5 <= u <= 1.5 and -0.5 <= v <= 1.5):
            return None
    tol = 1e-9
    if not (-tol <= u <= 1.0 + tol and -tol <= v <= 1.0 + tol):
        return None
    if float(np.max(np.abs(ha.value(0, u) - hb.value(0, v)))) > 1e-9 * (1.0 + float(np.max(np.abs(a[0])))):
        return None
    return min(max(u, 0.0), 1.0), min(max(v, 0.0), 1.0)


#: At most this many traced points between two pieces of one curve are walked to join them.
_MAX_GAP = 4


def _same_curve_gap(curves: Sequence, a, b) -> list[int]:
    """Indices of the traced points after piece ``a``'s end up to piece ``b``'s start on their one curve.

    Only where both pieces run the same way along the same curve and ``b``
    starts at most ``_MAX_GAP`` points further on (across the closing point of
    a closed curve too); empty otherwise.  The last index is ``b``'s first.
    """
    if a.curve != b.curve or a.reversed != b.reversed:
        return []
    c = curves[a.curve]
    n = c.n_points
    if c.tangents.shape[0] != n or n < 3:
        return []
    _, last = a.indices(n)
    first, _ = b.indices(n)
    step = -1 if a.reversed else 1
    closed = float(np.max(np.abs(c.r[0] - c.r[-1]))) <= 1e-12 * (1.0 + float(np.max(np.abs(c.r[0]))))
    out, k = [], last
    for _ in range(_MAX_GAP + 1):
        k += step
        if closed and k == (n - 1 if step > 0 else 0):
            out.append(k)
            k = 0 if step > 0 else n - 1  # the same point: go on from the curve's other end
            continue
        if not 0 <= k < n:
            return []
        out.append(k)
        if k == first:
            return out
    return []


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else v


def cycle_pieces(curves: Sequence, cycle: Sequence) -> list[tuple[np.ndarray, np.ndarray | None]]:
    """Each piece's output points and tangents in walking order, crossings at the joints included.

    Parameters
    ----------
    curves : sequence of MapCurve
        The map's curves (``r``, ``tangents``, ``n_points``).
    cycle : sequence of BoundaryPiece
        One closed cycle.

    Returns
    -------
    list of (ndarray, ndarray or None)
        Per piece ``(r, t)``: its points and unit tangents (None without traced
        tangents).  Where a piece ends at a traced point short of the crossing
        with the next piece's curve (planar outputs), the crossing is appended
        to it and put before the next piece.
    """
    out: list[tuple[np.ndarray, np.ndarray | None]] = []
    seg_after: list[tuple[np.ndarray, ...] | None] = []
    seg_before: list[tuple[np.ndarray, ...] | None] = []
    for piece in cycle:
        c = curves[piece.curve]
        r = piece.polyline(c.r)
        has_t = c.tangents.shape[0] == c.n_points
        sign = -1.0 if piece.reversed else 1.0
        t = piece.polyline(c.tangents) * sign if has_t else None
        out.append((r, t))
        first, last = piece.indices(c.n_points)
        step = -1 if piece.reversed else 1
        after = before = None
        if has_t and c.r.shape[1] == 2:
            if 0 <= last + step < c.n_points:
                after = (c.r[last], c.r[last + step], c.tangents[last] * sign, c.tangents[last + step] * sign)
            if 0 <= first - step < c.n_points:
                before = (c.r[first - step], c.r[first], c.tangents[first - step] * sign, c.tangents[first] * sign)
        seg_after.append(after)
        seg_before.append(before)
    n = len(out)
    for i in range(n):
        j = (i + 1) % n
        gap = _same_curve_gap(curves, cycle[i], cycle[j])
        if gap:
            # the next piece goes on along the same curve a few traced points further: walk them
            c = curves[cycle[i].curve]
            sign = -1.0 if cycle[i].reversed else 1.0
            r_a, t_a = out[i]
            out[i] = (np.vstack([r_a, c.r[gap]]), np.vstack([t_a, c.tangents[gap] * sign]) if t_a is not None else None)
            continue
        if n < 2 or seg_after[i] is None or seg_before[j] is None:
            continue
        (r_a, t_a), (r_b, t_b) = out[i], out[j]
        if np.array_equal(r_a[-1], r_b[0]):
            continue
        got = segment_crossing(seg_after[i], seg_before[j])
        if got is None:
            continue
        u, v = got
        ha, hb = _segment(seg_after[i]), _segment(seg_before[j])
        p = ha.value(0, u)
        ta, tb = _unit(ha.derivative(0, u)), _unit(hb.derivative(0, v))
        out[i] = (np.vstack([r_a, p]), np.vstack([t_a, ta]) if t_a is not None else None)
        r_b, t_b = out[j]
        out[j] = (np.vstack([p, r_b]), np.vstack([tb, t_b]) if t_b is not None else None)
    return out
