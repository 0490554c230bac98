"""Areas of polylines and of a graph's boundary cycle."""

from __future__ import annotations

import networkx as nx
import numpy as np

from graphs.build import boundary_cycle

__all__ = ["polyline_area", "boundary_polyline", "graph_area"]


def polyline_area(points: np.ndarray, signed: bool = False) -> float:
    """Area enclosed by a closed polyline (shoelace formula).

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        Vertices; the polygon is closed automatically when the last point
        differs from the first.
    signed : bool, optional
        Return the signed area (positive for counter-clockwise).

    Returns
    -------
    float
        0.0 for fewer than three vertices.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    >>> polyline_area(square), polyline_area(square[::-1], signed=True)
    (2.0, -2.0)
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[0] < 3:
        return 0.0
    if not np.array_equal(p[0], p[-1]):
        p = np.vstack([p, p[:1]])
    x, y = p[:, 0], p[:, 1]
    area = 0.5 * (np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1]))
    return float(area if signed else abs(area))


def boundary_polyline(G: nx.MultiGraph) -> np.ndarray:
    """The boundary cycle as one closed ``(n, k)`` array of outputs, rebuilt from the edges.

    Follows ``G.graph["boundary"]``; each curve's ``r`` polyline is reversed
    where the cycle walks it backwards, and shared end points are kept once.

    Examples
    --------
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> boundary_polyline(build_graph(square_map(n=3))).tolist()[:4]
    [[1.0, 1.0], [0.5, 1.0], [0.0, 1.0], [0.0, 0.5]]
    """
    parts = []
    for (u, v, key), piece in zip(boundary_cycle(G), G.graph["boundary"]):
        r = np.asarray(G.edges[u, v, key]["r"], dtype=float)
        rev = bool(piece[1])
        first, last = (piece[2], piece[3]) if len(piece) >= 4 else ((len(r) - 1, 0) if rev else (0, len(r) - 1))
        parts.append(r[first : last + 1] if first <= last else r[last : first + 1][::-1])
    parts = [p for p in parts if p.size]
    if not parts:
        return np.zeros((0, 2))
    return np.vstack([p[:-1] for p in parts] + [parts[0][:1]])


def graph_area(G: nx.MultiGraph) -> float:
    """Area inside the boundary cycle; 0.0 when the boundary did not close.

    Examples
    --------
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> graph_area(build_graph(square_map()))
    1.0
    """
    if G.graph.get("boundary_status") or not G.graph.get("boundary"):
        return 0.0
    return polyline_area(boundary_polyline(G))
