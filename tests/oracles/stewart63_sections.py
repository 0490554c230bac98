"""Exact membership and column-integrated areas of the 6-3 platform's vertical sections (independent check).

Independent of the tracer: only the geometry of :class:`Stewart63` (its
``base`` and ``platform`` joints, seen from the plane's turned frame) is used.

**Thesis reading** (the platform tilts by ``beta`` about the plane's normal,
alpha = gamma = 0 in the frame turned to the plane).  A point ``P = (rho, 0, z)``
of ``Stewart63(frame=theta)`` has leg vectors ``P + Ry(beta) p_k - B_i`` with
``p_k`` in the platform plane (``p_z = 0``), so

    l_i^2 = |P - B_i|^2 + |p_k|^2 + 2 (P - B_i)_y p_y
            + 2 (P - B_i)_x p_x cos(beta) - 2 (P - B_i)_z p_x sin(beta),

every limit ``lo_i^2 <= l_i^2 <= hi_i^2`` is ``a + b cos(beta) + c sin(beta) >= 0``,
and so are the mechanical option's joint heights ``z - p_x sin(beta) >= 0`` and
the branch selector ``z - k sin(beta) >= 0``.  Each such constraint holds on at
most one closed arc of ``beta`` whose ends are closed form; every constraint
keeps its sign between consecutive ends, so the point is feasible iff one of
the arc midpoints satisfies all of them.  No sampling, no optimizer.

**Fixed orientation**: :func:`oracles.stewart63_exact.is_inside`.

**Areas** (:func:`column_integral`): for ``n_rho`` columns (midpoint rule in
``rho``) the membership is scanned on ``n_z`` heights; every change of
membership between two scanned heights is refined by bisection to ``1e-12``, so
a column's length is exact up to pieces thinner than the scan step (bounded by
the same columns scanned 4 times coarser).  The integral over ``rho`` is
stratified Monte Carlo (:func:`area_shifted`): the column grid shifted by a
uniform random offset is an unbiased estimate, and a few independent shifts give
the mean and its standard error.  (The plain midpoint rule's error is not
monotone in the step here -- vertical tangents make it oscillate -- so halving
the step does not bound it.)
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple

import numpy as np

from tracer.mechanisms.stewart63 import Stewart63

__all__ = ["thesis_constraints", "arc_member", "thesis_member", "fixed_member", "column_integral", "area_shifted",
           "bounding_box", "thesis_area", "Estimate", "PLATFORM_OF_LEG"]

PLATFORM_OF_LEG = np.array([0, 0, 1, 1, 2, 2])
_CHUNK = 20_000
Member = Callable[[np.ndarray, np.ndarray], np.ndarray]


def thesis_constraints(theta: float, rho: np.ndarray, z: np.ndarray, *, mechanical: bool = False,
                       branch: float | None = None, lo: float = 8.0, hi: float = 15.0):
    """Coefficients ``(a, b, c)``, each ``(n, m)``: constraint ``j`` at point ``n`` is ``a + b cos + c sin >= 0``."""
    geo = Stewart63(frame=theta)
    base = np.asarray(geo.base, float)
    plat = np.asarray(geo.platform, float)[PLATFORM_OF_LEG]
    rho = np.asarray(rho, float).ravel()
    z = np.asarray(z, float).ravel()
    P = np.column_stack([rho, np.zeros_like(rho), z])
    d = P[:, None, :] - base[None, :, :]  # (n, 6, 3)
    a0 = np.sum(d * d, axis=2) + np.sum(plat * plat, axis=1) + 2.0 * d[:, :, 1] * plat[:, 1]
    b0 = 2.0 * d[:, :, 0] * plat[:, 0]
    c0 = -2.0 * d[:, :, 2] * plat[:, 0]
    A = [a0 - lo * lo, hi * hi - a0]
    B = [b0, -b0]
    C = [c0, -c0]
    n = len(rho)
    if mechanical:  # joint heights z - p_x sin(beta) >= 0 of T1, T2, T3
        px = np.asarray(geo.platform, float)[:, 0]
        A.append(np.repeat(z[:, None], 3, axis=1))
        B.append(np.zeros((n, 3)))
        C.append(np.tile(-px, (n, 1)))
    if branch is not None:
        A.append(z[:, None])
        B.append(np.zeros((n, 1)))
        C.append(np.full((n, 1), -float(branch)))
    return np.hstack(A), np.hstack(B), np.hstack(C)


def arc_member(A: np.ndarray, B: np.ndarray, C: np.ndarray, tol: float) -> np.ndarray:
    """Whether some angle satisfies every ``A + B cos + C sin >= -tol`` (rows of ``(n, m)`` arrays)."""
    R = np.hypot(B, C)
    phi = np.arctan2(C, B)
    with np.errstate(invalid="ignore", divide="ignore"):
        half = np.arccos(np.clip(-A / np.where(R > 0.0, R, 1.0), -1.0, 1.0))
    cut = (R > 0.0) & (np.abs(A) < R)
    ends = np.where(cut[:, :, None], np.stack([phi - half, phi + half], axis=2), np.nan).reshape(len(A), -1)
    ends = np.sort(np.mod(ends, 2.0 * math.pi), axis=1)  # NaN last
    first = ends[:, :1]
    last = np.nanmax(np.where(np.isnan(ends).all(axis=1, keepdims=True), 0.0, ends), axis=1, keepdims=True)
    mids = np.hstack([0.5 * (ends[:, :-1] + ends[:, 1:]), 0.5 * (last + first + 2.0 * math.pi), np.zeros_like(first)])
    # rows with no cut at all: every constraint is constant in sign; the candidate 0 decides
    vals = A[:, None, :] + B[:, None, :] * np.cos(mids)[:, :, None] + C[:, None, :] * np.sin(mids)[:, :, None]
    ok = np.all(vals >= -tol, axis=2)
    return np.any(ok & ~np.isnan(mids), axis=1)


def thesis_member(theta: float, *, mechanical: bool = False, branch: float | None = None,
                  lo: float = 8.0, hi: float = 15.0, tol: float = 0.0) -> Member:
    """Exact membership ``member(rho, z)`` of the thesis reading's plane at ``theta`` (vectorised).

    ``tol`` is a slack on the squared leg lengths (0: exact).
    """
    def member(rho: np.ndarray, z: np.ndarray) -> np.ndarray:
        rho, z = np.broadcast_arrays(np.asarray(rho, float), np.asarray(z, float))
        shape = rho.shape
        rho, z = rho.ravel(), z.ravel()
        out = np.zeros(rho.size, bool)
        for s in range(0, rho.size, _CHUNK):
            A, B, C = thesis_constraints(theta, rho[s:s + _CHUNK], z[s:s + _CHUNK], mechanical=mechanical,
                                         branch=branch, lo=lo, hi=hi)
            out[s:s + _CHUNK] = arc_member(A, B, C, tol)
        return out.reshape(shape)

    return member


def fixed_member(theta: float, w, *, lo: float = 8.0, hi: float = 15.0) -> Member:
    """Exact membership ``member(rho, z)`` of the fixed orientation ``w`` in the vertical plane at ``theta``."""
    import oracles.stewart63_exact as exact

    mech = Stewart63()
    c, s = math.cos(theta), math.sin(theta)

    def member(rho: np.ndarray, z: np.ndarray) -> np.ndarray:
        rho, z = np.broadcast_arrays(np.asarray(rho, float), np.asarray(z, float))
        pts = np.stack([rho * c, rho * s, z], axis=-1)
        return exact.is_inside(mech, w, pts, lo, hi)

    return member


def _columns(member: Member, rho: np.ndarray, zs: np.ndarray, inside: np.ndarray, xtol: float) -> np.ndarray:
    """Exact length of each column's set from its membership scanned at ``zs`` (changes bisected to ``xtol``)."""
    ci, zi = np.nonzero(inside[:, 1:] != inside[:, :-1])
    a, b = zs[zi], zs[zi + 1]
    entering = inside[ci, zi + 1]  # out at a, in at b
    rr = rho[ci]
    step = float(np.max(np.diff(zs)))
    for _ in range(int(math.ceil(math.log2(max(step / xtol, 2.0))))):
        mid = 0.5 * (a + b)
        m = member(rr, mid)
        move_a = np.where(entering, ~m, m)  # keep the bracket [out, in] (entering) or [in, out] (leaving)
        a = np.where(move_a, mid, a)
        b = np.where(move_a, b, mid)
    cross = 0.5 * (a + b)
    length = np.zeros(len(rho))
    np.add.at(length, ci, np.where(entering, -cross, cross))
    return length


