"""Further cycles that lie inside the walked region (local boundaries) are left out of an every-component map.

The 6-3 platform's thesis plane at 25° (and its copies 35°, 85°, 95°) has a
corner inside its region, where the boundary of a lobe of flipped poses meets
the level poses' curves; walked as a further component it went round that
lobe (area 10.84), which lies inside the region: the self-check's even-odd
region took it for a hole and refused the plane (86 of 702 samples outside),
so the thesis fan's volume was NaN.  The end-to-end checks against the
exact-membership oracle are in ``tests/test_fan.py`` (slow).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from tracer.base.options import MapOptions
from tracer.maps.fan import _plane_task, reading_section
from tracer.maps.workspace import _not_local
from tracer.mechanisms import Stewart63


def _square(x0: float, y0: float, a: float, ccw: bool = True) -> np.ndarray:
    ring = np.array([[x0, y0], [x0 + a, y0], [x0 + a, y0 + a], [x0, y0 + a], [x0, y0]], float)
    return ring if ccw else ring[::-1].copy()


def _explorer(outer: np.ndarray, rings: list[np.ndarray]):
    curves = [SimpleNamespace(trace=SimpleNamespace(r=r)) for r in [outer, *rings]]
    return SimpleNamespace(curves=curves, boundary=[(0, 0, outer.shape[0] - 1)]), \
        [[(k + 1, 0, r.shape[0] - 1)] for k, r in enumerate(rings)]


def test_only_same_turn_cycles_inside_the_region_are_left_out():
    """Squares against the outer square [0, 10]^2 (counter-clockwise, as the walk goes)."""
    rings = [
        _square(1.0, 1.0, 2.0),               # inside, same turn: a local boundary -> left out
        _square(5.0, 5.0, 4.0, ccw=False),    # inside, the other turn: a hole -> kept
        _square(6.0, 6.0, 1.0),               # inside that hole: a component in it -> kept
        _square(9.0, 1.0, 3.0),               # partly outside -> kept
        _square(20.0, 0.0, 1.0),              # outside -> kept
        _square(0.0, 0.0, 3.0),               # inside, two sides on the outer boundary's -> left out
        _square(10.0, 5.0, 1e-3),             # a small component just outside (area below tol x length) -> kept
        _square(9.9 + 1e-4, 7.0, 0.1),        # a sliver of 1e-5 beyond the outer boundary (< tol x length) -> left out
    ]
    explorer, cycles = _explorer(_square(0.0, 0.0, 10.0), rings)
    assert _not_local(explorer, cycles, 1e-2) == [False, True, True, True, True, False, True, False]


def test_a_clockwise_outer_boundary_flips_the_turns():
    explorer, cycles = _explorer(_square(0.0, 0.0, 10.0, ccw=False),
                                 [_square(1.0, 1.0, 2.0, ccw=False), _square(4.0, 4.0, 2.0)])
    assert _not_local(explorer, cycles, 1e-6) == [False, True]


def test_no_outer_boundary_keeps_every_cycle():
    explorer, cycles = _explorer(np.zeros((0, 2)), [_square(1.0, 1.0, 2.0)])
    explorer.boundary = []
    assert _not_local(explorer, cycles, 1e-6) == [True]


def test_thesis_plane_25_closes_in_the_fan():
    """The fan's own mapping of the plane (every component, boundary only, the reading's probes): closed,
    self-checked, one cycle, the area of the exact-membership oracle (``oracles.stewart63_sections
    .thesis_area``, 400 columns: 59.42475 +- 0.0017; checked live in ``tests/test_fan.py``), within 2e-3."""
    mech = Stewart63()
    section, _, _ = reading_section(mech, "thesis")
    options = MapOptions(interior=False, probe_rays=mech.plane_reading("thesis", 0.0).probe_rays)
    wmap, status, nudged, _ = _plane_task(section, math.radians(25.0), options, True)
    assert status == "" and not nudged
    assert wmap.check_status == "" and wmap.stats["check"]["outside"] == 0
    assert wmap.extra_cycles == []
    assert wmap.area() == pytest.approx(59.42475, abs=2e-3)
