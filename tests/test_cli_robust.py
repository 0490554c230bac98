"""The command line and files never lose data or leak a traceback (one test per case of issue 13)."""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import graphs
import tracer
from tracer.base.errors import InvalidInputError, TracerError
from tracer.base.options import MapOptions, TraceOptions
from tracer.mechanisms import PlanarStewart, Stewart63
from tracer.tasks.task import FixedIntermediate
from tracer_cli.main import EXIT_CODES, main

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTED = {0, 2, 3, 4}  # what a user's arguments may end in (1 is a bug, 130/143 signals)


def run(*argv: str, cwd: Path | None = None, **kwargs) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "tracer_cli", *argv], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=300, **kwargs)


def no_traceback(proc: subprocess.CompletedProcess) -> None:
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout, proc.stderr


# -- outputs checked before the map ----------------------------------------------------------------

@pytest.mark.parametrize("make, code, words", [
    (lambda d: (d / "afile").write_text("x") and str(d / "afile" / "o.json"), 4, "is a file, not a folder"),
    (lambda d: str(d), 4, "is a folder"),
    (lambda d: "/proc/o.json", 4, "cannot create a file in /proc"),
    (lambda d: "/dev/full", 4, "not a regular file"),
])
def test_unwritable_json_is_refused_before_the_map(tmp_path, capsys, make, code, words):
    target = make(tmp_path)
    assert main(["map", "planar-stewart", "--json", target, "-q"]) == code
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err and target in err


def test_read_only_folder_is_refused(tmp_path, capsys):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        if os.access(folder, os.W_OK):  # root writes everywhere: make the folder immutable another way
            pytest.skip("running as root without a read-only file system; covered by /proc above")
        assert main(["map", "planar-stewart", "--json", str(folder / "o.json")]) == 4
        assert "not writable" in capsys.readouterr().err
    finally:
        folder.chmod(0o700)


def test_bad_plot_extension_leaves_nothing_behind(tmp_path, capsys):
    j, g, p = tmp_path / "o.json", tmp_path / "o.graphml", tmp_path / "o.xyz"
    assert main(["map", "planar-stewart", "--json", str(j), "--graphml", str(g), "--plot", str(p), "-q"]) == 2
    assert "unknown extension '.xyz'" in capsys.readouterr().err
    assert sorted(tmp_path.iterdir()) == []


def test_a_failed_output_replaces_nothing(tmp_path, monkeypatch, capsys):
    """One output fails while being written: the other outputs of the run keep their old bytes."""
    j, p = tmp_path / "o.json", tmp_path / "o.png"
    j.write_text("old json")
    p.write_bytes(b"old png")

    def broken(G, path, **kwargs):
        Path(path).write_bytes(b"half a png")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(graphs, "save_plot", broken)
    assert main(["map", "planar-stewart", "--json", str(j), "--plot", str(p), "-q"]) == 4
    assert "No space left on device" in capsys.readouterr().err
    assert j.read_text() == "old json" and p.read_bytes() == b"old png"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["o.json", "o.png"]  # no temporary file left


def test_a_write_cut_part_way_leaves_the_old_file_byte_identical(tmp_path):
    """ulimit -f: the JSON of a fine map is larger than the limit; the old file survives untouched."""
    out = tmp_path / "o.json"
    old = os.urandom(1000)
    out.write_bytes(old)

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (100_000, 100_000))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # the write fails with EFBIG instead of killing us

    proc = run("map", "planar-stewart", "--json", str(out), "-q", preexec_fn=limit)
    no_traceback(proc)
    assert proc.returncode == 4, proc.stderr
    assert "cannot write" in proc.stderr
    assert out.read_bytes() == old
    assert [x.name for x in tmp_path.iterdir()] == ["o.json"]


def test_missing_folders_are_created_and_said(tmp_path, capsys):
    out = tmp_path / "new" / "deeper" / "o.json"
    assert main(["map", "planar-stewart", "--json", str(out)]) == 0
    assert out.exists() and f"created the folder {tmp_path / 'new'}" in capsys.readouterr().err


