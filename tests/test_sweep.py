"""Design studies on Dask: a real LocalCluster of two worker processes, started and stopped here.

The designs are planar Stewart platforms at a fixed orientation with one
limit varied (boundary only, ~0.3 s each).  The reference is the same study
run serially in this process; rows must be equal in every column but the
time (exact equality: each design runs the same code on single-threaded
BLAS wherever it runs).  Independent of the tracer, the areas are checked
against shapely's intersection of polygonal annuli (the fixed-orientation workspace of a
planar parallel mechanism is an intersection of annuli).
"""

from __future__ import annotations

import csv
import math
import os
import signal
from pathlib import Path

import numpy as np
import pytest

import tracer
from tracer.studies.rows import read_rows, same_rows
from tracer_cli.main import main

distributed = pytest.importorskip("distributed")

#: 5 x 4 = 20 designs.
STUDY = {
    "geometry": {"mechanism": "planar-stewart"},
    "parameters": {"limits.2.1": "1.6:1.8:5", "limits.0.0": [1.25, 1.3, 1.35, 1.4]},
    "task": {"kind": "fixed", "orientation": [0], "interior": False},
    "measures": ["area", "components", "holes", "corners", "status", "verified", "time"],
}


def _write_study(folder: Path, data: dict = STUDY, name: str = "study.toml") -> Path:
    """The study as a TOML file (the geometry inline)."""
    lines = [f'measures = {_toml(data["measures"])}']
    if "combine" in data:
        lines.append(f'combine = "{data["combine"]}"')
    for table in ("geometry", "parameters", "task"):
        lines.append(f"[{table}]")
        for key, value in data[table].items():
            lines.append(f'"{key}" = {_toml(value)}')
    path = folder / name
    path.write_text("\n".join(lines) + "\n")
    return path


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    c = distributed.Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()


@pytest.fixture(scope="module")
def serial_rows():
    return tracer.sweep(STUDY)


def _assert_same(rows, reference):
    assert [r["design"] for r in rows] == list(range(len(reference)))
    for r, ref in zip(rows, reference):
        assert same_rows(r, ref), (r, ref)


def _csv_keys(path: Path) -> list[str]:
    with open(path, newline="") as fh:
        return [row["key"] for row in csv.DictReader(fh)]


def _annuli_area(lo, hi):
    """Area of the planar Stewart's A[phi = 0], upper half (the home mode), as an intersection of annuli.

    At phi = 0 the legs are |(x, y)|, |(x - 2, y)| and |(x - 1, y)| (base joints C, D, E, the
    platform's ends at x -/+ 1), so the set is three annuli; shapely polygons with 16384 sides per
    circle (relative area error ~1e-8), independent of the tracer.
    """
    from shapely.geometry import Point, box

    region = box(-10.0, 0.0, 10.0, 10.0)
    for centre, r, R in zip((0.0, 2.0, 1.0), lo, hi):
        ring = Point(centre, 0.0).buffer(R, quad_segs=4096).difference(Point(centre, 0.0).buffer(r, quad_segs=4096))
        region = region.intersection(ring)
    return float(region.area)


def test_serial_rows_are_right(serial_rows):
    """Every design closed and verified; every area against the intersection of annuli to 1e-6 relative."""
    assert len(serial_rows) == 20
    assert all(r["status"] == "ok" and r["verified"] for r in serial_rows), serial_rows
    assert all(r["components"] == 1 and r["holes"] == 0 for r in serial_rows)
    for r in serial_rows:
        ref = _annuli_area([r["limits.0.0"], math.sqrt(2.0), 1.0], [2.0, 2.0, r["limits.2.1"]])
        assert abs(r["area"] - ref) < 1e-6 * ref, (r, ref)


def test_cluster_rows_equal_serial(client, serial_rows, tmp_path):
    rows = tracer.sweep(STUDY, client, output=tmp_path / "rows.csv")
    _assert_same(rows, serial_rows)
    keys = _csv_keys(tmp_path / "rows.csv")
    assert sorted(keys) == sorted(r["key"] for r in serial_rows)
    # the CSV reads back to the same rows
    back = sorted(read_rows(tmp_path / "rows.csv", tracer.Study.from_dict(STUDY).columns), key=lambda r: r["design"])
    _assert_same(back, serial_rows)


