"""Letters in the thesis's order and point labels with free-input values, on hand-made and real maps."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import networkx as nx
import numpy as np
import pytest

import tracer
from tracer.base.active import ActiveSet
from tracer.mechanisms import MODIFIED_LIMITS, PlanarStewart, get_mechanism
from tracer.base.result import WorkspaceMap
from tracer.base.status import PointKind

from graphs import boundary_polyline, build_graph, square_map
from graphs.naming import boundary_positions, lowercase_letters, naming_order, point_names


def _by_name(G: nx.MultiGraph) -> dict[str, dict[str, Any]]:
    return {d["name"]: d for _, d in G.nodes(data=True) if d["name"]}


def _at(G: nx.MultiGraph, u: tuple[float, float]) -> dict[str, Any]:
    """The one named node whose output is ``u`` (to 1e-5)."""
    hits = [d for _, d in G.nodes(data=True) if d["name"] and np.allclose(d["u"], u, atol=1e-5)]
    assert len(hits) == 1, hits
    return hits[0]


def _edge_names(G: nx.MultiGraph) -> dict[str, str]:
    return {d["name"]: d["label"] for *_, d in G.edges(keys=True, data=True)}


# --- hand-made maps ---------------------------------------------------------------------------


def _with_point(m: WorkspaceMap, r: tuple[float, float], active: dict[int, int], kind: PointKind, on_b: bool) -> int:
    """Append a copy of point 0 at ``r``; returns its position."""
    m.points.append(replace(m.points[0], index=len(m.points), r=np.array(r), u=np.array(r), kind=kind,
                            active=ActiveSet.of(active), on_boundary=on_b))
    return len(m.points) - 1


def test_lowercase_letters() -> None:
    seq = lowercase_letters()
    assert [next(seq) for _ in range(28)][-3:] == ["z", "a1", "b1"]


def test_corner_off_the_cycle_vertices_placed_by_polyline_position() -> None:
    # a corner in the middle of the right edge: no boundary curve ends there (serial arm's (1 0 0))
    m = square_map()
    pos = _with_point(m, (1.0, 0.5), {0: 1, 1: 1, 2: 0}, PointKind.BIFURCATION, True)
    assert boundary_positions(m)[pos] == pytest.approx(0.5)
    names = point_names(m)
    assert [names[p] for p in (0, pos, 1, 2, 3)] == ["A", "B", "C", "D", "E"]
    assert naming_order(m)[:5] == [0, pos, 1, 2, 3]
    ccw = point_names(m, clockwise=False)
    assert [ccw[p] for p in (0, 3, 2, 1, pos)] == ["A", "B", "C", "D", "E"]


def test_boundary_positions_follow_the_graph_polyline() -> None:
    m = square_map(n=5)
    poly = boundary_polyline(build_graph(m))
    assert np.array_equal(poly, m.boundary_polyline())
    where, ccw = boundary_positions(m), boundary_positions(m, clockwise=False)
    assert where == pytest.approx({0: 0.0, 1: 1.0, 2: 2.0, 3: 3.0, 4: 1.75, 5: 3.25})
    assert ccw == pytest.approx({0: 0.0, 1: 3.0, 2: 2.0, 3: 1.0, 4: 2.25, 5: 0.75})
    m.points[4].on_boundary = False
    m.points[5].r = np.array([np.nan, 1.0])
    assert set(boundary_positions(m)) == {0, 1, 2, 3}
    m.boundary = []
    assert boundary_positions(m) == {}


def test_boundary_transitions_follow_the_walk_from_the_all_ones_corner() -> None:
    m = square_map()
    top = _with_point(m, (0.75, 1.0), {1: 1, 2: 1}, PointKind.TRANSITION, True)  # just before A, clockwise
    right = _with_point(m, (1.0, 0.5), {0: 1, 2: 1}, PointKind.TRANSITION, True)  # just after A
    names = point_names(m)
    assert [names[p] for p in (right, 4, 5, top)] == ["a", "b", "c", "d"]


def test_no_corner_starts_at_the_first_polyline_point() -> None:
    m = square_map()
    for p in m.points[:4]:
        p.kind = PointKind.DEGENERATE
    m.boundary = m.boundary[2:] + m.boundary[:2]  # polyline starts at (0, 0), clockwise: up the left edge
    assert [point_names(m)[p] for p in (5, 4)] == ["a", "b"]


def test_interior_transitions_by_lowest_joined_letter_then_key() -> None:
    m = square_map(n=3)
    for p in m.points[4:6]:
        p.on_boundary = False
    fold = m.curves[4]
    t6 = _with_point(m, (0.4, 0.4), {}, PointKind.TRANSITION, False)
    t7 = _with_point(m, (0.6, 0.6), {}, PointKind.TRANSITION, False)
    m.points[t6].index, m.points[t7].index = 31, 30  # keys out of position order
    m.curves = m.curves[:4] + [
        replace(fold, index=4, start=4, end=2),  # 4 joined to C
        replace(fold, index=5, start=5, end=4),  # 5 joined only to 4
        replace(fold, index=6, start=t6, end=1),  # t6 and t7 both joined to B: key 30 first
        replace(fold, index=7, start=1, end=t7),
    ]
    names = point_names(m)
    assert [names[p] for p in (t7, t6, 4, 5)] == ["a", "b", "c", "d"]


def test_transition_point_label_shows_free_values() -> None:
    m = square_map(suffix=" phi = 0°")
    m.points[4].v = np.array([0.25, 1e-12, 1.0])  # l2 within 1e-9 of its minimum: still 0
    m.points[5].active = ActiveSet.of({1: 1})
    m.points[5].v = np.array([0.25, 1.0, 0.5])
    G = build_graph(m)
    assert G.nodes[4]["label"] == "(0.25 0 1) phi = 0°" and G.nodes[5]["label"] == "(0.25 1 0.5) phi = 0°"
    assert G.nodes[0]["label"] == "(1 1 1) phi = 0°"  # corners: every input active


# --- real maps ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def serial_map() -> WorkspaceMap:
    return tracer.map_workspace(get_mechanism("serial-3r"))


@pytest.fixture(scope="module")
def standard_graph() -> nx.MultiGraph:
    return build_graph(tracer.map_workspace(PlanarStewart()))


@pytest.fixture(scope="module")
def modified_graph() -> nx.MultiGraph:
    return build_graph(tracer.map_workspace(PlanarStewart(*MODIFIED_LIMITS)))


SERIAL_CORNERS = {  # label -> u
    "(1 1 1)": (0.0, 5.196152), "(1 0 0)": (4.5, 2.598076), "(0 1 1)": (4.5, -2.598076), "(0 0 0)": (0.0, -5.196152),
}


def test_serial_arm_thesis_letters_counter_clockwise(serial_map: WorkspaceMap) -> None:
    # thesis Fig. 2.5-2.7: A, B, C, D down the inner arc, c and d on the far boundary next to A
    G = build_graph(serial_map, clockwise_names=False)
    by = _by_name(G)
    for name, label in zip("ABCD", ("(1 1 1)", "(1 0 0)", "(0 1 1)", "(0 0 0)")):
        d = by[name]
        assert d["label"] == label and d["kind"] == "bifurcation" and d["on_boundary"] is True
        assert d["u"] == pytest.approx(SERIAL_CORNERS[label], abs=1e-6)
    assert _at(G, (3.5, 6.062178))["name"] == "c" and _at(G, (0.5, 6.062178))["name"] == "d"
    edges = _edge_names(G)
    assert edges["cd"] == "[1 - 0.0]" and edges["dA"] == "[1 1 -]"
    assert edges["AC"] == "[- 1 1]" and edges["BD"] == "[- 0 0]"  # the two coinciding inner-arc curves


def test_serial_arm_letters_clockwise(serial_map: WorkspaceMap) -> None:
    G = build_graph(serial_map)
    by = _by_name(G)
    assert [by[x]["label"] for x in "ABCDEFGH"] == [
        "(1 1 1)", "(0 0 0)", "(0 1 1)", "(1 0 0)", "(0 0 1)", "(0 1 0)", "(1 0 1)", "(1 1 0)"
    ]
    for name in "ABCD":
        d = by[name]
        assert d["on_boundary"] is True and d["u"] == pytest.approx(SERIAL_CORNERS[d["label"]], abs=1e-6)
    np.testing.assert_allclose(
        [by[x]["u"] for x in "abcd"], [(0.5, 6.062178), (3.5, 6.062178), (3.5, -6.062178), (0.5, -6.062178)], atol=1e-6
    )
    assert all(by[x]["kind"] == "transition" and by[x]["on_boundary"] for x in "abcd")
    edges = _edge_names(G)
    assert edges["Aa"] == "[1 1 -]" and edges["ab"] == "[1 - 0.0]" and edges["bc"] == "[- 0.0 0.0]"


def test_serial_arm_transition_labels(serial_map: WorkspaceMap) -> None:
    G = build_graph(serial_map)
    assert _at(G, (3.5, 6.062178))["label"] == "(1 0.0 0.0)"  # thesis point c
    assert _at(G, (0.5, 6.062178))["label"] == "(1 1 0.0)"
    assert _at(G, (3.5, -6.062178))["label"] == "(0 0.0 0.0)"  # thesis point e
    assert _at(G, (5.0, 3.464102))["label"] == "(1 0 0.0)"
    assert _at(G, (1.188982, 6.178133))["label"] == "(1 1 -0.7137)"
    labels = sorted(d["label"] for _, d in G.nodes(data=True) if d["kind"] == "transition")
    assert "(1 -0.3335 1)" in labels and "(0 0.3335 0)" in labels
    assert all(e != "-" for x in labels for e in x.strip("()").split())  # no free entry is left as "-"
    names = [d["name"] for _, d in G.nodes(data=True) if d["kind"] == "transition"]
    assert names == [chr(ord("a") + k) for k in range(14)]


def test_standard_platform_letters_unchanged(standard_graph: nx.MultiGraph) -> None:
    by = _by_name(standard_graph)
    assert [by[x]["label"] for x in "ABCDEFGH"] == [
        "(1 1 1)", "(1 0 1)", "(1 0 0)", "(0 0 0)", "(0 1 0)", "(0 1 1)", "(1 1 0)", "(0 0 1)"
    ]
    assert [by[x]["on_boundary"] for x in "ABCDEFGH"] == [True] * 6 + [False] * 2
    assert by["A"]["u"] == pytest.approx([1.0, np.sqrt(3.0)], abs=1e-9)
    assert by["G"]["u"] == pytest.approx([0.92857151, 1.3608971], abs=1e-7)
    assert {"AB", "BC", "CD", "DE", "EF", "FA"} <= set(_edge_names(standard_graph))


def test_modified_platform_boundary_transitions(modified_graph: nx.MultiGraph) -> None:
    by = _by_name(modified_graph)
    assert by["A"]["label"] == "(1 1 1)" and by["A"]["u"] == pytest.approx([0.785714, 2.35064], abs=1e-5)
    # thesis A' and C': leg 1 at its maximum, the platform collinear with it
    a, b = by["a"], by["b"]
    assert a["kind"] == b["kind"] == "transition" and a["on_boundary"] and b["on_boundary"]
    assert a["label"] == "(1 1.633 1)" and a["u"] == pytest.approx([1.0, 2.236068], abs=1e-6)
    assert b["label"] == "(1 0 2.646)" and b["u"] == pytest.approx([1.25, 1.984313], abs=1e-6)
    edges = _edge_names(modified_graph)
    assert edges["Aa"] == "[1 - 1]" and edges["ab"] == "[1 - -]" and edges["bB"] == "[1 0 -]"
    inner = sorted((d["name"], d["label"]) for _, d in modified_graph.nodes(data=True)
                   if d["kind"] == "transition" and not d["on_boundary"])
    assert inner == [("c", "(0 0 2.484)"), ("d", "(0 1.668 1)")]
