"""Exact membership in a dextrous set: is every intermediate in ``[a, b]`` feasible at u?

For a parallel mechanism the inputs ``v(u, w)`` are explicit, so at a given u
the question is one-dimensional: the extremes over ``w in [a, b]`` of every
input must lie within its limits.  The extremes are found on a dense grid of
w (ends included) and refined near the grid optimum with a bounded scalar
minimization, so an interior extreme between grid points is not missed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from tracer.base.mechanism import ParallelMechanism

__all__ = ["RangeExtremes", "range_extremes", "reaches_range"]

#: Grid points over the range (ends included) before refinement.
DEFAULT_SAMPLES = 2001


@dataclass
class RangeExtremes:
    """Smallest and largest value of every input over the range, and where they occur."""

    vmin: np.ndarray
    vmax: np.ndarray
    wmin: np.ndarray
    wmax: np.ndarray

    def feasible(self, lo: np.ndarray, hi: np.ndarray, tol: float = 0.0) -> bool:
        """All inputs within ``[lo - tol, hi + tol]`` for every w of the range."""
        with np.errstate(invalid="ignore"):
            return bool(np.all(self.vmin >= lo - tol) and np.all(self.vmax <= hi + tol))

    def active(self, lo: np.ndarray, hi: np.ndarray, tol: float = 1e-7) -> dict[int, int]:
        """Inputs that reach a limit somewhere in the range: ``{input: 1 (max) or 0 (min)}``."""
        out: dict[int, int] = {}
        for i in range(self.vmin.size):
            d_hi, d_lo = abs(self.vmax[i] - hi[i]), abs(self.vmin[i] - lo[i])
            if min(d_hi, d_lo) <= tol:
                out[i] = 1 if d_hi <= d_lo else 0
        return out


def range_extremes(mechanism: ParallelMechanism, u: np.ndarray, w_base: np.ndarray, index: int,
                   a: float, b: float, samples: int = DEFAULT_SAMPLES) -> RangeExtremes:
    """Extremes over ``w[index] in [a, b]`` of every input at outputs ``u``.

    Examples
    --------
    >>> import math
    >>> from tracer.mechanisms import PlanarStewart
    >>> ex = range_extremes(PlanarStewart(), np.array([1.0, 1.2]), np.zeros(1), 0, -0.1, 0.1)
    >>> ex.feasible(np.array([2 ** 0.5, 2 ** 0.5, 1.0]), np.array([2.0, 2.0, 3 ** 0.5]))
    True
    """
    u = np.asarray(u, float)
    grid = np.linspace(a, b, max(int(samples), 2)) if b > a else np.array([a])
    w = np.array(w_base, float)

    def values(t: float) -> np.ndarray:
        w[index] = t
        return np.asarray(mechanism.inputs(u, w), float)

    vals = np.array([values(t) for t in grid])  # (n, nv)
    bad = ~np.isfinite(vals)
    nv = vals.shape[1]
    vmin, vmax = np.empty(nv), np.empty(nv)
    wmin, wmax = np.empty(nv), np.empty(nv)
    for i in range(nv):
        if bad[:, i].any():
            vmin[i], vmax[i], wmin[i], wmax[i] = -np.inf, np.inf, np.nan, np.nan
            continue
        for sign, out_v, out_w in ((1.0, vmin, wmin), (-1.0, vmax, wmax)):
            col = sign * vals[:, i]
            k = int(np.argmin(col))
            best_t, best = float(grid[k]), float(col[k])
            if 0 < k < grid.size - 1:
                res = minimize_scalar(lambda t: sign * values(t)[i], bounds=(grid[k - 1], grid[k + 1]),
                                      method="bounded", options={"xatol": 1e-12})
                if res.success and float(res.fun) < best:
                    best_t, best = float(res.x), float(res.fun)
            out_v[i], out_w[i] = sign * best, best_t
    return RangeExtremes(vmin, vmax, wmin, wmax)


def reaches_range(mechanism: ParallelMechanism, u: np.ndarray, w_base: np.ndarray, index: int,
                  a: float, b: float, samples: int = DEFAULT_SAMPLES, tol: float = 0.0) -> bool:
    """Whether every ``w[index]`` in ``[a, b]`` is feasible at u (the dextrous membership test)."""
    lim = mechanism.input_limits
    return range_extremes(mechanism, u, w_base, index, a, b, samples).feasible(lim.lo, lim.hi, tol)
