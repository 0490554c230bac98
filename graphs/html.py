"""Interactive, self-contained HTML views of workspace graphs (plotly; plotly.js is embedded, no network needed).

* 2-D maps (:func:`figure_planar`): the filled region (outer boundary and
  holes, even-odd filled), curves by kind -- ``boundary``, ``interior``,
  ``fold`` (an edge whose image turns back) and ``singular`` (a curve whose
  tracing ended at a degenerate point or a step-size failure) -- and the
  points by kind.
* 3-D maps (:func:`figure_spatial`): every boundary surface as a mesh
  coloured by which input (leg) is at which limit, the bifurcation lines by
  kind and the points.
* Dextrous sets (:func:`figure_dextrous`): the set filled, its boundary
  pieces by source (a fixed orientation at an end of the range, or an
  envelope), the fixed-orientation sets' boundaries and the corners.
* Fans of planes (:func:`figure_fan`): each mapped plane's boundary in 3-D.

Hovering over any point of a curve, line, surface or point shows its name
and label, its coordinates, the orientation (the intermediates; angles in
degrees) and the leg lengths (the inputs) there.  :func:`save_html` writes
any of them (chosen from the graph) to one file.

Examples
--------
>>> import tempfile, pathlib
>>> from graphs import build_graph, square_map
>>> path = pathlib.Path(tempfile.mkdtemp()) / "square.html"
>>> _ = save_html(build_graph(square_map()), path)
>>> text = path.read_text(encoding="utf-8")
>>> "plotly" in text and "A (1 1 1)" in text and "<script src=\\"http" not in text
True
"""

from __future__ import annotations

import html as _html
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np

__all__ = ["CURVE_KINDS", "curve_class", "figure_planar", "figure_spatial", "figure_dextrous", "figure_fan",
           "save_html", "save_fan_html", "hover_text"]

#: Curve kinds of a 2-D map, drawn as separate legend groups.
CURVE_KINDS = ("boundary", "interior", "fold", "singular")
_KIND_STYLE = {
    "boundary": dict(color="#1a1a1a", width=3.5, dash="solid"),
    "interior": dict(color="#1f77b4", width=1.8, dash="dash"),
    "fold": dict(color="#d62728", width=2.2, dash="dot"),
    "singular": dict(color="#9467bd", width=2.2, dash="dashdot"),
}
_POINT_STYLE = {
    "bifurcation": dict(symbol="circle", color="black", size=9),
    "transition": dict(symbol="circle-open", color="black", size=10),
    "degenerate": dict(symbol="square-open", color="#d62728", size=10),
    "end": dict(symbol="square-open", color="#d62728", size=10),
}
_LINE_COLORS = {"upper": "#b2182b", "lower": "#2166ac", "level": "#1a1a1a"}
_LEG_COLORS = ["#e41a1c", "#377eb8", "#4daf4a", "#984ea3", "#ff7f00", "#a65628", "#f781bf", "#999999"]
_ANGLES = {"phi", "alpha", "beta", "gamma", "theta", "psi"}
_MAX_HOVER_POINTS = 400  # per curve; longer polylines are thinned for the hover (the drawn line is kept whole)


def _go() -> Any:
    import plotly.graph_objects as go

    return go


def curve_class(d: dict[str, Any]) -> str:
    """The kind a 2-D curve is drawn as: ``"boundary"``, ``"fold"``, ``"singular"`` or ``"interior"``.

    Examples
    --------
    >>> curve_class({"on_boundary": True, "kind": "fold"}), curve_class({"kind": "fold"}), curve_class({"status": "degenerate"})
    ('boundary', 'fold', 'singular')
    """
    if d.get("on_boundary"):
        return "boundary"
    if d.get("kind") == "fold":
        return "fold"
    if d.get("status") in ("degenerate", "step_size_too_small"):
        return "singular"
    return "interior"


def _names(G: nx.MultiGraph) -> tuple[list[str], list[str], list[str]]:
    info = G.graph.get("mechanism_info") or {}
    outputs = [str(x) for x in (G.graph.get("output_names") or info.get("outputs") or ["x", "y", "z"])]
    inputs = [str(x) for x in (G.graph.get("input_names") or info.get("inputs") or [])]
    inter = [str(x) for x in (info.get("intermediates") or [])]
    return outputs, inputs, inter


