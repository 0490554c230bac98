"""Exact fixed-orientation workspace of the 6-3 Stewart platform (Gosselin's method).

Independent of the tracer: only the geometry of :class:`Stewart63` (its
``base`` and ``platform`` joints) and :func:`rotation` are used.

For a fixed orientation ``w`` leg ``i`` has length ``|P - c_i|`` with the
*shell centre* ``c_i = B_i - R(w) p_k(i)``, so the constraint
``lo_i <= l_i <= hi_i`` is a spherical shell around ``c_i`` and a horizontal
slice ``z = const`` of the workspace is the intersection of six annuli in the
xy plane.

Slice areas are computed **exactly** with circular-arc geometry (no polygons):
the boundary of the intersection consists of arcs of the annuli's circles.
Every circle is cut at its intersections with all other circles, an arc piece
is kept when its midpoint lies in every other annulus, and the area is the sum
over kept arcs of the Green's-theorem integral ``1/2 \\oint (x dy - y dx)``,
which is closed form for a circular arc (outer circles counter-clockwise,
inner circles clockwise).  The only errors are floating-point rounding
(relative ~1e-13 per slice for generic z; near an exact tangency of two
circles the intersection angles lose a few digits, still far below 1e-6).

The volume integrates the slice area with ``scipy.integrate.quad`` on the
subintervals between the heights where the slice topology can change: tops
and bottoms of the shells, tops and bottoms of the circles in which two shells
meet (tangencies of two slice circles) and the points where three shells meet
(vertices entering or leaving a slice), keeping only those that are in the
workspace.  Inside a subinterval the area is analytic, so ``quad`` converges
fast and its endpoint extrapolation handles the square-root behaviour at
tangencies.

Extremes (``z_extent``, and :func:`extent` for any direction) are exact too:
the minimizer of a linear function over the intersection of shells is a point
where one, two or three shell spheres are active, i.e. a sphere's pole, an
extreme point of the circle in which two spheres meet, or a point where three
spheres meet.  All such candidates are enumerated and the feasible one with
the smallest value is taken (optionally cross-checked by bisection on the
slice area, :func:`z_extent_bisect`).
"""

from __future__ import annotations

import itertools
import math
from typing import Sequence

import numpy as np

from tracer.mechanisms.stewart63 import Stewart63, rotation

__all__ = [
    "shell_centres", "leg_lengths", "is_inside", "slice_area", "slice_annuli", "volume",
    "extent", "z_extent", "z_extent_bisect", "critical_points", "topology_heights",
]

_PLATFORM_OF_LEG = np.array([0, 0, 1, 1, 2, 2])


