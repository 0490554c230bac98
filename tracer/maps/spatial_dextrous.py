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

from tracer.base.errors import InvalidInputError, TracerError
from tracer.tasks.intersection import Intersection
from tracer.base.mechanism import Mechanism
from tracer.base.options import MapOptions
from tracer.maps.spatial import SpatialMap, map_spatial
from tracer.tasks.task import FixedIntermediate
from tracer.base.units import format_intermediates
from tracer.base.checks import check_count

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
    #: Per checked height: ``(z, area of the intersection, area of the exact set, Hausdorff distance)``;
    #: each slice's exact dextrous set is mapped with :func:`tracer.maps.dextrous.map_dextrous`.
    exact_slices: list[tuple[float, float, float, float]] = field(default_factory=list)
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def status(self) -> str:
        """The 3-D map's status (``""`` or why it is not verified); what it could not check is in ``notes``."""
        return self.result.status

    @property
    def notes(self) -> list[str]:
        """The 3-D map's notes, e.g. that the intersection's slices are not self-checked."""
        return self.result.notes

    @property
    def exact_difference(self) -> float:
        """Largest Hausdorff distance between the exact slices and the intersection's (0 = the same)."""
        return max((h for *_, h in self.exact_slices), default=0.0)


def _angles(values: Sequence[float], names: Sequence[str], angle_names: Sequence[str]) -> str:
    return ", ".join(format_intermediates(values, names, angle_names))


def map_spatial_dextrous(
    mechanism: Mechanism,
    fixed: Sequence[float],
    index: int,
    w_range: tuple[float, float],
    *,
    options: MapOptions | None = None,
    volume: bool = True,
    angle_samples: int = 361,
    exact_heights: int = 3,
    progress: Callable[[str], None] | None = None,
) -> SpatialDextrous:
    """Map ``A[w]`` with ``w[index]`` ranging over ``w_range`` (radians) and the other angles fixed.

    Examples
    --------
    >>> import math
    >>> from tracer.mechanisms import Stewart63
    >>> d = map_spatial_dextrous(Stewart63(), [0, 0, 0], 2, (math.radians(-30), math.radians(30)),
    ...                          volume=False, exact_heights=1)
    >>> len(d.result.points), len(d.result.lines), len(d.result.surfaces), d.mid_violation, d.exact_difference
    (8, 18, 12, 0.0, 0.0)
    """
    check_count("angle_samples", angle_samples, 2)
    try:
        a, b = (float(x) for x in w_range)
    except (TypeError, ValueError):
        raise InvalidInputError(f"w_range = {w_range!r}; give two numbers (min, max) in radians") from None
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
    out = SpatialDextrous(smap, (a, b), index, float(mid_violation), exact_violation, fraction, count)
    if exact_heights > 0 and mechanism.n_outputs == 3 and smap.z_max > smap.z_min:
        out.exact_slices = _exact_slices(mechanism, base, index, (a, b), smap, exact_heights)
    return out


def _exact_slices(mechanism: Mechanism, base: list[float], index: int, w_range: tuple[float, float],
                  smap: SpatialMap, count: int) -> list[tuple[float, float, float, float]]:
    """The exact dextrous set of a few horizontal slices against the intersection's."""
    from tracer.maps.dextrous import map_dextrous
    from tracer.tasks.output_slice import OutputSlice

    out = []
    for k in range(1, count + 1):
        z = smap.z_min + (smap.z_max - smap.z_min) * k / (count + 1)
        fixed = {j: base[j] for j in range(len(base)) if j != index}
        try:
            res = map_dextrous(OutputSlice(mechanism, 2, z), w_range, index=index, fixed=fixed)  # type: ignore[arg-type]
        except TracerError:
            continue
        out.append((float(z), float(res.area_intersection), float(res.area_exact or 0.0), float(res.hausdorff or 0.0)))
    return out


def _probe_exact(mechanism: Mechanism, smap: SpatialMap, form: Intersection, at, a: float, b: float,
                 n_angles: int) -> tuple[float, float, int]:
    """Dense angle sampling at points a little inside the intersection's boundary."""
    pts = []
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
