"""The self-check of 3-D maps and plane sections (issue 12, item 4), against references that do not use the tracer.

A fixed-orientation Gough-Stewart workspace is an intersection of spherical
shells (:mod:`oracles.shells`: exact slices integrated adaptively, and a
Monte-Carlo estimate).  A volume must be right within 1e-4 relative or carry
a non-empty status; never a wrong figure with an empty status.
"""

from __future__ import annotations

import numpy as np
import pytest

import tracer
from tracer.base.options import MapOptions
from tracer.maps.selfcheck import checkable, self_check
from tracer.maps.spatial import map_spatial
from tracer.mechanisms.gough_stewart import GoughStewart, rotation_and_derivatives
from tracer.mechanisms.planar_parallel import PlanarParallel
from tracer.tasks.slices import horizontal_slice
from tracer.tasks.task import Accessible, FixedIntermediate
from oracles.shells import shell_centres, shell_volume_all, shell_volume_mc

#: End-to-end maps of tens of seconds: outside the README's quick run, run by CI (`-m slow`).
pytestmark = pytest.mark.slow

REL = 1e-4


def irregular_6_6(seed: int) -> dict:
    """An irregular 6-6: joints at random angles and radii, joint heights and strokes differing per leg."""
    rng = np.random.default_rng(seed)
    ab, ap = np.sort(rng.uniform(0, 360, 6)), np.sort(rng.uniform(0, 360, 6))
    rb, rp = rng.uniform(8, 12, 6), rng.uniform(3, 6, 6)
    base = np.column_stack([rb * np.cos(np.radians(ab)), rb * np.sin(np.radians(ab)), rng.uniform(-1, 1, 6)])
    plat = np.column_stack([rp * np.cos(np.radians(ap)), rp * np.sin(np.radians(ap)), rng.uniform(-0.5, 0.5, 6)])
    lo = rng.uniform(9, 11, 6)
    return dict(base=base, platform=plat, lo=lo, hi=lo + rng.uniform(4, 7, 6))


@pytest.fixture(scope="module")
def hexapod_case():
    g = irregular_6_6(5)
    w = [0.0, 0.0, 0.0]
    sm = map_spatial(FixedIntermediate(GoughStewart(**g), w))
    c = shell_centres(g["base"], g["platform"], rotation_and_derivatives(w)[0])
    return g, sm, c


def test_irregular_6_6_fixed_orientation_right_or_refused(hexapod_case):
    g, sm, c = hexapod_case
    above = float(np.max(g["base"][:, 2]))  # the home side: the platform above every base joint
    ref, intervals = shell_volume_all(c, g["lo"], g["hi"], quad_segs=128, epsrel=1e-7, above=above)
    full, _ = shell_volume_all(c, g["lo"], g["hi"], quad_segs=64, epsrel=1e-4)
    mc, se = shell_volume_mc(c, g["lo"], g["hi"], n=200_000, seed=1)
    assert full == pytest.approx(mc, abs=5 * se + 1e-3 * full)  # the two references agree
    if sm.status:
        assert sm.status.startswith("not verified:")
    else:
        assert sm.volume == pytest.approx(ref, rel=REL), f"wrong volume with an empty status: {sm.stats}"
    # the shells also meet below the base (a mirror component): the map says it leaves it out
    assert len(intervals) == 2 and intervals[0][1] < above
    assert sm.stats["check"]["mirror"] > 0 and any("mirror" in n for n in sm.notes)


def test_a_component_beyond_the_z_range_is_refused(hexapod_case, monkeypatch):
    # a map whose z range is cut short (as if the tracer had missed the top of the set): the samples find it
    g, sm, c = hexapod_case
    import tracer.maps.spatial as spatial
    import tracer.maps.spatial_check as spatial_check

    cut = spatial.SpatialMap(**{k: getattr(sm, k) for k in ("mechanism", "workspace", "task", "input_names",
                                                             "label_indices", "lo", "hi", "radiating_point", "mode",
                                                             "label_suffix")})
    cut.points, cut.lines = sm.points, sm.lines
    cut.z_min, cut.z_max = sm.z_min, sm.z_min + 0.5 * (sm.z_max - sm.z_min)
    spatial_check.check_volume(FixedIntermediate(GoughStewart(**g), [0.0, 0.0, 0.0]), cut, [], MapOptions())
    assert cut.status.startswith("not verified:") and "outside the z range" in cut.status