def _limits(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    lo_a = np.broadcast_to(np.asarray(lo, float), (6,)).copy()
    hi_a = np.broadcast_to(np.asarray(hi, float), (6,)).copy()
    return lo_a, hi_a


def shell_centres(mech: Stewart63, w: Sequence[float]) -> np.ndarray:
    """Centres ``c_i = B_i - R(w) p_k(i)`` of the six leg shells, shape (6, 3)."""
    rot = rotation(np.asarray(w, float))
    return np.asarray(mech.base, float) - np.asarray(mech.platform, float)[_PLATFORM_OF_LEG] @ rot.T


def leg_lengths(mech: Stewart63, w: Sequence[float], point) -> np.ndarray:
    """Exact leg lengths ``|P - c_i|``; ``point`` (3,) or (n, 3) gives (6,) or (n, 6)."""
    c = shell_centres(mech, w)
    p = np.asarray(point, float)
    return np.linalg.norm(p[..., None, :] - c, axis=-1)


def is_inside(mech: Stewart63, w: Sequence[float], point, lo=8.0, hi=15.0, tol: float = 0.0):
    """Membership ``lo_i - tol <= l_i <= hi_i + tol`` for all legs (bool, or bool array for (n, 3))."""
    lo_a, hi_a = _limits(lo, hi)
    legs = leg_lengths(mech, w, point)
    return np.all((legs >= lo_a - tol) & (legs <= hi_a + tol), axis=-1)


# ---------------------------------------------------------------------------------------------
# slices
# ---------------------------------------------------------------------------------------------

def slice_annuli(c: np.ndarray, z: float, lo: np.ndarray, hi: np.ndarray):
    """Squared inner and outer radii of the six annuli at height z (None if the slice is empty).

    The inner radius squared is clipped at 0 (no hole when the inner sphere misses the plane).
    """
    dz2 = (z - c[:, 2]) ** 2
    out2 = hi * hi - dz2
    if np.any(out2 <= 0.0):
        return None
    in2 = np.maximum(lo * lo - dz2, 0.0)
    return in2, out2


def _slice_circles(c, z, lo, hi):
    ann = slice_annuli(c, z, lo, hi)
    if ann is None:
        return None
    in2, out2 = ann
    xy = c[:, :2]
    cen, rad, sgn, leg = [], [], [], []
    for i in range(6):
        cen.append(xy[i]); rad.append(math.sqrt(out2[i])); sgn.append(1.0); leg.append(i)
        if in2[i] > 0.0:
            cen.append(xy[i]); rad.append(math.sqrt(in2[i])); sgn.append(-1.0); leg.append(i)
    return (np.array(cen), np.array(rad), np.array(sgn), np.array(leg), xy, in2, out2)


def slice_area(mech: Stewart63, w: Sequence[float], z: float, lo=8.0, hi=15.0, *,
               centres: np.ndarray | None = None, return_arcs: bool = False):
    """Exact area of the slice ``z = const`` (intersection of six annuli), by arc geometry.

    Parameters
    ----------
    centres : ndarray, optional
        Precomputed :func:`shell_centres` (speeds up repeated calls).
    return_arcs : bool
        Also return the boundary arcs ``(leg, sign, centre_xy, radius, t1, t2)``
        (``sign`` +1 outer circle, -1 inner circle; angles counter-clockwise from t1 to t2).
    """
    c = shell_centres(mech, w) if centres is None else centres
    lo_a, hi_a = _limits(lo, hi)
    circ = _slice_circles(c, float(z), lo_a, hi_a)
    if circ is None:
        return (0.0, []) if return_arcs else 0.0
    cen, rad, sgn, leg, xy, in2, out2 = circ
    # shift the origin to reduce cancellation in the Green integrals
    origin = xy.mean(axis=0)
    cen = cen - origin
    xy = xy - origin
    m = len(rad)
    total = 0.0
    arcs = []
    for j in range(m):
        cj, rj = cen[j], rad[j]
        others = np.nonzero(leg != leg[j])[0]
        dvec = cen[others] - cj
        d = np.hypot(dvec[:, 0], dvec[:, 1])
        rk = rad[others]
        hit = (d < rj + rk) & (d > np.abs(rj - rk)) & (d > 0.0)
        angles = []
        if np.any(hit):
            dh, rh, dv = d[hit], rk[hit], dvec[hit]
            phi = np.arctan2(dv[:, 1], dv[:, 0])
            num = dh * dh + rj * rj - rh * rh
            prod = ((rj + rh) ** 2 - dh * dh) * (dh * dh - (rj - rh) ** 2)
            alpha = np.arctan2(np.sqrt(np.maximum(prod, 0.0)), num)
            angles = np.concatenate([phi - alpha, phi + alpha]) % (2.0 * math.pi)
            angles = np.sort(angles)
        mask_legs = np.array([k for k in range(6) if k != leg[j]])
        cx, cy = xy[mask_legs, 0], xy[mask_legs, 1]
        lo2, hi2 = in2[mask_legs], out2[mask_legs]

        def inside(t: np.ndarray) -> np.ndarray:
            px = cj[0] + rj * np.cos(t)
            py = cj[1] + rj * np.sin(t)
            d2 = (px[:, None] - cx) ** 2 + (py[:, None] - cy) ** 2
            return np.all((d2 >= lo2) & (d2 <= hi2), axis=1)

        if len(angles) == 0:
            if inside(np.array([0.0]))[0]:
                t1s, t2s = np.array([0.0]), np.array([2.0 * math.pi])
            else:
                continue
        else:
            t1s = angles
            t2s = np.concatenate([angles[1:], [angles[0] + 2.0 * math.pi]])
            keep = inside(0.5 * (t1s + t2s)) & (t2s - t1s > 0.0)
            t1s, t2s = t1s[keep], t2s[keep]
            if len(t1s) == 0:
                continue
        # Green: 1/2 int (x dy - y dx) over x = a + r cos t, y = b + r sin t, t1 -> t2
        a, b = cj
        contrib = 0.5 * (rj * rj * (t2s - t1s) + a * rj * (np.sin(t2s) - np.sin(t1s))
                         - b * rj * (np.cos(t2s) - np.cos(t1s)))
        total += sgn[j] * float(np.sum(contrib))
        if return_arcs:
            for t1, t2 in zip(t1s, t2s):
                arcs.append((int(leg[j]), float(sgn[j]), cj + origin, float(rj), float(t1), float(t2)))
    total = max(total, 0.0)
    return (total, arcs) if return_arcs else total


# ---------------------------------------------------------------------------------------------
# critical points: 1, 2 or 3 active shell spheres
# ---------------------------------------------------------------------------------------------

def _spheres(c, lo, hi):
    """The 12 spheres: (centre, radius, leg, side) with side 0 = lower limit, 1 = upper."""
    return [(c[i], float(r), i, s) for i in range(6) for s, r in ((0, lo[i]), (1, hi[i]))]


def _triple_points(s1, s2, s3) -> list[np.ndarray]:
    (c1, r1, *_), (c2, r2, *_), (c3, r3, *_) = s1, s2, s3
    # |P-ci|^2 = ri^2, differences: 2 (cj - c1).P = rj' ...
    a = 2.0 * np.array([c2 - c1, c3 - c1])
    rhs = np.array([r1 * r1 - r2 * r2 + c2 @ c2 - c1 @ c1, r1 * r1 - r3 * r3 + c3 @ c3 - c1 @ c1])
    dvec = np.cross(c2 - c1, c3 - c1)
    nd = np.linalg.norm(dvec)
    if nd < 1e-12:
        return []
    dvec = dvec / nd
    p0 = np.linalg.lstsq(a, rhs, rcond=None)[0]  # minimum-norm solution, orthogonal to dvec
    q = p0 - c1
    bq = q @ dvec
    disc = bq * bq - (q @ q - r1 * r1)
    if disc < 0.0:
        return []
    sq = math.sqrt(disc)
    return [p0 + (-bq + sq) * dvec, p0 + (-bq - sq) * dvec]


def _circle(s1, s2):
    """Circle in which two spheres meet: (centre, normal, radius) or None."""
    (c1, r1, *_), (c2, r2, *_) = s1, s2
    dv = c2 - c1
    d = float(np.linalg.norm(dv))
    if d < 1e-12 or d >= r1 + r2 or d <= abs(r1 - r2):
        return None
    n = dv / d
    h = (d * d + r1 * r1 - r2 * r2) / (2.0 * d)
    rho = math.sqrt(max(r1 * r1 - h * h, 0.0))
    return c1 + h * n, n, rho


def critical_points(mech: Stewart63, w: Sequence[float], direction=(0.0, 0.0, 1.0), lo=8.0, hi=15.0):
    """Candidate extreme points of ``direction . P``: (point, active spheres) for 1, 2, 3 active spheres.

    Returns all candidates, feasible or not; ``active`` is a tuple of ``(leg, side)``.
    """
    c = shell_centres(mech, w)
    lo_a, hi_a = _limits(lo, hi)
    e = np.asarray(direction, float)
    e = e / np.linalg.norm(e)
    sph = _spheres(c, lo_a, hi_a)
    out: list[tuple[np.ndarray, tuple]] = []
    for s in sph:
        for sgn in (1.0, -1.0):
            out.append((s[0] + sgn * s[1] * e, ((s[2], s[3]),)))
    for s1, s2 in itertools.combinations(sph, 2):
        if s1[2] == s2[2]:
            continue
        circ = _circle(s1, s2)
        if circ is None:
            continue
        m, n, rho = circ
        t = e - (e @ n) * n
        nt = np.linalg.norm(t)
        if nt < 1e-12:  # the objective is constant on the circle: sample it
            u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
            u /= np.linalg.norm(u)
            v = np.cross(n, u)
            for th in np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False):
                out.append((m + rho * (math.cos(th) * u + math.sin(th) * v), ((s1[2], s1[3]), (s2[2], s2[3]))))
            continue
        t = t / nt
        for sgn in (1.0, -1.0):
            out.append((m + sgn * rho * t, ((s1[2], s1[3]), (s2[2], s2[3]))))
    for s1, s2, s3 in itertools.combinations(sph, 3):
        if len({s1[2], s2[2], s3[2]}) < 3:
            continue
        for p in _triple_points(s1, s2, s3):
            out.append((p, ((s1[2], s1[3]), (s2[2], s2[3]), (s3[2], s3[3]))))
    return out


