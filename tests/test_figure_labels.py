"""2-D label layout: no two label boxes overlap, and no label covers a curve it does not belong to.

Checked on the drawn figures (matplotlib's text extents after drawing) of the
serial 3R arm, the standard planar Stewart platform and the modified platform
(l3 in [1, 3]); the curve check uses the drawn lines' own vertices, densified,
independently of the layout's raster.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.text import Text

import graphs
from graphs.layout import label_boxes, overlapping_pairs
from tracer.maps.workspace import map_workspace
from tracer.mechanisms import get_mechanism

CASES = {
    "serial-3r": ("serial-3r", None),
    "planar-stewart": ("planar-stewart", None),
    "modified": ("planar-stewart", ([math.sqrt(2), math.sqrt(2), 1.0], [2.0, 2.0, 3.0])),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    name, limits = CASES[request.param]
    mech = get_mechanism(name) if limits is None else get_mechanism(name, lo=np.array(limits[0]), hi=np.array(limits[1]))
    G = graphs.build_graph(map_workspace(mech))
    fig = graphs.plot_workspace(G)
    fig.canvas.draw()
    return request.param, G, fig


def _label_legend(ax):
    return next((a for a in ax.get_children() if a.get_gid() == "label-legend"), None)


def _texts(G):
    """Label text -> keys of the curves it belongs to."""
    from graphs._figure import short_label

    out = {}
    incident = {}
    for u, v, key in G.edges(keys=True):
        incident.setdefault(u, set()).add(key)
        incident.setdefault(v, set()).add(key)
    for n, d in G.nodes(data=True):
        out[" ".join(x for x in (d.get("name", ""), short_label(str(d.get("label", "")), G)) if x)] = incident.get(n, set())
    for _, _, key, d in G.edges(keys=True, data=True):
        out[" ".join(x for x in (d.get("name", ""), short_label(str(d.get("label", "")), G)) if x)] = {key}
    return out


def test_no_two_labels_overlap(case):
    name, G, fig = case
    ax = fig.axes[0]
    texts = [t for t in ax.texts]
    boxes = label_boxes(texts)
    assert len(texts) > 10
    assert overlapping_pairs(boxes) == []  # exactly zero overlapping label boxes (text and bbox patch)
    frame = ax.get_window_extent()
    for b in boxes:  # every label inside the axes
        assert frame.x0 - 0.5 <= b.x0 and b.x1 <= frame.x1 + 0.5 and frame.y0 - 0.5 <= b.y0 and b.y1 <= frame.y1 + 0.5


def test_every_label_is_placed_or_numbered(case):
    name, G, fig = case
    ax = fig.axes[0]
    wanted = {t for t in _texts(G) if t}
    placed = {t.get_text() for t in ax.texts}
    legend = _label_legend(ax)
    rows = [t.get_text() for t in legend.get_texts()] if legend is not None else []
    numbered = {r.split("  ", 1)[1].replace(" (not marked)", "") for r in rows}
    assert wanted <= placed | numbered and not (placed & numbered)
    badges = {t.get_text() for t in ax.texts if t.get_text().isdigit()}
    assert badges <= {r.split("  ", 1)[0] for r in rows}
    if name != "serial-3r":
        assert rows == []  # the planar platforms' figures have room for every label


def test_labels_do_not_cover_foreign_curves(case):
    name, G, fig = case
    ax = fig.axes[0]
    owners = _texts(G)
    renderer = fig.canvas.get_renderer()
    curves = {}
    for line in ax.lines:
        gid = line.get_gid() or ""
        if gid.startswith("curve-"):
            xy = np.column_stack([line.get_xdata(), line.get_ydata()]).astype(float)
            d = ax.transData.transform(xy)
            dense = [d[:1]] + [a + (b - a) * np.linspace(0, 1, max(2, int(np.hypot(*(b - a))) + 1))[1:, None]
                               for a, b in zip(d[:-1], d[1:])]
            curves[int(gid.split("-", 1)[1])] = np.vstack(dense)
    bad = []
    for t in ax.texts:
        if t.get_text().isdigit():
            continue
        box = Text.get_window_extent(t, renderer)
        for key, pts in curves.items():
            if key in owners.get(t.get_text(), set()):
                continue
            inside = (pts[:, 0] > box.x0) & (pts[:, 0] < box.x1) & (pts[:, 1] > box.y0) & (pts[:, 1] < box.y1)
            if inside.any():
                bad.append((t.get_text(), key))
    assert bad == []


def test_label_modes():
    G = graphs.build_graph(graphs.square_map())
    texts = lambda mode: sorted(t.get_text() for t in graphs.plot_workspace(G, labels=mode).axes[0].texts)  # noqa: E731
    assert texts("none") == []
    assert texts("points") == ["A (1 1 1)", "B (1 0 1)", "C (0 0 1)", "D (0 1 1)", "a (0.25 0 1)", "b (0.25 1 1)"]
    assert texts("boundary") == ["A (1 1 1)", "AB [1 - 1]", "B (1 0 1)", "BC [- 0 1]", "C (0 0 1)", "CD [0 - 1]",
                                 "D (0 1 1)", "DA [- 1 1]", "a (0.25 0 1)", "b (0.25 1 1)"]  # a, b lie on the boundary
    assert len(texts("all")) == 11
    with pytest.raises(ValueError, match="labels='some'"):
        graphs.plot_workspace(G, labels="some")


def test_crowded_labels_go_to_a_numbered_legend():
    """Forty labels on one point: some are numbered, and still no two boxes overlap."""
    from graphs._figure import new_axes
    from graphs.layout import LabelLayout, LabelRequest, freeze_layout

    fig, ax = new_axes(None, (3.0, 2.0))
    ax.plot([0, 1], [0, 1], gid="curve-0")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    freeze_layout(ax)
    layout = LabelLayout(ax, [(0, np.array([[0.0, 0.0], [1.0, 1.0]]), 1.0)], [((0.5, 0.5), 3.0)])
    for k in range(40):
        layout.add(LabelRequest(f"label number {k}", (0.5, 0.5), direction=(1.0, 0.0)))
    placed = layout.finish()
    assert 0 < len(layout.legend_rows) < 40
    assert overlapping_pairs(label_boxes(placed)) == []


def test_dextrous_figure_labels_do_not_overlap():
    """The dextrous set A[(-10°) - (10°)] (Fig. 2.14): corners and pieces labeled, no two boxes overlapping."""
    from tracer.maps.dextrous import map_dextrous

    res = map_dextrous(get_mechanism("planar-stewart"), (math.radians(-10.0), math.radians(10.0)))
    G = graphs.build_graph(res.to_workspace_map())
    fixed = [graphs.build_graph(res.fixed[k]) for k in ("min", "max")]
    ax = graphs.plot_dextrous(G, fixed).axes[0]
    texts = [t.get_text() for t in ax.texts]
    assert {p["label"] for p in G.graph["task"]["pieces"]} <= set(texts)
    assert {f"{d['name']} {d['label'].split(' phi')[0]}" for _, d in G.nodes(data=True)} <= set(texts)
    assert overlapping_pairs(label_boxes(ax.texts)) == []
