"""The exact membership test of the serial 3R arm against brute force, closed forms and the thesis."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from matplotlib.path import Path
from scipy.optimize import minimize_scalar

from tracer.mechanisms.serial3r import SERIAL_LIMITS, SERIAL_LINKS, Serial3R
from oracles.serial3r_exact import (  # _branch_margins: the per-branch margin, for Brent
    HI,
    LINKS,
    LO,
    _branch_margins,
    arc_radius_hi,
    arc_radius_km,
    configurations,
    inner_radius,
    margin,
    outer_radius,
    reachable,
    reachable_points,
    sample_area,
    t2_hi,
    t3_km,
)

__all__: list[str] = []

S3 = math.sqrt(3.0)
PI3 = math.pi / 3.0
#: A = (1 1 1), B = (1 0 0), C = (0 1 1), D = (0 0 0): where the near arc meets the rest.
CORNERS = {"A": (0.0, 3.0 * S3), "B": (4.5, 1.5 * S3), "C": (4.5, -1.5 * S3), "D": (0.0, -3.0 * S3)}
#: Upper-half boundary arcs (centre, radius, from, to): far arc, cd about J2, dA about J3, near arc.
ARCS = [((0.0, 0.0), 7.0, 0.0, PI3), ((2.0, 2.0 * S3), 3.0, PI3, 2 * PI3),
        ((1.0, 3.0 * S3), 1.0, 2 * PI3, math.pi), ((0.0, 0.0), math.sqrt(27.0), math.pi / 2, 0.0)]
#: Green's theorem on ARCS, doubled: 2 (49 pi/6 + (3 pi/2 + 3 sqrt3) + (pi/6 + sqrt3/2) - 27 pi/4).
AREA = 37.0 * math.pi / 6.0 + 7.0 * S3
OTHER = ((-1.0, 0.2, -2.5), (2.5, 1.5, -0.3))  # asymmetric limits, t3 < 0 only


def fk(t: np.ndarray, links=LINKS) -> np.ndarray:
    """Eq. (2.16) for ``t`` of shape ``(..., 3)``."""
    phi = np.cumsum(np.asarray(t, float), axis=-1)
    return np.stack([np.cos(phi) @ np.asarray(links), np.sin(phi) @ np.asarray(links)], axis=-1)


def t_samples(lo, hi, n_grid: int, n_random: int, seed: int) -> np.ndarray:
    """A grid of joint angles (limits included, so its faces map onto the boundary) plus random ones."""
    axes = [np.linspace(a, b, n_grid) for a, b in zip(lo, hi)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return np.vstack([grid, np.random.default_rng(seed).uniform(lo, hi, (n_random, 3))])


def arc_distance(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Distance from points to the boundary (the four ARCS and their mirror images)."""
    y = np.abs(y)
    out = np.full(x.shape, np.inf)
    for (cx, cy), rad, a0, a1 in ARCS:
        lo_a, hi_a = min(a0, a1), max(a0, a1)
        ang = np.arctan2(y - cy, x - cx)
        on = (ang >= lo_a) & (ang <= hi_a)
        ends = [np.hypot(x - cx - rad * math.cos(a), y - cy - rad * math.sin(a)) for a in (a0, a1)]
        dist = np.where(on, np.abs(np.hypot(x - cx, y - cy) - rad), np.minimum(*ends))
        out = np.minimum(out, dist)
    return out


def closed_form_region() -> Path:
    """The thesis's Figure 2.5 region as a polygon (ARCS and their mirror images)."""
    pts = [np.column_stack([c[0] + r * np.cos(a), c[1] + r * np.sin(a)])
           for c, r, a0, a1 in ARCS for a in [np.linspace(a0, a1, 4000)]]
    upper = np.vstack(pts)
    return Path(np.vstack([upper, upper[::-1] * [1.0, -1.0]]))


def test_constants_and_forward_kinematics_match_the_tracer() -> None:
    assert LINKS == SERIAL_LINKS and (LO, HI) == SERIAL_LIMITS
    arm, t = Serial3R(), t_samples(LO, HI, 3, 20, seed=1)
    np.testing.assert_allclose(fk(t), [arm.outputs(v, np.zeros(0)) for v in t], atol=1e-13)


@pytest.mark.parametrize("limits", [(LO, HI), OTHER], ids=["thesis", "asymmetric"])
def test_forward_kinematics_samples_are_reachable(limits) -> None:
    """No false negatives: every image of a feasible t, faces of the box included, is reachable."""
    lo, hi = limits
    u = fk(t_samples(lo, hi, 13, 3000, seed=2))
    m, _ = configurations(u[:, 0], u[:, 1], lo, hi, n_t1=512)
    assert m.min() >= -1e-12
    assert reachable_points(u[:, 0], u[:, 1], lo, hi, n_t1=512).all()


