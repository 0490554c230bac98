"""Plot a 3-D workspace graph in the manner of thesis Fig. 4.1 (upper and lower isometric views).

Bifurcation lines are thick lines coloured by kind (upper convex red, lower
concave blue, level black), bifurcation points black dots with their letter
and label, and each boundary surface a translucent mesh built from the
horizontal slice contours (graph attribute ``contours``: strips between
consecutive slices, fans to the surface's corner above/below the outermost
slice), with the contour lines drawn thinly on top.  Figures are
:class:`matplotlib.figure.Figure` objects on an Agg canvas: no ``pyplot``,
no display.
"""

from __future__ import annotations

import math
import os
from typing import Any

import networkx as nx
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from mpl_toolkits.mplot3d import proj3d
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from graphs._figure import short_label

__all__ = ["LINE_COLORS", "VIEWS", "plot_spatial", "save_spatial_plot"]

#: Colour of the bifurcation lines by kind.
LINE_COLORS = {"upper": "#b2182b", "lower": "#2166ac", "level": "0.1"}
#: Surface colours: warm shades for the upper (convex) surfaces, cool ones for the lower (concave).
_SURFACE_COLORS = {
    "upper": ["#f4a582", "#fddbc7", "#d6604d", "#fdb863", "#e08214", "#fee0b6"],
    "lower": ["#92c5de", "#d1e5f0", "#4393c3", "#b2abd2", "#8073ac", "#a6dba0"],
}
#: The two views of Fig. 4.1: (title, elevation, azimuth) in degrees.
VIEWS = (("upper isometric view", 28.0, -40.0), ("lower isometric view", -28.0, -40.0))
_RESAMPLE = 40


def _as_graph(G_or_smap: Any) -> nx.MultiGraph:
    if isinstance(G_or_smap, nx.Graph):
        return G_or_smap
    from graphs.spatial import build_spatial_graph

    return build_spatial_graph(G_or_smap)


