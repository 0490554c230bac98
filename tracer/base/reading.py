"""How a mechanism with a free orientation is read in a vertical plane through the z axis.

A 3-D position workspace with free intermediates (the 6-3 platform's
orientation) has more than one sensible planar section: the intermediates may
all be free, or some held fixed in a frame turned to the plane (the thesis's
reading of Fig. 3.2: the platform tilts only within the plane).  A mechanism
names the readings it offers and describes each one as plain data, a
:class:`PlaneReading`; :func:`tracer.tasks.readings.reading_plane` turns that
description into the planar task the tracer maps.  The same description
serves ``--plane THETA`` and every plane of a fan (``--fan N``), so the two
can never disagree.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


__all__ = ["DEFAULT_PROBE_RAYS", "PlaneReading"]

#: Global probe rays a reading with free intermediates uses by default (``MapOptions.probe_rays``):
#: enough to seed every sheet the boundary switches to on the thesis's 6-3 planes.
DEFAULT_PROBE_RAYS = 36


@dataclass(frozen=True)
class PlaneReading:
    """One reading of a vertical plane ``theta``: what to section, what to hold fixed, where the plane lies.

    Attributes
    ----------
    name : str
        The reading's name (``"free"``, ``"thesis"``, ...).
    mechanism : Mechanism
        The mechanism to section; it may be the original seen from a frame
        turned to the plane, or carry extra bounded functions (a branch
        selector).
    fixed_indices, fixed_values : tuple
        Intermediates held fixed and their values (radians for angles).
    plane_angle : float
        Angle (radians) of the plane in ``mechanism``'s own frame.
    theta : float
        Angle (radians) of the plane in the original frame (labels, descriptions).
    description : str
        One line saying what is free and what is fixed.
    boundary_only : bool
        Map the boundary only (interior curves of a free reading are many and
        meaningless for the reachable set).
    probe_rays : int
        Global probe rays by default (``MapOptions.probe_rays``).
    extra : dict
        More plain data for the map's description.
    """

    name: str
    mechanism: Any  # a tracer.base.mechanism.Mechanism (mechanism.py imports this module)
    fixed_indices: tuple[int, ...]
    fixed_values: tuple[float, ...]
    plane_angle: float
    theta: float
    description: str
    boundary_only: bool = False
    probe_rays: int = DEFAULT_PROBE_RAYS
    extra: dict[str, Any] = field(default_factory=dict)
