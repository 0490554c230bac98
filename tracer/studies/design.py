"""One design of a study: a plain spec in, a plain row out (the task a sweep ships to its workers).

:func:`run_design` is a pure function of its spec (a small :class:`dict`:
geometry, task, measures), so it can run in any process or on any machine
that has this package; it never raises for a design that fails to map: the
row then says why in ``status``.

Tasks (``[task] kind``):

``accessible``
    The workspace with the intermediates free (planar mechanisms).
``fixed``
    ``orientation = [...]``: one value per intermediate, degrees for angles.
    A mechanism with three outputs gives a 3-D map with its volume.
``dextrous``
    ``range = [min, max]`` (degrees for angles) of intermediate ``angle``
    (its name, default the first), the others from ``orientation``.
``fan``
    ``planes = N`` vertical planes through the z axis at the fixed
    ``orientation`` over ``period_deg`` (default 180, right for any mechanism;
    120 for a three-fold symmetric one), the volume by Pappus; ``mirror = true``
    when the section is mirror symmetric.

Every task takes ``tolerance`` (chord tolerance), ``interior`` (trace the
interior curves, default true; fans map boundaries only) and ``probes``.

Measures and their columns:

=============  ======================  ===============================================
measure        columns                 meaning
=============  ======================  ===============================================
``area``       ``area``                planar tasks: the region's area (dextrous: the exact set)
``volume``     ``volume``              3-D tasks (fixed orientation, dextrous, fan)
``z_range``    ``z_min``, ``z_max``    3-D tasks: lowest and highest z of the set
``components`` ``components``          planar tasks: connected pieces of the region
``holes``      ``holes``               planar tasks: holes in them
``corners``    ``corners``             bifurcation points (on the boundary, for planar maps)
``status``     ``status``              ``ok``, or why the design failed (always recorded)
``verified``   ``verified``            the map checked itself (below)
``time``       ``seconds``             wall time of the design's map and measures
=============  ======================  ===============================================

``verified`` is true when the boundary closed, its cycles are simple and
disjoint (:func:`tracer.geometry.cycles.cycles_problem`), and the map's
self-check passed (random feasible configurations inside, face points
feasible: ``WorkspaceMap.check_status`` empty, which is then the ``status``);
for 3-D maps, when every slice or plane closed and the volume is finite.
"""

from __future__ import annotations

import importlib
import logging
import math
import time
from typing import Any, Callable, Mapping

import numpy as np

from tracer.base.errors import InvalidInputError, TracerError
from tracer.base.mechanism import Mechanism
from tracer.base.options import MapOptions, TraceOptions
from tracer.base.parallel import single_threaded
from tracer.base.status import PointKind

__all__ = ["MEASURES", "TASK_KINDS", "build_mechanism", "check_task", "columns_of", "run_design", "set_mechanism_builder"]

logger = logging.getLogger(__name__)

#: The measures a study may record, and their CSV columns.
MEASURES: dict[str, tuple[str, ...]] = {
    "area": ("area",),
    "volume": ("volume",),
    "z_range": ("z_min", "z_max"),
    "components": ("components",),
    "holes": ("holes",),
    "corners": ("corners",),
    "status": ("status",),
    "verified": ("verified",),
    "time": ("seconds",),
}

#: Task kinds and the keys each takes (besides ``kind`` and the map options).
TASK_KINDS: dict[str, tuple[str, ...]] = {
    "accessible": (),
    "fixed": ("orientation",),
    "dextrous": ("range", "angle", "orientation"),
    "fan": ("planes", "orientation", "period_deg", "mirror"),
}
_OPTION_KEYS = ("tolerance", "interior", "probes", "all_components")
_PLANAR = ("area", "components", "holes", "corners", "status", "verified", "time")
_SPATIAL = ("volume", "z_range", "corners", "status", "verified", "time")
_FAN = ("volume", "z_range", "status", "verified", "time")


def columns_of(measures: list[str]) -> list[str]:
    """CSV columns of the measures: ``status`` first (always there), then in the order given.

    >>> columns_of(["area", "time", "z_range"])
    ['status', 'area', 'seconds', 'z_min', 'z_max']
    """
    cols = ["status"]
    for m in measures:
        cols.extend(c for c in MEASURES[m] if c not in cols)
    return cols


#: Turns a geometry table into a mechanism; set by ``tracer/__init__`` (the API layer, which may name
#: the mechanisms) to :func:`tracer.mechanisms.mechanism_from_geometry`.
_BUILDER: Callable[[Mapping[str, Any]], Mechanism] | None = None


def set_mechanism_builder(builder: Callable[[Mapping[str, Any]], Mechanism]) -> None:
    """Use ``builder(geometry) -> Mechanism`` for the designs' geometries (importing ``tracer`` sets the default)."""
    global _BUILDER
    _BUILDER = builder