def _resample(poly: np.ndarray, n: int) -> np.ndarray:
    """``n`` points evenly spaced by arc length along a polyline (any dimension)."""
    poly = np.asarray(poly, dtype=float)
    seg = np.linalg.norm(np.diff(poly, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0.0:
        return np.repeat(poly[:1], n, axis=0)
    t = np.linspace(0.0, s[-1], n)
    return np.column_stack([np.interp(t, s, poly[:, j]) for j in range(poly.shape[1])])


def _closed(pieces: list[np.ndarray], rel_tol: float = 1e-3) -> bool:
    """Whether a slice's boundary pieces chain end to start into one closed loop."""
    if not pieces:
        return False
    span = float(np.max(np.ptp(np.vstack(pieces), axis=0))) or 1.0
    tol = rel_tol * span
    return all(float(np.linalg.norm(a[-1] - b[0])) <= tol for a, b in zip(pieces, pieces[1:] + pieces[:1]))


def _surface_pieces(G: nx.MultiGraph, contours: list[dict[str, Any]]) -> dict[str, list[tuple[float, np.ndarray]]]:
    """Slice pieces of each surface (key: its active set ``"leg:side"``), sorted by height.

    Slices whose boundary does not close (a slice the tracer could not map)
    are left out.
    """
    out: dict[str, list[tuple[float, np.ndarray]]] = {}
    for c in contours:
        pieces = [(str(p.get("active", "")), np.asarray(p.get("xy", []), dtype=float)) for p in c.get("pieces", [])]
        pieces = [(key, xy) for key, xy in pieces if xy.ndim == 2 and xy.shape[0] >= 2 and xy.shape[1] == 2]
        if not _closed([xy for _, xy in pieces]):
            continue
        for key, xy in pieces:
            out.setdefault(key, []).append((float(c["z"]), xy))
    for pieces in out.values():
        pieces.sort(key=lambda p: p[0])
    return out


def _rim(G: nx.MultiGraph, surface: dict[str, Any]) -> np.ndarray | None:
    """The closed 3-D polyline round a surface, chained from its lines (``None`` if they do not close)."""
    ends = {}
    for u, v, key, d in G.edges(keys=True, data=True):
        if key in surface.get("lines", []):
            r = np.asarray(d.get("r", []), dtype=float)
            if r.ndim == 2 and r.shape[0] >= 2 and r.shape[1] >= 3:
                ends[key] = (int(d["start"]), int(d["end"]), r[:, :3])
    if len(ends) < 2:
        return None
    key0 = next(iter(ends))
    first, node, loop = ends[key0][0], ends[key0][1], [ends[key0][2]]
    used = {key0}
    while node != first or len(used) < len(ends):
        nxt = next((k for k, (a, b, _) in ends.items() if k not in used and node in (a, b)), None)
        if nxt is None:
            return None
        a, b, r = ends[nxt]
        loop.append(r if a == node else r[::-1])
        node = b if a == node else a
        used.add(nxt)
        if node == first and len(used) < len(ends):
            return None
    return np.vstack(loop)


def _cap(rim: np.ndarray, piece: np.ndarray, below: bool) -> np.ndarray | None:
    """The part of ``rim`` beyond the end slice ``piece`` (below or above it), oriented like the piece."""
    z_end = float(piece[0, 2])
    mask = rim[:, 2] < z_end if below else rim[:, 2] > z_end
    if not mask.any():
        return None
    n = len(rim)
    if mask.all():
        return rim
    # cyclic runs of rim points beyond the slice, each widened by one point on either side
    start = int(np.argmin(mask))  # a point inside the slice: runs do not wrap past it
    runs, cur = [], []
    for k in range(n):
        i = (start + k) % n
        if mask[i]:
            cur.append(i)
        elif cur:
            runs.append(cur)
            cur = []
    if cur:
        runs.append(cur)

    def widen(run: list[int]) -> np.ndarray:
        return rim[[(run[0] - 1) % n] + run + [(run[-1] + 1) % n]]

    def cost(arc: np.ndarray) -> float:
        return min(float(np.linalg.norm(arc[0] - piece[0]) + np.linalg.norm(arc[-1] - piece[-1])),
                   float(np.linalg.norm(arc[-1] - piece[0]) + np.linalg.norm(arc[0] - piece[-1])))

    arc = min((widen(r) for r in runs), key=cost)
    if np.linalg.norm(arc[-1] - piece[0]) + np.linalg.norm(arc[0] - piece[-1]) < \
            np.linalg.norm(arc[0] - piece[0]) + np.linalg.norm(arc[-1] - piece[-1]):
        arc = arc[::-1]
    return arc


def _strip(a: np.ndarray, b: np.ndarray) -> list[np.ndarray]:
    """Quads between two polylines with the same number of points."""
    return [np.array([a[k], a[k + 1], b[k + 1], b[k]]) for k in range(len(a) - 1)]


def _mesh(pieces: list[tuple[float, np.ndarray]], corners: list[np.ndarray], rim: np.ndarray | None = None) -> list[np.ndarray]:
    """Quads between consecutive slices of one surface, and caps beyond the end slices.

    A cap joins the end slice to the part of the surface's ``rim`` (its lines)
    beyond it; without a rim, it is a fan to the farthest corner beyond.
    """
    polys: list[np.ndarray] = []
    if not pieces:
        return polys
    levels: dict[float, list[np.ndarray]] = {}
    for z, xy in pieces:
        levels.setdefault(z, []).append(np.column_stack([_resample(xy, _RESAMPLE), np.full(_RESAMPLE, z)]))
    zs = sorted(levels)
    for za, zb in zip(zs[:-1], zs[1:]):
        for a in levels[za]:
            # the piece above nearest to this one (a surface can be cut in more than one arc)
            b = min(levels[zb], key=lambda q: float(np.linalg.norm(q[:, :2].mean(0) - a[:, :2].mean(0))))
            polys += _strip(a, b)
    for z_end, below in ((zs[0], True), (zs[-1], False)):
        for a in levels[z_end]:
            arc = _cap(rim, a, below) if rim is not None else None
            if arc is not None:
                polys += _strip(a, _resample(arc, _RESAMPLE))
                continue
            beyond = [c for c in corners if (c[2] < z_end if below else c[2] > z_end)]
            if beyond:
                apex = (min if below else max)(beyond, key=lambda c: c[2])
                polys += [np.array([a[k], a[k + 1], apex]) for k in range(_RESAMPLE - 1)]
    return polys


def _eye(elev: float, azim: float) -> np.ndarray:
    """Unit vector from the scene towards the viewer of a 3-D axes at ``elev``/``azim`` (degrees)."""
    e, a = math.radians(elev), math.radians(azim)
    return np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])