@pytest.mark.parametrize("limits", [(LO, HI), OTHER], ids=["thesis", "asymmetric"])
def test_reachable_points_carry_a_witness(limits) -> None:
    """No false positives: a point with margin >= 0 comes with joint angles in the limits that reach it."""
    lo, hi = limits
    g = np.linspace(-7.05, 7.05, 90)
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    m, t = configurations(x, y, lo, hi, n_t1=1024)
    ok = m >= 0.0
    assert ok.sum() > 300 and (~ok).sum() > 300
    assert np.all(t[ok] >= np.asarray(lo) - 1e-12) and np.all(t[ok] <= np.asarray(hi) + 1e-12)
    np.testing.assert_allclose(fk(t[ok]), np.column_stack([x[ok], y[ok]]), atol=1e-9)
    assert np.array_equal(reachable_points(x, y, lo, hi, n_t1=1024), m >= -1e-12)


@pytest.mark.slow  # validates the oracle, not the tracer: CI runs it
def test_agrees_with_the_thesis_region_away_from_its_boundary() -> None:
    """Figure 2.5: far arc 7, arc cd (radius 3 about J2), arc dA (radius 1 about J3), near arc sqrt 27."""
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-0.5, 7.1, 30000), rng.uniform(-7.1, 7.1, 30000)
    far = arc_distance(x, y) > 1e-5
    inside = closed_form_region().contains_points(np.column_stack([x, y]))
    got = reachable_points(x, y, n_t1=256)
    assert np.array_equal(got[far], inside[far]) and far.mean() > 0.999


def test_banded_refinement_matches_full_refinement() -> None:
    rng = np.random.default_rng(4)
    r, phi = rng.uniform(5.1, 7.05, 4000), rng.uniform(-2.0, 2.0, 4000)
    x, y = r * np.cos(phi), r * np.sin(phi)
    for n_t1 in (128, 1024):
        full = configurations(x, y, n_t1=n_t1, band=math.inf)[0] >= -1e-12
        assert np.array_equal(reachable_points(x, y, n_t1=n_t1), full)


@pytest.mark.parametrize("name", sorted(CORNERS))
def test_corners_are_on_the_boundary(name: str) -> None:
    """Margin 0 at the corners; radially inward is the hole; outward needs care at A and D."""
    x, y = CORNERS[name]
    eps, r = 1e-4, math.hypot(x, y)
    ux, uy = x / r, y / r
    assert abs(margin(x, y)) < 1e-12 and reachable(x, y)
    assert margin(x - eps * ux, y - eps * uy) < -1e-6  # |u| < sqrt 27 is never reached
    out = margin(x + eps * ux, y + eps * uy)
    if name in "BC":  # the near arc is smooth at B and C: outward is inside
        assert out > 1e-6
    else:  # at A the ray is tangent to arc dA (radius 1 about (1, 3 sqrt3)): outside by only ~eps^2 / 2
        assert -2.0 * eps * eps < out < 0.0
        sy = math.copysign(eps / math.sqrt(2.0), y)  # into the wedge between the two arcs, and out of it
        assert margin(x + eps / math.sqrt(2.0), y + sy) > 1e-6
        assert margin(x - eps / math.sqrt(2.0), y - sy) < -1e-6


@pytest.mark.slow  # validates the oracle, not the tracer: CI runs it
def test_far_and_near_arcs_to_1e_9() -> None:
    assert reachable(7.0, 0.0) and not reachable(0.0, 0.0)
    for phi in np.linspace(-math.pi, math.pi, 64, endpoint=False):
        c, s = math.cos(phi), math.sin(phi)
        assert not reachable(7.001 * c, 7.001 * s) and not reachable((7.0 + 1e-9) * c, (7.0 + 1e-9) * s)
        assert not reachable(0.5 * c, 0.5 * s) and not reachable(5.0 * c, 5.0 * s)
        if abs(phi) < PI3 - 1e-3:
            assert reachable((7.0 - 1e-9) * c, (7.0 - 1e-9) * s)
        if abs(phi) < math.pi / 2 - 0.05:
            rin = inner_radius()
            assert reachable((rin + 1e-9) * c, (rin + 1e-9) * s)
            assert not reachable((rin - 1e-9) * c, (rin - 1e-9) * s)


