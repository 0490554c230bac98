"""The 6-3 platform's reachable section theta = 0 with all three angles free (the truly free reading).

Independent checks (no tracer code): a multi-start SLSQP over the pose that
tries to push sampled boundary points further along their outward normal; the
mirror symmetry z -> -z of the free section (a configuration mirrored in the
base plane has the same leg lengths); containment of the thesis reading's map.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.optimize import minimize

import graphs
import tracer
from graphs.readings import compare_readings, outside_distance
from tracer.tasks.dedup import Deduplicated
from tracer.mechanisms import Stewart63
from tracer.base.options import MapOptions
from tracer.tasks.slices import vertical_plane
from tracer.tasks.task import Accessible, FixedIntermediate
import oracles.stewart63_sections as sections

#: End-to-end maps of tens of seconds: outside the README's quick run, run by CI (`-m slow`).
pytestmark = pytest.mark.slow

MECH = Stewart63()


@pytest.fixture(scope="module")
def free() -> tracer.WorkspaceMap:
    form = Deduplicated(vertical_plane(Accessible(MECH), 0.0))
    return tracer.map_workspace(form, options=MapOptions(interior=False, probe_rays=36))


@pytest.fixture(scope="module")
def thesis() -> tracer.WorkspaceMap:
    return tracer.map_workspace(Deduplicated(vertical_plane(FixedIntermediate(MECH, [0.0, 0.0], indices=[0, 2]), 0.0)),
                                options=MapOptions(interior=False))


def _ring(wmap) -> np.ndarray:
    return graphs.boundary_polyline(graphs.build_graph(wmap))[:, :2]


def test_free_boundary_closes_through_every_probe(free):
    """The walk's vertices are pushed out too: the one at the corner (0 0 1 1 0 0) near the base plane
    seeds the curve through (4.34, 0) that closes a reachable wedge the rays do not see."""
    assert free.boundary_status == ""
    assert free.stats["pushed_vertices"] >= 1
    assert free.stats["probe_rays"] == 36
    assert free.stats["probe_gap"] < 1e-3


def test_free_contains_the_thesis_reading(free, thesis):
    ring_free, ring_thesis = _ring(free), _ring(thesis)
    assert outside_distance(ring_thesis, ring_free) < 1e-3
    assert free.area() > thesis.area() + 100.0
    assert thesis.area() == pytest.approx(114.4134, abs=1e-3)
    assert free.area() == pytest.approx(306.991, abs=2e-2)
    oracle = sections.thesis_area(0.0)  # exact membership over beta, column integration (114.406 +- 0.03)
    assert thesis.area() == pytest.approx(oracle.area, abs=oracle.area_tol)


_CLASSIFIED: dict = {}


def _classified(theta: float, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Band points, their reachability by the optimizer, and the band's area (cached per arguments)."""
    key = (theta, n, seed)
    if key not in _CLASSIFIED:
        rng = np.random.default_rng(seed)
        pts, band = sections.free_band_points(theta, n, rng)
        reach = np.array([sections.free_margin(theta, r, z, rng) >= 0.0 for r, z in pts])
        _CLASSIFIED[key] = (pts, reach, band)
    return _CLASSIFIED[key]