def _runs(mask: np.ndarray) -> list[tuple[int, int, bool]]:
    """Maximal runs ``(first, last, value)`` of a boolean array, sharing their end indices."""
    out, start = [], 0
    for k in range(1, len(mask) + 1):
        if k == len(mask) or mask[k] != mask[start]:
            out.append((start, min(k, len(mask) - 1), bool(mask[start])))
            start = k
    return out


def _draw_view(G: nx.MultiGraph, ax: Any, contours: list[dict[str, Any]], elev: float, azim: float,
               fontsize: float, show_labels: bool) -> None:
    # lines and points over the surfaces, as in a drawing (no depth sorting between artists);
    # the parts of lines and points on the far side of the z axis are drawn dashed / pale
    ax.computed_zorder = False
    nodes = dict(G.nodes(data=True))
    surfaces = list(G.graph.get("surfaces", []))
    pieces = _surface_pieces(G, contours)
    xyz = np.array([nodes[n]["r"][:3] for n in nodes if len(nodes[n].get("r", [])) >= 3]).reshape(-1, 3)
    centre = xyz.mean(axis=0) if len(xyz) else np.zeros(3)
    span = float(np.max(np.ptp(xyz, axis=0))) if len(xyz) > 1 else 1.0
    eye = _eye(elev, azim)
    eye_h = np.array([eye[0], eye[1], 0.0])
    eye_h = eye_h / (np.linalg.norm(eye_h) or 1.0)

    def front(r: np.ndarray) -> np.ndarray:
        """On the viewer's side of the vertical plane through the z axis (a hull-like body)."""
        return (r[..., :2] - centre[:2]) @ eye_h[:2] >= -1e-6 * span

    count = {"upper": 0, "lower": 0}
    polys: list[np.ndarray] = []
    colors_: list[str] = []
    z_all = [z for ps in pieces.values() for z, _ in ps]
    min_gap = 0.015 * ((max(z_all) - min(z_all)) if z_all else 1.0)
    for s in surfaces:
        kind = s.get("kind", "upper")
        colors = _SURFACE_COLORS.get(kind, _SURFACE_COLORS["upper"])
        color = colors[count.setdefault(kind, 0) % len(colors)]
        count[kind] += 1
        mine = pieces.get(str(s.get("active", "")), [])
        corners = [np.asarray(nodes[p]["r"], float) for p in s.get("points", []) if p in nodes]
        mesh = _mesh(mine, corners, _rim(G, s))
        polys += mesh
        colors_ += [color] * len(mesh)
        last = -math.inf
        for z, xy in mine:  # contour lines, thinned where the slices crowd
            if z - last >= min_gap:
                ax.plot(xy[:, 0], xy[:, 1], np.full(len(xy), z), color=color, lw=0.6, alpha=0.9, zorder=2)
                last = z
    if polys:
        # one collection, so matplotlib depth-sorts the faces of all surfaces together
        ax.add_collection3d(Poly3DCollection(polys, facecolors=colors_, edgecolor="none", alpha=0.5, gid="surfaces",
                                             zorder=1))
    for _, _, key, d in G.edges(keys=True, data=True):
        r = np.asarray(d.get("r", []), dtype=float)
        if r.ndim != 2 or r.shape[0] < 2 or r.shape[1] < 3:
            continue
        color = LINE_COLORS.get(d.get("kind", ""), "0.3")
        for i, j, seen in _runs(front(r)):
            seg = r[i:j + 1]
            style = dict(lw=2.6, ls="-", alpha=1.0, zorder=4) if seen else dict(lw=1.4, ls=(0, (4, 2)), alpha=0.7, zorder=3)
            ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=color, solid_capstyle="round", gid=f"line-{key}", **style)
    if len(xyz):
        seen = front(xyz)
        ax.scatter(xyz[seen, 0], xyz[seen, 1], xyz[seen, 2], color="k", s=24, depthshade=False, zorder=5)
        ax.scatter(xyz[~seen, 0], xyz[~seen, 1], xyz[~seen, 2], color="0.45", s=16, depthshade=False, zorder=3)
    ax.view_init(elev=elev, azim=azim)
    _equal_aspect(ax, G, xyz)
    if show_labels and len(xyz):
        _label_points(G, ax, nodes, front, centre, fontsize)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.tick_params(labelsize=fontsize - 1)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_pane_color((0.97, 0.97, 0.97, 1.0))
        axis._axinfo["grid"]["linewidth"] = 0.4