def test_refinement_beats_bounded_brent() -> None:
    """scipy's bounded Brent (xatol 1e-14) stops at ~1.5e-8 relative in t1; golden section does not."""
    pts = [CORNERS["A"], CORNERS["B"], (6.0, 2.0), (3.0, 4.5), (7.0 * math.cos(0.3), 7.0 * math.sin(0.3))]
    rin = inner_radius() + 1e-10
    pts.append((rin * math.cos(0.7), rin * math.sin(0.7)))
    grid, lims = np.linspace(-PI3, PI3, 4096), (np.asarray(LO), np.asarray(HI), np.asarray(LINKS))
    for x, y in pts:
        best = -math.inf
        for br in (0, 1):
            def neg(t: float) -> float:
                return -float(_branch_margins(x, y, t, *lims)[0][br])
            vals = _branch_margins(x, y, grid, *lims)[0][br]
            i = int(np.argmax(vals))
            res = minimize_scalar(neg, bounds=(grid[max(i - 1, 0)], grid[min(i + 1, 4095)]),
                                  method="bounded", options={"xatol": 1e-14})
            best = max(best, -res.fun, vals[i])
        assert margin(x, y) >= best - 1e-15
    assert margin(*pts[-1]) > 1e-11  # reachable by 1e-10 (Brent's value there is about -5e-13)


def test_closed_forms_against_dense_sampling() -> None:
    u = np.hypot(*fk(t_samples(LO, HI, 61, 0, seed=0)).T)  # t1 = 0 and t = +-pi/3 are on the grid
    assert abs(u.max() - outer_radius()) < 1e-12 and outer_radius() == 7.0
    assert abs(u.min() - inner_radius()) < 1e-12 and abs(inner_radius() ** 2 - 27.0) < 1e-12
    s = np.linspace(-PI3, PI3, 400_001)
    zeros, tops = np.zeros_like(s), np.full_like(s, PI3)
    for radius, free, t_star, fixed in ((arc_radius_hi(), 1, t2_hi(), 2), (arc_radius_km(), 2, t3_km(), 1)):
        t = np.column_stack([zeros, zeros, zeros])
        t[:, free], t[:, fixed] = s, tops
        r = np.hypot(*fk(t).T)
        assert abs(r.max() - radius) < 1e-8 and abs(s[r.argmax()] - t_star) < 1e-5

        def neg(v: float) -> float:
            tt = np.zeros(3)
            tt[free], tt[fixed] = v, PI3
            return -float(np.hypot(*fk(tt)))
        res = minimize_scalar(neg, bounds=(-PI3, PI3), method="bounded", options={"xatol": 1e-12})
        assert abs(-res.fun - radius) < 1e-12 and abs(res.x - t_star) < 1e-6
    assert abs(t2_hi() + 0.33347) < 1e-5 and abs(t2_hi() + 0.3335) < 1e-4  # the thesis's v2 = -0.3335
    assert abs(arc_radius_hi() - 6.64575) < 1e-5
    assert abs(t3_km() + 0.71372438) < 1e-8 and abs(arc_radius_km() - 6.29150262) < 1e-8
    assert round(t3_km(), 3) == -0.714  # the thesis's km [- 1 -0.714]


@pytest.mark.slow  # validates the oracle, not the tracer: CI runs it
def test_area_matches_the_closed_form() -> None:
    area, se = sample_area(n=250, reps=6, seed=0)
    assert se < 0.02 and abs(area - AREA) < max(4.0 * se, 0.03)
    assert abs(AREA - 31.4975103501) < 1e-9


def test_rejects_bad_limits() -> None:
    with pytest.raises(ValueError, match="lo <= hi"):
        margin(5.5, 0.0, lo=(0.0, 0.0, 0.0), hi=(-1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match="three limits"):
        reachable_points([1.0], [1.0], lo=(0.0, 0.0), hi=(1.0, 1.0))


@pytest.mark.slow  # validates the oracle, not the tracer: CI runs it
@given(st.floats(-PI3, PI3), st.floats(-PI3, PI3), st.floats(-PI3, PI3))
@settings(deadline=None)
def test_feasible_forward_kinematics_is_always_reachable(t1: float, t2: float, t3: float) -> None:
    x, y = fk(np.array([t1, t2, t3]))
    m = margin(float(x), float(y))
    assert m >= -1e-12 and reachable(float(x), float(y))
    assert abs(margin(float(x), -float(y)) - m) < 1e-12  # the limits are symmetric: so is the workspace
