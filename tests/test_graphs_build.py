"""build_graph on hand-made maps: nodes, edges, names, labels, attributes."""

from __future__ import annotations

import logging
from dataclasses import replace

import numpy as np
import pytest

from tracer.base.active import ActiveSet
from tracer.base.result import BoundaryPiece, MapCurve, WorkspaceMap
from tracer.base.status import CurveKind, CurveStatus

from graphs import END_KIND, boundary_cycle, build_graph, points_table, square_map


def _shuffled() -> WorkspaceMap:
    """The square with its points stored in another order and indices 20 + position."""
    m = square_map()
    order = [2, 4, 1, 0, 5, 3]  # new position -> old position
    new_pos = {old: new for new, old in enumerate(order)}
    m.points = [replace(m.points[old], index=20 + new) for new, old in enumerate(order)]
    for c in m.curves:
        c.start, c.end = new_pos[c.start], new_pos[c.end]
    return m


def test_square_nodes_edges_and_keys() -> None:
    G = build_graph(square_map())
    assert sorted(G.nodes) == [0, 1, 2, 3, 4, 5]
    assert sorted((min(u, v), max(u, v), k) for u, v, k in G.edges(keys=True)) == [
        (0, 1, 3), (0, 3, 0), (1, 2, 2), (2, 3, 1), (4, 5, 4)
    ]
    names = {n: d["name"] for n, d in G.nodes(data=True)}
    assert names == {0: "A", 1: "B", 2: "C", 3: "D", 4: "a", 5: "b"}
    labels = {d["name"]: d["label"] for _, d in G.nodes(data=True)}
    # transition points show the value of their free input l1 = 0.25
    assert labels == {
        "A": "(1 1 1)", "B": "(1 0 1)", "C": "(0 0 1)", "D": "(0 1 1)", "a": "(0.25 0 1)", "b": "(0.25 1 1)"
    }
    edges = {d["name"]: d["label"] for *_, d in G.edges(keys=True, data=True)}
    # thesis: AB [1 - 1] joins A (1 1 1) and B (1 0 1); boundary edges named clockwise
    assert edges == {"AB": "[1 - 1]", "BC": "[- 0 1]", "CD": "[0 - 1]", "DA": "[- 1 1]", "ab": "[0.25 - -]"}


def test_node_attributes() -> None:
    m = square_map()
    m.points[0].residual = 3e-13
    m.points[0].reason = "ok"
    d = build_graph(m).nodes[0]
    assert d["kind"] == "bifurcation" and d["on_boundary"] is True
    assert d["u"] == [1.0, 1.0] and d["r"] == [1.0, 1.0] and d["v"] == [1.0, 1.0, 1.0]
    assert d["z"] == [1.0, 1.0, 1.0] and d["w"] == [1.0]
    assert d["mode"] == "default" and d["reason"] == "ok" and d["residual"] == 3e-13
    assert d["active"] == "0:1,1:1,2:1"
    assert all(type(x) is float for x in d["u"] + d["v"] + d["z"])
    assert build_graph(m).nodes[4]["kind"] == "transition"


def test_edge_attributes_and_polylines() -> None:
    m = square_map(n=5)
    G = build_graph(m)
    d = G.edges[1, 0, 3]
    assert (d["start"], d["end"], d["index"], d["name"]) == (1, 0, 3, "AB")
    assert d["kind"] == "edge" and d["status"] == "bound_reached" and d["reason"] == ""
    assert d["on_boundary"] is True and d["boundary_consistent"] is True and d["mode"] == "default"
    assert np.array_equal(np.array(d["r"]), m.curves[3].r)
    assert np.array_equal(np.array(d["v"]), m.curves[3].v)
    assert np.array_equal(np.array(d["u"]), m.curves[3].u) and np.array_equal(np.array(d["w"]), m.curves[3].w)
    assert d["normals"] == [[1.0, 0.0]] * 5
    assert d["multipliers"] == [[1.0, 1.0]] * 5
    assert d["constants"] == {}
    fold = G.edges[4, 5, 4]
    assert fold["kind"] == "fold" and fold["on_boundary"] is False
    assert fold["constants"] == {"0": 0.25} and fold["multipliers"] == [[]] * 5


