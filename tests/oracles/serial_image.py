"""Independent references for planar serial arms: exact membership of the image of the joint box.

A planar 2R or 3R arm reaches ``P`` when some joint angles within their limits
put its end there.  Membership is decided without any tracing:

* **2R** (``serial2r_member``): ``|P|^2 = L1^2 + L2^2 + 2 L1 L2 cos t2`` gives
  ``t2 = +-acos(c)``; each branch inside ``[lo2, hi2]`` fixes
  ``t1 = arg P - atan2(L2 sin t2, L1 + L2 cos t2)``, which must lie in
  ``[lo1, hi1]`` (modulo a full turn).  Exact, vectorized.
* **3R** (``serial3r_member``): for a fixed ``t3`` the last two links are one
  rigid link of length ``rho(t3) = |L2 + L3 e^{i t3}|`` turned by
  ``alpha(t3)``, so ``P`` is reached with that ``t3`` when the 2R test
  passes with ``t2 + alpha`` in ``[lo2 + alpha, hi2 + alpha]``.  The violation
  of the two limits (in radians, 0 when held) is a continuous function of
  ``t3``; ``P`` is in the image when its minimum over ``[lo3, hi3]`` is 0.  The
  minimum is found on a grid of ``t3`` (the limits included) and refined by
  golden-section search around every grid minimum, to ``1e-12`` rad.

Closed forms:

* ``serial2r_area``: at radius ``rho`` the joint ``t2`` takes at most two
  values, each giving an arc of angles of length ``hi1 - lo1``; the area is
  ``\\int rho |union of the arcs| d rho`` (scipy ``quad``, split at the radii
  where the arcs' union changes form).
* ``annulus_area``: an arm whose first joint turns fully reaches an annulus
  ``pi (r_max^2 - r_min^2)``; the radii are the extremes of the reach of the
  other joints over their box (minimized on a grid and refined by bounded
  scalar search; the reach's extremes on a box lie on its corners, edges or
  interior critical points, all of which the grid-plus-refinement visits).

Only numpy and scipy; never the tracer.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

__all__ = ["angle_violation", "serial2r_member", "serial3r_member", "serial2r_area", "annulus_radii",
           "annulus_area", "serial_box", "HOLE_ARMS", "FULL_TURN_ARMS"]

TWO_PI = 2.0 * math.pi


def angle_violation(a: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Distance (radians) from the angle ``a`` to the interval ``[lo, hi]`` modulo a full turn (0 inside)."""
    a = np.asarray(a, float)
    if hi - lo >= TWO_PI:
        return np.zeros_like(a)
    mid = 0.5 * (lo + hi)
    d = np.abs((a - mid + math.pi) % TWO_PI - math.pi)  # distance of a from mid, in [0, pi]
    return np.maximum(d - 0.5 * (hi - lo), 0.0)


def _two_link_violation(px, py, l1, rho, alpha, lo1, hi1, lo2, hi2):
    """Least limit violation over the two elbow branches of a 2-link arm ``l1``, ``rho`` (second joint offset ``alpha``)."""
    r2 = px * px + py * py
    c = (r2 - l1 * l1 - rho * rho) / (2.0 * l1 * rho)
    reach = np.maximum(np.abs(c) - 1.0, 0.0)  # > 0: the radius is out of the two links' reach
    q = np.arccos(np.clip(c, -1.0, 1.0))  # the relative angle of the rigid second link
    out = np.full(np.broadcast(px, py, q).shape, np.inf)
    for s in (1.0, -1.0):
        beta = s * q  # angle of link 2 (rigid) relative to link 1
        t2 = beta - alpha
        t1 = np.arctan2(py, px) - np.arctan2(rho * np.sin(beta), l1 + rho * np.cos(beta))
        v = np.maximum(angle_violation(t2, lo2, hi2), angle_violation(t1, lo1, hi1))
        out = np.minimum(out, v)
    return out + 10.0 * reach


def serial2r_member(links: Sequence[float], lo: Sequence[float], hi: Sequence[float], x, y,
                    tol: float = 1e-13) -> np.ndarray:
    """Whether ``(x, y)`` is reached by a 2R arm (exact; arrays of points)."""
    l1, l2 = map(float, links)
    x, y = np.asarray(x, float), np.asarray(y, float)
    return _two_link_violation(x, y, l1, l2, 0.0, lo[0], hi[0], lo[1], hi[1]) <= tol


def _violation3(l1, l2, l3, lo, hi, x, y, t3):
    b = l2 + l3 * np.cos(t3)
    s = l3 * np.sin(t3)
    rho = np.hypot(b, s)
    alpha = np.arctan2(s, b)
    return _two_link_violation(x, y, l1, rho, alpha, lo[0], hi[0], lo[1], hi[1]) + 10.0 * angle_violation(t3, lo[2], hi[2])


