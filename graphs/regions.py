"""The region of a workspace graph: its closed cycles as rings, with their roles (outer or hole).

``G.graph["cycles"]`` (written by :func:`graphs.build.build_graph`) lists every
closed cycle of the map with its role and component; :func:`cycle_rings` turns
them back into closed output polylines from the edges' ``r``, and
:func:`region_path` into one matplotlib path whose outer rings run
counter-clockwise and whose holes run clockwise, so that a filled patch leaves
the holes empty under either fill rule.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
from matplotlib.path import Path

__all__ = ["cycle_rings", "region_path", "region_contains"]


def _piece_points(G: nx.MultiGraph, piece: list) -> np.ndarray:
    key, rev = int(piece[0]), bool(piece[1])
    for _, _, k, d in G.edges(keys=True, data=True):
        if k == key:
            r = np.asarray(d.get("r", []), dtype=float)
            break
    else:
        raise KeyError(f"cycle curve {key} is not an edge of the graph")
    if not len(r):
        return np.zeros((0, 2))
    first, last = (piece[2], piece[3]) if len(piece) >= 4 else ((len(r) - 1, 0) if rev else (0, len(r) - 1))
    part = r[first : last + 1] if first <= last else r[last : first + 1][::-1]
    return part[:, :2]


def cycle_rings(G: nx.MultiGraph) -> list[tuple[str, int, np.ndarray]]:
    """``(role, component, ring)`` per closed cycle of the graph (``ring``: closed ``(n, 2)`` array).

    Outer rings are counter-clockwise and holes clockwise.  Empty when the
    boundary did not close or the graph carries no cycles.

    Examples
    --------
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> [(role, comp, ring.shape) for role, comp, ring in cycle_rings(build_graph(square_map(n=3)))]
    [('outer', 0, (9, 2))]
    """
    if G.graph.get("boundary_status"):
        return []
    cycles = G.graph.get("cycles") or (
        [{"role": "outer", "component": 0, "pieces": G.graph["boundary"]}] if G.graph.get("boundary") else [])
    out = []
    for cyc in cycles:
        parts = [p for p in (_piece_points(G, piece) for piece in cyc["pieces"]) if len(p)]
        if not parts:
            continue
        ring = np.vstack(parts)
        keep = np.ones(len(ring), bool)
        keep[1:] = np.any(ring[1:] != ring[:-1], axis=1)  # the shared joints of consecutive pieces once
        ring = ring[keep]
        if len(ring) > 1 and np.all(ring[0] == ring[-1]):
            ring = ring[:-1]
        ring = np.vstack([ring, ring[:1]])
        x, y = ring[:, 0], ring[:, 1]
        signed = 0.5 * float(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1]))
        hole = cyc["role"] == "hole"
        if (signed < 0) != hole:
            ring = ring[::-1]
        out.append((str(cyc["role"]), int(cyc["component"]), ring))
    return out


def region_path(G: nx.MultiGraph) -> Path | None:
    """One compound path of every ring (holes reversed), or None when there is no closed cycle.

    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> path = region_path(build_graph(square_map()))
    >>> len(path.to_polygons())
    1
    """
    rings = cycle_rings(G)
    if not rings:
        return None
    verts, codes = [], []
    for _, _, ring in rings:
        verts.append(ring)
        codes.append(np.array([Path.MOVETO] + [Path.LINETO] * (len(ring) - 2) + [Path.CLOSEPOLY]))
    return Path(np.vstack(verts), np.concatenate(codes))


def region_contains(G: nx.MultiGraph, point) -> bool:
    """Whether ``point`` lies in the region: inside an odd number of the graph's rings (holes excluded).

    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> G = build_graph(square_map())
    >>> region_contains(G, (0.5, 0.5)), region_contains(G, (1.5, 0.5))
    (True, False)
    """
    inside = sum(bool(Path(ring).contains_point(tuple(point))) for _, _, ring in cycle_rings(G))
    return inside % 2 == 1
