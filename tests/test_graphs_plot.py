"""Plots: a real PNG, the expected artists, labels, legend and overlap shading."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import matplotlib.image as mpimg
import networkx as nx
import numpy as np
import pytest
from matplotlib.figure import Figure

from graphs import build_graph, plot_workspace, plot_workspaces, save_plot, square_map


def _shifted(G: nx.MultiGraph, dx: float, dy: float) -> nx.MultiGraph:
    H = G.copy()
    H.graph = {**G.graph, "label_suffix": " phi = 10°"}
    for _, d in H.nodes(data=True):
        d["r"] = [d["r"][0] + dx, d["r"][1] + dy]
    for *_, d in H.edges(keys=True, data=True):
        d["r"] = [[x + dx, y + dy] for x, y in d["r"]]
    return H


def _pixel(fig: Figure, x: float, y: float) -> np.ndarray:
    buf = np.asarray(fig.canvas.buffer_rgba())
    px, py = fig.axes[0].transData.transform((x, y))
    return buf[int(round(buf.shape[0] - py)), int(round(px)), :3].astype(int)


def test_save_plot_writes_png(tmp_path: Path) -> None:
    path = tmp_path / "square.png"
    fig = save_plot(build_graph(square_map()), path, dpi=100)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 15_000
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 400 and img.shape[1] > 500
    assert len(np.unique(img.reshape(-1, img.shape[2]), axis=0)) > 20  # not a blank canvas
    assert isinstance(fig, Figure)


def test_plot_artists_and_text() -> None:
    G = build_graph(square_map(suffix=" phi = 0°"))
    ax = plot_workspace(G).axes[0]
    # 5 curves + bifurcation points + transition points + radiating point
    assert len(ax.lines) == 8
    curves = {ln.get_gid(): ln for ln in ax.lines}
    assert curves["curve-0"].get_linewidth() == 2.4 and curves["curve-0"].get_linestyle() == "-"
    assert curves["curve-4"].get_linewidth() == 1.2 and curves["curve-4"].get_linestyle() == "--"
    assert len(curves["points-bifurcation"].get_xdata()) == 4
    assert curves["points-transition"].get_markerfacecolor() == "white"
    assert curves["radiating-point"].get_marker() == "x"
    texts = {t.get_text(): t for t in ax.texts}
    assert {"A (1 1 1)", "B (1 0 1)", "a (0.25 0 1)", "AB [1 - 1]", "DA [- 1 1]", "ab [0.25 - -]"} <= set(texts)
    assert len(ax.texts) == 6 + 5
    assert texts["DA [- 1 1]"].xyann == pytest.approx((0.0, 10.0))  # outward normal (0, 1)
    assert texts["AB [1 - 1]"].xyann == pytest.approx((10.0, 0.0))
    assert texts["A (1 1 1)"].xyann[0] > 0 and texts["A (1 1 1)"].xyann[1] > 0  # away from the centre
    assert ax.get_title() == "square: accessible phi = 0°, area = 1"
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x", "y") and ax.get_aspect() == 1.0
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == ["boundary curve", "interior curve", "bifurcation point", "transition point", "radiating point"]


def test_plot_options_and_given_axes() -> None:
    G = build_graph(square_map())
    fig = Figure()
    ax = fig.add_subplot(1, 1, 1)
    assert plot_workspace(G, ax, show_labels=False, title="mine") is fig
    assert len(ax.texts) == 0 and ax.get_title() == "mine" and len(ax.lines) == 8


def test_plot_end_nodes_and_output_names() -> None:
    m = square_map()
    m.curves[4].end = None
    m.task = {"workspace": "w", "output_names": ["rho", "z"]}
    ax = plot_workspace(build_graph(m)).axes[0]
    assert len(ax.lines) == 9  # + the "other" point group
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("rho", "z")
    assert "degenerate / end" in [t.get_text() for t in ax.get_legend().get_texts()]


def test_plot_rejects_3d_outputs() -> None:
    G = build_graph(square_map(n=3))
    G.edges[0, 3, 0]["r"] = [[0.0, 0.0, 0.0]] * 3
    with pytest.raises(ValueError, match="2-D outputs"):
        plot_workspace(G)


def test_overlay_lines_patches_and_overlap_pixels(tmp_path: Path) -> None:
    a = build_graph(square_map())
    b = _shifted(a, 0.5, 0.5)
    fig = plot_workspaces([a, b], labels=["A[0°]", "A[10°]"], fill="overlap")
    ax = fig.axes[0]
    assert len(ax.lines) == 2 * (4 + 1) and len(ax.patches) == 1
    assert ax.patches[0].get_clip_path() is not None
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["A[0°]", "A[10°]", "A[0°] ∩ A[10°]"]
    fig.canvas.draw()
    inside_both, only_a, only_b = _pixel(fig, 0.77, 0.69), _pixel(fig, 0.17, 0.33), _pixel(fig, 1.33, 1.27)
    assert np.all(inside_both < 230) and np.ptp(inside_both) <= 2  # grey shade
    assert np.all(only_a > 245) and np.all(only_b > 245)  # white: no shade outside the overlap
    ax2 = plot_workspaces([a, b], fill="each", interior=True, show_points=False).axes[0]
    assert len(ax2.lines) == 2 * 5 and len(ax2.patches) == 2
    assert [t.get_text() for t in ax2.get_legend().get_texts()] == ["accessible", "accessible phi = 10°"]
    path = tmp_path / "overlay.svg"
    save_plot([a, b], path, fill="each")
    assert path.read_text(encoding="utf-8").lstrip().startswith("<?xml")


def test_overlay_errors() -> None:
    a = build_graph(square_map(n=3))
    with pytest.raises(ValueError, match="two graphs"):
        plot_workspaces([a, a, a], fill="overlap")
    with pytest.raises(ValueError, match="fill must be"):
        plot_workspaces([a], fill="all")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="1 labels for 2 graphs"):
        plot_workspaces([a, a], labels=["x"])
    m = square_map(n=3)
    m.boundary_status = "open"
    with pytest.raises(ValueError, match="not closed"):
        plot_workspaces([build_graph(m)], fill="each")


def test_no_display_and_no_pyplot(tmp_path: Path) -> None:
    code = (
        "import sys, graphs\n"
        f"graphs.save_plot(graphs.build_graph(graphs.square_map()), {str(tmp_path / 'p.png')!r})\n"
        "assert 'matplotlib.pyplot' not in sys.modules\n"
        "print('ok')\n"
    )
    env = {"PATH": "/usr/bin:/bin", "MPLBACKEND": "TkAgg", "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok" and (tmp_path / "p.png").stat().st_size > 10_000


def test_coincident_point_labels_are_stacked() -> None:
    m = square_map()
    m.points[5].r = m.points[4].r + [-1e-3, 1e-3]  # b almost on top of a (thesis: G and H)
    ax = plot_workspace(build_graph(m)).axes[0]
    texts = {t.get_text(): t for t in ax.texts}
    y1, y2 = texts["a (0.25 0 1)"].xyann[1], texts["b (0.25 1 1)"].xyann[1]
    assert y1 == pytest.approx(-7.0 * 0.5 / np.hypot(0.25, 0.5))  # 7 points away from the centre (0.5, 0.5)
    assert y2 == pytest.approx(y1 - 1.4 * 8.0, abs=0.02)  # one line lower
    assert texts["b (0.25 1 1)"].get_va() == "top"
