"""General 3-RPR geometries at fixed orientation in mode all (vs intersections of annuli) and at free orientation.

Run from the repository root: ``python benchmarks/modes_3rpr.py``.  Each line: verdict (closed = area
within 1e-4 of the reference and an empty status; refused = non-empty status; WRONG otherwise),
time and the self-check's share.
"""

from __future__ import annotations

import math
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

import tracer  # noqa: E402
from tracer.mechanisms.planar_parallel import PlanarParallel  # noqa: E402
from tracer.tasks.task import FixedIntermediate  # noqa: E402
from oracles.annuli import annuli_area, annuli_region  # noqa: E402

_FREE = Path(__file__).resolve().parents[1] / "tests" / "oracles" / "data" / "rpr_free.json"
#: Free-orientation references (exact membership, column integration: ``python -m oracles.rpr_free``).
FREE_REFERENCES = __import__("json").loads(_FREE.read_text()) if _FREE.exists() else {}

GEOMETRIES = {
    "kite": dict(base=[[0, 0], [10, 0], [5, 12]], platform=[[-1, 0], [1, 0], [0, 1.5]], lo=[6, 6, 4], hi=[10, 10, 8]),
    "skew": dict(base=[[0, 0], [9, -1], [4, 10]], platform=[[0, 0], [3, 0], [1.5, 2]], lo=[5, 4, 3], hi=[9, 8, 6]),
    "tri": dict(base=[[0, 0], [10, 0], [3, 8]], platform=[[0, 0], [4, 0], [1, 3]], lo=[4, 4, 4], hi=[9, 9, 9]),
    "wide": dict(base=[[0, 0], [12, 0], [6, 10]], platform=[[-2, 0], [2, 0], [0, 2]], lo=[3, 3, 3], hi=[8, 8, 8]),
    "thin": dict(base=[[0, 0], [8, 0], [4, 6]], platform=[[0, 0], [2, 0], [1, 1]], lo=[5, 5, 5], hi=[6, 6, 6]),
    "offset": dict(base=[[0, 0], [9, 1], [2, 9]], platform=[[0, 0], [2.5, 0.5], [0.5, 2]], lo=[4, 4, 3], hi=[8, 8, 7]),
}


def main() -> None:
    warnings.simplefilter("ignore")
    for name, g in GEOMETRIES.items():
        m = PlanarParallel(**g)
        for phi in (0.0, 0.4):
            c, s = math.cos(phi), math.sin(phi)
            centres = np.asarray(g["base"], float) - np.asarray(g["platform"], float) @ np.array([[c, -s], [s, c]]).T
            ref = annuli_area(centres, g["lo"], g["hi"])
            parts = annuli_region(centres, g["lo"], g["hi"], 256)
            n_parts = len(getattr(parts, "geoms", [parts]))
            t0 = time.perf_counter()
            try:
                wmap = tracer.map_workspace(FixedIntermediate(m, [phi], mode="all"))
                area, status = wmap.area(), wmap.status
                share = wmap.stats.get("check_seconds", 0.0)
            except tracer.TracerError as exc:
                area, status, share = 0.0, f"error: {exc}", 0.0
            dt = time.perf_counter() - t0
            verdict = "refused" if status else ("closed" if abs(area - ref) <= 1e-4 * ref else "WRONG")
            print(f"fixed {name:5s} phi={phi:.1f} parts={n_parts} {verdict:8s} area {area:.6f} ref {ref:.6f} "
                  f"{dt:5.1f} s (check {share:.1f} s) {status}", flush=True)
        t0 = time.perf_counter()
        try:
            wmap = tracer.map_workspace(m)
            area, status, share = wmap.area(), wmap.status, wmap.stats.get("check_seconds", 0.0)
        except tracer.TracerError as exc:
            area, status, share = 0.0, f"error: {exc}", 0.0
        dt = time.perf_counter() - t0
        ref = FREE_REFERENCES.get(name, {}).get("area")
        if status:
            verdict = "refused"
        elif ref is None:
            verdict = "closed?"
        else:
            verdict = "closed" if abs(area - ref) <= 1e-4 * ref else "WRONG"
        ref_text = f" ref {ref:.6f}" if ref is not None else ""
        print(f"free  {name:5s} {verdict:8s} area {area:.6f}{ref_text} {dt:5.1f} s "
              f"(check {share:.1f} s) {status}", flush=True)


if __name__ == "__main__":
    main()
