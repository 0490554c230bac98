"""Options of the tracer and of a whole map (kept apart from state and results)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from tracer.base.errors import InvalidInputError

__all__ = ["TraceOptions", "MapOptions"]


def _positive(name: str, val: object) -> None:
    if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
        raise InvalidInputError(f"{name} = {val!r}; give a positive finite number")


@dataclass(frozen=True)
class TraceOptions:
    """How one curve is followed.

    Parameters
    ----------
    chord_tolerance : float or None
        Largest distance, in output units, between the traced polyline and the
        true curve (controls the step size through the curvature).  ``None``
        (the default) means ``MapOptions.relative_tolerance`` times the size of
        the workspace (the diameter of its corners and seed point).
    initial_step, min_step, max_step : float
        Step lengths in the standard-form variables z.
    max_steps : int
        Step budget of one curve; exhausting it ends the curve with status
        ``max_steps_reached``.
    newton_tolerance : float
        Residual at which a corrected point is accepted.
    max_newton : int
        Corrector iterations before the step is cut.
    event_tolerance : float
        Accuracy to which event points (corners, transitions) are located.
    """

    chord_tolerance: float | None = None
    initial_step: float = 0.01
    min_step: float = 1e-9
    max_step: float = 0.1
    max_steps: int = 20000
    newton_tolerance: float = 1e-12
    max_newton: int = 8
    event_tolerance: float = 1e-12
    osqp_eps: float = 1e-9
    #: Steps are taken at this multiple of the chord tolerance; the polyline is then
    #: densified (Hermite interpolation projected onto the curve) back to the tolerance.
    coarsening: float = 1.0

    def __post_init__(self) -> None:
        if self.chord_tolerance is not None:
            _positive("chord_tolerance", self.chord_tolerance)
        for name in ("initial_step", "min_step", "max_step", "newton_tolerance", "event_tolerance"):
            _positive(name, getattr(self, name))
        if self.min_step > self.max_step:
            raise InvalidInputError(
                f"TraceOptions.min_step {self.min_step:g} > max_step {self.max_step:g}; give min <= max"
            )
        if self.max_steps < 2 or self.max_newton < 1:
            raise InvalidInputError("TraceOptions.max_steps must be >= 2 and max_newton >= 1")


@dataclass(frozen=True)
class MapOptions:
    """How a whole workspace is mapped.

    Parameters
    ----------
    trace : TraceOptions
        Options of every curve.
    seed_direction : tuple of float
        Direction of the seeding ray from the radiating point (theta = 0 in the thesis).
    interior : bool
        Also trace the interior curves through the corners (Fig. 2.11).
    relative_tolerance : float
        Chord tolerance relative to the workspace size, used when
        ``trace.chord_tolerance`` is None.
    max_curves : int
        Budget of curves in one map.
    probe_rays : int
        Global probes (``tracer.topology.probe``): rays from the radiating point on which
        the ray problem is solved from many starts; optima the traced curves do
        not explain seed further curves (sheets the boundary switches to where
        curves cross), and every optimum must lie on the walked boundary.
        0 (the default) maps from the one seed.
    probe_starts : int
        Random-angle starts per probe ray.
    probe_seed : int
        Seed of those starts.
    mode : str
        ``"home"`` (default): the home configuration's assembly mode, bounded by
        the mechanism's mode functions (singularity curves); ``"all"``: the
        union over all modes.  Used when a mechanism (not a task) is mapped.
    check_samples : int
        Random feasible configurations drawn by the self-check (0 turns it off).
    check_seed : int
        Seed of the self-check's samples.
    max_reseeds : int
        Further components seeded from failing samples before the check gives up.
    """

    trace: TraceOptions = field(default_factory=TraceOptions)
    seed_direction: tuple[float, ...] = (1.0, 0.0)
    interior: bool = True
    max_curves: int = 500
    relative_tolerance: float = 1e-5
    probe_rays: int = 0
    probe_starts: int = 8
    probe_seed: int = 0
    mode: str = "home"
    check_samples: int = 1000
    check_seed: int = 0
    max_reseeds: int = 4

    def __post_init__(self) -> None:
        _positive("relative_tolerance", self.relative_tolerance)
        if self.mode not in ("home", "all"):
            raise InvalidInputError(f"MapOptions.mode = {self.mode!r}; choose 'home' or 'all'")
        if not (isinstance(self.check_samples, int) and self.check_samples >= 0):
            raise InvalidInputError(f"MapOptions.check_samples = {self.check_samples!r}; give an integer >= 0")
        if not (isinstance(self.max_reseeds, int) and self.max_reseeds >= 0):
            raise InvalidInputError(f"MapOptions.max_reseeds = {self.max_reseeds!r}; give an integer >= 0")
        if not (isinstance(self.probe_rays, int) and self.probe_rays >= 0):
            raise InvalidInputError(f"MapOptions.probe_rays = {self.probe_rays!r}; give an integer >= 0")
        if not (isinstance(self.probe_starts, int) and self.probe_starts >= 0):
            raise InvalidInputError(f"MapOptions.probe_starts = {self.probe_starts!r}; give an integer >= 0")

    def resolved(self, size: float) -> "MapOptions":
        """These options with an absolute chord tolerance for a workspace of ``size``."""
        if self.trace.chord_tolerance is not None:
            return self
        tol = self.relative_tolerance * max(size, 1e-12)
        return replace(self, trace=replace(self.trace, chord_tolerance=tol))
