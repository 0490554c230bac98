"""The HTML views in a real browser: headless Chromium (Debian's package) driven by Playwright.

Each kind of file -- a planar map, a 3-D map and a dextrous set -- is opened
from disk with the network off; the page must render with no JavaScript
error, its screenshot (``out/html_*.png``) must not be blank, and the hover
text of a known point must hold its label: on the 2-D views plotly's own
hover is triggered (``Plotly.Fx.hover``) and the hover layer read; on the 3-D
view (WebGL, where ``Fx.hover`` does not apply) the figure's data is read back
from the page.

Without a local Chromium (or Playwright) the tests skip; with
``TRACER_REQUIRE_BROWSER=1`` (set by ``.ci/run``) they fail instead.
"""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

import graphs
from graphs.spatial import build_spatial_graph
from tracer.maps.dextrous import map_dextrous
from tracer.maps.spatial import map_spatial
from tracer.maps.workspace import map_workspace
from tracer.mechanisms import get_mechanism
from tracer.tasks.task import FixedIntermediate

OUT = Path(__file__).resolve().parents[1] / "out"
REQUIRED = os.environ.get("TRACER_REQUIRE_BROWSER", "") not in ("", "0")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
TIMEOUT_MS = 180_000  # a generous bound for a loaded 2-core machine; nothing is timed


def _chromium() -> str | None:
    for cand in (os.environ.get("TRACER_CHROMIUM"), shutil.which("chromium"), "/usr/bin/chromium"):
        if cand and os.path.exists(cand):
            return cand
    return None


def _unavailable(reason: str) -> None:
    if REQUIRED:
        pytest.fail(f"{reason} (TRACER_REQUIRE_BROWSER is set)")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def browser():
    exe = _chromium()
    if exe is None:
        _unavailable("no Chromium found (apt-get install chromium, or set TRACER_CHROMIUM)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("Playwright for Python is not installed (pip install playwright)")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


@pytest.fixture(scope="module")
def html_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("html")
    planar = graphs.build_graph(map_workspace(get_mechanism("planar-stewart")))
    graphs.save_html(planar, d / "planar.html")
    smap = map_spatial(FixedIntermediate(get_mechanism("stewart-6-3"), [0.0, 0.0, 0.0]), volume=True, gauss_nodes=2,
                       slice_tolerance=1e-3)
    spatial = build_spatial_graph(smap)
    graphs.save_html(spatial, d / "spatial.html")
    res = map_dextrous(get_mechanism("planar-stewart"), (math.radians(-10.0), math.radians(10.0)))
    dextrous = graphs.build_graph(res.to_workspace_map())
    fixed = [graphs.build_graph(res.fixed[k]) for k in ("min", "max") if k in res.fixed]
    graphs.save_html(dextrous, d / "dextrous.html", fixed=fixed)
    return {"planar": (d / "planar.html", planar), "spatial": (d / "spatial.html", spatial),
            "dextrous": (d / "dextrous.html", dextrous)}


def _open(browser, path: Path):
    page = browser.new_page(viewport={"width": 1100, "height": 800})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(f"pageerror: {e}"))
    page.on("console", lambda m: errors.append(f"console: {m.text}") if m.type == "error" else None)
    # no network: any request other than the file itself fails the test
    requests: list[str] = []
    page.route("**/*", lambda route: (requests.append(route.request.url), route.abort())
               if not route.request.url.startswith("file://") else route.continue_())
    page.goto(path.as_uri(), timeout=TIMEOUT_MS)
    page.wait_for_function(
        "() => { const g = document.getElementById('workspace'); return g && g._fullLayout && g.data && g.data.length"
        " && document.querySelector('.main-svg'); }", timeout=TIMEOUT_MS)
    page.wait_for_timeout(1000)
    return page, errors, requests


def _not_blank(png: Path) -> tuple[float, int]:
    from PIL import Image

    img = np.asarray(Image.open(png).convert("RGB")).reshape(-1, 3).astype(int)
    ink = float(np.mean(np.any(img < 235, axis=1)))
    colours = len(np.unique(img[:: 7], axis=0))
    return ink, colours


def _shot(page, name: str) -> Path:
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / f"html_{name}.png"
    page.screenshot(path=str(path))
    ink, colours = _not_blank(path)
    assert ink > 0.03 and colours > 30, f"{path.name} looks blank: {ink:.3f} of the pixels inked, {colours} colours"
    return path


