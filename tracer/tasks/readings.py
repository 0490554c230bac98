"""A mechanism's reading of a vertical plane as the planar task the tracer maps.

One function serves ``tracer map ... --plane THETA`` and every plane of a fan
(:func:`tracer.maps.fan.map_reading_fan`), so a reading means the same thing
everywhere: the mechanism describes it (:meth:`tracer.base.mechanism.Mechanism.plane_reading`),
this module builds it.
"""

from __future__ import annotations

from typing import Sequence

from tracer.base.errors import InvalidInputError
from tracer.base.mechanism import Mechanism
from tracer.core.standard_form import StandardForm
from tracer.tasks.dedup import Deduplicated
from tracer.tasks.slices import PlaneSection, vertical_plane
from tracer.tasks.task import Accessible, FixedIntermediate

__all__ = ["reading_plane", "FIXED"]

#: The reading of a fixed orientation: every intermediate held at given values.
FIXED = "fixed"


def reading_plane(mechanism: Mechanism, reading: str, theta: float,
                  orientation: Sequence[float] | None = None) -> StandardForm:
    """The vertical plane at ``theta`` (radians) of ``mechanism`` read as ``reading``.

    ``reading = "fixed"`` sections the fixed-intermediate workspace at
    ``orientation`` (radians for angles); any other name is one of
    ``mechanism.plane_readings()``: its intermediates are held as the
    mechanism's :class:`~tracer.base.reading.PlaneReading` says, the rest are
    free, and limits that coincide in the plane are merged.

    Examples
    --------
    >>> import math
    >>> from tracer.mechanisms import Stewart63
    >>> form = reading_plane(Stewart63(), "thesis", math.radians(30.0))
    >>> form.p, form.label_suffix, round(form.describe()["theta_deg"], 9)  # six legs and the branch selector
    (7, ' [0°, 0°] [theta_i = 30°]', 30.0)
    >>> reading_plane(Stewart63(), "tilted", 0.0)
    Traceback (most recent call last):
    ...
    tracer.base.errors.InvalidInputError: reading 'tilted': stewart-6-3 offers 'thesis', 'free'
    """
    if reading == FIXED:
        if orientation is None:
            raise InvalidInputError("reading 'fixed' needs an orientation, one value per intermediate")
        return vertical_plane(FixedIntermediate(mechanism, list(orientation)), theta)
    if orientation is not None:
        raise InvalidInputError(f"reading {reading!r} holds its own intermediates; give no orientation "
                                f"(or the reading 'fixed')")
    spec = mechanism.plane_reading(reading, theta)
    if spec.fixed_indices:
        base = FixedIntermediate(spec.mechanism, list(spec.fixed_values), indices=list(spec.fixed_indices))
    else:
        base = Accessible(spec.mechanism)
    plane: PlaneSection = vertical_plane(base, spec.plane_angle, label_theta=spec.theta, extra=spec.extra)
    return Deduplicated(plane, workspace="reachable", reading=spec.description)
