"""graphs: a traced workspace map as a labeled networkx graph, its exports and plots.

Data flows one way: :func:`build_graph` turns a
:class:`tracer.base.result.WorkspaceMap` into a plain ``networkx.MultiGraph``;
:mod:`graphs.io` writes and reads it (node-link JSON, GraphML);
:mod:`graphs.plot` and :mod:`graphs.overlay` draw it without a display;
:func:`save_html` writes an interactive, self-contained view (:mod:`graphs.html`).

Examples
--------
>>> from graphs import build_graph, graph_area, points_table, square_map
>>> G = build_graph(square_map())
>>> graph_area(G), [row["name"] for row in points_table(G)]
(1.0, ['A', 'B', 'C', 'D', 'a', 'b'])
"""

from __future__ import annotations

from graphs.build import END_KIND, boundary_cycle, build_graph, points_table
from graphs.demo import square_map
from graphs.dextrous_plot import plot_dextrous, plot_dextrous_family, plot_fixed_in_accessible, set_name
from graphs.html import save_fan_html, save_html
from graphs.io import from_json_dict, read_graphml, read_json, to_json_dict, write_graphml, write_json
from graphs.labels import constant_inputs, curve_label, format_value, label_entries, point_label
from graphs.measures import boundary_polyline, graph_area, polyline_area
from graphs.naming import letters, naming_order, point_names, reverses_cycle
from graphs.overlay import FillMode, plot_workspaces
from graphs.plot import plot_workspace, save_plot
from graphs.plot3d import plot_spatial, save_spatial_plot
from graphs.spatial import build_spatial_graph, spatial_summary
from graphs.summary import summary
from graphs.thin import json_size, thin_graph

__all__ = [
    "END_KIND",
    "FillMode",
    "boundary_cycle",
    "boundary_polyline",
    "build_graph",
    "build_spatial_graph",
    "constant_inputs",
    "curve_label",
    "format_value",
    "from_json_dict",
    "graph_area",
    "label_entries",
    "letters",
    "naming_order",
    "plot_dextrous",
    "plot_dextrous_family",
    "plot_fixed_in_accessible",
    "plot_spatial",
    "plot_workspace",
    "plot_workspaces",
    "point_label",
    "point_names",
    "points_table",
    "polyline_area",
    "read_graphml",
    "read_json",
    "reverses_cycle",
    "save_fan_html",
    "save_html",
    "save_plot",
    "save_spatial_plot",
    "set_name",
    "spatial_summary",
    "square_map",
    "summary",
    "json_size",
    "thin_graph",
    "to_json_dict",
    "write_graphml",
    "write_json",
]