def test_killed_worker_sweep_completes(client, serial_rows, tmp_path):
    """One worker process is killed after the third row; every design is still there, exactly once."""
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]
    seen = []

    def on_row(row):
        seen.append(row["key"])
        if len(seen) == 3:
            os.kill(victim, signal.SIGKILL)

    rows = tracer.sweep(STUDY, client, output=tmp_path / "rows.csv", on_row=on_row)
    _assert_same(rows, serial_rows)
    keys = _csv_keys(tmp_path / "rows.csv")
    assert len(keys) == 20 and len(set(keys)) == 20
    assert victim not in client.run(os.getpid).values()  # it really died (the nanny started another)


def test_interrupted_sweep_resumes(client, serial_rows, tmp_path):
    """Interrupted after 5 rows (and a last line cut short), resumed: nothing lost, nothing doubled."""
    out = tmp_path / "rows.csv"

    def stop(row, count=[0]):
        count[0] += 1
        if count[0] == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        tracer.sweep(STUDY, client, output=out, on_row=stop)
    first = _csv_keys(out)
    assert len(first) == 5
    with open(out, "a") as fh:  # the run died while writing a row
        fh.write("19,deadbeef,1.8,1.4,ok,0.4")
    with pytest.raises(tracer.InvalidInputError, match="exists"):
        tracer.sweep(STUDY, client, output=out)  # never overwritten by accident
    resumed = []
    rows = tracer.sweep(STUDY, client, output=out, resume=True, on_row=lambda r: resumed.append(r["key"]))
    _assert_same(rows, serial_rows)
    keys = _csv_keys(out)
    assert len(keys) == 20 and len(set(keys)) == 20
    assert set(resumed).isdisjoint(first) and len(resumed) == 15
    # a second resume maps nothing
    again = []
    tracer.sweep(STUDY, client, output=out, resume=True, on_row=lambda r: again.append(r))
    assert again == [] and len(_csv_keys(out)) == 20


def test_cli_sweep_on_running_cluster(client, serial_rows, tmp_path, capsys):
    """``tracer sweep --scheduler ADDRESS``: the first four designs, with their graphs as JSON."""
    study = _write_study(tmp_path, dict(STUDY, parameters={"limits.2.1": [1.6], "limits.0.0": [1.25, 1.3, 1.35, 1.4]}))
    addr = client.scheduler.address
    code = main(["sweep", str(study), "--scheduler", addr, "--graphs", str(tmp_path / "g"), "-q"])
    assert code == 0
    rows = read_rows(tmp_path / "study.csv", tracer.load_study(study).columns)
    _assert_same(sorted(rows, key=lambda r: r["design"]), serial_rows[:4])
    graphs_written = sorted((tmp_path / "g").glob("design-*.json"))
    assert len(graphs_written) == 4
    import graphs

    G = graphs.read_json(graphs_written[0])
    assert abs(G.graph["area"] - serial_rows[0]["area"]) < 1e-9
    assert main(["sweep", str(study), "--scheduler", addr, "-q"]) == 2  # the CSV exists: --resume or --overwrite
    assert "--resume" in capsys.readouterr().err


def test_failing_design_is_a_row(tmp_path):
    """min > max for one design: its row says why, the others map."""
    data = dict(STUDY, parameters={"limits.2.1": [1.7, 0.5]})
    rows = tracer.sweep(data)
    assert rows[0]["status"] == "ok" and rows[0]["verified"] is True
    assert rows[1]["status"].startswith("invalid:") and "l3" in rows[1]["status"]
    assert math.isnan(rows[1]["area"]) and rows[1]["verified"] is False


def test_zip_and_ranges():
    s = tracer.Study.from_dict(dict(STUDY, combine="zip", parameters={"limits.2.1": "1.6:1.8:3",
                                                                        "limits.0.0": [1.2, 1.3, 1.4]}))
    assert [d["params"] for d in s.designs()] == [
        {"limits.2.1": 1.6, "limits.0.0": 1.2}, {"limits.2.1": 1.7, "limits.0.0": 1.3},
        {"limits.2.1": 1.8, "limits.0.0": 1.4}]
    assert s.designs()[1]["geometry"]["limits"][2] == [1.0, 1.7]
    assert len(tracer.Study.from_dict(STUDY).designs()) == 20


