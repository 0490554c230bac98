"""One reading of a 6-3 plane everywhere: ``--plane THETA`` maps the plane a fan maps at THETA."""

from __future__ import annotations

import json
import math

import pytest

import tracer
from tracer.base.errors import InvalidInputError
from tracer.base.options import MapOptions
from tracer.maps.fan import reading_section
from tracer.mechanisms import PlanarStewart, Stewart63
from tracer.tasks.readings import reading_plane
from tracer_cli.main import main


@pytest.mark.slow
def test_plane_20_is_the_fans_plane_20(tmp_path):
    """Issue 10: ``--plane 20`` once fixed alpha = gamma = 0 about the base axes (area 92.72); the fan tilts in the plane."""
    out = tmp_path / "p20.json"
    assert main(["map", "stewart-6-3", "--plane", "20", "--no-interior", "--json", str(out), "-q"]) == 0
    cli_area = json.loads(out.read_text())["graph"]["area"]
    section, period, mirror = reading_section(Stewart63(), "thesis")
    spec = Stewart63().plane_reading("thesis", math.radians(20.0))
    fan_plane = tracer.map_workspace(section(math.radians(20.0)),
                                     options=MapOptions(interior=False, probe_rays=spec.probe_rays))
    assert fan_plane.boundary_status == ""
    import graphs

    fan_area = graphs.build_graph(fan_plane).graph["area"]
    assert cli_area == pytest.approx(fan_area, abs=1e-9)
    assert cli_area == pytest.approx(67.94, abs=1e-2)  # not the base-axes reading's 92.72
    assert (math.degrees(period), mirror) == pytest.approx((120.0, True))


def test_readings_are_the_mechanisms():
    assert Stewart63().plane_readings() == ("thesis", "free")
    assert PlanarStewart().plane_readings() == ()
    spec = Stewart63(mechanical=True).plane_reading("thesis", math.radians(45.0))
    assert spec.mechanism.mechanical and spec.mechanism.branch == -3.0 and spec.fixed_indices == (0, 2)
    assert Stewart63().plane_reading("free", 0.3).boundary_only
    with pytest.raises(InvalidInputError, match="reading 'x': planar-stewart offers none"):
        PlanarStewart().plane_reading("x", 0.0)


def test_unequal_limits_lose_the_three_fold_symmetry():
    lop = Stewart63(lo=[8, 8, 8, 8, 8, 9], hi=[15] * 6)
    assert lop.fan_symmetry("thesis") == (math.pi, False)
    assert Stewart63().fan_symmetry("fixed", [0.0, 0.0, 0.3]) == (2 * math.pi / 3, False)


def test_fixed_reading_needs_its_orientation():
    with pytest.raises(InvalidInputError, match="needs an orientation"):
        reading_plane(Stewart63(), "fixed", 0.0)
    with pytest.raises(InvalidInputError, match="give no orientation"):
        reading_plane(Stewart63(), "thesis", 0.0, [0.0, 0.0, 0.0])


def test_cli_refuses_a_switch_the_mechanism_lacks(capsys):
    assert main(["map", "planar-stewart", "--mechanical"]) == 2
    assert "--mechanical is not an option of planar-stewart" in capsys.readouterr().err
