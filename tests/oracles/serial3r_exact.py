"""Exact membership test for the serial 3R arm's workspace (independent check).

Fix the working point ``u = (x, y)`` and the first joint angle ``t1``.  Joint 2
sits at ``J2 = L1 (cos t1, sin t1)``; in link 1's frame the point relative to it is
``p(t1) = R(-t1) u - (L1, 0)``, which the 2R sub-arm ``(L2, L3)`` reaches in closed
form: with ``d = |p|``, ``cos t3 = (d^2 - L2^2 - L3^2) / (2 L2 L3)``, ``t3 = +-acos``
(the two elbow branches) and ``t2 = atan2(p) - atan2(L3 sin t3, L2 + L3 cos t3)``,
wrapped to ``(-pi, pi]``.  The *margin* of a branch is its smallest slack::

    m(t1) = min(t2 - lo2, hi2 - t2, t3 - lo3, hi3 - t3, L2 + L3 - d, d - |L2 - L3|)

(the acos argument is clipped; the last two terms keep ``m`` continuous and
negative where ``p`` is out of reach).  ``u`` is reachable iff the max of ``m``
over ``t1`` in ``[lo1, hi1]`` and both branches is ``>= 0``.  The max is found by
a scan of ``t1`` on a grid (every grid value is a lower bound: a ``t1`` with
``m >= 0`` is a witness), then a vectorized golden-section search on the bracket
of each of the best grid local maxima per branch, to about 1e-15 in ``t1`` (a bounded
Brent search, e.g. scipy's, stops at ~1.5e-8 relative in ``t1``, too coarse at a kink).

This module uses numpy only and none of the tracer's code; it exists to verify it.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

__all__ = ["LINKS", "LO", "HI", "margin", "reachable", "configurations", "reachable_points", "sample_area",
           "outer_radius", "inner_radius", "arc_radius_hi", "t2_hi", "arc_radius_km", "t3_km"]

#: Link lengths and joint limits of thesis section 2.5 (eq. 2.13), restated here.
LINKS = (4.0, 2.0, 1.0)
LO = (-math.pi / 3.0,) * 3
HI = (math.pi / 3.0,) * 3
_GOLD = (math.sqrt(5.0) - 1.0) / 2.0
_GOLDEN_STEPS = 80  # bracket of two grid steps shrinks by 0.618**80 ~ 2e-17
_K = 3  # grid local maxima refined per branch
_CHUNK = 1 << 20  # grid evaluations per block
_BAND_STEPS = 8.0  # refinement band in t1 grid steps (grid maxima measured within 2.4 steps of it)


def _check(lo: Sequence[float], hi: Sequence[float], links: Sequence[float]) -> tuple[np.ndarray, ...]:
    lo_a, hi_a, l_a = (np.asarray(v, float).reshape(-1) for v in (lo, hi, links))
    if lo_a.shape != (3,) or hi_a.shape != (3,) or l_a.shape != (3,):
        raise ValueError(f"need three limits and three links; got {lo_a.size}, {hi_a.size}, {l_a.size}")
    if not (np.all(lo_a <= hi_a) and np.all(l_a > 0.0) and lo_a[1:].min() >= -math.pi and hi_a[1:].max() <= math.pi):
        raise ValueError(f"need lo <= hi (t2, t3 in [-pi, pi]), links > 0; got lo {lo_a} hi {hi_a} links {l_a}")
    return lo_a, hi_a, l_a


def _branch_margins(x, y, t1, lo, hi, links) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Margins, t2 and t3 of the two elbow branches (leading axis 2) at broadcast ``(x, y, t1)``."""
    l1, l2, l3 = links
    c1, s1 = np.cos(t1), np.sin(t1)
    px, py = x * c1 + y * s1 - l1, y * c1 - x * s1
    d2 = px * px + py * py
    d = np.sqrt(d2)
    cc = np.clip((d2 - l2 * l2 - l3 * l3) / (2.0 * l2 * l3), -1.0, 1.0)
    beta = np.arctan2(l3 * np.sqrt(1.0 - cc * cc), l2 + l3 * cc)
    ang = np.arctan2(py, px)
    t2 = math.pi - np.mod(math.pi - np.stack([ang - beta, ang + beta]), 2.0 * math.pi)
    t3 = np.stack([t3a := np.arccos(cc), -t3a])
    reach = np.minimum(l2 + l3 - d, d - abs(l2 - l3))
    m = np.minimum(np.minimum(t2 - lo[1], hi[1] - t2), np.minimum(t3 - lo[2], hi[2] - t3))
    return np.minimum(m, reach), t2, t3


