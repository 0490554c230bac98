"""A 3-D workspace (:class:`tracer.maps.spatial.SpatialMap`) as a labeled ``networkx.MultiGraph``.

Nodes are the bifurcation points (key: position in ``smap.points``), edges the
bifurcation lines (key: position in ``smap.lines``); the boundary surfaces,
the z range, the volume and the horizontal slice contours are graph
attributes.  Everything is plain data, so :func:`graphs.write_json` /
:func:`graphs.write_graphml` export it and read it back unchanged.

Naming (thesis section 4.2.1, Fig. 4.1 and 4.2 (a))
---------------------------------------------------
The thesis reads the vertical section through the +x axis from the top down
-- ``A (1 1 1 1 1 1)``, ``B (0 1 - - 1 0)``, ``C (0 0 0 0 0 0)`` -- and then
goes round the z axis: ``D (- - 0 1 1 0)`` at 60°, ``E`` at 120°, ... ``H``
at 300°.  The rule used here:

1. ``A``: the *top* -- the point all of whose limits at a bound are at their
   maximum (most such limits first, then the highest); the highest point if
   no point qualifies.
2. ``B``: the first of the other ("side") points met going counter-clockwise
   (seen from +z) round the z axis from the +x axis, ``theta = atan2(y, x)``
   taken in ``[0°, 360°)`` (ties: higher z first).
3. ``C``: the *bottom* -- all limits at a bound at their minimum (most such
   limits first, then the lowest); the lowest remaining point otherwise.
4. ``D, E, ...``: the remaining side points, counter-clockwise after ``B``.

A line is named by its end letters, top or bottom first (``AB``, ``CB``),
else in the counter-clockwise direction (``BD``, ``HB``); a surface by the
letters of its points, top or bottom first, then counter-clockwise
(``ABD``, ``AHB``).  ``name_suffix`` is appended to each letter (``"'"``
gives the thesis's ``A'``, ``B'`` of Fig. 4.3).

Kinds: a line whose two limits are both at their maximum is ``"upper"``
(convex), both at the minimum ``"lower"`` (concave), mixed ``"level"`` (the
"horizontally orientated" lines of the thesis); a surface is ``"upper"`` at
a maximum, ``"lower"`` at a minimum.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import networkx as nx
import numpy as np

from tracer import ActiveSet

if TYPE_CHECKING:  # graphs reads the map's plain fields only
    from tracer import SpatialMap

from graphs._plain import plain
from graphs._plain import rows as _rows
from graphs._plain import vec as _vec
from graphs.labels import curve_label, point_label
from graphs.naming import letters

__all__ = ["LINE_KINDS", "build_spatial_graph", "edge_order", "line_kind", "spatial_names", "spatial_summary"]

#: Line kinds, in the order the thesis lists them.
LINE_KINDS = ("upper", "lower", "level")
_AZ_TOL = 1e-9  # radians: azimuths this close to 360° count as 0°
_AXIS_TOL = 1e-9  # points this close to the z axis have no azimuth (0°)


def line_kind(active: ActiveSet) -> str:
    """``"upper"`` when every active limit is at its maximum, ``"lower"`` at its minimum, else ``"level"``.

    Examples
    --------
    >>> line_kind(ActiveSet.of({1: 1, 4: 1})), line_kind(ActiveSet.of({0: 0, 5: 0})), line_kind(ActiveSet.of({4: 1, 5: 0}))
    ('upper', 'lower', 'level')
    """
    sides = set(active.sides)
    return "upper" if sides == {1} else "lower" if sides == {0} else "level"


def _azimuth(r: Any) -> float:
    """``atan2(y, x)`` in ``[0, 2 pi)``; 0 on the z axis."""
    x, y = float(r[0]), float(r[1])
    if math.hypot(x, y) <= _AXIS_TOL * max(1.0, abs(float(r[2]))):
        return 0.0
    a = math.atan2(y, x) % (2.0 * math.pi)
    return 0.0 if a > 2.0 * math.pi - _AZ_TOL or a < _AZ_TOL else a


def _ccw(a: float, b: float) -> bool:
    """Whether going from azimuth ``a`` to ``b`` counter-clockwise is the short way round."""
    return (b - a) % (2.0 * math.pi) <= math.pi


def spatial_names(smap: SpatialMap) -> tuple[list[int], dict[int, str], int | None, int | None]:
    """Naming order of ``smap.points``, their letters, and the positions of the top and bottom.

    Returns
    -------
    order : list of int
        Positions in ``smap.points``: top, first side point, bottom, other side points.
    names : dict of int to str
        Position -> letter (``A, B, C, ...``; see the module notes).
    top, bottom : int or None
        Positions of ``A`` and ``C`` (``None`` for too few points).
    """
    pts = smap.points
    n = len(pts)
    z = [float(p.r[2]) for p in pts]
    left = set(range(n))

    def pick(side: int, sign: float) -> int | None:
        if not left:
            return None
        pure = [i for i in left if len(pts[i].active) and set(pts[i].active.sides) == {side}]
        pool = pure or list(left)
        return max(pool, key=lambda i: (len(pts[i].active) if pure else 0, sign * z[i], -i))

    top = pick(1, 1.0)
    if top is not None:
        left.discard(top)
    bottom = pick(0, -1.0)
    if bottom is not None:
        left.discard(bottom)
    sides = sorted(left, key=lambda i: (_azimuth(pts[i].r), -z[i], i))
    order: list[int] = [i for i in (top,) if i is not None]
    order += sides[:1]
    order += [i for i in (bottom,) if i is not None]
    order += sides[1:]
    gen = letters()
    names = {pos: next(gen) for pos in order}
    return order, names, top, bottom


def _ccw_sorted(positions: list[int], az: dict[int, float]) -> list[int]:
    """Side points counter-clockwise, starting after the widest gap between them."""
    ps = sorted(positions, key=lambda i: (az[i], i))
    if len(ps) < 2:
        return ps
    gaps = [((az[ps[(k + 1) % len(ps)]] - az[ps[k]]) % (2.0 * math.pi), k) for k in range(len(ps))]
    _, k = max(gaps)
    start = (k + 1) % len(ps)
    return ps[start:] + ps[:start]


def _orientation(task: dict[str, Any]) -> dict[str, float]:
    fixed = task.get("fixed") or {}
    return {str(k): float(math.degrees(float(v))) + 0.0 for k, v in fixed.items()}


def _contours(smap: SpatialMap) -> list[dict[str, Any]]:
    out = []
    for z, pieces in smap.contours:
        out.append({
            "z": float(z),
            "pieces": [
                {
                    "active": act.key(),
                    "leg": int(act.indices[0]) if len(act) == 1 else None,
                    "side": int(act.sides[0]) if len(act) == 1 else None,
                    "xy": _rows(xy),
                }
                for act, xy in pieces
            ],
        })
    return out


def build_spatial_graph(smap: SpatialMap, *, contours: bool = True, name_suffix: str = "") -> nx.MultiGraph:
    """Turn a mapped 3-D workspace into a labeled multigraph.

    Parameters
    ----------
    smap : SpatialMap
        From :func:`tracer.maps.spatial.map_spatial`.
    contours : bool, optional
        Keep the horizontal slice contours (``smap.contours``) as the graph
        attribute ``contours`` (used by :func:`graphs.plot3d.plot_spatial`
        to draw the surfaces).
    name_suffix : str, optional
        Appended to every letter, e.g. ``"'"`` for ``A'``, ``B'``, ...

    Returns
    -------
    networkx.MultiGraph
        Nodes inserted in naming order, edges upper, lower, level (each by
        name).  Graph attributes: ``mechanism``, ``mechanism_info``,
        ``workspace`` (``"fixed-orientation"``), ``task``, ``orientation``
        (``{"alpha": deg, ...}``), ``input_names``, ``output_names``
        (``["x", "y", "z"]``), ``label_indices``, ``limits``
        (``{"min", "max"}``), ``radiating_point``, ``mode``, ``label_suffix``,
        ``z_min``, ``z_max``, ``volume`` (``None`` when not computed), ``slices``
        (``[z, area]`` rows), ``surfaces``, ``contours``, ``stats``.
        ``surfaces`` is a list of ``{"name", "label", "active", "leg" (0-based input
        index), "input" (its name), "side" (0 min, 1 max), "kind"
        ("upper"/"lower"), "lines" (edge keys), "points" (node keys)}``;
        ``contours`` a list of ``{"z", "pieces": [{"active", "leg", "side",
        "xy"}]}``.  Node attributes: ``label`` (``"(0 1 - - 1 0) [0°, 0°,
        0°]"``), ``name``, ``kind``, ``active``, ``u``, ``w``, ``v``, ``z``,
        ``r``, ``rho``, ``theta_deg`` (azimuth in ``[0, 360)``),
        ``on_boundary``, ``mode``, ``reason``, ``residual``.  Edge
        attributes: ``label`` (``"[0 - - - - 0] [0°, 0°, 0°]"``), ``name``,
        ``kind`` (``"upper"``/``"lower"``/``"level"``), ``curve_kind``,
        ``status``, ``reason``, ``active``, ``on_boundary``, ``mode``,
        ``start``, ``end``, ``index`` and the polylines ``u``, ``v``, ``w``,
        ``r``, ``normals``, ``multipliers`` (start to end).
    """
    li = list(smap.label_indices)
    n_in = len(li)
    suffix = str(smap.label_suffix)
    lo, hi = np.asarray(smap.lo, float)[li], np.asarray(smap.hi, float)[li]
    order, letter, top, bottom = spatial_names(smap)
    names = {pos: letter[pos] + name_suffix for pos in order}
    rank = {pos: k for k, pos in enumerate(order)}
    az = {pos: _azimuth(p.r) for pos, p in enumerate(smap.points)}
    poles = {x for x in (top, bottom) if x is not None}

    task = plain(dict(smap.task))
    mech = plain(dict(smap.mechanism))
    G = nx.MultiGraph()
    G.graph.update({
        "mechanism": str(mech.get("name", "")),
        "mechanism_info": mech,
        "workspace": str(smap.workspace),
        "task": task,
        "orientation": _orientation(task),
        "input_names": [str(x) for x in smap.input_names],
        "output_names": [str(x) for x in (mech.get("outputs") or ["x", "y", "z"])],
        "label_indices": [int(i) for i in li],
        "limits": {"min": _vec(lo), "max": _vec(hi)},
        "radiating_point": _vec(smap.radiating_point),
        "mode": str(smap.mode),
        "label_suffix": suffix,
        "z_min": float(smap.z_min),
        "z_max": float(smap.z_max),
        "volume": float(smap.volume) if math.isfinite(smap.volume) else None,
        "slices": [[float(z), float(a)] for z, a in smap.slices],
    })

    for pos in order:
        p = smap.points[pos]
        r = np.asarray(p.r, float)
        G.add_node(pos, **{
            "label": point_label(p.active, li, n_in, None, suffix=suffix),
            "name": names[pos],
            "kind": str(p.kind.value),
            "active": p.active.key(),
            "u": _vec(p.u), "w": _vec(p.w), "v": _vec(p.v), "z": _vec(p.z), "r": _vec(r),
            "rho": float(math.hypot(r[0], r[1])),
            "theta_deg": float(math.degrees(az[pos])),
            "on_boundary": bool(p.on_boundary),
            "mode": str(p.mode),
            "reason": str(p.reason),
            "residual": float(p.residual),
        })

    def ordered(ends: list[int]) -> list[int]:
        """End points in naming direction: top/bottom first, else counter-clockwise."""
        ends = sorted(set(ends), key=lambda i: rank[i])
        pole = [i for i in ends if i in poles]
        side = [i for i in ends if i not in poles]
        return pole + _ccw_sorted(side, az)

    edges = []
    for pos, c in enumerate(smap.lines):
        if c.start is None or c.end is None:
            raise ValueError(f"line {pos} ({c.active.key()}) has a missing end point: {c.reason}")
        kind = line_kind(c.active)
        a, b = c.start, c.end
        if a == b:
            name = names[a] * 2
        else:
            first, second = ordered([a, b])
            name = names[first] + names[second]
        attrs = {
            "label": curve_label(c.active, li, n_in, None, suffix=suffix),
            "name": name,
            "kind": kind,
            "curve_kind": str(c.kind.value),
            "status": str(c.status.value),
            "reason": str(c.reason),
            "active": c.active.key(),
            "on_boundary": bool(c.on_boundary),
            "mode": str(c.mode),
            "start": int(a), "end": int(b), "index": int(pos),
            "u": _rows(c.u), "w": _rows(c.w), "v": _rows(c.v), "r": _rows(c.r),
            "normals": _rows(c.normals), "multipliers": _rows(c.multipliers),
        }
        sort_key = (LINE_KINDS.index(kind), [rank[i] for i in ordered([a, b])], pos)
        edges.append((sort_key, a, b, pos, attrs))
    for _, a, b, key, attrs in sorted(edges, key=lambda e: e[0]):
        G.add_edge(a, b, key=key, **attrs)

    surfaces = []
    for s in smap.surfaces:
        leg, side = int(s.active.indices[0]), int(s.active.sides[0])
        pts = ordered(list(s.points))
        surfaces.append({
            "name": "".join(names[i] for i in pts),
            "label": curve_label(s.active, li, n_in, None, suffix=suffix),
            "active": s.active.key(),
            "leg": li.index(leg) if leg in li else leg,
            "input": str(smap.input_names[li.index(leg)]) if leg in li else "",
            "side": side,
            "kind": "upper" if side == 1 else "lower",
            "lines": [k for k in edge_order(G) if k in {int(x) for x in s.lines}],
            "points": [int(i) for i in pts],
            "_sort": (0 if side == 1 else 1, [rank[i] for i in pts]),
        })
    surfaces.sort(key=lambda d: d.pop("_sort"))
    G.graph["surfaces"] = surfaces
    G.graph["contours"] = _contours(smap) if contours else []
    G.graph["stats"] = plain(dict(smap.stats))
    # the self-check (issue 12): what was checked, and "" or why the volume is not verified
    G.graph["status"] = str(getattr(smap, "status", ""))
    G.graph["check"] = plain(dict(smap.stats.get("check", {})))
    G.graph["notes"] = [str(n) for n in getattr(smap, "notes", [])]
    return G


def edge_order(G: nx.MultiGraph) -> list[int]:
    """Edge keys in the thesis's order: upper, lower, level lines, each by the ranks of their name letters."""
    rank = {str(d.get("name", "")): k for k, (_, d) in enumerate(G.nodes(data=True))}
    rows = []
    for u, v, key, d in G.edges(keys=True, data=True):
        name = str(d.get("name", ""))
        letters_ = [x for x in rank if x and name.startswith(x)]
        first = max(letters_, key=len) if letters_ else ""
        second = name[len(first):]
        kind = d.get("kind", "level")
        rows.append(((LINE_KINDS.index(kind) if kind in LINE_KINDS else len(LINE_KINDS),
                      rank.get(first, len(rank)), rank.get(second, len(rank)), int(key)), int(key)))
    return [key for _, key in sorted(rows)]


