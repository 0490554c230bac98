"""The exact membership test of the planar Stewart platform against brute force and the thesis."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, strategies as st

from benchmarks.baselines.sampling import forward_kinematics
from tracer.mechanisms import MODIFIED_LIMITS, STANDARD_LIMITS, PlanarStewart
from oracles.planar_stewart_exact import (
    BASE,
    ATTACH,
    bounding_box,
    feasible_phi_arcs,
    fixed_orientation_reachable,
    is_reachable,
    leg_lengths,
    leg_phi_arcs,
    mode_of,
    reachable_grid,
    reachable_points,
    sample_area,
)

__all__: list[str] = []

MODE = "A+B-"
LIMITS = {"standard": STANDARD_LIMITS, "modified": MODIFIED_LIMITS}
N_PHI = 100_000
PHI = np.linspace(0.0, 2.0 * math.pi, N_PHI, endpoint=False)
R2 = math.sqrt(2.0)
#: The thesis's eight corners (1 = max, 0 = min); G (1 1 0) and H (0 0 1) are interior.
BOUNDARY_CORNERS = [(1, 1, 1), (1, 0, 1), (0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 1, 1)]
INTERIOR_CORNERS = [(1, 1, 0), (0, 0, 1)]


def _brute(x: float, y: float, lo, hi, mode: str | None) -> np.ndarray:
    """Which of the N_PHI sampled angles are feasible (and in ``mode``) at (x, y)."""
    c, s = np.cos(PHI), np.sin(PHI)
    ok = np.ones(N_PHI, bool)
    for i in range(3):
        l2 = (x - BASE[i, 0] + ATTACH[i] * c) ** 2 + (y - BASE[i, 1] + ATTACH[i] * s) ** 2
        ok &= (l2 >= lo[i] ** 2) & (l2 <= hi[i] ** 2)
    if mode is not None:
        ay, cross = y - s, s * (x - 2.0) - y * c
        ok &= ((ay >= 0) if mode[:2] == "A+" else (ay < 0)) & ((cross < 0) if mode[2:] == "B-" else (cross >= 0))
    return ok


def _in_arcs(phi: float, arcs) -> bool:
    return any(a <= phi + k * 2.0 * math.pi <= b for a, b in arcs for k in (0, 1))


def test_geometry_matches_planar_stewart() -> None:
    rng = np.random.default_rng(1)
    m = PlanarStewart()
    for _ in range(200):
        x, y, phi = rng.uniform([-2.0, -2.0, -4.0], [3.0, 3.0, 4.0])
        u, w = np.array([x, y]), np.array([phi])
        np.testing.assert_allclose(leg_lengths(x, y, phi), m.inputs(u, w), rtol=0, atol=1e-13)
        assert mode_of(x, y, phi) == m.mode(u, m.inputs(u, w), w)


@pytest.mark.parametrize("name", sorted(LIMITS))
@pytest.mark.parametrize("mode", [None, MODE])
def test_against_brute_force_random_points(name: str, mode: str | None) -> None:
    lo, hi = LIMITS[name]
    rng = np.random.default_rng(7)
    pts = rng.uniform([-0.5, -0.5], [2.5, 2.8], size=(150, 2))  # the workspace and a margin
    vec = reachable_points(pts[:, 0], pts[:, 1], lo, hi, mode)
    n_in = 0
    for (x, y), v in zip(pts, vec):
        brute = _brute(x, y, lo, hi, mode)
        exact = is_reachable(x, y, lo, hi, mode)
        if brute.any():
            assert exact, (x, y)  # a sampled configuration is a real one
        if exact and not brute.any():  # only a sliver of angles, narrower than the sampling step
            arcs = feasible_phi_arcs(x, y, lo, hi)
            assert max(b - a for a, b in arcs) < 1e-3, (x, y, arcs)
        assert v == exact, (x, y)
        n_in += exact
    assert 10 <= n_in <= 140  # the sample really straddles the boundary


@pytest.mark.parametrize("bits", BOUNDARY_CORNERS + INTERIOR_CORNERS)
def test_thesis_corners_are_members(bits: tuple[int, int, int]) -> None:
    lo, hi = (np.asarray(t) for t in STANDARD_LIMITS)
    lengths = np.where(np.array(bits) == 1, hi, lo)
    p, phi, ok = forward_kinematics(lengths[None, :])
    assert ok[0]
    x, y = p[0]
    np.testing.assert_allclose(leg_lengths(x, y, phi[0]), lengths, atol=1e-12)
    assert mode_of(x, y, phi[0]) == MODE
    assert is_reachable(x, y, lo, hi, MODE, tol=1e-9)  # exactly at a corner the arcs touch in one angle
    assert _in_arcs(float(phi[0]) % (2 * math.pi), feasible_phi_arcs(x, y, lo, hi, tol=1e-9))
    ring = np.array([[math.cos(t), math.sin(t)] for t in np.linspace(0, 2 * math.pi, 16, endpoint=False)])
    near = reachable_points(x + 1e-4 * ring[:, 0], y + 1e-4 * ring[:, 1], lo, hi, MODE)
    if bits in INTERIOR_CORNERS:
        assert near.all()  # G and H lie inside
    else:
        assert near.any() and not near.all()  # a boundary corner: inside on one side only
        assert not is_reachable(x, y, lo * 1.001, hi * 0.999, MODE)  # and it needs every limit


def test_thesis_g_and_h() -> None:
    lo, hi = STANDARD_LIMITS
    for (x, y, phi) in [(0.92857151, 1.3608971, -0.38025119), (0.93166249, 1.363325, 0.37183426)]:
        assert is_reachable(x, y, lo, hi, MODE)
        # the printed digits leave l1 = 2.00000006: phi is within 1e-6 of the feasible arc
        assert _in_arcs(phi % (2 * math.pi), feasible_phi_arcs(x, y, lo, hi, tol=1e-6))
    p, phi, _ = forward_kinematics(np.array([[2.0, 2.0, 1.0], [R2, R2, math.sqrt(3.0)]]))
    # exact values; the thesis's printed digits agree to 1e-7
    np.testing.assert_allclose(p, [[0.92857151, 1.3608971], [0.93166249, 1.363325]], atol=1e-7)
    np.testing.assert_allclose(phi, [-0.38025119, 0.37183426], atol=1e-7)


@pytest.mark.parametrize("point", [(5.0, 5.0), (-4.0, 0.0), (1.0, 4.0), (1.0, -4.0), (8.0, 0.0)])
@pytest.mark.parametrize("name", sorted(LIMITS))
def test_far_points_unreachable(point: tuple[float, float], name: str) -> None:
    lo, hi = LIMITS[name]
    assert not is_reachable(*point, lo, hi)
    assert feasible_phi_arcs(*point, lo, hi) == []
    assert not reachable_points(np.array(point[0]), np.array(point[1]), lo, hi)


def test_mode_restriction_is_a_subset_and_bounding_box() -> None:
    lo, hi = STANDARD_LIMITS
    x0, x1, y0, y1 = bounding_box(lo, hi)
    xs, ys = np.linspace(x0 - 0.5, x1 + 0.5, 60), np.linspace(y0 - 0.5, y1 + 0.5, 60)
    anymode, thesis = reachable_grid(xs, ys, lo, hi), reachable_grid(xs, ys, lo, hi, MODE)
    assert thesis.sum() > 0 and not (thesis & ~anymode).any() and anymode.sum() > thesis.sum()
    gx, gy = np.meshgrid(xs, ys)
    assert not anymode[(gx < x0) | (gx > x1) | (gy < y0) | (gy > y1)].any()


def test_fixed_orientation() -> None:
    lo, hi = STANDARD_LIMITS
    rng = np.random.default_rng(3)
    pts = rng.uniform([0.0, 0.5], [2.0, 2.0], size=(400, 2))
    for phi in (0.0, 0.3, -0.2):
        fixed = fixed_orientation_reachable(pts[:, 0], pts[:, 1], phi, lo, hi)
        assert 0 < fixed.sum() < len(pts)
        want = [bool(np.all((leg_lengths(x, y, phi) >= lo) & (leg_lengths(x, y, phi) <= hi))) for x, y in pts]
        assert fixed.tolist() == want
        assert reachable_points(pts[fixed, 0], pts[fixed, 1], lo, hi).all()  # A[phi] is inside A


def test_sample_area() -> None:
    area, se = sample_area(*STANDARD_LIMITS, mode=MODE, n=200, reps=4, seed=0)
    # reference: n=1000, reps=8 gives 0.558093 +- 0.000045
    assert se < 1e-3
    assert abs(area - 0.558093) < max(5 * se, 1e-3)
    again = sample_area(*STANDARD_LIMITS, mode=MODE, n=200, reps=4, seed=0)
    assert again == (area, se)


def _limits_and_angle(x: float, y: float, phi0: float, widths, delta: float, dead: int):
    """Limits around the legs of (x, y, phi0), so that the arc set is never empty, and a test angle."""
    lengths = leg_lengths(x, y, phi0)
    lo = np.maximum(lengths - np.array(widths[:3]), 0.0)
    hi = lengths + np.array(widths[3:])
    if dead < 3:  # sometimes make one leg's limits infeasible-looking: lo = hi = its length
        lo[dead] = hi[dead] = lengths[dead]
    return lo, hi, (phi0 + delta) % (2.0 * math.pi)


@given(
    x=st.floats(-3.0, 4.0),
    y=st.floats(-3.0, 3.0),
    phi0=st.floats(0.0, 2.0 * math.pi),
    widths=st.tuples(*[st.floats(0.0, 0.8)] * 6),
    delta=st.floats(-1.5, 1.5),
    dead=st.integers(0, 9),
)
def test_arcs_match_direct_evaluation(x: float, y: float, phi0: float, widths, delta: float, dead: int) -> None:
    # on the base line (y = 0) with a level platform every leg is collinear with it: arcs shrink to
    # single angles that rounding decides, a degenerate case the membership test does not promise
    assume(abs(y) > 1e-3)
    lo, hi, phi = _limits_and_angle(x, y, phi0, widths, delta, dead)
    arcs = feasible_phi_arcs(x, y, lo, hi)
    for (a, b), nxt in zip(arcs, arcs[1:] + [None]):
        assert 0.0 <= a <= b <= a + 2.0 * math.pi and b < 4.0 * math.pi
        if nxt is not None:
            assert b < nxt[0]
    per_leg = [leg_phi_arcs(x, y, i, lo[i], hi[i]) for i in range(3)]
    # a leg's arcs may vanish only when its limits have zero width and rounding loses the single angle
    assert all(arcs_i or hi[i] - lo[i] < 1e-9 for i, arcs_i in enumerate(per_leg))
    # every endpoint of every leg's arcs: where rounding, not geometry, decides
    ends = np.array([t for arcs_i in per_leg for arc in arcs_i for t in arc])

    def near_end(t: float) -> bool:
        return ends.size > 0 and float(np.min(np.abs((ends - t + math.pi) % (2.0 * math.pi) - math.pi))) < 1e-6

    if all(per_leg) and not near_end(phi0 % (2.0 * math.pi)):
        assert _in_arcs(phi0 % (2.0 * math.pi), arcs)  # the limits were built around phi0
    if near_end(phi):
        return
    legs_ok = bool(np.all((leg_lengths(x, y, phi) >= lo) & (leg_lengths(x, y, phi) <= hi)))
    assert _in_arcs(phi, arcs) == legs_ok
    if legs_ok:
        assert is_reachable(x, y, lo, hi, mode_of(x, y, phi))
        assert reachable_points(np.array(x), np.array(y), lo, hi, mode_of(x, y, phi))
