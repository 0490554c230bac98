"""Exact membership test for the planar Stewart platform's workspace (independent check).

For a fixed working point P = (x, y) each leg length depends on the platform
angle phi alone.  Write ``q_i = P - base_i = rho_i (cos alpha_i, sin alpha_i)``;
legs 1, 2 end at ``A = P - e`` and leg 3 at ``B = P + e``, so

    l_i^2 = rho_i^2 + 1 - 2 rho_i cos(phi - beta_i),

with ``beta_i = alpha_i`` for legs 1, 2 and ``beta_i = alpha_i + pi`` for leg 3.
The limit ``lo_i <= l_i <= hi_i`` is therefore ``a_i <= cos(phi - beta_i) <= b_i``,
a union of at most two closed arcs of phi.  Intersecting the three arc sets on
the circle answers "is P reachable" exactly, with no sampling and no optimizer.

Assembly modes are those of :meth:`tracer.mechanisms.PlanarStewart.mode`:
``"A+"``/``"A-"`` by the sign of ``A_y = y - sin phi`` (``>= 0`` is ``A+``) and
``"B-"``/``"B+"`` by the sign of ``cross(B - A, E - B) = 2 (sin phi (x - 2) - y cos phi)``
(``< 0`` is ``B-``).  Within a feasible arc the mode changes only where
``sin phi = y`` or ``tan phi = y / (x - 2)``: arcs are split there in closed form.

This module uses numpy only and none of the tracer's code; it exists to verify it.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

__all__ = ["BASE", "ATTACH", "STANDARD", "MODIFIED", "MODES", "leg_lengths", "mode_of", "leg_phi_arcs",
           "feasible_phi_arcs", "is_reachable", "reachable_points", "reachable_grid",
           "fixed_orientation_reachable", "bounding_box", "sample_area"]

TWO_PI = 2.0 * math.pi
#: Base joints C, D, E.
BASE = np.array([[-1.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
#: Legs 1, 2 attach at A = P - e, leg 3 at B = P + e.
ATTACH = np.array([-1.0, -1.0, 1.0])
#: Table 2.1's limits ``(lo, hi)`` and the modified platform's (l3 up to 3), restated here.
STANDARD = ((math.sqrt(2.0), math.sqrt(2.0), 1.0), (2.0, 2.0, math.sqrt(3.0)))
MODIFIED = ((math.sqrt(2.0), math.sqrt(2.0), 1.0), (2.0, 2.0, 3.0))
#: The four assembly modes (see :func:`mode_of`).
MODES = ("A+B-", "A+B+", "A-B-", "A-B+")
_TOL = 1e-12  # slack on l^2 when testing candidate angles (vectorized test only)
_CHUNK = 32_768  # points per block in the vectorized test

Arc = tuple[float, float]


def leg_lengths(x: float, y: float, phi: float) -> np.ndarray:
    """Leg lengths ``(l1, l2, l3)`` of the configuration ``(x, y, phi)``.

    Examples
    --------
    >>> leg_lengths(1.0, 1.0, 0.0).round(6).tolist()
    [1.414214, 1.414214, 1.0]
    """
    c, s = math.cos(phi), math.sin(phi)
    d = np.array([x, y]) - BASE + ATTACH[:, None] * np.array([c, s])
    return np.hypot(d[:, 0], d[:, 1])


def mode_of(x: float, y: float, phi: float) -> str:
    """Assembly mode string (``"A+B-"`` is the thesis's) of the configuration ``(x, y, phi)``.

    Examples
    --------
    >>> mode_of(0.92857151, 1.3608971, -0.38025119)
    'A+B-'
    """
    ay = y - math.sin(phi)
    cross = math.sin(phi) * (x - 2.0) - y * math.cos(phi)
    return ("A+" if ay >= 0.0 else "A-") + ("B-" if cross < 0.0 else "B+")


def _check_limits(lo: Sequence[float], hi: Sequence[float], tol: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    lo_a, hi_a = np.asarray(lo, float).reshape(-1), np.asarray(hi, float).reshape(-1)
    if lo_a.shape != (3,) or hi_a.shape != (3,):
        raise ValueError(f"need three (min, max) leg limits; got {lo_a.size} and {hi_a.size}")
    if np.any(lo_a < 0.0) or np.any(lo_a > hi_a) or not tol >= 0.0:
        raise ValueError(f"leg limits must satisfy 0 <= min <= max and tol >= 0; got min {lo_a} max {hi_a} tol {tol}")
    return np.maximum(lo_a - tol, 0.0), hi_a + tol


def _check_mode(mode: str | None) -> None:
    if mode is not None and mode not in MODES:
        raise ValueError(f"unknown assembly mode {mode!r}; choose one of {', '.join(MODES)} or None")


def _leg_geometry(x: np.ndarray, y: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """rho, beta and the cosine window ``[a, b]`` of each leg (last axis = leg)."""
    qx = np.asarray(x, float)[..., None] - BASE[:, 0]
    qy = np.asarray(y, float)[..., None] - BASE[:, 1]
    rho = np.hypot(qx, qy)
    beta = np.arctan2(qy, qx) + np.where(ATTACH > 0, math.pi, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (rho**2 + 1.0 - hi**2) / (2.0 * rho)
        b = (rho**2 + 1.0 - lo**2) / (2.0 * rho)
    return rho, beta, a, b


def leg_phi_arcs(x: float, y: float, leg: int, lo: float, hi: float) -> list[Arc]:
    """Arcs of phi (within ``[0, 2 pi]``, sorted) where leg ``leg`` (0, 1, 2) is within ``[lo, hi]``.

    Examples
    --------
    >>> [tuple(round(t, 6) for t in arc) for arc in leg_phi_arcs(1.0, 1.0, 2, 1.0, 1.0)]
    [(0.0, 0.0), (4.712389, 4.712389)]
    """
    lo_v, hi_v = np.full(3, float(lo)), np.full(3, float(hi))
    rho, beta, a, b = (t[leg] for t in _leg_geometry(np.float64(x), np.float64(y), lo_v, hi_v))
    if rho == 0.0:  # l = 1 for every phi
        return [(0.0, TWO_PI)] if lo <= 1.0 <= hi else []
    if a > 1.0 or b < -1.0:
        return []
    big, small = math.acos(max(a, -1.0)), math.acos(min(b, 1.0))  # small <= |psi| <= big
    if a <= -1.0 and b >= 1.0:
        return [(0.0, TWO_PI)]
    if a <= -1.0:
        pieces = [(small, TWO_PI - small)]
    elif b >= 1.0:
        pieces = [(-big, big)]
    else:
        pieces = [(small, big), (TWO_PI - big, TWO_PI - small)]
    out: list[Arc] = []
    for p0, p1 in pieces:
        start = (p0 + beta) % TWO_PI
        end = start + (p1 - p0)
        if end <= TWO_PI:
            out.append((float(start), float(end)))
        else:
            out += [(float(start), TWO_PI), (0.0, float(end - TWO_PI))]
    return sorted(out)


def _intersect(u: list[Arc], v: list[Arc]) -> list[Arc]:
    out: list[Arc] = []
    i = j = 0
    while i < len(u) and j < len(v):
        lo_, hi_ = max(u[i][0], v[j][0]), min(u[i][1], v[j][1])
        if lo_ <= hi_:
            out.append((lo_, hi_))
        if u[i][1] < v[j][1]:
            i += 1
        else:
            j += 1
    return out


def feasible_phi_arcs(x: float, y: float, lo: Sequence[float], hi: Sequence[float],
                      tol: float = 0.0) -> list[Arc]:
    """Closed arcs ``[a, b]`` of platform angles phi at which every leg is within its limits.

    ``lo``, ``hi`` are the leg limits ``(l1, l2, l3)``; ``tol`` widens every
    limit (e.g. to accept a corner, where the arcs touch in a single angle that
    rounding can lose).  Arcs are sorted, disjoint, have ``a <= b`` and lie in
    ``[0, 4 pi)`` (an arc through phi = 0 is reported with ``b > 2 pi``); the
    full circle is ``[(0, 2 pi)]``.  An empty list means (x, y) is not reachable.

    Examples
    --------
    >>> lo, hi = STANDARD
    >>> [(round(a, 4), round(b, 4)) for a, b in feasible_phi_arcs(1.0, 1.2, lo, hi)]
    [(6.0816, 6.4676)]
    >>> feasible_phi_arcs(5.0, 5.0, lo, hi)
    []
    """
    lo_a, hi_a = _check_limits(lo, hi, tol)
    arcs = leg_phi_arcs(x, y, 0, lo_a[0], hi_a[0])
    for leg in (1, 2):
        if not arcs:
            return []
        arcs = _intersect(arcs, leg_phi_arcs(x, y, leg, lo_a[leg], hi_a[leg]))
    arcs = sorted(arcs)
    if len(arcs) > 1 and arcs[0][0] == 0.0 and arcs[-1][1] == TWO_PI:  # rejoin across phi = 0
        arcs = arcs[1:-1] + [(arcs[-1][0], TWO_PI + arcs[0][1])]
    return arcs


def _mode_breaks(x: float, y: float) -> list[float]:
    """Angles in ``[0, 2 pi)`` where A_y = 0 or B, A, E are collinear."""
    out = [math.atan2(y, x - 2.0) % TWO_PI, (math.atan2(y, x - 2.0) + math.pi) % TWO_PI]
    if abs(y) <= 1.0:
        out += [math.asin(y) % TWO_PI, (math.pi - math.asin(y)) % TWO_PI]
    return out


def is_reachable(x: float, y: float, lo: Sequence[float], hi: Sequence[float], mode: str | None = None,
                 tol: float = 0.0) -> bool:
    """Whether the working point (x, y) is reachable, optionally in one assembly mode.

    ``mode`` is one of :data:`MODES` (``"A+B-"`` is the thesis's component) or
    ``None`` for any mode; ``tol`` widens every limit (see :func:`feasible_phi_arcs`).

    Examples
    --------
    >>> lo, hi = STANDARD
    >>> is_reachable(0.92857151, 1.3608971, lo, hi, mode="A+B-")   # corner G (1 1 0)
    True
    >>> is_reachable(1.0, 3.5, lo, hi)
    False
    """
    _check_mode(mode)
    arcs = feasible_phi_arcs(x, y, lo, hi, tol)
    if mode is None or not arcs:
        return bool(arcs)
    breaks = _mode_breaks(x, y)
    for a, b in arcs:
        if a == b:
            if mode_of(x, y, a) == mode:
                return True
            continue
        cuts = sorted({a, b} | {t + k * TWO_PI for t in breaks for k in (0, 1) if a < t + k * TWO_PI < b})
        if any(mode_of(x, y, 0.5 * (c0 + c1)) == mode for c0, c1 in zip(cuts[:-1], cuts[1:])):
            return True
    return False


def reachable_points(x: np.ndarray, y: np.ndarray, lo: Sequence[float], hi: Sequence[float],
                     mode: str | None = None, tol: float = 0.0) -> np.ndarray:
    """Vectorized membership of the points ``(x[k], y[k])`` (broadcast together).

    Uses a candidate-angle argument instead of arc bookkeeping: a nonempty
    intersection of closed arcs with a mode region contains an arc endpoint, a
    mode break, or the midpoint of two consecutive such angles.  Every
    candidate is tested with a ``1e-12`` slack on ``l^2``; results agree with
    :func:`is_reachable` except within about 1e-12 of the boundary.  ``tol``
    widens the limits as in :func:`feasible_phi_arcs`.

    Examples
    --------
    >>> lo, hi = STANDARD
    >>> reachable_points(np.array([1.0, 1.0, 0.92857151]), np.array([1.2, 3.5, 1.3608971]), lo, hi).tolist()
    [True, False, True]
    """
    lo_a, hi_a = _check_limits(lo, hi, tol)
    _check_mode(mode)
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    xf, yf = x.reshape(-1), y.reshape(-1)
    out = np.empty(xf.shape, bool)
    for k in range(0, xf.size, _CHUNK):
        out[k:k + _CHUNK] = _candidates_ok(xf[k:k + _CHUNK], yf[k:k + _CHUNK], lo_a, hi_a, mode)
    return out.reshape(x.shape)


def _candidates_ok(x: np.ndarray, y: np.ndarray, lo: np.ndarray, hi: np.ndarray, mode: str | None) -> np.ndarray:
    _, beta, a, b = _leg_geometry(x, y, lo, hi)
    with np.errstate(invalid="ignore"):
        big, small = np.arccos(np.clip(a, -1.0, 1.0)), np.arccos(np.clip(b, -1.0, 1.0))
    phi0, asy = np.arctan2(y, x - 2.0)[:, None], np.arcsin(np.clip(y, -1.0, 1.0))[:, None]
    cands = [beta + big, beta - big, beta + small, beta - small, phi0, phi0 + math.pi, asy, math.pi - asy]
    c = np.sort(np.nan_to_num(np.concatenate(cands, axis=1)) % TWO_PI, axis=1)
    mids = 0.5 * (c + np.roll(c, -1, axis=1))
    mids[:, -1] += math.pi  # the wrap-around gap from the last angle to the first
    phi = np.concatenate([c, mids], axis=1)
    cs, sn = np.cos(phi), np.sin(phi)
    ok = np.ones(phi.shape, bool)
    for i in range(3):
        l2 = (x[:, None] - BASE[i, 0] + ATTACH[i] * cs) ** 2 + (y[:, None] - BASE[i, 1] + ATTACH[i] * sn) ** 2
        ok &= (l2 >= lo[i] ** 2 - _TOL) & (l2 <= hi[i] ** 2 + _TOL)
    if mode is not None:
        ay, cross = y[:, None] - sn, sn * (x[:, None] - 2.0) - y[:, None] * cs
        ok &= ((ay >= 0.0) if mode[:2] == "A+" else (ay < 0.0)) & ((cross < 0.0) if mode[2:] == "B-" else (cross >= 0.0))
    return ok.any(axis=1)


def reachable_grid(xs: np.ndarray, ys: np.ndarray, lo: Sequence[float], hi: Sequence[float],
                   mode: str | None = None) -> np.ndarray:
    """Membership on the grid ``xs`` x ``ys``: a bool array of shape ``(len(ys), len(xs))``.

    Examples
    --------
    >>> lo, hi = STANDARD
    >>> reachable_grid(np.array([0.0, 1.0]), np.array([1.2]), lo, hi, mode="A+B-").tolist()
    [[False, True]]
    """
    gx, gy = np.meshgrid(np.asarray(xs, float), np.asarray(ys, float))
    return reachable_points(gx, gy, lo, hi, mode)


def fixed_orientation_reachable(x: np.ndarray, y: np.ndarray, phi: float, lo: Sequence[float],
                                hi: Sequence[float]) -> np.ndarray:
    """Membership in the fixed-orientation workspace ``A[phi]``: every leg within its limits.

    Examples
    --------
    >>> lo, hi = STANDARD
    >>> fixed_orientation_reachable(np.array([1.0, 1.0]), np.array([1.2, 2.5]), 0.0, lo, hi).tolist()
    [True, False]
    """
    lo_a, hi_a = _check_limits(lo, hi)
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    ok = np.ones(x.shape, bool)
    for i in range(3):
        l2 = (x - BASE[i, 0] + ATTACH[i] * math.cos(phi)) ** 2 + (y - BASE[i, 1] + ATTACH[i] * math.sin(phi)) ** 2
        ok &= (l2 >= lo_a[i] ** 2) & (l2 <= hi_a[i] ** 2)
    return ok


def bounding_box(lo: Sequence[float], hi: Sequence[float]) -> tuple[float, float, float, float]:
    """``(xmin, xmax, ymin, ymax)`` containing the workspace: ``|P - base_i| <= hi_i + 1``.

    Examples
    --------
    >>> [round(t, 4) for t in bounding_box((1.0, 1.0, 1.0), (2.0, 2.0, 2.0))]
    [-1.0, 2.0, -3.0, 3.0]
    """
    _, hi_a = _check_limits(lo, hi)
    r = hi_a + 1.0
    return (float(np.max(BASE[:, 0] - r)), float(np.min(BASE[:, 0] + r)), -float(r.min()), float(r.min()))


def sample_area(lo: Sequence[float], hi: Sequence[float], mode: str | None = None, n: int = 400,
                reps: int = 8, seed: int = 0) -> tuple[float, float]:
    """Area of the workspace by randomly shifted grids, with a standard error.

    Each of ``reps`` replicates tests the centres of an ``n`` x ``n`` grid of cells
    covering :func:`bounding_box`, the whole grid shifted by one uniform random
    offset (seeded); the area is the mean over replicates and the standard
    error their standard deviation over ``sqrt(reps)``.

    Examples
    --------
    >>> lo, hi = STANDARD
    >>> area, se = sample_area(lo, hi, mode="A+B-", n=100, reps=4)
    >>> 0.5 < area < 1.0 and se < 0.01
    True
    """
    x0, x1, y0, y1 = bounding_box(lo, hi)
    hx, hy = (x1 - x0) / n, (y1 - y0) / n
    rng = np.random.default_rng(seed)
    areas = []
    for _ in range(reps):
        ox, oy = rng.uniform(0.0, 1.0, 2)
        xs = x0 + (np.arange(n) + ox) * hx
        ys = y0 + (np.arange(n) + oy) * hy
        areas.append(reachable_grid(xs, ys, lo, hi, mode).sum() * hx * hy)
    a = np.asarray(areas)
    se = float(a.std(ddof=1) / math.sqrt(reps)) if reps > 1 else float("nan")
    return float(a.mean()), se