def column_integral(member: Member, rho_range: tuple[float, float], z_range: tuple[float, float],
                    n_rho: int, n_z: int, *, offset: float = 0.5, coarse: int = 4,
                    xtol: float = 1e-12) -> tuple[float, float, float, float]:
    """``(area, moment, area_coarse, moment_coarse)`` of ``{member}`` in the box, exact columns.

    ``moment`` is ``\\iint |rho| dA`` (Pappus).  The columns sit at
    ``rho_0 + (j + offset) h`` (``offset = 0.5``: the midpoint rule); a column's
    membership is scanned on ``n_z + 1`` heights and each change is bisected to
    ``xtol``.  A piece of a column thinner than the scan step can be missed: the
    same columns from every ``coarse``-th height give ``*_coarse``, whose
    difference bounds that loss (a missed piece near a lobe's extreme shrinks like
    ``step^1.5``).  The set must not reach the box's edges.
    """
    r0, r1 = rho_range
    z0, z1 = z_range
    h = (r1 - r0) / n_rho
    rho = r0 + (np.arange(n_rho) + offset) * h
    zs = np.linspace(z0, z1, n_z + 1)
    R, Z = np.meshgrid(rho, zs, indexing="ij")
    inside = member(R, Z)
    if inside[:, 0].any() or inside[:, -1].any() or inside[0].any() or inside[-1].any():
        raise ValueError("the set reaches the box's edge: enlarge rho_range or z_range")
    out = []
    for k in (1, coarse):
        length = _columns(member, rho, zs[::k], inside[:, ::k], xtol)
        out += [float(np.sum(length) * h), float(np.sum(np.abs(rho) * length) * h)]
    return out[0], out[1], out[2], out[3]