# -- exit codes, failures on stderr ---------------------------------------------------------------

def test_exit_codes_are_documented():
    assert set(EXIT_CODES) == {0, 1, 2, 3, 4, 130, 143}
    help_text = run("map", "--help").stdout
    for code in EXIT_CODES:
        assert f"{code:>3}  " in help_text
    readme = (ROOT / "README.md").read_text()
    for code in (0, 2, 3, 4, 130):
        assert f"`{code}`" in readme


def test_a_map_that_does_not_close_says_so_on_stderr_even_quiet(tmp_path, monkeypatch, capsys):
    import tracer_cli.planar as planar

    real = planar.map_workspace

    def not_closed(*args, **kwargs):
        wmap = real(*args, **kwargs)
        wmap.boundary_status = "boundary walk did not close (test)"
        return wmap

    monkeypatch.setattr(planar, "map_workspace", not_closed)
    plot = tmp_path / "o.png"
    assert main(["map", "planar-stewart", "-q", "--plot", str(plot)]) == 3
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "not complete" in captured.err
    # the summary names no area as a result, and the plot's title says it failed
    assert main(["map", "planar-stewart"]) == 3
    out = capsys.readouterr().out
    assert "area not computed" in out and "area 0.0" not in out
    from graphs.plot import _default_title

    G = graphs.build_graph(not_closed(PlanarStewart()))
    assert "NOT COMPLETE" in _default_title(G) and "area" not in _default_title(G)


# -- values that look like options, non-finite values ------------------------------------------------

@pytest.mark.parametrize("argv, words", [
    (["--limits", "-inf,2", "1,2", "1,2"], "holds NaN or infinity"),
    (["--limits", "1.41421356,inf", "1.41421356,2", "1,1.7320508"], "holds NaN or infinity"),
    (["--orientation", "-inf"], "contains NaN or infinity"),
    (["--orientation", "1e300"], "outside -360°..360°"),
    (["--tolerance", "-nan"], "--tolerance nan"),
    (["--tolerance", "-1"], "--tolerance -1"),
    (["--tolerance", "1e-12"], "the finest accepted is 1e-09"),
    (["--max-points", "1"], "--max-points 1"),
])
def test_bad_values_are_named(capsys, argv, words):
    assert main(["map", "planar-stewart", *argv, "-q"]) == 2
    err = capsys.readouterr().err
    assert words in err and "expected one argument" not in err


# -- output size ---------------------------------------------------------------------------------

def test_max_points_thins_the_export_and_keeps_the_area(tmp_path):
    full, thin = tmp_path / "full.json", tmp_path / "thin.json"
    assert main(["map", "planar-stewart", "--json", str(full), "-q"]) == 0
    assert main(["map", "planar-stewart", "--json", str(thin), "--max-points", "8", "-q"]) == 0
    G, H = graphs.read_json(full), graphs.read_json(thin)
    assert max(len(d["u"]) for *_, d in H.edges(data=True)) <= 8
    assert H.graph["area"] == G.graph["area"] and thin.stat().st_size < full.stat().st_size / 5
    # the boundary still runs over the kept points: its polyline area is close to the mapped one
    from graphs.measures import polyline_area, boundary_polyline

    assert polyline_area(boundary_polyline(H)) == pytest.approx(G.graph["area"], rel=0.05)


def test_a_large_export_warns(tmp_path, monkeypatch, capsys):
    import graphs.thin as thin

    monkeypatch.setattr(thin, "LARGE_EXPORT", 1000)
    assert main(["map", "planar-stewart", "--json", str(tmp_path / "o.json"), "-q"]) == 0
    assert "--max-points" in capsys.readouterr().err


