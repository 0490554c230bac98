"""Fixed-orientation and dextrous workspaces (thesis section 2.6.4, Fig. 2.13-2.15).

Every set is mapped once (module fixtures); numbers are checked against the
independent closed-form membership of :mod:`oracles.planar_stewart_exact`
and, for envelopes, against a small mechanism with a closed-form dextrous set.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from shapely.geometry import Point, Polygon

import graphs
import tracer
from graphs.dextrous_plot import plot_dextrous, plot_dextrous_family, plot_fixed_in_accessible
from tracer import InvalidInputError, map_dextrous, map_workspace
from tracer_cli.main import main
from tracer.tasks.envelope import EnvelopeTask
from tracer.base.limits import Limits
from tracer.base.mechanism import ParallelMechanism
from tracer.mechanisms import PlanarStewart
import oracles.planar_stewart_exact as ex
from tracer.maps.range_check import range_extremes

LO, HI = ex.STANDARD
RAD = math.radians


class TwoDisks(ParallelMechanism):
    """Squared distances of u to c(w) = (cos w, sin w) and to -c(w), each at most 4 (radius 2).

    Its dextrous set over ``w in [-a, a]`` is cut by envelopes: ``|u| <= 1``
    where ``u`` points into ``180° ± a`` (input 1) or ``0° ± a`` (input 2),
    which the two-set intersection misses.
    """

    name = "two-disks"
    output_names = ("x", "y")
    input_names = ("d1", "d2")
    intermediate_names = ("psi",)
    angle_names = ("psi",)

    def __init__(self) -> None:
        super().__init__(Limits(np.array([-1.0, -1.0]), np.array([4.0, 4.0]), self.input_names))

    def inputs(self, u, w):
        c = np.array([math.cos(w[0]), math.sin(w[0])])
        return np.array([np.sum((u - c) ** 2), np.sum((u + c) ** 2)])

    def inputs_jacobian(self, u, w):
        c = np.array([math.cos(w[0]), math.sin(w[0])])
        dc = np.array([-c[1], c[0]])
        return np.vstack([2 * (u - c), 2 * (u + c)]), np.array([[-2 * (u - c) @ dc], [2 * (u + c) @ dc]])

    def home(self):
        return np.array([0.0, 0.5]), np.array([0.0])


def two_disks_exact(a: float, q: int = 2048) -> tuple[float, float]:
    """Areas of the intersection A[-a] ∩ A[a] and of the exact dextrous set (closed form, fine polygons)."""
    inter = None
    for w in (-a, a):
        for s in (1, -1):
            disk = Point(s * math.cos(w), s * math.sin(w)).buffer(2.0, quad_segs=q)
            inter = disk if inter is None else inter.intersection(disk)
    exact = inter
    for th in (math.pi, 0.0):
        ts = np.linspace(th - a, th + a, 4 * q)
        wedge = Polygon([(0.0, 0.0)] + [(10 * math.cos(t), 10 * math.sin(t)) for t in ts])
        exact = exact.difference(wedge.difference(Point(0.0, 0.0).buffer(1.0, quad_segs=q)))
    return inter.area, exact.area


@pytest.fixture(scope="module")
def mech():
    return PlanarStewart()


@pytest.fixture(scope="module")
def accessible(mech):
    return map_workspace(mech)


@pytest.fixture(scope="module")
def dex(mech):
    """The dextrous sets for ±5°, ±10°, ±15° (their fixed maps give A[-10°], A[0°], A[10°])."""
    return {d: map_dextrous(mech, (RAD(-d), RAD(d))) for d in (5, 10, 15)}


@pytest.fixture(scope="module")
def fixed(dex):
    return {-10: dex[10].fixed["min"], 0: dex[10].fixed["mid"], 10: dex[10].fixed["max"]}


@pytest.fixture(scope="module")
def toy():
    return map_dextrous(TwoDisks(), (RAD(-60), RAD(60)))


def _corners(wmap):
    return {tuple(sorted(p.active.as_dict().items())): p.u for p in wmap.points if p.kind.value == "bifurcation" and p.on_boundary}


# -- fixed-orientation workspaces --------------------------------------------------------------


def test_fixed_zero_lies_inside_accessible_and_is_smaller(fixed, accessible):
    a0 = fixed[0]
    pts = a0.boundary_polyline()
    assert all(ex.is_reachable(x, y, LO, HI, mode="A+B-", tol=1e-9) for x, y in pts)
    assert a0.area() == pytest.approx(0.36349, abs=1e-5)
    assert accessible.area() == pytest.approx(0.55800, abs=1e-5)
    assert a0.area() < accessible.area()


def test_fixed_zero_corners_coincide_with_accessible_a_and_c(fixed, accessible):
    corners = _corners(fixed[0])
    assert len(corners) == 4 and fixed[0].label_suffix == " phi = 0°"
    top, bottom = ((0, 1), (1, 1), (2, 1)), ((0, 0), (1, 0), (2, 0))  # A'' (1 1 1), C'' (0 0 0)
    assert corners[top] == pytest.approx([1.0, math.sqrt(3.0)], abs=1e-9)
    assert corners[bottom] == pytest.approx([1.0, 1.0], abs=1e-9)
    acc = _corners(accessible)
    assert acc[top] == pytest.approx(corners[top], abs=1e-9)  # the accessible set's A (1 1 1)
    assert acc[bottom] == pytest.approx(corners[bottom], abs=1e-9)  # and its C (0 0 0)
    assert {((0, 1), (1, 0)), ((0, 0), (1, 1))} <= set(corners)  # B'' (1 0 -), D'' (0 1 -)


@pytest.mark.parametrize("deg, area", [(-10, 0.23355), (0, 0.36349), (10, 0.17382)])
def test_fixed_areas_against_grid_sampling(fixed, deg, area):
    wmap = fixed[deg]
    assert wmap.area() == pytest.approx(area, abs=1e-5)
    p = wmap.boundary_polyline()
    (x0, y0), (x1, y1) = p.min(axis=0) - 0.01, p.max(axis=0) + 0.01
    n = 1000
    hx, hy = (x1 - x0) / n, (y1 - y0) / n
    X, Y = np.meshgrid(x0 + (np.arange(n) + 0.5) * hx, y0 + (np.arange(n) + 0.5) * hy)
    sampled = ex.fixed_orientation_reachable(X, Y, RAD(deg), LO, HI).sum() * hx * hy
    assert wmap.area() == pytest.approx(sampled, rel=1e-3)


# -- dextrous sets -------------------------------------------------------------------------------


def _dense_phi_area(res, deg: float, n: int = 200, n_phi: int = 2001):
    """Area of {P : P in A[phi] for all phi in [-deg, deg]} on an n x n midpoint grid (closed-form membership
    of oracles.planar_stewart_exact at every one of n_phi orientations, no tracer), its discretisation error
    bar (3 sqrt(boundary cells) cells: boundary cells err either way), and whether the ends decide alone."""
    x0, y0, x1, y1 = res.exact.bounds
    hx, hy = (x1 - x0 + 0.02) / n, (y1 - y0 + 0.02) / n
    X, Y = np.meshgrid(x0 - 0.01 + (np.arange(n) + 0.5) * hx, y0 - 0.01 + (np.arange(n) + 0.5) * hy)
    ends = ex.fixed_orientation_reachable(X, Y, RAD(-deg), LO, HI) & ex.fixed_orientation_reachable(X, Y, RAD(deg), LO, HI)
    x, y = X[ends], Y[ends]
    ok = np.ones(x.shape, bool)
    for phi in np.linspace(RAD(-deg), RAD(deg), n_phi):
        ok &= ex.fixed_orientation_reachable(x, y, phi, LO, HI)
    h = max(hx, hy)
    return ok.sum() * hx * hy, 3.0 * math.sqrt(res.exact.length / h) * h * h, ok.sum() == ends.sum()


@pytest.mark.parametrize("deg, pinned", [(5, 0.20966), (10, 0.098553), (15, 0.03006)])
def test_exact_dextrous_against_dense_phi_sampling(dex, deg, pinned):
    res = dex[deg]
    sampled, sampling_error, ends_decide = _dense_phi_area(res, deg)
    assert res.area_exact == pytest.approx(sampled, abs=sampling_error)
    assert res.area_exact == pytest.approx(pinned, abs=2e-6 if deg == 10 else 1e-5)
    assert ends_decide  # no interior orientation cuts: eq. 2.30 is exact here
    assert res.difference_area < 1e-12 and res.hausdorff < 1e-9 and not res.differs
    assert res.area_intersection == pytest.approx(res.area_exact, abs=1e-12)


@pytest.mark.parametrize("deg, area", [(5, 0.20966), (10, 0.09855), (15, 0.03006)])
def test_check_2_31_holds_and_intersection_contains_exact(dex, deg, area):
    res = dex[deg]
    assert res.check_2_31 == 0.0
    assert res.exact.difference(res.intersection).area < 1e-12
    assert res.area_exact == pytest.approx(area, abs=1e-5)
    assert res.area_exact < res.fixed["mid"].area()
    assert all(p.source == "fixed-orientation" for p in res.pieces)
    assert set(res.fixed) == {"min", "max", "mid"}


def test_pieces_carry_thesis_labels(dex):
    labels = {p.label for p in dex[10].pieces}
    assert {"[1 - -] phi = -10°", "[- 1 -] phi = -10°", "[0 - -] phi = 10°", "[- 0 -] phi = 10°"} <= labels
    for p in dex[10].pieces:
        assert p.u.shape == (len(p.w), 2) and p.w == pytest.approx(RAD(10) if "= 10°" in p.label else RAD(-10))


def test_envelope_cuts_the_two_set_intersection(toy):
    inter, exact = two_disks_exact(RAD(60))
    assert toy.area_intersection == pytest.approx(inter, rel=1e-4)
    assert toy.area_exact == pytest.approx(exact, rel=1e-4)
    assert toy.area_exact < toy.area_intersection - 0.4
    assert toy.difference_area == pytest.approx(inter - exact, rel=1e-3)
    assert toy.exact.difference(toy.intersection).area < 1e-9
    assert toy.hausdorff == pytest.approx(math.sqrt(3.25) - 1.5, abs=1e-4) and toy.differs
    assert toy.check_2_31 > 0.1  # the intersection is not inside A[0]: assumption 2.30 fails here
    env = [p for p in toy.pieces if p.source == "envelope"]
    assert len(env) == 2 and {p.label.split(",")[0] for p in env} == {"envelope of d1 max", "envelope of d2 max"}
    for p in env:
        assert np.linalg.norm(p.u, axis=1) == pytest.approx(1.0, abs=1e-6)  # |u| = 1
        assert p.w.min() == pytest.approx(RAD(-60), abs=1e-9) and p.w.max() == pytest.approx(RAD(60), abs=1e-9)
    G = graphs.build_graph(toy.to_workspace_map())
    assert G.graph["area"] == pytest.approx(toy.area_exact, rel=1e-6)
    assert sum(pc["source"] == "envelope" for pc in G.graph["task"]["pieces"]) == 2


def test_envelope_task_jacobian_and_interior_extremes():
    mech = TwoDisks()
    task = EnvelopeTask(mech, 0, 1, RAD(-60), RAD(60))
    z = np.array([-0.3, 0.7, 0.2])
    ev = task.evaluate(z)
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1e-6
        numeric = (task.evaluate(z + e).h[0] - task.evaluate(z - e).h[0]) / 2e-6
        assert ev.dh[0, j] == pytest.approx(numeric, rel=1e-5, abs=1e-8)
    u = np.array([-0.9, 0.1])  # far from c(w) at w = atan2(0.1, -0.9) + pi, inside the range
    extremes = range_extremes(mech, u, np.zeros(1), 0, RAD(-60), RAD(60))
    assert extremes.vmax[0] == pytest.approx((np.linalg.norm(u) + 1.0) ** 2, abs=1e-12)
    assert extremes.wmax[0] == pytest.approx(math.atan2(0.1, -0.9) - math.pi, abs=1e-6)


# -- the map and its graph -------------------------------------------------------------------------


def test_graph_of_the_dextrous_set_and_round_trips(dex, tmp_path):
    res = dex[10]
    G = graphs.build_graph(res.to_workspace_map())
    assert G.graph["workspace"] == "dextrous" and G.graph["label_suffix"] == " phi = (-10°) - (10°)"
    assert G.graph["task"]["range"] == pytest.approx([RAD(-10), RAD(10)])
    assert G.graph["task"]["range_deg"] == pytest.approx([-10.0, 10.0])
    assert G.graph["area"] == pytest.approx(res.area_exact, rel=1e-6)
    assert len(G.graph["boundary"]) == len(res.pieces) == G.number_of_edges() == G.number_of_nodes()
    labels = {d["label"] for _, d in G.nodes(data=True)}
    assert {"(0 0 -) phi = (-10°) - (10°)", "(1 0 -) phi = (-10°) - (10°)", "(0 1 -) phi = (-10°) - (10°)"} <= labels
    assert all(d["residual"] < 1e-9 for _, d in G.nodes(data=True))
    graphs.write_json(G, tmp_path / "d.json")
    graphs.write_graphml(G, tmp_path / "d.graphml")
    for H in (graphs.read_json(tmp_path / "d.json"), graphs.read_graphml(tmp_path / "d.graphml")):
        assert H.graph["workspace"] == "dextrous" and H.graph["task"]["range_deg"] == pytest.approx([-10.0, 10.0])
        assert H.graph["area"] == pytest.approx(G.graph["area"])
        assert sorted(d["label"] for _, d in H.nodes(data=True)) == sorted(d["label"] for _, d in G.nodes(data=True))
        assert H.number_of_edges() == G.number_of_edges()
    graphs.save_plot(G, tmp_path / "d.png")
    assert (tmp_path / "d.png").read_bytes()[:4] == b"\x89PNG"


def test_figures(dex, fixed, accessible, tmp_path):
    G_acc, G_0 = graphs.build_graph(accessible), graphs.build_graph(fixed[0])
    family = [graphs.build_graph(dex[d].to_workspace_map()) for d in (5, 10, 15)]
    figs = [plot_fixed_in_accessible(G_acc, G_0),
            plot_dextrous(family[1], [graphs.build_graph(fixed[-10]), graphs.build_graph(fixed[10])]),
            plot_dextrous_family(family, mid=G_0, accessible=G_acc)]
    texts = [[t.get_text() for t in f.axes[0].get_legend().get_texts()] for f in figs]
    assert texts[0] == ["A, area 0.558", "A[0°], area 0.3635"]
    assert texts[1][:3] == ["A[-10°], area 0.2335", "A[10°], area 0.1738", "A[(-10°) - (10°)], area 0.09855"]
    assert texts[2][2:] == ["A[(-5°) - (5°)], area 0.2097", "A[(-10°) - (10°)], area 0.09855", "A[(-15°) - (15°)], area 0.03006"]
    for k, f in enumerate(figs):
        f.savefig(tmp_path / f"f{k}.png")
        assert (tmp_path / f"f{k}.png").stat().st_size > 10_000


# -- bad input and empty sets ----------------------------------------------------------------------------


@pytest.mark.parametrize("rng, needle", [((0.2, -0.2), r"min 0.2 rad \(11.46°\) is greater than max -0.2 rad \(-11.46°\)"),
                                          ((float("nan"), 0.1), "nan"), ((0.0, float("inf")), "inf")])
def test_bad_ranges_raise_naming_the_value(mech, rng, needle):
    with pytest.raises(InvalidInputError, match=needle):
        map_dextrous(mech, rng)


def test_huge_range_gives_an_empty_set(mech, tmp_path):
    res = map_dextrous(mech, (RAD(-170), RAD(170)))
    assert res.area_exact == 0.0 and res.area_intersection == 0.0 and res.pieces == []
    assert "empty" in res.note and "A[phi = -170°]" in res.note
    G = graphs.build_graph(res.to_workspace_map())
    assert G.number_of_edges() == 0 and G.graph["area"] == 0.0 and G.graph["workspace"] == "dextrous"
    graphs.write_json(G, tmp_path / "e.json")
    assert json.loads((tmp_path / "e.json").read_text())["graph"]["task"]["range_deg"] == pytest.approx([-170, 170])


def test_serial_mechanism_is_refused():
    from tracer.mechanisms import Serial3R

    with pytest.raises(InvalidInputError, match="parallel mechanism"):
        map_dextrous(Serial3R(), (0.0, 0.1))


# -- command line ------------------------------------------------------------------------------------


def test_cli_dextrous_and_orientation(tmp_path, capsys):
    out = tmp_path / "d.json"
    assert main(["map", "planar-stewart", "--dextrous", "-10:10", "-q", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["graph"]["workspace"] == "dextrous" and data["graph"]["area"] == pytest.approx(0.098553, abs=2e-6)
    assert main(["map", "planar-stewart", "--dextrous", "-10:10", "--plot", str(tmp_path / "d.png")]) == 0
    text = capsys.readouterr().out
    assert "(eq. 2.30): area 0.098553" in text and "exact dextrous set" in text and "difference: area 0" in text
    assert main(["map", "planar-stewart", "--orientation", "0", "--json", str(tmp_path / "o.json")]) == 0
    assert "(fixed-orientation): area 0.3634" in capsys.readouterr().out
    assert json.loads((tmp_path / "o.json").read_text())["graph"]["label_suffix"] == " phi = 0°"
    assert main(["map", "planar-stewart", "--dextrous", "10:-10"]) == 2
    assert "min 10 is greater than max -10" in capsys.readouterr().err
    assert main(["map", "planar-stewart", "--orientation", "0,1"]) == 2
    assert "give 1 value" in capsys.readouterr().err
    assert tracer.__version__
