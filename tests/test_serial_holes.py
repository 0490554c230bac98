"""Serial arms whose joint limits leave a hole around the base (issue 12, regions).

The map must return the outer cycle and the hole (area = outer - hole, cycle
roles, every piece of every cycle on the boundary), or refuse with a non-empty
status; never a wrong area with an empty status.  References do not use the
tracer: the 2R arm's closed form (:func:`oracles.serial_image.serial2r_area`)
and, for 3R arms, column integration of the exact membership
(:func:`oracles.serial_image.serial3r_member`), stored in
``oracles/data/serial_holes.json``.  Tolerance: 1e-4 relative (the references
are accurate to about 1e-6: the column integration's grid error, measured
against the 2R closed form below).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import tracer
from graphs.build import build_graph
from graphs.plot import plot_workspace
from graphs.regions import cycle_rings, region_contains
from oracles.column_area import column_area
from oracles.serial_image import HOLE_ARMS, serial2r_area, serial2r_member, serial3r_member, serial_box
from tracer.mechanisms.planar_serial import PlanarSerial

REL = 1e-4
REFERENCES = json.loads((Path(__file__).parent / "oracles" / "data" / "serial_holes.json").read_text())
TWO_R = ([2.0, 1.0], [-3.0, -2.5], [3.0, 2.5])


def test_2r_closed_form_matches_column_integration_of_exact_membership():
    links, lo, hi = TWO_R
    dense = column_area(lambda x, y: serial2r_member(links, lo, hi, x, y), serial_box(links))
    assert dense == pytest.approx(serial2r_area(links, lo, hi), rel=2e-6)


@pytest.mark.parametrize("name", sorted(HOLE_ARMS))
def test_3r_membership_agrees_with_forward_kinematics(name):
    # every image of a random joint vector is a member; the base itself is in the hole
    links, lo, hi = HOLE_ARMS[name]
    rng = np.random.default_rng(3)
    t = np.asarray(lo) + (np.asarray(hi) - np.asarray(lo)) * rng.random((400, 3))
    phi = np.cumsum(t, axis=1)
    x, y = np.cos(phi) @ np.asarray(links), np.sin(phi) @ np.asarray(links)
    assert serial3r_member(links, lo, hi, x, y).all()
    assert not serial3r_member(links, lo, hi, np.zeros(1), np.zeros(1)).any()


def _arms():
    out = {name: (PlanarSerial(*HOLE_ARMS[name]), REFERENCES[name]["area"]) for name in sorted(HOLE_ARMS)}
    out["2r"] = (PlanarSerial(*TWO_R), serial2r_area(*TWO_R))
    return out


ARMS = _arms()


@pytest.fixture(scope="module")
def maps():
    return {name: tracer.map_workspace(arm) for name, (arm, _) in ARMS.items()}


@pytest.mark.parametrize("name", sorted(ARMS))
def test_arm_with_a_hole_is_right_or_refused(maps, name):
    wmap, ref = maps[name], ARMS[name][1]
    if wmap.status:
        return  # refused: allowed, never silently wrong
    assert wmap.area() == pytest.approx(ref, rel=REL)


@pytest.mark.parametrize("name", ["2r", "issue-3r"])
def test_hole_is_a_cycle_with_role_and_boundary_pieces(maps, name):
    wmap = maps[name]
    assert wmap.status == ""
    roles = wmap.cycle_roles()
    assert [r for r, _ in roles].count("outer") == 1 and [r for r, _ in roles].count("hole") == 1
    assert all(comp == 0 for _, comp in roles)
    for cycle in wmap.cycles():
        assert all(wmap.curves[p.curve].on_boundary for p in cycle)
    assert wmap.stats["holes"]["holes"] == 1
    assert wmap.stats["check"]["infeasible"] == 0


def test_graph_carries_the_cycles_and_the_plot_leaves_the_hole_empty(maps):
    wmap = maps["issue-3r"]
    G = build_graph(wmap)
    assert [c["role"] for c in G.graph["cycles"]] == ["outer", "hole"]
    assert {c["component"] for c in G.graph["cycles"]} == {0}
    on = {key: d["on_boundary"] for _, _, key, d in G.edges(keys=True, data=True)}
    assert all(on[piece[0]] for c in G.graph["cycles"] for piece in c["pieces"])
    # the base is in the hole (nothing reaches it); a point at radius 2.5 is reached
    assert not region_contains(G, (0.0, 0.0))
    assert region_contains(G, (2.5, 0.0))
    # the filled patch: the outer ring counter-clockwise, the hole clockwise (empty under either fill rule)
    fig = plot_workspace(G, labels="none")
    patches = [p for p in fig.axes[0].patches if p.get_gid() == "region"]
    assert len(patches) == 1
    rings = patches[0].get_path().to_polygons()
    signed = [0.5 * float(np.dot(r[:-1, 0], r[1:, 1]) - np.dot(r[1:, 0], r[:-1, 1])) for r in rings]
    assert len(rings) == 2 and signed[0] > 0 > signed[1]
    assert [role for role, _, _ in cycle_rings(G)] == ["outer", "hole"]

def test_full_first_joint_gives_an_annulus_or_a_refusal():
    # a full first joint: the image is the annulus pi (r_max^2 - r_min^2) (closed form for the 2R arm)
    links, lo, hi = [2.0, 1.0], [-math.pi, 0.6], [math.pi, 2.4]
    wmap = tracer.map_workspace(PlanarSerial(links, lo, hi))
    r = [math.sqrt(5.0 + 4.0 * math.cos(t)) for t in (0.6, 2.4)]
    if not wmap.status:
        assert wmap.area() == pytest.approx(math.pi * (r[0] ** 2 - r[1] ** 2), rel=REL)
    # the joint turns fully (docs/method.md, joints that turn fully): the map closes, it is not refused
    assert wmap.status == ""
    assert [role for role, _ in wmap.cycle_roles()] == ["outer", "hole"]


def _random_2r(seed: int) -> tuple[list[float], list[float], list[float]]:
    """A 2R arm whose first joint nearly turns fully and whose elbow limits are asymmetric (seeded)."""
    rng = np.random.default_rng(seed)
    links = [float(rng.uniform(1.5, 2.5)), float(rng.uniform(0.5, 1.2))]
    lo = [-float(rng.uniform(2.6, 3.1)), -float(rng.uniform(1.5, 2.9))]
    hi = [-lo[0], float(rng.uniform(1.5, 2.9))]
    return links, lo, hi


@pytest.mark.parametrize("seed", range(6))
def test_random_2r_arm_closes_at_the_closed_form(seed):
    # the image of the joint box folds over itself: its boundary changes from one arc to another
    # where they cross (not at a corner), which the walk finds when the self-check fails without it
    links, lo, hi = _random_2r(seed)
    wmap = tracer.map_workspace(PlanarSerial(links, lo, hi))
    assert wmap.status == ""
    assert wmap.area() == pytest.approx(serial2r_area(links, lo, hi), rel=REL)
    assert wmap.stats["check"]["outside"] == 0 and wmap.stats["check"]["infeasible"] == 0