def _label_points(G: nx.MultiGraph, ax: Any, nodes: dict[Any, dict[str, Any]], front: Any, centre: np.ndarray,
                  fontsize: float) -> None:
    """``"B (0 1 - - 1 0)"`` next to each point, placed in screen space (after the view is set).

    Side points are labeled outwards from the projected z axis, the top
    above and the bottom below; labels of points that nearly coincide on
    screen are stacked one line apart.
    """
    M = ax.get_proj()
    keys = [n for n in nodes if len(nodes[n].get("r", [])) >= 3]
    xyz = np.array([nodes[n]["r"][:3] for n in keys], dtype=float)
    px, py, _ = proj3d.proj_transform(xyz[:, 0], xyz[:, 1], xyz[:, 2], M)
    screen = np.column_stack([px, py])
    cx, cy, _ = proj3d.proj_transform(np.array([centre[0]]), np.array([centre[1]]), np.array([centre[2]]), M)
    c2 = np.array([float(cx[0]), float(cy[0])])
    span = float(np.max(np.ptp(screen, axis=0))) if len(screen) > 1 else 1.0
    axis_tol = 1e-6 * max(1.0, float(np.max(np.abs(xyz))))
    placed: list[tuple[np.ndarray, float]] = []
    for k, n in enumerate(keys):
        d, r = nodes[n], xyz[k]
        on_axis = float(np.hypot(r[0] - centre[0], r[1] - centre[1])) <= axis_tol
        if on_axis:
            direction = np.array([0.0, 1.0 if r[2] > centre[2] else -1.0])
        else:
            direction = screen[k] - c2
            direction = direction / (float(np.linalg.norm(direction)) or 1.0)
        ox, oy = 9.0 * direction
        up = oy >= 0
        stack = sum(1 for q, _ in placed if float(np.linalg.norm(q - screen[k])) < 0.04 * span)
        placed.append((screen[k], oy))
        oy += (1.0 if up else -1.0) * 1.5 * fontsize * stack
        ha = "left" if direction[0] > 0.35 else "right" if direction[0] < -0.35 else "center"
        va = "bottom" if direction[1] > 0.35 or stack and up else "top" if direction[1] < -0.35 or stack else "center"
        text = f"{d.get('name', '')} {short_label(str(d.get('label', '')), G)}".strip()
        ax.annotate(text, xy=(float(screen[k, 0]), float(screen[k, 1])), xytext=(float(ox), float(oy)),
                    textcoords="offset points", ha=ha, va=va, fontsize=fontsize, zorder=10,
                    color="k" if bool(front(r)) else "0.35",
                    bbox=dict(boxstyle="round,pad=0.12", fc="white", ec="none", alpha=0.7))


def _equal_aspect(ax: Any, G: nx.MultiGraph, xyz: np.ndarray) -> None:
    pts = [xyz] if len(xyz) else []
    for _, _, d in G.edges(data=True):
        r = np.asarray(d.get("r", []), dtype=float)
        if r.ndim == 2 and r.shape[0] and r.shape[1] >= 3:
            pts.append(r[:, :3])
    if not pts:
        return
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.04 * float(np.max(hi - lo) or 1.0)
    lo, hi = lo - pad, hi + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(float(x) for x in (hi - lo)), zoom=0.95)


