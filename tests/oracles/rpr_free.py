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


#: General 3-RPR geometries (base, platform, strokes) mapped at free orientation in the home mode.
#: All but 'kite' and 'wide' have a leg whose platform joint is the platform frame's origin (its length does not
#: depend on the orientation).  References: ``data/rpr_free.json`` (``python -m oracles.rpr_free`` from
#: ``tests/`` recomputes them: tens of minutes).
GEOMETRIES = {
    "kite": dict(base=[[0, 0], [10, 0], [5, 12]], platform=[[-1, 0], [1, 0], [0, 1.5]], lo=[6, 6, 4], hi=[10, 10, 8]),
    "skew": dict(base=[[0, 0], [9, -1], [4, 10]], platform=[[0, 0], [3, 0], [1.5, 2]], lo=[5, 4, 3], hi=[9, 8, 6]),
    "tri": dict(base=[[0, 0], [10, 0], [3, 8]], platform=[[0, 0], [4, 0], [1, 3]], lo=[4, 4, 4], hi=[9, 9, 9]),
    "wide": dict(base=[[0, 0], [12, 0], [6, 10]], platform=[[-2, 0], [2, 0], [0, 2]], lo=[3, 3, 3], hi=[8, 8, 8]),
    "offset": dict(base=[[0, 0], [9, 1], [2, 9]], platform=[[0, 0], [2.5, 0.5], [0.5, 2]], lo=[4, 4, 3], hi=[8, 8, 7]),
}


def box_of(g: dict) -> tuple[float, float, float, float]:
    """A box holding every working point of a geometry (the bases widened by the longest stroke and platform)."""
    b = np.asarray(g["base"], float)
    r = max(g["hi"]) + 1.5 * float(np.abs(np.asarray(g["platform"], float)).max())
    return (b[:, 0].min() - r, b[:, 0].max() + r, b[:, 1].min() - r, b[:, 1].max() + r)


def main() -> None:  # pragma: no cover - run by hand
    import json
    from pathlib import Path

    from oracles.column_area import column_area

    from tracer.mechanisms.planar_parallel import PlanarParallel  # only for the home pose's mode

    out = {}
    for name, g in GEOMETRIES.items():
        u, w = PlanarParallel(**g).home()
        sg = mode_sign(g["base"], g["platform"], (u[0], u[1], w[0]))
        area = column_area(lambda x, y: members(g["base"], g["platform"], g["lo"], g["hi"], x, y, sg), box_of(g))
        out[name] = {"home_sign": sg, "area": area}
        print(name, area, flush=True)
    (Path(__file__).with_name("data") / "rpr_free.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":  # pragma: no cover
    main()