def _fmt_values(names: Sequence[str], values: Sequence[float], angles: bool) -> str:
    out = []
    for k, v in enumerate(values):
        name = names[k] if k < len(names) else f"w{k + 1}"
        v = float(v)
        if angles and (name in _ANGLES or name.startswith("theta")):
            out.append(f"{name} = {round(math.degrees(v), 3) + 0.0:.3f}°")
        else:
            out.append(f"{name} = {v:.5g}")
    return ", ".join(out)


def hover_text(G: nx.MultiGraph, title: str, r: Sequence[float], w: Sequence[float] | None = None,
               v: Sequence[float] | None = None) -> str:
    """One hover box: ``title``, coordinates, orientation and leg lengths (HTML lines).

    Examples
    --------
    >>> G = nx.MultiGraph(output_names=["x", "y"], input_names=["l1", "l2"], mechanism_info={"intermediates": ["phi"]})
    >>> hover_text(G, "A (1 1)", [1.0, 2.0], [0.0], [1.5, 2.0])
    '<b>A (1 1)</b><br>x = 1, y = 2<br>orientation: phi = 0.000°<br>leg lengths: l1 = 1.5, l2 = 2'
    """
    outputs, inputs, inter = _names(G)
    lines = [f"<b>{_html.escape(title)}</b>", _fmt_values(outputs, list(r)[: max(2, min(3, len(r)))], False)]
    if w is not None and len(w):
        lines.append("orientation: " + _fmt_values(inter, w, True))
    if v is not None and len(v):
        lines.append("leg lengths: " + _fmt_values(inputs, v, False))
    return "<br>".join(lines)


def _title(d: dict[str, Any], G: nx.MultiGraph) -> str:
    from graphs._figure import short_label

    return " ".join(x for x in (str(d.get("name", "")), short_label(str(d.get("label", "")), G)) if x)


def _rows(d: dict[str, Any], key: str, n: int) -> list[list[float]] | None:
    a = d.get(key)
    if a is None:
        return None
    a = np.asarray(a, dtype=float)
    if a.ndim != 2 or a.shape[0] != n:
        return None
    return a.tolist()


def _curve_hover(G: nx.MultiGraph, d: dict[str, Any], r: np.ndarray, title: str) -> list[str]:
    n = len(r)
    ws, vs = _rows(d, "w", n), _rows(d, "v", n)
    return [hover_text(G, title, r[i], ws[i] if ws else None, vs[i] if vs else None) for i in range(n)]


def _thin(r: np.ndarray, hover: list[str]) -> tuple[np.ndarray, list[str]]:
    """Keep at most ``_MAX_HOVER_POINTS`` vertices (and both ends)."""
    if len(r) <= _MAX_HOVER_POINTS:
        return r, hover
    idx = np.unique(np.linspace(0, len(r) - 1, _MAX_HOVER_POINTS).round().astype(int))
    return r[idx], [hover[i] for i in idx]


def _cycles(G: nx.MultiGraph) -> list[np.ndarray]:
    """The boundary as closed rings: the walked pieces split where one does not start at the last one's end."""
    from graphs.build import boundary_cycle

    if not G.graph.get("boundary") or G.graph.get("boundary_status"):
        return []
    rings: list[list[np.ndarray]] = []
    span = 1.0
    for (u, v, key), piece in zip(boundary_cycle(G), G.graph["boundary"]):
        r = np.asarray(G.edges[u, v, key]["r"], dtype=float)[:, :2]
        if not len(r):
            continue
        span = max(span, float(np.ptp(r, axis=0).max()))
        rev = bool(piece[1])
        first, last = (piece[2], piece[3]) if len(piece) >= 4 else ((len(r) - 1, 0) if rev else (0, len(r) - 1))
        part = r[first: last + 1] if first <= last else r[last: first + 1][::-1]
        if rings and float(np.linalg.norm(rings[-1][-1][-1] - part[0])) <= 1e-6 * span:
            rings[-1].append(part)
        else:
            rings.append([part])
    return [np.vstack(parts) for parts in rings if sum(len(p) for p in parts) >= 3]


def _region_path(rings: Sequence[np.ndarray]) -> str:
    return " ".join("M " + " L ".join(f"{x:.9g},{y:.9g}" for x, y in ring[:, :2]) + " Z" for ring in rings)