def serial3r_member(links: Sequence[float], lo: Sequence[float], hi: Sequence[float], x, y,
                    n_grid: int = 241, tol: float = 1e-12, refine_below: float = 0.5) -> np.ndarray:
    """Whether ``(x, y)`` is reached by a 3R arm (arrays of points; see the module docstring).

    Grid minima whose violation exceeds ``refine_below`` (radians; ten times
    a grid step's change of the angles for the arms tested) are not refined.

    >>> bool(serial3r_member([2, 1, 0.5], [-3, -2.5, -2.5], [3, 2.5, 2.5], 3.5, 0.0))
    True
    >>> bool(serial3r_member([2, 1, 0.5], [-3, -2.5, -2.5], [3, 2.5, 2.5], 0.1, 0.0))
    False
    """
    shape = np.shape(x)
    x, y = np.atleast_1d(np.asarray(x, float)).ravel(), np.atleast_1d(np.asarray(y, float)).ravel()
    out = np.concatenate([_member3(links, lo, hi, x[k:k + 2048], y[k:k + 2048], n_grid, tol, refine_below)
                          for k in range(0, x.size, 2048)] or [np.zeros(0, bool)])
    return out.reshape(shape)


def _member3(links, lo, hi, x, y, n_grid, tol, refine_below):
    l1, l2, l3 = map(float, links)
    lo, hi = [float(v) for v in lo], [float(v) for v in hi]
    t = np.linspace(lo[2], hi[2], n_grid)
    v = _violation3(l1, l2, l3, lo, hi, x[:, None], y[:, None], t[None, :])
    inside = np.any(v <= tol, axis=1)
    # refine around every local minimum of the grid (golden section in [t_{k-1}, t_{k+1}])
    vv = np.pad(v, ((0, 0), (1, 1)), constant_values=np.inf)
    local = (vv[:, 1:-1] <= vv[:, :-2]) & (vv[:, 1:-1] <= vv[:, 2:]) & np.isfinite(v)
    ii, kk = np.nonzero(local & ~inside[:, None] & (v < refine_below))
    if ii.size:
        step = t[1] - t[0]
        a = np.maximum(t[kk] - step, lo[2])
        b = np.minimum(t[kk] + step, hi[2])
        xi, yi = x[ii], y[ii]
        g = (math.sqrt(5.0) - 1.0) / 2.0
        best = np.full(a.shape, np.inf)
        for _ in range(60):  # golden-section search (both inner points evaluated each round)
            c1, c2 = b - g * (b - a), a + g * (b - a)
            f1 = _violation3(l1, l2, l3, lo, hi, xi, yi, c1)
            f2 = _violation3(l1, l2, l3, lo, hi, xi, yi, c2)
            best = np.minimum(best, np.minimum(f1, f2))
            left = f1 <= f2
            b = np.where(left, c2, b)
            a = np.where(left, a, c1)
        hit = np.zeros(x.size, bool)
        np.logical_or.at(hit, ii, best <= tol)
        inside = inside | hit
    return inside



