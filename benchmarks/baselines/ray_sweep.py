"""The thesis's own boundary mapping (section 2.4, Appendix A: PLANSTEW), as a baseline.

1. *Start*: the radiating point solves ``v(u, w) = v_mean`` by least squares
   (eq. 2.11 / A.2) from the initial guess ``(x, y) = (1.0, 1.2)``, ``phi = 0``.
2. *Boundary*: for ``N`` rays ``theta_i = 2 pi i / N`` from the radiating point,
   Problem (i) -- maximize the distance along the ray subject to the input
   limits -- is solved by SLSQP with analytic gradients, warm-started from the
   previous ray's solution.  The id vector (0 at min, 1 at max, 2 free, to
   ``ActTol``) and ``ja = id_old - id`` (eq. A.11) flag a corner between two
   rays when exactly two entries of ``ja`` are nonzero.
3. *Bifurcation*: each flagged corner solves ``v(u, w) = l_ext`` (eq. A.12)
   by least squares from the previous boundary point.

Deviations from PLANSTEW, all documented in :func:`ray_sweep`: the objective
is the signed distance ``s . (u - u0)`` (so no *Startdelt* offset is needed),
the ray constraint is ``n . (u - u0) = 0`` (no ``tan`` special case),
gradients are analytic throughout, a ray that lands on a corner (no free
input) is recorded at every ray and not only at ray 0, and optionally the gap
between the last and the first ray is checked too.

Only the mechanism's kinematics (``inputs``, ``inputs_jacobian``, ``mode``)
are used; nothing of the tracer's tracing code.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
from scipy.optimize import least_squares, minimize

__all__ = ["Corner", "RaySweepResult", "corner_label", "radiating_point", "ray_sweep"]


@dataclass
class Corner:
    """A bifurcation point (all inputs at bounds) found between two rays.

    Attributes
    ----------
    label : str
        Thesis label, e.g. ``"(1 0 1)"`` (1 = at max, 0 = at min).
    bits : tuple of int
        The same as integers.
    u, w : ndarray
        Solved output and intermediate coordinates.
    after_ray : int
        The corner lies between rays ``after_ray`` and ``after_ray + 1`` (mod N);
        ``on_ray`` says whether ray ``after_ray`` itself hit it.
    residual : float
        ``|v(u, w) - l_ext|`` at the solution.
    mode : str
        The mechanism's assembly mode at the corner.
    """

    label: str
    bits: tuple[int, ...]
    u: np.ndarray
    w: np.ndarray
    after_ray: int
    residual: float
    mode: str
    on_ray: bool = False


@dataclass
class RaySweepResult:
    """Outcome of :func:`ray_sweep`.

    Attributes
    ----------
    u0, w0 : ndarray
        Radiating point and its intermediate coordinates.
    thetas : ndarray, shape (N,)
        Ray angles.
    boundary, boundary_w : ndarray, shapes (N, 2), (N, nw)
        Boundary point and intermediates found on each ray (ray order).
    ids : ndarray of int, shape (N, nv)
        Identification vectors (0 min, 1 max, 2 free).
    success : ndarray of bool, shape (N,)
        SLSQP's success flag per ray.
    modes : list of str
        Assembly mode of each boundary point.
    corners : list of Corner
        Corners in the order found.
    polygon : ndarray, shape (M, 2)
        Boundary points with the corners inserted in ray order (not closed).
    time_s, time_start_s, time_rays_s, time_corners_s : float
        Wall-clock times: total, Start, the rays' SLSQP solves, Bifurcation solves.
    """

    u0: np.ndarray
    w0: np.ndarray
    thetas: np.ndarray
    boundary: np.ndarray
    boundary_w: np.ndarray
    ids: np.ndarray
    success: np.ndarray
    modes: list[str]
    corners: list[Corner]
    polygon: np.ndarray
    time_s: float
    time_start_s: float
    time_rays_s: float
    time_corners_s: float
    nit: list[int] = field(default_factory=list)

    @property
    def labels(self) -> list[str]:
        """Labels of the corners found, in order."""
        return [c.label for c in self.corners]


def corner_label(bits: Sequence[int]) -> str:
    """Thesis point label of a corner.

    Examples
    --------
    >>> corner_label((1, 0, 1))
    '(1 0 1)'
    """
    return "(" + " ".join(str(int(b)) for b in bits) + ")"


def _split(z: np.ndarray, nu: int) -> tuple[np.ndarray, np.ndarray]:
    return z[:nu], z[nu:]


def _solve_inputs(mech: Any, target: np.ndarray, z0: np.ndarray, nu: int) -> tuple[np.ndarray, float]:
    """Least squares ``v(u, w) = target`` from ``z0`` (subroutines Start and Bifurcation)."""

    def fun(z: np.ndarray) -> np.ndarray:
        return mech.inputs(*_split(z, nu)) - target

    def jac(z: np.ndarray) -> np.ndarray:
        du, dw = mech.inputs_jacobian(*_split(z, nu))
        return np.hstack([du, dw])

    sol = least_squares(fun, z0, jac=jac, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return sol.x, float(np.linalg.norm(fun(sol.x)))


def radiating_point(mech: Any, lo: np.ndarray, hi: np.ndarray, guess: Sequence[float] = (1.0, 1.2),
                    w_guess: Sequence[float] = (0.0,)) -> tuple[np.ndarray, np.ndarray, float]:
    """Subroutine *Start*: solve ``v(u, w) = (lo + hi) / 2`` by least squares (eq. 2.11, A.2).

    Returns ``(u0, w0, residual)``.

    Examples
    --------
    >>> from tracer.mechanisms import PlanarStewart, STANDARD_LIMITS
    >>> lo, hi = (np.asarray(t) for t in STANDARD_LIMITS)
    >>> u0, w0, res = radiating_point(PlanarStewart(lo, hi), lo, hi)
    >>> u0.round(5).tolist(), res < 1e-12
    ([0.99996, 1.37479], True)
    """
    z0 = np.concatenate([np.asarray(guess, float), np.asarray(w_guess, float)])
    nu = len(guess)
    z, res = _solve_inputs(mech, 0.5 * (np.asarray(lo, float) + np.asarray(hi, float)), z0, nu)
    return z[:nu].copy(), z[nu:].copy(), res


def _ray_problem(mech: Any, u0: np.ndarray, theta: float, lo: np.ndarray, hi: np.ndarray, nu: int, nz: int):
    s = np.array([math.cos(theta), math.sin(theta)])
    n = np.array([-s[1], s[0]])
    grad_f = np.concatenate([-s, np.zeros(nz - nu)])
    jac_h = np.concatenate([n, np.zeros(nz - nu)])[None, :]

    def v_jac(z: np.ndarray) -> np.ndarray:
        du, dw = mech.inputs_jacobian(*_split(z, nu))
        return np.hstack([du, dw])

    cons = [
        {"type": "eq", "fun": lambda z: np.array([n @ (z[:nu] - u0)]), "jac": lambda z: jac_h},
        {"type": "ineq", "fun": lambda z: mech.inputs(*_split(z, nu)) - lo, "jac": v_jac},
        {"type": "ineq", "fun": lambda z: hi - mech.inputs(*_split(z, nu)), "jac": lambda z: -v_jac(z)},
    ]
    return (lambda z: float(-(s @ (z[:nu] - u0)))), (lambda z: grad_f), cons


def _id_vector(v: np.ndarray, lo: np.ndarray, hi: np.ndarray, act_tol: float) -> np.ndarray:
    """Identification vector of Appendix A: 0 at min, 1 at max, 2 free (to ``act_tol``)."""
    ids = np.full(v.shape, 2, dtype=int)
    ids[np.abs(lo - v) <= act_tol] = 0
    ids[np.abs(v - hi) <= act_tol] = 1
    return ids


def _extreme_bits(id_old: np.ndarray, ids: np.ndarray) -> np.ndarray | None:
    """Corner bits from ``ja = id_old - id`` when exactly two entries change (Appendix A)."""
    ja = id_old - ids
    if np.count_nonzero(ja) != 2:
        return None
    bits = np.empty(ids.shape, dtype=int)
    for j, (i_old, i_new) in enumerate(zip(id_old, ids)):
        ends = {int(i_old), int(i_new)} - {2}
        if len(ends) != 1:  # free throughout, or a jump between min and max
            return None
        bits[j] = ends.pop()  # ja = -1: max -> free, 1: free -> max, -2/2: min <-> free
    return bits


def ray_sweep(lo: Sequence[float] | None = None, hi: Sequence[float] | None = None, mechanism: Any = None,
              n_rays: int = 72, guess: Sequence[float] = (1.0, 1.2), w_guess: Sequence[float] = (0.0,),
              act_tol: float = 1e-5, ftol: float = 1e-10, maxiter: int = 200,
              close: bool = True) -> RaySweepResult:
    """Map a planar workspace boundary by the thesis's ray sweep (PLANSTEW).

    Parameters
    ----------
    lo, hi : sequence of float, optional
        Input limits; the planar Stewart platform's standard limits by default.
    mechanism : object, optional
        Anything with ``inputs(u, w)``, ``inputs_jacobian(u, w)`` (and
        optionally ``mode(u, v, w)``); ``PlanarStewart(lo, hi)`` by default.
    n_rays : int
        Number of rays (72 = the thesis's 5 degrees), starting at theta = 0.
    guess, w_guess : sequence of float
        Initial guess of subroutine *Start*.
    act_tol : float
        ActTol of Appendix A.
    ftol, maxiter : float, int
        SLSQP's tolerance and iteration limit.
    close : bool
        Also test the gap between the last and the first ray (PLANSTEW does not).

    Returns
    -------
    RaySweepResult

    Examples
    --------
    >>> r = ray_sweep()
    >>> sorted(r.labels)
    ['(0 0 0)', '(0 1 0)', '(0 1 1)', '(1 0 0)', '(1 0 1)', '(1 1 1)']
    """
    t_all = time.perf_counter()
    if mechanism is None:
        from tracer.mechanisms.planar_stewart import PlanarStewart, STANDARD_LIMITS

        lo = STANDARD_LIMITS[0] if lo is None else lo
        hi = STANDARD_LIMITS[1] if hi is None else hi
        mechanism = PlanarStewart(lo, hi)
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    nu = len(guess)
    nz = nu + len(w_guess)

    t0 = time.perf_counter()
    u0, w0, _ = radiating_point(mechanism, lo_a, hi_a, guess, w_guess)
    time_start = time.perf_counter() - t0

    thetas = 2.0 * math.pi * np.arange(n_rays) / n_rays
    pts = np.empty((n_rays, nz))
    ids = np.empty((n_rays, lo_a.size), dtype=int)
    success = np.empty(n_rays, bool)
    nit: list[int] = []
    t_rays = t_corners = 0.0
    corners: list[Corner] = []
    z = np.concatenate([u0, w0])
    id_old = np.zeros(lo_a.size, dtype=int)

    def add_corner(bits: np.ndarray, z_start: np.ndarray, after: int, on_ray: bool) -> None:
        nonlocal t_corners
        t1 = time.perf_counter()
        target = np.where(bits == 1, hi_a, lo_a)
        zc, res = _solve_inputs(mechanism, target, z_start, nu)
        t_corners += time.perf_counter() - t1
        uc, wc = zc[:nu].copy(), zc[nu:].copy()
        mode = mechanism.mode(uc, mechanism.inputs(uc, wc), wc) if hasattr(mechanism, "mode") else ""
        corners.append(Corner(corner_label(bits), tuple(int(b) for b in bits), uc, wc, after, res, mode, on_ray))

    for i, theta in enumerate(thetas):
        f, g, cons = _ray_problem(mechanism, u0, float(theta), lo_a, hi_a, nu, nz)
        t1 = time.perf_counter()
        sol = minimize(f, z, jac=g, constraints=cons, method="SLSQP",
                       options={"ftol": ftol, "maxiter": maxiter})
        t_rays += time.perf_counter() - t1
        z_prev, z = z, sol.x
        pts[i], success[i] = z, bool(sol.success)
        nit.append(int(sol.nit))
        ids[i] = _id_vector(mechanism.inputs(*_split(z, nu)), lo_a, hi_a, act_tol)
        if np.all(ids[i] <= 1):  # the ray itself hit a corner (PLANSTEW: ray 0 only)
            add_corner(ids[i].copy(), z, i, True)
        elif i > 0:
            bits = _extreme_bits(id_old, ids[i])
            if bits is not None:
                add_corner(bits, z_prev, i - 1, False)
        id_old = ids[i]
    if close and n_rays > 1 and np.any(ids[0] == 2):
        bits = _extreme_bits(ids[-1], ids[0])
        if bits is not None:
            add_corner(bits, pts[-1], n_rays - 1, False)

    boundary, boundary_w = pts[:, :nu].copy(), pts[:, nu:].copy()
    modes = [mechanism.mode(b, mechanism.inputs(b, bw), bw) if hasattr(mechanism, "mode") else ""
             for b, bw in zip(boundary, boundary_w)]
    rows: list[np.ndarray] = []
    for i in range(n_rays):
        rows += [c.u for c in corners if c.after_ray == i and c.on_ray] or [boundary[i]]
        rows += [c.u for c in corners if c.after_ray == i and not c.on_ray]
    return RaySweepResult(u0, w0, thetas, boundary, boundary_w, ids, success, modes, corners,
                          np.array(rows), time.perf_counter() - t_all, time_start, t_rays, t_corners, nit)
