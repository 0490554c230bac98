"""Seeded random limit sets of the planar Stewart platform and their exact areas (independent reference).

Each bound of Table 2.1's limits is moved by a uniform factor in ``[0.75, 1.25]``
(a seeded ``numpy`` generator per set); a leg whose bounds cross is sorted.
The areas come from :mod:`oracles.column_area` on the exact membership of
:mod:`oracles.planar_stewart_exact`, in the home mode ``A+B-`` and in all
modes.  The union of all modes has thin cusps (where the sheets of the modes
``A+B+`` and ``A-B-`` end) that the default 401-row grid misses: up to 2.5e-4
of the area too little.  Its column ``all`` is therefore integrated on
:data:`FINE` (1601 rows, panel tolerance 1e-6).  Measured: seed 13 gives
0.263463 on the fine grid against 0.263396 on the default one; the standard
limits' ``A+B+`` sheet gives 0.4321814 with 1601 rows and tolerance 1e-7
against 0.4321487 by default.  They take tens of seconds each, so ``python -m oracles.planar_stewart_random``
(from ``tests/``) writes them to ``oracles/data/planar_stewart_random.json``;
the tests read that table and recompute a few entries.  Nothing here uses the tracer.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from oracles import planar_stewart_exact as exact
from oracles.column_area import column_area

__all__ = ["random_limits", "ISSUE_CASE", "exact_area", "TABLE", "load_table", "FINE"]

#: Grid rows and panel tolerance of the all-modes column (see the module docstring).
FINE = {"ny": 1601, "tol": 1e-6}

#: The limit set quoted in the issue (the map ran into mode A+B+).
ISSUE_CASE = ((1.5469, 1.71015, 1.08268), (2.23232, 2.48618, 1.65427))
TABLE = Path(__file__).with_name("data") / "planar_stewart_random.json"


def random_limits(seed: int, spread: float = 0.25) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Limits ``(lo, hi)`` with every standard bound scaled by ``U(1 - spread, 1 + spread)``, rounded to 1e-5.

    Examples
    --------
    >>> lo, hi = random_limits(0)
    >>> all(a < b for a, b in zip(lo, hi))
    True
    """
    rng = np.random.default_rng(seed)
    lo0, hi0 = np.asarray(exact.STANDARD[0]), np.asarray(exact.STANDARD[1])
    lo = lo0 * rng.uniform(1 - spread, 1 + spread, 3)
    hi = hi0 * rng.uniform(1 - spread, 1 + spread, 3)
    lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
    return tuple(round(float(t), 5) for t in lo), tuple(round(float(t), 5) for t in hi)


def exact_area(lo, hi, mode: str | None, ny: int = 401, tol: float = 1e-5) -> float:
    """Area of the workspace in ``mode`` (``None``: all modes) by column integration (``ny`` rows, ``tol``)."""
    box = exact.bounding_box(lo, hi)
    return column_area(lambda x, y: exact.reachable_points(x, y, lo, hi, mode), box, ny=ny, tol=tol)


def load_table() -> list[dict]:
    """The stored reference areas (see the module docstring)."""
    return json.loads(TABLE.read_text())


def main(n: int = 40, first: int = 0, table: Path = TABLE) -> None:
    rows = json.loads(table.read_text()) if table.exists() else []
    done = {r["case"] for r in rows}
    cases = ([("issue", ISSUE_CASE)] if first == 0 else []) + [(str(s), random_limits(s)) for s in range(first, n)]
    for name, (lo, hi) in cases:
        if name in done:
            continue
        row = {"case": name, "lo": list(lo), "hi": list(hi),
               "home": exact_area(lo, hi, "A+B-"), "all": exact_area(lo, hi, None, **FINE)}
        rows.append(row)
        print(row, file=sys.stderr, flush=True)
        table.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    # python -m oracles.planar_stewart_random [N [FIRST [TABLE]]]: seeds FIRST..N-1 (the issue case with FIRST = 0)
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 40, int(sys.argv[2]) if len(sys.argv) > 2 else 0,
         Path(sys.argv[3]) if len(sys.argv) > 3 else TABLE)