def free_region_agrees(wmap, theta: float, n: int, seed: int) -> tuple[float, float, float, float, float]:
    """Independent Monte Carlo check of a free-reading plane: ``n`` uniform points of the band the closed
    forms leave undecided (``sections.free_band_points``: outside the thesis reading's exact set, inside
    the triangle-inequality bound) are classified by multi-start SLSQP over (alpha, beta, gamma)
    (``sections.free_margin``) and by the map's boundary cycles; they must agree (points within 1e-3 of
    the boundary excepted).  0 disagreements out of n bound the area where map and truth differ by
    ``3 band / n`` at 95 % confidence (the rule of three).

    Returns the Monte Carlo estimate of the plane's area, ``2 A_thesis + band * fraction`` (the
    thesis reading's set is mirror symmetric: both branches are twice the oracle's one), its error
    bar (4 standard errors + the oracle's), the same for the moment ``\\iint |rho| dA``, and the
    rule-of-three bound."""
    from shapely import contains_xy, distance
    from shapely.geometry import Point, Polygon

    from tracer.geometry.cycles import boundary_cycles

    pts, reach, band = _classified(theta, n, seed)
    polys = [Polygon(c) for c in boundary_cycles(wmap)]
    assert polys
    inside = np.zeros(len(pts), bool)
    for poly in polys:
        inside ^= contains_xy(poly, pts[:, 0], pts[:, 1])  # nested cycles: holes toggle
    near = np.array([min(distance(poly.exterior, Point(p)) for poly in polys) < 1e-3 for p in pts])
    bad = (reach != inside) & ~near
    assert not bad.any(), pts[bad]
    thesis = sections.thesis_area(theta)
    out = []
    for f, base, tol in ((reach.astype(float), thesis.area, thesis.area_tol),
                         (np.abs(pts[:, 0]) * reach, thesis.moment, thesis.moment_tol)):
        se = band * max(float(np.std(f, ddof=1)), float(np.max(np.abs(pts[:, 0])))) / math.sqrt(n) \
            if f.any() else band * float(np.max(np.abs(pts[:, 0]))) / n
        out += [2.0 * base + band * float(f.mean()), 4.0 * se + 2.0 * tol]
    return out[0], out[1], out[2], out[3], 3.0 * band / n


@pytest.mark.slow
def test_free_plane_0_against_monte_carlo(free, thesis):
    """306.991 = the thesis reading's both branches (2 x 114.406, exact oracle) + the reachable part of the
    band (~79): 120 optimizer-classified points agree with the map, so the area where map and truth
    differ is < 3 band / 120 ~ 10 (95 %); the Monte Carlo area itself has an error bar of ~60."""
    estimate, error, _, _, bound = free_region_agrees(free, 0.0, 120, seed=5)
    assert bound < 12.0
    assert free.area() == pytest.approx(estimate, abs=error)

def test_free_section_is_mirror_symmetric_in_the_base_plane(free):
    ring = _ring(free)
    mirrored = ring * np.array([1.0, -1.0])
    assert outside_distance(mirrored, ring) < 1e-3
    assert ring[:, 1].max() == pytest.approx(math.sqrt(168.0), abs=1e-6)  # F: every leg at 15, level
    assert ring[:, 1].min() == pytest.approx(-math.sqrt(168.0), abs=1e-6)


def test_every_traced_point_keeps_the_limits(free):
    lo, hi = MECH.input_limits.lo, MECH.input_limits.hi
    for c in free.curves:
        v = c.v
        assert np.all(v >= lo - 1e-9) and np.all(v <= hi + 1e-9)
        for i, side in zip(c.active.indices, c.active.sides):
            target = hi[i] if side else lo[i]
            assert np.max(np.abs(v[:, i] - target)) < 1e-9