def _default_title(G: nx.MultiGraph) -> str:
    g = G.graph
    vol = g.get("volume")
    vol_text = f"volume = {vol:.5g}" if isinstance(vol, (int, float)) and math.isfinite(vol) else "volume not computed"
    return (f"{g.get('mechanism', '')}: {g.get('workspace', '')} workspace A{g.get('label_suffix', '').strip()}\n"
            f"{vol_text}, z = {g.get('z_min', float('nan')):.4f} .. {g.get('z_max', float('nan')):.4f}")


def _legend_handles(G: nx.MultiGraph, with_surfaces: bool) -> list[Any]:
    kinds = {d.get("kind") for _, _, d in G.edges(data=True)}
    names = {"upper": "upper convex line (legs at max)", "lower": "lower concave line (legs at min)",
             "level": "level line (one max, one min)"}
    handles: list[Any] = [Line2D([], [], color=LINE_COLORS[k], lw=2.6, label=names[k]) for k in names if k in kinds]
    handles.append(Line2D([], [], color="0.3", lw=1.4, ls=(0, (4, 2)), alpha=0.7, label="far side of the z axis"))
    handles.append(Line2D([], [], ls="none", marker="o", color="k", ms=5, label="bifurcation point"))
    if with_surfaces:
        handles.append(Patch(facecolor=_SURFACE_COLORS["upper"][0], alpha=0.6, label="upper (convex) surface: a leg at max"))
        handles.append(Patch(facecolor=_SURFACE_COLORS["lower"][0], alpha=0.6, label="lower (concave) surface: a leg at min"))
    return handles


def plot_spatial(
    G_or_smap: Any,
    *,
    contours: list[dict[str, Any]] | bool | None = None,
    ax: Any = None,
    title: str | None = None,
    views: tuple[tuple[str, float, float], ...] = VIEWS,
    show_labels: bool = True,
    fontsize: float = 7.0,
) -> Figure:
    """Draw a 3-D workspace: its bifurcation lines, points and (from slice contours) surfaces.

    Parameters
    ----------
    G_or_smap : networkx.MultiGraph or tracer.maps.spatial.SpatialMap
        A graph from :func:`graphs.spatial.build_spatial_graph` (or read from a
        file), or the map itself (it is converted first).
    contours : list, bool or None, optional
        Slice contours in the graph's ``contours`` format; ``None`` takes the
        graph's own, ``False`` draws no surfaces.
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D, optional
        Draw one view into these axes (at their current ``elev``/``azim``
        unless ``views`` is given explicitly); by default a new figure holds
        the two views of Fig. 4.1 side by side.
    title : str, optional
        Figure title; defaults to mechanism, workspace, volume and z range.
    views : tuple of (title, elev, azim)
        The views drawn on a new figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    G = _as_graph(G_or_smap)
    if contours is None or contours is True:
        cont = list(G.graph.get("contours") or [])
    elif contours is False:
        cont = []
    else:
        cont = list(contours)
    with_surfaces = bool(cont)
    if ax is not None:
        fig = ax.get_figure()
        elev, azim = (views[0][1], views[0][2]) if views is not VIEWS else (ax.elev, ax.azim)
        _draw_view(G, ax, cont, elev, azim, fontsize, show_labels)
        ax.set_title(_default_title(G) if title is None else title, fontsize=fontsize + 2)
        return fig
    fig = Figure(figsize=(7.2 * len(views), 7.4), layout="constrained")
    FigureCanvasAgg(fig)
    for k, (name, elev, azim) in enumerate(views):
        a = fig.add_subplot(1, len(views), k + 1, projection="3d")
        _draw_view(G, a, cont, elev, azim, fontsize, show_labels)
        a.set_title(name, fontsize=fontsize + 3)
    fig.suptitle(_default_title(G) if title is None else title, fontsize=fontsize + 4)
    fig.legend(handles=_legend_handles(G, with_surfaces), loc="lower center", ncol=3, fontsize=fontsize + 1,
               frameon=False)
    return fig


def save_spatial_plot(G_or_smap: Any, path: str | os.PathLike[str], *, dpi: float = 150.0, **kw: Any) -> Figure:
    """:func:`plot_spatial` and save; the format follows the extension (``.png``, ``.svg``, ``.pdf``)."""
    fig = plot_spatial(G_or_smap, **kw)
    fig.savefig(path, dpi=dpi)
    return fig
