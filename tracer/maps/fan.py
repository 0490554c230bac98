"""A 3-D workspace from a fan of vertical planes through the z axis (thesis eq. 3.12), with its volume.

Each plane ``theta`` is mapped as a planar workspace in ``(rho, z)``,
``rho = x cos theta + y sin theta`` of either sign, so one full plane covers
the half-planes ``theta`` (``rho >= 0``) and ``theta + pi`` (``rho <= 0``).
Pappus's theorem in cylindrical coordinates gives the volume::

    V = \\int_0^pi M(theta) dtheta,   M(theta) = \\iint_{plane theta} |rho| dA.

``M`` has period ``pi``, and a shorter one for a symmetric mechanism: the 6-3
platform is three-fold symmetric, so the thesis maps ``theta_i = i / N_P * 120°``
(eq. 3.12) and ``V = (3/2) \\int_0^{2 pi / 3} M dtheta``.  For any period ``p``
of ``M``, ``V = (pi / p) \\int_0^p M dtheta``, integrated by the periodic
trapezoid rule (on equally spaced planes ``V = (pi / N) sum_i M(theta_i)``).
Since ``M`` also has period ``pi``, 120° implies 60°: the plane at
``theta + 60°`` is the plane at ``theta`` mirrored in ``rho``, and is not
mapped again.

The rule is spectrally accurate for a smooth ``M``, but the 6-3 platform's
``M`` has kinks (measured: at the mirror planes 0° and 60°, and for the
thesis reading at 30° too), so the error falls like ``1 / N^2``: A[0,0,0]
needs 34 planes over 120° for a relative error below 1e-3 (or 17: an odd fan
over 120° is the fan of twice as many planes modulo 60°; 9 planes are mapped
either way).  :attr:`FanResult.volume_extrapolated` (Richardson over every
other plane) removes that term when the kinks are planes of the half fan
(``N`` a multiple of 4): 24 planes give 1.4e-5.

Any section plugs in as a callable ``theta -> StandardForm``;
:func:`map_reading_fan` maps a mechanism's own readings (a fixed orientation,
or one of ``mechanism.plane_readings()``, :mod:`tracer.tasks.readings`) with
the symmetry the mechanism declares (``mechanism.fan_symmetry``).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Callable, Sequence

import numpy as np

from tracer.geometry.cycles import boundary_cycles, cycles_problem, polygon_moments
from tracer.base.errors import InvalidInputError
from tracer.base.options import MapOptions
from tracer.base.parallel import Executor, run_all
from tracer.base.result import WorkspaceMap
from tracer.core.standard_form import StandardForm
from tracer.maps.workspace import map_workspace
from tracer.base.mechanism import Mechanism
from tracer.tasks.readings import FIXED, reading_plane

__all__ = [
    "map_reading_fan",
    "reading_section",
    "NUDGE",
    "FanResult",
    "fan_angles",
    "fan_volume",
    "map_fan",
    "plane_moments",
]

logger = logging.getLogger(__name__)

SectionFactory = Callable[[float], StandardForm]

#: A plane that fails at its angle is mapped again this much further on (radians).
NUDGE = 1e-4


def plane_moments(wmap: WorkspaceMap, subdivisions: int = 8) -> tuple[float, float]:
    """Area and ``\\iint |rho| dA`` of a mapped plane (all its closed cycles).

    The boundary cycles are sampled on their Hermite curves
    (:func:`tracer.geometry.cycles.boundary_cycles`) and integrated exactly as
    polygons, split at ``rho = 0`` (:func:`tracer.geometry.cycles.polygon_moments`).

    Returns
    -------
    (float, float)
        ``(area, moment)``; both NaN when the boundary did not close.

    Examples
    --------
    Any planar map will do (here ``\\iint |x| dA`` of the planar Stewart platform):

    >>> import tracer
    >>> from tracer.mechanisms import PlanarStewart
    >>> area, moment = plane_moments(tracer.map_workspace(PlanarStewart()))
    >>> round(area, 4), round(moment, 4)
    (0.558, 0.553)
    """
    cycles = boundary_cycles(wmap, subdivisions)
    if not cycles:
        return math.nan, math.nan
    area = moment = 0.0
    for poly in cycles:  # counter-clockwise: positive
        a, m = polygon_moments(poly)
        area += a
        moment += m
    return area, moment


def fan_angles(n_planes: int, period: float = math.pi) -> np.ndarray:
    """Equally spaced plane angles ``theta_i = i / n_planes * period``, ``i = 0 .. n_planes - 1`` (eq. 3.12).

    >>> np.degrees(fan_angles(4, 2 * math.pi / 3)).round(6).tolist()
    [0.0, 30.0, 60.0, 90.0]
    """
    if isinstance(n_planes, bool) or not isinstance(n_planes, (int, np.integer)) or n_planes < 1:
        raise InvalidInputError(f"n_planes = {n_planes!r}: give a whole number of planes >= 1")
    _check_period(period)
    return np.arange(int(n_planes)) * (float(period) / int(n_planes))


def fan_volume(thetas: Sequence[float], moments: Sequence[float], period: float = math.pi) -> float:
    """``(pi / period) \\int_0^period M dtheta`` by the periodic trapezoid rule on the given planes.

    The angles are taken modulo ``period`` and need not be equally spaced;
    NaN if any moment is NaN.

    >>> fan_volume([0.0, 1.0], [2.0, 2.0], period=math.pi)  # a constant M: pi * M
    6.283185307179586
    """
    _check_period(period)
    th = np.mod(np.asarray(thetas, float), period)
    mom = np.asarray(moments, float)
    if th.shape != mom.shape or th.size == 0:
        raise InvalidInputError(f"fan_volume needs one moment per plane: {th.size} angles, {mom.size} moments")
    if not np.all(np.isfinite(mom)):
        return math.nan
    order = np.argsort(th, kind="stable")
    th, mom = th[order], mom[order]
    gaps = np.diff(np.append(th, th[0] + period))
    total = float(np.sum(gaps * 0.5 * (mom + np.roll(mom, -1))))
    return math.pi / period * total


@dataclass
class FanResult:
    """The planes of a fan, their areas and moments, and the volume by Pappus.

    ``maps[i]`` is ``None`` when mapping plane ``i`` raised; planes equivalent
    by symmetry share one map (``sources[i]`` is the plane it was mapped at,
    whose ``(rho, z)`` region may be this plane's mirrored in ``rho``).
    ``statuses[i]`` is ``""`` when the plane's boundary closed.

    ``volume`` is the periodic trapezoid rule.  Where ``M`` has kinks (the 6-3
    platform: at its mirror planes 0° and 60°) its error falls only like
    ``1 / N^2``; when the kinks are planes of the half fan too (the 6-3
    platform with ``N`` a multiple of 4 over 120°) the error expands in powers
    of ``1 / N^2`` and ``volume_extrapolated`` removes the first term.
    ``|volume - volume_extrapolated|`` estimates the trapezoid's error.
    """

    thetas: np.ndarray
    maps: list[WorkspaceMap | None]
    areas: np.ndarray
    moments: np.ndarray
    statuses: list[str]
    #: ``NaN`` when any plane failed.
    volume: float
    seconds: float
    period: float = math.pi
    sources: list[int] = field(default_factory=list)
    #: Richardson extrapolation ``(4 V_N - V_{N/2}) / 3`` over every other plane (NaN for odd ``N``).
    volume_extrapolated: float = math.nan
    #: Planes that failed at their angle and were mapped at ``theta + NUDGE`` instead.
    nudged: list[int] = field(default_factory=list)

    @property
    def failed(self) -> list[tuple[float, str]]:
        """``(theta, status)`` of every plane whose boundary did not close."""
        return [(float(t), s) for t, s in zip(self.thetas, self.statuses) if s]

    def summary(self) -> dict[str, Any]:
        """Plain data: angles in degrees, areas, moments, statuses, volume, seconds."""
        return {
            "theta_deg": np.degrees(self.thetas).tolist(),
            "period_deg": math.degrees(self.period),
            "areas": self.areas.tolist(),
            "moments": self.moments.tolist(),
            "statuses": list(self.statuses),
            "volume": self.volume,
            "volume_extrapolated": self.volume_extrapolated,
            "seconds": self.seconds,
            "planes_mapped": len(set(self.sources)),
            "nudged_deg": [float(np.degrees(self.thetas[i])) for i in self.nudged],
        }


def _check_period(period: float) -> None:
    if not (isinstance(period, (int, float)) and math.isfinite(period) and period > 0.0):
        raise InvalidInputError(f"symmetry period {period!r} must be a positive finite angle in radians")


def _plane_period(period: float) -> float:
    """The period of ``M`` implied by ``period`` and by ``pi`` (a full plane at ``theta + pi`` is the same plane).

    ``pi / d`` when ``period = (n / d) pi`` (reduced, ``d <= 24``): 60° for the
    three-fold 120°; ``period`` itself otherwise.
    """
    frac = Fraction(period / math.pi).limit_denominator(24)
    if frac.numerator > 0 and abs(float(frac) * math.pi - period) <= 1e-12 * period:
        return math.pi / frac.denominator
    return period


def _key(theta: float, period: float, mirror: bool) -> float:
    """The representative of ``theta`` modulo the period (and the mirror ``theta -> -theta``)."""
    c = math.fmod(theta, period)
    c = c + period if c < 0.0 else c
    if mirror:
        c = min(c, period - c)
    if abs(c - period) < 1e-12 * period:
        c = 0.0
    return round(c, 12)


def _extrapolated(angles: np.ndarray, moments: np.ndarray, period: float) -> float:
    """Richardson's ``(4 V_N - V_{N/2}) / 3`` from the fan and its every other plane; NaN unless possible.

    Needs ``N`` even and equally spaced planes over the period.
    """
    n = angles.size
    if n < 2 or n % 2:
        return math.nan
    th = np.sort(np.mod(angles, period))
    gaps = np.diff(np.append(th, th[0] + period))
    if not np.allclose(gaps, period / n, rtol=1e-9, atol=1e-12):
        return math.nan
    order = np.argsort(np.mod(angles, period), kind="stable")
    half = order[::2]
    return (4.0 * fan_volume(angles, moments, period) - fan_volume(angles[half], moments[half], period)) / 3.0


def map_fan(
    section: SectionFactory,
    thetas: Sequence[float] | int,
    *,
    period: float = math.pi,
    mirror: bool = False,
    options: MapOptions | None = None,
    all_components: bool = True,
    progress: Callable[[str], None] | None = None,
    executor: Executor | None = None,
) -> FanResult:
    """Map the vertical planes ``section(theta)`` and integrate the volume (Pappus, module docstring).

    Parameters
    ----------
    section : callable
        ``theta -> StandardForm``: the full vertical plane at ``theta`` with
        outputs ``(rho, z)``, e.g. ``lambda t: vertical_plane(task, t)``.
    thetas : sequence of float or int
        Plane angles in radians, or a number of planes ``N`` for
        :func:`fan_angles` ``(N, period)``.
    period : float
        A period of ``M(theta)``: ``pi`` (default) for any mechanism, ``2 pi / 3``
        for a three-fold symmetric one.
    mirror : bool
        The section is mirror symmetric, ``M(theta) = M(-theta)``: planes
        equivalent to an already mapped one are not mapped again.  Planes equal
        modulo ``period`` or modulo ``pi`` (the same full plane) are always
        mapped once, so ``2 pi / 3`` maps only planes modulo 60°.
    options : MapOptions, optional
        Passed to :func:`tracer.map_workspace`.
    all_components : bool
        Walk every component of each plane (default), not only the one with the
        radiating point.
    progress : callable, optional
        Called with one line per plane.
    executor : Executor, optional
        Map the planes there (a ``distributed.Client``, a
        ``concurrent.futures`` pool: :func:`tracer.base.parallel.run_all`);
        ``section`` must then be picklable (a lambda is, by cloudpickle, on
        Dask).  Each plane is mapped by the same function either way, so the
        result equals the serial one.

    Returns
    -------
    FanResult
        The volume is NaN, and the plane named in ``statuses``, when a plane's
        boundary did not close, its cycles overlap (an extra cycle walked over
        the outer one, :func:`tracer.geometry.cycles.cycles_problem`) or its mapping raised.

    Raises
    ------
    InvalidInputError
        For no planes, a non-finite angle or a bad period (and whatever the
        section raises for bad input).

    Examples
    --------
    >>> from tracer.mechanisms import Stewart63
    >>> from tracer.tasks.slices import vertical_plane
    >>> from tracer.tasks.task import FixedIntermediate
    >>> task = FixedIntermediate(Stewart63(), [0.0, 0.0, 0.0])
    >>> fan = map_fan(lambda t: vertical_plane(task, t), 8, period=2 * math.pi / 3, mirror=True)  # every 15°: 3 mapped
    >>> len(set(fan.sources)), fan.failed, round(fan.volume, 1), round(fan.volume_extrapolated, 1)
    (3, [], 323.2, 318.2)

    (The exact volume is 317.877; 24 planes give 318.48 and 317.882.)
    """
    _check_period(period)
    angles = fan_angles(thetas, period) if isinstance(thetas, (int, np.integer)) and not isinstance(thetas, bool) \
        else np.asarray(thetas, float).ravel()
    if angles.size == 0:
        raise InvalidInputError("map_fan: no plane angles given; give at least one")
    bad = [t for t in angles.tolist() if not math.isfinite(t)]
    if bad:
        raise InvalidInputError(f"map_fan: plane angle {bad[0]!r} must be finite")
    t0 = time.perf_counter()
    n = angles.size
    maps: list[WorkspaceMap | None] = []
    areas, moments = np.full(n, math.nan), np.full(n, math.nan)
    statuses: list[str] = []
    sources: list[int] = []
    seen: dict[float, int] = {}
    nudged: list[int] = []
    same = _plane_period(float(period))
    todo: list[int] = []
    for i, theta in enumerate(angles.tolist()):
        key = _key(theta, same, mirror)
        if key in seen:
            sources.append(seen[key])
            continue
        seen[key] = i
        sources.append(i)
        todo.append(i)
    mapped: dict[int, tuple[WorkspaceMap | None, str, bool, float]] = {}

    def done(j: int, out: tuple[WorkspaceMap | None, str, bool, float]) -> None:
        i = todo[j]
        mapped[i] = out
        wmap, status, was_nudged, seconds = out
        if wmap is not None and not status:
            areas[i], moments[i] = plane_moments(wmap)
        line = (f"plane {i + 1}/{n} at theta = {math.degrees(angles[i]):.6g}°: " +
                (f"area {areas[i]:.6f}, moment {moments[i]:.6f}" if not status else f"not closed ({status})") +
                f", {seconds:.2f} s")
        (logger.warning if status else logger.info)("%s", line)
        if progress is not None:
            progress(line)

    run_all(_plane_task, [(section, float(angles[i]), options, all_components) for i in todo], executor, done)
    for i in range(n):
        j = sources[i]
        wmap, status, was_nudged, _ = mapped[j]
        maps.append(wmap)
        areas[i], moments[i] = areas[j], moments[j]
        statuses.append(status)
        if i == j and was_nudged:
            nudged.append(i)
    volume = fan_volume(angles, moments, period)
    extrapolated = _extrapolated(angles, moments, period) if math.isfinite(volume) else math.nan
    logger.info("fan of %d planes (%d mapped): volume %.8g (extrapolated %.8g) in %.2f s", n, len(seen), volume,
                extrapolated, time.perf_counter() - t0)
    return FanResult(angles, maps, areas, moments, statuses, volume, time.perf_counter() - t0, float(period), sources,
                     extrapolated, nudged)


def _plane_task(section: SectionFactory, theta: float, options: MapOptions | None,
                all_components: bool) -> tuple[WorkspaceMap | None, str, bool, float]:
    """Map one plane, again at ``theta + NUDGE`` if it fails: ``(map, status, nudged, seconds)``.

    A plane whose map closed but failed its self-check is not mapped again (see the comment).
    """
    t_plane = time.perf_counter()
    wmap, status = _map_plane(section, theta, options, all_components)
    nudged = False
    # a closed map whose self-check failed (reachable points outside it: a sheet it missed) is not a
    # degenerate plane; the plane turned by NUDGE misses the same sheet, so it is not mapped again
    check_failed = wmap is not None and bool(wmap.boundary) and not wmap.boundary_status and status == wmap.check_status
    if status and not check_failed:
        # a plane where the task is degenerate (the 6-3 thesis reading at 30°: two legs do not
        # depend on the tilt) maps at a plane turned by NUDGE; M is continuous, the volume moves ~NUDGE
        again, status_again = _map_plane(section, theta + NUDGE, options, all_components)
        if not status_again:
            logger.info("plane theta = %.6g° failed (%s); mapped at +%g rad instead", math.degrees(theta), status, NUDGE)
            wmap, status, nudged = again, "", True
    return wmap, status, nudged, time.perf_counter() - t_plane


def _map_plane(section: SectionFactory, theta: float, options: MapOptions | None,
               all_components: bool) -> tuple[WorkspaceMap | None, str]:
    """Map one plane; numerical failure becomes a status, bad input is raised."""
    form = section(theta)
    try:
        wmap = map_workspace(form, options=options, all_components=all_components)
    except InvalidInputError:
        raise
    except Exception as exc:  # a failed plane is reported, never a traceback
        logger.debug("plane theta = %r failed", theta, exc_info=True)
        return None, f"{type(exc).__name__}: {exc}"
    if wmap.boundary_status:
        return wmap, wmap.boundary_status
    if not wmap.boundary:
        return wmap, "no boundary cycle"
    if wmap.check_status:  # the plane's self-check failed: its area is not to be trusted
        return wmap, wmap.check_status
    _drop_inner_cycles(wmap)
    return wmap, cycles_problem(boundary_cycles(wmap))


def _drop_inner_cycles(wmap: WorkspaceMap) -> None:
    """Extra cycles inside the outer boundary: local (near-global) boundaries walked from interior corners."""
    from shapely.geometry import Polygon

    cycles = boundary_cycles(wmap)
    if len(cycles) < 2:
        return
    outer = Polygon(cycles[0]).buffer(0)
    keep = []
    for cyc, ring in zip(wmap.extra_cycles, cycles[1:]):
        poly = Polygon(ring).buffer(0)
        if poly.area > 0 and outer.intersection(poly).area >= (1.0 - 1e-6) * poly.area:
            logger.info("plane %s: an extra cycle of area %.6g lies inside the boundary (a local boundary); dropped",
                        wmap.label_suffix, poly.area)
            continue
        keep.append(cyc)
    wmap.extra_cycles = keep


def reading_section(mechanism: Mechanism, reading: str,
                    orientation: Sequence[float] | None = None) -> tuple[SectionFactory, float, bool]:
    """``(section, period, mirror)`` of a mechanism's reading, for :func:`map_fan`.

    ``reading = "fixed"`` sections the fixed orientation ``orientation``
    (radians for angles); otherwise one of ``mechanism.plane_readings()``
    (:func:`tracer.tasks.readings.reading_plane`).  The period and mirror are
    the mechanism's (``mechanism.fan_symmetry``).

    >>> from tracer.mechanisms import Stewart63
    >>> _, period, mirror = reading_section(Stewart63(), "fixed", [0.0, 0.1, 0.0])
    >>> round(math.degrees(period)), mirror
    (180, True)
    """
    if reading == FIXED:
        if orientation is None:
            orientation = [0.0] * mechanism.n_intermediates
        try:
            w = [float(x) for x in orientation]
        except (TypeError, ValueError):
            w = []
        if len(w) != mechanism.n_intermediates or not all(math.isfinite(x) for x in w):
            raise InvalidInputError(f"orientation {orientation!r}: give {mechanism.n_intermediates} finite values "
                                    f"({', '.join(mechanism.intermediate_names)}), radians for angles")
        period, mirror = mechanism.fan_symmetry(FIXED, w)
        return (lambda t: reading_plane(mechanism, FIXED, t, w)), period, mirror
    if orientation is not None:
        raise InvalidInputError(f"reading {reading!r} holds its own intermediates; give no orientation")
    mechanism.plane_reading(reading, 0.0)  # an unknown reading is refused here, not at the first plane
    period, mirror = mechanism.fan_symmetry(reading)
    return (lambda t: reading_plane(mechanism, reading, t)), period, mirror


def map_reading_fan(
    mechanism: Mechanism,
    reading: str = FIXED,
    *,
    orientation: Sequence[float] | None = None,
    n_planes: int = 24,
    options: MapOptions | None = None,
    progress: Callable[[str], None] | None = None,
    executor: Executor | None = None,
) -> FanResult:
    """A mechanism's 3-D workspace from ``n_planes`` planes over its symmetry period, with the volume.

    Parameters
    ----------
    mechanism : Mechanism
        A mechanism with 3 outputs.
    reading : str
        ``"fixed"`` (the orientation ``orientation``, level by default) or one of
        ``mechanism.plane_readings()`` (e.g. the 6-3 platform's ``"thesis"``
        and ``"free"``).
    orientation : sequence of float, optional
        Radians for angles; ``"fixed"`` only.
    n_planes : int
        ``N_P`` of eq. 3.12: planes at ``i / N_P * period``; planes equivalent
        by symmetry are mapped once.
    options : MapOptions, optional
        Default: the boundary only, with the reading's probe rays.
    progress : callable, optional
        Called with one line per plane.
    executor : Executor, optional
        Map the planes there, e.g. a ``distributed.Client`` (:func:`map_fan`).

    Returns
    -------
    FanResult
    """
    section, period, mirror = reading_section(mechanism, reading, orientation)
    if options is None:
        probes = 0 if reading == FIXED else mechanism.plane_reading(reading, 0.0).probe_rays
        # only the boundaries count for the volume; sheets the boundary switches to are seeded by probes
        options = MapOptions(interior=False, probe_rays=probes)
    return map_fan(section, fan_angles(n_planes, period), period=period, mirror=mirror,
                   options=options, progress=progress, executor=executor)
