"""Random-sampling baseline for the planar Stewart platform's workspace.

Leg lengths are drawn uniformly in the limit box; closed-form forward
kinematics gives the working point in the thesis's assembly mode (A above the
base, ``cross(B - A, E - B) < 0``).  The boundary is estimated, without alpha
shapes, as the farthest sample in each of M angular sectors around the
radiating point (the forward kinematics of the mean leg lengths).  This only
bounds the star-shaped hull of the set as seen from that point, and it lies
inside the true boundary by an amount that shrinks slowly with the sample size.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = ["SamplingResult", "forward_kinematics", "sampling_baseline"]

_C, _D, _E = np.array([-1.0, 0.0]), np.array([1.0, 0.0]), np.array([2.0, 0.0])


@dataclass
class SamplingResult:
    """Outcome of :func:`sampling_baseline`.

    Attributes
    ----------
    lengths : ndarray, shape (n, 3)
        Leg lengths of the samples that assemble in the mode.
    points, phis : ndarray, shapes (n, 2), (n,)
        Their working points and platform angles.
    center : ndarray, shape (2,)
        Radiating point used for the sectors.
    boundary : ndarray, shape (m, 2)
        Farthest sample per nonempty sector, in angular order (not closed).
    n_drawn : int
        Number of leg-length triples drawn (valid or not).
    time_s : float
        Wall-clock time.
    """

    lengths: np.ndarray
    points: np.ndarray
    phis: np.ndarray
    center: np.ndarray
    boundary: np.ndarray
    n_drawn: int
    time_s: float

    @property
    def acceptance(self) -> float:
        """Fraction of drawn triples that assemble."""
        return len(self.points) / self.n_drawn if self.n_drawn else 0.0


def forward_kinematics(lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Working points of leg-length triples in the mode A_y > 0, cross(B - A, E - B) < 0.

    A is the intersection of the circles about C (radius l1) and D (radius
    l2) with A_y > 0; B is the intersection of the circle of radius 2 about A
    with the circle of radius l3 about E on the side with ``cross < 0``.

    Parameters
    ----------
    lengths : ndarray, shape (n, 3)

    Returns
    -------
    points : ndarray, shape (n, 2)
        P = (A + B) / 2 (NaN where the legs do not assemble).
    phis : ndarray, shape (n,)
        Platform angles.
    ok : ndarray of bool, shape (n,)

    Examples
    --------
    >>> p, phi, ok = forward_kinematics(np.array([[math.sqrt(2), math.sqrt(2), 1.0]]))
    >>> p.round(6).tolist(), phi.round(6).tolist(), ok.tolist()
    ([[1.0, 1.0]], [0.0], [True])
    """
    l1, l2, l3 = (np.asarray(lengths, float)[:, k] for k in range(3))
    ax = (l1**2 - l2**2) / 4.0  # |A - C|^2 - |A - D|^2 = 4 A_x
    ay2 = l1**2 - (ax + 1.0) ** 2
    ok = ay2 > 0.0
    ay = np.sqrt(np.where(ok, ay2, np.nan))
    a = np.stack([ax, ay], axis=1)
    d = _E - a  # circles |B - A| = 2 and |B - E| = l3
    dist = np.hypot(d[:, 0], d[:, 1])
    along = (4.0 - l3**2 + dist**2) / (2.0 * dist)
    h2 = 4.0 - along**2
    ok &= h2 >= 0.0
    h = np.sqrt(np.where(ok, h2, np.nan))
    unit = d / dist[:, None]
    normal = np.stack([-unit[:, 1], unit[:, 0]], axis=1)
    foot = a + along[:, None] * unit
    best = np.full(a.shape, np.nan)
    for sign in (1.0, -1.0):
        b = foot + sign * h[:, None] * normal
        cross = (b[:, 0] - a[:, 0]) * (_E[1] - b[:, 1]) - (b[:, 1] - a[:, 1]) * (_E[0] - b[:, 0])
        pick = ok & (cross < 0.0) & np.isnan(best[:, 0])
        best[pick] = b[pick]
    ok &= ~np.isnan(best[:, 0])
    p = 0.5 * (a + best)
    phi = np.arctan2(best[:, 1] - a[:, 1], best[:, 0] - a[:, 0])
    return np.where(ok[:, None], p, np.nan), np.where(ok, phi, np.nan), ok


def sampling_baseline(lo: Sequence[float], hi: Sequence[float], n: int = 100_000, sectors: int = 72,
                      seed: int = 0, center: Sequence[float] | None = None) -> SamplingResult:
    """Sample the workspace and estimate its outer boundary by angular sectors.

    Parameters
    ----------
    lo, hi : sequence of float
        Leg limits.
    n : int
        Number of leg-length triples drawn uniformly in the limit box.
    sectors : int
        Number M of equal angular sectors around ``center``.
    seed : int
        Seed of the numpy generator.
    center : sequence of float, optional
        Sector centre; the working point of the mean leg lengths by default.

    Returns
    -------
    SamplingResult

    Examples
    --------
    >>> lo, hi = (math.sqrt(2), math.sqrt(2), 1.0), (2.0, 2.0, math.sqrt(3))
    >>> r = sampling_baseline(lo, hi, n=20_000, sectors=36)
    >>> r.center.round(5).tolist(), len(r.boundary)
    ([0.99996, 1.37479], 36)
    """
    t0 = time.perf_counter()
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    rng = np.random.default_rng(seed)
    lengths = rng.uniform(lo_a, hi_a, size=(n, 3))
    pts, phis, ok = forward_kinematics(lengths)
    lengths, pts, phis = lengths[ok], pts[ok], phis[ok]
    if center is None:
        c, _, c_ok = forward_kinematics(0.5 * (lo_a + hi_a)[None, :])
        cen = c[0] if c_ok[0] else pts.mean(axis=0)
    else:
        cen = np.asarray(center, float)
    rel = pts - cen
    ang = np.arctan2(rel[:, 1], rel[:, 0]) % (2.0 * math.pi)
    sec = np.minimum((ang / (2.0 * math.pi) * sectors).astype(int), sectors - 1)
    r2 = np.einsum("ij,ij->i", rel, rel)
    order = np.lexsort((-r2, sec))  # by sector, farthest first
    first = order[np.r_[True, sec[order][1:] != sec[order][:-1]]] if len(order) else order
    boundary = pts[first]
    return SamplingResult(lengths, pts, phis, cen, boundary, n, time.perf_counter() - t0)
