"""Independent reference for fixed-orientation Gough-Stewart workspaces: the intersection of spherical shells.

At a fixed orientation leg ``i`` keeps the working point ``P`` in the shell
``lo_i <= |P - c_i| <= hi_i`` about ``c_i = b_i - R p_i``.  The workspace is the
intersection of the six shells, on both sides of the base (nothing here picks
an assembly mode: at a fixed pose the outputs fix the configuration).

The z support is found by a scan over every sphere's extent and bisection of
each change of emptiness; the volume integrates the exact slice areas
(:func:`oracles.annuli.shell_slice_area`, Richardson-extrapolated polygons)
by adaptive Gauss-Kronrod quadrature, with the spheres' poles as break points.  A Monte-Carlo estimate with its standard error checks the quadrature
independently.  Uses numpy and shapely only; never the tracer.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from oracles.annuli import annuli_region, shell_slice, shell_slice_area

__all__ = ["shell_centres", "shell_intervals", "shell_volume_all", "shell_volume_mc"]


def shell_centres(base: np.ndarray, platform: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """``c_i = b_i - R p_i``: the shells' centres at the orientation ``rotation`` (3x3)."""
    return np.asarray(base, float) - np.asarray(platform, float) @ np.asarray(rotation, float).T


def _nonempty(c: np.ndarray, lo: Sequence[float], hi: Sequence[float], z: float, quad_segs: int) -> bool:
    cxy, a, b = shell_slice(c, lo, hi, z)
    return bool(np.all(b >= 0.0)) and not annuli_region(cxy, a, b, quad_segs).is_empty


def shell_intervals(centres: np.ndarray, lo: Sequence[float], hi: Sequence[float], scan: int = 160,
                    quad_segs: int = 256, iterations: int = 36) -> list[tuple[float, float]]:
    """The z intervals where the intersection of shells has points (scan, then bisection of each end)."""
    c = np.asarray(centres, float)
    hi_a = np.asarray(hi, float)
    z0, z1 = float(np.max(c[:, 2] - hi_a)), float(np.min(c[:, 2] + hi_a))
    if z0 >= z1:
        return []
    zs = np.linspace(z0, z1, scan)
    flags = [_nonempty(c, lo, hi, float(z), quad_segs) for z in zs]

    def bisect(a: float, b: float, fa: bool) -> float:
        for _ in range(iterations):
            m = 0.5 * (a + b)
            if _nonempty(c, lo, hi, m, quad_segs) == fa:
                a = m
            else:
                b = m
        return 0.5 * (a + b)

    ends = []
    for k in range(scan - 1):
        if flags[k] != flags[k + 1]:
            ends.append(bisect(float(zs[k]), float(zs[k + 1]), flags[k]))
    if flags[0]:
        ends.insert(0, z0)
    if flags[-1]:
        ends.append(z1)
    return [(ends[i], ends[i + 1]) for i in range(0, len(ends) - 1, 2)]


def shell_volume_all(centres: np.ndarray, lo: Sequence[float], hi: Sequence[float], quad_segs: int = 256,
                     epsrel: float = 1e-8, above: float = -np.inf,
                     intervals: list[tuple[float, float]] | None = None) -> tuple[float, list[tuple[float, float]]]:
    """``(volume, z intervals)`` of the intersection of shells: every part of it, or the part above ``above``.

    ``intervals`` (optional) are the z intervals of :func:`shell_intervals`, to integrate only those.

    Each interval's slice areas are integrated by adaptive Gauss-Kronrod
    (``scipy.integrate.quad``) with the spheres' poles as break points: the
    area's kinks where two circles of a slice become tangent are found by the
    adaptive subdivision.
    """
    from scipy.integrate import quad

    c = np.asarray(centres, float)
    total = 0.0
    if intervals is None:
        intervals = shell_intervals(c, lo, hi)
    for z0, z1 in intervals:
        z0 = max(z0, above)
        if z1 <= z0:
            continue
        poles = sorted({float(zz) for cz, a, b in zip(c[:, 2], lo, hi) for zz in (cz - a, cz + a, cz - b, cz + b)
                        if z0 < zz < z1})
        val, _ = quad(lambda z: shell_slice_area(c, lo, hi, z, quad_segs), z0, z1, points=poles or None,
                      epsrel=epsrel, epsabs=0.0, limit=200)
        total += val
    return total, intervals


def shell_volume_mc(centres: np.ndarray, lo: Sequence[float], hi: Sequence[float], n: int = 400_000,
                    seed: int = 0) -> tuple[float, float]:
    """Monte-Carlo ``(volume, standard error)`` of the intersection of shells in the box of the first sphere."""
    c = np.asarray(centres, float)
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    box_lo = np.max(c - hi_a[:, None], axis=0)
    box_hi = np.min(c + hi_a[:, None], axis=0)
    if np.any(box_hi <= box_lo):
        return 0.0, 0.0
    rng = np.random.default_rng(seed)
    p = box_lo + (box_hi - box_lo) * rng.random((n, 3))
    d = np.linalg.norm(p[:, None, :] - c[None], axis=2)
    inside = np.all((d >= lo_a) & (d <= hi_a), axis=1)
    frac = float(np.mean(inside))
    vol_box = float(np.prod(box_hi - box_lo))
    return vol_box * frac, vol_box * float(np.sqrt(frac * (1.0 - frac) / n))
