"""A plain-text summary of a workspace graph (what the CLI prints)."""

from __future__ import annotations

import math
from typing import Any

import networkx as nx

from graphs.build import END_KIND
from tracer import format_intermediate

__all__ = ["summary"]


def _fmt(values: list[float], digits: int = 6) -> str:
    return "(" + ", ".join(f"{v:.{digits}f}" for v in values) + ")"


def _angles(values: list[float], names: list[str]) -> str:
    return ", ".join(f"{n} = {format_intermediate(v, True, '.4f')}" for n, v in zip(names, values))


def summary(G: nx.MultiGraph, elapsed: float | None = None) -> str:
    """Points, curves, area and status of a workspace graph as a text table.

    Examples
    --------
    >>> from graphs import build_graph, square_map
    >>> print(summary(build_graph(square_map())).splitlines()[0])
    square workspace (accessible): area 1.000000, 6 points, 5 curves
    """
    g: dict[str, Any] = G.graph
    info = g.get("mechanism_info", {})
    w_names = list(info.get("intermediates", []))
    failed = g.get("boundary_status") or g.get("status") or g.get("check_status")
    area = "area not computed (the map is not complete)" if failed else f"area {g.get('area', 0.0):.6f}"
    lines = [
        f"{g.get('mechanism', '?')} workspace ({g.get('workspace', '?')}): {area}, "
        f"{sum(1 for _, d in G.nodes(data=True) if d['kind'] != END_KIND)} points, {G.number_of_edges()} curves"
    ]
    if g.get("boundary_status"):
        lines.append(f"  boundary NOT closed: {g['boundary_status']}")
    if g.get("check_status"):
        lines.append(f"  {g['check_status']}")
    lines.append("points:")
    for _, d in G.nodes(data=True):
        if d["kind"] == END_KIND:
            continue
        where = "boundary" if d.get("on_boundary") else "interior"
        extra = f"  {_angles(d['w'], w_names)}" if w_names and d.get("w") else ""
        lines.append(f"  {d.get('name', ''):>3} {d['label']:<24} {d['kind']:<12} {where:<9} u = {_fmt(d['u'])}{extra}")
    lines.append("curves:")
    for _, _, d in G.edges(data=True):
        where = "boundary" if d.get("on_boundary") else "interior"
        lines.append(
            f"  {d.get('name', ''):>5} {d['label']:<24} {d.get('kind', ''):<5} {where:<9} "
            f"{len(d.get('u', [])):>5} pts  {d.get('status', '')}"
        )
    stats = g.get("stats", {})
    if stats.get("probe_rays"):
        gap = stats.get("probe_gap")
        lines.append(f"global probes: {stats['probe_rays']} ray optima, largest distance from the walked boundary "
                     + (f"{gap:.3g}" if gap is not None and math.isfinite(gap) else "n/a"))
    if elapsed is not None:
        lines.append(f"mapped in {elapsed:.3f} s")
    return "\n".join(lines)
