"""Geometry files (TOML): the thesis's examples map as the built-ins, bad files exit 2 naming file, key
and value, ``--limits`` takes degrees for joint angles, and the ``tracer.mechanisms`` entry-point group."""

from __future__ import annotations

import json
import math
from importlib.metadata import EntryPoint
from pathlib import Path

import numpy as np
import pytest

import tracer.mechanisms as mechanisms
from tracer.base.errors import GeometryFileError, TracerError, UnknownMechanismError
from tracer.mechanisms import GoughStewart, PlanarParallel, PlanarSerial, get_mechanism, load_mechanism
from tracer_cli.main import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _graph(tmp_path: Path, *argv: str) -> dict:
    out = tmp_path / f"g{len(list(tmp_path.iterdir()))}.json"
    assert main(["map", *argv, "-q", "--json", str(out)]) == 0
    return json.loads(out.read_text())


def _labels(data: dict) -> list[str]:
    return sorted(str(n.get("label", "")) for n in data["nodes"])


def _edge_labels(data: dict) -> list[str]:
    return sorted(str(e.get("label", "")) for e in data["edges"])


def test_planar_stewart_file_gives_the_builtin_graph(tmp_path):
    ref = _graph(tmp_path, "planar-stewart")
    got = _graph(tmp_path, str(EXAMPLES / "planar_stewart.toml"))
    assert _labels(got) == _labels(ref) and _edge_labels(got) == _edge_labels(ref)
    assert got["graph"]["area"] == pytest.approx(ref["graph"]["area"], abs=1e-9)
    assert got["graph"]["mechanism"] == "planar-stewart"


def test_planar_stewart_file_with_limits_and_orientation(tmp_path):
    """Every flag works on a file: --limits (lengths) and --orientation (degrees)."""
    args = ("--limits", "1.41421356,2", "1.41421356,2", "1,3", "--orientation", "10")
    ref = _graph(tmp_path, "planar-stewart", *args)
    got = _graph(tmp_path, str(EXAMPLES / "planar_stewart.toml"), *args)
    assert _labels(got) == _labels(ref)
    assert got["graph"]["area"] == pytest.approx(ref["graph"]["area"], abs=1e-9)
    assert got["graph"]["limits"]["max"] == [2.0, 2.0, 3.0]


def test_serial_3r_file_gives_the_builtin_graph(tmp_path):
    ref = _graph(tmp_path, "serial-3r")
    got = _graph(tmp_path, str(EXAMPLES / "serial_3r.toml"))
    assert _labels(got) == _labels(ref)
    assert got["graph"]["area"] == pytest.approx(ref["graph"]["area"], abs=1e-9)


def test_stewart_6_3_file_gives_the_builtin_topology(tmp_path):
    """The 3-D run with --no-volume (the volume is compared in test_gough_stewart)."""
    args = ("--orientation", "0,0,0", "--no-volume")
    ref = _graph(tmp_path, "stewart-6-3", *args)
    got = _graph(tmp_path, str(EXAMPLES / "stewart_6_3.toml"), *args)
    assert _labels(got) == _labels(ref)
    assert len(got["edges"]) == len(ref["edges"])


def test_serial_limits_are_degrees_on_the_command_line(tmp_path):
    """``-60,60`` is the thesis's [-pi/3, pi/3] (eq. 2.13); files go through the same code."""
    for mech in ("serial-3r",):
        data = _graph(tmp_path, mech, "--limits", "-60,60", "-60,60", "-60,60", "--no-interior")
        assert data["graph"]["limits"]["min"] == pytest.approx([-math.pi / 3] * 3, abs=1e-15)
        assert data["graph"]["limits"]["max"] == pytest.approx([math.pi / 3] * 3, abs=1e-15)
        assert data["graph"]["area"] == pytest.approx(31.49751, abs=1e-4)


def test_own_examples_load_with_their_families():
    kinds = {"rpr_triangle": PlanarParallel, "hexapod_6_6": GoughStewart, "serial_4r": PlanarSerial}
    for stem, cls in kinds.items():
        m = get_mechanism(str(EXAMPLES / f"{stem}.toml"))
        assert isinstance(m, cls) and m.name == stem
        u_or_v, w = m.home()
        assert np.all(np.isfinite(u_or_v))
    hexa = load_mechanism(EXAMPLES / "hexapod_6_6.toml")
    assert len(hexa.constraint_names) == 12
    assert hexa.base[0] == pytest.approx([10 * math.cos(math.radians(-10)), 10 * math.sin(math.radians(-10)), 0.0])


