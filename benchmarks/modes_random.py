"""Random planar Stewart limit sets: closed and verified, refused, or wrong; time and the self-check's share.

Run from the repository root: ``python benchmarks/modes_random.py`` (reads
``tests/oracles/data/planar_stewart_random.json``).  Prints one line per case
and mode and a summary per mode.
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import tracer  # noqa: E402
from tracer.base.options import MapOptions  # noqa: E402
from tracer.mechanisms import PlanarStewart  # noqa: E402
from oracles.planar_stewart_random import load_table  # noqa: E402

REL = 1e-4


def main() -> None:
    warnings.simplefilter("ignore")
    rows = load_table()
    for mode in ("home", "all"):
        closed = refused = wrong = 0
        total = check = 0.0
        for row in rows:
            t0 = time.perf_counter()
            wmap = tracer.map_workspace(PlanarStewart(row["lo"], row["hi"]), options=MapOptions(mode=mode))
            dt = time.perf_counter() - t0
            total += dt
            check += wmap.stats.get("check_seconds", 0.0)
            err = wmap.area() / row[mode] - 1.0 if row[mode] else float("nan")
            if wmap.status:
                refused += 1
                verdict = "refused"
            elif abs(err) <= REL:
                closed += 1
                verdict = "closed"
            else:
                wrong += 1
                verdict = "WRONG"
            print(f"{mode:4s} {row['case']:>5s} {verdict:8s} area {wmap.area():.6f} ref {row[mode]:.6f} rel {err:+.1e} "
                  f"{dt:5.1f} s (check {wmap.stats.get('check_seconds', 0.0):.1f} s) {wmap.status}", flush=True)
        print(f"== {mode}: {closed} closed and verified, {refused} refused, {wrong} wrong of {len(rows)}; "
              f"{total:.0f} s, self-check {100 * check / max(total, 1e-9):.0f} %", flush=True)


if __name__ == "__main__":
    main()
