"""Random 6-6 Gough-Stewart geometries: the home pose, and the level-orientation volume right, refused or wrong.

Run from the repository root: ``python benchmarks/gough_random.py [family ...]`` (reads
``tests/oracles/data/gough_random.json``, written by ``python -m oracles.gough_random`` from ``tests/``).
For each geometry: the home pose (its smallest margin to the strokes in half-strokes, checked by leg lengths
recomputed in the oracle, and its time), then ``map_spatial`` at the level orientation against the shells'
volume on the home side.  A map is *closed* when its status is empty and its volume within 1e-4 relative,
*refused* when its status is not empty, and *wrong* otherwise.
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

import tracer  # noqa: E402
from tracer.mechanisms.gough_stewart import GoughStewart  # noqa: E402
from oracles.gough_random import TABLE_CASES, irregular_6_6, leg_lengths, load_table, paired_6_6  # noqa: E402

REL = 1e-4
GENERATORS = {"paired": paired_6_6, "irregular": irregular_6_6}


def main(families: list[str]) -> None:
    warnings.simplefilter("ignore")
    table = load_table()
    for family in families:
        closed = refused = wrong = 0
        errors, seconds, check = [], 0.0, 0.0
        for fam, seed in TABLE_CASES:
            if fam != family:
                continue
            g = GENERATORS[family](seed)
            m = GoughStewart(**g)
            t0 = time.perf_counter()
            u, w = m.home()
            t_home = time.perf_counter() - t0
            v = leg_lengths(g, u, w)
            margin = float(np.min(np.minimum(v - g["lo"], g["hi"] - v) / (0.5 * (g["hi"] - g["lo"]))))
            t0 = time.perf_counter()
            sm = tracer.map_spatial(tracer.FixedIntermediate(m, [0.0, 0.0, 0.0]))
            dt = time.perf_counter() - t0
            seconds += dt
            check += sm.stats.get("check_seconds", 0.0)
            ref = table[f"{family}-{seed}"]["volume"]
            err = sm.volume / ref - 1.0
            if sm.status:
                refused += 1
                verdict = "refused"
            elif abs(err) <= REL:
                closed += 1
                verdict = "closed"
                errors.append(abs(err))
            else:
                wrong += 1
                verdict = "WRONG"
            print(f"{family:9s} {seed:2d}  home margin {margin:7.4f} (tilt {np.degrees(np.abs(w)).max():5.1f} deg, "
                  f"{t_home:.2f} s)  volume {sm.volume:11.5f}  reference {ref:11.5f}  error {err:+.2e}  "
                  f"{dt:5.1f} s  {verdict} {sm.status}", flush=True)
        n = closed + refused + wrong
        print(f"{family}: {closed} closed, {refused} refused, {wrong} wrong of {n}; largest error of the closed "
              f"{max(errors) if errors else float('nan'):.2e}; {seconds:.1f} s, self-check {check:.1f} s "
              f"({100 * check / max(seconds, 1e-9):.0f} %)", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:] or list(GENERATORS))
