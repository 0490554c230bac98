"""Geometry files: mechanisms described in TOML, read with :func:`load_mechanism`.

A file names its family with ``kind`` and gives the joint tables; lengths are
in the file's own unit, **angles in degrees** (the Python classes take radians).

``kind = "planar-parallel"`` (a 3-RPR, :class:`~tracer.mechanisms.planar_parallel.PlanarParallel`)::

    base = [[0, 0], [10, 0], [3, 8]]        # three [x, y], world frame
    platform = [[0, 0], [4, 0], [1, 3]]     # three [x, y], platform frame (origin = working point)
    legs = [[4, 9], [4, 9], [4, 9]]         # three [min, max] strokes
    home = [5, 3, 0]                        # optional [x, y, phi_deg]

``kind = "gough-stewart"`` (a 6-6, :class:`~tracer.mechanisms.gough_stewart.GoughStewart`)::

    base = [[10, 0, 0], ...]                # six [x, y, z], or a circular layout:
    # base = { radius = 10, angles_deg = [-10, 10, 110, 130, 230, 250], z = 0 }
    platform = [[5, 0, 0], ...]             # six [x, y, z] in the platform frame, or a circular layout
    legs = [[10, 16], ...]                  # six [min, max]
    home = [0, 0, 12, 0, 0, 0]              # optional [x, y, z, alpha_deg, beta_deg, gamma_deg]
    base_max_deg = 40                       # optional passive-joint limits: a number or six
    platform_max_deg = 40
    base_axes = [0, 0, 1]                   # optional joint axes: one [x, y, z] or six
    platform_axes = [0, 0, -1]

``kind = "planar-serial"`` (an nR arm, :class:`~tracer.mechanisms.planar_serial.PlanarSerial`)::

    links = [3, 2, 1]
    joint_limits_deg = [[-120, 120], [-120, 120], [-120, 120]]
    home_deg = [0, 0, 0]                    # optional

Every file may give ``name`` (default: the file's stem).  Anything wrong
raises :class:`~tracer.base.errors.GeometryFileError` naming the file, the key
and the value.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from tracer.base.errors import GeometryFileError, InvalidInputError
from tracer.base.mechanism import Mechanism
from tracer.mechanisms.gough_stewart import GoughStewart, circular_layout
from tracer.mechanisms.planar_parallel import PlanarParallel
from tracer.mechanisms.planar_serial import PlanarSerial

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["KINDS", "load_mechanism", "mechanism_from_dict"]


class _Reader:
    """Typed access to the keys of one file, with errors that name the file, key and value."""

    def __init__(self, data: dict[str, Any], source: str, kind: str, known: Sequence[str]) -> None:
        self.data, self.source, self.kind = data, source, kind
        unknown = sorted(set(data) - set(known) - {"kind", "name"})
        if unknown:
            self.fail(unknown[0], data[unknown[0]], f"is not a key of a {kind} file; the keys are: "
                      f"{', '.join(['kind', 'name', *known])}")

    def fail(self, key: str, value: object, what: str) -> None:
        raise GeometryFileError(f"{self.source}: key {key!r} = {value!r} {what}")

    def require(self, key: str) -> Any:
        if key not in self.data:
            raise GeometryFileError(f"{self.source}: missing key {key!r} (a {self.kind} file needs it)")
        return self.data[key]

    def number(self, key: str, value: object, where: str = "") -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(key, self.data.get(key, value), f"{where}holds {value!r}, which is not a finite number")
        return float(value)  # type: ignore[arg-type]

    def numbers(self, key: str, value: object, count: int | None, what: str) -> list[float]:
        if not isinstance(value, list):
            self.fail(key, value, f"must be a list of {what}")
        if count is not None and len(value) != count:  # type: ignore[arg-type]
            self.fail(key, value, f"has {len(value)} entries; give {count} ({what})")  # type: ignore[arg-type]
        return [self.number(key, x) for x in value]  # type: ignore[union-attr]

    def table(self, key: str, rows: int, cols: int, what: str, value: object = None) -> np.ndarray:
        value = self.require(key) if value is None else value
        if not isinstance(value, list) or not all(isinstance(r, list) for r in value):
            self.fail(key, value, f"must be a list of {rows} {what}, each [{', '.join(['...'] * cols)}] of {cols} numbers")
        if len(value) != rows:
            self.fail(key, value, f"has {len(value)} {what}; a {self.kind} needs {rows}")
        out = np.empty((rows, cols))
        for i, row in enumerate(value):
            if len(row) != cols:
                self.fail(key, value, f"entry {i + 1} = {row!r} has {len(row)} numbers; give {cols}")
            for j, x in enumerate(row):
                out[i, j] = self.number(key, x, f"entry {i + 1} ")
        return out

    def pairs(self, key: str, rows: int, what: str, positive: bool) -> tuple[list[float], list[float]]:
        tab = self.table(key, rows, 2, what)
        for i, (a, b) in enumerate(tab):
            if a > b:
                self.fail(key, self.data[key], f"entry {i + 1} = [{a:g}, {b:g}] has min {a:g} > max {b:g}; give [min, max]")
            if positive and a <= 0.0:
                self.fail(key, self.data[key], f"entry {i + 1} = [{a:g}, {b:g}]: a leg's min {a:g} must be positive")
        return tab[:, 0].tolist(), tab[:, 1].tolist()

    def points(self, key: str, rows: int, cols: int) -> np.ndarray:
        value = self.require(key)
        if isinstance(value, dict):  # circular layout
            if cols != 3:
                self.fail(key, value, "must be a list of points (circular layouts are for gough-stewart files)")
            extra = sorted(set(value) - {"radius", "angles_deg", "z"})
            if extra:
                self.fail(key, value, f"has unknown layout key {extra[0]!r}; a circular layout has radius, angles_deg, z")
            for k in ("radius", "angles_deg"):
                if k not in value:
                    raise GeometryFileError(f"{self.source}: missing key '{key}.{k}' of the circular layout")
            radius = self.number(key, value["radius"], "radius ")
            if radius <= 0.0:
                self.fail(key, value, f"has radius {radius:g}; give a positive radius")
            angles = self.numbers(key, value["angles_deg"], rows, "angles in degrees")
            z = self.number(key, value.get("z", 0.0), "z ")
            return circular_layout(radius, angles, z)
        return self.table(key, rows, cols, "joints")

    def distinct(self, base: np.ndarray, platform: np.ndarray) -> None:
        scale = max(1.0, float(np.max(np.abs(base))), float(np.max(np.abs(platform))))
        n = base.shape[0]
        for i in range(n):
            for j in range(i + 1, n):
                if (np.linalg.norm(base[i] - base[j]) <= 1e-12 * scale
                        and np.linalg.norm(platform[i] - platform[j]) <= 1e-12 * scale):
                    self.fail("base", self.data["base"],
                              f"has joints {i + 1} and {j + 1} coincident at {base[i].tolist()}, and so are their "
                              f"platform joints ({platform[i].tolist()}): the two legs are one and the map is "
                              "degenerate; move one of the joints")


def _planar_parallel(r: _Reader, name: str, overrides: dict[str, Any]) -> Mechanism:
    base = r.points("base", 3, 2)
    platform = r.points("platform", 3, 2)
    lo, hi = r.pairs("legs", 3, "legs", positive=True)
    r.distinct(base, platform)
    home = None
    if "home" in r.data:
        h = r.numbers("home", r.data["home"], 3, "x, y, phi_deg")
        home = (h[0], h[1], math.radians(h[2]))
    fixed_modes = r.data.get("fixed_orientation_modes", "all")
    if fixed_modes not in ("all", "home"):
        r.fail("fixed_orientation_modes", fixed_modes, "'all' (every assembly mode) or 'home' (the home mode only)")
    kw: dict[str, Any] = {"lo": lo, "hi": hi, "home": home, "name": name, "fixed_orientation_modes": fixed_modes,
                          **overrides}
    return PlanarParallel(base, platform, **kw)


def _gough_stewart(r: _Reader, name: str, overrides: dict[str, Any]) -> Mechanism:
    base = r.points("base", 6, 3)
    platform = r.points("platform", 6, 3)
    lo, hi = r.pairs("legs", 6, "legs", positive=True)
    r.distinct(base, platform)
    kw: dict[str, Any] = {"lo": lo, "hi": hi, "name": name}
    if "home" in r.data:
        h = r.numbers("home", r.data["home"], 6, "x, y, z, alpha_deg, beta_deg, gamma_deg")
        kw["home"] = h[:3] + [math.radians(a) for a in h[3:]]
    for key in ("base_max_deg", "platform_max_deg"):
        if key in r.data:
            val = r.data[key]
            lims = [r.number(key, val)] if not isinstance(val, list) else r.numbers(key, val, 6, "angles in degrees")
            if any(not 0.0 < a <= 180.0 for a in lims):
                r.fail(key, val, "must be angles in degrees within (0, 180]")
            kw[key] = lims[0] if not isinstance(val, list) else lims
    for key in ("base_axes", "platform_axes"):
        if key in r.data:
            val = r.data[key]
            if isinstance(val, list) and val and not isinstance(val[0], list):
                axes = np.asarray(r.numbers(key, val, 3, "x, y, z of one axis for every joint"))
            else:
                axes = r.table(key, 6, 3, "axes")
            if np.any(np.linalg.norm(np.atleast_2d(axes), axis=1) == 0.0):
                r.fail(key, val, "has a zero axis; give non-zero directions")
            kw[key] = axes
    kw.update(overrides)
    return GoughStewart(base, platform, **kw)


def _planar_serial(r: _Reader, name: str, overrides: dict[str, Any]) -> Mechanism:
    links = r.numbers("links", r.require("links"), None, "link lengths")
    if len(links) < 2:
        r.fail("links", r.data["links"], "must give at least two link lengths")
    for x in links:
        if x <= 0.0:
            r.fail("links", r.data["links"], f"holds {x:g}; link lengths must be positive")
    lo, hi = r.pairs("joint_limits_deg", len(links), "joint limits (one [min, max] per link)", positive=False)
    kw: dict[str, Any] = {"lo": np.radians(lo).tolist(), "hi": np.radians(hi).tolist(), "name": name}
    if "home_deg" in r.data:
        h = r.numbers("home_deg", r.data["home_deg"], len(links), "joint angles in degrees")
        if any(not a <= x <= b for x, a, b in zip(h, lo, hi)):
            r.fail("home_deg", r.data["home_deg"], "lies outside joint_limits_deg; give angles within the limits")
        kw["home"] = np.radians(h).tolist()
    kw.update(overrides)
    return PlanarSerial(links, **kw)


#: kind -> (keys a file may give besides kind and name, builder).
KINDS: dict[str, tuple[tuple[str, ...], Callable[[_Reader, str, dict[str, Any]], Mechanism]]] = {
    "planar-parallel": (("base", "platform", "legs", "home", "fixed_orientation_modes"), _planar_parallel),
    "gough-stewart": (("base", "platform", "legs", "home", "base_max_deg", "platform_max_deg", "base_axes",
                       "platform_axes"), _gough_stewart),
    "planar-serial": (("links", "joint_limits_deg", "home_deg"), _planar_serial),
}


def mechanism_from_dict(data: dict[str, Any], source: str = "<geometry>", **overrides: Any) -> Mechanism:
    """Build a mechanism from the parsed content of a geometry file.

    ``overrides`` go to the family's constructor in its own units (``lo``/``hi``
    in radians for serial arms), e.g. the command line's ``--limits``.

    >>> m = mechanism_from_dict({"kind": "planar-serial", "links": [3, 2, 1],
    ...                          "joint_limits_deg": [[-120, 120]] * 3}, source="arm.toml")
    >>> m.name, m.input_names
    ('arm', ('t1', 't2', 't3'))
    >>> mechanism_from_dict({"kind": "hexapod"}, source="h.toml")
    Traceback (most recent call last):
    ...
    tracer.base.errors.GeometryFileError: h.toml: key 'kind' = 'hexapod' is not a mechanism kind; give one of: gough-stewart, planar-parallel, planar-serial
    """
    if "kind" not in data:
        raise GeometryFileError(f"{source}: missing key 'kind'; give one of: {', '.join(sorted(KINDS))}")
    kind = data["kind"]
    if kind not in KINDS:
        raise GeometryFileError(f"{source}: key 'kind' = {kind!r} is not a mechanism kind; give one of: "
                                f"{', '.join(sorted(KINDS))}")
    known, build = KINDS[kind]
    reader = _Reader(data, source, kind, known)
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        reader.fail("name", name, "must be a non-empty string")
    try:
        return build(reader, name, overrides)
    except GeometryFileError:
        raise
    except InvalidInputError as exc:  # the family's own check (home, rank, ...): say which file
        raise GeometryFileError(f"{source}: {exc}") from None


def load_mechanism(path: str | Path, **overrides: Any) -> Mechanism:
    """Read a geometry file (TOML) and build its mechanism; see the module docstring for the keys.

    Raises
    ------
    GeometryFileError
        The file is missing, is not TOML, or a key is missing or wrong (the message names both).
    """
    p = Path(path)
    try:
        text = p.read_bytes()
    except OSError as exc:
        raise GeometryFileError(f"{p}: cannot read the geometry file ({exc.strerror or exc})") from None
    try:
        data = tomllib.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise GeometryFileError(f"{p}: not a valid TOML file: {exc}") from None
    return mechanism_from_dict(data, str(p), **overrides)
