"""Shoelace areas and the boundary polyline rebuilt from a graph."""

from __future__ import annotations

import numpy as np
import pytest

from tracer.base.result import BoundaryPiece

from graphs import boundary_polyline, build_graph, graph_area, polyline_area, square_map


def test_polyline_area_triangle_and_orientation() -> None:
    tri = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]])
    assert polyline_area(tri) == 6.0
    assert polyline_area(tri, signed=True) == 6.0
    assert polyline_area(tri[::-1], signed=True) == -6.0
    assert polyline_area(np.vstack([tri, tri[:1]])) == 6.0  # explicitly closed: same
    assert polyline_area(tri[:2]) == 0.0
    assert polyline_area(np.zeros((0, 2))) == 0.0


def test_polyline_area_circle() -> None:
    t = np.linspace(0.0, 2.0 * np.pi, 2001)
    circle = np.column_stack([2.0 * np.cos(t), 2.0 * np.sin(t)])
    assert polyline_area(circle) == pytest.approx(4.0 * np.pi, rel=1e-5)


def test_boundary_polyline_matches_workspace_map() -> None:
    m = square_map(n=6)
    G = build_graph(m)
    p = boundary_polyline(G)
    assert p.shape == (21, 2)
    assert np.array_equal(p, m.boundary_polyline())
    assert p[0].tolist() == p[-1].tolist() == [1.0, 1.0]
    assert graph_area(G) == m.area() == 1.0


def test_boundary_polyline_reversed_pieces() -> None:
    m = square_map(n=4)
    m.boundary = [BoundaryPiece(i, True) for i in (3, 2, 1, 0)]
    G = build_graph(m)
    p = boundary_polyline(G)
    assert np.array_equal(p, m.boundary_polyline())
    assert p[:4].tolist() == [[1.0, 1.0], [1.0, 2 / 3], [1.0, 1 / 3], [1.0, 0.0]]
    assert polyline_area(p, signed=True) == -1.0  # walked clockwise
    assert graph_area(G) == 1.0


def test_graph_area_zero_when_open() -> None:
    m = square_map()
    m.boundary_status = "boundary did not close: curve 2 failed"
    assert graph_area(build_graph(m)) == 0.0
    m = square_map()
    m.boundary = []
    G = build_graph(m)
    assert graph_area(G) == 0.0 and boundary_polyline(G).shape == (0, 2)


def test_graph_area_of_modified_polyline() -> None:
    G = build_graph(square_map(n=3))
    G.edges[0, 3, 0]["r"] = [[1.0, 1.0], [0.5, 1.5], [0.0, 1.0]]  # a roof on the top edge
    assert graph_area(G) == pytest.approx(1.25, abs=1e-15)