def _fmt(values: list[float], digits: int = 6) -> str:
    return "(" + ", ".join(f"{v:.{digits}f}" for v in values) + ")"


def spatial_summary(G: nx.MultiGraph, elapsed: float | None = None) -> str:
    """Points, lines, surfaces, z range and volume of a 3-D workspace graph as a text table.

    The format follows :func:`graphs.summary`: a header line, then one row
    per point (``name label kind r``), per line (``name label kind points
    status``) and per surface (``name label kind lines``).
    """
    g: dict[str, Any] = G.graph
    surfaces = g.get("surfaces", [])
    vol = g.get("volume")
    vol_text = f"volume {vol:.6f}" if isinstance(vol, (int, float)) else "volume not computed"
    out = [
        f"{g.get('mechanism', '?')} workspace ({g.get('workspace', '?')}){g.get('label_suffix', '')}: "
        f"{vol_text}, z {g.get('z_min', float('nan')):.6f} .. {g.get('z_max', float('nan')):.6f}, "
        f"{G.number_of_nodes()} points, {G.number_of_edges()} lines, {len(surfaces)} surfaces"
    ]
    if g.get("status"):
        out.append(f"  {g['status']}")
    out.append("points:")
    for _, d in G.nodes(data=True):
        out.append(f"  {d.get('name', ''):>3} {d['label']:<30} {d['kind']:<12} r = {_fmt(d['r'])}")
    counts = {k: 0 for k in LINE_KINDS}
    for _, _, d in G.edges(data=True):
        counts[d.get("kind", "level")] = counts.get(d.get("kind", "level"), 0) + 1
    out.append("lines: " + ", ".join(f"{counts[k]} {k}" for k in LINE_KINDS))
    by_key = {k: d for _, _, k, d in G.edges(keys=True, data=True)}
    for key in edge_order(G):
        d = by_key[key]
        out.append(
            f"  {d.get('name', ''):>5} {d['label']:<30} {d.get('kind', ''):<6} {len(d.get('r', [])):>5} pts  "
            f"{d.get('status', '')}"
        )
    edge_names = {k: d.get("name", str(k)) for _, _, k, d in G.edges(keys=True, data=True)}
    out.append("surfaces:")
    for s in surfaces:
        lines = " ".join(edge_names.get(k, str(k)) for k in s.get("lines", []))
        out.append(f"  {s.get('name', ''):>5} {s['label']:<30} {s.get('kind', ''):<6} lines {lines}")
    stats = g.get("stats") or {}
    if g.get("slices"):
        out.append(f"volume from {len(g['slices'])} horizontal slices")
    if elapsed is not None:
        out.append(f"mapped in {elapsed:.3f} s")
    elif "seconds" in stats:
        out.append(f"mapped in {float(stats['seconds']):.3f} s")
    return "\n".join(out)
