"""Design studies: a base geometry, the parameters to vary, a task and the measures to record.

A study file (TOML) reads::

    geometry = "planar_stewart.toml"   # a geometry file beside the study, or an inline [geometry] table
    output = "sweep.csv"               # default: the study's name with .csv, beside it
    graphs = "sweep_graphs"            # optional: each design's graph as JSON in this folder
    combine = "cross"                  # "cross" (every combination, default) or "zip" (in step)
    measures = ["area", "components", "holes", "corners", "status", "verified", "time"]

    [parameters]                       # key path in the geometry = a list, or "start:stop:count"
    "limits.2.1" = "1.6:1.9:4"
    "limits.0.0" = [1.35, 1.41421356]

    [task]
    kind = "fixed"                     # accessible | fixed | dextrous | fan
    orientation = [0]                  # degrees for angles

A key path walks the geometry's tables by name and its arrays by index from 0:
``legs.0.1`` is the upper stroke of the first leg, ``limits`` the whole limits
array.  Relative paths are taken from the study file's folder.

Each design becomes a small, plain :class:`dict` (its geometry with the
parameters set, the task and the measures); :func:`tracer.studies.design.run_design`
turns one into a row anywhere, so the designs can be mapped on a cluster.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from tracer.base.errors import InvalidInputError, TracerError
from tracer.studies.design import (
    MEASURES,
    base_geometry,
    build_mechanism,
    check_task,
    columns_of,
)

__all__ = ["StudyError", "Study", "load_study", "key_path_get", "key_path_set", "parse_values"]

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


class StudyError(InvalidInputError):
    """A study file that cannot be run: the message names the file and the key."""


_TOP_KEYS = ("geometry", "output", "graphs", "combine", "measures", "parameters", "task", "name")


@dataclass
class Study:
    """A parsed, checked study: its designs are ready to be mapped.

    Attributes
    ----------
    geometry : dict
        The base geometry (plain TOML data).
    parameters : dict
        Key path -> list of values, in file order.
    combine : str
        ``"cross"`` or ``"zip"``.
    task : dict
        The checked task table (angles in degrees, as in the file).
    measures : list of str
        The measures to record, in file order (``status`` is always recorded).
    output, graphs : Path or None
        Where the rows (CSV) and the graphs (JSON) go.
    source : str
        The file the study came from (or ``"<study>"``), for messages.
    """

    geometry: dict[str, Any]
    parameters: dict[str, list[Any]]
    combine: str = "cross"
    task: dict[str, Any] = field(default_factory=lambda: {"kind": "accessible"})
    measures: list[str] = field(default_factory=lambda: ["area", "status", "time"])
    output: Path | None = None
    graphs: Path | None = None
    source: str = "<study>"

    @property
    def columns(self) -> list[str]:
        """CSV columns: ``design``, ``key``, the parameters' key paths, then the measures' columns."""
        return ["design", "key", *self.parameters, *columns_of(self.measures)]

    def designs(self) -> list[dict[str, Any]]:
        """Every design as a plain spec for :func:`tracer.studies.design.run_design`, in order.

        Examples
        --------
        >>> s = Study.from_dict({"geometry": {"mechanism": "planar-stewart"},
        ...                      "parameters": {"limits.2.1": "1.6:1.8:3"}, "task": {"kind": "fixed", "orientation": [0]}})
        >>> [d["params"] for d in s.designs()]
        [{'limits.2.1': 1.6}, {'limits.2.1': 1.7}, {'limits.2.1': 1.8}]
        """
        names = list(self.parameters)
        lists = [self.parameters[n] for n in names]
        combos = itertools.product(*lists) if self.combine == "cross" else zip(*lists)
        out = []
        for index, values in enumerate(combos):
            params = dict(zip(names, values))
            geometry = copy.deepcopy(self.geometry)
            for name, value in params.items():
                key_path_set(geometry, name, value)
            out.append({
                "design": index,
                "key": design_key(params),
                "params": params,
                "geometry": geometry,
                "task": dict(self.task),
                "measures": list(self.measures),
            })
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], base_dir: Path | str | None = None, source: str = "<study>") -> "Study":
        """Check a study given as plain data (what the TOML file holds); relative paths from ``base_dir``.

        Raises
        ------
        StudyError
            Naming the key: an unknown key or key path, an empty list or range,
            a count of 0, an unknown measure or task kind, lists of different
            lengths to zip, a geometry that does not build.
        """
        base = Path(base_dir) if base_dir is not None else Path.cwd()
        where = source
        if not isinstance(data, Mapping):
            raise StudyError(f"{where}: a study is a table of keys; got {type(data).__name__}")
        for key in data:
            if key not in _TOP_KEYS:
                raise StudyError(f"{where}: unknown key {key!r}; a study has the keys {', '.join(_TOP_KEYS)}")
        geometry = _geometry(data.get("geometry"), base, where)
        try:
            geometry = base_geometry(geometry)
            mech = build_mechanism(geometry)
        except TracerError as exc:
            raise StudyError(f"{where}: geometry: {exc}") from None
        combine = data.get("combine", "cross")
        if combine not in ("cross", "zip"):
            raise StudyError(f"{where}: combine = {combine!r}: give 'cross' (every combination) or 'zip' (in step)")
        raw = data.get("parameters", {})
        if not isinstance(raw, Mapping) or not raw:
            raise StudyError(f"{where}: [parameters]: give at least one key path to vary, e.g. \"limits.2.1\" = \"1.6:1.9:4\"")
        parameters: dict[str, list[Any]] = {}
        for name, spec in raw.items():
            try:
                key_path_get(geometry, name)
            except KeyError as exc:
                raise StudyError(f"{where}: parameters: key path {name!r} is not in the geometry ({exc.args[0]})") from None
            parameters[name] = parse_values(spec, f"{where}: parameters: {name!r}")
        if combine == "zip":
            lengths = {n: len(v) for n, v in parameters.items()}
            if len(set(lengths.values())) > 1:
                raise StudyError(f"{where}: combine = 'zip' needs lists of one length; got "
                                 + ", ".join(f"{n!r}: {k}" for n, k in lengths.items()))
        task = data.get("task", {"kind": "accessible"})
        if not isinstance(task, Mapping):
            raise StudyError(f"{where}: [task] must be a table, e.g. kind = \"fixed\"")
        measures = data.get("measures", ["area", "status", "time"])
        if isinstance(measures, str) or not isinstance(measures, list) or not measures:
            raise StudyError(f"{where}: measures = {measures!r}: give a list, e.g. [\"area\", \"status\", \"time\"]")
        for m in measures:
            if m not in MEASURES:
                raise StudyError(f"{where}: measures: unknown measure {m!r}; choose from {', '.join(MEASURES)}")
        try:
            task, measures = check_task(dict(task), list(dict.fromkeys(measures)), mech)
        except TracerError as exc:
            raise StudyError(f"{where}: {exc}") from None
        output = data.get("output")
        graphs = data.get("graphs")
        for key, value in (("output", output), ("graphs", graphs)):
            if value is not None and not isinstance(value, str):
                raise StudyError(f"{where}: {key} = {value!r} must be a path (a string)")
        return cls(geometry, parameters, combine, task, measures,
                   base / output if output else None, base / graphs if graphs else None, source)


def load_study(path: str | Path) -> Study:
    """Read and check a study file; its CSV goes beside it (``NAME.csv``) unless it says ``output``.

    Raises
    ------
    StudyError
        For a missing or unreadable file, bad TOML, or a bad key (naming it).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise StudyError(f"study file {str(path)!r}: cannot read it ({exc.strerror or exc})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"study file {str(path)!r}: not valid TOML ({exc})") from None
    study = Study.from_dict(data, path.parent, source=f"study file {str(path)!r}")
    if study.output is None:
        study.output = path.with_suffix(".csv")
    return study


def _geometry(value: Any, base: Path, where: str) -> dict[str, Any]:
    if value is None:
        raise StudyError(f"{where}: missing key 'geometry': give a geometry file (geometry = \"robot.toml\") "
                         "or an inline table ([geometry] with kind = ... or mechanism = ...)")
    if isinstance(value, Mapping):
        return copy.deepcopy(dict(value))
    if not isinstance(value, str):
        raise StudyError(f"{where}: geometry = {value!r}: give a file name or a table")
    path = base / value
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
        data.setdefault("name", path.stem)  # a geometry file's name defaults to its stem
        return data
    except OSError as exc:
        raise StudyError(f"{where}: geometry = {value!r}: cannot read {str(path)!r} ({exc.strerror or exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"{where}: geometry = {value!r}: {str(path)!r} is not valid TOML ({exc})") from None


def _steps(path: str) -> list[str]:
    return path.split(".") if path else []


def key_path_get(data: Any, path: str) -> Any:
    """The value at a key path (tables by key, arrays by index from 0).

    Raises ``KeyError`` with a reason when the path is not in ``data``.

    >>> key_path_get({"legs": [[4, 9], [5, 9]]}, "legs.1.0")
    5
    >>> key_path_get({"legs": [[4, 9]]}, "legs.3")
    Traceback (most recent call last):
    ...
    KeyError: "'legs' has 1 entries; index 3 is out of range"
    """
    node, walked = data, []
    for step in _steps(path):
        where = ".".join(walked) or "the geometry"
        if isinstance(node, Mapping):
            if step not in node:
                raise KeyError(f"{where!r} has no key {step!r}; it has {', '.join(map(repr, node)) or 'none'}")
            node = node[step]
        elif isinstance(node, list):
            if not step.isdigit():
                raise KeyError(f"{where!r} is an array; give an index from 0, not {step!r}")
            if int(step) >= len(node):
                raise KeyError(f"{where!r} has {len(node)} entries; index {int(step)} is out of range")
            node = node[int(step)]
        else:
            raise KeyError(f"{where!r} is a value ({node!r}), not a table or an array")
        walked.append(step)
    if not walked:
        raise KeyError("the key path is empty")
    return node


def key_path_set(data: Any, path: str, value: Any) -> None:
    """Set the value at an existing key path (see :func:`key_path_get`)."""
    steps = _steps(path)
    parent = key_path_get(data, ".".join(steps[:-1])) if len(steps) > 1 else data
    last = steps[-1]
    if isinstance(parent, list):
        parent[int(last)] = value
    else:
        parent[last] = value


def parse_values(spec: Any, where: str) -> list[Any]:
    """A parameter's values: a non-empty list, or ``"start:stop:count"`` (``count`` values, ends included).

    >>> parse_values("1:2:3", "x")
    [1.0, 1.5, 2.0]
    >>> parse_values("1:2:0", "x")
    Traceback (most recent call last):
    ...
    tracer.studies.study.StudyError: x = '1:2:0': the count must be a whole number >= 1
    """
    if isinstance(spec, list):
        if not spec:
            raise StudyError(f"{where} = []: the list is empty; give at least one value")
        return list(spec)
    if isinstance(spec, str):
        parts = spec.split(":")
        if len(parts) != 3:
            raise StudyError(f"{where} = {spec!r}: a range is \"start:stop:count\", e.g. \"1.6:1.9:4\"")
        try:
            start, stop = float(parts[0]), float(parts[1])
        except ValueError:
            raise StudyError(f"{where} = {spec!r}: start and stop must be numbers") from None
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise StudyError(f"{where} = {spec!r}: start and stop must be finite")
        try:
            count = int(parts[2])
        except ValueError:
            count = -1
        if count < 1:
            raise StudyError(f"{where} = {spec!r}: the count must be a whole number >= 1")
        if count == 1:
            return [start]
        return [float(v) for v in np.round(np.linspace(start, stop, count), 12)]
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return [spec]
    raise StudyError(f"{where} = {spec!r}: give a list of values or a range \"start:stop:count\"")


def design_key(params: Mapping[str, Any]) -> str:
    """A short stable name of a design's parameter values (what ``--resume`` matches).

    >>> design_key({"limits.2.1": 1.7}) == design_key({"limits.2.1": 1.7})
    True
    """
    text = json.dumps(params, sort_keys=True, separators=(",", ":"))
    return hashlib.sha1(text.encode()).hexdigest()[:12]