def _add_region(fig: Any, rings: Sequence[np.ndarray], name: str, color: str = "rgba(120,120,120,0.25)") -> None:
    """Fill ``rings`` even-odd (holes stay empty) and add a legend entry for it."""
    if not rings:
        return
    go = _go()
    fig.add_shape(type="path", path=_region_path(rings), fillcolor=color, line=dict(width=0), layer="below",
                  fillrule="evenodd")
    fig.add_trace(go.Scatter(x=[None], y=[None], mode="markers", marker=dict(symbol="square", size=12, color=color),
                             name=name, hoverinfo="skip"))


def _add_points_2d(fig: Any, G: nx.MultiGraph) -> None:
    go = _go()
    groups: dict[str, list[tuple[np.ndarray, str, str]]] = {}
    for _, d in G.nodes(data=True):
        r = np.asarray(d.get("r", []), float)
        if r.size < 2:
            continue
        title = _title(d, G) or str(d.get("kind", "point"))
        groups.setdefault(str(d.get("kind", "end")), []).append(
            (r[:2], title, hover_text(G, title, r, d.get("w"), d.get("v"))))
    for kind, rows in groups.items():
        st = _POINT_STYLE.get(kind, _POINT_STYLE["end"])
        xy = np.array([p for p, _, _ in rows])
        fig.add_trace(go.Scatter(
            x=xy[:, 0], y=xy[:, 1], mode="markers+text", name=f"{kind} points",
            marker=dict(symbol=st["symbol"], size=st["size"], color=st["color"], line=dict(width=1.5, color=st["color"])),
            text=[t.split(" ")[0] for _, t, _ in rows], textposition="top right", textfont=dict(size=11),
            hovertext=[h for _, _, h in rows], hoverinfo="text", meta={"kind": "points", "point_kind": kind},
        ))


def _layout_2d(fig: Any, G: nx.MultiGraph, title: str) -> None:
    outputs, _, _ = _names(G)
    fig.update_layout(
        title=dict(text=_html.escape(title)), template="plotly_white", hovermode="closest",
        xaxis=dict(title=outputs[0] if outputs else "x", zeroline=False),
        yaxis=dict(title=outputs[1] if len(outputs) > 1 else "y", scaleanchor="x", scaleratio=1, zeroline=False),
        legend=dict(itemsizing="constant"), margin=dict(l=60, r=20, t=60, b=50),
    )


def _default_title(G: nx.MultiGraph) -> str:
    area = G.graph.get("area")
    area_text = f", area = {float(area):.6g}" if isinstance(area, (int, float)) else ""
    return f"{G.graph.get('mechanism', '')}: {G.graph.get('workspace', '')}{G.graph.get('label_suffix', '')}{area_text}"


def figure_planar(G: nx.MultiGraph, title: str | None = None) -> Any:
    """A 2-D map: filled region with holes, curves by kind (:data:`CURVE_KINDS`), points, hover on every vertex.

    Examples
    --------
    >>> from graphs import build_graph, square_map
    >>> fig = figure_planar(build_graph(square_map()))
    >>> sorted({t.legendgroup for t in fig.data if t.legendgroup})
    ['boundary', 'fold']
    """
    go = _go()
    fig = go.Figure()
    _add_region(fig, _cycles(G), "region")
    shown: set[str] = set()
    for _, _, key, d in sorted(G.edges(keys=True, data=True), key=lambda e: (CURVE_KINDS.index(curve_class(e[3])), e[2])):
        r = np.asarray(d.get("r", []), float)
        if r.ndim != 2 or len(r) < 2:
            continue
        kind = curve_class(d)
        title_ = _title(d, G) or f"curve {key}"
        pts, hover = _thin(r, _curve_hover(G, d, r, f"{title_} ({kind})"))
        st = _KIND_STYLE[kind]
        fig.add_trace(go.Scatter(
            x=pts[:, 0], y=pts[:, 1], mode="lines", name=kind, legendgroup=kind, showlegend=kind not in shown,
            line=dict(color=st["color"], width=st["width"], dash=st["dash"]),
            hovertext=hover, hoverinfo="text", meta={"kind": kind, "curve": _title(d, G)},
        ))
        shown.add(kind)
    _add_points_2d(fig, G)
    rp = np.asarray(G.graph.get("radiating_point", []), float)
    if rp.size >= 2:
        fig.add_trace(go.Scatter(x=[rp[0]], y=[rp[1]], mode="markers", name="radiating point",
                                 marker=dict(symbol="x", size=10, color="#d62728"),
                                 hovertext=[hover_text(G, "radiating point", rp)], hoverinfo="text"))
    _layout_2d(fig, G, _default_title(G) if title is None else title)
    return fig