def extent(mech: Stewart63, w: Sequence[float], direction, lo=8.0, hi=15.0, tol: float = 1e-9,
           z_floor: float | None = 0.0):
    """Exact ``(min, max)`` of ``direction . P`` over the workspace and the points attaining them.

    ``z_floor`` restricts to the part above the base plane (``z >= z_floor``; the
    ``"up"`` assembly mode the tracer maps -- the shells also admit the mirror image
    below the base).  ``None`` for no restriction.  Valid when the upper part does not
    touch the floor (true for the thesis's orientations; checked for ``z_extent``).

    Returns ``(vmin, vmax, pmin, pmax)``; ``(nan, nan, None, None)`` if the workspace is empty.
    """
    e = np.asarray(direction, float)
    e = e / np.linalg.norm(e)
    cands = critical_points(mech, w, e, lo, hi)
    pts = np.array([p for p, _ in cands])
    ok = is_inside(mech, w, pts, lo, hi, tol=tol)
    if z_floor is not None:
        ok &= pts[:, 2] >= z_floor
    if not np.any(ok):
        return float("nan"), float("nan"), None, None
    vals = pts[ok] @ e
    i, j = int(np.argmin(vals)), int(np.argmax(vals))
    return float(vals[i]), float(vals[j]), pts[ok][i], pts[ok][j]