_HOVER_2D = """([label]) => {
    const gd = document.getElementById('workspace');
    for (let i = 0; i < gd.data.length; i++) {
        const t = gd.data[i];
        if (!t.meta || t.meta.kind !== 'points' || !t.hovertext) continue;
        const j = t.hovertext.findIndex(h => h.includes(label));
        if (j >= 0) { Plotly.Fx.hover(gd, [{curveNumber: i, pointNumber: j}]); return [i, j]; }
    }
    return null;
}"""


def _hover_2d(page, label: str) -> str:
    hit = page.evaluate(_HOVER_2D, [label])
    assert hit is not None, f"no point labeled {label!r} in the figure's data"
    page.wait_for_function("() => document.querySelector('.hoverlayer') && "
                           "document.querySelector('.hoverlayer').textContent.length > 0", timeout=TIMEOUT_MS)
    return page.evaluate("() => document.querySelector('.hoverlayer').textContent")


def test_planar_map_in_chromium(browser, html_files):
    path, G = html_files["planar"]
    page, errors, requests = _open(browser, path)
    _shot(page, "planar")
    text = _hover_2d(page, "A (1 1 1)")
    page.screenshot(path=str(OUT / "html_planar_hover.png"))
    assert "A (1 1 1)" in text and "leg lengths" in text and "orientation: phi" in text
    A = next(d for _, d in G.nodes(data=True) if d["name"] == "A")
    assert f"x = {A['r'][0]:.5g}" in text  # the coordinates of A, as stored in the graph
    kinds = page.evaluate("() => [...new Set(document.getElementById('workspace').data.map(t => t.meta && t.meta.kind))]")
    assert {"boundary", "interior", "points"} <= set(kinds)
    assert page.evaluate("() => document.getElementById('workspace').layout.shapes[0].fillrule") == "evenodd"
    assert errors == [] and requests == []
    page.close()


def test_spatial_map_in_chromium(browser, html_files):
    path, G = html_files["spatial"]
    page, errors, requests = _open(browser, path)
    _shot(page, "spatial")
    data = page.evaluate("""() => document.getElementById('workspace').data.map(t => ({
        type: t.type, kind: t.meta && t.meta.kind, name: t.name, hover: t.hovertext}))""")
    meshes = [t for t in data if t["type"] == "mesh3d"]
    assert len(meshes) == len(G.graph["surfaces"]) == 12
    assert {t["name"] for t in meshes} == {f"l{k} at {s}" for k in range(1, 7) for s in ("min", "max")}
    top = next(t for t in meshes if t["name"] == "l1 at max")
    hi = G.graph["limits"]["max"][0]
    assert f"leg length l1 = {hi:.5g}" in top["hover"] and "orientation: alpha = 0.000°" in top["hover"]
    points = next(t for t in data if t["kind"] == "points")
    hover = next(h for h in points["hover"] if h.startswith("<b>B "))
    assert "(0 1 - - 1 0)" in hover and "leg lengths: l1 = " in hover and "orientation: alpha = 0.000°" in hover
    assert sum(t["kind"] == "line" for t in data) == G.number_of_edges() == 18
    assert errors == [] and requests == []
    page.close()


def test_dextrous_set_in_chromium(browser, html_files):
    path, G = html_files["dextrous"]
    page, errors, requests = _open(browser, path)
    _shot(page, "dextrous")
    A = next(d for _, d in G.nodes(data=True) if d["name"] == "A")
    text = _hover_2d(page, f"A {A['label'].split(' phi')[0]}")
    assert A["label"].split(" phi")[0] in text and "leg lengths" in text
    pieces = page.evaluate("() => document.getElementById('workspace').data.filter(t => t.meta && t.meta.kind === 'piece')"
                           ".map(t => t.meta.label)")
    assert sorted(pieces) == sorted(p["label"] for p in G.graph["task"]["pieces"])
    assert errors == [] and requests == []
    page.close()


def test_missing_browser_skips_locally_and_fails_on_ci(monkeypatch):
    """The reason is said either way; TRACER_REQUIRE_BROWSER turns the skip into a failure."""
    import sys

    module = sys.modules[__name__]
    monkeypatch.setattr(module, "REQUIRED", False)
    with pytest.raises(pytest.skip.Exception, match="no Chromium found"):
        _unavailable("no Chromium found (apt-get install chromium, or set TRACER_CHROMIUM)")
    monkeypatch.setattr(module, "REQUIRED", True)
    with pytest.raises(pytest.fail.Exception, match="TRACER_REQUIRE_BROWSER is set"):
        _unavailable("no Chromium found")
