"""Joints that turn fully (issue 12, every component and hole): a serial arm whose first joint turns fully.

Limits ``[-pi, pi]`` (or any range of a full turn or more) are one configuration
twice: the joint has no limit, the tracer treats it modulo ``2 pi``, and the
image is an annulus around the base, mapped as an outer cycle and a hole.
References do not use the tracer: the 2R closed form ``pi (r_max^2 - r_min^2)``
with ``r^2 = L1^2 + L2^2 + 2 L1 L2 cos t2`` at the elbow limits;
:func:`oracles.serial_image.annulus_area` (the reach's extremes over the other
joints' box) and, for the 3R arm, column integration of the exact membership
:func:`oracles.serial_image.serial3r_member` (stored in
``oracles/data/serial_holes.json`` under ``"full-turn-3r"``).  Tolerance: 1e-4
relative on areas.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import tracer
from graphs.build import build_graph
from oracles.column_area import column_area
from oracles.serial_image import FULL_TURN_ARMS, annulus_area, serial2r_member, serial3r_member, serial_box
from tracer.core.standard_form import periodic_offset, periods_of
from tracer.mechanisms import load_mechanism
from tracer.mechanisms.planar_serial import PlanarSerial
from tracer.mechanisms.serial3r import Serial3R
from tracer.tasks.task import Accessible
from tracer_cli.main import main

REL = 1e-4
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
REFERENCES = json.loads((Path(__file__).parent / "oracles" / "data" / "serial_holes.json").read_text())
TWO_R = ([2.0, 1.0], [-math.pi, 0.6], [math.pi, 2.4])
THREE_R = FULL_TURN_ARMS["full-turn-3r"]


def _two_r_area(links, lo, hi) -> float:
    r = [math.sqrt(links[0] ** 2 + links[1] ** 2 + 2 * links[0] * links[1] * math.cos(t)) for t in (lo[1], hi[1])]
    return math.pi * abs(r[0] ** 2 - r[1] ** 2)


def _closed_annulus(wmap) -> None:
    assert wmap.status == ""
    roles = wmap.cycle_roles()
    assert [r for r, _ in roles] == ["outer", "hole"] and {c for _, c in roles} == {0}
    for cycle in wmap.cycles():
        assert all(wmap.curves[p.curve].on_boundary for p in cycle)
    assert wmap.stats["check"]["outside"] == 0 and wmap.stats["check"]["infeasible"] == 0


def test_a_full_turn_is_a_periodic_input_without_a_limit():
    arm = PlanarSerial(*TWO_R)
    assert arm.input_periods().tolist() == [2 * math.pi, 0.0]
    form = Accessible(arm)
    assert form.lo[0] == -math.inf and form.hi[0] == math.inf and (form.lo[1], form.hi[1]) == (0.6, 2.4)
    assert periods_of(form).tolist() == [2 * math.pi, 0.0]
    assert form.describe()["periodic_inputs"] == ["t1"]
    # a range short of a full turn keeps its limit; a range beyond one is one full turn
    assert PlanarSerial([2, 1], [-3.1, 0.6], [3.1, 2.4]).input_periods().tolist() == [0.0, 0.0]
    assert PlanarSerial([2, 1], [-4.0, 0.6], [5.0, 2.4]).input_periods().tolist() == [2 * math.pi, 0.0]
    assert periods_of(Accessible(PlanarSerial([2, 1], [-3.0, 0.6], [3.0, 2.4]))) is None
    assert periodic_offset(np.array([2 * math.pi, 0.0]), np.array([7.0, 7.0])).tolist() == [2 * math.pi, 0.0]


def test_2r_full_turn_closes_at_the_annulus():
    wmap = tracer.map_workspace(PlanarSerial(*TWO_R))
    _closed_annulus(wmap)
    assert wmap.area() == pytest.approx(_two_r_area(*TWO_R), rel=REL)
    # both circles are closed curves (no corner: the limits at -pi and pi were a seam, not a boundary)
    assert all(wmap.curves[p.curve].status.value == "closed" for cycle in wmap.cycles() for p in cycle)


@pytest.fixture(scope="module")
def three_r():
    return tracer.map_workspace(PlanarSerial(*THREE_R))


def test_3r_full_turn_closes_at_the_column_integral_of_exact_membership(three_r):
    _closed_annulus(three_r)
    ref = REFERENCES["full-turn-3r"]
    assert (ref["links"], ref["lo"], ref["hi"]) == tuple(map(list, THREE_R))
    assert three_r.area() == pytest.approx(ref["area"], rel=REL)
    assert three_r.area() == pytest.approx(annulus_area(*THREE_R), rel=REL)


def test_3r_full_turn_circles_lie_on_the_exact_image_boundary(three_r):
    # every traced point of both cycles is a member, and a step outward (away from the region) is not
    links, lo, hi = THREE_R
    for cycle, (role, _) in zip(three_r.cycles(), three_r.cycle_roles()):
        r = np.vstack([p.polyline(three_r.curves[p.curve].r) for p in cycle])[::25]
        rho = np.hypot(r[:, 0], r[:, 1])
        assert serial3r_member(links, lo, hi, r[:, 0] * (1 - 1e-6), r[:, 1] * (1 - 1e-6)).all() if role == "outer" \
            else serial3r_member(links, lo, hi, r[:, 0] * (1 + 1e-6), r[:, 1] * (1 + 1e-6)).all()
        out = (1 + 1e-3) if role == "outer" else (1 - 1e-3)
        assert not serial3r_member(links, lo, hi, r[:, 0] * out, r[:, 1] * out).any()
        assert np.ptp(rho) < 1e-6  # circles about the base


def test_a_range_beyond_a_full_turn_gives_the_same_map(three_r):
    links, lo, hi = THREE_R
    # the same home (mid-range 0): the same map, curve for curve
    wider = tracer.map_workspace(PlanarSerial(links, [-5.0] + lo[1:], [5.0] + hi[1:]))
    _closed_annulus(wider)
    assert wider.area() == pytest.approx(three_r.area(), rel=1e-12)
    assert [c.active.key() for c in wider.curves] == [c.active.key() for c in three_r.curves]
    assert [c.n_points for c in wider.curves] == [c.n_points for c in three_r.curves]
    # another home (mid-range 0.5 rad): the same annulus (the elbow may bound the hole from either side)
    shifted = tracer.map_workspace(PlanarSerial(links, [-4.0] + lo[1:], [5.0] + hi[1:]))
    _closed_annulus(shifted)
    assert shifted.area() == pytest.approx(three_r.area(), rel=1e-9)
    assert len(shifted.curves) == len(three_r.curves)


def test_builtin_3r_with_a_full_first_joint_closes():
    links, lo, hi = THREE_R
    wmap = tracer.map_workspace(Serial3R(links, lo, hi))
    _closed_annulus(wmap)
    assert wmap.area() == pytest.approx(annulus_area(*THREE_R), rel=REL)


def test_labels_of_a_dropped_limit(three_r):
    G = build_graph(three_r)
    assert G.graph["periodic_inputs"] == ["t1"]
    # the graph shows the mechanism's range for the joint that turns fully, not an infinite limit
    assert G.graph["limits"] == {"min": [-math.pi, -2.5, -2.5], "max": [math.pi, 2.5, 2.5]}
    for _, d in G.nodes(data=True):
        assert -math.pi - 1e-9 <= d["v"][0] <= math.pi + 1e-9  # within half a turn of home
        assert d["label"].startswith("(") and "inf" not in d["label"]
    labels = sorted(d["label"] for *_, d in G.edges(keys=True, data=True))
    assert all(lab.startswith("[- ") for lab in labels)  # the free joint is "-" on every curve
    assert "[- 0.0 0.0]" in labels  # the stretched arm: the outer circle


def test_a_file_with_a_full_turn_in_degrees_maps():
    arm = load_mechanism(EXAMPLES / "serial_3r_full_turn.toml")
    assert arm.input_periods().tolist() == [2 * math.pi, 0.0, 0.0]
    wmap = tracer.map_workspace(arm)
    _closed_annulus(wmap)
    lo, hi = arm.input_limits.lo.tolist(), arm.input_limits.hi.tolist()
    assert wmap.area() == pytest.approx(annulus_area(arm.links.tolist(), lo, hi), rel=REL)


def test_the_file_maps_on_the_command_line(tmp_path):
    out = tmp_path / "ft.json"
    assert main(["map", str(EXAMPLES / "serial_3r_full_turn.toml"), "-q", "--json", str(out)]) == 0
    graph = json.loads(out.read_text())["graph"]
    assert graph["status"] == "" and [c["role"] for c in graph["cycles"]] == ["outer", "hole"]
    assert graph["limits"]["min"][0] == pytest.approx(-math.pi) and graph["periodic_inputs"] == ["t1"]


def _random_arm(seed: int) -> tuple[list[float], list[float], list[float]]:
    """A 2R (even seeds) or 3R arm whose first joint turns fully, the others asymmetric (seeded)."""
    rng = np.random.default_rng(100 + seed)
    n = 2 if seed % 2 == 0 else 3
    links = [float(x) for x in rng.uniform(0.5, 2.5, n)]
    lo = [-math.pi] + [-float(rng.uniform(0.3, 3.1)) for _ in range(n - 1)]
    hi = [math.pi] + [float(rng.uniform(0.3, 3.1)) for _ in range(n - 1)]
    if seed % 4 == 1:  # more than a full turn
        lo[0], hi[0] = -5.0, 6.0
    return links, lo, hi


@pytest.mark.parametrize("seed", [pytest.param(s, marks=pytest.mark.slow) if s >= 6 else s for s in range(12)])
def test_random_full_turn_arms_close_at_the_annulus(seed):
    # the hole's circle may be a fold or an edge, and the reach's minimum may lie in a small basin
    # of the other joints' box (seed 5: a local minimum on the limits is 0.0165 farther out)
    links, lo, hi = _random_arm(seed)
    wmap = tracer.map_workspace(PlanarSerial(links, lo, hi))
    assert wmap.status == ""
    assert wmap.area() == pytest.approx(annulus_area(links, [-math.pi] + lo[1:], [math.pi] + hi[1:]), rel=REL)
    assert wmap.stats["check"]["outside"] == 0 and wmap.stats["check"]["infeasible"] == 0


def test_3r_with_a_middle_joint_that_turns_fully_closes_at_the_column_integral():
    # no rotational symmetry: the elbow's circles about the first link's end sweep a region without a hole
    links, lo, hi = FULL_TURN_ARMS["middle-turn-3r"]
    wmap = tracer.map_workspace(PlanarSerial(links, lo, hi))
    assert wmap.status == "" and [r for r, _ in wmap.cycle_roles()] == ["outer"]
    assert wmap.area() == pytest.approx(REFERENCES["middle-turn-3r"]["area"], rel=REL)


@pytest.mark.parametrize("lo, hi", [([-math.pi, -math.pi], [math.pi, math.pi]), ([-1.0, -math.pi], [1.0, math.pi])])
def test_2r_with_an_elbow_that_turns_fully_closes_at_the_column_integral(lo, hi):
    # both joints free: the annulus 1 <= r <= 3 between the fold circles; a limited shoulder: no hole
    links = [2.0, 1.0]
    wmap = tracer.map_workspace(PlanarSerial(links, lo, hi))
    assert wmap.status == ""
    ref = column_area(lambda x, y: serial2r_member(links, lo, hi, x, y), serial_box(links), ny=201, tol=1e-6)
    if lo[0] == -math.pi:
        assert ref == pytest.approx(8.0 * math.pi, rel=1e-6)
    assert wmap.area() == pytest.approx(ref, rel=REL)


@pytest.mark.parametrize("links, lo, hi", [
    ([2.0, 1.0], [0.0, 0.6], [2 * math.pi, 2.4]),  # home at pi: the seed ray crosses the hole
    ([1.0, 1.0], [-math.pi, -math.pi], [math.pi, math.pi]),  # a disc: the hole shrinks to the base
    ([1.0, 1.0, 1.0], [-math.pi, -2.5, -2.5], [math.pi, 2.5, 2.5]),  # a disc again
    ([2.0, 1.0, 0.5], [-math.pi] * 3, [math.pi] * 3),  # every joint turns fully
    ([3.0, 2.0, 1.0, 0.5], [-math.pi, -2.5, -2.5, -2.5], [math.pi, 2.5, 2.5, 2.5]),  # 4R
])
def test_more_full_turn_arms_close_at_the_annulus(links, lo, hi):
    wmap = tracer.map_workspace(PlanarSerial(links, lo, hi))
    assert wmap.status == ""
    assert wmap.area() == pytest.approx(annulus_area(links, lo, hi), rel=REL)
