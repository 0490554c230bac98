"""Benchmark: a design study and a fan of planes on Dask, with 1 and with 2 worker processes, in one run.

* the sweep: planar Stewart platforms at phi = 0 with leg 1's minimum and leg 3's
  maximum varied (6 x 4 = 24 designs, interior curves traced);
* the fan: the 6-3 platform at A[0°, 0.1 rad, 0°] (tilted: no three-fold symmetry),
  24 vertical planes over 180°, every one mapped (no mirror).

Each run starts its own ``LocalCluster`` (one thread per worker process) and
warms the workers up (imports, one design) before the clock starts, so the
times are of the work, not of the start-up.  The rows and the fan are checked
to be equal across 1 and 2 workers and the serial run.  The ideal ratio on a
2-core machine is 2; other processes on the machine lower it, so the load
average and the cores' worth of CPU the workers got (their CPU seconds over
the wall time) are printed beside each time.

The machine's own ceiling is measured in the same run, without Dask: the
same kind of work (planar maps) in one process alone, then in two processes
at once.  On a virtual machine whose two cores share a physical one, or a
host that other tenants load, two processes do less than twice the work of
one; the Dask ratio is printed beside that ceiling and as a share of it.

Run ``PYTHONPATH=. python benchmarks/bench_sweep.py`` (``--quick``: 12 designs, 12 planes).
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import dask  # noqa: E402
import distributed  # noqa: E402

import tracer  # noqa: E402
from tracer.maps.fan import map_fan  # noqa: E402
from tracer.mechanisms import Stewart63  # noqa: E402
from tracer.studies.rows import same_rows  # noqa: E402
from tracer.tasks.slices import vertical_plane  # noqa: E402
from tracer.tasks.task import FixedIntermediate  # noqa: E402


def study(quick: bool) -> dict:
    return {
        "geometry": {"mechanism": "planar-stewart"},
        "parameters": {"limits.0.0": "1.2:1.4:3" if quick else "1.2:1.4:6", "limits.2.1": [1.6, 1.65, 1.7, 1.8]},
        "task": {"kind": "fixed", "orientation": [0]},
        "measures": ["area", "components", "corners", "status", "verified", "time"],
    }


class Section:
    """The tilted 6-3 platform's vertical plane at theta (picklable)."""

    def __init__(self) -> None:
        self.task = FixedIntermediate(Stewart63(), [0.0, 0.1, 0.0])

    def __call__(self, theta: float):
        return vertical_plane(self.task, theta)


def _warm(client: distributed.Client, data: dict) -> None:
    one = dict(data, parameters={k: [v[0] if isinstance(v, list) else float(v.split(":")[0])]
                                 for k, v in data["parameters"].items()})
    client.run(lambda: bool(__import__("tracer.studies.design")))
    tracer.sweep(one, client)


def _kernel(maps: int) -> float:
    """Wall seconds of ``maps`` planar maps at phi = 0 (the sweep's kind of work), in this process."""
    from tracer.mechanisms import PlanarStewart
    from tracer.tasks.task import FixedIntermediate

    t0 = time.perf_counter()
    for i in range(maps):
        tracer.map_workspace(FixedIntermediate(PlanarStewart(), [0.01 * i]))
    return time.perf_counter() - t0


def ceiling(maps: int = 20) -> float:
    """Throughput of two processes at once over one alone, on the same work (the machine's ceiling)."""
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(1) as pool:
        pool.apply(_kernel, (1,))  # imports
        alone = pool.apply(_kernel, (maps,))
    with ctx.Pool(2) as pool:
        pool.map(_kernel, [1, 1])
        t0 = time.perf_counter()
        pool.map(_kernel, [maps, maps], chunksize=1)
        pair = time.perf_counter() - t0
    return 2.0 * alone / pair


def _cpu(client: distributed.Client | None) -> float:
    """CPU seconds used so far: by this process, or summed over the workers."""
    if client is None:
        return time.process_time()
    return float(sum(client.run(time.process_time).values()))


