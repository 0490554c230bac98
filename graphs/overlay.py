"""Overlay several workspace graphs, e.g. ``A[0°]`` inside ``A`` (thesis Fig. 2.13-2.15).

Each graph's boundary curves are drawn in its own colour (one ``Line2D`` per
boundary curve, plus one per interior curve when asked, plus one for its
points when asked).  Regions can be shaded each, or only where the first two
overlap (``A[-10°] ∩ A[10°]``, the dextrous workspace of eq. 2.30).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import networkx as nx
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon

from graphs._figure import edge_points, new_axes, node_xy, output_names, short_label
from graphs.layout import LabelRequest, check_label_mode, place_labels
from graphs.measures import boundary_polyline

__all__ = ["plot_workspaces", "FillMode"]

#: ``"none"``; ``"each"`` shades every region; ``"overlap"`` shades the intersection of two.
FillMode = Literal["none", "each", "overlap"]


def _label(G: nx.MultiGraph) -> str:
    return f"{G.graph.get('workspace', '')}{G.graph.get('label_suffix', '')}"


def _region(G: nx.MultiGraph, label: str) -> np.ndarray:
    if G.graph.get("boundary_status") or not G.graph.get("boundary"):
        raise ValueError(f"{label!r}: the boundary is not closed, cannot shade its region")
    return boundary_polyline(G)[:, :2]


def plot_workspaces(
    graphs: Sequence[nx.MultiGraph],
    labels: Sequence[str] | None = None,
    ax: Axes | None = None,
    *,
    fill: FillMode = "none",
    interior: bool = False,
    show_points: bool = True,
    title: str | None = None,
    colors: Sequence[str] | None = None,
    point_labels: str | bool = "none",
) -> Figure:
    """Overlay the boundaries of several workspace graphs in one axes.

    Parameters
    ----------
    graphs : sequence of networkx.MultiGraph
    labels : sequence of str, optional
        Legend entries; default ``workspace + label_suffix`` of each graph.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new Agg figure is made when omitted.
    fill : {"none", "each", "overlap"}, optional
        ``"each"`` shades every closed region lightly in its colour;
        ``"overlap"`` shades the intersection of exactly two closed regions
        (exact: the first region clipped by the second).
    interior : bool, optional
        Also draw interior curves (thin, dashed).
    show_points : bool, optional
        Mark bifurcation points.
    title : str, optional
        Default: the mechanism name.
    colors : sequence of str, optional
        One colour per graph; default ``C0, C1, ...``.
    point_labels : {"none", "points", "boundary", "all"}, optional
        Write the bifurcation points' names and labels in each graph's colour
        (any value but ``"none"``: the points shown), laid out without overlaps
        (:mod:`graphs.layout`).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For an unknown ``fill``, mismatched ``labels``, ``"overlap"`` with other
        than two graphs, or shading a region whose boundary is not closed.

    Examples
    --------
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> a, b = build_graph(square_map()), build_graph(square_map(suffix=" phi = 0°"))
    >>> fig = plot_workspaces([a, b], fill="overlap")
    >>> ax = fig.axes[0]
    >>> len(ax.lines), len(ax.patches), [t.get_text() for t in ax.get_legend().get_texts()]
    (10, 1, ['accessible', 'accessible phi = 0°', 'accessible ∩ accessible phi = 0°'])
    """
    graphs = list(graphs)
    if fill not in ("none", "each", "overlap"):
        raise ValueError(f"fill must be 'none', 'each' or 'overlap', got {fill!r}")
    labels = [_label(G) for G in graphs] if labels is None else list(labels)
    if len(labels) != len(graphs):
        raise ValueError(f"{len(labels)} labels for {len(graphs)} graphs")
    if fill == "overlap" and len(graphs) != 2:
        raise ValueError(f"fill='overlap' shades the intersection of two graphs, got {len(graphs)}")
    colors = [f"C{i % 10}" for i in range(len(graphs))] if colors is None else list(colors)
    mode = check_label_mode(point_labels)
    fig, ax = new_axes(ax)
    handles: list[Line2D | Patch] = []
    curves: list[tuple[int, np.ndarray, float]] = []
    markers: list[tuple[np.ndarray, float]] = []
    requests: list[tuple[int, LabelRequest]] = []
    for G, label, color in zip(graphs, labels, colors):
        for _, _, key, d in sorted(G.edges(keys=True, data=True), key=lambda e: e[2]):
            r = edge_points(d)
            if not len(r) or not (d.get("on_boundary") or interior):
                continue
            style = dict(lw=2.0, ls="-", zorder=3) if d.get("on_boundary") else dict(lw=1.0, ls="--", zorder=2)
            ax.plot(r[:, 0], r[:, 1], color=color, **style)
            curves.append((len(curves), r, float(style["lw"])))
        if show_points:
            pts = [(n, p) for _, n in G.nodes(data=True) if n.get("kind") == "bifurcation" and (p := node_xy(n)) is not None]
            if pts:
                a = np.asarray([p for _, p in pts])
                ax.plot(a[:, 0], a[:, 1], ls="none", marker="o", ms=4.5, color=color, zorder=5)
                markers += [(p, 2.75) for p in a]
                centre = a.mean(axis=0)
                for n, p in pts:
                    text = f"{n.get('name', '')} {short_label(str(n.get('label', '')), G)}".strip()
                    if mode != "none" and text and (mode != "boundary" or n.get("on_boundary")):
                        requests.append((0, LabelRequest(text, tuple(p), direction=tuple(p - centre), distance=7.0,
                                                         style=dict(fontsize=7.0, color=color, zorder=7))))
        if fill == "each":
            ax.add_patch(Polygon(_region(G, label), closed=True, fc=color, ec="none", alpha=0.15, zorder=1))
        handles.append(Line2D([], [], color=color, lw=2.0, label=label))
    if fill == "overlap":
        first, second = (_region(G, label) for G, label in zip(graphs, labels))
        shade = Polygon(first, closed=True, fc="0.55", ec="none", alpha=0.45, zorder=1)
        ax.add_patch(shade)
        shade.set_clip_path(Polygon(second, closed=True, transform=ax.transData))
        handles.append(Patch(fc="0.55", alpha=0.45, label=f"{labels[0]} ∩ {labels[1]}"))
    xlabel, ylabel = output_names(graphs[0]) if graphs else ("x", "y")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.08)
    ax.grid(alpha=0.25)
    if handles:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8)
    ax.set_title(title if title is not None else str(graphs[0].graph.get("mechanism", "")) if graphs else "")
    if requests:
        place_labels(ax, requests, curves, markers)
    return fig
