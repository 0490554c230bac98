"""Shared plotting plumbing: display-free figures and plain-data accessors."""

from __future__ import annotations

from typing import Any

import networkx as nx
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["new_axes", "edge_points", "node_xy", "short_label", "output_names", "BOUNDARY_COLOR"]

#: Colour of boundary curves (thesis figures: thick dark lines).
BOUNDARY_COLOR = "0.1"


def new_axes(ax: Axes | None, figsize: tuple[float, float] = (8.0, 6.0)) -> tuple[Figure, Axes]:
    """``ax`` and its figure, or a new Agg-backed figure with one axes (no display needed).

    Examples
    --------
    >>> fig, ax = new_axes(None)
    >>> type(fig.canvas).__name__
    'FigureCanvasAgg'
    """
    if ax is not None:
        fig = ax.get_figure()
        assert isinstance(fig, Figure)
        return fig, ax
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot(1, 1, 1)


def edge_points(d: dict[str, Any]) -> np.ndarray:
    """The ``(n, 2)`` output polyline of an edge's attributes (``(0, 2)`` when empty).

    Examples
    --------
    >>> edge_points({"r": [[0.0, 1.0], [2.0, 3.0]]}).shape, edge_points({}).shape
    ((2, 2), (0, 2))
    """
    r = np.asarray(d.get("r", []), dtype=float)
    if r.size == 0:
        return np.zeros((0, 2))
    if r.ndim != 2 or r.shape[1] != 2:
        raise ValueError(f"plotting needs 2-D outputs, got polyline of shape {r.shape}")
    return r


def node_xy(d: dict[str, Any]) -> np.ndarray | None:
    """The 2-D output of a node, or ``None`` when it has none.

    Examples
    --------
    >>> node_xy({"r": [1.0, 2.0]}).tolist(), node_xy({"r": []})
    ([1.0, 2.0], None)
    """
    r = np.asarray(d.get("r", []), dtype=float)
    return r[:2] if r.size >= 2 else None


def short_label(label: str, G: nx.MultiGraph) -> str:
    """``label`` without the graph's label suffix (the suffix goes into the title).

    Examples
    --------
    >>> G = nx.MultiGraph(label_suffix=" phi = 0°")
    >>> short_label("[1 - -] phi = 0°", G)
    '[1 - -]'
    """
    suffix = str(G.graph.get("label_suffix", ""))
    return label[: -len(suffix)] if suffix and label.endswith(suffix) else label


def output_names(G: nx.MultiGraph) -> tuple[str, str]:
    """Axis labels: the first two output names, ``("x", "y")`` by default.

    Examples
    --------
    >>> output_names(nx.MultiGraph(output_names=["rho", "z"])), output_names(nx.MultiGraph())
    (('rho', 'z'), ('x', 'y'))
    """
    names = [str(x) for x in G.graph.get("output_names") or []]
    names += ["x", "y"][len(names):]
    return names[0], names[1]