def build_mechanism(geometry: Mapping[str, Any]) -> Mechanism:
    """The mechanism a geometry table describes (:func:`tracer.mechanisms.mechanism_from_geometry`).

    ``kind = ...`` is the content of a geometry file (angles in degrees);
    ``mechanism = NAME`` a registered mechanism (``tracer list``) with the
    table's other keys as its constructor's arguments, ``limits`` one
    ``[min, max]`` pair per input.

    >>> build_mechanism({"mechanism": "planar-stewart", "limits": [[1.5, 2], [1.5, 2], [1, 1.7]]}).input_limits.lo.tolist()
    [1.5, 1.5, 1.0]
    """
    if _BUILDER is None:  # pragma: no cover - importing tracer.studies imports tracer, which sets it
        raise InvalidInputError("no mechanism builder: import tracer first")
    return _BUILDER(geometry)


def base_geometry(geometry: Mapping[str, Any]) -> dict[str, Any]:
    """The geometry with a built-in's limits written out (so that ``limits.0.1`` is a key path)."""
    out = dict(geometry)
    if "mechanism" in out and "kind" not in out and "limits" not in out:
        mech = build_mechanism(out)
        out["limits"] = [[float(a), float(b)] for a, b in zip(mech.input_limits.lo, mech.input_limits.hi)]
    return out


def _dimension(mech: Mechanism) -> int:
    return int(mech.n_outputs)


def check_task(task: dict[str, Any], measures: list[str], mech: Mechanism) -> tuple[dict[str, Any], list[str]]:
    """Check a task table and the measures against the base mechanism; the task with its defaults.

    Raises
    ------
    InvalidInputError
        Naming the key: an unknown kind or key, a wrong number of values, a
        measure the task does not give.
    """
    kind = task.get("kind")
    if kind not in TASK_KINDS:
        raise InvalidInputError(f"task: kind = {kind!r}; choose one of: {', '.join(TASK_KINDS)}")
    for key in task:
        if key != "kind" and key not in TASK_KINDS[kind] + _OPTION_KEYS:
            raise InvalidInputError(f"task: unknown key {key!r} for kind {kind!r}; it takes "
                                    f"{', '.join(TASK_KINDS[kind] + _OPTION_KEYS)}")
    dim = _dimension(mech)
    names = list(mech.intermediate_names)
    if "orientation" in task or kind in ("fixed", "fan"):
        w = task.get("orientation")
        if not isinstance(w, list) or len(w) != len(names) or not all(_number(x) for x in w):
            raise InvalidInputError(f"task: orientation = {w!r}: give {len(names)} number(s), one per intermediate "
                                    f"{names} (degrees for angles)")
    if kind == "accessible" and dim != 2:
        raise InvalidInputError(f"task: kind = 'accessible' maps planar mechanisms; {mech.name} has {dim} outputs "
                                "(use 'fixed' or 'fan')")
    if kind == "dextrous":
        rng = task.get("range")
        if not isinstance(rng, list) or len(rng) != 2 or not all(_number(x) for x in rng) or rng[0] > rng[1]:
            raise InvalidInputError(f"task: range = {rng!r}: give [min, max] with min <= max (degrees for angles)")
        angle = task.setdefault("angle", names[0] if names else "")
        if angle not in names:
            raise InvalidInputError(f"task: angle = {angle!r}: choose one of the intermediates {names}")
        if dim == 3 and "orientation" not in task:
            task["orientation"] = [0.0] * len(names)
    if kind == "fan":
        if dim != 3:
            raise InvalidInputError(f"task: kind = 'fan' maps 3-D workspaces; {mech.name} has {dim} outputs")
        planes = task.get("planes")
        if isinstance(planes, bool) or not isinstance(planes, int) or planes < 1:
            raise InvalidInputError(f"task: planes = {planes!r}: give a whole number of planes >= 1")
        period = task.setdefault("period_deg", 180.0)
        if not _number(period) or not 0.0 < float(period) <= 360.0:
            raise InvalidInputError(f"task: period_deg = {period!r}: give an angle in (0, 360]")
        if not isinstance(task.setdefault("mirror", False), bool):
            raise InvalidInputError(f"task: mirror = {task['mirror']!r}: give true or false")
    for key, ok in (("tolerance", lambda v: _number(v) and v > 0), ("interior", lambda v: isinstance(v, bool)),
                    ("all_components", lambda v: isinstance(v, bool)),
                    ("probes", lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 0)):
        if key in task and not ok(task[key]):
            raise InvalidInputError(f"task: {key} = {task[key]!r} is not valid")
    allowed = _FAN if kind == "fan" else (_PLANAR if dim == 2 else _SPATIAL)
    for m in measures:
        if m not in allowed:
            what = "a fan" if kind == "fan" else ("a planar task" if dim == 2 else "a 3-D task")
            raise InvalidInputError(f"measures: {m!r} is not a measure of {what}; choose from {', '.join(allowed)}")
    return task, measures


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _options(task: Mapping[str, Any]) -> MapOptions:
    return MapOptions(trace=TraceOptions(chord_tolerance=task.get("tolerance")),
                      interior=bool(task.get("interior", True)) and task["kind"] != "fan",
                      probe_rays=int(task.get("probes", 0)))


