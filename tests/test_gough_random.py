"""Random 6-6 geometries (issue 12, "any geometry"): a home pose is found within the limits, deterministically,
the old home is kept where it was found, a geometry with no pose is refused with what was tried, and the map at
the level orientation is right (1e-4 relative against the intersection of shells) or refused.

The references do not use the tracer: leg lengths recomputed from the pose with a rotation written out in
:mod:`oracles.gough_random`, and the shells (:mod:`oracles.shells`, :mod:`oracles.annuli`).
"""

from __future__ import annotations

import numpy as np
import pytest

import tracer
from tracer.base.errors import InvalidInputError
from tracer.mechanisms.gough_stewart import GoughStewart, circular_layout
from tracer.tasks.slices import horizontal_slice
from oracles.annuli import shell_slice_area
from oracles.gough_random import irregular_6_6, leg_lengths, level_reference, load_table, paired_6_6
from oracles.shells import shell_centres

REL = 1e-4
FAMILIES = {"paired": paired_6_6, "irregular": irregular_6_6}
#: Seeds whose home the mid-stroke solve and the vertical line did not find (measured before the max-min search:
#: paired 8 of 60 seeds, irregular 27 of 60).
OLD_FAILED = {"paired": (5, 6, 10, 11, 13), "irregular": (1, 2, 6, 7, 9, 10, 12, 13)}
CASES = [(fam, s) for fam in FAMILIES for s in list(range(8)) + [s for s in OLD_FAILED[fam] if s >= 8]]


@pytest.mark.parametrize("family, seed", CASES)
def test_home_is_found_within_the_limits_in_the_up_mode(family, seed):
    g = FAMILIES[family](seed)
    m = GoughStewart(**g)
    u, w = m.home()
    v = leg_lengths(g, u, w)  # independent: the rotation written out in the oracle
    assert np.all(v >= g["lo"] - 1e-9) and np.all(v <= g["hi"] + 1e-9), (v, g["lo"], g["hi"])
    assert u[2] > float(np.max(g["base"][:, 2]))
    assert np.all(np.abs(w) < 1.5)
    # deterministic: a fresh mechanism finds the same pose, to the bit
    u2, w2 = GoughStewart(**g).home()
    assert np.array_equal(u, u2) and np.array_equal(w, w2)


@pytest.mark.parametrize("family", list(FAMILIES))
def test_the_search_finds_an_interior_pose_where_the_old_one_failed(family):
    # the seeds where the old search raised: every one is found now, with a margin of at least 0.1 half-stroke
    for seed in OLD_FAILED[family]:
        g = FAMILIES[family](seed)
        m = GoughStewart(**g)
        u, w = m.home()
        v = leg_lengths(g, u, w)
        half = 0.5 * (g["hi"] - g["lo"])
        margin = float(np.min(np.minimum(v - g["lo"], g["hi"] - v) / half))
        assert margin >= 0.1, (seed, margin)
        # the up mode: every platform joint above the base
        assert np.all(u[2] + (g["platform"] @ _rot(w).T)[:, 2] > float(np.max(g["base"][:, 2])))


def _rot(w):
    from oracles.gough_random import _rotation

    return _rotation(w)


def test_an_existing_home_is_unchanged():
    # the paths before the max-min search give the same poses as before it (values from the previous version):
    # the mid-stroke solve (paired seed 0) and the vertical line through the centroid (irregular seed 5)
    u, w = GoughStewart(**paired_6_6(0)).home()
    assert u.tolist() == [1.760742511796918, -2.2682822622507013, 11.28309852987688]
    assert w.tolist() == [-0.06142220373230395, -0.07577969732289712, -0.7810872993305661]
    u, w = GoughStewart(**irregular_6_6(5)).home()
    assert u.tolist() == [-1.9459892094879856, -0.21520309306123997, 9.736635135660176]
    assert w.tolist() == [0.0, 0.0, 0.0]


def test_passive_joint_limits_are_kept_by_the_search():
    # irregular seed 1 with 40 deg cones at every joint: the home lies within the strokes and the cones
    g = irregular_6_6(1)
    m = GoughStewart(**g, base_max_deg=40.0, platform_max_deg=40.0)
    u, w = m.home()
    v = leg_lengths(g, u, w)
    assert np.all(v >= g["lo"] - 1e-9) and np.all(v <= g["hi"] + 1e-9)
    legs = u[None] + g["platform"] @ _rot(w).T - g["base"]
    e = legs / np.linalg.norm(legs, axis=1)[:, None]
    assert np.all(np.degrees(np.arccos(np.clip(e[:, 2], -1, 1))) <= 40.0 + 1e-7)  # base axes +z
    normal = _rot(w) @ np.array([0.0, 0.0, -1.0])  # platform axes -z, turned with the platform
    assert np.all(np.degrees(np.arccos(np.clip(-e @ normal, -1, 1))) <= 40.0 + 1e-7)


