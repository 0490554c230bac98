"""Benchmark: every speed goal of the tracer in one run, beside its baselines.

One table, one core (BLAS limited to one thread), CPU seconds
(``time.process_time``: the least of ``--repeat`` runs after a warm-up, so
other work on a shared machine inflates it as little as possible):

* planar Stewart platform, full topology at the default chord tolerance and
  boundary only, with the ray sweep (PLANSTEW) at the ray count whose
  accuracy first matches the tracer's (``err(robust)`` of
  ``bench_planar_stewart``) and the ratio at equal accuracy;
* the tracer's cost per curve point on that map (the tracing only), and per corrector step;
* the serial 3R arm;
* the 6-3 platform's A[0°, 0°, 0°]: topology and volume, with the volume's
  error against the exact 317.8772371;
* the 6-3 platform's plane theta = 0, thesis reading and free reading;
* the thesis-reading fan of 24 planes (left out with ``--quick``).

Usage::

    PYTHONPATH=. python benchmarks/goals.py [--quick] [--repeat N]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from typing import Any, Callable, Sequence  # noqa: E402

if __package__ in (None, ""):  # run as a script: make the repository importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import benchmarks  # noqa: E402,F401  (puts tests/oracles on the path)
import tracer  # noqa: E402
from benchmarks.bench_planar_stewart import measure  # noqa: E402
from benchmarks.baselines.ray_sweep import ray_sweep  # noqa: E402
from tracer.base.options import MapOptions  # noqa: E402
from tracer.core import trace as _trace  # noqa: E402
from tracer.mechanisms import Serial3R, Stewart63  # noqa: E402
from tracer.mechanisms.planar_stewart import STANDARD_LIMITS, PlanarStewart  # noqa: E402
from tracer.tasks.dedup import Deduplicated  # noqa: E402
from tracer.tasks.slices import vertical_plane  # noqa: E402
from tracer.tasks.task import Accessible, FixedIntermediate  # noqa: E402

#: Gosselin's exact volume of A[0°, 0°, 0°] (also ``tests/test_fan.py``).
EXACT_VOLUME = 317.8772371


@dataclass
class Goal:
    case: str
    goal: float  #: seconds (or microseconds, or a ratio: see ``unit``)
    value: float
    unit: str = "s"
    note: str = ""
    #: True when a larger value is better (a speed ratio)
    larger_is_better: bool = False

    @property
    def met(self) -> bool:
        if math.isnan(self.value):
            return False
        return self.value >= self.goal if self.larger_is_better else self.value <= self.goal


#: Interleaved (sweep, map) pairs whose median gives the ray-sweep ratio.
PAIRS = 5


def cpu_time(fn: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    """The least CPU time of ``repeat`` runs after one warm-up run, and the last result.

    With ``repeat = 0`` the warm-up run is the one timed.
    """
    if repeat == 0:
        t0 = time.process_time()
        result = fn()
        return time.process_time() - t0, result
    result = fn()
    best = math.inf
    for _ in range(repeat):
        t0 = time.process_time()
        result = fn()
        best = min(best, time.process_time() - t0)
    return best, result


def per_point(fn: Callable[[], Any], key: str = "traced") -> tuple[float, int]:
    """CPU seconds per point inside ``CurveTracer.trace`` during one run of ``fn``, and the points.

    ``key`` ``"traced"`` counts the corrector's accepted steps, ``"points"`` the
    points of the curves it returns (the steps and the Hermite fill between
    them, :attr:`~tracer.base.options.TraceOptions.hermite_steps`).
    """
    acc = {"t": 0.0, "n": 0}
    original = _trace.CurveTracer.trace

    def timed(self, *args, **kwargs):
        t0 = time.process_time()
        out = original(self, *args, **kwargs)
        acc["t"] += time.process_time() - t0
        acc["n"] += int(out.stats.get(key, 0))
        return out

    _trace.CurveTracer.trace = timed
    try:
        fn()
    finally:
        _trace.CurveTracer.trace = original
    return acc["t"] / max(acc["n"], 1), acc["n"]


def planar_goals(repeat: int) -> list[Goal]:
    lo, hi = STANDARD_LIMITS
    mech = PlanarStewart(lo, hi)
    t_full, wmap = cpu_time(lambda: tracer.map_workspace(mech), repeat)
    t_bdry, _ = cpu_time(lambda: tracer.map_workspace(mech, options=MapOptions(interior=False)), repeat)
    # the same without the self-check (MapOptions.check_samples = 0): the tracer's own cost
    t_full_nc, _ = cpu_time(lambda: tracer.map_workspace(mech, options=MapOptions(check_samples=0)), repeat)
    t_bdry_nc, _ = cpu_time(lambda: tracer.map_workspace(mech, options=MapOptions(interior=False, check_samples=0)),
                            repeat)
    err = measure(wmap.boundary_polyline(), lo, hi).robust
    best_pt = min(per_point(lambda: tracer.map_workspace(mech), "points")[0] for _ in range(max(repeat, 3)))
    best_step, steps = min(per_point(lambda: tracer.map_workspace(mech))for _ in range(max(repeat, 3)))
    # the ray sweep at doubling ray counts until its accuracy matches the tracer's, then the least count between
    # the last two that does (its error goes as a power of the count: interpolated, then raised by 3 % steps)
    def sweep(n: int) -> tuple[float, float]:
        t, res = cpu_time(lambda: ray_sweep(lo, hi, n_rays=n), max(1, repeat // 2))
        return t, measure(res.polygon, lo, hi).robust

    rays, sweep_note, t_rays, prev = 288, "", math.nan, None
    while rays <= 9216:
        t_rays, e_rays = sweep(rays)
        if e_rays <= err:
            if prev is not None and prev[1] > err > 0 and e_rays > 0:
                power = math.log(prev[1] / e_rays) / math.log(rays / prev[0])
                n = max(prev[0] + 1, math.ceil(prev[0] * (prev[1] / err) ** (1.0 / power)))
                for _ in range(8):
                    if n >= rays:
                        break
                    t_n, e_n = sweep(n)
                    if e_n <= err:
                        rays, t_rays, e_rays = n, t_n, e_n
                        break
                    n = math.ceil(1.03 * n)
            sweep_note = f"{rays} rays reach {e_rays:.2e} in {t_rays:.3f} s"
            break
        prev = (rays, e_rays)
        rays *= 2
    else:
        sweep_note = f"not reached with {rays // 2} rays"
    ratio = math.nan
    if sweep_note.startswith(str(rays)):
        # the ratio from interleaved pairs (one sweep, then one map): this machine's speed swings by 2x within
        # minutes, and a sweep timed in a slow stretch beside a map timed in a fast one gave 13x instead of ~7x
        ratios = sorted(cpu_time(lambda: ray_sweep(lo, hi, n_rays=rays), 0)[0]
                        / cpu_time(lambda: tracer.map_workspace(mech), 0)[0] for _ in range(PAIRS))
        ratio = ratios[len(ratios) // 2]
        sweep_note += f"; the ratio is the median of {PAIRS} interleaved pairs ({ratios[0]:.1f}-{ratios[-1]:.1f}x)"
    return [
        Goal("planar full topology (default, self-check on)", 0.050, t_full,
             note=f"area {wmap.area():.9f}, boundary error {err:.2e}, status {wmap.status or 'closed'!r}"),
        Goal("planar boundary only", 0.025, t_bdry),
        Goal("  the same two without the self-check: full", 0.050, t_full_nc, note="check_samples=0"),
        Goal("  ... boundary only", 0.025, t_bdry_nc, note="check_samples=0"),
        Goal("planar: ray sweep at equal accuracy / tracer", 10.0, ratio, unit="x", larger_is_better=True,
             note=sweep_note),
        Goal("per curve point (pure Python, planar map)", 60.0, best_pt * 1e6, unit="us",
             note=f"{wmap.stats.get('points_traced', 0)} points; the tracing time over the points it returns"),
        Goal("  ... per corrector step", 60.0, best_step * 1e6, unit="us",
             note=f"{steps} steps (Hermite step control: the points between are filled, one Newton step each)"),
    ]


def serial_goal(repeat: int) -> Goal:
    t, wmap = cpu_time(lambda: tracer.map_workspace(Serial3R()), repeat)
    exact = 37.0 * math.pi / 6.0 + 7.0 * math.sqrt(3.0)
    return Goal("serial 3R (default)", 0.15, t, note=f"area error {wmap.area() - exact:+.1e}")


def spatial_goals(repeat: int, fan: bool) -> list[Goal]:
    from tracer.maps.fan import map_reading_fan
    from tracer.maps.spatial import map_spatial

    out = []
    t, sm = cpu_time(lambda: map_spatial(FixedIntermediate(Stewart63(), [0.0, 0.0, 0.0])), max(1, repeat // 3))
    out.append(Goal("6-3 A[0,0,0] topology + volume", 1.0, t,
                    note=f"volume error {sm.volume / EXACT_VOLUME - 1:+.1e} (goal 1e-5), {len(sm.slices)} slices"))
    thesis = Deduplicated(vertical_plane(FixedIntermediate(Stewart63(), [0.0, 0.0], indices=[0, 2]), 0.0))
    t, w = cpu_time(lambda: tracer.map_workspace(thesis), 1)
    out.append(Goal("6-3 plane theta = 0, thesis reading", 3.0, t, note=f"area {w.area():.4f}"))
    free = Deduplicated(vertical_plane(Accessible(Stewart63()), 0.0))
    t, w = cpu_time(lambda: tracer.map_workspace(free, options=MapOptions(interior=False, probe_rays=36)), 1)
    out.append(Goal("6-3 plane theta = 0, free reading", 3.0, t, note=f"area {w.area():.3f}"))
    if fan:
        t0 = time.process_time()
        res = map_reading_fan(Stewart63(), "thesis", n_planes=24)
        out.append(Goal("thesis-reading fan of 24 planes", 10.0, time.process_time() - t0,
                        note=f"volume {res.volume:.3f}, failed planes {res.failed}"))
    return out


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="leave out the 24-plane fan")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"speed goals, one core; CPU seconds, least of {args.repeat} runs; load {load:.2f}")
    goals = planar_goals(args.repeat) + [serial_goal(args.repeat)] + spatial_goals(args.repeat, not args.quick)
    print(f"\n{'case':50s} {'goal':>9s} {'now':>10s} {'now/goal':>9s}  met  notes")
    for g in goals:
        ratio = g.value / g.goal if not math.isnan(g.value) else math.nan
        print(f"{g.case:50s} {g.goal:>7.3g}{g.unit:<2s} {g.value:>8.4g}{g.unit:<2s} {ratio:>9.2f}  "
              f"{'yes' if g.met else 'no ':3s}  {g.note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
