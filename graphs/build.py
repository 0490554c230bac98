"""The tracer's :class:`~tracer.base.result.WorkspaceMap` as a plain ``networkx.MultiGraph``.

Nodes are the map's points (key: ``MapPoint.index``), edges its curves (key:
``MapCurve.index``), inserted in naming order (see :mod:`graphs.naming`), so
iterating ``G.nodes`` lists ``A, B, C, ...`` first and ``a, b, ...`` last.  Every attribute is plain
data (lists, dicts, ``str``, ``float``, ``int``, ``bool``, ``None``), ready for
JSON and GraphML export.  A curve whose start or end point is missing gets an
extra node of kind ``"end"`` at its first/last traced point, so no traced
curve is lost.
"""

from __future__ import annotations

import logging
from typing import Any

import networkx as nx
import numpy as np

from tracer import PointKind
from tracer import MapCurve, MapPoint, WorkspaceMap

from graphs._plain import plain
from graphs._plain import rows as _rows
from graphs._plain import vec as _vec
from graphs.labels import constant_inputs, curve_label, point_inputs, point_label
from graphs.naming import naming_order, point_names, reverses_cycle

__all__ = ["END_KIND", "build_graph", "boundary_cycle", "points_table"]

logger = logging.getLogger(__name__)

#: ``kind`` of the nodes added for curves whose start or end point is missing.
END_KIND = "end"


def _graph_attrs(wmap: WorkspaceMap) -> dict[str, Any]:
    li = list(wmap.label_indices)
    mech = plain(dict(wmap.mechanism))
    task = plain(dict(wmap.task))
    k = int(np.asarray(wmap.radiating_point).size) or 2
    outputs = task.get("output_names") or mech.get("outputs") or [f"r{i + 1}" for i in range(k)]
    return {
        "mechanism": str(mech.get("name", "")),
        "mechanism_info": mech,
        "workspace": str(wmap.workspace),
        "task": task,
        "input_names": [str(x) for x in wmap.input_names],
        "output_names": [str(x) for x in outputs],
        "label_indices": [int(i) for i in li],
        "limits": _limits_attr(wmap, mech, li),
        "periodic_inputs": [str(x) for x in task.get("periodic_inputs", [])],
        "radiating_point": _vec(wmap.radiating_point),
        "area": float(wmap.area()),
        "mode": str(wmap.mode),
        "boundary": [
            [int(wmap.curves[p.curve].index), bool(p.reversed), *p.indices(wmap.curves[p.curve].n_points)]
            for p in wmap.boundary
        ],
        "boundary_status": str(wmap.boundary_status),
        "cycles": _cycles_attr(wmap),
        "check_status": str(getattr(wmap, "check_status", "")),
        "status": str(getattr(wmap, "status", wmap.boundary_status)),
        "check": plain(dict(wmap.stats.get("check", {}))),
        "notes": [str(x) for x in getattr(wmap, "notes", [])],
        "label_suffix": str(wmap.label_suffix),
        "stats": plain(dict(wmap.stats)),
    }


def _limits_attr(wmap: WorkspaceMap, mech: dict[str, Any], li: list[int]) -> dict[str, list[float]]:
    """The inputs' limits; an input that turns fully (its limit dropped from the map) shows the mechanism's range."""
    lo, hi = np.asarray(wmap.lo, float)[li], np.asarray(wmap.hi, float)[li]
    own = mech.get("limits") or {}
    own_lo, own_hi = np.asarray(own.get("min", []), float), np.asarray(own.get("max", []), float)
    if own_lo.shape == lo.shape and own_hi.shape == hi.shape:
        lo = np.where(np.isfinite(lo), lo, own_lo)
        hi = np.where(np.isfinite(hi), hi, own_hi)
    return {"min": _vec(lo), "max": _vec(hi)}


def _cycles_attr(wmap: WorkspaceMap) -> list[dict[str, Any]]:
    """Every closed cycle of the map: role (``outer`` or ``hole``), component id and pieces."""
    if wmap.boundary_status or not wmap.boundary:
        return []
    out = []
    for cycle, (role, component) in zip(wmap.cycles(), wmap.cycle_roles()):
        out.append({
            "role": str(role),
            "component": int(component),
            "pieces": [[int(wmap.curves[p.curve].index), bool(p.reversed), *p.indices(wmap.curves[p.curve].n_points)]
                       for p in cycle],
        })
    return out


