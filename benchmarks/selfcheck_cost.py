"""The self-check's cost against the map's own (issue 12, item 4): ``python -m benchmarks.selfcheck_cost [case ...]``.

Each case is mapped twice, without the check (``check_samples=0``) and with the
default check; the table prints both times, the check's own seconds
(``stats["check_seconds"]``, reseeds included) and its share of the map
without it.  Timings depend on the machine and its load; the check's budgets
do not (they are counts).
"""

from __future__ import annotations

import sys
import time

import numpy as np

import tracer
from tracer.base.options import MapOptions
from tracer.maps.spatial import map_spatial
from tracer.mechanisms import PlanarStewart, Serial3R
from tracer.mechanisms.gough_stewart import GoughStewart
from tracer.mechanisms.planar_parallel import PlanarParallel
from tracer.tasks.task import FixedIntermediate

#: The brief's 3-RPR (issue 12): three legs, a triangle platform.
RPR = dict(base=[[0, 0], [10, 0], [5, 12]], platform=[[-1, 0], [1, 0], [0, 1.5]], lo=[6, 6, 4], hi=[10, 10, 8])


def irregular_6_6(seed: int = 5) -> GoughStewart:
    """An irregular 6-6 (as tests/test_selfcheck_spatial.py)."""
    rng = np.random.default_rng(seed)
    ab, ap = np.sort(rng.uniform(0, 360, 6)), np.sort(rng.uniform(0, 360, 6))
    rb, rp = rng.uniform(8, 12, 6), rng.uniform(3, 6, 6)
    base = np.column_stack([rb * np.cos(np.radians(ab)), rb * np.sin(np.radians(ab)), rng.uniform(-1, 1, 6)])
    plat = np.column_stack([rp * np.cos(np.radians(ap)), rp * np.sin(np.radians(ap)), rng.uniform(-0.5, 0.5, 6)])
    lo = rng.uniform(9, 11, 6)
    return GoughStewart(base, plat, lo, lo + rng.uniform(4, 7, 6))


CASES = {
    "planar-stewart": lambda: PlanarStewart(),
    "serial3r": lambda: Serial3R(),
    "3rpr-fixed": lambda: FixedIntermediate(PlanarParallel(**RPR), [0.0]),
    "3rpr-free": lambda: PlanarParallel(**RPR),
    "6-6-fixed": lambda: FixedIntermediate(irregular_6_6(), [0.0, 0.0, 0.0]),
}


def run(name: str) -> tuple[float, float, float, str]:
    """``(seconds without the check, seconds with it, the check's seconds, status)``."""
    spatial = name.startswith("6-6")
    mapper = map_spatial if spatial else tracer.map_workspace
    t = time.perf_counter()
    mapper(CASES[name](), options=MapOptions(check_samples=0))
    t_off = time.perf_counter() - t
    t = time.perf_counter()
    got = mapper(CASES[name]())
    t_on = time.perf_counter() - t
    return t_off, t_on, float(got.stats.get("check_seconds", t_on - t_off)), got.status


def main(argv: list[str]) -> int:
    names = argv or list(CASES)
    print(f"{'case':<16}{'no check':>10}{'check':>10}{'check s':>10}{'share':>8}  status")
    for name in names:
        t_off, t_on, t_check, status = run(name)
        print(f"{name:<16}{t_off:10.2f}{t_on:10.2f}{t_check:10.2f}{t_check / t_off:8.2f}  {status or 'ok'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