@pytest.mark.parametrize(
    "lo, hi, kw, worst",
    [
        ([20, 20, 20, 3, 3, 3], [21, 21, 21, 4, 4, 4], {}, "short of its min"),  # legs that cannot be both
        ([2] * 6, [3] * 6, {}, "past its max"),  # too short to reach across the base
        ([10] * 6, [16] * 6, dict(base_max_deg=5, platform_max_deg=5), "past its limit"),  # cones too narrow
    ],
)
def test_no_pose_is_refused_with_what_was_tried(lo, hi, kw, worst):
    base = circular_layout(10.0, [-10, 10, 110, 130, 230, 250])
    platform = circular_layout(5.0, [-50, 50, 70, 170, 190, 290])
    with pytest.raises(InvalidInputError, match="found no pose") as info:
        GoughStewart(base, platform, lo, hi, **kw).home()
    text = str(info.value)
    for part in ("Gauss-Newton", "vertical through the centroid", "max-min search", "heights z", "tilts up to",
                 "yaws up to", "up mode", "The best pose", worst, "give home"):
        assert part in text, (part, text)


SLICE_CASES = [("paired", 5), ("paired", 10), ("paired", 13), ("irregular", 1), ("irregular", 2),
               ("irregular", 7), ("irregular", 9), ("irregular", 12)]


@pytest.mark.parametrize("family, seed", SLICE_CASES)
def test_level_slice_is_right_or_refused(family, seed):
    """A horizontal slice of the level orientation through the middle of the shells' upper z interval:
    every component's area within 1e-4 relative of the exact annuli, or a non-empty status."""
    g = FAMILIES[family](seed)
    c = shell_centres(g["base"], g["platform"], np.eye(3))
    row = load_table()[f"{family}-{seed}"]
    z0, z1 = max(row["intervals"])
    z = 0.5 * (z0 + z1)
    wmap = tracer.map_workspace(horizontal_slice(tracer.FixedIntermediate(GoughStewart(**g), [0.0, 0.0, 0.0]), z))
    ref = shell_slice_area(c, g["lo"], g["hi"], z)
    if wmap.status:
        pytest.fail(f"refused: {wmap.status}")  # none is refused now: a refusal would be news
    assert wmap.area() == pytest.approx(ref, rel=REL)


def test_a_hole_no_corner_reaches_is_traced():
    # paired seed 12 at z = 8.7365: leg 1's inner sphere cuts a disc (area 2.19) inside the slice that no other
    # leg's circle meets, so no corner leads to it; it was counted in the area (57.584 against 55.395)
    g, z = paired_6_6(12), 8.736529435003657
    c = shell_centres(g["base"], g["platform"], np.eye(3))
    wmap = tracer.map_workspace(horizontal_slice(tracer.FixedIntermediate(GoughStewart(**g), [0.0, 0.0, 0.0]), z))
    assert wmap.status == ""
    assert wmap.area() == pytest.approx(shell_slice_area(c, g["lo"], g["hi"], z), rel=1e-6)
    roles = [role for role, _ in wmap.cycle_roles()]
    assert roles.count("hole") == 1 and roles.count("outer") == 1


#: The volume cases: geometries whose home only the max-min search finds; four of them were wrong with an
#: empty status before (paired 2: the z range stepped over to the mirror image, twice the volume; paired 12,
#: irregular 1 and irregular 6: a hole of the slices that no corner reaches, +5e-4, +5e-4 and +4e-4).
#: Measured now (benchmarks/gough_random.py): every one within 4e-7.
VOLUME_CASES = [("paired", 2), ("paired", 5), ("paired", 6), ("paired", 10), ("paired", 12), ("irregular", 1),
                ("irregular", 2), ("irregular", 6), ("irregular", 7)]


@pytest.mark.slow
@pytest.mark.parametrize("family, seed", VOLUME_CASES)
def test_level_volume_is_right_or_refused(family, seed):
    """The volume at the level orientation against the shells on the home side (stored in
    oracles/data/gough_random.json; one is recomputed below): within 1e-4 relative, or a non-empty status."""
    g = FAMILIES[family](seed)
    sm = tracer.map_spatial(tracer.FixedIntermediate(GoughStewart(**g), [0.0, 0.0, 0.0]))
    ref = load_table()[f"{family}-{seed}"]["volume"]
    if sm.status:
        assert sm.status.startswith("not verified:"), sm.status
    else:
        assert sm.volume == pytest.approx(ref, rel=REL), f"wrong volume with an empty status: {sm.stats}"


@pytest.mark.slow
def test_stored_reference_is_recomputed():
    row = load_table()["paired-5"]
    vol, intervals = level_reference(paired_6_6(5))
    assert vol == pytest.approx(row["volume"], rel=1e-7)
    assert np.allclose(np.ravel(intervals), np.ravel(row["intervals"]), atol=1e-9)


def test_the_z_range_stays_on_the_home_side_of_the_base():
    """Paired seed 1: the shells' intersection has an interval below the base (the mirror image) and one above.

    An SLSQP start that ran into the mirror image stopped beyond the home-side constraint it was given (z = -5.13);
    taken as the bottom, it made the z range take in the mirror.  The range must be the home interval of the
    shells (:func:`oracles.shells.shell_intervals`, by scan and bisection, independent of the tracer).
    """
    from oracles.shells import shell_intervals

    g = paired_6_6(1)
    c = shell_centres(g["base"], g["platform"], np.eye(3))
    top = float(np.max(np.asarray(g["base"], float)[:, 2]))
    home = [iv for iv in shell_intervals(c, g["lo"], g["hi"]) if iv[1] > top]
    assert len(home) == 1 and home[0][0] > top
    sm = tracer.map_spatial(tracer.FixedIntermediate(GoughStewart(**g), [0.0, 0.0, 0.0]), volume=False)
    assert (sm.z_min, sm.z_max) == pytest.approx(home[0], abs=1e-4)  # the scan's polygons: 5e-5 (as test_gough_stewart)
