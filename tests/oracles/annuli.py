"""Independent references for fixed-orientation workspaces of leg mechanisms: intersections of annuli.

At a fixed orientation each leg ``lo_i <= |P - c_i| <= hi_i`` confines the
working point to an annulus about ``c_i = b_i - R p_i``, so the planar workspace
is the intersection of the annuli and a horizontal slice ``z = h`` of a spatial
one is the intersection of the annuli cut from the spherical shells.  Areas come
from shapely polygons at two resolutions, Richardson-extrapolated (the polygon
error of a circle is ``c / n^2`` to leading order), so they are accurate to about
1e-10 relative.  Volumes integrate the slice areas by Gauss-Legendre over
pieces between the breakpoints of the slices' topology.

Uses numpy, scipy and shapely only; never the tracer.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from shapely.geometry import Point

__all__ = ["annuli_region", "annuli_area", "shell_slice", "shell_slice_area", "shell_volume"]


def annuli_region(centres: np.ndarray, lo: Sequence[float], hi: Sequence[float], quad_segs: int = 1024):
    """The shapely intersection of the annuli ``lo_i <= |P - c_i| <= hi_i`` (empty where a ring is empty)."""
    reg = None
    for c, a, b in zip(np.asarray(centres, float), lo, hi):
        if b <= 0.0:
            return Point(0, 0).buffer(0.0)
        disc = Point(float(c[0]), float(c[1])).buffer(float(b), quad_segs=quad_segs)
        ring = disc.difference(Point(float(c[0]), float(c[1])).buffer(float(a), quad_segs=quad_segs)) if a > 0 else disc
        reg = ring if reg is None else reg.intersection(ring)
    return reg


def annuli_area(centres: np.ndarray, lo: Sequence[float], hi: Sequence[float], quad_segs: int = 512) -> float:
    """Area of the intersection of annuli, Richardson-extrapolated from ``quad_segs`` and ``2 quad_segs``."""
    a1 = annuli_region(centres, lo, hi, quad_segs).area
    a2 = annuli_region(centres, lo, hi, 2 * quad_segs).area
    return (4.0 * a2 - a1) / 3.0


def shell_slice(centres: np.ndarray, lo: Sequence[float], hi: Sequence[float], z: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The annuli ``(centres_xy, lo_xy, hi_xy)`` cut by the plane ``z`` from shells about 3-D ``centres``.

    A shell whose inner sphere misses the plane gives ``lo_xy = 0``; one whose
    outer sphere misses it gives ``hi_xy = -1`` (empty).
    """
    c = np.asarray(centres, float)
    dz2 = (z - c[:, 2]) ** 2
    lo2 = np.asarray(lo, float) ** 2 - dz2
    hi2 = np.asarray(hi, float) ** 2 - dz2
    return c[:, :2], np.sqrt(np.maximum(lo2, 0.0)), np.where(hi2 >= 0.0, np.sqrt(np.maximum(hi2, 0.0)), -1.0)


def shell_slice_area(centres: np.ndarray, lo: Sequence[float], hi: Sequence[float], z: float, quad_segs: int = 256) -> float:
    """Area of the slice ``z`` of the intersection of spherical shells."""
    cxy, a, b = shell_slice(centres, lo, hi, z)
    if np.any(b < 0.0):
        return 0.0
    return annuli_area(cxy, a, b, quad_segs)


def shell_volume(centres: np.ndarray, lo: Sequence[float], hi: Sequence[float], z_range: tuple[float, float],
                 pieces: int = 24, nodes: int = 8, quad_segs: int = 256) -> float:
    """Volume of the intersection of shells by Gauss-Legendre over ``pieces`` equal z pieces of ``z_range``.

    The breakpoints where a sphere's pole enters (``z = c_z +- lo``, ``+- hi``)
    are added to the pieces so that the integrand is smooth on each.
    """
    c = np.asarray(centres, float)
    z0, z1 = z_range
    breaks = set(np.linspace(z0, z1, pieces + 1).tolist())
    for cz, a, b in zip(c[:, 2], lo, hi):
        for zz in (cz - a, cz + a, cz - b, cz + b):
            if z0 < zz < z1:
                breaks.add(float(zz))
    edges = sorted(breaks)
    x, wts = np.polynomial.legendre.leggauss(nodes)
    total = 0.0
    for a_, b_ in zip(edges[:-1], edges[1:]):
        mid, half = 0.5 * (a_ + b_), 0.5 * (b_ - a_)
        total += half * sum(wi * shell_slice_area(c, lo, hi, mid + half * xi, quad_segs) for xi, wi in zip(x, wts))
    return total


def shell_z_support(centres: np.ndarray, lo: Sequence[float], hi: Sequence[float], scan: int = 80,
                    quad_segs: int = 1024, iterations: int = 40) -> tuple[float, float]:
    """The z range where the intersection of shells has points: a scan above the highest centre, then bisection.

    Non-emptiness of a slice is tested on shapely polygons with ``quad_segs``
    segments per quarter circle, so the ends are accurate to about
    ``hi * (pi / (4 quad_segs))^2 / 2`` (4e-6 of the radius at 1024).
    """
    c = np.asarray(centres, float)

    def nonempty(z: float) -> bool:
        cxy, a, b = shell_slice(c, lo, hi, z)
        return bool(np.all(b >= 0.0)) and not annuli_region(cxy, a, b, quad_segs).is_empty

    top = float(np.max(c[:, 2]))
    zs = np.linspace(top, top + float(np.max(hi)), scan)
    feasible = [float(z) for z in zs if nonempty(float(z))]
    if not feasible:
        raise ValueError("no slice above the centres is feasible")
    inside = feasible[len(feasible) // 2]

    def bisect(a: float, b: float) -> float:
        for _ in range(iterations):
            m = 0.5 * (a + b)
            a, b = (m, b) if nonempty(m) else (a, m)
        return a

    return bisect(inside, top - 1e-9), bisect(inside, float(zs[-1]) + 1e-9)
