"""Assembly modes, the self-check and tolerances (issue 12), against references that do not use the tracer.

The planar Stewart platform's random limit sets come from
:mod:`oracles.planar_stewart_random` (areas by column integration of the exact
membership); a map must give the area within 1e-4 relative or a non-empty
status.  Never a wrong figure with an empty status.
"""

from __future__ import annotations


import math

import numpy as np
import pytest

import tracer
import tracer_cli.main as cli
from tracer.base.options import MapOptions, TraceOptions
from tracer.base.status import CurveKind
from tracer.mechanisms import PlanarStewart, Serial3R
from tracer.tasks.task import Accessible
import oracles.planar_stewart_exact as exact
from oracles.planar_stewart_random import ISSUE_CASE, TABLE, exact_area, load_table, random_limits
from oracles.annuli import annuli_area
from tracer.mechanisms.planar_parallel import PlanarParallel
from tracer.tasks.task import FixedIntermediate

REL = 1e-4
ROWS = load_table() if TABLE.exists() else []
#: Random limit sets in the README's quick run; the rest are marked slow (CI runs them with `-m slow`).
QUICK_ROWS = 3


#: The standard platform's areas by column integration of the exact membership (``oracles.planar_stewart_random
#: .exact_area`` at its default grid; ``None``: all modes).  They take ~10 s each, so the README's quick run uses
#: these values and :func:`test_standard_areas_are_the_oracles` (slow: CI) recomputes them.
STANDARD_AREAS = {None: 1.9803074355592782, "A+B-": 0.5580017622825431}


def _standard_area(mode: str | None) -> float:
    """The standard platform's area in ``mode`` (None: all modes): :data:`STANDARD_AREAS`."""
    return STANDARD_AREAS[mode]


@pytest.mark.slow
@pytest.mark.parametrize("mode", list(STANDARD_AREAS))
def test_standard_areas_are_the_oracles(mode):
    assert exact_area(*exact.STANDARD, mode) == pytest.approx(STANDARD_AREAS[mode], rel=1e-12)


def _right_or_refused(wmap, reference: float) -> str:
    """``"closed"`` (area within REL), ``"refused"`` (non-empty status), or raise."""
    if wmap.status:
        return "refused"
    assert wmap.area() == pytest.approx(reference, rel=REL), f"wrong area with an empty status: {wmap.stats}"
    return "closed"


def test_reference_table_has_random_limit_sets():
    # the table is filled by ``python -m oracles.planar_stewart_random`` (tens of seconds per set); the
    # issue asks for 30 sets, and the table holds the seeds computed so far
    assert len([r for r in ROWS if r["case"] != "issue"]) >= 10
    for row in ROWS:
        if row["case"] != "issue":
            assert (tuple(row["lo"]), tuple(row["hi"])) == random_limits(int(row["case"]))


@pytest.mark.slow
def test_reference_reproduces_the_issue_case():
    # the column integral agrees with the stored (finer) table entry and the randomized-grid estimate
    lo, hi = ISSUE_CASE
    row = next(r for r in ROWS if r["case"] == "issue")
    assert exact_area(lo, hi, "A+B-") == pytest.approx(row["home"], rel=2e-5)
    mc, se = exact.sample_area(lo, hi, mode="A+B-", n=200, reps=4, seed=3)
    assert row["home"] == pytest.approx(mc, abs=5 * se + 1e-4)


@pytest.fixture(scope="module")
def issue_home():
    return tracer.map_workspace(PlanarStewart(*ISSUE_CASE))


def test_issue_case_home_mode_is_right(issue_home):
    row = next(r for r in ROWS if r["case"] == "issue")
    assert issue_home.status == ""
    assert issue_home.area() == pytest.approx(row["home"], rel=REL)
    assert issue_home.mode == "A+B-"


def test_issue_case_singular_curves_lie_on_the_mode_border(issue_home):
    sing = [c for c in issue_home.curves if c.kind is CurveKind.SINGULAR]
    assert any(c.on_boundary for c in sing)
    for c in sing:
        assert c.singular, c
        # A_y = y - sin phi and cross(B - A, E - B) = 2 (sin phi (x - 2) - y cos phi), restated here
        x, y, phi = c.u[:, 0], c.u[:, 1], c.w[:, 0]
        values = {"A_y": y - np.sin(phi), "cross(B-A,E-B)": 2 * (np.sin(phi) * (x - 2) - y * np.cos(phi))}
        for name in c.singular:
            assert np.max(np.abs(values[name])) < 1e-9
    # every other boundary curve is in the home mode
    for c in issue_home.curves:
        if c.on_boundary and c.kind is not CurveKind.SINGULAR:
            mid = c.n_points // 2
            assert exact.mode_of(c.u[mid, 0], c.u[mid, 1], c.w[mid, 0]) == "A+B-"