def figure_dextrous(G: nx.MultiGraph, fixed: Sequence[nx.MultiGraph] = (), title: str | None = None) -> Any:
    """A dextrous set: the set filled, its pieces by source, the fixed-orientation sets' boundaries, the corners.

    Examples
    --------
    >>> from graphs import build_graph, square_map
    >>> fig = figure_dextrous(build_graph(square_map(suffix=" phi = (-1°) - (1°)")), [build_graph(square_map())])
    >>> any(t.name.startswith("A[") for t in fig.data)
    True
    """
    from graphs.dextrous_plot import set_name

    go = _go()
    fig = go.Figure()
    for k, F in enumerate(fixed):
        color = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd"][k % 4]
        first = True
        for _, _, d in F.edges(data=True):
            r = np.asarray(d.get("r", []), float)
            if not d.get("on_boundary") or r.ndim != 2 or len(r) < 2:
                continue
            pts, hover = _thin(r, _curve_hover(F, d, r, f"{set_name(F)}: {_title(d, F)}"))
            fig.add_trace(go.Scatter(x=pts[:, 0], y=pts[:, 1], mode="lines", line=dict(color=color, width=2),
                                     name=f"{set_name(F)}, area {float(F.graph.get('area', 0.0)):.4g}",
                                     legendgroup=f"fixed{k}", showlegend=first, hovertext=hover, hoverinfo="text",
                                     meta={"kind": "fixed"}))
            first = False
    _add_region(fig, _cycles(G), f"{set_name(G)}, area {float(G.graph.get('area', 0.0)):.4g}")
    pieces = (G.graph.get("task") or {}).get("pieces", [])
    shown: set[str] = set()
    for _, _, key, d in sorted(G.edges(keys=True, data=True), key=lambda e: e[2]):
        r = np.asarray(d.get("r", []), float)
        if r.ndim != 2 or len(r) < 2:
            continue
        piece = pieces[key] if isinstance(key, int) and key < len(pieces) else {}
        source = str(piece.get("source", "boundary"))
        label = str(piece.get("label", "")) or _title(d, G)
        pts, hover = _thin(r, _curve_hover(G, d, r, f"piece {label} ({source})"))
        envelope = source == "envelope"
        fig.add_trace(go.Scatter(
            x=pts[:, 0], y=pts[:, 1], mode="lines", name="envelope piece" if envelope else "fixed-orientation piece",
            legendgroup=source, showlegend=source not in shown,
            line=dict(color="#d62728" if envelope else "#1a1a1a", width=3.5, dash="dash" if envelope else "solid"),
            hovertext=hover, hoverinfo="text", meta={"kind": "piece", "source": source, "label": label},
        ))
        shown.add(source)
    _add_points_2d(fig, G)
    _layout_2d(fig, G, f"Dextrous workspace {set_name(G)}" if title is None else title)
    return fig


def _surface_mesh(G: nx.MultiGraph, s: dict[str, Any]) -> tuple[np.ndarray, np.ndarray] | None:
    """Vertices and triangles of one surface, from the slice contours (as :mod:`graphs.plot3d` draws it)."""
    from graphs.plot3d import _mesh, _rim, _surface_pieces

    nodes = dict(G.nodes(data=True))
    pieces = _surface_pieces(G, list(G.graph.get("contours") or [])).get(str(s.get("active", "")), [])
    corners = [np.asarray(nodes[p]["r"], float) for p in s.get("points", []) if p in nodes]
    polys = _mesh(pieces, corners, _rim(G, s))
    if not polys:
        return None
    verts: list[np.ndarray] = []
    tris: list[tuple[int, int, int]] = []
    for poly in polys:
        base = len(verts)
        verts += list(np.asarray(poly, float)[:, :3])
        for k in range(1, len(poly) - 1):
            tris.append((base, base + k, base + k + 1))
    return np.asarray(verts), np.asarray(tris, dtype=int)


