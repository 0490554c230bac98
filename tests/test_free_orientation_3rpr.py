"""General 3-RPR mechanisms at free orientation (issue 12, seeds that do not fail).

Four of the five geometries have a leg whose platform joint is the platform
frame's origin, so its length does not depend on the orientation: the seed's
fold is rank deficient there (the orientation is free along it).  Each map
must close with the area of the exact reference within 1e-4 relative, or say
that it did not (non-empty status); never a wrong area with an empty status.
Reference: :mod:`oracles.rpr_free` (exact membership at free orientation in
the home mode, column integration; accurate to about 1e-5 relative, the
grid error of :mod:`oracles.column_area`), stored in ``oracles/data/rpr_free.json``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

import tracer
from oracles.rpr_free import GEOMETRIES, box_of, det_rows, members, mode_sign
from tracer.mechanisms.planar_parallel import PlanarParallel

#: End-to-end maps of tens of seconds: outside the README's quick run, run by CI (`-m slow`).
pytestmark = pytest.mark.slow

REL = 1e-4
REFERENCES = json.loads((Path(__file__).parent / "oracles" / "data" / "rpr_free.json").read_text())


@pytest.mark.parametrize("name", sorted(GEOMETRIES))
def test_membership_agrees_with_the_mechanism(name):
    # random poses within the strokes, in the home mode, are members; the oracle's determinant has the
    # sign of the mechanism's own mode function
    g = GEOMETRIES[name]
    m = PlanarParallel(**g)
    u0, w0 = m.home()
    sg = mode_sign(g["base"], g["platform"], (u0[0], u0[1], w0[0]))
    assert sg == np.sign(m.mode_functions(u0, w0)[0][0])
    rng = np.random.default_rng(7)
    kept = 0
    for _ in range(400):
        u = u0 + rng.uniform(-3, 3, 2)
        w = w0 + rng.uniform(-1, 1, 1)
        v = m.inputs(u, w)
        if np.any(v < g["lo"]) or np.any(v > g["hi"]) or np.sign(det_rows(g["base"], g["platform"], u[0], u[1], w[0])) != sg:
            continue
        kept += 1
        assert members(g["base"], g["platform"], g["lo"], g["hi"], u[:1], u[1:], sg)[0]
    assert kept > 20


@pytest.fixture(scope="module")
def maps():
    return {name: tracer.map_workspace(PlanarParallel(**g)) for name, g in GEOMETRIES.items()}


#: Geometries whose map is refused (none since the seed is the ray problem's farthest optimum and corners the
#: self-check finds outside the map are traced into it; before, 'tri' missed a sliver of another sheet along its
#: lower boundary and 'wide' was seeded at a local optimum inside the workspace).
REFUSED: set[str] = set()


@pytest.mark.parametrize("name", sorted(GEOMETRIES))
def test_free_orientation_right_or_refused(maps, name):
    wmap = maps[name]
    if name in REFUSED:
        assert wmap.status.startswith("not verified:") and "corners outside" in wmap.status
    if wmap.status:
        return  # refused: allowed, never silently wrong
    if name not in REFERENCES:
        pytest.skip(f"no stored reference for {name!r} (python -m oracles.rpr_free computes it)")
    assert wmap.area() == pytest.approx(REFERENCES[name]["area"], rel=REL)


@pytest.mark.parametrize("name", ["tri", "wide"])
def test_other_sheets_close(maps, name):
    # 'wide': the seed ray's optimum from the radiating configuration is a local one inside the workspace (its
    # curve fails the boundary test at the first vertex); the boundary changes sheet where two curves cross.
    # 'tri': a sheet along the lower boundary joins no traced curve; its corners come from the self-check.
    # Both close with the exact reference's area and as many components as the oracle's membership grid has
    # (8-connected; 'tri' has a small second component, about 16 cells of 181 x 181)
    wmap = maps[name]
    assert wmap.status == ""
    assert wmap.area() == pytest.approx(REFERENCES[name]["area"], rel=REL)
    g = GEOMETRIES[name]
    x0, x1, y0, y1 = box_of(g)
    gx, gy = np.meshgrid(np.linspace(x0, x1, 181), np.linspace(y0, y1, 181))
    inside = members(g["base"], g["platform"], g["lo"], g["hi"], gx.ravel(), gy.ravel(),
                     REFERENCES[name]["home_sign"]).reshape(gx.shape)
    _, n_components = ndimage.label(inside, structure=np.ones((3, 3)))
    assert sum(role == "outer" for role, _ in wmap.cycle_roles()) == n_components


def test_seed_on_an_orientation_free_leg_closes(maps):
    # 'skew' and 'offset': leg 1's platform joint is the platform frame's origin; the seed's fold is
    # rank deficient there (the orientation is free along it): the maps close, right
    for name in ("skew", "offset"):
        wmap = maps[name]
        assert wmap.status == ""
        assert wmap.area() == pytest.approx(REFERENCES[name]["area"], rel=REL)