def test_issue_case_graph_records_the_check(issue_home):
    import graphs

    G = graphs.build_graph(issue_home)
    check = G.graph["check"]
    assert check["seed"] == 0 and check["samples"] > 0 and check["outside"] == 0 and check["infeasible"] == 0
    assert G.graph["status"] == ""
    assert any(d["kind"] == "singular" and "= 0}" in d["label"] for _, _, d in G.edges(data=True))


@pytest.fixture(scope="module")
def standard_all():
    return tracer.map_workspace(PlanarStewart(), options=MapOptions(mode="all"))


def test_mode_all_of_the_standard_platform_includes_the_mirror(standard_all):
    wmap = standard_all
    ref = _standard_area(None)
    assert _right_or_refused(wmap, ref) == "closed"
    assert wmap.mode == "all"
    assert not any(c.kind is CurveKind.SINGULAR for c in wmap.curves)
    # the mirror image below the base (A below, mode A-B+) is a component of its own, as large as A+B-
    modes = {m["mode"]: m for m in wmap.stats["modes"]}
    assert set(modes) == {"A+B-", "A+B+", "A-B+", "A-B-"} and wmap.stats["modes_missing"] == []
    assert modes["A-B+"]["area"] == pytest.approx(_standard_area("A+B-"), rel=REL)
    roles = wmap.cycle_roles()
    assert [r for r, _ in roles] == ["outer"] * 4
    below = [c for c in wmap.cycles() if max(wmap.curves[p.curve].r[:, 1].max() for p in c) < 0.0]
    assert len(below) == 2


def test_mode_all_cycles_are_boundary_pieces(standard_all):
    wmap = standard_all
    on = {p.curve for c in wmap.cycles() for p in c}
    assert all(wmap.curves[i].on_boundary for i in on)
    assert all(c.index in on for c in wmap.curves if c.on_boundary)
    # the mode maps' areas add up: the four modes of the standard platform do not overlap
    assert sum(m["area"] for m in wmap.stats["modes"]) == pytest.approx(wmap.area(), rel=1e-6)


def test_mode_all_graph_and_plot(standard_all, tmp_path):
    import graphs

    G = graphs.build_graph(standard_all)
    assert G.graph["mode"] == "all" and G.graph["status"] == ""
    assert G.graph["area"] == pytest.approx(standard_all.area())
    assert sum(d["on_boundary"] for _, _, d in G.edges(data=True)) == sum(c.on_boundary for c in standard_all.curves)
    graphs.write_json(G, tmp_path / "all.json")
    assert (tmp_path / "all.json").stat().st_size > 0


def test_issue_case_mode_all_draws_the_singularity_loci_inside():
    # the home mode A+B- of the issue's limits ends at singularity curves; in the union of the modes those
    # curves lie inside: interior curves (not on the boundary, kind edge or fold) that still name the locus
    row = next(r for r in ROWS if r["case"] == "issue")
    wmap = tracer.map_workspace(PlanarStewart(*ISSUE_CASE), options=MapOptions(mode="all"))
    assert _right_or_refused(wmap, row["all"]) == "closed"
    loci = [c for c in wmap.curves if c.singular]
    assert loci and not any(c.kind is CurveKind.SINGULAR for c in wmap.curves)
    assert all(not c.on_boundary and c.kind in (CurveKind.EDGE, CurveKind.FOLD) for c in loci)
    for c in loci:  # on the locus (restated as in the home-mode test); cut ends are interpolated: 1e-4
        x, y, phi = c.u[:, 0], c.u[:, 1], c.w[:, 0]
        values = {"A_y": y - np.sin(phi), "cross(B-A,E-B)": 2 * (np.sin(phi) * (x - 2) - y * np.cos(phi))}
        for name in c.singular:
            assert np.max(np.abs(values[name])) < 1e-4
    import graphs

    G = graphs.build_graph(wmap)
    assert any("= 0}" in d["label"] and d["kind"] != "singular" for _, _, d in G.edges(data=True))


def test_a_missing_component_is_refused():
    # no mode draws and no reseeding: the map of all modes is the home mode's alone, and the union's
    # self-check finds the samples of the other modes (the mirror below the base among them) outside
    wmap = tracer.map_workspace(PlanarStewart(), options=MapOptions(mode="all", max_reseeds=0, mode_draws=0))
    assert wmap.check_status.startswith("not verified:") and "samples outside" in wmap.check_status
    assert wmap.status == wmap.check_status
    assert len(wmap.stats["modes_missing"]) == 3


def test_mode_all_reseeds_the_modes_the_draws_missed():
    # without draws, the union's self-check seeds each missing mode from a sample outside the union
    wmap = tracer.map_workspace(PlanarStewart(), options=MapOptions(mode="all", mode_draws=0))
    assert _right_or_refused(wmap, _standard_area(None)) == "closed"
    assert wmap.stats["check"]["reseeds"] == 3