def _point_attrs(p: MapPoint, name: str, wmap: WorkspaceMap) -> dict[str, Any]:
    li = list(wmap.label_indices)
    lo, hi = np.asarray(wmap.lo, float)[li], np.asarray(wmap.hi, float)[li]
    if p.kind is PointKind.BIFURCATION:
        # a corner names its limits; inputs that are free there print "-" as in (0 1 - - 1 0)
        sides, consts = p.active, None
    else:
        sides, consts = point_inputs(p.active, li, p.v, lo, hi)
    return {
        "label": point_label(sides, li, len(li), consts, suffix=wmap.label_suffix),
        "name": name,
        "kind": str(p.kind.value),
        "active": p.active.key(),
        "u": _vec(p.u), "w": _vec(p.w), "v": _vec(p.v), "z": _vec(p.z), "r": _vec(p.r),
        "on_boundary": bool(p.on_boundary),
        "mode": str(p.mode),
        "reason": str(p.reason),
        "residual": float(p.residual),
    }


def _end_attrs(c: MapCurve, row: int, which: str) -> dict[str, Any]:
    def at(a: np.ndarray) -> list[float]:
        a = np.asarray(a, dtype=float)
        return _vec(a[row]) if a.ndim == 2 and a.shape[0] else []

    return {
        "label": "", "name": "", "kind": END_KIND, "active": c.active.key(),
        "u": at(c.u), "w": at(c.w), "v": at(c.v), "z": at(c.z), "r": at(c.r),
        "on_boundary": bool(c.on_boundary), "mode": str(c.mode),
        "reason": str(c.reason) or f"curve {c.index} has no {which} point",
        "residual": None,
    }


def _curve_attrs(
    c: MapCurve, start: int, end: int, G: nx.MultiGraph, wmap: WorkspaceMap, flip: bool
) -> dict[str, Any]:
    li = list(wmap.label_indices)
    active_g = set(c.active.indices)
    free = [i for i, gi in enumerate(li) if gi not in active_g]
    lo, hi = np.asarray(wmap.lo, float)[li], np.asarray(wmap.hi, float)[li]
    consts = constant_inputs(np.asarray(c.v, float), free, lo, hi)
    a, b = G.nodes[end if flip else start]["name"], G.nodes[start if flip else end]["name"]
    label = curve_label(c.active, li, len(li), consts, suffix=wmap.label_suffix)
    singular = [str(x) for x in getattr(c, "singular", ())]
    if singular:  # a singularity curve: the active mode functions follow the label
        label += " {" + ", ".join(singular) + " = 0}"
    return {
        "label": label,
        "singular": singular,
        "name": a + b if a and b else "",
        "kind": str(c.kind.value),
        "status": str(c.status.value),
        "reason": str(c.reason),
        "active": c.active.key(),
        "constants": {str(i): v for i, v in consts.items()},
        "on_boundary": bool(c.on_boundary),
        "boundary_consistent": bool(c.boundary_consistent),
        # "global": on the walked outer boundary; "local": the multiplier signs of a boundary but
        # inside the set (a sheet's boundary: the thesis's near-global boundary); "interior": mixed signs
        "boundary_kind": "global" if c.on_boundary else ("local" if c.boundary_consistent else "interior"),
        "mode": str(c.mode),
        "start": start, "end": end, "index": int(c.index),
        "u": _rows(c.u), "w": _rows(c.w), "v": _rows(c.v), "r": _rows(c.r),
        "normals": _rows(c.normals), "multipliers": _rows(c.multipliers),
    }


