"""Baselines and accuracy checks for the planar serial 3R arm of thesis section 2.5.

Everything here is independent of the tracer's tracing code:

* :func:`exact_arcs`, :func:`exact_polyline`, :func:`exact_area`,
  :func:`distance_to_exact` -- the closed-form boundary of section 2.5.3.1
  (outer arc ``r = 7``, arcs ``r = 3`` about joint 2 and ``r = 1`` about joint 3
  at ``t1 = +-pi/3``, and the inner arc ``r = sqrt 27``), its area by Green's
  formula, and the Euclidean distance of points from it.
* :func:`ray_sweep_thesis` -- the thesis's procedure (Problem (ii), radiating
  point at the origin): top half only, far boundary by maximization for psi =
  0 .. pi/2, then the near boundary by minimization back to 0, mirrored; and
  :func:`ray_sweep_serial` -- the same generalized to the full circle of
  directions (per ray one SLSQP solve over ``t`` for the far boundary and one
  for the near one, warm-started ray to ray; optional restarts per ray).
* :func:`sampling_serial` -- uniform samples of ``t`` in the box, forward
  kinematics, and per angular sector about the origin the farthest and the
  nearest sample.
* :func:`boundary_distances` / :func:`normal_search` -- the analogue of
  :func:`benchmarks.baselines.accuracy.boundary_distances` with the exact
  membership test :mod:`oracles.serial3r_exact` (which shares no code
  with the tracer): along each resampled point's normal, the nearest change of
  membership.  The margin of that module is a continuous signed function
  (``>= 0`` iff reachable), so instead of a 201-point scan and bisection the
  nearest change is bracketed by shells ``+-d0 * 4**k`` and then located by
  Illinois regula falsi on the margin (about 10-25 oracle calls a point instead
  of about 235; same result to the root tolerance).  :func:`fan_distances`
  re-measures points whose normal meets no change (sharp corners).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from scipy.optimize import minimize

import oracles.serial3r_exact as _exact

__all__ = ["LINKS", "LO", "HI", "Arc", "exact_arcs", "exact_polyline", "exact_area", "distance_to_exact",
           "forward", "shoelace", "RaySweepSerial", "ray_sweep_serial", "ray_sweep_thesis", "SamplingSerial", "sampling_serial",
           "resample_polyline", "boundary_distances", "normal_search", "fan_distances", "exact_margins"]

LINKS = (4.0, 2.0, 1.0)
LO = (-math.pi / 3.0,) * 3
HI = (math.pi / 3.0,) * 3


# --------------------------------------------------------------------------- exact boundary


@dataclass(frozen=True)
class Arc:
    """Circular arc ``c + r e(a)`` for ``a`` from ``a0`` to ``a1`` (``a1 < a0``: clockwise)."""

    name: str
    cx: float
    cy: float
    r: float
    a0: float
    a1: float

    def points(self, n: int) -> np.ndarray:
        a = np.linspace(self.a0, self.a1, max(int(n), 2))
        return np.column_stack([self.cx + self.r * np.cos(a), self.cy + self.r * np.sin(a)])

    def green(self) -> float:
        """``1/2 int (x dy - y dx)`` along the arc (signed)."""
        a0, a1, r = self.a0, self.a1, self.r
        return 0.5 * (r * r * (a1 - a0) + r * (self.cx * (math.sin(a1) - math.sin(a0))
                                               - self.cy * (math.cos(a1) - math.cos(a0))))

    def distance(self, p: np.ndarray) -> np.ndarray:
        """Euclidean distance of points ``p`` (shape ``(n, 2)``) from the arc."""
        d = p - np.array([self.cx, self.cy])
        rho = np.hypot(d[:, 0], d[:, 1])
        lo, hi = min(self.a0, self.a1), max(self.a0, self.a1)
        ang = np.arctan2(d[:, 1], d[:, 0])
        ang = lo + np.mod(ang - lo, 2.0 * math.pi)  # in [lo, lo + 2 pi)
        within = ang <= hi
        ends = np.array([[self.cx + self.r * math.cos(a), self.cy + self.r * math.sin(a)] for a in (lo, hi)])
        de = np.min(np.hypot(p[:, None, 0] - ends[None, :, 0], p[:, None, 1] - ends[None, :, 1]), axis=1)
        return np.where(within, np.abs(rho - self.r), de)


def exact_arcs(links: Sequence[float] = LINKS, lim: float = math.pi / 3.0) -> list[Arc]:
    """The six arcs of the boundary, CCW from e = (3.5, -6.06) (symmetric limits ``+-lim`` assumed).

    Valid for the thesis's geometry (links 4, 2, 1 and ``lim = pi/3``), where the
    boundary is: outer arc ``ce`` (arm stretched), arcs ``cd [1 - 0 0]`` (radius
    ``L2 + L3`` about joint 2), ``dA [1 1 -]`` (radius ``L3`` about joint 3), the
    inner arc ``AD`` (radius ``|u(., lim, lim)|``) and the mirror images.

    Examples
    --------
    >>> [a.name for a in exact_arcs()]
    ['ce', 'cd', 'dA', 'AD', 'Df', 'fe']
    """
    l1, l2, l3 = links
    j2 = l1 * np.array([math.cos(lim), math.sin(lim)])
    j3 = j2 + l2 * np.array([math.cos(2 * lim), math.sin(2 * lim)])
    tip = j3 + l3 * np.array([math.cos(3 * lim), math.sin(3 * lim)])  # corner A
    r_in = float(np.hypot(*tip))
    a_in = math.atan2(tip[1], tip[0])
    return [
        Arc("ce", 0.0, 0.0, l1 + l2 + l3, -lim, lim),
        Arc("cd", j2[0], j2[1], l2 + l3, lim, 2 * lim),
        Arc("dA", j3[0], j3[1], l3, 2 * lim, 3 * lim),
        Arc("AD", 0.0, 0.0, r_in, a_in, -a_in),
        Arc("Df", j3[0], -j3[1], l3, -3 * lim + 2 * math.pi, -2 * lim + 2 * math.pi),
        Arc("fe", j2[0], -j2[1], l2 + l3, -2 * lim + 2 * math.pi, -lim + 2 * math.pi),
    ]


def exact_area(links: Sequence[float] = LINKS, lim: float = math.pi / 3.0) -> float:
    """Area enclosed by :func:`exact_arcs` (Green's formula, exact).

    >>> round(exact_area(), 10)  # 37 pi / 6 + 7 sqrt 3
    31.4975103501
    """
    return float(abs(sum(a.green() for a in exact_arcs(links, lim))))


def exact_polyline(n_per_arc: int = 200, links: Sequence[float] = LINKS, lim: float = math.pi / 3.0) -> np.ndarray:
    """Closed CCW polyline through the exact boundary (last vertex != first)."""
    return np.vstack([a.points(n_per_arc)[:-1] for a in exact_arcs(links, lim)])


def distance_to_exact(p: np.ndarray, links: Sequence[float] = LINKS, lim: float = math.pi / 3.0) -> np.ndarray:
    """Euclidean distance of points ``p`` from the exact boundary curve."""
    p = np.asarray(p, float).reshape(-1, 2)
    return np.min(np.stack([a.distance(p) for a in exact_arcs(links, lim)]), axis=0)


def shoelace(p: np.ndarray) -> float:
    """Area of a closed polygon (vertices in order)."""
    p = np.asarray(p, float)
    if len(p) < 3:
        return float("nan")
    x, y = p[:, 0], p[:, 1]
    return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))


# --------------------------------------------------------------------------- kinematics


def forward(t: np.ndarray, links: Sequence[float] = LINKS) -> np.ndarray:
    """Working points ``u(t)`` (eq. 2.16) of joint angles ``t`` of shape ``(..., 3)``."""
    phi = np.cumsum(np.asarray(t, float), axis=-1)
    lk = np.asarray(links, float)
    return np.stack([np.cos(phi) @ lk, np.sin(phi) @ lk], axis=-1)


def _fk_jac(t: np.ndarray, links: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    l1, l2, l3 = links
    a1 = t[0]
    a2 = a1 + t[1]
    a3 = a2 + t[2]
    x3, y3 = l3 * math.cos(a3), l3 * math.sin(a3)
    x2, y2 = x3 + l2 * math.cos(a2), y3 + l2 * math.sin(a2)
    x1, y1 = x2 + l1 * math.cos(a1), y2 + l1 * math.sin(a1)
    return np.array([x1, y1]), np.array([[-y1, -y2, -y3], [x1, x2, x3]])


# --------------------------------------------------------------------------- ray sweep (thesis 2.5.3.1)


@dataclass
class RaySweepSerial:
    """Outcome of :func:`ray_sweep_serial`.

    ``far``/``near`` hold one row per ray (NaN where the ray misses the
    workspace or SLSQP failed); ``ok_far``/``ok_near`` flag the accepted rays.
    """

    psi: np.ndarray
    far: np.ndarray
    near: np.ndarray
    t_far: np.ndarray
    t_near: np.ndarray
    ok_far: np.ndarray
    ok_near: np.ndarray
    polygon: np.ndarray
    nit: list[int]
    n_solves: int
    time_s: float
    messages: dict[str, int] = field(default_factory=dict)

    @property
    def n_hit(self) -> int:
        return int(np.sum(self.ok_far & self.ok_near))


def _solve_ray(psi: float, t0: np.ndarray, far: bool, lo: np.ndarray, hi: np.ndarray, links, ftol: float,
               maxiter: int, feas_tol: float):
    s = np.array([math.cos(psi), math.sin(psi)])
    n = np.array([-s[1], s[0]])
    sign = -1.0 if far else 1.0  # far: maximize s.u; near: minimize s.u
    cache: dict[str, object] = {}

    def fj(t: np.ndarray):
        key = t.tobytes()
        if cache.get("k") != key:
            cache["k"], cache["v"] = key, _fk_jac(t, links)
        return cache["v"]

    cons = [
        {"type": "eq", "fun": lambda t: np.array([n @ fj(t)[0]]), "jac": lambda t: (n @ fj(t)[1])[None, :]},
        {"type": "ineq", "fun": lambda t: np.array([s @ fj(t)[0]]), "jac": lambda t: (s @ fj(t)[1])[None, :]},
    ]
    sol = minimize(lambda t: sign * float(s @ fj(t)[0]), np.clip(t0, lo, hi), jac=lambda t: sign * (s @ fj(t)[1]),
                   bounds=list(zip(lo, hi)), constraints=cons, method="SLSQP",
                   options={"ftol": ftol, "maxiter": maxiter})
    t = np.clip(sol.x, lo, hi)
    u = forward(t, links)
    ok = bool(sol.success) and abs(float(n @ u)) <= feas_tol and float(s @ u) >= -feas_tol
    return ok, t, u, int(sol.nit), str(sol.message)


def _best_solve(psi: float, starts: Sequence[np.ndarray], far: bool, lo, hi, links, ftol, maxiter, feas_tol,
                stats: dict) -> tuple[bool, np.ndarray, np.ndarray]:
    """Solve one ray from each start; the accepted solution with the best objective (far: largest s.u)."""
    best: tuple[bool, np.ndarray, np.ndarray] = (False, np.full(3, np.nan), np.full(2, np.nan))
    s = np.array([math.cos(psi), math.sin(psi)])
    for t0 in starts:
        good, t, u, it, msg = _solve_ray(psi, np.asarray(t0, float), far, lo, hi, links, ftol, maxiter, feas_tol)
        stats["n_solves"] += 1
        stats["nit"].append(it)
        if not good:
            stats["msgs"][msg] = stats["msgs"].get(msg, 0) + 1
            continue
        if not best[0] or (s @ u > s @ best[2] if far else s @ u < s @ best[2]):
            best = (True, t, u)
    return best


def _assemble(psi: np.ndarray, fp: np.ndarray, fo: np.ndarray, np_: np.ndarray, no: np.ndarray) -> np.ndarray:
    """Closed polygon: accepted far points by increasing psi, then accepted near points by decreasing psi.

    The angular order starts after the largest run of rays with neither point accepted.
    """
    n_rays = len(psi)
    anyok = fo | no
    order = np.argsort(psi, kind="stable")
    hit = [i for i in range(n_rays) if anyok[order[i]]]
    if not hit:
        return np.zeros((0, 2))
    gaps = [((hit[(j + 1) % len(hit)] - hit[j]) % n_rays or n_rays, j) for j in range(len(hit))]
    _, j = max(gaps)
    seq = [order[hit[(j + 1 + m) % len(hit)]] for m in range(len(hit))]
    polygon = np.vstack([fp[[k for k in seq if fo[k]]], np_[[k for k in seq[::-1] if no[k]]]])
    keep = np.r_[True, np.any(np.abs(np.diff(polygon, axis=0)) > 1e-12, axis=1)]
    polygon = polygon[keep]
    if len(polygon) > 1 and np.all(np.abs(polygon[0] - polygon[-1]) <= 1e-12):
        polygon = polygon[:-1]
    return polygon


def ray_sweep_serial(n_rays: int = 72, lo: Sequence[float] = LO, hi: Sequence[float] = HI,
                     links: Sequence[float] = LINKS, seed_far: Sequence[float] = (0.0, 0.0, 0.0),
                     seed_near: Sequence[float] = (0.0, 0.5, 0.5), restarts: Sequence[Sequence[float]] = (),
                     ftol: float = 1e-10, maxiter: int = 200, feas_tol: float = 1e-8) -> RaySweepSerial:
    """The thesis's ray sweep generalized to the full circle of directions, radiating point at the origin.

    Rays ``psi_k = 2 pi k / n_rays`` (``k = 0..n-1``).  Each boundary (far:
    maximize ``s.u``; near: minimize ``s.u``; both with ``n.u = 0`` and
    ``s.u >= 0`` (the half-line) and ``t`` in the box: Problem (ii)) is swept
    from the seed ray ``psi = 0`` counter-clockwise to ``pi`` and clockwise to
    ``-pi``, each solve warm-started from the last accepted solution of its
    half-sweep (the first from ``seed_far`` / ``seed_near``; the near seed is
    not the box centre ``t = 0``, where the stretched arm is a stationary point
    of ``|u|`` and SLSQP would stop at once).  With ``restarts``, each ray is
    also solved from each of those configurations and the best accepted
    solution is kept (a multi-start; costs one solve per start).

    A ray is accepted if SLSQP reports success and the point lies on the
    half-line to ``feas_tol``; rays that miss the workspace (here ``|psi| >
    pi/2``) fail and are dropped, and so are hits where SLSQP does not converge.
    ``ftol`` 1e-10: tighter, SLSQP ends many converged solves with 'Positive
    directional derivative for linesearch'.  The polygon is :func:`_assemble`'s.

    Examples
    --------
    >>> r = ray_sweep_serial(36)
    >>> int(r.ok_near.sum()), round(float(np.max(np.hypot(*r.far[r.ok_far].T))), 6)
    (19, 7.0)
    """
    t_all = time.perf_counter()
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    psi = 2.0 * math.pi * np.arange(n_rays) / n_rays
    psi = np.where(psi > math.pi, psi - 2.0 * math.pi, psi)  # (-pi, pi]
    out = {}
    stats: dict = {"n_solves": 0, "nit": [], "msgs": {}}
    ccw = [k for k in range(n_rays) if psi[k] >= 0.0]
    cw = [k for k in range(n_rays) if psi[k] < 0.0][::-1]  # -dpsi, -2 dpsi, ...
    extra = [np.asarray(r, float) for r in restarts]
    for far in (True, False):
        pts = np.full((n_rays, 2), np.nan)
        ts = np.full((n_rays, 3), np.nan)
        ok = np.zeros(n_rays, bool)
        start = np.asarray(seed_far if far else seed_near, float)
        for chain in (ccw, cw):
            t0 = start
            for k in chain:
                good, t, u = _best_solve(float(psi[k]), [t0] + extra, far, lo_a, hi_a, links, ftol, maxiter,
                                         feas_tol, stats)
                if good:
                    pts[k], ts[k], ok[k] = u, t, True
                    t0 = t
                    if k == 0:
                        start = t  # the clockwise half starts from the seed ray's solution
        out[far] = (pts, ts, ok)
    (fp, ft, fo), (np_, nt, no) = out[True], out[False]
    polygon = _assemble(psi, fp, fo, np_, no)
    return RaySweepSerial(psi, fp, np_, ft, nt, fo, no, polygon, stats["nit"], stats["n_solves"],
                          time.perf_counter() - t_all, stats["msgs"])


def ray_sweep_thesis(n_rays: int = 72, lo: Sequence[float] = LO, hi: Sequence[float] = HI,
                     links: Sequence[float] = LINKS, seed_far: Sequence[float] = (0.0, 0.0, 0.0),
                     ftol: float = 1e-10, maxiter: int = 200, feas_tol: float = 1e-8) -> RaySweepSerial:
    """The thesis's own procedure (section 2.5.3.1): top half, then mirrored about the X axis.

    Rays ``psi = 0, dpsi, ..., pi/2`` (``dpsi = 2 pi / n_rays``): the far
    boundary by maximization for increasing ``psi`` (warm-started, the first
    from ``seed_far``), then, from the extreme point reached (A), the near
    boundary by minimization for decreasing ``psi`` (warm-started, the first
    from the last far solution).  The bottom half is the mirror image (this
    uses the symmetry of the limits; it is not a general method).  Only the
    ``n_rays / 4 + 1`` rays of the top half are solved.

    Examples
    --------
    >>> r = ray_sweep_thesis(36)
    >>> r.n_solves, int(r.ok_far.sum()), int(r.ok_near.sum())
    (20, 19, 19)
    """
    t_all = time.perf_counter()
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    dpsi = 2.0 * math.pi / n_rays
    m = int(math.floor((math.pi / 2.0) / dpsi + 1e-9))
    top = dpsi * np.arange(m + 1)
    stats: dict = {"n_solves": 0, "nit": [], "msgs": {}}
    fp, np_ = np.full((m + 1, 2), np.nan), np.full((m + 1, 2), np.nan)
    ft, nt = np.full((m + 1, 3), np.nan), np.full((m + 1, 3), np.nan)
    fo, no = np.zeros(m + 1, bool), np.zeros(m + 1, bool)
    t0 = np.asarray(seed_far, float)
    for k in range(m + 1):
        good, t, u = _best_solve(float(top[k]), [t0], True, lo_a, hi_a, links, ftol, maxiter, feas_tol, stats)
        if good:
            fp[k], ft[k], fo[k], t0 = u, t, True, t
    for k in range(m, -1, -1):
        good, t, u = _best_solve(float(top[k]), [t0], False, lo_a, hi_a, links, ftol, maxiter, feas_tol, stats)
        if good:
            np_[k], nt[k], no[k], t0 = u, t, True, t
    mirror = np.array([1.0, -1.0])
    sel = slice(m, 0, -1)  # psi = m dpsi .. dpsi, mirrored to -m dpsi .. -dpsi
    psi = np.concatenate([top, -top[sel]])
    FP, NP = np.vstack([fp, fp[sel] * mirror]), np.vstack([np_, np_[sel] * mirror])
    FT, NT = np.vstack([ft, ft[sel] * -1.0]), np.vstack([nt, nt[sel] * -1.0])
    FO, NO = np.concatenate([fo, fo[sel]]), np.concatenate([no, no[sel]])
    polygon = _assemble(psi, FP, FO, NP, NO)
    return RaySweepSerial(psi, FP, NP, FT, NT, FO, NO, polygon, stats["nit"], stats["n_solves"],
                          time.perf_counter() - t_all, stats["msgs"])


# --------------------------------------------------------------------------- sampling


@dataclass
class SamplingSerial:
    """Outcome of :func:`sampling_serial`: the samples and the sector polygon."""

    points: np.ndarray
    polygon: np.ndarray
    n_sectors_hit: int
    time_s: float


def sampling_serial(n: int = 100_000, sectors: int = 72, seed: int = 0, lo: Sequence[float] = LO,
                    hi: Sequence[float] = HI, links: Sequence[float] = LINKS) -> SamplingSerial:
    """Uniform ``t`` in the box, forward kinematics, far/near sample per angular sector about the origin.

    The polygon is the farthest sample of each nonempty sector in increasing
    angle, then the nearest sample of each in decreasing angle (the angular
    order starts after the largest run of empty sectors).

    Examples
    --------
    >>> r = sampling_serial(20_000, sectors=36)
    >>> r.n_sectors_hit, 28.0 < shoelace(r.polygon) < exact_area()  # the sector polygon lies inside
    (18, True)
    """
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    t = rng.uniform(np.asarray(lo, float), np.asarray(hi, float), size=(n, 3))
    u = forward(t, links)
    ang = np.arctan2(u[:, 1], u[:, 0]) % (2.0 * math.pi)
    sec = np.minimum((ang / (2.0 * math.pi) * sectors).astype(int), sectors - 1)
    r2 = np.einsum("ij,ij->i", u, u)
    far_i = np.full(sectors, -1)
    near_i = np.full(sectors, -1)
    order = np.lexsort((-r2, sec))  # by sector, farthest first
    s_sorted = sec[order]
    first = np.r_[True, s_sorted[1:] != s_sorted[:-1]]
    last = np.r_[s_sorted[1:] != s_sorted[:-1], True]
    far_i[s_sorted[first]] = order[first]
    near_i[s_sorted[last]] = order[last]
    hit = np.flatnonzero(far_i >= 0)
    polygon = np.zeros((0, 2))
    if hit.size:
        gaps = (np.roll(hit, -1) - hit) % sectors
        gaps[gaps == 0] = sectors
        j = int(np.argmax(gaps))
        seq = np.roll(hit, -(j + 1))
        polygon = np.vstack([u[far_i[seq]], u[near_i[seq[::-1]]]])
    return SamplingSerial(u, polygon, int(hit.size), time.perf_counter() - t0)


# --------------------------------------------------------------------------- accuracy


def resample_polyline(polyline: np.ndarray, per_segment: int = 20,
                      closed: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Points ``per_segment`` to a segment and each segment's unit normal (as in accuracy.py)."""
    p = np.asarray(polyline, float)
    q = np.roll(p, -1, axis=0) if closed else p[1:]
    p = p if closed else p[:-1]
    d = q - p
    length = np.hypot(d[:, 0], d[:, 1])
    keep = length > 0.0
    p, d, length = p[keep], d[keep], length[keep]
    t = np.arange(per_segment) / per_segment
    pts = (p[:, None, :] + t[None, :, None] * d[:, None, :]).reshape(-1, 2)
    nrm = np.stack([-d[:, 1], d[:, 0]], axis=1) / length[:, None]
    return pts, np.repeat(nrm, per_segment, axis=0)


def boundary_distances(polyline: np.ndarray, per_segment: int = 20, search: float = 0.05, tol: float = 1e-10,
                       closed: bool = True, lo: Sequence[float] = LO, hi: Sequence[float] = HI,
                       links: Sequence[float] = LINKS, n_t1: int = 256) -> tuple[np.ndarray, np.ndarray, int]:
    """Distance along the local normal from each resampled point to the nearest membership change.

    The serial arm's analogue of :func:`benchmarks.baselines.accuracy.boundary_distances`;
    membership is ``margin >= -1e-12`` of :func:`oracles.serial3r_exact.configurations`
    (the tolerance of its ``reachable``).  Returns ``(distances, points, oracle_calls)``;
    points with no change within ``+-search`` get ``search``.
    """
    pts, nrm = resample_polyline(polyline, per_segment, closed)
    d, calls = normal_search(pts, nrm, search, tol, lo, hi, links, n_t1)
    return d, pts, int(calls.sum())


def exact_margins(xs, ys, lo: Sequence[float] = LO, hi: Sequence[float] = HI, links: Sequence[float] = LINKS,
                  n_t1: int = 256) -> np.ndarray:
    """Margins of the exact test (``>= 0`` iff reachable; refined near 0), whichever API the module has."""
    if hasattr(_exact, "margin_points"):
        return _exact.margin_points(xs, ys, lo, hi, links, n_t1)
    return _exact.configurations(xs, ys, lo, hi, links, n_t1)[0]


def _margin_fn(lo, hi, links, n_t1):
    def f(p: np.ndarray) -> np.ndarray:
        p = np.asarray(p, float).reshape(-1, 2)
        return exact_margins(p[:, 0], p[:, 1], lo, hi, links, n_t1) + 1e-12
    return f


def normal_search(pts: np.ndarray, dirs: np.ndarray, search: float = 0.05, tol: float = 1e-10,
                  lo: Sequence[float] = LO, hi: Sequence[float] = HI, links: Sequence[float] = LINKS,
                  n_t1: int = 256, d0: float = 1e-7, growth: float = 4.0) -> tuple[np.ndarray, np.ndarray]:
    """Nearest membership change along the lines ``pts + s dirs`` (``|s| <= search``); distances and calls."""
    f = _margin_fn(lo, hi, links, n_t1)
    return _nearest_change(pts, dirs, f, search, d0, growth, tol)


def _nearest_change(pts, dirs, f, search, d0, growth, tol, max_iter=60):
    """Per point, distance along ``+-dirs`` to the nearest sign change of ``f``, and oracle calls per point.

    Shells ``d0 * growth**k`` (up to ``search``) are tested on both sides at once;
    in the first shell where either side changes sign, each side that changed is
    solved by Illinois regula falsi between the previous shell and this one (to
    ``tol``), and the nearer root is kept.  Points with no change get ``search``.
    """
    m = len(pts)
    out = np.full(m, search)
    calls = np.zeros(m, int)
    if m == 0:
        return out, calls
    g0 = f(pts)
    calls += 1
    inside0 = g0 >= 0.0
    active = np.ones(m, bool)
    shells = [0.0, d0]
    while shells[-1] < search:
        shells.append(min(search, shells[-1] * growth))
    prev = np.stack([g0, g0])  # margin at the previous shell, sides +1 (row 0) and -1 (row 1)
    for k in range(1, len(shells)):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        dk, dprev = shells[k], shells[k - 1]
        both = np.vstack([pts[idx] + dk * dirs[idx], pts[idx] - dk * dirs[idx]])
        gb = f(both)
        calls[idx] += 2
        gk = np.stack([gb[:idx.size], gb[idx.size:]])
        best = np.full(idx.size, np.inf)
        for side, sgn in ((0, 1.0), (1, -1.0)):
            ch = (gk[side] >= 0.0) != inside0[idx]
            if not np.any(ch):
                continue
            rows = idx[ch]
            p0, dv = pts[rows], sgn * dirs[rows]
            a, b = np.full(rows.size, dprev), np.full(rows.size, dk)
            fa, fb = prev[side, rows].copy(), gk[side, ch].copy()
            side_a = inside0[rows]
            last = np.zeros(rows.size, int)
            live = np.ones(rows.size, bool)
            for _ in range(max_iter):
                live &= (b - a) > tol
                if not np.any(live):
                    break
                li = np.flatnonzero(live)
                den = fb[li] - fa[li]
                safe = np.where(den != 0.0, den, 1.0)
                c = np.where(den != 0.0, b[li] - fb[li] * (b[li] - a[li]) / safe, 0.5 * (a[li] + b[li]))
                w = b[li] - a[li]
                c = np.clip(c, a[li] + 1e-3 * w, b[li] - 1e-3 * w)
                fc = f(p0[li] + c[:, None] * dv[li])
                calls[rows[li]] += 1
                to_a = (fc >= 0.0) == side_a[li]
                ia, ib = li[to_a], li[~to_a]
                a[ia], fa[ia] = c[to_a], fc[to_a]
                fb[ia] = np.where(last[ia] == 1, 0.5 * fb[ia], fb[ia])  # Illinois: b kept twice
                last[ia] = 1
                b[ib], fb[ib] = c[~to_a], fc[~to_a]
                fa[ib] = np.where(last[ib] == -1, 0.5 * fa[ib], fa[ib])
                last[ib] = -1
            best[ch] = np.minimum(best[ch], 0.5 * (a + b))
        prev[:, idx] = gk
        hit = np.isfinite(best)
        out[idx[hit]] = best[hit]
        active[idx[hit]] = False
    return out, calls


def fan_distances(pts: np.ndarray, search: float = 0.05, n_lines: int = 18, tol: float = 1e-10,
                  lo: Sequence[float] = LO, hi: Sequence[float] = HI, links: Sequence[float] = LINKS,
                  n_t1: int = 256) -> np.ndarray:
    """Nearest membership change along ``n_lines`` lines through each point (``search`` if none).

    For points where the normal line meets no change (sharp corners), as the
    planar Stewart benchmark's ``err(robust)``.
    """
    if len(pts) == 0:
        return np.zeros(0)
    ang = math.pi * np.arange(n_lines) / n_lines
    dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    P = np.repeat(pts, n_lines, axis=0)
    D = np.tile(dirs, (len(pts), 1))
    d, _ = normal_search(P, D, search, tol, lo, hi, links, n_t1)
    return d.reshape(len(pts), n_lines).min(axis=1)
