"""Figures of fixed-orientation and dextrous workspaces (thesis Fig. 2.13-2.15).

* :func:`plot_fixed_in_accessible` -- ``A[0°]`` inside ``A`` with both sets'
  corner labels (Fig. 2.13; the fixed set's corners are primed, ``A''``).
* :func:`plot_dextrous` -- ``A[a]``, ``A[b]`` and the dextrous set
  ``A[a - b]`` shaded, with its corners labeled (Fig. 2.14).
* :func:`plot_dextrous_family` -- several dextrous sets with ``A[mid]`` and
  ``A`` (Fig. 2.15).

All take graphs from :func:`graphs.build_graph` (or read from files) and draw
on an Agg figure; no display is needed.
"""

from __future__ import annotations

from collections.abc import Sequence

import networkx as nx
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon

from graphs._figure import BOUNDARY_COLOR, edge_points, new_axes, node_xy, output_names, short_label
from graphs.layout import LabelRequest, check_label_mode, place_labels
from graphs.measures import boundary_polyline

__all__ = ["set_name", "plot_fixed_in_accessible", "plot_dextrous", "plot_dextrous_family"]


def set_name(G: nx.MultiGraph) -> str:
    """Thesis notation of a graph's set: ``"A"``, ``"A[0°]"``, ``"A[(-10°) - (10°)]"``.

    Examples
    --------
    >>> set_name(nx.MultiGraph(label_suffix=" phi = (-10°) - (10°)")), set_name(nx.MultiGraph())
    ('A[(-10°) - (10°)]', 'A')
    """
    suffix = str(G.graph.get("label_suffix", "")).strip()
    if not suffix:
        return "A"
    return f"A[{suffix.split('=', 1)[1].strip() if '=' in suffix else suffix}]"


class _Labels:
    """Curves, markers and label requests of one figure, placed together at the end (see :mod:`graphs.layout`)."""

    def __init__(self, mode: str = "all") -> None:
        self.mode = mode
        self.curves: list[tuple[int, np.ndarray, float]] = []
        self.markers: list[tuple[np.ndarray, float]] = []
        self.requests: list[tuple[int, LabelRequest]] = []
        self.next_key = 0

    def curve(self, r: np.ndarray, lw: float) -> int:
        self.next_key += 1
        self.curves.append((self.next_key, np.asarray(r, float), lw))
        return self.next_key

    def place(self, ax: Axes) -> None:
        if self.requests:
            place_labels(ax, self.requests, self.curves, self.markers)


def _boundary(G: nx.MultiGraph, ax: Axes, color: str, lab: _Labels | None = None, **style) -> None:
    for _, _, d in G.edges(data=True):
        r = edge_points(d)
        if len(r) and d.get("on_boundary"):
            ax.plot(r[:, 0], r[:, 1], color=color, **style)
            if lab is not None:
                lab.curve(r, float(style.get("lw", 1.5)))


def _corners(G: nx.MultiGraph, ax: Axes, color: str, lab: _Labels, *, prime: str = "", fontsize: float = 7.5,
             centre: np.ndarray | None = None, labels: bool = True, inward: bool = False, priority: int = 0) -> None:
    pts = [(d, xy) for _, d in G.nodes(data=True) if d.get("kind") == "bifurcation" and d.get("on_boundary")
           and (xy := node_xy(d)) is not None]
    if not pts:
        return
    xy = np.array([p for _, p in pts])
    ax.plot(xy[:, 0], xy[:, 1], ls="none", marker="o", ms=4.5, color=color, zorder=6)
    lab.markers += [(p, 2.75) for p in xy]
    if not labels or lab.mode == "none":
        return
    centre = xy.mean(axis=0) if centre is None else centre
    span = float(np.ptp(xy, axis=0).max()) or 1.0
    placed: list[np.ndarray] = []
    for d, p in pts:
        direction = centre - p if inward else p - centre
        norm = float(np.hypot(*direction)) or 1.0
        off = direction / norm * 9.0
        stack = sum(1 for q in placed if float(np.hypot(*(q - p))) < 0.04 * span)
        placed.append(p)
        off = off + np.array([0.0, (1.0 if off[1] >= 0 else -1.0) * 1.5 * fontsize * stack])
        ha = "left" if off[0] > 2 else "right" if off[0] < -2 else "center"
        text = f"{d.get('name', '')}{prime} {short_label(str(d.get('label', '')), G)}".strip()
        style = dict(fontsize=fontsize, color=color, zorder=7,
                     bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.8) if inward else None)
        lab.requests.append((priority, LabelRequest(text, tuple(p), direction=tuple(direction), distance=9.0, style=style,
                                                    first=((float(off[0]), float(off[1])), ha,
                                                           "bottom" if off[1] >= 0 else "top"))))