def _window(r: np.ndarray, n: np.ndarray, ring: np.ndarray) -> float:
    """Where the line r + s n first meets the boundary again (s > 1e-6), capped at 1: beyond, it re-enters."""
    a, b = ring, np.roll(ring, -1, axis=0)
    e = b - a
    den = n[0] * e[:, 1] - n[1] * e[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = ((a[:, 0] - r[0]) * e[:, 1] - (a[:, 1] - r[1]) * e[:, 0]) / den
        u = ((a[:, 0] - r[0]) * n[1] - (a[:, 1] - r[1]) * n[0]) / den
    hit = (np.abs(den) > 1e-14) & (s > 1e-6) & (u >= 0.0) & (u <= 1.0)
    return float(min(1.0, 0.9 * s[hit].min())) if hit.any() else 1.0


def _reachable_further(r: np.ndarray, n: np.ndarray, rng: np.random.Generator, window: float = 1.0,
                       starts: int = 10) -> float:
    """Largest s in [0, window] with r + s n reachable (multi-start SLSQP over (s, alpha, beta, gamma))."""
    def legs(q):
        x, z = r + q[0] * n
        return MECH.inputs(np.array([x, 0.0, z]), q[1:])
    cons = [{"type": "ineq", "fun": lambda q: legs(q) - 8.0}, {"type": "ineq", "fun": lambda q: 15.0 - legs(q)},
            {"type": "ineq", "fun": lambda q: np.array([window - q[0]])}]
    best = 0.0
    for _ in range(starts):
        q0 = np.concatenate([[0.0], rng.uniform(-math.pi, math.pi, 3)])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(lambda q: -q[0], q0, constraints=cons, method="SLSQP", options={"maxiter": 200})
        v = legs(res.x)
        if np.all(v > 8.0 - 1e-7) and np.all(v < 15.0 + 1e-7):
            best = max(best, float(res.x[0]))
    return best


def test_boundary_points_cannot_be_pushed_out(free):
    """Sampled walked-boundary points: a multi-start local optimization gets no further out."""
    rng = np.random.default_rng(3)
    ring = _ring(free)
    pushes = []
    for piece in free.boundary[::2]:
        c = free.curves[piece.curve]
        lo, hi = sorted((piece.first, piece.last))
        k = (lo + hi) // 2
        n = c.normals[k]
        # orient the normal outward: a small step along it must leave the walked region
        out = c.r[k] + 1e-3 * n
        if outside_distance(out[None, :], ring) == 0.0:
            n = -n
        pushes.append(_reachable_further(c.r[k], n, rng, _window(c.r[k], n, ring)))
    assert len(pushes) >= 8
    assert max(pushes) < 1e-5


def test_readings_mark_shared_boundary_pieces(free, thesis):
    G_free, G_thesis = graphs.build_graph(free), graphs.build_graph(thesis)
    table = compare_readings({"thesis": G_thesis, "free": G_free})
    assert table["thesis"]["outside:free"] < 1e-3 and table["free"]["outside:thesis"] > 10.0
    marks = [d["readings"] for _, _, d in G_free.edges(data=True) if d.get("on_boundary")]
    assert ["free"] in marks and ["free", "thesis"] in marks  # the top arcs are shared, the lower half is not


def test_cli_compares_the_readings(tmp_path, capsys):
    from tracer_cli.main import main

    plot = tmp_path / "readings.png"
    assert main(["map", "stewart-6-3", "--plane", "0", "--compare-readings", "--plot", str(plot),
                 "--json", str(tmp_path / "s.json"), "-q"]) == 0
    assert plot.stat().st_size > 10_000
    free = graphs.read_json(tmp_path / "s.free.json")
    mech = graphs.read_json(tmp_path / "s.mechanical.json")
    assert free.graph["area"] == pytest.approx(306.991, abs=2e-2)
    assert mech.graph["area"] == pytest.approx(90.3089, abs=1e-3)
    assert "free" in free.graph["task"]["reading"]


def test_free_fan_of_four_planes_gives_a_volume():
    """The free reading's 3-D set from planes at 0, 30, 60, 90° (two maps by symmetry), every plane verified by probes."""
    from tracer.maps.fan import map_reading_fan

    res = map_reading_fan(Stewart63(), "free", n_planes=4, options=MapOptions(interior=False, probe_rays=36))
    assert res.failed == []
    assert res.areas[0] == pytest.approx(306.991, abs=2e-2) and res.areas[1] == pytest.approx(329.872, abs=2e-2)
    assert res.areas[2] == pytest.approx(res.areas[0], abs=1e-9)  # 60° mirrors 0°
    assert res.volume == pytest.approx(3453.28, abs=1.0)
    # independent (Monte Carlo with its error bars, see free_region_agrees): the planes 0° (its
    # classification shared with test_free_plane_0_against_monte_carlo) and 30° (329.872), and the
    # volume pi / 4 (M0 + M30 + M60 + M90) = pi / 2 (M0 + M30) from their Monte Carlo moments
    moments = []
    for k, (theta, seed) in enumerate(((0.0, 5), (math.radians(30.0), 6))):
        area, area_err, moment, moment_err, bound = free_region_agrees(res.maps[k], theta, 120, seed=seed)
        assert bound < 16.0  # band ~410 at 0°, ~570 at 30°
        assert res.areas[k] == pytest.approx(area, abs=area_err)
        assert res.moments[k] == pytest.approx(moment, abs=moment_err)
        moments.append((moment, moment_err))
    volume = math.pi / 2 * (moments[0][0] + moments[1][0])
    assert res.volume == pytest.approx(volume, abs=math.pi / 2 * (moments[0][1] + moments[1][1]))