def z_extent(mech: Stewart63, w: Sequence[float], lo=8.0, hi=15.0, z_floor: float | None = 0.0) -> tuple[float, float]:
    """Exact lowest and highest z of the fixed-orientation workspace above ``z_floor`` (critical points).

    If the slice at ``z_floor`` itself is nonempty the lowest z is ``z_floor``.
    """
    zmin, zmax, _, _ = extent(mech, w, (0.0, 0.0, 1.0), lo, hi, z_floor=z_floor)
    if z_floor is not None and slice_area(mech, w, z_floor, lo, hi) > 0.0:
        zmin = float(z_floor)
    return zmin, zmax


def z_extent_bisect(mech: Stewart63, w: Sequence[float], lo=8.0, hi=15.0, *, n_scan: int = 400,
                    xtol: float = 1e-12, z_floor: float | None = 0.0) -> tuple[float, float]:
    """Independent check of :func:`z_extent`: bisection on ``slice_area(z) > 0``.

    Scans ``z`` over the reach of the outer shells (above ``z_floor``) for a nonempty
    slice, then bisects each side.  Assumes the nonempty heights there form an interval.
    """
    c = shell_centres(mech, w)
    lo_a, hi_a = _limits(lo, hi)
    top = float(np.min(c[:, 2] + hi_a))
    bot = float(np.max(c[:, 2] - hi_a))
    if z_floor is not None:
        bot = max(bot, float(z_floor))
    zs = np.linspace(bot, top, n_scan)
    areas = np.array([slice_area(mech, w, z, lo_a, hi_a, centres=c) for z in zs])
    nz = np.nonzero(areas > 0.0)[0]
    if len(nz) == 0:
        return float("nan"), float("nan")

    def bisect(a: float, b: float) -> float:  # a empty, b nonempty
        while abs(b - a) > xtol:
            mid = 0.5 * (a + b)
            if slice_area(mech, w, mid, lo_a, hi_a, centres=c) > 0.0:
                b = mid
            else:
                a = mid
        return 0.5 * (a + b)

    i, j = nz[0], nz[-1]
    zlo = bisect(zs[i - 1], zs[i]) if i > 0 else bot
    zhi = bisect(zs[j + 1], zs[j]) if j < n_scan - 1 else top
    return zlo, zhi


