"""The 6-3 Stewart platform's fixed-orientation workspace A[0°, 0°, 0°] as a graph (thesis section 4.2.1).

Thesis Fig. 4.1: 8 bifurcation points, 6 upper convex, 6 lower concave and
6 level bifurcation lines, 12 boundary surfaces; the top at z = 12.961 (all
legs at their maximum), the bottom at z = 2.646 (all at their minimum),
three-fold symmetry about the z axis.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import graphs
from graphs.plot3d import plot_spatial, save_spatial_plot
from graphs.spatial import build_spatial_graph, edge_order, line_kind, spatial_summary
from tracer.base.active import ActiveSet
from tracer_cli.main import main
from tracer.mechanisms import Stewart63
from tracer.maps.spatial import map_spatial
from tracer.tasks.task import FixedIntermediate

SUFFIX = " [0°, 0°, 0°]"
Z_TOP = 12.961481
Z_BOTTOM = math.sqrt(7.0)

#: Thesis section 4.2.1: the labeled points, lines and surfaces of A[0°, 0°, 0°].
THESIS_POINTS = {
    "A": "(1 1 1 1 1 1)", "B": "(0 1 - - 1 0)", "C": "(0 0 0 0 0 0)", "D": "(- - 0 1 1 0)",
    "E": "(1 0 0 1 - -)", "F": "(1 0 - - 0 1)", "G": "(- - 1 0 0 1)", "H": "(0 1 1 0 - -)",
}
THESIS_LINES = {
    "AB": "[- 1 - - 1 -]", "AD": "[- - - 1 1 -]", "AE": "[1 - - 1 - -]",
    "AF": "[1 - - - - 1]", "AG": "[- - 1 - - 1]", "AH": "[- 1 1 - - -]",
    "CB": "[0 - - - - 0]", "CD": "[- - 0 - - 0]", "CE": "[- 0 0 - - -]",
    "CF": "[- 0 - - 0 -]", "CG": "[- - - 0 0 -]", "CH": "[0 - - 0 - -]",
    "BD": "[- - - - 1 0]", "DE": "[- - 0 1 - -]", "EF": "[1 0 - - - -]",
    "FG": "[- - - - 0 1]", "GH": "[- - 1 0 - -]", "HB": "[0 1 - - - -]",
}


@pytest.fixture(scope="module")
def smap():
    return map_spatial(FixedIntermediate(Stewart63(), [0.0, 0.0, 0.0]), volume=False)


@pytest.fixture(scope="module")
def G(smap):
    return build_spatial_graph(smap)


@pytest.fixture(scope="module")
def smap_volume():
    """A coarse volume run: 2 Gauss nodes per interval, for the slice contours."""
    return map_spatial(FixedIntermediate(Stewart63(), [0.0, 0.0, 0.0]), volume=True, gauss_nodes=2,
                       slice_tolerance=1e-3)


def _edges(G):
    return {d["name"]: d for _, _, d in G.edges(data=True)}


def test_counts(G):
    assert G.number_of_nodes() == 8
    assert G.number_of_edges() == 18
    assert len(G.graph["surfaces"]) == 12
    kinds = [d["kind"] for _, _, d in G.edges(data=True)]
    assert {k: kinds.count(k) for k in ("upper", "lower", "level")} == {"upper": 6, "lower": 6, "level": 6}
    assert sorted(s["kind"] for s in G.graph["surfaces"]) == ["lower"] * 6 + ["upper"] * 6


def test_point_names_and_labels_follow_the_thesis(G):
    names = {d["name"]: d["label"] for _, d in G.nodes(data=True)}
    assert names == {k: v + SUFFIX for k, v in THESIS_POINTS.items()}
    assert [d["name"] for _, d in G.nodes(data=True)] == list("ABCDEFGH")
    assert "(0 1 - - 1 0) [0°, 0°, 0°]" in names.values()
    b = next(d for _, d in G.nodes(data=True) if d["name"] == "B")
    assert b["r"] == pytest.approx([6.196893, 0.0, 6.613006], abs=1e-6)
    assert b["theta_deg"] == pytest.approx(0.0, abs=1e-9)
    assert all(d["kind"] == "bifurcation" and d["on_boundary"] for _, d in G.nodes(data=True))
    assert all(len(d["u"]) == 3 and len(d["v"]) == 6 and len(d["w"]) == 3 for _, d in G.nodes(data=True))


def test_top_and_bottom(G):
    top = next(d for _, d in G.nodes(data=True) if d["name"] == "A")
    bottom = next(d for _, d in G.nodes(data=True) if d["name"] == "C")
    assert top["r"] == pytest.approx([0.0, 0.0, Z_TOP], abs=1e-6)
    assert bottom["r"] == pytest.approx([0.0, 0.0, Z_BOTTOM], abs=1e-6)
    assert G.graph["z_max"] == pytest.approx(Z_TOP, abs=1e-6)
    assert G.graph["z_min"] == pytest.approx(Z_BOTTOM, abs=1e-6)
    assert top["v"] == pytest.approx([15.0] * 6, abs=1e-7)
    assert bottom["v"] == pytest.approx([8.0] * 6, abs=1e-7)


def test_line_names_labels_and_kinds(G):
    edges = _edges(G)
    assert {n: d["label"] for n, d in edges.items()} == {k: v + SUFFIX for k, v in THESIS_LINES.items()}
    for name, d in edges.items():
        assert d["kind"] == ("upper" if name[0] == "A" else "lower" if name[0] == "C" else "level")
        r = np.asarray(d["r"])
        assert r.shape[1] == 3 and r.shape[0] == len(d["u"]) == len(d["v"]) == len(d["w"]) > 10
    for u, v, k, d in G.edges(keys=True, data=True):
        assert {u, v} == {d["start"], d["end"]} and k == d["index"]
    by_key = {k: d["name"] for _, _, k, d in G.edges(keys=True, data=True)}
    assert [by_key[k] for k in edge_order(G)] == list(THESIS_LINES)


def test_line_kind_rule():
    assert line_kind(ActiveSet.of({1: 1, 4: 1})) == "upper"
    assert line_kind(ActiveSet.of({0: 0, 5: 0})) == "lower"
    assert line_kind(ActiveSet.of({4: 1, 5: 0})) == "level"


def test_surfaces(G):
    surfaces = {s["name"]: s for s in G.graph["surfaces"]}
    assert list(surfaces) == ["ABD", "ADE", "AEF", "AFG", "AGH", "AHB", "CBD", "CDE", "CEF", "CFG", "CGH", "CHB"]
    assert surfaces["ABD"]["label"] == "[- - - - 1 -]" + SUFFIX  # leg 5 at its maximum
    assert surfaces["CBD"]["label"] == "[- - - - - 0]" + SUFFIX  # thesis: BCD = [- - - - - 0]
    assert surfaces["AFG"]["label"] == "[- - - - - 1]" + SUFFIX
    by_key = {k: d["name"] for _, _, k, d in G.edges(keys=True, data=True)}
    node_name = {n: d["name"] for n, d in G.nodes(data=True)}
    for s in surfaces.values():
        assert s["kind"] == ("upper" if s["side"] == 1 else "lower")
        assert 0 <= s["leg"] < 6 and s["input"] == f"l{s['leg'] + 1}"
        assert "".join(node_name[p] for p in s["points"]) == s["name"]
        lines = [by_key[k] for k in s["lines"]]
        assert len(lines) == 3
        # every rim line joins two of the surface's points and carries its limit
        for k in s["lines"]:
            d = next(d for _, _, kk, d in G.edges(keys=True, data=True) if kk == k)
            assert {d["start"], d["end"]} <= set(s["points"])
            assert f"{G.graph['label_indices'][s['leg']]}:{s['side']}" in d["active"].split(",")


def test_graph_attributes(G):
    g = G.graph
    assert g["mechanism"] == "stewart-6-3"
    assert g["workspace"] == "fixed-orientation"
    assert g["orientation"] == {"alpha": 0.0, "beta": 0.0, "gamma": 0.0}
    assert g["limits"] == {"min": [8.0] * 6, "max": [15.0] * 6}
    assert g["label_suffix"] == SUFFIX
    assert g["volume"] is None and g["slices"] == [] and g["contours"] == []
    assert len(g["radiating_point"]) == 3


def test_three_fold_symmetry(smap):
    pts = np.array([p.r for p in smap.points])
    c, s = math.cos(2 * math.pi / 3), math.sin(2 * math.pi / 3)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    turned = pts @ rot.T
    dist = np.linalg.norm(turned[:, None, :] - pts[None, :, :], axis=2)
    assert np.max(np.min(dist, axis=1)) < 1e-7
    # the rotation is a permutation of the points
    assert sorted(np.argmin(dist, axis=1)) == list(range(len(pts)))


def test_json_and_graphml_round_trips(G, tmp_path):
    graphs.write_json(G, tmp_path / "a.json")
    graphs.write_graphml(G, tmp_path / "a.graphml")
    for H in (graphs.read_json(tmp_path / "a.json"), graphs.read_graphml(tmp_path / "a.graphml")):
        assert H.graph == G.graph
        assert dict(H.nodes(data=True)) == dict(G.nodes(data=True))
        assert sorted(H.edges(keys=True, data=True), key=lambda e: e[2]) == \
            sorted(G.edges(keys=True, data=True), key=lambda e: e[2])
        assert H.graph["surfaces"][0]["lines"] == G.graph["surfaces"][0]["lines"]


def test_volume_contours_round_trip_and_plot(smap_volume, tmp_path):
    G = build_spatial_graph(smap_volume)
    assert G.graph["volume"] == pytest.approx(317.87, rel=0.02)
    contours = G.graph["contours"]
    assert len(contours) == len(G.graph["slices"]) > 0
    keys = {p["active"] for c in contours for p in c["pieces"]}
    assert keys <= {s["active"] for s in G.graph["surfaces"]}
    graphs.write_graphml(G, tmp_path / "v.graphml")
    H = graphs.read_graphml(tmp_path / "v.graphml")
    assert H.graph["contours"] == contours
    path = tmp_path / "v.png"
    fig = save_spatial_plot(H, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(fig.axes) == 2 and all(ax.name == "3d" for ax in fig.axes)
    assert "volume" in fig.get_suptitle()


def test_plot_without_contours_and_into_given_axes(smap, G):
    fig = plot_spatial(smap, contours=False)  # a SpatialMap is converted first
    ax = fig.axes[0]
    assert ax.get_xlabel() == "x" and ax.get_zlabel() == "z"
    assert sum(1 for line in ax.lines if str(line.get_gid()).startswith("line-")) >= 18
    from matplotlib.figure import Figure

    ax2 = Figure().add_subplot(projection="3d")
    assert plot_spatial(G, ax=ax2, title="t") is ax2.get_figure()
    assert ax2.get_title() == "t"


def test_summary(G):
    text = spatial_summary(G)
    assert text.splitlines()[0].startswith("stewart-6-3 workspace (fixed-orientation) [0°, 0°, 0°]: volume not computed")
    assert "8 points, 18 lines, 12 surfaces" in text
    assert "B (0 1 - - 1 0) [0°, 0°, 0°]" in text
    assert "lines: 6 upper, 6 lower, 6 level" in text
    assert "ABD [- - - - 1 -] [0°, 0°, 0°]" in text


def test_cli_orientation_no_volume(tmp_path, capsys):
    out = tmp_path / "s.json"
    rc = main(["map", "stewart-6-3", "--orientation", "0,0,0", "--no-volume", "-q", "--json", str(out)])
    assert rc == 0
    data = json.loads(out.read_text())
    assert data["graph"]["workspace"] == "fixed-orientation"
    assert data["graph"]["volume"] is None
    assert len(data["nodes"]) == 8 and len(data["edges"]) == 18 and len(data["graph"]["surfaces"]) == 12
    assert data["graph"]["z_max"] == pytest.approx(Z_TOP, abs=1e-6)
    assert "(0 1 - - 1 0) [0°, 0°, 0°]" in {n["label"] for n in data["nodes"]}
    assert capsys.readouterr().out == ""


def test_cli_plane_30(tmp_path, capsys):
    out, png = tmp_path / "p.json", tmp_path / "p.png"
    rc = main(["map", "stewart-6-3", "--orientation", "0,0,0", "--plane", "30", "--json", str(out), "--plot", str(png)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "(- - - - 1 0) [0°, 0°, 0°] [theta_i = 30°]" in text
    data = json.loads(out.read_text())
    assert data["graph"]["output_names"] == ["rho", "z"]
    labels = {n["label"] for n in data["nodes"]}
    assert {"(1 1 1 1 1 1) [0°, 0°, 0°] [theta_i = 30°]", "(0 0 0 0 0 0) [0°, 0°, 0°] [theta_i = 30°]",
            "(- - - - 1 0) [0°, 0°, 0°] [theta_i = 30°]", "(- - - - 0 1) [0°, 0°, 0°] [theta_i = 30°]"} == labels
    assert {e["label"] for e in data["edges"]} >= {"[- - - - - 0] [0°, 0°, 0°] [theta_i = 30°]",
                                                  "[- - - - 1 -] [0°, 0°, 0°] [theta_i = 30°]"}
    assert png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--orientation", "0,0"], "give 3 value(s)"),
        (["--orientation", "0,x,0"], "not a comma-separated list of numbers"),
        (["--orientation", "0,nan,0"], "NaN"),
    ],
)
def test_cli_bad_orientation(args, needle, capsys):
    assert main(["map", "stewart-6-3", *args, "--no-volume"]) == 2
    assert needle in capsys.readouterr().err


def test_cli_plane_needs_a_3d_task(capsys):
    assert main(["map", "planar-stewart", "--plane", "30"]) == 2
    assert "--plane needs a workspace with 3 outputs" in capsys.readouterr().err