def figure_spatial(G: nx.MultiGraph, title: str | None = None) -> Any:
    """A 3-D map: surfaces as meshes coloured by leg and limit, lines by kind, points; the same hover.

    Examples
    --------
    >>> import networkx as nx
    >>> G = nx.MultiGraph(output_names=["x", "y", "z"], surfaces=[], contours=[])
    >>> G.add_node(0, name="A", label="(1 1 1 1 1 1)", kind="bifurcation", r=[0.0, 0.0, 1.0], w=[0.0, 0.0, 0.0], v=[1.0] * 6)
    >>> fig = figure_spatial(G)
    >>> fig.data[-1].hovertext[0].startswith("<b>A (1 1 1 1 1 1)</b>")
    True
    """
    from graphs._figure import short_label

    go = _go()
    fig = go.Figure()
    _, inputs, _ = _names(G)
    shown: set[str] = set()
    for s in sorted(G.graph.get("surfaces", []), key=lambda s: (int(s.get("leg", 0)), -int(s.get("side", 0)))):
        mesh = _surface_mesh(G, s)
        if mesh is None:
            continue
        verts, tris = mesh
        leg, side = int(s.get("leg", 0)), int(s.get("side", 0))
        leg_name = str(s.get("input") or (inputs[leg] if leg < len(inputs) else f"leg {leg + 1}"))
        group = f"{leg_name} at {'max' if side else 'min'}"
        color = _LEG_COLORS[leg % len(_LEG_COLORS)]
        limits = (G.graph.get("limits") or {}).get("max" if side else "min") or []
        value = f" = {float(limits[leg]):.5g}" if leg < len(limits) else ""
        orientation = G.graph.get("orientation") or {}
        text = (f"<b>surface {_html.escape(str(s.get('name', '')))} {_html.escape(short_label(str(s.get('label', '')), G))}</b>"
                f"<br>{group} ({s.get('kind', '')}): leg length {leg_name}{value}"
                + ("<br>orientation: " + ", ".join(f"{k} = {float(v):.3f}°" for k, v in orientation.items())
                   if orientation else ""))
        fig.add_trace(go.Mesh3d(
            x=verts[:, 0], y=verts[:, 1], z=verts[:, 2], i=tris[:, 0], j=tris[:, 1], k=tris[:, 2],
            color=color, opacity=0.55 if side else 0.4, flatshading=False, name=group, legendgroup=group,
            showlegend=group not in shown, hovertext=text, hoverinfo="text+x+y+z",
            meta={"kind": "surface", "leg": leg, "side": side},
        ))
        shown.add(group)
    shown_lines: set[str] = set()
    for _, _, key, d in G.edges(keys=True, data=True):
        r = np.asarray(d.get("r", []), float)
        if r.ndim != 2 or len(r) < 2 or r.shape[1] < 3:
            continue
        kind = str(d.get("kind", "level"))
        pts, hover = _thin(r, _curve_hover(G, d, r, f"line {_title(d, G)} ({kind})"))
        fig.add_trace(go.Scatter3d(
            x=pts[:, 0], y=pts[:, 1], z=pts[:, 2], mode="lines", name=f"{kind} line", legendgroup=f"line-{kind}",
            showlegend=kind not in shown_lines, line=dict(color=_LINE_COLORS.get(kind, "#555555"), width=6),
            hovertext=hover, hoverinfo="text", meta={"kind": "line"},
        ))
        shown_lines.add(kind)
    rows = [(np.asarray(d["r"], float), d) for _, d in G.nodes(data=True) if len(d.get("r", [])) >= 3]
    if rows:
        xyz = np.array([r[:3] for r, _ in rows])
        titles = [_title(d, G) or "point" for _, d in rows]
        fig.add_trace(go.Scatter3d(
            x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], mode="markers+text", name="bifurcation points",
            marker=dict(size=5, color="black"), text=[str(d.get("name", "")) for _, d in rows],
            hovertext=[hover_text(G, t, r, d.get("w"), d.get("v")) for t, (r, d) in zip(titles, rows)],
            hoverinfo="text", meta={"kind": "points"},
        ))
    g = G.graph
    vol = g.get("volume")
    default = (f"{g.get('mechanism', '')}: {g.get('workspace', '')} workspace A{str(g.get('label_suffix', '')).strip()}"
               + (f", volume = {vol:.5g}" if isinstance(vol, (int, float)) else ""))
    fig.update_layout(title=dict(text=_html.escape(default if title is None else title)), template="plotly_white",
                      scene=dict(aspectmode="data", xaxis_title="x", yaxis_title="y", zaxis_title="z"),
                      legend=dict(itemsizing="constant"), margin=dict(l=0, r=0, t=60, b=0))
    return fig