def test_graph_attributes() -> None:
    G = build_graph(square_map(suffix=" phi = 0°"))
    g = G.graph
    assert g["mechanism"] == "square" and g["workspace"] == "accessible" and g["task"] == {"workspace": "accessible"}
    assert g["limits"] == {"min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 1.0]}
    assert g["radiating_point"] == [0.5, 0.5] and g["area"] == 1.0 and g["mode"] == "default"
    assert [b[:2] for b in g["boundary"]] == [[0, False], [1, False], [2, False], [3, False]]
    assert g["boundary_status"] == "" and g["label_suffix"] == " phi = 0°"
    assert g["input_names"] == ["l1", "l2", "l3"] and g["output_names"] == ["x", "y"]
    assert g["label_indices"] == [0, 1, 2] and g["stats"] == {"curves": 5}
    assert G.nodes[0]["label"] == "(1 1 1) phi = 0°"
    assert G.edges[4, 5, 4]["label"] == "[0.25 - -] phi = 0°"


def test_limits_taken_at_label_indices() -> None:
    m = square_map()
    m.g_names = ("phi", "l1", "l2", "l3")
    m.lo, m.hi = np.array([-9.0, 0.0, 0.1, 0.2]), np.array([9.0, 1.0, 1.1, 1.2])
    m.label_indices = (1, 2, 3)
    g = build_graph(m).graph
    assert g["limits"] == {"min": [0.0, 0.1, 0.2], "max": [1.0, 1.1, 1.2]}


def test_names_follow_boundary_cycle_from_all_ones_corner() -> None:
    m = _shuffled()
    G = build_graph(m)
    by_name = {d["name"]: (n, d["label"]) for n, d in G.nodes(data=True)}
    assert by_name["A"] == (23, "(1 1 1)")
    assert [by_name[x][1] for x in "ABCD"] == ["(1 1 1)", "(1 0 1)", "(0 0 1)", "(0 1 1)"]
    assert by_name["a"] == (21, "(0.25 0 1)") and by_name["b"] == (24, "(0.25 1 1)")
    assert [n for n in G.nodes][:4] == [23, 22, 20, 25]  # inserted in naming order
    assert G.edges[22, 23, 3]["name"] == "AB" and G.edges[23, 25, 0]["name"] == "DA"


def test_names_counter_clockwise_option() -> None:
    G = build_graph(square_map(), clockwise_names=False)
    assert [G.nodes[n]["name"] for n in (0, 3, 2, 1)] == ["A", "B", "C", "D"]
    assert G.edges[0, 3, 0]["name"] == "AB" and G.edges[1, 0, 3]["name"] == "DA"


def test_names_clockwise_cycle_given() -> None:
    # the same square, cycle given clockwise (every curve walked backwards): names are geometric
    m = square_map()
    m.boundary = [BoundaryPiece(3, True), BoundaryPiece(2, True), BoundaryPiece(1, True), BoundaryPiece(0, True)]
    G = build_graph(m)
    assert [G.nodes[n]["name"] for n in range(4)] == ["A", "B", "C", "D"]
    assert boundary_cycle(G) == [(0, 1, 3), (1, 2, 2), (2, 3, 1), (3, 0, 0)]
    assert G.edges[1, 0, 3]["name"] == "AB" and G.edges[0, 3, 0]["name"] == "DA"
    assert G.edges[4, 5, 4]["name"] == "ab"  # interior: start -> end of the traced curve


def test_corner_without_all_ones_label_starts_at_first() -> None:
    m = square_map()
    m.points[0].active = ActiveSet.of({0: 1, 1: 1, 2: 0})
    m.boundary = m.boundary[1:] + m.boundary[:1]  # cycle starts at the corner (0, 1)
    G = build_graph(m)
    assert [G.nodes[n]["name"] for n in (3, 0, 1, 2)] == ["A", "B", "C", "D"]


def test_given_names_kept_and_not_reused() -> None:
    m = square_map()
    m.points[1].name = "A"
    m.points[5].name = "a"
    G = build_graph(m)
    assert [G.nodes[n]["name"] for n in range(6)] == ["B", "A", "C", "D", "b", "a"]


def test_interior_bifurcation_named_after_boundary_corners() -> None:
    m = square_map()
    m.points[3].on_boundary = False  # D becomes an interior point
    G = build_graph(m)
    assert [G.nodes[n]["name"] for n in range(4)] == ["A", "B", "C", "D"]
    m.points[1].on_boundary = False
    G = build_graph(m)
    assert [G.nodes[n]["name"] for n in range(4)] == ["A", "C", "B", "D"]


def test_open_curve_gets_end_node(caplog: pytest.LogCaptureFixture) -> None:
    m = square_map(n=4)
    c = m.curves[4]
    c.end, c.status, c.reason = None, CurveStatus.STEP_SIZE_TOO_SMALL, "corrector failed at h = 1e-9"
    with caplog.at_level(logging.WARNING, logger="graphs.build"):
        G = build_graph(m)
    assert "curve 4 has no end point" in caplog.text
    assert G.number_of_nodes() == 7 and G.has_edge(4, 6, 4)
    d = G.nodes[6]
    assert d["kind"] == END_KIND and d["reason"] == "corrector failed at h = 1e-9" and d["residual"] is None
    assert d["r"] == [0.25, 1.0] and d["v"] == m.curves[4].v[-1].tolist()
    e = G.edges[4, 6, 4]
    assert e["status"] == "step_size_too_small" and e["name"] == "" and (e["start"], e["end"]) == (4, 6)
    assert [r["name"] for r in points_table(G)] == ["A", "B", "C", "D", "a", "b"]


def test_curve_without_both_ends_and_self_loop() -> None:
    m = square_map(n=3)
    loose = replace(m.curves[4], index=7, start=None, end=None, reason="")
    loop = MapCurve(
        index=9, kind=CurveKind.FOLD, active=ActiveSet.of({0: 1}), z=np.zeros((3, 3)),
        r=np.array([[1.0, 1.0], [1.2, 1.1], [1.0, 1.0]]), u=np.zeros((3, 2)), v=np.tile([1.0, 0.0, 0.5], (3, 1)),
        w=np.zeros((3, 1)), g=np.zeros((3, 3)), normals=np.zeros((3, 2)), multipliers=np.ones((3, 1)),
        status=CurveStatus.CLOSED, reason="", start=0, end=0, mode="default",
    )
    m.curves += [loose, loop]
    G = build_graph(m)
    assert G.has_edge(6, 7, 7)
    assert G.nodes[6]["reason"] == "curve 7 has no start point" and G.nodes[7]["reason"] == "curve 7 has no end point"
    assert G.has_edge(0, 0, 9) and G.edges[0, 0, 9]["name"] == "AA"
    assert G.edges[0, 0, 9]["label"] == "[1 - 0.5]"  # l2 constant at its min stays "-"


def test_thesis_like_constant_label() -> None:
    m = square_map(n=5)
    c = m.curves[4]
    c.active = ActiveSet.of({2: 1})
    c.v = np.column_stack([np.linspace(0, 1, 5), np.full(5, 0.33347 - 2e-9), np.ones(5)])
    assert build_graph(m).edges[4, 5, 4]["label"] == "[- 0.3335 1]"


def test_boundary_cycle_and_points_table() -> None:
    G = build_graph(square_map())
    assert boundary_cycle(G) == [(0, 3, 0), (3, 2, 1), (2, 1, 2), (1, 0, 3)]
    rows = points_table(G)
    assert [r["name"] for r in rows] == ["A", "B", "C", "D", "a", "b"]
    assert rows[3] == {
        "key": 3, "name": "D", "label": "(0 1 1)", "kind": "bifurcation",
        "u": [0.0, 1.0], "w": [1.0], "v": [0.0, 1.0, 1.0], "on_boundary": True,
    }
    G.graph["boundary"].append([42, False])
    with pytest.raises(KeyError, match="42"):
        boundary_cycle(G)


def test_invalid_maps_raise() -> None:
    m = square_map()
    m.points[1] = replace(m.points[1], index=0)
    with pytest.raises(ValueError, match="duplicate MapPoint"):
        build_graph(m)
    m = square_map()
    m.curves[1] = replace(m.curves[1], index=0)
    with pytest.raises(ValueError, match="duplicate MapCurve"):
        build_graph(m)
    m = square_map()
    m.curves[2].end = 17
    with pytest.raises(ValueError, match="curve 2: end 17"):
        build_graph(m)


def test_output_names_fallbacks() -> None:
    m = square_map()
    m.mechanism = {"name": "m"}
    assert build_graph(m).graph["output_names"] == ["r1", "r2"]
    m.task = {"workspace": "vertical-plane", "output_names": ["rho", "z"]}
    assert build_graph(m).graph["output_names"] == ["rho", "z"]


def test_curve_keys_are_curve_indices_not_positions() -> None:
    m = square_map()
    for c in m.curves:
        c.index += 100
    m.boundary = [BoundaryPiece(1, False), BoundaryPiece(2, False), BoundaryPiece(3, False), BoundaryPiece(0, False)]
    G = build_graph(m)
    assert sorted(k for *_, k in G.edges(keys=True)) == [100, 101, 102, 103, 104]
    assert [b[:2] for b in G.graph["boundary"]] == [[101, False], [102, False], [103, False], [100, False]]
    assert boundary_cycle(G) == [(3, 2, 101), (2, 1, 102), (1, 0, 103), (0, 3, 100)]
    assert [G.nodes[n]["name"] for n in range(4)] == ["A", "B", "C", "D"]
    assert G.edges[3, 2, 101]["index"] == 101 and G.edges[3, 2, 101]["name"] == "CD"
    m.boundary.append(BoundaryPiece(5, False))
    with pytest.raises(ValueError, match="boundary piece 5"):
        build_graph(m)


def test_interior_points_ordered_by_joined_corner() -> None:
    m = square_map(n=3)
    inner = [replace(m.points[0], index=6, on_boundary=False, r=np.array([0.3, 0.3])),
             replace(m.points[0], index=7, on_boundary=False, r=np.array([0.7, 0.7]))]
    m.points += inner
    m.curves += [replace(m.curves[4], index=5, start=6, end=2), replace(m.curves[4], index=6, start=0, end=7)]
    G = build_graph(m)
    # point 7 is joined to A, point 6 only to C: 7 is lettered first (thesis: G joined to A, H to B)
    assert (G.nodes[7]["name"], G.nodes[6]["name"]) == ("E", "F")
    assert G.edges[0, 7, 6]["name"] == "AE" and G.edges[6, 2, 5]["name"] == "FC"