@pytest.mark.parametrize("change, named", [
    ({"parameters": {"limits.7.1": [1.0]}}, "limits.7.1"),
    ({"parameters": {"legs.0.1": [1.0]}}, "legs.0.1"),
    ({"parameters": {"limits.2.1": []}}, "limits.2.1"),
    ({"parameters": {"limits.2.1": "1:2:0"}}, "limits.2.1"),
    ({"parameters": {"limits.2.1": "1:2"}}, "limits.2.1"),
    ({"measures": ["area", "perimeter"]}, "perimeter"),
    ({"measures": ["volume"]}, "volume"),
    ({"task": {"kind": "sideways"}}, "sideways"),
    ({"task": {"kind": "fixed", "orientation": [0, 1]}}, "orientation"),
    ({"combine": "zip", "parameters": {"limits.2.1": [1.7, 1.8], "limits.0.0": [1.3]}}, "zip"),
])
def test_bad_study_exit_2(tmp_path, capsys, change, named):
    data = {**STUDY, **change}
    study = _write_study(tmp_path, data)
    code = main(["sweep", str(study), "--serial"])
    err = capsys.readouterr().err
    assert code == 2
    assert named in err and "Traceback" not in err
    with pytest.raises(tracer.StudyError, match=named.replace(".", r"\.")):
        tracer.load_study(study)


def test_fan_on_cluster_equals_serial(client):
    """The planes of a fan mapped on the cluster give the serial fan's areas, moments and volume exactly."""
    from tracer.maps.fan import map_fan
    from tracer.mechanisms import Stewart63
    from tracer.tasks.slices import vertical_plane
    from tracer.tasks.task import FixedIntermediate

    task = FixedIntermediate(Stewart63(), [0.0, 0.0, 0.0])
    opts = tracer.MapOptions(interior=False)
    serial = map_fan(lambda t: vertical_plane(task, t), 4, mirror=True, options=opts)
    parallel = map_fan(lambda t: vertical_plane(task, t), 4, mirror=True, options=opts, executor=client)
    assert serial.failed == [] and serial.sources == parallel.sources
    assert serial.areas.tolist() == parallel.areas.tolist()
    assert serial.moments.tolist() == parallel.moments.tolist()
    assert serial.volume == parallel.volume


def test_spatial_slices_on_cluster_equal_serial(client):
    """The volume's slices mapped on the cluster give the serial slices' areas and volume exactly."""
    from tracer.maps.spatial import _volume, map_spatial
    from tracer.mechanisms import Stewart63
    from tracer.tasks.task import FixedIntermediate

    task = FixedIntermediate(Stewart63(), [0.0, 0.0, 0.0])
    smap = map_spatial(task, volume=False)  # the topology once; the slices twice
    serial = _volume(task, smap, 1, 1e-4, lambda msg: None)
    parallel = _volume(task, smap, 1, 1e-4, lambda msg: None, client)
    assert len(serial[1]) >= 3
    assert serial[0] == parallel[0] and serial[1] == parallel[1]
    assert [z for z, _ in serial[2]] == [z for z, _ in parallel[2]]
    # one Gauss node per interval is coarse (the volume's accuracy is tested in test_stewart63_fixed.py)
    assert 0.8 * 317.877 < serial[0] < 317.877


def test_cli_fan_on_cluster_equals_serial(client, tmp_path):
    """``tracer map stewart-6-3 --fan 4 --orientation 0,0,0 --scheduler ADDRESS`` writes the serial run's fan."""
    import json

    base = ["map", "stewart-6-3", "--fan", "4", "--orientation", "0,0,0", "-q"]
    assert main(base + ["--json", str(tmp_path / "serial.json")]) == 0
    assert main(base + ["--json", str(tmp_path / "dask.json"), "--scheduler", client.scheduler.address]) == 0
    serial, dask = (json.loads((tmp_path / f"{n}.json").read_text()) for n in ("serial", "dask"))
    serial.pop("seconds"), dask.pop("seconds")
    assert serial == dask and serial["statuses"] == ["", "", "", ""]


def test_geometry_file_sweep(tmp_path):
    """A study over a geometry file (examples/rpr_triangle.toml, a 3-RPR): areas against the annuli to 1e-6."""
    from oracles.annuli import annuli_area

    example = Path(__file__).resolve().parents[1] / "examples" / "rpr_triangle.toml"
    (tmp_path / "rpr.toml").write_text(example.read_text())
    (tmp_path / "study.toml").write_text(
        'geometry = "rpr.toml"\nmeasures = ["area", "components", "status", "verified"]\n'
        '[parameters]\n"legs.2.1" = "7:8:3"\n[task]\nkind = "fixed"\norientation = [0]\ninterior = false\n')
    rows = tracer.sweep(tmp_path / "study.toml")
    assert (tmp_path / "study.csv").exists()
    base = np.array([[0, 0], [10, 0], [5, 12]], float)
    platform = np.array([[-1, 0], [1, 0], [0, 1.5]], float)
    for r in rows:
        assert r["status"] == "ok" and r["verified"], r
        ref = annuli_area(base - platform, [6, 6, 4], [10, 10, r["legs.2.1"]])
        assert abs(r["area"] - ref) < 1e-6 * ref, (r, ref)