def serial2r_area(links: Sequence[float], lo: Sequence[float], hi: Sequence[float]) -> float:
    """Area of a 2R arm's image with ``hi1 - lo1 <= 2 pi`` and ``[lo2, hi2]`` within ``[-pi, pi]`` (closed form + quad).

    At radius ``rho`` the elbow angle is ``t2 = +-acos(c(rho))``; every branch in
    ``[lo2, hi2]`` gives the arc ``[lo1 + gamma, hi1 + gamma]`` of polar angles,
    ``gamma = atan2(L2 sin t2, L1 + L2 cos t2)``.

    >>> round(serial2r_area([2, 1], [-math.pi, 0.5], [math.pi, 2.5]), 10) == round(math.pi * (5 + 4 * math.cos(0.5) - 5 - 4 * math.cos(2.5)), 10)
    True
    """
    l1, l2 = map(float, links)
    width = float(hi[0] - lo[0])
    if width > TWO_PI:
        width = TWO_PI

    def radius(t2: float) -> float:
        return math.sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * math.cos(t2))

    def gamma(t2: float) -> float:
        return math.atan2(l2 * math.sin(t2), l1 + l2 * math.cos(t2))

    def arcs_length(rho: float) -> float:
        c = (rho * rho - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
        q = math.acos(min(1.0, max(-1.0, c)))
        gs = sorted({round(gamma(s * q), 15) for s in (1.0, -1.0) if lo[1] - 1e-15 <= s * q <= hi[1] + 1e-15})
        if not gs:
            return 0.0
        if len(gs) == 1 or width >= TWO_PI:
            return width
        d = abs(gs[1] - gs[0]) % TWO_PI
        d = min(d, TWO_PI - d)
        overlap = max(0.0, width - d) + max(0.0, width - (TWO_PI - d))
        return min(TWO_PI, 2.0 * width - overlap)

    # radii where the form of the union changes: the ends of the t2 range, t2 = 0, and where arcs start to overlap
    t2s = [float(lo[1]), float(hi[1])] + ([0.0] if lo[1] < 0.0 < hi[1] else [])
    q_grid = np.linspace(0.0, math.pi, 20001)
    breaks = {radius(t) for t in t2s}
    for target in (width, TWO_PI - width):
        f = np.array([2.0 * abs(gamma(q)) - target for q in q_grid])
        for k in np.nonzero(np.sign(f[1:]) != np.sign(f[:-1]))[0]:
            from scipy.optimize import brentq
            qk = brentq(lambda q: 2.0 * abs(gamma(q)) - target, q_grid[k], q_grid[k + 1], xtol=1e-15)
            breaks.add(radius(qk))
    r_lo = min(radius(t) for t in np.linspace(lo[1], hi[1], 20001))
    r_hi = max(radius(t) for t in np.linspace(lo[1], hi[1], 20001))
    pts = sorted(b for b in breaks | {r_lo, r_hi} if r_lo - 1e-15 <= b <= r_hi + 1e-15)
    total = 0.0
    for a, b in zip(pts, pts[1:]):
        if b > a:
            total += quad(lambda rho: rho * arcs_length(rho), a, b, epsabs=1e-14, epsrel=1e-13, limit=200)[0]
    return total


def annulus_radii(links: Sequence[float], lo: Sequence[float], hi: Sequence[float], n_grid: int = 401) -> tuple[float, float]:
    """Least and largest reach of an arm over the box of joints 2..n (joint 1 does not change the reach).

    The reach ``|L1 + L2 e^{i t2} + ...|`` is minimized and maximized on a grid
    of the box and refined by Nelder-Mead-free coordinate golden sections
    (bounded scalar searches, one joint at a time, repeated).
    """
    links = np.asarray(links, float)
    lo_b, hi_b = np.asarray(lo[1:], float), np.asarray(hi[1:], float)

    def reach(t: np.ndarray) -> np.ndarray:
        phi = np.cumsum(np.concatenate([np.zeros((t.shape[0], 1)), t], axis=1), axis=1)
        return np.hypot(np.cos(phi) @ links, np.sin(phi) @ links)

    axes = [np.linspace(a, b, n_grid if len(lo_b) == 1 else max(int(n_grid ** (2 / len(lo_b))), 9)) for a, b in zip(lo_b, hi_b)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(lo_b))
    vals = reach(grid)
    out = []
    for sign in (1.0, -1.0):
        t = grid[int(np.argmin(sign * vals))].copy()
        for _ in range(50):
            for j in range(t.size):
                def f(s, j=j):
                    tt = t.copy()
                    tt[j] = s
                    return float(sign * reach(tt[None])[0])
                res = minimize_scalar(f, bounds=(lo_b[j], hi_b[j]), method="bounded", options={"xatol": 1e-13})
                if res.fun < f(t[j]):
                    t[j] = res.x
        out.append(float(reach(t[None])[0]))
    return out[0], out[1]


def annulus_area(links: Sequence[float], lo: Sequence[float], hi: Sequence[float]) -> float:
    """``pi (r_max^2 - r_min^2)``: the image of an arm whose first joint turns fully (``hi1 - lo1 >= 2 pi``)."""
    r_min, r_max = annulus_radii(links, lo, hi)
    return math.pi * (r_max * r_max - r_min * r_min)


def serial_box(links: Sequence[float]) -> tuple[float, float, float, float]:
    """A box ``(x0, x1, y0, y1)`` holding every point an arm reaches."""
    r = float(np.sum(links)) * 1.01
    return (-r, r, -r, r)


#: Serial arms with a hole around the base, as ``(links, lo, hi)`` (radians); their reference areas are in
#: ``data/serial_holes.json`` (``python -m oracles.serial_image`` from ``tests/`` recomputes them: minutes).
HOLE_ARMS = {
    "issue-3r": ([2.0, 1.0, 0.5], [-3.0, -2.5, -2.5], [3.0, 2.5, 2.5]),
    "wide-3r": ([3.0, 2.0, 1.5], [-2.8, -2.2, -2.0], [2.8, 2.2, 2.0]),
}

#: Serial arms with a joint that turns fully; their column-integrated areas are in the same file (for a first
#: joint that turns fully the image is an annulus about the base: ``annulus_area`` is a second reference).
FULL_TURN_ARMS = {
    "full-turn-3r": ([2.0, 1.0, 0.5], [-math.pi, -2.5, -2.5], [math.pi, 2.5, 2.5]),
    "middle-turn-3r": ([2.0, 1.0, 0.5], [-1.0, -math.pi, -1.0], [1.0, math.pi, 1.0]),
}


def main() -> None:  # pragma: no cover - run by hand
    import json
    from pathlib import Path

    from oracles.column_area import column_area

    out = {}
    for name, (links, lo, hi) in (HOLE_ARMS | FULL_TURN_ARMS).items():
        area = column_area(lambda x, y: serial3r_member(links, lo, hi, x, y), serial_box(links))
        out[name] = {"links": links, "lo": lo, "hi": hi, "area": area}
        print(name, area, flush=True)
    path = Path(__file__).with_name("data") / "serial_holes.json"
    path.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":  # pragma: no cover
    main()
