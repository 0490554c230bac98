"""Seeded random 6-6 Gough-Stewart geometries, and their fixed-orientation volumes by the shells (numpy, shapely, scipy).

Two families:

* :func:`paired_6_6`: base joints on a circle of radius ``U(8, 12)`` (each
  joint its own radius) in pairs at ``0, 120, 240 deg +- U(5, 25) deg``;
  platform joints on a circle of radius ``U(4, 7)`` in pairs about the same
  angles turned by 60 deg (``60, 180, 300 deg +- U(5, 25) deg``); leg ``i``
  joins base joint ``i`` to platform joint ``i``; strokes ``lo = U(8, 11)``,
  ``hi = lo + U(4, 8)`` per leg;
* :func:`irregular_6_6`: six joints at sorted uniform angles on each circle
  (radii ``U(8, 12)`` and ``U(3, 6)``), joint heights ``U(-1, 1)`` (base) and
  ``U(-0.5, 0.5)`` (platform), ``lo = U(9, 11)``, ``hi = lo + U(4, 7)``
  (as ``tests/test_selfcheck_spatial.py``).

:func:`level_reference` is the volume of the intersection of the six shells
at the level orientation on the map's home side (every z interval that reaches
above the highest base joint), with its z intervals
(:func:`oracles.shells.shell_volume_all`).  They take tens of seconds each, so
``python -m oracles.gough_random`` (from ``tests/``) writes them to
``oracles/data/gough_random.json``; the tests read that table and recompute one
entry.  Nothing here uses the tracer.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from oracles.shells import shell_centres, shell_intervals, shell_volume_all

__all__ = ["paired_6_6", "irregular_6_6", "level_reference", "leg_lengths", "load_table", "TABLE", "TABLE_CASES"]

TABLE = Path(__file__).with_name("data") / "gough_random.json"
#: The geometries whose references :data:`TABLE` stores: ``(family, seed)``.
TABLE_CASES = [("paired", s) for s in range(14)] + [("irregular", s) for s in range(14)]


def paired_6_6(seed: int) -> dict:
    """The paired family (see the module docstring); a dict of ``base, platform, lo, hi``."""
    rng = np.random.default_rng(seed)
    rb, rp = rng.uniform(8, 12, 6), rng.uniform(4, 7, 6)
    db, dp = rng.uniform(5, 25, 3), rng.uniform(5, 25, 3)
    ab = np.array([[120.0 * k - db[k], 120.0 * k + db[k]] for k in range(3)]).ravel()
    ap = np.array([[120.0 * k + 60.0 - dp[k], 120.0 * k + 60.0 + dp[k]] for k in range(3)]).ravel()
    base = np.column_stack([rb * np.cos(np.radians(ab)), rb * np.sin(np.radians(ab)), np.zeros(6)])
    plat = np.column_stack([rp * np.cos(np.radians(ap)), rp * np.sin(np.radians(ap)), np.zeros(6)])
    lo = rng.uniform(8, 11, 6)
    return dict(base=base, platform=plat, lo=lo, hi=lo + rng.uniform(4, 8, 6))


def irregular_6_6(seed: int) -> dict:
    """The irregular family (see the module docstring)."""
    rng = np.random.default_rng(seed)
    ab, ap = np.sort(rng.uniform(0, 360, 6)), np.sort(rng.uniform(0, 360, 6))
    rb, rp = rng.uniform(8, 12, 6), rng.uniform(3, 6, 6)
    base = np.column_stack([rb * np.cos(np.radians(ab)), rb * np.sin(np.radians(ab)), rng.uniform(-1, 1, 6)])
    plat = np.column_stack([rp * np.cos(np.radians(ap)), rp * np.sin(np.radians(ap)), rng.uniform(-0.5, 0.5, 6)])
    lo = rng.uniform(9, 11, 6)
    return dict(base=base, platform=plat, lo=lo, hi=lo + rng.uniform(4, 7, 6))


def _rotation(w) -> np.ndarray:
    """``Ry(beta) Rx(alpha) Rz(gamma)`` (radians), written out here (not the tracer's)."""
    a, b, g = (float(t) for t in w)
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    rz = np.array([[np.cos(g), -np.sin(g), 0], [np.sin(g), np.cos(g), 0], [0, 0, 1]])
    return ry @ rx @ rz


def leg_lengths(g: dict, u, w) -> np.ndarray:
    """``|P + R(w) p_i - b_i|`` of a pose ``(u, w)`` of geometry ``g``: an independent check of a home pose."""
    rot = _rotation(w)
    return np.linalg.norm(np.asarray(u, float)[None] + np.asarray(g["platform"], float) @ rot.T
                          - np.asarray(g["base"], float), axis=1)


def level_reference(g: dict, quad_segs: int = 128, epsrel: float = 1e-7) -> tuple[float, list[tuple[float, float]]]:
    """``(volume on the home side, every z interval)`` of the shells at the level orientation.

    The home side is every z interval of the intersection that reaches above
    the highest base joint, each in full: an interval below the base is the
    mirror image (left out by the map, as the thesis does), but one that
    crosses the base plane is one connected set, and all of it is reachable.
    """
    c = shell_centres(g["base"], g["platform"], np.eye(3))
    top = float(np.max(np.asarray(g["base"], float)[:, 2]))
    intervals = shell_intervals(c, g["lo"], g["hi"])
    home = [iv for iv in intervals if iv[1] > top]
    vol, _ = shell_volume_all(c, g["lo"], g["hi"], quad_segs=quad_segs, epsrel=epsrel, intervals=home)
    return vol, intervals


def load_table() -> dict[str, dict]:
    """The stored references: ``{"family-seed": {"volume": ..., "intervals": [[z0, z1], ...]}}``."""
    return json.loads(TABLE.read_text())


def _write_table() -> None:
    """Compute every reference of :data:`TABLE_CASES` (minutes) and write :data:`TABLE`."""
    gens = {"paired": paired_6_6, "irregular": irregular_6_6}
    out = {}
    for family, seed in TABLE_CASES:
        vol, intervals = level_reference(gens[family](seed))
        out[f"{family}-{seed}"] = {"volume": vol, "intervals": [list(iv) for iv in intervals]}
        print(family, seed, vol, intervals, file=sys.stderr, flush=True)
    TABLE.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    _write_table()