def build_graph(wmap: WorkspaceMap, *, clockwise_names: bool = True) -> nx.MultiGraph:
    """Turn a traced map into a labeled multigraph.

    Parameters
    ----------
    wmap : WorkspaceMap
        ``curve.start``/``curve.end`` are positions in ``wmap.points`` (or
        ``None``) and ``BoundaryPiece.curve`` a position in ``wmap.curves``;
        ``MapPoint.index``/``MapCurve.index`` (the node/edge keys) must be unique.
    clockwise_names : bool, optional
        Letter the boundary points clockwise from the all-``1`` corner, as the
        thesis does for the planar platform (see :mod:`graphs.naming`;
        ``False`` gives the serial arm's counter-clockwise letters); boundary
        edges are named in that walking direction (``"AB"``), other edges
        start to end.  Point labels show the values of the inputs that are
        not active (see :func:`graphs.labels.point_inputs`).

    Returns
    -------
    networkx.MultiGraph
        Graph attributes: ``mechanism`` (name), ``mechanism_info``, ``workspace``,
        ``task``, ``input_names``, ``output_names``, ``label_indices``,
        ``limits`` (``{"min", "max"}`` of the inputs; an input that turns fully shows the mechanism's
        range), ``periodic_inputs`` (the names of the inputs that turn fully: their limit is no
        boundary, and their labels' entries are ``-`` or a value within half a turn of home), ``radiating_point``,
        ``area``, ``mode``, ``boundary`` (``[curve, reversed, first, last]``: polyline indices walked),
        ``cycles`` (every closed cycle, the outer boundary first: ``{"role": "outer" or "hole",
        "component": id, "pieces": [[curve, reversed, first, last], ...]}``), ``boundary_status``, ``label_suffix``, ``stats``.  Node attributes:
        ``label``, ``name``, ``kind``, ``active``, ``u``, ``w``, ``v``, ``z``,
        ``r``, ``on_boundary``, ``mode``, ``reason``, ``residual``.  Edge
        attributes: ``label``, ``name``, ``kind``, ``status``, ``reason``,
        ``active``, ``constants``, ``on_boundary``, ``boundary_consistent``,
        ``mode``, ``start``, ``end``, ``index`` and the polylines ``u``, ``w``,
        ``v``, ``r``, ``normals``, ``multipliers`` (lists of rows, start to end).

    Raises
    ------
    ValueError
        On duplicate point/curve indices, or a curve end or boundary piece
        that is not a valid position.

    Examples
    --------
    >>> from graphs.demo import square_map
    >>> G = build_graph(square_map())
    >>> G.number_of_nodes(), G.number_of_edges(), round(G.graph["area"], 12)
    (6, 5, 1.0)
    >>> G.nodes[1]["name"], G.nodes[1]["label"], G.edges[1, 0, 3]["name"], G.edges[1, 0, 3]["label"]
    ('B', '(1 0 1)', 'AB', '[1 - 1]')
    >>> G.nodes[4]["name"], G.nodes[4]["label"], G.edges[4, 5, 4]["name"], G.edges[4, 5, 4]["label"]
    ('a', '(0.25 0 1)', 'ab', '[0.25 - -]')
    """
    keys = [int(p.index) for p in wmap.points]
    if len(set(keys)) != len(keys):
        raise ValueError("duplicate MapPoint.index values")
    if len({c.index for c in wmap.curves}) != len(wmap.curves):
        raise ValueError("duplicate MapCurve.index values")
    for c in wmap.curves:
        for which, pos in (("start", c.start), ("end", c.end)):
            if pos is not None and not 0 <= pos < len(keys):
                raise ValueError(f"curve {c.index}: {which} {pos} is not a point position")
    for piece in wmap.boundary:
        if not 0 <= piece.curve < len(wmap.curves):
            raise ValueError(f"boundary piece {piece.curve} is not a curve position")
    G = nx.MultiGraph()
    G.graph.update(_graph_attrs(wmap))
    names = point_names(wmap, clockwise_names)
    for pos in naming_order(wmap, clockwise_names):
        G.add_node(keys[pos], **_point_attrs(wmap.points[pos], names[pos], wmap))
    next_key = max(keys, default=-1) + 1
    backwards = reverses_cycle(wmap, clockwise_names)
    flips = {p.curve: p.reversed != backwards for p in wmap.boundary}
    for pos_c, c in enumerate(wmap.curves):
        ends = []
        for which, pos, row in (("start", c.start, 0), ("end", c.end, -1)):
            if pos is None:
                logger.warning("curve %d has no %s point (%s): adding an end node", c.index, which, c.reason)
                G.add_node(next_key, **_end_attrs(c, row, which))
                ends.append(next_key)
                next_key += 1
            else:
                ends.append(keys[pos])
        attrs = _curve_attrs(c, ends[0], ends[1], G, wmap, flips.get(pos_c, False))
        G.add_edge(ends[0], ends[1], key=int(c.index), **attrs)
    return G


def boundary_cycle(G: nx.MultiGraph) -> list[tuple[int, int, int]]:
    """The boundary as ``(u, v, key)`` triples, each oriented in the walking direction.

    Examples
    --------
    >>> from graphs.demo import square_map
    >>> boundary_cycle(build_graph(square_map()))
    [(0, 3, 0), (3, 2, 1), (2, 1, 2), (1, 0, 3)]
    """
    ends = {key: (d["start"], d["end"]) for _, _, key, d in G.edges(keys=True, data=True)}
    out = []
    for key, rev, *_ in G.graph.get("boundary", []):
        if key not in ends:
            raise KeyError(f"boundary curve {key} is not an edge of the graph")
        a, b = ends[key]
        out.append((b, a, key) if rev else (a, b, key))
    return out


def points_table(G: nx.MultiGraph) -> list[dict[str, Any]]:
    """One plain row per named node, in node (naming) order, for printing.

    Rows hold ``key``, ``name``, ``label``, ``kind``, ``u``, ``w``, ``v`` and
    ``on_boundary``; end nodes (kind ``"end"``) are left out.

    Examples
    --------
    >>> from graphs.demo import square_map
    >>> rows = points_table(build_graph(square_map()))
    >>> [(r["name"], r["label"], r["u"]) for r in rows[:2]]
    [('A', '(1 1 1)', [1.0, 1.0]), ('B', '(1 0 1)', [1.0, 0.0])]
    """
    cols = ("name", "label", "kind", "u", "w", "v", "on_boundary")
    return [
        {"key": n, **{c: d[c] for c in cols}} for n, d in G.nodes(data=True) if d["kind"] != END_KIND
    ]