def _refine(x, y, mm, grid, lo, hi, links) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Golden-section max around the ``_K`` best grid local maxima of each branch; (value, t1, branch)."""
    n = grid.size
    pad = np.full(mm.shape[:2] + (1,), -np.inf)
    lft, rgt = np.concatenate([pad, mm[..., :-1]], axis=-1), np.concatenate([mm[..., 1:], pad], axis=-1)
    lm = np.where((mm >= lft) & (mm >= rgt), mm, -np.inf)  # grid local maxima
    k = min(_K, n)
    idx = np.argpartition(-lm, k - 1, axis=-1)[..., :k]  # (2, q, k)
    a, b = grid[np.maximum(idx - 1, 0)], grid[np.minimum(idx + 1, n - 1)]
    br = np.broadcast_to(np.arange(2)[:, None, None], idx.shape)
    xs, ys = np.broadcast_to(x[None, :, None], idx.shape), np.broadcast_to(y[None, :, None], idx.shape)

    def f(t: np.ndarray) -> np.ndarray:
        m = _branch_margins(xs, ys, t, lo, hi, links)[0]
        return np.where(br == 0, m[0], m[1])

    c, e = b - _GOLD * (b - a), a + _GOLD * (b - a)
    fc, fe = f(c), f(e)
    best_v, best_t = np.take_along_axis(mm, idx, axis=-1), grid[idx]
    for t, v in ((c, fc), (e, fe)):
        best_v, best_t = np.where(v > best_v, v, best_v), np.where(v > best_v, t, best_t)
    for _ in range(_GOLDEN_STEPS):
        left = fc >= fe  # keep [a, e]; else [c, b]
        a, b = np.where(left, a, c), np.where(left, e, b)
        new = np.where(left, b - _GOLD * (b - a), a + _GOLD * (b - a))
        fn = f(new)
        c, e = np.where(left, new, e), np.where(left, c, new)
        fc, fe = np.where(left, fn, fe), np.where(left, fc, fn)
        best_v, best_t = np.where(fn > best_v, fn, best_v), np.where(fn > best_v, new, best_t)
    flat_v = best_v.transpose(1, 0, 2).reshape(x.size, -1)
    j = flat_v.argmax(axis=1)
    rows = np.arange(x.size)
    return flat_v[rows, j], best_t.transpose(1, 0, 2).reshape(x.size, -1)[rows, j], j // k


def configurations(xs, ys, lo: Sequence[float] = LO, hi: Sequence[float] = HI,
                   links: Sequence[float] = LINKS, n_t1: int = 4096,
                   band: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Margins and maximizing joint angles of points ``(xs, ys)``: arrays ``(N,)`` and ``(N, 3)``.

    Points whose grid margin is within ``band`` of 0 (default ``8`` grid steps of
    ``t1``; ``inf`` refines every point) are refined; the others keep the grid value.

    Examples
    --------
    >>> m, t = configurations([7.0, 0.0], [0.0, 0.0])
    >>> (m >= -1e-12).tolist(), bool(abs(t[0]).max() < 1e-6)
    ([True, False], True)
    """
    return _solve(np.asarray(xs, float).reshape(-1), np.asarray(ys, float).reshape(-1),
                  *_check(lo, hi, links), n_t1, band, None)