# -- signals ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_ends_in_one_line_and_writes_nothing(tmp_path, sig, code):
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    out = tmp_path / "o.json"
    proc = subprocess.Popen([sys.executable, "-m", "tracer_cli", "map", "stewart-6-3", "--fan", "24",
                             "--json", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    time.sleep(4.0)  # imports done, planes being mapped
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr and "Traceback" not in stdout
    lines = [line for line in stderr.replace("\r", "\n").splitlines() if line.startswith("tracer:")]
    assert len(lines) == 1 and ("interrupted" in lines[0] or "terminated" in lines[0])
    assert list(tmp_path.iterdir()) == []


# -- the Python API checks its arguments where they enter ------------------------------------------

@pytest.mark.parametrize("call, words", [
    (lambda: tracer.map_workspace("planar-stewart"), "cannot map 'planar-stewart'"),
    (lambda: tracer.map_workspace(None), "cannot map None"),
    (lambda: tracer.map_workspace(PlanarStewart(), options="fast"), "options = 'fast'"),
    (lambda: tracer.map_spatial(FixedIntermediate(Stewart63(), [0, 0, 0]), gauss_nodes=0), "gauss_nodes = 0"),
    (lambda: tracer.map_spatial(FixedIntermediate(Stewart63(), [0, 0, 0]), slice_tolerance=-1), "slice_tolerance = -1"),
    (lambda: tracer.map_spatial_dextrous(Stewart63(), [0, 0, 0], 2, (-0.1, 0.1), angle_samples=0), "angle_samples = 0"),
    (lambda: tracer.map_dextrous(PlanarStewart(), (-0.1, 0.1), samples=-3), "samples = -3"),
    (lambda: MapOptions(max_curves=0), "max_curves = 0"),
    (lambda: MapOptions(probe_rays=2.5), "probe_rays = 2.5"),
    (lambda: TraceOptions(max_steps=2.5), "max_steps = 2.5"),
    (lambda: TraceOptions(max_newton=True), "max_newton = True"),
])
def test_api_arguments_are_checked(call, words):
    with pytest.raises(TracerError, match=words.replace("(", r"\(").replace(")", r"\)")):
        call()


def test_corrupt_graph_files_are_named(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"nodes": [1, 2')
    with pytest.raises(graphs.io.GraphFileError, match="bad.json: not a JSON graph file"):
        graphs.read_json(bad)
    bad.write_text('{"hello": 1}')
    with pytest.raises(graphs.io.GraphFileError, match="not a workspace graph"):
        graphs.read_json(bad)
    xml = tmp_path / "bad.graphml"
    xml.write_text("<graphml><graph")
    with pytest.raises(graphs.io.GraphFileError, match="not a GraphML graph file"):
        graphs.read_graphml(xml)
    assert issubclass(graphs.io.GraphFileError, TracerError) and not issubclass(InvalidInputError, graphs.io.GraphFileError)


# -- no argument list ends in a traceback ------------------------------------------------------------

VALUES = st.sampled_from(["0", "-1", "1.5", "-inf", "inf", "nan", "-nan", "1e300", "abc", "", "1,2", "-1,1",
                          "2,1", "1.41421356,2", "0:10", "-10:10", "10:-10", "x:y", "out.json", "o.xyz", "-3"])
OPTIONS = st.sampled_from(["--limits", "--orientation", "--dextrous", "--tolerance", "--radiating-point",
                           "--probes", "--plane", "--reading", "--fan", "--max-points", "--mechanical",
                           "--no-interior", "--no-volume", "--bogus", "-q"])
MECHS = st.sampled_from(["planar-stewart", "serial-3r", "stewart-6-3", "hexapod", "", "-x"])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(mech=MECHS, rest=st.lists(st.one_of(OPTIONS, VALUES), max_size=6))
def test_random_argument_lists_never_leak_a_traceback(tmp_path, capsys, mech, rest):
    # never map the 6-3 platform here (slow, not different): '--fan 0' is refused before any map
    argv = ["map", mech, *rest]
    if mech == "stewart-6-3":
        argv += ["--fan", "0"]
    here = os.getcwd()
    os.chdir(tmp_path)  # any relative output lands in the test's folder
    try:
        code = main(argv)
    finally:
        os.chdir(here)
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err and "Traceback" not in captured.out
    assert code in DOCUMENTED, (argv, captured.err)
    assert all(line.startswith(("tracer", "usage:", " ")) for line in captured.err.splitlines() if "error" in line)
