"""Lighter exports: at most ``max_points`` polyline points per curve, and the size a JSON export will have."""

from __future__ import annotations

import json

import networkx as nx
import numpy as np

from graphs._plain import plain

__all__ = ["thin_graph", "json_size"]

#: Above this many bytes an export is worth a warning (``tracer map --max-points`` thins it).
LARGE_EXPORT = 20_000_000


def json_size(G: nx.MultiGraph) -> int:
    """Bytes of ``G`` as compact node-link JSON (an estimate of the export's size)."""
    return len(json.dumps(plain(nx.node_link_data(G, edges="edges")), separators=(",", ":")))


def thin_graph(G: nx.MultiGraph, max_points: int) -> nx.MultiGraph:
    """A copy of ``G`` whose curves keep at most ``max_points`` polyline points each (ends and boundary ends kept).

    Every per-point list of an edge (``u``, ``w``, ``v``, normals, multipliers)
    is sampled at the same indices; the graph's ``boundary`` pieces are
    re-indexed to the kept points.  The area and every other value stay as
    mapped.

    Examples
    --------
    >>> from graphs import build_graph, square_map
    >>> G = build_graph(square_map(n=101))
    >>> H = thin_graph(G, 5)
    >>> max(len(d["u"]) for *_, d in H.edges(data=True)), H.graph["area"] == G.graph["area"]
    (5, True)
    """
    if isinstance(max_points, bool) or not isinstance(max_points, int) or max_points < 2:
        raise ValueError(f"max_points = {max_points!r}; give a whole number >= 2")
    H = G.copy()
    H.graph = dict(G.graph)
    pieces = [list(p) for p in G.graph.get("boundary", [])]
    keep_of: dict[int, np.ndarray] = {}
    for _, _, key, d in H.edges(keys=True, data=True):
        n = len(d.get("u", []))
        if n <= max_points:
            continue
        must = {0, n - 1}
        for p in pieces:
            if p[0] == key:
                must.update(int(i) for i in p[2:] if 0 <= int(i) < n)
        spare = max(max_points - len(must), 0)
        picks = set(np.linspace(0, n - 1, spare + 2).round().astype(int).tolist()) if spare else set()
        keep = np.array(sorted(must | picks), dtype=int)
        keep_of[key] = keep
        for attr, value in list(d.items()):
            if isinstance(value, list) and len(value) == n:
                d[attr] = [value[i] for i in keep]
    for p in pieces:
        keep = keep_of.get(p[0])
        if keep is not None:
            p[2:] = [int(np.searchsorted(keep, int(i))) for i in p[2:]]
    if "boundary" in H.graph:
        H.graph["boundary"] = pieces
    H.graph["thinned_to"] = int(max_points)
    return H


