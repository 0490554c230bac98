"""The 6-3 platform's readings as fans of vertical planes (thesis eq. 3.12): sections and their symmetry.

``"fixed"`` (a fixed orientation ``A[alpha, beta, gamma]``), ``"thesis"``
(:func:`thesis_plane`: alpha = gamma = 0 in a frame turned to the plane, the
platform tilting only within the plane) and ``"free"`` (all three angles
free), each with its symmetry period and mirror for :func:`tracer.maps.fan.map_fan`.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from tracer.tasks.dedup import Deduplicated
from tracer.base.errors import InvalidInputError
from tracer.maps.fan import THREE_FOLD, FanResult, SectionFactory, fan_angles, map_fan
from tracer.base.options import MapOptions
from tracer.base.parallel import Executor
from tracer.tasks.slices import PlaneSection, vertical_plane
from tracer.core.standard_form import StandardForm
from tracer.tasks.task import FixedIntermediate

__all__ = ["thesis_plane", "stewart63_section", "map_stewart63_fan"]


def thesis_plane(theta: float, *, mechanical: bool = False) -> StandardForm:
    """The 6-3 platform's reachable plane at ``theta``, thesis reading: the platform tilts only within the plane.

    The platform rotates about the horizontal axis normal to the plane (no
    twist, no sideways tilt): ``Stewart63(frame=theta)`` with alpha = gamma = 0,
    sectioned at its own ``y = 0``, which is the original's plane ``theta`` in
    the same ``(rho, z)`` coordinates.  Legs that coincide (the symmetry planes
    0°, 60°, 120°) are merged; elsewhere no two legs coincide and the merge
    keeps all six.  Labels read ``[theta_i = theta]``.

    Parameters
    ----------
    theta : float
        Plane angle in radians.
    mechanical : bool
        Keep the platform joints above the base plane.

    Examples
    --------
    >>> form = thesis_plane(math.radians(30.0))
    >>> form.p, form.label_suffix, round(form.describe()["theta_deg"], 9)  # six legs and the branch selector
    (7, ' [0°, 0°] [theta_i = 30°]', 30.0)
    """
    try:
        value = float(theta)
    except (TypeError, ValueError):
        value = math.nan
    if isinstance(theta, bool) or not math.isfinite(value):
        raise InvalidInputError(f"plane angle {theta!r} must be a finite number of radians")
    from tracer.mechanisms.stewart63 import Stewart63

    theta = value
    # the in-plane tilt family has two assembly branches, a pose and its mirror image in the base plane;
    # z - k sin(beta) >= 0 keeps the radiating pose's one.  On a grid of every feasible (rho, z, beta)
    # |z - k sin beta| >= 2.6 with k = 3 for theta mod 120° within 30° of 0° or 120°, k = -3 within 30°
    # of 60° (a grid every 10°): the selector never binds (tests/test_fan.py), it only keeps random
    # probe starts on the radiating pose's branch.
    reduced = math.fmod(math.fmod(theta, THREE_FOLD) + THREE_FOLD, THREE_FOLD)
    k = 3.0 if abs(reduced - math.pi / 3.0) >= math.pi / 6.0 - 1e-12 else -3.0
    base = FixedIntermediate(Stewart63(mechanical=mechanical, frame=theta, branch=k), [0.0, 0.0], indices=[0, 2])
    deg = math.degrees(theta)
    basis = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    plane = PlaneSection(base, [0.0, 1.0, 0.0], 0.0, basis, ("rho", "z"), f" [theta_i = {deg:g}°]",
                         {"section": "vertical", "theta": theta, "theta_deg": deg, "frame": theta,
                          "tilt": "beta, about the plane's normal"})
    merged = Deduplicated(plane)
    merged.workspace = "reachable"
    merged.reading = "thesis: alpha = gamma = 0 in the plane's frame (the platform tilts within the plane)"
    return merged


def stewart63_section(reading: str = "thesis", orientation: Sequence[float] | None = None,
                      mechanical: bool = False) -> tuple[SectionFactory, float, bool]:
    """The 6-3 platform's plane at ``theta`` for a reading, with its symmetry ``(section, period, mirror)``.

    ``"thesis"``: :func:`thesis_plane` (period 120°, mirror symmetric).
    ``"fixed"``: the fixed orientation ``orientation = (alpha, beta, gamma)``
    (radians, default level), ``vertical_plane(FixedIntermediate(...), theta)``;
    three-fold when alpha = beta = 0, mirror symmetric when alpha = gamma = 0.
    ``"free"``: all three angles free, ``Deduplicated(vertical_plane(Accessible(...), theta))``
    (period 120°, mirror symmetric); map it with ``MapOptions(interior=False, probe_rays=36)``.

    >>> _, period, mirror = stewart63_section("fixed", [0.0, 0.1, 0.0])
    >>> round(math.degrees(period)), mirror
    (180, True)
    """
    from tracer.mechanisms.stewart63 import Stewart63

    if reading == "thesis":
        if orientation is not None:
            raise InvalidInputError("reading 'thesis' fixes alpha = gamma = 0 itself; give no orientation")
        return (lambda t: thesis_plane(t, mechanical=mechanical)), THREE_FOLD, True
    if reading == "fixed":
        try:
            w = [0.0, 0.0, 0.0] if orientation is None else [float(x) for x in orientation]
        except (TypeError, ValueError):
            w = []
        if len(w) != 3 or not all(math.isfinite(x) for x in w):
            raise InvalidInputError(f"orientation {orientation!r}: give three finite angles (alpha, beta, gamma) in radians")
        task = FixedIntermediate(Stewart63(mechanical=mechanical), w)
        period = THREE_FOLD if w[0] == 0.0 and w[1] == 0.0 else math.pi
        return (lambda t: vertical_plane(task, t)), period, (w[0] == 0.0 and w[2] == 0.0)
    if reading == "free":
        if orientation is not None:
            raise InvalidInputError("reading 'free' leaves all three angles free; give no orientation")
        from tracer.tasks.task import Accessible

        free_task = Accessible(Stewart63(mechanical=mechanical))

        def free_plane(t: float) -> StandardForm:
            merged = Deduplicated(vertical_plane(free_task, t))
            merged.workspace = "reachable"
            merged.reading = "free: alpha, beta, gamma free"
            return merged

        return free_plane, THREE_FOLD, True
    raise InvalidInputError(f"reading {reading!r}: give 'thesis', 'free' or 'fixed' (or pass a section callable to map_fan)")


def map_stewart63_fan(
    reading: str = "thesis",
    *,
    orientation: Sequence[float] | None = None,
    mechanical: bool = False,
    n_planes: int = 24,
    options: MapOptions | None = None,
    progress: Callable[[str], None] | None = None,
    executor: Executor | None = None,
) -> FanResult:
    """The 6-3 platform's workspace from ``n_planes`` planes over one symmetry period, with its volume.

    Parameters
    ----------
    reading : {"thesis", "fixed"}
        :func:`stewart63_section`.
    orientation : sequence of 3 float, optional
        ``(alpha, beta, gamma)`` in radians for ``"fixed"`` (level by default).
    mechanical : bool
        Keep the platform joints above the base plane.
    n_planes : int
        ``N_P`` of eq. 3.12: planes at ``i / N_P * period`` (120°, or 180°
        for an orientation without the three-fold symmetry); planes
        equivalent by symmetry are mapped once (24 planes: 7 maps).
    options : MapOptions, optional
    progress : callable, optional
        Called with one line per plane.
    executor : Executor, optional
        Map the planes there, e.g. a ``distributed.Client`` (:func:`tracer.maps.fan.map_fan`).

    Returns
    -------
    FanResult
    """
    section, period, mirror = stewart63_section(reading, orientation, mechanical)
    if options is None and reading in ("thesis", "free"):
        # sheets the boundary switches to are seeded, and every plane is verified, by global probes
        options = MapOptions(interior=False, probe_rays=36)
    return map_fan(section, fan_angles(n_planes, period), period=period, mirror=mirror,
                   options=options, progress=progress, executor=executor)
