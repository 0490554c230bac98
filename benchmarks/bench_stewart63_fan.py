"""Benchmark: 3-D workspaces of the 6-3 platform from a fan of vertical planes (thesis eq. 3.12), in one run.

* fixed orientation A[0°, 0°, 0°], 8 / 24 planes over 120°: volume (trapezoid and
  Richardson) against Gosselin's exact 317.8772371 (`tracer/mechanisms/stewart63_exact.py`);
* the thesis reading (the platform tilts within each plane), with and without the
  platform joints above the base, 12 / 24 planes, each verified by 36 global probes;
* the free reading (alpha, beta, gamma free), 4 / 8 planes, each plane seeded and
  verified by 36 global probes: volume against a Monte Carlo estimate that does not
  use the tracer -- uniform points in the cylinder rho <= 9, 0 <= z <= 13 (the set
  is symmetric under z -> -z), each tested for a pose with every leg in [8, 15] by
  least squares on the leg violations from 12 random orientations.

Run ``PYTHONPATH=. python benchmarks/bench_stewart63_fan.py`` (a few minutes; ``--quick``: fewer planes and samples).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.optimize import least_squares  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from tracer.maps.fan import map_reading_fan  # noqa: E402
from tracer.mechanisms import Stewart63  # noqa: E402
from tracer.base.options import MapOptions  # noqa: E402

EXACT_FIXED = 317.8772371
MECH = Stewart63()


def _feasible(p: np.ndarray, rng: np.random.Generator, starts: int = 12) -> bool:
    def viol(w: np.ndarray) -> np.ndarray:
        legs = MECH.inputs(p, w)
        return np.concatenate([np.maximum(0.0, 8.0 - legs), np.maximum(0.0, legs - 15.0)])
    for _ in range(starts):
        sol = least_squares(viol, rng.uniform(-math.pi, math.pi, 3), xtol=1e-12, ftol=1e-12, gtol=1e-12)
        if float(np.max(viol(sol.x))) < 1e-9:
            return True
    return False


def monte_carlo(n: int, seed: int = 0) -> tuple[float, float, float]:
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    hits = 0
    for _ in range(n):
        rho, phi, z = 9.0 * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi), rng.uniform(0.0, 13.0)
        hits += _feasible(np.array([rho * math.cos(phi), rho * math.sin(phi), z]), rng)
    box = 2.0 * math.pi * 81.0 * 13.0
    frac = hits / n
    return box * frac, box * math.sqrt(frac * (1 - frac) / n), time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    for n in ((8,) if args.quick else (8, 24)):
        cpu = time.process_time()
        res = map_reading_fan(Stewart63(), "fixed", n_planes=n)
        print(f"fixed A[0,0,0], {n:2d} planes: {res.seconds:6.1f} s (cpu {time.process_time() - cpu:.1f} s), volume {res.volume:.5f} "
              f"(error {res.volume / EXACT_FIXED - 1:+.2e}), Richardson {res.volume_extrapolated:.5f} "
              f"(error {res.volume_extrapolated / EXACT_FIXED - 1:+.2e})")
    for mech in (False, True):
        for n in ((12,) if args.quick else (12, 24)):
            cpu = time.process_time()
            res = map_reading_fan(Stewart63(mechanical=mech), "thesis", n_planes=n)
            print(f"thesis reading{' + mechanical' if mech else ''}, {n:2d} planes: {res.seconds:6.1f} s "
                  f"(cpu {time.process_time() - cpu:.1f} s), volume "
                  f"{res.volume:.3f}, Richardson {res.volume_extrapolated:.3f}, failed {res.failed}, nudged "
                  f"{res.summary()['nudged_deg']}")
    for n in ((4,) if args.quick else (4, 8)):
        cpu = time.process_time()
        res = map_reading_fan(Stewart63(), "free", n_planes=n, options=MapOptions(interior=False, probe_rays=36))
        print(f"free reading, {n:2d} planes: {res.seconds:6.1f} s (cpu {time.process_time() - cpu:.1f} s), volume {res.volume:.3f}, "
              f"Richardson {res.volume_extrapolated:.3f}, failed planes {res.failed}")
    vol, err, secs = monte_carlo(300 if args.quick else 1500)
    print(f"free reading, Monte Carlo ({300 if args.quick else 1500} points, no tracer): volume {vol:.1f} +- {err:.1f} "
          f"(1 sigma), {secs:.1f} s")


if __name__ == "__main__":
    main()
