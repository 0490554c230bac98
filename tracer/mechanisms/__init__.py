"""Built-in mechanisms, the mechanism families, geometry files and the name registry."""

from __future__ import annotations

import logging
import os
from importlib.metadata import EntryPoint, entry_points
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from tracer.base.errors import InvalidInputError, UnknownMechanismError
from tracer.base.mechanism import Mechanism
from tracer.mechanisms.files import load_mechanism
from tracer.mechanisms.gough_stewart import GoughStewart
from tracer.mechanisms.planar_parallel import PlanarParallel
from tracer.mechanisms.planar_serial import PlanarSerial
from tracer.mechanisms.planar_stewart import MODIFIED_LIMITS, STANDARD_LIMITS, PlanarStewart
from tracer.mechanisms.serial3r import Serial3R
from tracer.mechanisms.stewart63 import Stewart63

logger = logging.getLogger(__name__)

__all__ = [
    "GoughStewart",
    "PlanarParallel",
    "PlanarSerial",
    "PlanarStewart",
    "Serial3R",
    "Stewart63",
    "STANDARD_LIMITS",
    "MODIFIED_LIMITS",
    "REGISTRY",
    "ENTRY_POINT_GROUP",
    "load_mechanism",
    "get_mechanism",
    "mechanism_names",
    "mechanism_from_geometry",
]

REGISTRY: dict[str, Callable[..., Mechanism]] = {
    "planar-stewart": PlanarStewart,
    "serial-3r": Serial3R,
    "stewart-6-3": Stewart63,
}

#: Entry-point group through which other packages register mechanisms for the CLI and
#: :func:`get_mechanism`: each entry point names a factory (a Mechanism class or a function
#: returning one) that accepts ``lo``/``hi`` keyword arguments like the built-ins.
ENTRY_POINT_GROUP = "tracer.mechanisms"


def _entry_points() -> dict[str, EntryPoint]:
    try:
        found = entry_points(group=ENTRY_POINT_GROUP)
    except Exception:  # a broken installation must not break the built-ins
        logger.warning("could not read the %s entry points", ENTRY_POINT_GROUP, exc_info=True)
        return {}
    return {ep.name: ep for ep in found if ep.name not in REGISTRY}


def mechanism_names() -> list[str]:
    """Registered mechanism names: the built-ins and those of the ``tracer.mechanisms`` entry points."""
    return sorted(set(REGISTRY) | set(_entry_points()))


def _is_file(name: str) -> bool:
    return name.lower().endswith(".toml") or os.sep in name or "/" in name


def get_mechanism(name: str | os.PathLike[str], **kwargs: object) -> Mechanism:
    """Build a mechanism from a registered name or a geometry file (``*.toml``).

    Names are the built-ins and the entry points of the group ``tracer.mechanisms``;
    a path is read by :func:`tracer.mechanisms.files.load_mechanism`.  ``kwargs``
    go to the factory (for a file: ``lo``/``hi`` in the family's units override its limits).

    >>> get_mechanism("planar-stewart").name
    'planar-stewart'
    >>> get_mechanism("hexapod")
    Traceback (most recent call last):
    ...
    tracer.base.errors.UnknownMechanismError: unknown mechanism 'hexapod'; choose one of: planar-stewart, serial-3r, stewart-6-3, or give a geometry file FILE.toml
    """
    key = os.fspath(name)
    factory = REGISTRY.get(key)
    if factory is not None:
        return factory(**kwargs)
    if isinstance(name, os.PathLike) or _is_file(key) or Path(key).is_file():
        return load_mechanism(key, **kwargs)
    ep = _entry_points().get(key)
    if ep is None:
        raise UnknownMechanismError(
            f"unknown mechanism {key!r}; choose one of: {', '.join(mechanism_names())}, or give a geometry file FILE.toml"
        )
    try:
        factory = ep.load()
    except Exception as exc:
        raise UnknownMechanismError(f"mechanism {key!r} (entry point {ep.value!r}) failed to load: {exc}") from None
    mech = factory(**kwargs)
    if not isinstance(mech, Mechanism):
        raise UnknownMechanismError(f"mechanism {key!r}: entry point {ep.value!r} returned {type(mech).__name__}, not a Mechanism")
    return mech


def mechanism_from_geometry(geometry: Mapping[str, Any]) -> Mechanism:
    """The mechanism a geometry table describes.

    ``kind = ...``: the content of a geometry file
    (:func:`tracer.mechanisms.files.mechanism_from_dict`; angles in degrees).
    ``mechanism = NAME``: a registered mechanism (``tracer list``) with the
    table's other keys as its constructor's arguments; ``limits`` is a list of
    ``[min, max]`` pairs, one per input, in the constructor's units.

    >>> mechanism_from_geometry({"mechanism": "planar-stewart", "limits": [[1.5, 2], [1.5, 2], [1, 1.7]]}).input_limits.lo.tolist()
    [1.5, 1.5, 1.0]
    >>> mechanism_from_geometry({"kind": "planar-serial", "name": "arm", "links": [2, 1],
    ...                          "joint_limits_deg": [[-90, 90], [-90, 90]]}).input_names
    ('t1', 't2')
    """
    from tracer.mechanisms.files import mechanism_from_dict

    if not isinstance(geometry, Mapping):
        raise InvalidInputError(f"a geometry is a table of keys; got {geometry!r}")
    if "kind" in geometry:
        data = dict(geometry)
        return mechanism_from_dict(data, source=str(data.get("name", "geometry")) + ".toml")
    if "mechanism" not in geometry:
        raise InvalidInputError("the geometry names neither a kind (a geometry file) nor a mechanism (tracer list)")
    kwargs = {k: v for k, v in geometry.items() if k != "mechanism"}
    if "limits" in kwargs:
        pairs = kwargs.pop("limits")
        try:
            arr = np.asarray(pairs, dtype=float)
        except (TypeError, ValueError):
            raise InvalidInputError(f"limits = {pairs!r}: give one [min, max] pair of numbers per input") from None
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise InvalidInputError(f"limits = {pairs!r}: give one [min, max] pair per input")
        kwargs["lo"], kwargs["hi"] = arr[:, 0].tolist(), arr[:, 1].tolist()
    try:
        return get_mechanism(str(geometry["mechanism"]), **kwargs)
    except TypeError as exc:
        raise InvalidInputError(f"mechanism {geometry['mechanism']!r}: {exc}") from None
