"""Independent baselines: the thesis's ray sweep (PLANSTEW), random sampling, accuracy checks.

None of these modules uses the tracer's tracing code; they take only a
mechanism's kinematics (``inputs``/``inputs_jacobian``) and, for the planar
Stewart platform, the exact membership test of
:mod:`oracles.planar_stewart_exact`.

The sweep itself is ``from benchmarks.baselines.ray_sweep import ray_sweep`` (not
re-exported here, so that the name keeps meaning the module).
"""

from __future__ import annotations

from benchmarks.baselines.accuracy import boundary_error, resample_polyline
from benchmarks.baselines.ray_sweep import Corner, RaySweepResult, corner_label, radiating_point
from benchmarks.baselines.sampling import SamplingResult, forward_kinematics, sampling_baseline

__all__ = [
    "Corner",
    "RaySweepResult",
    "SamplingResult",
    "boundary_error",
    "corner_label",
    "forward_kinematics",
    "radiating_point",
    "resample_polyline",
    "sampling_baseline",
]