def test_irregular_6_6_upper_part_is_right(hexapod_case):
    # the traced (upper) component alone is right: the volume over the upper z interval of the reference
    g, sm, c = hexapod_case
    _, intervals = shell_volume_all(c, g["lo"], g["hi"], quad_segs=64, epsrel=1e-3)
    upper = max(intervals)
    assert (sm.z_min, sm.z_max) == pytest.approx(upper, abs=1e-4)
    assert sm.stats["check"]["slices_failed"] == 0 and sm.stats["check"]["slices_outside"] == 0


def test_slices_of_a_3d_task_are_checkable():
    g = irregular_6_6(5)
    task = FixedIntermediate(GoughStewart(**g), [0.0, 0.0, 0.0])
    assert checkable(horizontal_slice(task, 9.0)) == ""
    assert "3-dimensional" in checkable(task)


def test_a_slice_is_checked_and_passes():
    # the slice z = 9 of the hexapod, mapped as a planar workspace: the self-check runs on it and passes
    g = irregular_6_6(5)
    section = horizontal_slice(FixedIntermediate(GoughStewart(**g), [0.0, 0.0, 0.0]), 9.0)
    wmap = tracer.map_workspace(section)
    assert wmap.status == "" and wmap.stats["check"]["samples"] > 0 and wmap.stats["check"]["faces"] > 0


TRI = dict(base=[[0, 0], [10, 0], [5, 12]], platform=[[-1, 0], [1, 0], [0, 1.5]], lo=[6, 6, 4], hi=[10, 10, 8])


@pytest.mark.parametrize("task", ["fixed", "free"])
def test_3rpr_check_counts_are_machine_independent(task):
    # the check's budgets are counts, not times: two runs give the same report
    m = PlanarParallel(**TRI)
    form = FixedIntermediate(m, [0.0]) if task == "fixed" else Accessible(m)
    wmap = tracer.map_workspace(form, options=MapOptions(check_samples=0))
    tol = 10.0 * wmap.stats["chord_tolerance"] + 1e-9  # as map_workspace checks
    a = self_check(form, wmap, samples=300, seed=3, tol=tol)
    b = self_check(form, wmap, samples=300, seed=3, tol=tol)
    keys = ("samples", "drawn", "outside", "faces", "infeasible", "corners", "corners_outside")
    assert [a.as_dict()[k] for k in keys] == [b.as_dict()[k] for k in keys]
    assert a.status == "" and a.corners > 0 and a.faces > 0


def _dextrous_mc(m: PlanarParallel, a: float, b: float, box, n: int = 40_000, grid: int = 201, seed: int = 2):
    """Monte-Carlo area of {P : every phi in [a, b] keeps every leg within its limits} (numpy only)."""
    rng = np.random.default_rng(seed)
    lo_box, hi_box = np.asarray(box[0], float), np.asarray(box[1], float)
    p = lo_box + (hi_box - lo_box) * rng.random((n, 2))
    base, plat = np.asarray(TRI3["base"], float), np.asarray(TRI3["platform"], float)
    ok = np.ones(n, bool)
    for phi in np.linspace(a, b, grid):
        c, s = np.cos(phi), np.sin(phi)
        rp = plat @ np.array([[c, -s], [s, c]]).T
        d = np.linalg.norm(p[:, None, :] + rp[None] - base[None], axis=2)
        ok &= np.all((d >= np.asarray(TRI3["lo"])) & (d <= np.asarray(TRI3["hi"])), axis=1)
    frac = float(np.mean(ok))
    area_box = float(np.prod(hi_box - lo_box))
    return area_box * frac, area_box * float(np.sqrt(frac * (1 - frac) / n))