def figure_fan(res: Any, title: str | None = None) -> Any:
    """A fan of vertical planes (:class:`tracer.maps.fan.FanResult`): each mapped plane's boundary in 3-D.

    Each boundary is drawn in its plane at ``theta`` (``rho >= 0``) and
    ``theta + 180°`` (``rho < 0``); hover shows the plane, its area and the
    point's ``(x, y, z)``.
    """
    from tracer import boundary_cycles

    go = _go()
    fig = go.Figure()
    sources = list(getattr(res, "sources", []) or range(len(res.thetas)))
    for i, (theta, wmap) in enumerate(zip(res.thetas, res.maps)):
        if wmap is None or res.statuses[i] or sources[i] != i:
            continue
        area = float(res.areas[i]) if i < len(res.areas) else float("nan")
        name = f"plane theta = {math.degrees(theta):.2f}°"
        for ring in boundary_cycles(wmap):
            ring = np.asarray(ring, float)
            x, y, z = ring[:, 0] * math.cos(theta), ring[:, 0] * math.sin(theta), ring[:, 1]
            hover = [f"<b>{name}</b><br>area {area:.5g}<br>x = {a:.5g}, y = {b:.5g}, z = {c:.5g}<br>rho = {p:.5g}"
                     for a, b, c, p in zip(x, y, z, ring[:, 0])]
            fig.add_trace(go.Scatter3d(x=x, y=y, z=z, mode="lines", name=name, legendgroup=name,
                                       line=dict(width=4, color=_LEG_COLORS[i % len(_LEG_COLORS)]),
                                       hovertext=hover, hoverinfo="text", meta={"kind": "plane", "theta": float(theta)}))
    vol = getattr(res, "volume", float("nan"))
    fig.update_layout(title=dict(text=_html.escape((title or "workspace from a fan of planes") + f", volume {vol:.5g}")),
                      template="plotly_white", scene=dict(aspectmode="data"), margin=dict(l=0, r=0, t=60, b=0))
    return fig


def _write(fig: Any, path: str | os.PathLike[str]) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.write_html(str(path), include_plotlyjs=True, full_html=True, config={"displaylogo": False, "responsive": True},
                   div_id="workspace")
    return path


def save_html(G: nx.MultiGraph, path: str | os.PathLike[str], *, fixed: Sequence[nx.MultiGraph] = (),
              title: str | None = None) -> Path:
    """Write an interactive, self-contained HTML view of ``G`` (plotly.js embedded: opens offline).

    The view follows the graph: a 3-D map (graph attribute ``surfaces``, or
    3-D outputs) gives :func:`figure_spatial`; a dextrous set (``task.pieces``)
    :func:`figure_dextrous` (with the ``fixed`` sets); any other 2-D map
    :func:`figure_planar`.  The plot's element id is ``"workspace"``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from graphs import build_graph, square_map
    >>> p = save_html(build_graph(square_map()), pathlib.Path(tempfile.mkdtemp()) / "out" / "sq.html")
    >>> p.suffix, p.stat().st_size > 1_000_000
    ('.html', True)
    """
    spatial = "surfaces" in G.graph or any(len(d.get("r", [])) >= 3 for _, d in G.nodes(data=True))
    if spatial:
        fig = figure_spatial(G, title)
    elif (G.graph.get("task") or {}).get("pieces") is not None:
        fig = figure_dextrous(G, fixed, title)
    else:
        fig = figure_planar(G, title)
    return _write(fig, path)


def save_fan_html(res: Any, path: str | os.PathLike[str], title: str | None = None) -> Path:
    """Write :func:`figure_fan` as a self-contained HTML file."""
    return _write(figure_fan(res, title), path)
