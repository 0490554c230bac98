"""Compare maps of one section under different readings (e.g. the 6-3 platform's thesis and free readings).

Every boundary edge of every graph gets a ``readings`` attribute: the names
of the readings whose walked boundary it lies on (within ``tol`` at its
sample points), so a piece of the free reading's boundary that the thesis's
reading shares says ``["thesis", "free"]`` and one that only the free
reading reaches says ``["free"]``.
"""

from __future__ import annotations

from collections.abc import Mapping

import networkx as nx
import numpy as np
from matplotlib.figure import Figure

from tracer import inside, polyline_distance

from graphs.measures import boundary_polyline, polyline_area
from graphs.overlay import plot_workspaces

__all__ = ["compare_readings", "plot_readings", "outside_distance"]


def outside_distance(points: np.ndarray, ring: np.ndarray) -> float:
    """Largest distance of ``points`` outside the closed polygon ``ring`` (0 if all are inside or on it)."""
    worst = 0.0
    for p in np.asarray(points, float):
        if not inside(p, ring):
            worst = max(worst, polyline_distance(p, ring, closed=True))
    return worst


def compare_readings(graphs: Mapping[str, nx.MultiGraph], tol: float = 1e-3) -> dict[str, dict[str, float]]:
    """Areas and containment of several readings' maps; marks each boundary edge with its readings.

    Parameters
    ----------
    graphs : mapping of str to networkx.MultiGraph
        Reading name -> graph of a closed map of the same section.
    tol : float
        Distance within which an edge lies on another reading's boundary.

    Returns
    -------
    dict
        Per reading: ``area`` and, per other reading ``o``, ``outside:o`` (how far
        this boundary leaves the other region; 0 when contained in it).

    Examples
    --------
    >>> from graphs import build_graph, square_map
    >>> out = compare_readings({"a": build_graph(square_map()), "b": build_graph(square_map())})
    >>> round(out["a"]["area"], 12), out["a"]["outside:b"]
    (1.0, 0.0)
    """
    rings: dict[str, np.ndarray] = {}
    for name, G in graphs.items():
        if G.graph.get("boundary_status") or not G.graph.get("boundary"):
            raise ValueError(f"reading {name!r}: the boundary is not closed ({G.graph.get('boundary_status')!r})")
        rings[name] = boundary_polyline(G)[:, :2]
    out: dict[str, dict[str, float]] = {}
    for name, ring in rings.items():
        row = {"area": float(graphs[name].graph.get("area", polyline_area(ring)))}
        for other, ring_o in rings.items():
            if other != name:
                row[f"outside:{other}"] = outside_distance(ring, ring_o)
        out[name] = row
    for name, G in graphs.items():
        for _, _, d in G.edges(data=True):
            if not d.get("on_boundary"):
                d["readings"] = []
                continue
            pts = np.asarray(d.get("r", []), float).reshape(-1, 2)
            on = [name]
            for other, ring_o in rings.items():
                if other != name and pts.size and max(polyline_distance(p, ring_o, closed=True) for p in pts[:: max(1, len(pts) // 8)]) <= tol:
                    on.append(other)
            d["readings"] = on
    return out


def plot_readings(graphs: Mapping[str, nx.MultiGraph], title: str | None = None) -> Figure:
    """The readings' regions shaded over each other, each labeled with its area (cf. thesis Fig. 3.2)."""
    labels = [f"{name}: area {G.graph.get('area', 0.0):.3f}" for name, G in graphs.items()]
    return plot_workspaces(list(graphs.values()), labels, fill="each", show_points=False, title=title)