class Estimate(NamedTuple):
    """An oracle area and moment with their error bars: ``tolerance`` = 4 standard errors + the scan bound."""

    area: float
    area_se: float
    moment: float
    moment_se: float
    area_scan: float
    moment_scan: float

    @property
    def area_tol(self) -> float:
        return 4.0 * self.area_se + self.area_scan + 1e-9

    @property
    def moment_tol(self) -> float:
        return 4.0 * self.moment_se + self.moment_scan + 1e-9


def area_shifted(member: Member, rho_range: tuple[float, float], z_range: tuple[float, float],
                 n_rho: int, n_z: int, *, shifts: int = 8, seed: int = 0) -> Estimate:
    """The mean over ``shifts`` column grids shifted by independent uniform offsets, its standard
    error, and the scan bound (:func:`column_integral`'s fine-minus-coarse difference, averaged).

    With the offset uniform in ``[0, 1)`` each shifted sum is an unbiased estimate of the
    integral (stratified Monte Carlo: one uniform sample per column), so the mean is
    unbiased and the sample standard error is an honest error bar, whatever the
    singularities of the column length (vertical tangents, kinks) do to the plain
    midpoint rule.  The only bias left is a column piece thinner than the z scan step,
    bounded by the scan term.
    """
    rng = np.random.default_rng(seed)
    vals = np.array([column_integral(member, rho_range, z_range, n_rho, n_z, offset=float(u))
                     for u in rng.uniform(0.0, 1.0, shifts)])
    mean = vals.mean(axis=0)
    se = vals.std(axis=0, ddof=1) / math.sqrt(shifts)
    return Estimate(float(mean[0]), float(se[0]), float(mean[1]), float(se[1]),
                    float(abs(mean[2] - mean[0])), float(abs(mean[3] - mean[1])))


def bounding_box(member: Member, reach: float = 16.0, step: float = 0.2, pad: float = 0.5):
    """``(rho_range, z_range)`` of the scanned set in ``[-reach, reach]^2`` (grid ``step``), padded by ``pad``."""
    g = np.arange(-reach, reach + step / 2, step)
    R, Z = np.meshgrid(g, g, indexing="ij")
    inside = member(R, Z)
    if not inside.any():
        raise ValueError("empty section")
    rows, cols = np.nonzero(inside.any(axis=1))[0], np.nonzero(inside.any(axis=0))[0]
    return ((g[rows[0]] - pad, g[rows[-1]] + pad), (g[cols[0]] - pad, g[cols[-1]] + pad))


def _branch_k(theta: float) -> float:
    """The selector constant of the thesis reading (restated from its definition, ``docs``): 3 within 30° of
    0° or 120° (mod 120°), -3 within 30° of 60°."""
    period = 2.0 * math.pi / 3.0
    reduced = math.fmod(math.fmod(theta, period) + period, period)
    return 3.0 if abs(reduced - math.pi / 3.0) >= math.pi / 6.0 - 1e-12 else -3.0


