"""The command line as a user runs it."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

import graphs
from tracer_cli.main import main


def test_map_writes_graph_plot_and_summary(tmp_path, capsys):
    out_json, out_gml, out_png = tmp_path / "p.json", tmp_path / "p.graphml", tmp_path / "p.png"
    rc = main(["map", "planar-stewart", "--json", str(out_json), "--graphml", str(out_gml), "--plot", str(out_png)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "G (1 1 0)" in text and "H (0 0 1)" in text and "area 0.558" in text
    data = json.loads(out_json.read_text())
    assert data["graph"]["mechanism"] == "planar-stewart"
    assert data["graph"]["workspace"] == "accessible"
    assert data["graph"]["limits"]["min"] == pytest.approx([math.sqrt(2), math.sqrt(2), 1.0])
    assert data["graph"]["radiating_point"] == pytest.approx([0.99996, 1.374791], abs=5e-6)
    labels = sorted(n["label"] for n in data["nodes"])
    assert labels == sorted(f"({a} {b} {c})" for a in (0, 1) for b in (0, 1) for c in (0, 1))
    node = next(n for n in data["nodes"] if n["label"] == "(1 1 0)")
    assert node["kind"] == "bifurcation" and node["on_boundary"] is False
    assert node["u"] == pytest.approx([0.92857151, 1.3608971], abs=1e-7)
    assert node["w"] == pytest.approx([-0.38025119], abs=1e-7)
    assert len(node["v"]) == 3 and node["mode"] == "A+B-"
    edges = data["edges"]
    assert len(edges) == 12 and sum(e["on_boundary"] for e in edges) == 6
    e = next(e for e in edges if e["label"] == "[1 1 -]")
    assert len(e["u"]) == len(e["w"]) == len(e["v"]) > 10
    G = graphs.read_graphml(out_gml)
    assert G.graph["area"] == pytest.approx(data["graph"]["area"])
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_modified_limits_from_the_command_line(tmp_path, capsys):
    rc = main(["map", "planar-stewart", "--limits", "1.41421356,2", "1.41421356,2", "1,3", "--json", str(tmp_path / "m.json")])
    assert rc == 0
    data = json.loads((tmp_path / "m.json").read_text())
    assert data["graph"]["limits"]["max"] == [2.0, 2.0, 3.0]
    b = next(n for n in data["nodes"] if n["label"] == "(1 0 1)")
    assert b["on_boundary"] is False


@pytest.mark.parametrize(
    "args, needle",
    [
        (["map", "planar-stewart", "--limits", "2,1", "1.4,2", "1,1.7"], "min 2 is greater than max 1"),
        (["map", "planar-stewart", "--limits", "nan,2", "1.4,2", "1,1.7"], "NaN"),
        (["map", "planar-stewart", "--limits", "-1,2", "1.4,2", "1,1.7"], "must be positive"),
        (["map", "planar-stewart", "--limits", "1,2"], "expected 3 min,max pairs"),
        (["map", "planar-stewart", "--radiating-point", "5,5"], "radiating point [5.0, 5.0] is not reachable"),
        (["map", "hexapod"], "unknown mechanism 'hexapod'"),
    ],
)
def test_bad_input_gives_clear_error(args, needle, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert needle in err
    assert "Traceback" not in err


def test_help_and_module_entry_point():
    out = subprocess.run([sys.executable, "-m", "tracer_cli", "--help"], capture_output=True, text=True, check=True).stdout
    assert "map" in out and "workspace" in out
    out = subprocess.run([sys.executable, "-m", "tracer_cli", "map", "--help"], capture_output=True, text=True, check=True).stdout
    assert "--limits" in out and "--graphml" in out


def test_list(capsys):
    assert main(["list"]) == 0
    assert "planar-stewart" in capsys.readouterr().out.split()


def test_cli_fan_of_planes_gives_the_volume(tmp_path):
    """--fan: A[0°, 0°, 0°] from 8 planes over 120°; Richardson-extrapolated volume vs Gosselin's 317.8772371."""
    import json

    from tracer_cli.main import main

    out = tmp_path / "fan.json"
    assert main(["map", "stewart-6-3", "--fan", "8", "--orientation", "0,0,0", "--json", str(out),
                 "--plot", str(tmp_path / "fan.png"), "--html", str(tmp_path / "fan.html"), "-q"]) == 0
    page = (tmp_path / "fan.html").read_text(encoding="utf-8")
    assert "plane theta = 0.00\\u00b0" in page and "scatter3d" in page  # plotly's JSON escapes the degree sign
    data = json.loads(out.read_text())
    assert data["volume_extrapolated"] == pytest.approx(317.8772371, rel=1e-3)
    assert all(s == "" for s in data["statuses"]) and (tmp_path / "fan.png").stat().st_size > 10_000
    assert main(["map", "stewart-6-3", "--fan", "0"]) == 2


def test_cli_labels_and_html(tmp_path, capsys):
    """--labels chooses the labels of the PNG; --html writes a self-contained plotly page next to it."""
    from tracer_cli.main import main

    png, page = tmp_path / "p.png", tmp_path / "sub" / "p.html"
    assert main(["map", "planar-stewart", "--plot", str(png), "--html", str(page), "--labels", "points"]) == 0
    out = capsys.readouterr().out
    assert f"wrote {page}" in out and png.stat().st_size > 10_000
    text = page.read_text(encoding="utf-8")
    assert "A (1 1 1)" in text and "leg lengths: l1 = " in text and '<script src="http' not in text
    dex = tmp_path / "d.html"
    assert main(["map", "planar-stewart", "--dextrous", "-10:10", "--html", str(dex), "-q"]) == 0
    text = dex.read_text(encoding="utf-8")
    assert "A[-10\\u00b0], area" in text and "fixed-orientation piece" in text
    assert main(["map", "planar-stewart", "--labels", "some"]) == 2  # argparse's message names the choices