TRI3 = dict(base=[[0, 0], [10, 0], [3, 8]], platform=[[0, 0], [4, 0], [1, 3]], lo=[4, 4, 4], hi=[9, 9, 9])


def test_dextrous_set_keeps_every_component_and_is_checked():
    # the 3-RPR at fixed orientation has three components; its dextrous set over phi in [-0.1, 0.1] has three too
    from tracer.maps.dextrous import map_dextrous

    m = PlanarParallel(**TRI3)
    res = map_dextrous(m, (-0.1, 0.1))
    assert res.status == "" and res.stats["check"]["samples"] > 0
    assert "3 parts" in res.note
    x0, y0, x1, y1 = res.exact.bounds
    mc, se = _dextrous_mc(m, -0.1, 0.1, [[x0 - 1, y0 - 1], [x1 + 1, y1 + 1]])
    assert res.area_exact == pytest.approx(mc, abs=5 * se)
    wmap = res.to_workspace_map()
    assert wmap.check_status == ""


def _plane_annuli_area(centres: np.ndarray, lo, hi, theta: float, z_floor: float) -> float:
    """The vertical plane at ``theta`` of an intersection of shells, above ``z_floor``: annuli in (rho, z)."""
    from shapely.geometry import box

    from oracles.annuli import annuli_region

    e_rho = np.array([np.cos(theta), np.sin(theta), 0.0])
    n = np.array([-np.sin(theta), np.cos(theta), 0.0])
    d2 = (centres @ n) ** 2
    cxy = np.column_stack([centres @ e_rho, centres[:, 2]])
    a = np.sqrt(np.maximum(np.asarray(lo, float) ** 2 - d2, 0.0))
    b = np.sqrt(np.maximum(np.asarray(hi, float) ** 2 - d2, 0.0))
    areas = []
    for segs in (256, 512):  # Richardson, as oracles.annuli.annuli_area
        reg = annuli_region(cxy, a, b, segs).intersection(box(-100.0, z_floor, 100.0, 100.0))
        areas.append(reg.area)
    return (4.0 * areas[1] - areas[0]) / 3.0


@pytest.mark.parametrize("theta", [0.0, 0.3])
def test_6_3_fixed_vertical_plane_is_checked_and_keeps_the_home_side(theta):
    # a vertical plane of the 6-3 at the level orientation: checked, the mirror below the base is a note,
    # and the area is the thesis's (the plane's home side), against annuli in the plane
    from tracer.mechanisms import Stewart63
    from tracer.mechanisms.stewart63 import _PLATFORM_OF_LEG
    from tracer.tasks.slices import vertical_plane

    mech = Stewart63()
    wmap = tracer.map_workspace(vertical_plane(FixedIntermediate(mech, [0.0, 0.0, 0.0]), theta))
    c = shell_centres(mech.base, mech.platform[_PLATFORM_OF_LEG], np.eye(3))
    lo, hi = mech.input_limits.lo, mech.input_limits.hi
    assert wmap.status == "" and wmap.stats["check"]["samples"] > 0
    assert wmap.stats["check"]["mirror"] > 0 and any("mirror" in n for n in wmap.notes)
    assert wmap.area() == pytest.approx(_plane_annuli_area(c, lo, hi, theta, float(mech.base[:, 2].max())), rel=REL)


def test_6_3_thesis_plane_at_25_degrees_without_probes_is_right_or_refused():
    # issue 12: this plane missed part of the set (54.44 against 59.4) with an empty status
    import math

    from tracer.mechanisms import Stewart63
    from tracer.tasks.readings import reading_plane
    from oracles.stewart63_sections import thesis_area

    wmap = tracer.map_workspace(reading_plane(Stewart63(), "thesis", math.radians(25.0)))
    ref = thesis_area(math.radians(25.0))
    if not wmap.status:
        assert wmap.area() == pytest.approx(ref.area, abs=5 * ref.area_se + REL * ref.area)
    else:  # refused: by the self-check, or earlier by the walk (a boundary that does not close)
        assert wmap.status.startswith("not verified:") or "no boundary-consistent curve" in wmap.status