def topology_heights(mech: Stewart63, w: Sequence[float], lo=8.0, hi=15.0, tol: float = 1e-7) -> list[float]:
    """Heights where the slice topology can change (feasible critical points of z), sorted, deduplicated."""
    cands = critical_points(mech, w, (0.0, 0.0, 1.0), lo, hi)
    pts = np.array([p for p, _ in cands])
    ok = is_inside(mech, w, pts, lo, hi, tol=tol)
    zs = np.sort(pts[ok, 2])
    out: list[float] = []
    for z in zs:
        if not out or z - out[-1] > 1e-9:
            out.append(float(z))
    return out


def volume(mech: Stewart63, w: Sequence[float], lo=8.0, hi=15.0, z_lo: float | None = None,
           z_hi: float | None = None, tol: float = 1e-8, *, return_details: bool = False):
    """Volume by adaptive quadrature of :func:`slice_area` between topology-change heights.

    ``z_lo``/``z_hi`` default to :func:`z_extent` (the part above the base plane).  ``tol`` is the relative tolerance
    requested from ``quad`` on each subinterval.  With ``return_details`` also returns
    ``{"error": estimated absolute error, "intervals": breakpoints, "evaluations": n}``.
    """
    from scipy.integrate import quad

    c = shell_centres(mech, w)
    lo_a, hi_a = _limits(lo, hi)
    if z_lo is None or z_hi is None:
        a, b = z_extent(mech, w, lo_a, hi_a)
        z_lo = a if z_lo is None else z_lo
        z_hi = b if z_hi is None else z_hi
    brk = [z_lo] + [z for z in topology_heights(mech, w, lo_a, hi_a) if z_lo < z < z_hi] + [z_hi]
    count = [0]

    def f(z: float) -> float:
        count[0] += 1
        return slice_area(mech, w, z, lo_a, hi_a, centres=c)

    total, err = 0.0, 0.0
    for a, b in zip(brk[:-1], brk[1:]):
        if b - a <= 0.0:
            continue
        val, e = quad(f, a, b, epsabs=0.0, epsrel=tol, limit=200)
        total += val
        err += e
    if return_details:
        return total, {"error": err, "intervals": brk, "evaluations": count[0]}
    return total


# ---------------------------------------------------------------------------------------------
# exact topology: vertices (>= 3 legs at bounds), edges (2 legs), faces (1 leg)
# ---------------------------------------------------------------------------------------------

