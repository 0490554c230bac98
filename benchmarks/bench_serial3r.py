"""Benchmark: the planar serial 3R arm (thesis section 2.5) mapped by the tracer and by the baselines.

Mechanism: links 4, 2, 1, every joint in [-pi/3, pi/3] (``Serial3R()``).  One
run times each method once (``--repeat N``: median of N, after a global
warm-up) and measures its boundary once:

1. the tracer, full topology, default tolerance (``MapOptions()``);
2. the tracer at ``MapOptions(relative_tolerance=1e-3)``;
3. the thesis's own ray sweep (section 2.5.3.1; Problem (ii), radiating point
   at the origin): top half only, far boundary by maximization for psi = 0 ..
   90 deg, then the near boundary by minimization back from the extreme point A
   to 0, mirrored about X (uses the symmetry) -- 5 deg (72 rays / circle) and
   0.5 deg (720);
4. the ray sweep generalized to the full circle of directions (72 and 720
   rays / boundary, each ray one SLSQP solve over t, warm-started along two
   half-sweeps from psi = 0; rays that miss the workspace fail and are
   dropped), and the same with two restarts per ray (multi-start);
5. random sampling of the inputs (uniform t, forward kinematics, farthest and
   nearest sample per 5-deg sector about the origin), 1e5 and 1e6 samples.

Accuracy, both columns a max over points resampled along the polyline (with
``--quick`` the oracle sees only every k-th segment of fine polylines, marked ``~``):

* ``err(oracle)``: the distance along the local normal to the nearest
  membership change of the exact test :mod:`oracles.serial3r_exact`
  (the analogue of ``benchmarks/baselines/accuracy.py``; see
  :func:`benchmarks.baselines.serial_baselines.normal_search`), searched
  within +-max(0.05, 1.25 err(arcs) + 1e-3); points whose normal meets no
  change (e.g. just outside the sharp corners A and D) are re-measured along
  12 lines through them (as ``err(robust)`` of the planar Stewart benchmark);
  ``>=x`` = no change within x on any line.
* ``err(arcs)``: the Euclidean distance to the closed-form boundary (arcs of
  radius 7, 3, 1 and sqrt 27), 20 points a segment; a cross-check of the first.

Areas: the tracer's ``wmap.area()`` (Hermite/Green), shoelace for the others;
``dA`` is the difference from the closed form ``37 pi / 6 + 7 sqrt 3``.

Usage::

    PYTHONPATH=. python benchmarks/bench_serial3r.py [--quick] [--repeat N] [--oracle-area]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

if __package__ in (None, ""):  # run as a script: make the repository importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import tracer  # noqa: E402
from benchmarks.baselines import serial_baselines as sb  # noqa: E402
from tracer.mechanisms import Serial3R  # noqa: E402
from oracles import serial3r_exact  # noqa: E402

SEARCH = 0.05  # smallest half-length of the normal search (accuracy.py's)
N_T1 = 128  # t1 grid of the oracle (points near the boundary are refined by golden section anyway)
ROOT_TOL = 1e-10  # root tolerance of the normal search (accuracy.py's bisection tolerance)
RESTARTS = ((0.0, 0.5, 0.5), (0.0, -0.5, -0.5))


# --------------------------------------------------------------------------- accuracy


@dataclass
class Accuracy:
    oracle: float  #: max normal distance, capped points re-measured by the fan
    where: np.ndarray  #: the point of that max
    arcs: float  #: max Euclidean distance to the closed-form boundary (dense resample)
    n_points: int
    search: float  #: half-length of the normal search used
    stride: int  #: every stride-th segment measured with the oracle (1: all)
    n_capped: int  #: points whose normal met no change within search
    n_still_capped: int  #: of those, points where no line of the fan met one
    calls: int  #: oracle evaluations (points x calls)
    seconds: float


def measure(polyline: np.ndarray, target_points: int, closed: bool = True, subsample: bool = False) -> Accuracy:
    """err(oracle) and err(arcs) of one polyline.

    The oracle sees ``per_segment`` points a segment (even, >= 2, so every
    vertex and every segment midpoint is measured; more on coarse polylines,
    up to ``target_points``); with ``subsample`` (``--quick``) only every
    ``stride``-th segment when there are more than ``target_points / 2``
    segments.  The normal search spans ``max(SEARCH, 1.25 err(arcs) + 1e-3)``
    so that errors beyond 0.05 are still resolved (the closed-form boundary
    only sizes the window).
    """
    t0 = time.perf_counter()
    poly = np.asarray(polyline, float)
    dense, _ = sb.resample_polyline(poly, 20, closed)
    arcs = float(np.max(sb.distance_to_exact(dense)))
    search = max(SEARCH, 1.25 * arcs + 1e-3)
    pts, nrm = sb.resample_polyline(poly, 1, closed)
    n_seg = len(pts)
    per = int(min(20, max(2, math.ceil(target_points / max(n_seg, 1)))))
    per += per % 2  # even: segment midpoints are among the points
    stride = max(1, math.ceil(2 * n_seg / target_points)) if subsample else 1
    pts, nrm = sb.resample_polyline(poly, per, closed)
    seg = np.repeat(np.arange(n_seg), per)
    sel = seg % stride == 0
    pts, nrm = pts[sel], nrm[sel]
    d, calls = sb.normal_search(pts, nrm, search, ROOT_TOL, n_t1=N_T1)
    capped = d >= search
    n_still = 0
    if np.any(capped):
        fan = sb.fan_distances(pts[capped], search=search, n_lines=12, tol=ROOT_TOL, n_t1=N_T1)
        d = d.copy()
        d[capped] = fan
        n_still = int(np.sum(fan >= search))
    k = int(np.argmax(d))
    return Accuracy(float(d[k]), pts[k], arcs, int(d.size), search, stride, int(np.sum(capped)), n_still,
                    int(calls.sum()), time.perf_counter() - t0)


# --------------------------------------------------------------------------- rows


@dataclass
class Row:
    name: str
    times: list[float] = field(default_factory=list)
    acc: Accuracy | None = None
    area: float = float("nan")
    note: str = ""
    error: str = ""

    @property
    def time(self) -> float:
        return statistics.median(self.times) if self.times else float("nan")


def run_timed(row: Row, fn: Callable[[], Any], repeat: int) -> Any:
    result = None
    try:
        for _ in range(repeat):
            t0 = time.perf_counter()
            result = fn()
            row.times.append(time.perf_counter() - t0)
    except Exception as exc:
        row.error = f"{type(exc).__name__}: {exc}".splitlines()[0][:100]
        traceback.print_exc()
        return None
    return result


SUBSAMPLE = False  # set by --quick


def measure_into(row: Row, polyline: np.ndarray, target: int, closed: bool = True) -> None:
    try:
        if len(polyline) >= 2:
            row.acc = measure(polyline, target, closed, SUBSAMPLE)
    except Exception as exc:
        row.error = (row.error + "; " if row.error else "") + f"accuracy failed: {type(exc).__name__}: {exc}"[:100]
        traceback.print_exc()


def tracer_row(name: str, options: tracer.MapOptions, repeat: int, target: int) -> tuple[Row, Any]:
    row = Row(name)
    wmap = run_timed(row, lambda: tracer.map_workspace(Serial3R(), options=options), repeat)
    if wmap is None:
        return row, None
    try:
        poly = np.asarray(wmap.boundary_polyline(), float)
        closed = not wmap.boundary_status
        if not closed:
            row.error = f"boundary open: {wmap.boundary_status}; area() = {wmap.area():g}; measured as an open polyline"
        if len(poly) > 1 and np.all(np.abs(poly[0] - poly[-1]) <= 1e-12):
            poly = poly[:-1]  # boundary_polyline repeats its first vertex
        row.area = wmap.area() if closed else float("nan")
        tol = wmap.stats.get("chord_tolerance")
        n_bd = sum(bool(p.on_boundary) for p in wmap.points)
        row.note = (f"chord {float(tol):.2g}, " if tol is not None else "") + \
            f"{len(poly)} vtx, {len(wmap.points)} pts ({n_bd} on bdry), {len(wmap.curves)} curves, " \
            f"stats {wmap.stats.get('seconds', float('nan')):.2f} s"
        measure_into(row, poly, target, closed)
    except Exception as exc:
        row.error = f"{type(exc).__name__}: {exc}"[:100]
        traceback.print_exc()
    return row, wmap


def ray_row(name: str, fn: Callable[[], sb.RaySweepSerial], repeat: int, target: int) -> Row:
    row = Row(name)
    res = run_timed(row, fn, repeat)
    if res is None:
        return row
    row.area = sb.shoelace(res.polygon)
    fails = sum(res.messages.values())
    row.note = (f"{res.n_solves} SLSQP solves, {int(res.ok_far.sum())}/{int(res.ok_near.sum())} far/near rays kept, "
                f"{fails} failed, mean nit {np.mean(res.nit):.1f}")
    measure_into(row, res.polygon, target)
    return row


def sampling_row(n: int, sectors: int, repeat: int, target: int) -> Row:
    row = Row(f"input sampling, {n:.0e} samples, {sectors} sectors")
    res = run_timed(row, lambda: sb.sampling_serial(n, sectors), repeat)
    if res is None:
        return row
    row.area = sb.shoelace(res.polygon)
    row.note = f"{res.n_sectors_hit} sectors hit, {len(res.polygon)} vtx"
    measure_into(row, res.polygon, target)
    return row


# --------------------------------------------------------------------------- output


def fmt_err(acc: Accuracy | None) -> str:
    if acc is None:
        return "-"
    if acc.n_still_capped:
        return f">={acc.search:.2g}"
    return f"{acc.oracle:.2e}" + ("~" if acc.stride > 1 else "")


def print_table(rows: list[Row], ref_time: float, exact: float) -> None:
    head = (f"{'#':>2} {'method':<52} {'time [s]':>9} {'err(oracle)':>11} {'err(arcs)':>9} {'area':>9} "
            f"{'dA':>9} {'t/t_tracer':>10}")
    print(head)
    print("-" * len(head))
    for i, r in enumerate(rows, 1):
        t = f"{r.time:9.4f}" if r.times else f"{'FAILED':>9}"
        ratio = f"{r.time / ref_time:10.3f}" if r.times and ref_time > 0 else f"{'-':>10}"
        area = f"{r.area:9.5f}" if r.area == r.area else f"{'-':>9}"
        da = f"{r.area - exact:+9.1e}" if r.area == r.area else f"{'-':>9}"
        arcs = f"{r.acc.arcs:9.2e}" if r.acc else f"{'-':>9}"
        print(f"{i:>2} {r.name:<52} {t} {fmt_err(r.acc):>11} {arcs} {area} {da} {ratio}")
    print()
    print("per row: notes; where err(oracle) is largest; measurement cost")
    for i, r in enumerate(rows, 1):
        bits = [r.note] if r.note else []
        if r.acc:
            bits.append(f"worst at ({r.acc.where[0]:.4f}, {r.acc.where[1]:.4f})")
            bits.append(f"{r.acc.n_points} pts" + (f" (every {r.acc.stride}th segment)" if r.acc.stride > 1 else "")
                        + f", search +-{r.acc.search:.3g}"
                        + (f", {r.acc.n_capped} capped -> fan" if r.acc.n_capped else "")
                        + f", {r.acc.calls} oracle calls, {r.acc.seconds:.1f} s")
        print(f"{i:>2} " + "; ".join(bits))
        if r.error:
            print(f"   !! {r.error}")


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="fewer rows (no 720-ray sweeps, no restarts, no 1e6 samples) and measure points (< 30 s)")
    ap.add_argument("--repeat", type=int, default=1, help="timed runs per method (median); default 1")
    ap.add_argument("--oracle-area", action="store_true",
                    help="also the oracle's sample_area at its default resolution (~12 s more)")
    args = ap.parse_args(argv)
    repeat = max(1, args.repeat)
    target = 240 if args.quick else 1500  # oracle-measured points per polyline
    global SUBSAMPLE
    SUBSAMPLE = args.quick

    t_script = time.perf_counter()
    load = os.getloadavg()
    print("planar serial 3R arm (thesis 2.5): links (4, 2, 1), t_i in [-pi/3, pi/3]")
    print(f"python {platform.python_version()} on {platform.machine()}, {os.cpu_count()} cores, "
          f"load average (1/5/15 min) {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}"
          + ("  [machine busy: times inflated]" if load[0] > 0.5 else ""))
    print(f"time = {'median of ' + str(repeat) + ' runs' if repeat > 1 else 'one run'} after a global warm-up; "
          f"accuracy measured once (normal search >= +-{SEARCH:g}, root tol {ROOT_TOL:g}, oracle t1 grid {N_T1})")

    # warm-up: imports, first-call costs of the tracer and of SLSQP
    tracer.map_workspace(Serial3R(), options=tracer.MapOptions(relative_tolerance=1e-2))
    sb.ray_sweep_thesis(36)

    exact = sb.exact_area()
    rows: list[Row] = []
    full, wmap = tracer_row("tracer, full topology (default tolerance)", tracer.MapOptions(), repeat, target)
    rows.append(full)
    rows.append(tracer_row("tracer, relative_tolerance 1e-3", tracer.MapOptions(relative_tolerance=1e-3),
                           repeat, target)[0])
    rays = [72] if args.quick else [72, 720]
    for n in rays:
        rows.append(ray_row(f"ray sweep, thesis: top half + mirror, {360 / n:g} deg", lambda n=n: sb.ray_sweep_thesis(n),
                            repeat, target))
    for n in rays:
        rows.append(ray_row(f"ray sweep, full circle, {n} rays/bdry ({360 / n:g} deg)",
                            lambda n=n: sb.ray_sweep_serial(n), repeat, target))
    if not args.quick:
        rows.append(ray_row("ray sweep, full circle, 72 rays, +2 restarts/ray",
                            lambda: sb.ray_sweep_serial(72, restarts=RESTARTS), repeat, target))
    for n in ([100_000] if args.quick else [100_000, 1_000_000]):
        rows.append(sampling_row(n, 72, repeat, target))

    print()
    print_table(rows, full.time if full.times else float("nan"), exact)

    print()
    print(f"true area: closed form 37 pi/6 + 7 sqrt 3 = {37 * math.pi / 6 + 7 * math.sqrt(3):.10f}; "
          f"Green's formula on the exact arcs = {exact:.10f}")
    if wmap is not None and not wmap.boundary_status:
        print(f"  tracer default: area() = {wmap.area():.10f} (diff {wmap.area() - exact:+.1e}), "
              f"shoelace of its polyline = {sb.shoelace(wmap.boundary_polyline()[:-1]):.10f}")
    t0 = time.perf_counter()
    if args.oracle_area:
        a, se = serial3r_exact.sample_area()
        label = "default"
    elif args.quick:
        a, se = serial3r_exact.sample_area(n=100, reps=2, n_t1=64)
        label = "n=100, reps=2"
    else:
        a, se = serial3r_exact.sample_area(n=150, reps=4, n_t1=64)
        label = "n=150, reps=4"
    print(f"  oracle sample_area ({label}): {a:.4f} +- {se:.4f} (diff {a - exact:+.4f}; {time.perf_counter() - t0:.1f} s)")
    n_arc = 100 if args.quick else 400
    chk = measure(sb.exact_polyline(n_arc), 6 * n_arc, True, False)
    sag = max(a.r * (1.0 - math.cos(abs(a.a1 - a.a0) / (n_arc - 1) / 2.0)) for a in sb.exact_arcs())
    print(f"  check of the accuracy measure on a polyline through the exact arcs ({n_arc} vertices an arc, largest "
          f"chord sag {sag:.2e}): err(oracle) {chk.oracle:.2e}, err(arcs) {chk.arcs:.2e} ({chk.n_points} pts)")
    if full.acc:
        best = [r for r in rows[2:] if r.acc and r.acc.n_still_capped == 0 and r.acc.oracle <= full.acc.oracle]
        print(f"  baselines at or below the tracer's error ({full.acc.oracle:.2e}): "
              + (", ".join(f"{r.name} ({r.time / full.time:.2f} x time)" for r in best) if best else "none"))
    # equal accuracy, extrapolated from the thesis sweep's two ray counts (err ~ N^-p, time ~ N)
    th = [r for r in rows if r.name.startswith("ray sweep, thesis") and r.acc and r.times]
    if full.acc and full.times and len(th) >= 2:
        (r1, r2), (n1, n2) = th[:2], (72, 720)
        e1, e2 = r1.acc.oracle, r2.acc.oracle
        if e1 > e2 > 0:
            p = math.log(e1 / e2) / math.log(n2 / n1)
            n_need = n2 * (e2 / full.acc.oracle) ** (1.0 / p)
            t_need = r2.time * n_need / n2
            print(f"  thesis sweep: err ~ N^-{p:.2f} (72 -> 720 rays); the tracer's error would need ~{n_need:,.0f} "
                  f"rays/circle, ~{t_need:.0f} s = ~{t_need / full.time:.0f} x the tracer's time (extrapolated)")
    load2 = os.getloadavg()
    print(f"[benchmark script total {time.perf_counter() - t_script:.1f} s, load now "
          f"{load2[0]:.2f} / {load2[1]:.2f} / {load2[2]:.2f}]")
    return 0


if __name__ == "__main__":
    sys.exit(main())