PP = 'kind = "planar-parallel"\nbase = [[0, 0], [10, 0], [5, 12]]\nplatform = [[-1, 0], [1, 0], [0, 1.5]]\n'
LEGS = "legs = [[6, 10], [6, 10], [4, 8]]\n"
GS = ('kind = "gough-stewart"\nbase = { radius = 10, angles_deg = [-10, 10, 110, 130, 230, 250] }\n'
      'platform = { radius = 5, angles_deg = [-50, 50, 70, 170, 190, 290] }\n')


@pytest.mark.parametrize(
    "text, key, value, what",
    [
        (PP, "legs", "", "missing key 'legs'"),
        ('base = [[0, 0]]\n', "kind", "", "missing key 'kind'"),
        (PP.replace("[5, 12]]", "]").replace(", [10, 0]]", ", [10, 0]]") + LEGS, "base", "[[0, 0], [10, 0]]", "has 2 joints"),
        (GS + "legs = [[10, 16], [10, 16], [10, 16], [10, 16], [10, 16]]\n", "legs", "[[10, 16]", "has 5 legs"),
        (PP + "legs = [[6, 10], [10, 6], [4, 8]]\n", "legs", "[10, 6]", "min 10 > max 6"),
        (PP.replace("[5, 12]", '[5, "twelve"]') + LEGS, "base", "twelve", "not a finite number"),
        (PP + 'legs = [[6, 10], [6, true], [4, 8]]\n', "legs", "True", "not a finite number"),
        (PP.replace("[10, 0], [5, 12]", "[0, 0], [5, 12]").replace("[1, 0], [0, 1.5]", "[-1, 0], [0, 1.5]") + LEGS,
         "base", "[[0, 0], [0, 0], [5, 12]]", "coincident"),
        (PP.replace("planar-parallel", "hexapod") + LEGS, "kind", "'hexapod'", "is not a mechanism kind"),
        (PP + LEGS + "bsae = 1\n", "bsae", "1", "is not a key of a planar-parallel file"),
        ('kind = "planar-serial"\nlinks = [3, 2, 1]\njoint_limits_deg = [[-120, 120], [-120, 120]]\n',
         "joint_limits_deg", "[[-120, 120]", "has 2 joint limits"),
        ('kind = "planar-serial"\nlinks = [3, -2, 1]\njoint_limits_deg = [[-1, 1], [-1, 1], [-1, 1]]\n',
         "links", "[3, -2, 1]", "must be positive"),
        (GS + "legs = [[10, 16], [10, 16], [10, 16], [10, 16], [10, 16], [10, 16]]\nbase_max_deg = 200\n",
         "base_max_deg", "200", "(0, 180]"),
        (PP + LEGS + "home = [50, 0, 0]\n", "home", "50.0", "outside the limits"),
        ("kind = = 1\n", "", "", "not a valid TOML file"),
    ],
)
def test_bad_file_exits_2_naming_file_key_and_value(tmp_path, capsys, text, key, value, what):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(GeometryFileError) as info:
        load_mechanism(path)
    message = str(info.value)
    assert isinstance(info.value, TracerError)
    assert str(path) in message and what in message
    if key:
        assert key in message and value in message
    assert main(["map", str(path), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("tracer: error: ") and str(path) in err and what in err


def test_missing_file_is_a_clear_error(tmp_path, capsys):
    assert main(["map", str(tmp_path / "nothing.toml"), "-q"]) == 2
    assert "cannot read the geometry file" in capsys.readouterr().err


def test_entry_point_group_registers_a_mechanism(monkeypatch, capsys):
    ep = EntryPoint(name="my-platform", value="tracer.mechanisms.planar_stewart:PlanarStewart",
                    group=mechanisms.ENTRY_POINT_GROUP)
    monkeypatch.setattr(mechanisms, "entry_points", lambda group: [ep] if group == mechanisms.ENTRY_POINT_GROUP else [])
    assert "my-platform" in mechanisms.mechanism_names()
    m = get_mechanism("my-platform", lo=[1.5, 1.5, 1.0], hi=[2.0, 2.0, 1.7])
    assert m.input_limits.lo.tolist() == [1.5, 1.5, 1.0]
    assert main(["list"]) == 0
    assert "my-platform" in capsys.readouterr().out.split()
    bad = EntryPoint(name="broken", value="no_such_module_here:thing", group=mechanisms.ENTRY_POINT_GROUP)
    monkeypatch.setattr(mechanisms, "entry_points", lambda group: [bad])
    with pytest.raises(UnknownMechanismError, match="broken.*failed to load"):
        get_mechanism("broken")
