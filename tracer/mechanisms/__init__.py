"""Built-in mechanisms and the name registry."""

from __future__ import annotations

from typing import Callable

from tracer.base.errors import UnknownMechanismError
from tracer.base.mechanism import Mechanism
from tracer.mechanisms.gough_stewart import GoughStewart
from tracer.mechanisms.planar_parallel import PlanarParallel
from tracer.mechanisms.planar_stewart import MODIFIED_LIMITS, STANDARD_LIMITS, PlanarStewart
from tracer.mechanisms.serial3r import Serial3R
from tracer.mechanisms.stewart63 import Stewart63

__all__ = [
    "GoughStewart",
    "PlanarParallel",
    "PlanarStewart",
    "Serial3R",
    "Stewart63",
    "STANDARD_LIMITS",
    "MODIFIED_LIMITS",
    "REGISTRY",
    "get_mechanism",
    "mechanism_names",
]

REGISTRY: dict[str, Callable[..., Mechanism]] = {
    "planar-stewart": PlanarStewart,
    "serial-3r": Serial3R,
    "stewart-6-3": Stewart63,
}


def mechanism_names() -> list[str]:
    """Registered mechanism names."""
    return sorted(REGISTRY)


def get_mechanism(name: str, **kwargs: object) -> Mechanism:
    """Build a registered mechanism by name.

    >>> get_mechanism("planar-stewart").name
    'planar-stewart'
    >>> get_mechanism("hexapod")
    Traceback (most recent call last):
    ...
    tracer.base.errors.UnknownMechanismError: unknown mechanism 'hexapod'; choose one of: planar-stewart, serial-3r, stewart-6-3
    """
    try:
        factory = REGISTRY[name]
    except KeyError:
        raise UnknownMechanismError(
            f"unknown mechanism {name!r}; choose one of: {', '.join(mechanism_names())}"
        ) from None
    return factory(**kwargs)