def timed(workers: int | None, data: dict, planes: int):
    """``(sweep s, rows, fan s, fan, sweep CPU s, fan CPU s)`` on ``workers`` processes, or here (None)."""
    if workers is None:
        c0, t0 = _cpu(None), time.perf_counter()
        rows = tracer.sweep(data)
        c1, t1 = _cpu(None), time.perf_counter()
        fan = map_fan(Section(), planes, period=math.pi, options=tracer.MapOptions(interior=False))
        return t1 - t0, rows, time.perf_counter() - t1, fan, c1 - c0, _cpu(None) - c1
    with dask.config.set({"distributed.worker.profile.enabled": False}), \
            distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                     dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        _warm(client, data)
        c0, t0 = _cpu(client), time.perf_counter()
        rows = tracer.sweep(data, client)
        c1, t1 = _cpu(client), time.perf_counter()
        fan = map_fan(Section(), planes, period=math.pi, options=tracer.MapOptions(interior=False), executor=client)
        t2 = time.perf_counter()
        return t1 - t0, rows, t2 - t1, fan, c1 - c0, _cpu(client) - c1


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="12 designs and 12 planes")
    args = parser.parse_args()
    data = study(args.quick)
    planes = 12 if args.quick else 24
    n = len(tracer.Study.from_dict(data).designs())
    print(f"cores: {len(os.sched_getaffinity(0))}, load average before: {os.getloadavg()[0]:.1f}")
    results = {}
    top_before = ceiling()
    for workers in (None, 1, 2):
        results[workers] = timed(workers, data, planes)
        s, rows, f, fan, cs, cf = results[workers]
        name = "serial (no Dask)" if workers is None else f"{workers} worker{'s' if workers > 1 else ''}"
        ok = sum(r["status"] == "ok" for r in rows)
        print(f"{name:>17}: sweep of {n} designs {s:7.2f} s ({ok} ok, {cs / s:.2f} cores' CPU)   "
              f"fan of {planes} planes {f:7.2f} s ({len(set(fan.sources))} mapped, volume {fan.volume:.6f}, "
              f"{cf / f:.2f} cores' CPU)   load {os.getloadavg()[0]:.1f}")
    ref_rows, ref_fan = results[None][1], results[None][3]
    for workers in (1, 2):
        _, rows, _, fan, _, _ = results[workers]
        same = all(same_rows(a, b) for a, b in zip(rows, ref_rows)) and len(rows) == len(ref_rows)
        same_fan = fan.areas.tolist() == ref_fan.areas.tolist() and fan.volume == ref_fan.volume
        print(f"{workers} worker(s) equal to serial: rows {same}, fan {same_fan}")
    top_after = ceiling()
    top = 0.5 * (top_before + top_after)
    sweep_ratio, fan_ratio = results[1][0] / results[2][0], results[1][2] / results[2][2]
    print(f"ratio 1 worker / 2 workers: sweep {sweep_ratio:.2f}x, fan {fan_ratio:.2f}x (ideal 2 on 2 free cores)")
    print(f"machine ceiling, 2 plain processes / 1 on the same kind of work (no Dask): {top_before:.2f}x before, "
          f"{top_after:.2f}x after, mean {top:.2f}x; "
          f"Dask reaches {sweep_ratio / top:.0%} of it on the sweep, {fan_ratio / top:.0%} on the fan "
          f"(load {os.getloadavg()[0]:.1f})")
    # CPU seconds per design: the work itself; what the wall time adds is waiting for a core
    print(f"CPU seconds of the work, 1 / 2 workers: sweep {results[1][4]:.1f} / {results[2][4]:.1f}, "
          f"fan {results[1][5]:.1f} / {results[2][5]:.1f} (equal: nothing is done twice; "
          "'cores' CPU' below 2 with 2 workers: other processes held the cores)")


if __name__ == "__main__":
    main()
