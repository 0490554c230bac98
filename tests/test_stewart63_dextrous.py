"""The spatial dextrous workspace A[0°, 0°, (-30°) - (30°)] (thesis section 4.3, Fig. 4.5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tracer.base.errors import InvalidInputError
from tracer.mechanisms import Stewart63
import oracles.stewart63_exact as exact
from tracer.maps.spatial_dextrous import map_spatial_dextrous

MECH = Stewart63()
RANGE = (math.radians(-30.0), math.radians(30.0))


@pytest.fixture(scope="module")
def dex():
    return map_spatial_dextrous(MECH, [0.0, 0.0, 0.0], 2, RANGE, volume=False, exact_heights=2)


@pytest.mark.slow
def test_topology_a_prime_c_prime_i_prime_to_n_prime(dex):
    smap = dex.result
    assert (len(smap.points), len(smap.lines), len(smap.surfaces)) == (8, 18, 12)
    assert smap.label_suffix == " [0°, 0°, (-30°) - (30°)]"
    top = max(smap.points, key=lambda p: p.r[2])
    bottom = min(smap.points, key=lambda p: p.r[2])
    assert np.allclose(top.r[:2], 0, atol=1e-9) and np.allclose(bottom.r[:2], 0, atol=1e-9)


@pytest.mark.slow
def test_z_range_matches_both_members(dex):
    # the intersection's top is A[0,0,-30]'s top; its bottom the on-axis point C' (z = 6.535)
    lo30, hi30 = exact.z_extent(MECH, [0, 0, RANGE[0]], MECH.input_limits.lo, MECH.input_limits.hi)
    assert dex.result.z_max == pytest.approx(hi30, abs=1e-7)
    assert dex.result.z_min == pytest.approx(6.5352411, abs=1e-6) and dex.result.z_min > lo30


@pytest.mark.slow
def test_every_point_feasible_at_both_ends_and_the_mid_angle(dex):
    assert dex.mid_violation == 0.0  # check (2.31)
    for c in dex.result.lines:
        for u in c.r[:: max(1, c.n_points // 10)]:
            for gamma in (RANGE[0], 0.0, RANGE[1]):
                assert exact.is_inside(MECH, [0, 0, gamma], u, tol=1e-9)


@pytest.mark.slow
def test_exact_set_equals_the_intersection_on_slices(dex):
    assert len(dex.exact_slices) == 2
    for z, a_int, a_exact, haus in dex.exact_slices:
        assert a_exact == pytest.approx(a_int, rel=1e-9) and haus < 1e-9


@pytest.mark.slow
def test_three_fold_symmetry(dex):
    pts = np.array([p.r for p in dex.result.points])
    c, s = math.cos(2 * math.pi / 3), math.sin(2 * math.pi / 3)
    rot = pts @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]).T
    assert max(np.min(np.linalg.norm(pts - q, axis=1)) for q in rot) < 1e-7


def test_bad_ranges():
    with pytest.raises(InvalidInputError, match="greater than max"):
        map_spatial_dextrous(MECH, [0, 0, 0], 2, (RANGE[1], RANGE[0]), volume=False)
    with pytest.raises(InvalidInputError, match="finite"):
        map_spatial_dextrous(MECH, [0, 0, 0], 2, (float("nan"), 0.1), volume=False)
    with pytest.raises(InvalidInputError, match="index"):
        map_spatial_dextrous(MECH, [0, 0, 0], 5, RANGE, volume=False)
