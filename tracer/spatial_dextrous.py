"""Spatial dextrous workspaces ``A[alpha, beta, (gamma_min) - (gamma_max)]`` (thesis section 4.3).

The thesis's construction intersects the two extreme fixed-orientation
workspaces (eq. 2.30) and checks the mid orientation (eq. 2.31).  Going
beyond it, the exact set -- every angle of the range feasible -- is probed
with dense sampling of the angle at points just inside the intersection's
boundary; the largest violation found says whether, and by how much, the
exact set is smaller than the intersection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from .errors import InvalidInputError
from .intersection import Intersection
from .mechanism import Mechanism
from .options import MapOptions
from .spatial import SpatialMap, map_spatial
from .task import FixedIntermediate

__all__ = ["SpatialDextrous", "map_spatial_dextrous"]


@dataclass
class SpatialDextrous:
    """The dextrous set as the intersection of the extreme orientations, with its checks."""

    result: SpatialMap
    w_range: tuple[float, float]
    index: int
    #: Largest violation of the mid-orientation limits on the intersection's boundary (eq. 2.31); 0 = satisfied.
    mid_violation: float
    #: Largest limit violation at any sampled angle of the range, over points just inside the boundary.
    exact_violation: float
    #: Share of the sampled points where some angle of the range is infeasible.
    exact_fraction: float
    samples: int
    stats: dict[str, Any] = field(default_factory=dict)


def _angles(values: Sequence[float], names: Sequence[str], angle_names: Sequence[str]) -> str:
    return ", ".join(f"{math.degrees(v):g}°" if n in angle_names else f"{v:g}" for v, n in zip(values, names))


def map_spatial_dextrous(
    mechanism: Mechanism,
    fixed: Sequence[float],
    index: int,
    w_range: tuple[float, float],
    *,
    options: MapOptions | None = None,
    volume: bool = True,
    angle_samples: int = 361,
    progress: Callable[[str], None] | None = None,
) -> SpatialDextrous:
    """Map ``A[w]`` with ``w[index]`` ranging over ``w_range`` (radians) and the other angles fixed.

    Examples
    --------
    >>> import math
    >>> from tracer.mechanisms import Stewart63
    >>> d = map_spatial_dextrous(Stewart63(), [0, 0, 0], 2, (math.radians(-30), math.radians(30)), volume=False)
    >>> len(d.result.points), len(d.result.lines), len(d.result.surfaces), d.mid_violation
    (8, 18, 12, 0.0)
    """
    a, b = (float(x) for x in w_range)
    nw = mechanism.n_intermediates
    base = [float(x) for x in fixed]
    if len(base) != nw:
        raise InvalidInputError(f"{mechanism.name}: give {nw} fixed intermediate values, got {len(base)}")
    if not 0 <= index < nw:
        raise InvalidInputError(f"intermediate index {index} out of range 0..{nw - 1}")
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InvalidInputError(f"dextrous range ({a!r}, {b!r}) must be finite")
    if a > b:
        raise InvalidInputError(
            f"dextrous range min {math.degrees(a):g}° is greater than max {math.degrees(b):g}°; give min <= max"
        )
    names, angles = mechanism.intermediate_names, mechanism.angle_names

    def at(val: float) -> list[float]:
        w = list(base)
        w[index] = val
        return w

    ends = [FixedIntermediate(mechanism, at(a)), FixedIntermediate(mechanism, at(b))]
    shown = [(_angles([v], [names[index]], angles)) for v in (a, b)]
    labels = [_angles(at(0.0), names, angles).split(", ")[j] if j != index else f"({shown[0]}) - ({shown[1]})"
              for j in range(nw)]
    form = Intersection(ends, " [" + ", ".join(labels) + "]", shown)
    smap = map_spatial(form, options=options, volume=volume, progress=progress)
    smap.workspace = "dextrous"
    smap.task = {"workspace": "dextrous", "fixed": {names[j]: base[j] for j in range(nw) if j != index},
                 "index": index, "range": [a, b],
                 "range_deg": [math.degrees(a), math.degrees(b)], "angle": names[index]}
    mid = FixedIntermediate(mechanism, at(0.5 * (a + b)))
    boundary = [p.z for p in smap.points] + [z for c in smap.lines for z in c.z]
    mid_violation = max((mid.violation(mid.evaluate(z).g) for z in boundary), default=0.0)
    exact_violation, fraction, count = _probe_exact(mechanism, smap, form, at, a, b, angle_samples)
    return SpatialDextrous(smap, (a, b), index, float(mid_violation), exact_violation, fraction, count)


def _probe_exact(mechanism: Mechanism, smap: SpatialMap, form: Intersection, at, a: float, b: float,
                 n_angles: int) -> tuple[float, float, int]:
    """Dense angle sampling at points a little inside the intersection's boundary."""
    pts = []
    centre = np.array([0.0, 0.0])
    for z, pieces in smap.contours:
        for _, poly in pieces:
            centre = np.mean(poly, axis=0) if poly.size else centre
            for q in poly[:: max(1, len(poly) // 8)]:
                pts.append(np.array([*(q + 1e-4 * (centre - q) / max(np.linalg.norm(centre - q), 1e-12)), z]))
    for c in smap.lines:
        pts.extend(c.r[:: max(1, c.n_points // 8)])
    if not pts:
        return 0.0, 0.0, 0
    angles = np.linspace(a, b, n_angles)
    lo, hi = mechanism.input_limits.lo, mechanism.input_limits.hi
    worst, bad = 0.0, 0
    for u in pts:
        v = np.array([mechanism_inputs(mechanism, u, at(t)) for t in angles])
        viol = float(max(np.max(lo - v), np.max(v - hi), 0.0))
        # points on the lines sit on limits by construction: count only clear violations
        if viol > 1e-7:
            bad += 1
        worst = max(worst, viol)
    return worst, bad / len(pts), len(pts)


def mechanism_inputs(mechanism: Mechanism, u: np.ndarray, w: Sequence[float]) -> np.ndarray:
    """The mechanism's inputs at outputs ``u`` and intermediates ``w`` (Case (i))."""
    return mechanism.inputs(np.asarray(u, float), np.asarray(w, float))  # type: ignore[attr-defined]