def _piece_label(lab: _Labels, key: int, r: np.ndarray, text: str, color: str, priority: int = 1) -> None:
    """A boundary piece's label next to its middle, inside the region first (the boundary runs counter-clockwise)."""
    mid = len(r) // 2
    t = r[min(mid + 1, len(r) - 1)] - r[max(mid - 1, 0)]
    inward = np.array([-t[1], t[0]])
    lab.requests.append((priority, LabelRequest(text, tuple(r[mid]), direction=tuple(inward), distance=8.0, path=r,
                                                owners=[key], style=dict(fontsize=6.5, color=color, zorder=7))))


def _finish(ax: Axes, G: nx.MultiGraph, handles: list, title: str) -> None:
    xlabel, ylabel = output_names(G)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.12)
    ax.grid(alpha=0.25)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8)
    ax.set_title(title, fontsize=10)


def plot_fixed_in_accessible(accessible: nx.MultiGraph, fixed: nx.MultiGraph, ax: Axes | None = None, *,
                             title: str | None = None, labels: str | bool = "all") -> Figure:
    """Fig. 2.13: the fixed-orientation set inside the accessible set, both labeled.

    Examples
    --------
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> fig = plot_fixed_in_accessible(build_graph(square_map()), build_graph(square_map(suffix=" phi = 0°")))
    >>> [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    ['A, area 1', 'A[0°], area 1']
    """
    fig, ax = new_axes(ax, (9.0, 6.5))
    lab = _Labels(check_label_mode(labels))
    centre = np.asarray(accessible.graph.get("radiating_point", [0.0, 0.0]), float)[:2]
    _boundary(accessible, ax, BOUNDARY_COLOR, lab, lw=2.4, zorder=3)
    _corners(accessible, ax, "0.35", lab, centre=centre, fontsize=7.0)
    for _, _, d in fixed.edges(data=True):
        r = edge_points(d)
        if len(r) and d.get("on_boundary"):
            ax.plot(r[:, 0], r[:, 1], color="C0", lw=2.0, zorder=4)
            key = lab.curve(r, 2.0)
            if lab.mode in ("all", "boundary"):
                lab.requests.append((1, LabelRequest(
                    short_label(str(d.get("label", "")), fixed), tuple(r[len(r) // 2]), direction=None, path=r,
                    owners=[key], own_touch=True,
                    style=dict(fontsize=7, color="C0", zorder=7,
                               bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8)))))
    _corners(fixed, ax, "C0", lab, prime="''", centre=centre, fontsize=7.5, inward=True)
    handles = [Line2D([], [], color=BOUNDARY_COLOR, lw=2.4, label=f"{set_name(accessible)}, area {accessible.graph.get('area', 0):.4g}"),
               Line2D([], [], color="C0", lw=2.0, label=f"{set_name(fixed)}, area {fixed.graph.get('area', 0):.4g}")]
    suffix = str(fixed.graph.get("label_suffix", "")).strip()
    _finish(ax, accessible, handles, title if title is not None else
            f"Fixed orientation workspace {set_name(fixed)} inside the accessible workspace A"
            + (f"\n(fixed-orientation labels: {suffix})" if suffix else ""))
    lab.place(ax)
    return fig


def plot_dextrous(dextrous: nx.MultiGraph, fixed: Sequence[nx.MultiGraph] = (), ax: Axes | None = None, *,
                  title: str | None = None, labels: str | bool = True) -> Figure:
    """Fig. 2.14: ``A[a]`` and ``A[b]`` and their overlap, the dextrous set, shaded and labeled.

    Envelope pieces of the dextrous boundary (an input at a limit at an
    interior value of the range) are drawn dashed red.

    Examples
    --------
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> fig = plot_dextrous(build_graph(square_map(suffix=" phi = (-1°) - (1°)")))
    >>> len(fig.axes[0].patches)
    1
    """
    fig, ax = new_axes(ax, (9.0, 6.5))
    lab = _Labels(check_label_mode(labels))
    handles: list = []
    by_value: dict[float, str] = {}
    for k, G in enumerate(fixed):
        color = f"C{k}"
        for val in G.graph.get("task", {}).get("fixed", {}).values():
            by_value[round(float(val), 12)] = color
        _boundary(G, ax, color, lab, lw=1.6, zorder=3)
        handles.append(Line2D([], [], color=color, lw=1.6, label=f"{set_name(G)}, area {G.graph.get('area', 0):.4g}"))
    pieces = dextrous.graph.get("task", {}).get("pieces", [])
    if dextrous.graph.get("boundary"):
        ax.add_patch(Polygon(boundary_polyline(dextrous)[:, :2], closed=True, fc="0.6", ec="none", alpha=0.5, zorder=1))
        for _, _, key, d in dextrous.edges(keys=True, data=True):
            r = edge_points(d)
            envelope = key < len(pieces) and pieces[key].get("source") == "envelope"
            color = "tab:red" if envelope else BOUNDARY_COLOR
            ax.plot(r[:, 0], r[:, 1], color=color, lw=2.4, ls="--" if envelope else "-", zorder=4)
            ckey = lab.curve(r, 2.4)
            if lab.mode in ("all", "boundary") and key < len(pieces) and len(r) > 1:
                w = pieces[key].get("w", [None])[0]
                text_color = color if envelope or w is None else by_value.get(round(float(w), 12), color)
                _piece_label(lab, ckey, r, str(pieces[key].get("label", "")), text_color)
        _corners(dextrous, ax, "k", lab)
    area = float(dextrous.graph.get("area", 0.0))
    handles.append(Patch(fc="0.6", alpha=0.5, label=f"{set_name(dextrous)}, area {area:.4g}"))
    if any(p.get("source") == "envelope" for p in pieces):
        handles.append(Line2D([], [], color="tab:red", lw=2.4, ls="--", label="envelope (limit inside the range)"))
    stats = dextrous.graph.get("stats", {})
    if stats.get("area_intersection") is not None and stats.get("difference_area") is not None:
        handles.append(Line2D([], [], ls="none", label=f"eq. 2.30 area {stats['area_intersection']:.4g}, "
                              f"differs by {stats['difference_area']:.2g}"))
    _finish(ax, dextrous, handles, title if title is not None else f"Dextrous workspace {set_name(dextrous)}")
    lab.place(ax)
    return fig


def plot_dextrous_family(dextrous: Sequence[nx.MultiGraph], mid: nx.MultiGraph | None = None,
                         accessible: nx.MultiGraph | None = None, ax: Axes | None = None, *,
                         title: str | None = None) -> Figure:
    """Fig. 2.15: dextrous sets for several ranges with ``A[mid]`` (dashed) and ``A`` (thick).

    Examples
    --------
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> fig = plot_dextrous_family([build_graph(square_map(suffix=" phi = (-5°) - (5°)"))], accessible=build_graph(square_map()))
    >>> [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    ['A, area 1', 'A[(-5°) - (5°)], area 1']
    """
    fig, ax = new_axes(ax, (9.0, 6.5))
    handles: list = []
    if accessible is not None:
        _boundary(accessible, ax, BOUNDARY_COLOR, lw=2.4, zorder=3)
        handles.append(Line2D([], [], color=BOUNDARY_COLOR, lw=2.4,
                              label=f"{set_name(accessible)}, area {accessible.graph.get('area', 0):.4g}"))
    if mid is not None:
        _boundary(mid, ax, "0.45", lw=1.4, ls="--", zorder=3)
        handles.append(Line2D([], [], color="0.45", lw=1.4, ls="--",
                              label=f"{set_name(mid)}, area {mid.graph.get('area', 0):.4g}"))
    for k, G in enumerate(dextrous):
        color = f"C{k}"
        if G.graph.get("boundary"):
            ax.add_patch(Polygon(boundary_polyline(G)[:, :2], closed=True, fc=color, ec="none", alpha=0.12, zorder=1))
        _boundary(G, ax, color, lw=2.0, zorder=4)
        handles.append(Line2D([], [], color=color, lw=2.0, label=f"{set_name(G)}, area {G.graph.get('area', 0):.4g}"))
    ref = accessible if accessible is not None else dextrous[0] if dextrous else nx.MultiGraph()
    _finish(ax, ref, handles, title if title is not None else "Dextrous workspaces for full-range rotatability")
    return fig