def test_cli_exit_3_and_stderr_even_quiet(monkeypatch, capsys):
    import tracer_cli.common as common

    real = common.MapOptions
    monkeypatch.setattr(common, "MapOptions", lambda **kw: real(max_reseeds=0, mode_draws=0, **kw))
    rc = cli.main(["map", "planar-stewart", "--mode", "all", "-q"])
    out = capsys.readouterr()
    assert rc == 3
    assert "not verified:" in out.err and out.out == ""


def test_cli_mode_all_writes_graph_and_plot(tmp_path, capsys):
    rc = cli.main(["map", "planar-stewart", "--mode", "all", "-q", "--json", str(tmp_path / "a.json"),
                   "--graphml", str(tmp_path / "a.graphml"), "--plot", str(tmp_path / "a.png")])
    err = capsys.readouterr().err
    assert rc == 0, err
    import graphs

    G = graphs.read_json(tmp_path / "a.json")
    assert G.graph["mode"] == "all" and G.graph["status"] == ""
    assert G.graph["area"] == pytest.approx(_standard_area(None), rel=REL)
    assert (tmp_path / "a.png").stat().st_size > 0 and (tmp_path / "a.graphml").stat().st_size > 0


def test_coarse_tolerance_is_tightened_and_said():
    wmap = tracer.map_workspace(PlanarStewart(), options=MapOptions(trace=TraceOptions(chord_tolerance=1.0)))
    assert wmap.notes and "tightened" in wmap.notes[0]
    _right_or_refused(wmap, _standard_area("A+B-"))


def test_serial_arm_has_no_mode_restriction_and_passes_the_check():
    task = Accessible(Serial3R())
    assert task.mode_indices == ()
    wmap = tracer.map_workspace(Serial3R())
    assert wmap.status == "" and wmap.stats["check"]["samples"] > 0


def test_mode_option_is_validated():
    with pytest.raises(tracer.TracerError, match="mode"):
        MapOptions(mode="A+B-")


@pytest.mark.parametrize("mode", ["home", "all"])
@pytest.mark.parametrize("row", [r if i < QUICK_ROWS else pytest.param(r, marks=pytest.mark.slow)
                                 for i, r in enumerate(r for r in ROWS if r["case"] != "issue")],
                         ids=lambda r: f"seed{r['case']}")
def test_random_limit_sets_right_or_refused(row, mode):
    wmap = tracer.map_workspace(PlanarStewart(row["lo"], row["hi"]), options=MapOptions(mode=mode))
    _right_or_refused(wmap, row[mode])


TRI = dict(base=[[0, 0], [10, 0], [3, 8]], platform=[[0, 0], [4, 0], [1, 3]], lo=[4, 4, 4], hi=[9, 9, 9])


@pytest.mark.parametrize("phi", [0.0, 0.4])
def test_3rpr_fixed_orientation_right_and_checked(phi):
    # at a fixed orientation the workspace is the intersection of annuli about b_i - R(phi) p_i
    m = PlanarParallel(**TRI)
    wmap = tracer.map_workspace(FixedIntermediate(m, [phi]))
    c, s = math.cos(phi), math.sin(phi)
    centres = np.asarray(TRI["base"], float) - np.asarray(TRI["platform"], float) @ np.array([[c, -s], [s, c]]).T
    assert wmap.stats["check"]["samples"] > 0
    assert _right_or_refused(wmap, annuli_area(centres, TRI["lo"], TRI["hi"])) == "closed"


def _annuli_reference(g: dict, phi: float) -> float:
    c, s = math.cos(phi), math.sin(phi)
    centres = np.asarray(g["base"], float) - np.asarray(g["platform"], float) @ np.array([[c, -s], [s, c]]).T
    return annuli_area(centres, g["lo"], g["hi"])


@pytest.mark.parametrize("phi", [0.0, 0.4])
@pytest.mark.parametrize("name", ["kite", "skew", "tri", "wide", "thin"])
def test_3rpr_fixed_orientation_mode_all_right_or_refused(name, phi):
    # at a fixed orientation the outputs fix the pose: all modes together are the intersection of the annuli
    # (tests/oracles/annuli.py); "thin" has no pose at all and must say so
    from benchmarks.modes_3rpr import GEOMETRIES

    g = GEOMETRIES[name]
    ref = _annuli_reference(g, phi)
    try:
        wmap = tracer.map_workspace(FixedIntermediate(PlanarParallel(**g), [phi], mode="all"))
    except tracer.TracerError as exc:
        assert ref == 0.0, exc
        return
    assert wmap.mode == "all"
    assert _right_or_refused(wmap, ref) == "closed"


def test_3rpr_default_mode_function_is_the_jacobian_determinant():
    m = PlanarParallel(**TRI)
    assert m.mode_function_names() == ("det J",)
    u, w = m.home()
    val, dm_du, dm_dw = m.mode_functions(u, w)
    jac = np.hstack(m.inputs_jacobian(u, w))
    assert abs(val[0]) <= 1.0
    assert np.sign(val[0]) == np.sign(np.linalg.det(jac))
    task = Accessible(m)
    assert task.mode_indices == (3,) and task.g_names[-1] == "det J"