def _circle_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    u = np.cross(n, [0.0, 0.0, 1.0])
    if np.linalg.norm(u) < 1e-8:
        u = np.cross(n, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def topology(mech: Stewart63, w: Sequence[float], lo=8.0, hi=15.0, *, z_floor: float | None = 0.0,
             tol: float = 1e-9, n_samples: int = 65) -> dict:
    """Exact bifurcation points, lines and surfaces of the fixed-orientation workspace.

    Every bifurcation line lies on the circle in which two shell spheres (two legs at
    bounds) meet.  Each such circle is cut at its intersections with the other ten
    spheres (closed form), and an arc between consecutive cuts is a line when its
    midpoint is feasible; its ends are bifurcation points (three or more legs at
    bounds), merged when closer than ``1e-7``.  A surface is a sphere ``(leg, side)``
    carrying at least one line (each is assumed connected).

    Returns ``{"points": [(xyz, active)], "lines": [dict(active, ends, points)],
    "surfaces": [(leg, side)]}`` where ``active`` is a tuple of ``(leg, side)``
    (0-based leg, side 0 = minimum, 1 = maximum) and ``points`` is an
    ``(n_samples, 3)`` array along the arc.
    """
    c = shell_centres(mech, w)
    lo_a, hi_a = _limits(lo, hi)
    sph = _spheres(c, lo_a, hi_a)

    def feasible(p: np.ndarray) -> np.ndarray:
        ok = is_inside(mech, w, p, lo_a, hi_a, tol=tol)
        if z_floor is not None:
            ok = ok & (np.asarray(p)[..., 2] >= z_floor)
        return ok

    def active_of(p: np.ndarray) -> tuple:
        legs = leg_lengths(mech, w, p)
        out = []
        for i in range(6):
            if abs(legs[i] - lo_a[i]) <= 1e-7:
                out.append((i, 0))
            elif abs(legs[i] - hi_a[i]) <= 1e-7:
                out.append((i, 1))
        return tuple(out)

    vertices: list[np.ndarray] = []

    def vertex(p: np.ndarray) -> int:
        for k, q in enumerate(vertices):
            if np.linalg.norm(p - q) < 1e-7:
                return k
        vertices.append(p)
        return len(vertices) - 1

    lines = []
    for s1, s2 in itertools.combinations(sph, 2):
        if s1[2] == s2[2]:
            continue
        circ = _circle(s1, s2)
        if circ is None:
            continue
        m, n, rho = circ
        u, v = _circle_frame(n)
        cuts = []
        for s3 in sph:
            if s3[2] in (s1[2], s2[2]):
                continue
            dm = m - s3[0]
            a_, b_ = 2.0 * rho * (u @ dm), 2.0 * rho * (v @ dm)
            c_ = s3[1] ** 2 - dm @ dm - rho * rho
            amp = math.hypot(a_, b_)
            if amp == 0.0 or abs(c_) > amp:
                continue
            base, half = math.atan2(b_, a_), math.acos(c_ / amp)
            cuts += [(base - half) % (2 * math.pi), (base + half) % (2 * math.pi)]
        if z_floor is not None:  # the floor plane cuts the circle too
            a_, b_, c_ = rho * u[2], rho * v[2], z_floor - m[2]
            amp = math.hypot(a_, b_)
            if amp > 0.0 and abs(c_) <= amp:
                base, half = math.atan2(b_, a_), math.acos(c_ / amp)
                cuts += [(base - half) % (2 * math.pi), (base + half) % (2 * math.pi)]
        pt = lambda t: m + rho * (np.cos(t)[..., None] * u + np.sin(t)[..., None] * v)  # noqa: E731
        act = ((s1[2], s1[3]), (s2[2], s2[3]))
        if not cuts:
            if feasible(pt(np.array(0.0))):
                ts = np.linspace(0.0, 2 * math.pi, n_samples)
                lines.append({"active": act, "ends": (None, None), "points": pt(ts)})
            continue
        cuts = np.sort(np.array(cuts))
        t2s = np.concatenate([cuts[1:], [cuts[0] + 2 * math.pi]])
        for t1, t2 in zip(cuts, t2s):
            if t2 - t1 < 1e-12 or not feasible(pt(np.array(0.5 * (t1 + t2)))):
                continue
            ts = np.linspace(t1, t2, n_samples)
            ends = (vertex(pt(np.array(t1))), vertex(pt(np.array(t2))))
            lines.append({"active": act, "ends": ends, "points": pt(ts)})
    points = [(p, active_of(p)) for p in vertices]
    surfaces = sorted({a for ln in lines for a in ln["active"]})
    return {"points": points, "lines": lines, "surfaces": surfaces}