_AREAS: dict[tuple, Estimate] = {}


def thesis_area(theta: float, *, mechanical: bool = False, n_rho: int = 160, n_z: int = 480,
                shifts: int = 6, seed: int = 0) -> Estimate:
    """The :class:`Estimate` of the thesis reading's plane at ``theta`` (:func:`area_shifted`
    in its :func:`bounding_box`, the branch selector of the reading); cached per arguments."""
    key = (float(theta), bool(mechanical), n_rho, n_z, shifts, seed)
    if key not in _AREAS:
        member = thesis_member(theta, mechanical=mechanical, branch=_branch_k(theta))
        box = bounding_box(member)
        _AREAS[key] = area_shifted(member, box[0], box[1], n_rho, n_z, shifts=shifts, seed=seed)
    return _AREAS[key]


def free_margin(theta: float, rho: float, z: float, rng: np.random.Generator, *, starts: int = 6,
                lo: float = 8.0, hi: float = 15.0) -> float:
    """Largest ``t`` with every leg in ``[lo + t, hi - t]`` over all orientations ``(alpha, beta, gamma)`` at the
    point ``(rho, z)`` of the vertical plane at ``theta`` (the free reading), by multi-start SLSQP.

    ``>= 0`` means reachable (the optimizer's pose is checked directly); a missed global
    optimum can only make a reachable point look unreachable (a one-sided error).
    """
    import warnings

    from scipy.optimize import minimize

    from tracer.mechanisms.stewart63 import rotation

    geo = Stewart63()
    base = np.asarray(geo.base, float)
    plat = np.asarray(geo.platform, float)[PLATFORM_OF_LEG]
    P = np.array([rho * math.cos(theta), rho * math.sin(theta), z])

    def legs(w):
        return np.linalg.norm(P + plat @ rotation(w).T - base, axis=1)

    def margin(w):
        v = legs(w)
        return float(min(np.min(v - lo), np.min(hi - v)))

    cons = [{"type": "ineq", "fun": lambda q: legs(q[:3]) - lo - q[3]},
            {"type": "ineq", "fun": lambda q: hi - legs(q[:3]) - q[3]}]
    best = -math.inf
    for _ in range(starts):
        w0 = rng.uniform([-math.pi / 2, -math.pi, -math.pi], [math.pi / 2, math.pi, math.pi])
        q0 = np.append(w0, margin(w0))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(lambda q: -q[3], q0, constraints=cons, method="SLSQP", options={"maxiter": 100})
        best = max(best, margin(res.x[:3]))
        if best >= 0.0:
            break
    return best


def free_band_points(theta: float, n: int, rng: np.random.Generator, *, reach: float = 16.0,
                     lo: float = 8.0, hi: float = 15.0) -> tuple[np.ndarray, float]:
    """``n`` uniform points ``(rho, z)`` of the band where the free reading's membership is not decided in
    closed form, and the band's area (estimated from the rejection counts).

    Decided without an optimizer: a point of the thesis reading's set (alpha = gamma = 0 in
    the plane's frame, both branches; exact arcs) is reachable; a point with some
    ``|P - B_i|`` outside ``[lo - r, hi + r]`` (``r`` the platform's circumradius: the
    triangle inequality) is not.
    """
    geo = Stewart63()
    base = np.asarray(geo.base, float)
    r = float(np.linalg.norm(np.asarray(geo.platform, float)[0]))
    inner = thesis_member(theta, lo=lo, hi=hi)
    c, s = math.cos(theta), math.sin(theta)
    out, tried = [], 0
    while sum(len(p) for p in out) < n:
        pts = rng.uniform(-reach, reach, (4 * n, 2))
        tried += len(pts)
        P = np.column_stack([pts[:, 0] * c, pts[:, 0] * s, pts[:, 1]])
        d = np.linalg.norm(P[:, None, :] - base[None], axis=2)
        outer = np.all((d >= lo - r) & (d <= hi + r), axis=1)
        keep = outer & ~inner(pts[:, 0], pts[:, 1])
        out.append(pts[keep])
    pts = np.vstack(out)
    band = (2 * reach) ** 2 * len(pts) / tried
    return pts[:n], band