def _radians(mech: Mechanism, values: list[float], names: list[str] | None = None) -> list[float]:
    names = list(mech.intermediate_names) if names is None else names
    return [math.radians(v) if n in mech.angle_names else float(v) for v, n in zip(values, names)]


def run_design(spec: Mapping[str, Any], graph_writer: Callable[[Any, str], None] | str | None = None) -> dict[str, Any]:
    """Map one design and measure it: the row ``{design, key, <parameters>, status, <measures>}``.

    Parameters
    ----------
    spec : dict
        ``design`` (index), ``key``, ``params``, ``geometry``, ``task``,
        ``measures`` and optionally ``graph`` (a path for the design's graph).
    graph_writer : callable or str, optional
        ``writer(result, path)`` writing the map's graph to ``spec["graph"]``
        (e.g. ``"tracer_cli.sweep:write_graph"``, imported where the design runs).

    Returns
    -------
    dict
        Plain values (int, float, bool, str, lists); a design that fails has
        its reason in ``status`` and NaN measures.

    Examples
    --------
    >>> row = run_design({"design": 0, "key": "k", "params": {}, "geometry": {"mechanism": "planar-stewart"},
    ...                   "task": {"kind": "fixed", "orientation": [0.0]}, "measures": ["area", "corners"]})
    >>> row["status"], round(row["area"], 6), row["corners"]
    ('ok', 0.363492, 4)
    """
    row: dict[str, Any] = {"design": int(spec["design"]), "key": spec["key"], **dict(spec.get("params", {}))}
    measures = list(spec.get("measures", []))
    values: dict[str, Any] = {}
    t0 = time.perf_counter()
    seconds = math.nan
    try:
        with single_threaded():  # the same bits in every process (tracer.base.parallel)
            result, values = _map_and_measure(spec)
        seconds = time.perf_counter() - t0
        if spec.get("graph") and graph_writer is not None and result is not None:
            writer = _resolve(graph_writer)
            writer(result, str(spec["graph"]))
    except TracerError as exc:
        values = {"status": f"invalid: {exc}"}
    except Exception as exc:  # a design that fails is a row, never the end of the sweep
        logger.debug("design %s failed", spec.get("design"), exc_info=True)
        values = {"status": f"failed: {type(exc).__name__}: {exc}"}
    if not math.isfinite(seconds):
        seconds = time.perf_counter() - t0
    for col in columns_of(measures):
        if col == "seconds":
            row[col] = seconds
        elif col == "status":
            row[col] = values.get("status", "ok")
        elif col == "verified":
            row[col] = bool(values.get("verified", False))
        else:
            row[col] = values.get(col, math.nan)
    return row


def _resolve(writer: Callable[[Any, str], None] | str) -> Callable[[Any, str], None]:
    if callable(writer):
        return writer
    module, _, name = str(writer).partition(":")
    return getattr(importlib.import_module(module), name)


def _map_and_measure(spec: Mapping[str, Any]) -> tuple[Any, dict[str, Any]]:
    from tracer.tasks.task import Accessible, FixedIntermediate

    mech = build_mechanism(spec["geometry"])
    task = dict(spec["task"])
    task, measures = check_task(task, list(spec.get("measures", [])), mech)
    options = _options(task)
    kind = task["kind"]
    dim = _dimension(mech)
    if kind == "fan":
        return _fan(mech, task, options)
    if kind == "dextrous":
        return _dextrous(mech, task, options, dim)
    target = Accessible(mech) if kind == "accessible" else FixedIntermediate(mech, _radians(mech, task["orientation"]))
    if dim == 3:
        from tracer.maps.spatial import map_spatial

        smap = map_spatial(target, options=options, volume="volume" in measures)
        return smap, _spatial_values(smap, "volume" in measures)
    from tracer.maps.workspace import map_workspace

    wmap = map_workspace(target, options=options, all_components=bool(task.get("all_components", True)))
    return wmap, _planar_values(wmap)