def _solve(x, y, lo_a, hi_a, l_a, n_t1, band, upper) -> tuple[np.ndarray, np.ndarray]:
    """Core of :func:`configurations`: refine points with grid margin in ``[-band, upper]``."""
    grid = np.linspace(lo_a[0], hi_a[0], max(int(n_t1), 2)) if hi_a[0] > lo_a[0] else lo_a[:1].copy()
    n = grid.size
    if band is None:
        band = _BAND_STEPS * (grid[1] - grid[0]) if n > 1 else 0.0
    upper = band if upper is None else upper
    out_m, t1, br = np.empty(x.size), np.empty(x.size), np.empty(x.size, int)
    step = max(1, _CHUNK // n)
    for s in range(0, x.size, step):
        sl = slice(s, s + step)
        mm = _branch_margins(x[sl, None], y[sl, None], grid, lo_a, hi_a, l_a)[0]  # (2, q, n)
        flat = mm.transpose(1, 0, 2).reshape(mm.shape[1], -1)
        j = flat.argmax(axis=1)
        out_m[sl], t1[sl], br[sl] = flat[np.arange(flat.shape[0]), j], grid[j % n], j // n
        sel = np.flatnonzero((out_m[sl] >= -band) & (out_m[sl] <= upper))
        if sel.size:
            v, t, b = _refine(x[sl][sel], y[sl][sel], mm[:, sel], grid, lo_a, hi_a, l_a)
            better = v > out_m[sl][sel]
            idx = s + sel[better]
            out_m[idx], t1[idx], br[idx] = v[better], t[better], b[better]
    _, t2, t3 = _branch_margins(x, y, t1, lo_a, hi_a, l_a)
    rows = np.arange(x.size)
    return out_m, np.column_stack([t1, t2[br, rows], t3[br, rows]])


def margin(x: float, y: float, lo: Sequence[float] = LO, hi: Sequence[float] = HI,
           links: Sequence[float] = LINKS, n_t1: int = 4096) -> float:
    """Max over ``t1`` and both elbow branches of the margin (always refined); ``>= 0`` iff reachable.

    Examples
    --------
    >>> abs(margin(0.0, math.sqrt(27.0))) < 1e-12  # corner A = u(pi/3, pi/3, pi/3)
    True
    >>> margin(0.0, 0.0) < 0.0
    True
    """
    return float(configurations([x], [y], lo, hi, links, n_t1, math.inf)[0][0])


def reachable(x: float, y: float, lo: Sequence[float] = LO, hi: Sequence[float] = HI,
              links: Sequence[float] = LINKS, n_t1: int = 4096, tol: float = 1e-12) -> bool:
    """Whether ``(x, y)`` is reachable: ``margin >= -tol`` (``tol`` absorbs rounding on the boundary).

    Examples
    --------
    >>> reachable(7.0, 0.0), reachable(7.001, 0.0), reachable(0.0, 0.0)
    (True, False, False)
    """
    return margin(x, y, lo, hi, links, n_t1) >= -tol


def _reach_window(x, y, lo, hi, links) -> np.ndarray:
    """False where no ``t1`` in ``[lo1, hi1]`` puts ``|p|`` in ``[d_lo, d_hi]`` (a sure miss).

    ``d`` decreases with ``|t3|``, so the t3 limits allow ``d_lo <= |p| <= d_hi``; and
    ``|p|^2 = r^2 + L1^2 - 2 r L1 cos(phi - t1)`` bounds ``|phi - t1|`` to ``[da, db]``.
    """
    l1, l2, l3 = links
    t3a, t3b = (0.0 if lo[2] <= 0.0 <= hi[2] else min(abs(lo[2]), abs(hi[2]))), max(abs(lo[2]), abs(hi[2]))
    d_hi, d_lo = (math.sqrt(l2 * l2 + l3 * l3 + 2.0 * l2 * l3 * math.cos(t)) for t in (t3a, t3b))
    r = np.maximum(np.hypot(x, y), 1e-300)
    k_hi, k_lo = ((r * r + l1 * l1 - d * d) / (2.0 * r * l1) for d in (d_lo, d_hi))
    ok = (k_hi >= -1.0 - 1e-9) & (k_lo <= 1.0 + 1e-9)
    da, db = np.arccos(np.clip(k_hi, -1.0, 1.0)), np.arccos(np.clip(k_lo, -1.0, 1.0))
    phi, eps, tau = np.arctan2(y, x), 1e-9, 2.0 * math.pi
    hit = np.zeros(x.shape, bool)
    for p, q in ((phi - db, phi - da), (phi + da, phi + db)):  # t1 intervals, shifted by 2 pi k
        hit |= np.floor((hi[0] - p + eps) / tau) >= np.ceil((lo[0] - q - eps) / tau)
    return ok & hit


def reachable_points(xs, ys, lo: Sequence[float] = LO, hi: Sequence[float] = HI,
                     links: Sequence[float] = LINKS, n_t1: int = 4096, tol: float = 1e-12,
                     band: float | None = None) -> np.ndarray:
    """Vectorized :func:`reachable`; bool array (only grid margins in ``[-band, -tol)`` are refined).

    Examples
    --------
    >>> reachable_points([7.0, 6.0, 0.0, 3.5], [0.0, 0.0, 5.0, 6.06]).tolist()
    [True, True, False, True]
    """
    lo_a, hi_a, l_a = _check(lo, hi, links)
    x, y = np.asarray(xs, float).reshape(-1), np.asarray(ys, float).reshape(-1)
    out = _reach_window(x, y, lo_a, hi_a, l_a)
    # a grid margin >= -tol is already a witness: refine only those in [-band, -tol)
    out[out] = _solve(x[out], y[out], lo_a, hi_a, l_a, n_t1, band, -tol)[0] >= -tol
    return out


def sample_area(lo: Sequence[float] = LO, hi: Sequence[float] = HI, links: Sequence[float] = LINKS,
                n: int = 250, reps: int = 12, seed: int = 0, n_t1: int = 128) -> tuple[float, float]:
    """Workspace area by shifted-grid sampling of the box ``|x|, |y| <= L1 + L2 + L3``.

    Each of ``reps`` replicates counts reachable points of an ``n x n`` grid shifted
    by a uniform random offset (seeded); returns the mean area and its standard
    error (spread of the replicates over ``sqrt(reps)``).  ``n_t1`` is the coarse
    ``t1`` grid of :func:`reachable_points` (points near the boundary are refined).
    The default (about 10 s) gives 31.4998 +- 0.0061; the closed form is
    ``37 pi / 6 + 7 sqrt 3 = 31.49751`` (Green's theorem on the boundary arcs).

    Examples
    --------
    >>> area, se = sample_area(n=120, reps=2, n_t1=128)
    >>> abs(area - 31.5) < 1.0 and se < 0.5
    True
    """
    r = float(np.sum(_check(lo, hi, links)[2]))
    h, rng, areas = 2.0 * r / n, np.random.default_rng(seed), []
    base = -r + h * np.arange(n)
    for _ in range(reps):
        ox, oy = rng.uniform(0.0, h, 2)
        gx, gy = np.meshgrid(base + ox, base + oy)
        keep = np.hypot(gx, gy) <= r  # nothing outside the disc of radius L1 + L2 + L3 is reachable
        areas.append(np.count_nonzero(reachable_points(gx[keep], gy[keep], lo, hi, links, n_t1)) * h * h)
    a = np.asarray(areas)
    return float(a.mean()), float(a.std(ddof=1) / math.sqrt(reps)) if reps > 1 else math.nan


def outer_radius() -> float:
    """Radius ``4 + 2 + 1`` of the far arc ``ce [- 0 0]`` (arm stretched).

    >>> outer_radius()
    7.0
    """
    return float(sum(LINKS))


def inner_radius() -> float:
    """Radius ``sqrt 27`` of the near arc AD: ``|(4, 0) + 2 e(pi/3) + e(2 pi/3)| = |(4.5, 1.5 sqrt3)|``.

    >>> round(inner_radius(), 4)
    5.1962
    """
    return math.sqrt(27.0)


def t2_hi() -> float:
    """``t2 = -atan(sqrt3 / 5)`` on the arc ``hi`` (``t3 = pi/3``): the sub-arm along link 1.

    With ``t3 = pi/3`` the sub-arm ``2 e(t2) + e(t2 + pi/3)`` has length ``sqrt 7`` and
    direction ``t2 + atan(sqrt3 / 5)``; ``|u|`` is largest when that direction is 0.

    >>> round(t2_hi(), 4)
    -0.3335
    """
    return -math.atan(math.sqrt(3.0) / 5.0)


def arc_radius_hi() -> float:
    """Radius ``4 + sqrt 7`` of the interior arc ``hi`` (see :func:`t2_hi`).

    >>> round(arc_radius_hi(), 5)
    6.64575
    """
    return 4.0 + math.sqrt(7.0)


def t3_km() -> float:
    """``t3 = atan(sqrt3 / 5) - pi/3`` on the arc ``km [- 1 -0.714]`` (``t2 = pi/3``).

    Joint 3 is then at ``(4, 0) + 2 e(pi/3) = (5, sqrt3)``, ``2 sqrt 7`` from joint 1;
    ``|u|`` is largest when link 3 (absolute angle ``pi/3 + t3``) points along it.

    >>> round(t3_km(), 8)
    -0.71372438
    """
    return math.atan(math.sqrt(3.0) / 5.0) - math.pi / 3.0


def arc_radius_km() -> float:
    """Radius ``1 + 2 sqrt 7`` of the interior arc ``klmn`` (see :func:`t3_km`).

    >>> round(arc_radius_km(), 8)
    6.29150262
    """
    return 1.0 + 2.0 * math.sqrt(7.0)
