"""Benchmark: the planar Stewart platform mapped by the tracer and by the thesis's own methods.

One run times (median of ``--repeat`` runs after one warm-up run) and measures
the boundary accuracy (once per method) of

1. the tracer, full topology (boundary + interior curves), default tolerance
   (the resolved chord tolerance, ``wmap.stats["chord_tolerance"]``, is shown);
2. the tracer, boundary only (``MapOptions(interior=False)``);
3. the tracer at a coarse chord tolerance (1e-3);
4. the thesis's ray sweep (PLANSTEW), 72 rays at 5 degrees;
5. the ray sweep with more rays (720; 288 with ``--quick``);
6. random sampling of the inputs (1e5 and 1e6 samples; 1e5 only with ``--quick``);

then finds the ray count whose accuracy first matches the tracer's
(72, 144, 288, 576, 1152 rays) and prints the speed ratio at equal accuracy.

Accuracy is :func:`benchmarks.baselines.accuracy.boundary_error` (largest
distance along the local normal from the resampled polyline to the nearest
membership change of the exact test).  That measure caps a point at
``search`` (0.05) when the normal line through it meets no membership change
within +-search: this happens at sharp corners of the workspace, where a point a
hair outside the corner, scanned along the normal of the neighbouring edge,
never enters the wedge.  The column ``err(robust)`` therefore re-measures only
those capped points along a fan of 36 lines through each (5 degree spacing)
and keeps the nearest change; every value is an upper bound of the true
Euclidean distance (up to the bisection tolerance).  The comparisons at equal
accuracy use ``err(robust)``.

Usage::

    PYTHONPATH=. python benchmarks/bench_planar_stewart.py [--limits standard|modified] [--repeat N] [--quick]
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

import benchmarks  # noqa: E402,F401  (puts tests/oracles on the path)
import tracer  # noqa: E402
from benchmarks.baselines.accuracy import boundary_distances, resample_polyline  # noqa: E402
from benchmarks.baselines.ray_sweep import ray_sweep  # noqa: E402
from benchmarks.baselines.sampling import sampling_baseline  # noqa: E402
from tracer.mechanisms.planar_stewart import MODIFIED_LIMITS, STANDARD_LIMITS, PlanarStewart  # noqa: E402
from oracles.planar_stewart_exact import reachable_points  # noqa: E402
from tracer.base.options import MapOptions, TraceOptions  # noqa: E402
from tracer.base.status import PointKind  # noqa: E402

MODE = "A+B-"  # the thesis's assembly mode (the tracer's, the ray sweep's and the sampler's)
SEARCH = 0.05  # boundary_distances' default half-length of the normal search
BISECT_TOL = 1e-10  # boundary_distances' default bisection tolerance
GOAL_SECONDS = 0.5
GOAL_RATIO = 10.0
#: The thesis's corners of the standard platform (Fig. 2.11): 8 bifurcation points, 6 on the boundary.
EXPECTED_STANDARD = {"points": 8, "on_boundary": 6}


# --------------------------------------------------------------------------- accuracy


def _fan_distances(pts: np.ndarray, lo: Sequence[float], hi: Sequence[float], mode: str | None,
                   search: float = SEARCH, n_lines: int = 36, n_scan: int = 41,
                   tol: float = BISECT_TOL) -> np.ndarray:
    """Nearest membership change along ``n_lines`` lines through each point (``search`` if none)."""
    if len(pts) == 0:
        return np.zeros(0)
    ang = math.pi * np.arange(n_lines) / n_lines
    dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)  # (L, 2); a line covers both directions
    ts = np.linspace(-search, search, n_scan)
    best = np.full(len(pts), search)
    for p_idx in range(len(pts)):
        p = pts[p_idx]
        grid = p[None, None, :] + ts[None, :, None] * dirs[:, None, :]  # (L, S, 2)
        inside = reachable_points(grid[..., 0], grid[..., 1], lo, hi, mode)
        change = inside[:, 1:] != inside[:, :-1]
        near = np.minimum(np.abs(ts[:-1]), np.abs(ts[1:]))
        score = np.where(change, near, np.inf)
        k = np.argmin(score, axis=1)
        rows = np.nonzero(np.isfinite(score[np.arange(n_lines), k]))[0]
        if rows.size == 0:
            continue
        k = k[rows]
        d = dirs[rows]
        a, b = ts[k].copy(), ts[k + 1].copy()
        side_a = inside[rows, k]
        while np.any(b - a > tol):
            m = 0.5 * (a + b)
            mp = p[None, :] + m[:, None] * d
            same = reachable_points(mp[:, 0], mp[:, 1], lo, hi, mode) == side_a
            a, b = np.where(same, m, a), np.where(same, b, m)
        best[p_idx] = float(np.min(np.abs(0.5 * (a + b))))
    return best


@dataclass
class Accuracy:
    """boundary_error of a polyline, and the corner-robust variant."""

    normal: float  #: boundary_error as is (max over points of the normal distance)
    robust: float  #: same, with capped points re-measured along a fan of lines
    n_points: int
    n_capped: int  #: points where the normal search found no change (value = search)
    n_still_capped: int  #: of those, points where no line of the fan found one either
    seconds: float


def measure(polyline: np.ndarray, lo: Sequence[float], hi: Sequence[float]) -> Accuracy:
    """Measure one polyline (closed, vertices in order)."""
    t0 = time.perf_counter()
    d = boundary_distances(polyline, lo, hi, MODE)
    capped = d >= SEARCH
    normal = float(np.max(d))  # == boundary_error(polyline, lo, hi, MODE)
    robust_d = d.copy()
    n_still = 0
    if np.any(capped):
        pts, _ = resample_polyline(polyline)
        fan = _fan_distances(pts[capped], lo, hi, MODE)
        robust_d[capped] = fan
        n_still = int(np.sum(fan >= SEARCH))
    return Accuracy(normal, float(np.max(robust_d)), int(d.size), int(np.sum(capped)), n_still,
                    time.perf_counter() - t0)


# --------------------------------------------------------------------------- methods


@dataclass
class Row:
    name: str
    times: list[float] = field(default_factory=list)
    acc: Accuracy | None = None
    area: float = float("nan")
    corners: str = ""
    error: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def time(self) -> float:
        return statistics.median(self.times) if self.times else float("nan")


def shoelace(p: np.ndarray) -> float:
    p = np.asarray(p, float)
    if len(p) < 3:
        return float("nan")
    x, y = p[:, 0], p[:, 1]
    return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))


def corner_bits(v: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> str:
    return "(" + " ".join("1" if abs(vi - h) < abs(vi - l) else "0" for vi, l, h in zip(v, lo, hi)) + ")"


def run_timed(row: Row, fn: Callable[[], Any], repeat: int) -> Any:
    """Warm-up run, then ``repeat`` timed runs; returns the last result (or None on failure)."""
    result = None
    try:
        fn()  # warm-up: imports, first-call caches
        for _ in range(repeat):
            t0 = time.perf_counter()
            result = fn()
            row.times.append(time.perf_counter() - t0)
    except Exception as exc:  # report in the row, keep going
        row.error = f"{type(exc).__name__}: {exc}".splitlines()[0][:90]
        row.extra["traceback"] = traceback.format_exc()
        return None
    return result


def measure_into(row: Row, polyline: np.ndarray, lo, hi, cache: dict[bytes, Accuracy]) -> None:
    try:
        key = np.ascontiguousarray(polyline, float).tobytes()
        if key not in cache:
            cache[key] = measure(polyline, lo, hi)
        row.acc = cache[key]
    except Exception as exc:
        row.error = (row.error + "; " if row.error else "") + f"accuracy failed: {type(exc).__name__}: {exc}"[:90]


def tracer_row(name: str, lo, hi, options: MapOptions, repeat: int, cache: dict, expected: dict | None) -> Row:
    row = Row(name)
    mech = PlanarStewart(lo, hi)
    wmap = run_timed(row, lambda: tracer.map_workspace(mech, options=options), repeat)
    if wmap is None:
        return row
    try:
        if wmap.boundary_status:
            row.error = f"boundary open: {wmap.boundary_status}"[:90]
        row.area = wmap.area()
        bif = [p for p in wmap.points if p.kind == PointKind.BIFURCATION]
        n_pts, n_bd = len(wmap.points), sum(p.on_boundary for p in wmap.points)
        row.extra["boundary_labels"] = sorted(corner_bits(p.v, wmap.lo, wmap.hi) for p in bif if p.on_boundary)
        row.extra["mode"] = wmap.mode
        row.extra["curves"] = len(wmap.curves)
        row.extra["points_traced"] = int(wmap.stats.get("points_traced", 0))
        tol = wmap.stats.get("chord_tolerance", options.trace.chord_tolerance)
        if tol is not None:
            row.name = row.name.replace("{tol}", f"chord {float(tol):.2g}")
        row.corners = f"{n_pts} pts, {n_bd} on bdry"
        if expected is not None:
            # the full topology must have all corners; a boundary-only map must have the boundary ones
            want_pts = expected["points"] if options.interior else None
            ok = (want_pts is None or n_pts == want_pts) and n_bd == expected["on_boundary"]
            want = f"{want_pts}/" if want_pts is not None else ""
            row.corners += " ok" if ok else f" MISMATCH (want {want}{expected['on_boundary']} on bdry)"
        measure_into(row, wmap.boundary_polyline(), lo, hi, cache)
    except Exception as exc:
        row.error = f"{type(exc).__name__}: {exc}"[:90]
    return row


def ray_row(n_rays: int, lo, hi, repeat: int, cache: dict, ref_labels: list[str] | None) -> Row:
    row = Row(f"ray sweep, {n_rays} rays ({360 / n_rays:g} deg)")
    res = run_timed(row, lambda: ray_sweep(lo, hi, n_rays=n_rays), repeat)
    if res is None:
        return row
    try:
        row.area = shoelace(res.polygon)
        labels = sorted(res.labels)
        row.corners = f"{len(res.corners)} corners"
        if ref_labels is not None:
            row.corners += " ok" if labels == ref_labels else f" MISMATCH vs tracer ({len(ref_labels)})"
        n_fail = int(np.sum(~res.success))
        if n_fail:
            row.error = f"{n_fail} rays: SLSQP not converged"
        measure_into(row, res.polygon, lo, hi, cache)
    except Exception as exc:
        row.error = f"{type(exc).__name__}: {exc}"[:90]
    return row


def sampling_row(n: int, lo, hi, repeat: int, cache: dict) -> Row:
    row = Row(f"input sampling, {n:.0e} samples")
    res = run_timed(row, lambda: sampling_baseline(lo, hi, n), repeat)
    if res is None:
        return row
    try:
        row.area = shoelace(res.boundary)
        row.corners = "n/a (no corners)"
        measure_into(row, res.boundary, lo, hi, cache)
    except Exception as exc:
        row.error = f"{type(exc).__name__}: {exc}"[:90]
    return row


# --------------------------------------------------------------------------- output


def fmt_err(acc: Accuracy | None, robust: bool) -> str:
    if acc is None:
        return "-"
    val = acc.robust if robust else acc.normal
    if robust and acc.n_still_capped:
        return f">={SEARCH:g}"
    if not robust and acc.n_capped:
        return f"{val:.2e}*"
    return f"{val:.2e}"


def print_table(rows: list[Row], ref_time: float) -> None:
    head = f"{'#':>2} {'method':<46} {'time [s]':>9} {'err(normal)':>12} {'err(robust)':>12} {'area':>9} {'t/t_full':>9}  corners"
    print(head)
    print("-" * (len(head) + 14))
    for i, r in enumerate(rows, 1):
        t = f"{r.time:9.4f}" if r.times else f"{'FAILED':>9}"
        ratio = f"{r.time / ref_time:9.3f}" if r.times and ref_time == ref_time and ref_time > 0 else f"{'-':>9}"
        area = f"{r.area:9.5f}" if r.area == r.area else f"{'-':>9}"
        print(f"{i:>2} {r.name:<46} {t} {fmt_err(r.acc, False):>12} {fmt_err(r.acc, True):>12} {area} {ratio}  "
              f"{r.corners}")
        if r.error:
            print(f"{'':>3} !! {r.error}")


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limits", choices=("standard", "modified"), default="standard")
    ap.add_argument("--repeat", type=int, default=None, help="timed repeats per method (default 5; 1 with --quick)")
    ap.add_argument("--quick", action="store_true", help="repeat 1, fewer ray counts, no 1e6 sampling (< 30 s)")
    args = ap.parse_args(argv)
    repeat = args.repeat if args.repeat is not None else (1 if args.quick else 5)
    repeat = max(1, repeat)
    lo, hi = STANDARD_LIMITS if args.limits == "standard" else MODIFIED_LIMITS
    lo, hi = tuple(map(float, lo)), tuple(map(float, hi))
    expected = EXPECTED_STANDARD if args.limits == "standard" else None
    more_rays = 288 if args.quick else 720
    series = [72, 288] if args.quick else [72, 144, 288, 576, 1152]
    samples = [100_000] if args.quick else [100_000, 1_000_000]

    t_script = time.perf_counter()
    load = os.getloadavg()
    print(f"planar Stewart platform, {args.limits} limits: lo = {[round(x, 5) for x in lo]}, "
          f"hi = {[round(x, 5) for x in hi]}, mode {MODE}")
    print(f"python {platform.python_version()} on {platform.machine()}, {os.cpu_count()} cores, "
          f"load average (1/5/15 min) {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}"
          + ("  [machine busy: times may be inflated]" if load[0] > 0.5 else ""))
    print(f"time = median of {repeat} run(s) after 1 warm-up; errors measured once per method "
          f"(bisection tol {BISECT_TOL:g}, normal search +-{SEARCH:g})")
    print()

    cache: dict[bytes, Accuracy] = {}
    rows: list[Row] = []
    full = tracer_row("tracer, full topology ({tol}, default)", lo, hi, MapOptions(), repeat, cache, expected)
    rows.append(full)
    rows.append(tracer_row("tracer, boundary only ({tol}, default)", lo, hi, MapOptions(interior=False), repeat,
                           cache, expected))
    rows.append(tracer_row("tracer, full topology ({tol})", lo, hi,
                           MapOptions(trace=TraceOptions(chord_tolerance=1e-3)), repeat, cache, expected))
    ref_labels = full.extra.get("boundary_labels")
    ray_rows: dict[int, Row] = {}
    for n in sorted({72, more_rays}):
        ray_rows[n] = ray_row(n, lo, hi, repeat, cache, ref_labels)
    rows += [ray_rows[72], ray_rows[more_rays]]
    for n in samples:
        rows.append(sampling_row(n, lo, hi, repeat, cache))

    ref_time = full.time if full.times else float("nan")
    print_table(rows, ref_time)
    print("err(normal): boundary_error as is; '*' = some points found no boundary within +-"
          f"{SEARCH:g} along their normal and were capped at {SEARCH:g} (sharp-corner artifact).")
    print("err(robust): capped points re-measured along 36 lines through them; '>=0.05' = genuinely "
          "farther than 0.05 from the boundary.")
    capped = [(i, r) for i, r in enumerate(rows, 1) if r.acc and r.acc.n_capped]
    if capped:
        print("capped points: " + ", ".join(f"row {i}: {r.acc.n_capped}/{r.acc.n_points}"
                                             + (f" ({r.acc.n_still_capped} still capped)" if r.acc.n_still_capped else "")
                                             for i, r in capped))
    if full.extra.get("mode") and full.extra["mode"] != MODE:
        print(f"!! tracer mapped mode {full.extra['mode']}, errors are measured against {MODE}")
    if ref_labels is not None:
        print(f"tracer's boundary corners: {' '.join(ref_labels)}")

    # ---- equal accuracy: ray counts until the ray sweep's error matches the tracer's
    print()
    print("ray sweep vs ray count (equal-accuracy search; err = err(robust)):")
    e_tracer = full.acc.robust if full.acc else float("nan")
    match_n: int | None = None
    pts_series: list[tuple[int, float, float]] = []
    for n in sorted(set(series) | {more_rays}):
        r = ray_rows.get(n) or ray_row(n, lo, hi, repeat, cache, ref_labels)
        ray_rows[n] = r
        if not r.times or r.acc is None:
            print(f"  {n:5d} rays: FAILED {r.error}")
            continue
        e = r.acc.robust if not r.acc.n_still_capped else float("inf")
        pts_series.append((n, r.time, e))
        hit = e <= e_tracer
        ratio = r.time / ref_time if ref_time == ref_time else float("nan")
        print(f"  {n:5d} rays: {r.time:8.4f} s  err {e:.2e}  ({ratio:6.2f} x tracer full time)"
              + ("  <= tracer's error" if hit else ""))
        if hit and match_n is None:
            match_n = n
    eq_text: str
    if match_n is not None:
        t_eq = ray_rows[match_n].time
        eq_text = f"{match_n} rays, {t_eq:.4f} s -> speed ratio at equal accuracy {t_eq / ref_time:.2f}"
    else:
        fit = [(n, t, e) for n, t, e in pts_series if math.isfinite(e) and e > 0]
        if len(fit) >= 2 and e_tracer == e_tracer and e_tracer > 0:
            (n1, t1, e1), (n2, t2, e2) = fit[-2], fit[-1]
            p = math.log(e1 / e2) / math.log(n2 / n1) if e1 != e2 else float("nan")
            if p == p and p > 0:
                n_need = n2 * (e2 / e_tracer) ** (1.0 / p)
                t_need = t2 * n_need / n2
                eq_text = (f"not reached up to {max(series)} rays; extrapolated (err ~ N^-{p:.2f}, time ~ N): "
                           f"~{n_need:.0f} rays, ~{t_need:.2f} s -> speed ratio at equal accuracy "
                           f"~{t_need / ref_time:.1f} (extrapolated)")
            else:
                eq_text = f"not reached up to {max(series)} rays (error does not shrink: no extrapolation)"
        else:
            eq_text = f"not reached up to {max(series)} rays"
    print(f"  equal accuracy: {eq_text}")

    # ---- equal accuracy: input sampling (its boundary error shrinks like the sample spacing, ~ n^-1/2)
    print()
    print("input sampling at the tracer's accuracy (err = err(robust); err ~ n^-1/2, time ~ n, extrapolated):")
    samp_text = "no sampling row measured"
    for n, r in zip(samples, [row for row in rows if row.name.startswith("input sampling")]):
        if not r.times or r.acc is None or r.acc.n_still_capped or not (e_tracer == e_tracer and e_tracer > 0):
            continue
        n_need = n * (r.acc.robust / e_tracer) ** 2
        t_need = r.time * n_need / n
        samp_text = (f"{n:.0e} samples: err {r.acc.robust:.2e} in {r.time:.3f} s -> ~{n_need:.1e} samples, "
                     f"~{t_need:.3g} s -> speed ratio at equal accuracy ~{t_need / ref_time:.3g}")
        print(f"  {samp_text}")
    if full.extra.get("points_traced"):
        per_point = ref_time / full.extra["points_traced"] * 1e6
        print(f"tracer full topology: {full.extra['points_traced']} traced points, {per_point:.0f} us per point")

    # ---- summary
    print()
    r72 = ray_rows[72]
    x = full.time if full.times else float("nan")
    y = r72.time if r72.times else float("nan")
    e1 = f"{full.acc.robust:.2e}" if full.acc else "n/a"
    e2 = f"{r72.acc.robust:.2e}" if r72.acc else "n/a"
    print(f"tracer full topology: {x:.4f} s (goal < {GOAL_SECONDS} s: {'met' if x < GOAL_SECONDS else 'NOT met'}); "
          f"ray sweep 72 rays: {y:.4f} s; speed ratio {y / x:.3f}; accuracy tracer {e1} vs ray sweep {e2}")
    print(f"product goal: whole topology < {GOAL_SECONDS} s on one core and >= {GOAL_RATIO:g}x faster than the ray "
          f"sweep at equal or better accuracy; equal accuracy: {eq_text}")
    if full.acc and full.acc.robust < BISECT_TOL:
        print(f"note: the tracer's error {full.acc.robust:.1e} is below boundary_error's resolution "
              f"(bisection tol {BISECT_TOL:g}); read it as '<= {BISECT_TOL:g}'")
    elif full.acc:
        print(f"note: the tracer's error {full.acc.robust:.1e} is well above boundary_error's resolution "
              f"(bisection tol {BISECT_TOL:g}), so it is resolved")
    if full.acc and full.acc.n_capped:
        print(f"note: boundary_error as is reports {full.acc.normal:g} for the tracer: {full.acc.n_capped} of "
              f"{full.acc.n_points} points at a sharp corner see no boundary along their normal (see err(robust))")
    print(f"[benchmark script total {time.perf_counter() - t_script:.1f} s, load now {os.getloadavg()[0]:.2f}]")
    return 0


if __name__ == "__main__":
    sys.exit(main())