def _planar_values(wmap: Any, area: float | None = None) -> dict[str, Any]:
    from tracer.geometry.cycles import boundary_cycles, cycles_problem

    status = wmap.boundary_status or ("" if wmap.boundary else "no boundary cycle")
    rings = boundary_cycles(wmap) if not status else []
    components, holes = _regions(rings)
    problem = cycles_problem(rings) if rings else ""
    check = wmap.stats.get("verified", True) if isinstance(wmap.stats, Mapping) else True
    check_status = str(getattr(wmap, "check_status", "") or "")  # the map's self-check (issue 12)
    check = bool(check) and not check_status
    corners = sum(1 for p in wmap.points if p.kind is PointKind.BIFURCATION and p.on_boundary)
    return {
        "status": f"not closed: {status}" if status else (check_status or "ok"),
        "area": (wmap.area() if area is None else area) if not status else math.nan,
        "components": components if not status else math.nan,
        "holes": holes if not status else math.nan,
        "corners": corners,
        "verified": not status and not problem and bool(check),
    }


def _regions(rings: list[np.ndarray]) -> tuple[int, int]:
    """Components and holes of closed cycles, by nesting depth: a cycle inside an odd number of others is a hole."""
    from shapely.geometry import Point, Polygon

    polys = [Polygon(r).buffer(0) for r in rings if len(r) >= 4]
    polys = [p for p in polys if p.area > 0.0]
    components = holes = 0
    for i, p in enumerate(polys):
        probe = p.representative_point()
        depth = sum(1 for j, q in enumerate(polys) if j != i and q.area > p.area and q.contains(Point(probe.x, probe.y)))
        if depth % 2:
            holes += 1
        else:
            components += 1
    return components, holes


def _spatial_values(smap: Any, with_volume: bool) -> dict[str, Any]:
    closed = len(smap.contours) == len(smap.slices)
    volume = float(smap.volume) if with_volume else math.nan
    ok = closed and (math.isfinite(volume) or not with_volume) and bool(smap.points)
    return {
        "status": "ok" if ok else ("not closed: some slices did not close" if not closed else "no corner found"),
        "volume": volume,
        "z_min": float(smap.z_min),
        "z_max": float(smap.z_max),
        "corners": sum(1 for p in smap.points if p.kind is PointKind.BIFURCATION),
        "verified": ok and math.isfinite(smap.z_min) and math.isfinite(smap.z_max),
    }


def _dextrous(mech: Mechanism, task: Mapping[str, Any], options: MapOptions, dim: int) -> tuple[Any, dict[str, Any]]:
    names = list(mech.intermediate_names)
    index = names.index(task["angle"])
    lo, hi = _radians(mech, list(task["range"]), [task["angle"]] * 2)
    if dim == 3:
        from tracer.maps.spatial_dextrous import map_spatial_dextrous

        fixed = _radians(mech, list(task["orientation"]))
        res = map_spatial_dextrous(mech, fixed, index, (lo, hi), options=options, volume=True)
        return res.result, _spatial_values(res.result, True)
    from tracer.maps.dextrous import map_dextrous

    fixed = None
    if len(names) > 1:
        w = _radians(mech, list(task.get("orientation", [0.0] * len(names))))
        fixed = {i: w[i] for i in range(len(names)) if i != index}
    res = map_dextrous(mech, (lo, hi), index, options=options, fixed=fixed)
    wmap = res.to_workspace_map()
    values = _planar_values(wmap, area=float(res.area_exact))
    return wmap, values


def _fan(mech: Mechanism, task: Mapping[str, Any], options: MapOptions) -> tuple[Any, dict[str, Any]]:
    from tracer.maps.fan import map_fan
    from tracer.tasks.task import FixedIntermediate

    form = FixedIntermediate(mech, _radians(mech, list(task["orientation"])))
    period = math.radians(float(task["period_deg"]))
    res = map_fan(_Section(form), int(task["planes"]), period=period, mirror=bool(task["mirror"]), options=options)
    zs = [float(c.r[:, 1].min()) for m in res.maps if m is not None for c in m.curves if c.on_boundary and c.n_points]
    zs_hi = [float(c.r[:, 1].max()) for m in res.maps if m is not None for c in m.curves if c.on_boundary and c.n_points]
    failed = res.failed
    ok = not failed and math.isfinite(res.volume)
    return res, {
        "status": "ok" if ok else f"not closed: {len(failed)} plane(s) failed, e.g. {failed[0][1] if failed else 'volume NaN'}",
        "volume": float(res.volume),
        "z_min": min(zs) if zs else math.nan,
        "z_max": max(zs_hi) if zs_hi else math.nan,
        "verified": ok,
    }


class _Section:
    """``theta -> vertical_plane(form, theta)`` as a picklable object."""

    def __init__(self, form: Any) -> None:
        self.form = form

    def __call__(self, theta: float) -> Any:
        from tracer.tasks.slices import vertical_plane

        return vertical_plane(self.form, theta)
