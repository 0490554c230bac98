"""Exact membership of a general 3-RPR's free-orientation workspace, in one assembly mode or in all.

At a fixed working point ``P`` leg ``i`` has ``l_i(phi)^2 = c_i + A_i cos phi + B_i sin phi`` with
``d_i = P - b_i``, ``c_i = |d_i|^2 + |p_i|^2``, ``A_i = 2 d_i . p_i`` and ``B_i = 2 d_i x p_i``
(``x`` the planar cross product), so each stroke ``lo_i <= l_i <= hi_i`` holds on at most two arcs
of ``phi`` whose ends are closed-form (``acos``).  The assembly mode is the sign of
``det [q_i, q_i . (R'(phi) p_i)]`` (rows ``i``, ``q_i = P + R(phi) p_i - b_i``: the leg Jacobian with each
row scaled by the positive ``l_i``); its zeros in ``phi`` are found on a grid of 720 and bisected to
1e-13.  ``P`` is a member when some sub-interval between consecutive break points has its midpoint
inside every stroke (and in the mode).  Only numpy; never the tracer.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["members", "mode_sign", "det_rows"]

TWO_PI = 2.0 * math.pi


def det_rows(base, platform, x, y, phi):
    """``det`` of the row-scaled leg Jacobian at poses ``(x, y, phi)`` (broadcast arrays)."""
    b = np.asarray(base, float)
    p = np.asarray(platform, float)
    c, s = np.cos(phi), np.sin(phi)
    rows = []
    for i in range(3):
        qx = x + c * p[i, 0] - s * p[i, 1] - b[i, 0]
        qy = y + s * p[i, 0] + c * p[i, 1] - b[i, 1]
        dpx, dpy = -s * p[i, 0] - c * p[i, 1], c * p[i, 0] - s * p[i, 1]  # R'(phi) p_i
        rows.append((qx, qy, qx * dpx + qy * dpy))
    (a1, a2, a3), (b1, b2, b3), (c1, c2, c3) = rows
    return a1 * (b2 * c3 - b3 * c2) - a2 * (b1 * c3 - b3 * c1) + a3 * (b1 * c2 - b2 * c1)


def mode_sign(base, platform, pose) -> float:
    """The sign of :func:`det_rows` at a pose ``(x, y, phi)`` (the home mode)."""
    return float(np.sign(det_rows(base, platform, *pose)))


def members(base, platform, lo, hi, x, y, sign: float | None = None, n_grid: int = 720) -> np.ndarray:
    """Whether each ``(x, y)`` is reached at some orientation (in the mode of ``sign``, or any with None)."""
    b = np.asarray(base, float)
    p = np.asarray(platform, float)
    x = np.atleast_1d(np.asarray(x, float)).ravel()
    y = np.atleast_1d(np.asarray(y, float)).ravel()
    out = np.zeros(x.size, bool)
    for k in range(0, x.size, 1024):
        out[k:k + 1024] = _members(b, p, lo, hi, x[k:k + 1024], y[k:k + 1024], sign, n_grid)
    return out


def _members(b, p, lo, hi, x, y, sign, n_grid):
    n = x.size
    breaks = [np.zeros((n, 1)), np.full((n, 1), TWO_PI)]
    coef = []
    for i in range(3):
        dx, dy = x - b[i, 0], y - b[i, 1]
        c0 = dx * dx + dy * dy + p[i] @ p[i]
        a = 2.0 * (dx * p[i, 0] + dy * p[i, 1])
        bb = 2.0 * (dy * p[i, 0] - dx * p[i, 1])
        rho = np.hypot(a, bb)
        alpha = np.arctan2(bb, a)
        coef.append((c0, a, bb))
        for bound in (lo[i], hi[i]):
            with np.errstate(divide="ignore", invalid="ignore"):
                m = (bound * bound - c0) / rho
            q = np.arccos(np.clip(m, -1.0, 1.0))
            ok = np.abs(m) <= 1.0
            for t in (alpha + q, alpha - q):
                breaks.append(np.where(ok, t % TWO_PI, 0.0)[:, None])
    if sign is not None:
        grid = np.linspace(0.0, TWO_PI, n_grid + 1)
        d = det_rows(b, p, x[:, None], y[:, None], grid[None, :])
        ii, kk = np.nonzero(np.sign(d[:, 1:]) != np.sign(d[:, :-1]))
        lo_t, hi_t = grid[kk], grid[kk + 1]
        s_lo = np.sign(d[ii, kk])
        for _ in range(45):
            mid = 0.5 * (lo_t + hi_t)
            same = np.sign(det_rows(b, p, x[ii], y[ii], mid)) == s_lo
            lo_t = np.where(same, mid, lo_t)
            hi_t = np.where(same, hi_t, mid)
        roots = np.zeros((n, max(1, int(np.bincount(ii, minlength=n).max()) if ii.size else 1)))
        if ii.size:
            order = np.argsort(ii, kind="stable")
            ii_s = ii[order]
            first = np.searchsorted(ii_s, np.arange(n))
            slot = np.arange(ii_s.size) - first[ii_s]
            roots[ii_s, slot] = (0.5 * (lo_t + hi_t))[order]
        breaks.append(roots)
    t = np.sort(np.hstack(breaks), axis=1)
    mids = 0.5 * (t[:, 1:] + t[:, :-1])
    keep = (t[:, 1:] - t[:, :-1]) > 1e-13
    ok = keep.copy()
    c, s = np.cos(mids), np.sin(mids)
    for i, (c0, a, bb) in enumerate(coef):
        l2 = c0[:, None] + a[:, None] * c + bb[:, None] * s
        ok &= (l2 >= lo[i] * lo[i]) & (l2 <= hi[i] * hi[i])
    if sign is not None:
        ok &= np.sign(det_rows(b, p, x[:, None], y[:, None], mids)) == sign
    return ok.any(axis=1)
