"""Plot a workspace graph in the manner of thesis Fig. 2.9 and 2.11.

Boundary curves are thick dark lines, interior curves thinner dashed
coloured lines; bifurcation points are dots labeled ``"A (1 1 1)"``,
transition points hollow circles, degenerate and end points hollow squares,
the radiating point a cross.  Figures are built on
:class:`matplotlib.figure.Figure` with an Agg canvas: no display and no
``pyplot`` are ever needed.

Each plotted curve is one ``Line2D``; each non-empty group of points
(bifurcation, transition, other) is one more, and so is the radiating point.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import networkx as nx
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import PathPatch

from graphs._figure import BOUNDARY_COLOR, edge_points, new_axes, node_xy, output_names, short_label
from graphs.layout import LabelRequest, check_label_mode, place_labels
from graphs.overlay import plot_workspaces
from graphs.regions import region_path

__all__ = ["plot_workspace", "save_plot"]

_POINT_STYLES: dict[str, dict[str, Any]] = {
    "bifurcation": dict(marker="o", ms=5.5, color="k", mfc="k", label="bifurcation point"),
    "transition": dict(marker="o", ms=6.5, color="k", mfc="white", label="transition point"),
    "other": dict(marker="s", ms=6.0, color="tab:red", mfc="none", label="degenerate / end"),
}


#: Fill colour of the region (outer cycles minus holes).
REGION_COLOR = "#9ecae1"

#: Colour of singularity curves (kind ``singular``), drawn dash-dotted.
SINGULAR_COLOR = "#c2188b"


def _group(kind: str) -> str:
    return kind if kind in ("bifurcation", "transition") else "other"


def _centre(G: nx.MultiGraph) -> np.ndarray:
    rp = np.asarray(G.graph.get("radiating_point", []), dtype=float)
    if rp.size >= 2:
        return rp[:2]
    xy = [p for _, d in G.nodes(data=True) if (p := node_xy(d)) is not None]
    return np.mean(xy, axis=0) if xy else np.zeros(2)


def _offset(direction: np.ndarray, dist: float) -> tuple[tuple[float, float], str, str]:
    """Offset in points along ``direction`` and the matching text alignment."""
    norm = float(np.hypot(*direction))
    d = direction / norm if norm > 1e-12 else np.array([0.0, 1.0])
    ha = "left" if d[0] > 0.3 else "right" if d[0] < -0.3 else "center"
    va = "bottom" if d[1] > 0.3 else "top" if d[1] < -0.3 else "center"
    return (float(d[0] * dist), float(d[1] * dist)), ha, va


def _text(d: dict[str, Any], G: nx.MultiGraph) -> str:
    return " ".join(x for x in (d.get("name", ""), short_label(str(d.get("label", "")), G)) if x)


def _draw_curves(G: nx.MultiGraph, ax: Axes, mode: str, fontsize: float,
                 requests: list[tuple[int, LabelRequest]], curves: list[tuple[int, np.ndarray, float]]) -> None:
    interior_colors = [f"C{i}" for i in range(10)]
    n_interior = 0
    for u, v, key, d in sorted(G.edges(keys=True, data=True), key=lambda e: e[2]):
        r = edge_points(d)
        if not len(r):
            continue
        spans = [(min(b[2], b[3]), max(b[2], b[3])) for b in G.graph.get("boundary", []) if b[0] == key and len(b) >= 4]
        whole = d.get("on_boundary") and (not spans or any(lo <= 0 and hi >= len(r) - 1 for lo, hi in spans))
        if d.get("kind") == "singular":  # a singularity curve (an assembly mode's border)
            color, style = SINGULAR_COLOR, dict(lw=2.4 if whole else 1.6, ls="-.", zorder=4)
        elif whole:
            color, style = BOUNDARY_COLOR, dict(lw=2.4, ls="-", zorder=3)
        else:
            color = interior_colors[n_interior % len(interior_colors)]
            style = dict(lw=1.2, ls="--", zorder=2)
            n_interior += 1
        ax.plot(r[:, 0], r[:, 1], color=color, gid=f"curve-{key}", **style)
        curves.append((int(key), r, float(style["lw"])))
        if d.get("on_boundary") and not whole:
            # only part of this curve is on the boundary (a coinciding curve, a change of sheet)
            for lo, hi in spans:
                ax.plot(r[lo : hi + 1, 0], r[lo : hi + 1, 1], color=BOUNDARY_COLOR, lw=2.4, ls="-", zorder=3)
                curves.append((int(key), r[lo : hi + 1], 2.4))
        if mode not in ("all", "boundary") or (mode == "boundary" and not d.get("on_boundary")):
            continue
        text = _text(d, G)
        if not text:
            continue
        mid = len(r) // 2
        normals = np.asarray(d.get("normals", []), dtype=float)
        direction, first = None, None
        if d.get("on_boundary") and normals.ndim == 2 and normals.shape[0] == len(r) and normals.shape[1] >= 2:
            direction = tuple(normals[mid, :2])
            first = _offset(normals[mid, :2], 10.0)
        bbox = None if d.get("on_boundary") else dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.7)
        req = LabelRequest(text, tuple(r[mid]), direction=direction, distance=10.0, path=r, owners=[int(key)],
                           style=dict(fontsize=fontsize - 1, color=color, zorder=6, bbox=bbox),
                           own_touch=direction is None, first=first)
        requests.append((1 if d.get("on_boundary") else 3, req))


def _draw_points(G: nx.MultiGraph, ax: Axes, mode: str, fontsize: float,
                 requests: list[tuple[int, LabelRequest]], markers: list[tuple[np.ndarray, float]]) -> None:
    centre = _centre(G)
    groups: dict[str, list[np.ndarray]] = {g: [] for g in _POINT_STYLES}
    incident: dict[Any, list[int]] = {}
    for u, v, key in G.edges(keys=True):
        incident.setdefault(u, []).append(int(key))
        incident.setdefault(v, []).append(int(key))
    all_xy = [p for _, d in G.nodes(data=True) if (p := node_xy(d)) is not None]
    near = 0.03 * (float(np.max(np.ptp(all_xy, axis=0))) if all_xy else 1.0)
    placed: list[np.ndarray] = []
    for n, d in G.nodes(data=True):
        xy = node_xy(d)
        if xy is None:
            continue
        group = _group(str(d.get("kind", "")))
        groups[group].append(xy)
        markers.append((xy, 0.5 * float(_POINT_STYLES[group]["ms"]) + 0.5))
        text = _text(d, G)
        if not text or mode == "none" or (mode == "boundary" and not d.get("on_boundary")):
            continue
        if mode not in ("all", "points", "boundary"):
            continue
        direction = tuple(xy - centre) if float(np.hypot(*(xy - centre))) > 1e-12 else (0.0, 1.0)
        # the classic place: 7 points away from the centre, (nearly) coincident points stacked a line apart
        xytext, ha, va = _offset(xy - centre, 7.0)
        stack = sum(1 for q in placed if float(np.hypot(*(q - xy))) < near)
        placed.append(xy)
        if stack:
            step = (1.0 if xytext[1] > 0 else -1.0) * 1.4 * fontsize * stack
            xytext, va = (xytext[0], xytext[1] + step), ("bottom" if step > 0 else "top")
        req = LabelRequest(text, tuple(xy), direction=direction, distance=7.0, owners=incident.get(n, []),
                           style=dict(fontsize=fontsize, zorder=7), first=(xytext, ha, va))
        requests.append((0 if d.get("on_boundary") else 2, req))
    for g, pts in groups.items():
        if pts:
            a = np.asarray(pts)
            style = {k: v for k, v in _POINT_STYLES[g].items() if k != "label"}
            ax.plot(a[:, 0], a[:, 1], ls="none", zorder=5, gid=f"points-{g}", **style)


def _legend_handles(G: nx.MultiGraph) -> list[Line2D]:
    kinds = {_group(str(d.get("kind", ""))) for _, d in G.nodes(data=True)}
    handles = [
        Line2D([], [], color=BOUNDARY_COLOR, lw=2.4, label="boundary curve"),
        Line2D([], [], color="C0", lw=1.2, ls="--", label="interior curve"),
        Line2D([], [], ls="none", **_POINT_STYLES["bifurcation"]),
        Line2D([], [], ls="none", **_POINT_STYLES["transition"]),
    ]
    if "other" in kinds:
        handles.append(Line2D([], [], ls="none", **_POINT_STYLES["other"]))
    if len(G.graph.get("radiating_point", [])) >= 2:
        handles.append(Line2D([], [], ls="none", marker="x", color="tab:red", label="radiating point"))
    return handles


def _default_title(G: nx.MultiGraph) -> str:
    """``"<mechanism>: <workspace><suffix>, area = <area>"``."""
    head = f"{G.graph.get('mechanism', '')}: {G.graph.get('workspace', '')}{G.graph.get('label_suffix', '')}"
    status = G.graph.get("boundary_status") or G.graph.get("status")
    if status:  # a map that failed says so, and shows no area as if it were a result
        return f"{head}\nNOT COMPLETE: {status}"
    area = float(G.graph.get("area", 0.0))
    title = f"{head}, area = {area:.5g}"
    if G.graph.get("check_status"):
        title += f"\n{G.graph['check_status']}"
    return title


def plot_workspace(
    G: nx.MultiGraph,
    ax: Axes | None = None,
    *,
    show_labels: bool = True,
    title: str | None = None,
    fontsize: float = 8.0,
    labels: str | None = None,
) -> Figure:
    """Draw one workspace graph (2-D outputs): curves, points, labels, legend, title.

    Parameters
    ----------
    G : networkx.MultiGraph
        A graph from :func:`graphs.build_graph` (or loaded from a file).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new Agg figure is made when omitted.
    show_labels : bool, optional
        Write point names and labels (``"A (1 1 1)"``) and curve labels
        (``"AB [1 - 1]"``, boundary ones offset outwards along the normal).
    title : str, optional
        Defaults to mechanism, workspace with label suffix, and area.
    fontsize : float, optional
        Point label size; curve labels are one point smaller.
    labels : {"all", "points", "boundary", "none"}, optional
        Which labels to write: every point and curve, the points only, the
        boundary's points and curves only, or none (default ``"all"``, or
        ``"none"`` with ``show_labels=False``).  Labels never overlap each
        other, a marker or a curve they do not belong to (see
        :mod:`graphs.layout`); one that finds no free place is numbered and
        listed in a legend under the axes.  The figure's layout is fixed
        (drawn once) before the labels are placed.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> fig = plot_workspace(build_graph(square_map()))
    >>> ax = fig.axes[0]
    >>> len(ax.lines), ax.get_xlabel(), ax.get_title()
    (8, 'x', 'square: accessible, area = 1')
    """
    mode = check_label_mode(labels if labels is not None else show_labels)
    fig, ax = new_axes(ax)
    requests: list[tuple[int, LabelRequest]] = []
    curves: list[tuple[int, np.ndarray, float]] = []
    markers: list[tuple[np.ndarray, float]] = []
    path = region_path(G)
    if path is not None:  # the region, holes left empty
        ax.add_patch(PathPatch(path, facecolor=REGION_COLOR, edgecolor="none", alpha=0.25, zorder=1, gid="region"))
    _draw_curves(G, ax, mode, fontsize, requests, curves)
    _draw_points(G, ax, mode, fontsize, requests, markers)
    rp = np.asarray(G.graph.get("radiating_point", []), dtype=float)
    if rp.size >= 2:
        ax.plot([rp[0]], [rp[1]], ls="none", marker="x", ms=8, mew=1.5, color="tab:red", zorder=5, gid="radiating-point")
    xlabel, ylabel = output_names(G)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.2)
    ax.grid(alpha=0.25)
    ax.legend(handles=_legend_handles(G), loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
              fontsize=fontsize, framealpha=0.85)
    ax.set_title(_default_title(G) if title is None else title)
    if rp.size >= 2:
        markers.append((rp[:2], 5.0))
    if requests:
        place_labels(ax, requests, curves, markers, fontsize - 1)
    return fig


def save_plot(
    G: nx.MultiGraph | Sequence[nx.MultiGraph],
    path: str | os.PathLike[str],
    *,
    dpi: float = 150.0,
    **kw: Any,
) -> Figure:
    """Plot ``G`` (or, for a list, overlay the graphs with :func:`plot_workspaces`) and save it.

    The format follows the file extension (``.png``, ``.svg``, ``.pdf``).
    Keyword arguments go to the plotting function.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "square.png"
    >>> _ = save_plot(build_graph(square_map()), path)
    >>> path.read_bytes()[:4]
    b'\\x89PNG'
    """
    fig = plot_workspaces(list(G), **kw) if isinstance(G, Sequence) else plot_workspace(G, **kw)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    return fig
