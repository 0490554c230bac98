"""Options of the tracer and of a whole map (kept apart from state and results)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from tracer.base.errors import InvalidInputError

__all__ = ["TraceOptions", "MapOptions", "parse_qp_backend"]


def _positive(name: str, val: object) -> None:
    if isinstance(val, bool) or not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
        raise InvalidInputError(f"{name} = {val!r}; give a positive finite number")


def _count(name: str, val: object, least: int) -> None:
    if isinstance(val, bool) or not isinstance(val, int) or val < least:
        raise InvalidInputError(f"{name} = {val!r}; give a whole number >= {least}")


def parse_qp_backend(backend: object) -> tuple[str, str | None]:
    """Split and check a corrector backend name: ``("osqp", None)`` or ``("qpsolvers", solver)``.

    ``"qpsolvers:<solver>"`` needs ``solver`` in ``qpsolvers.available_solvers``.

    >>> parse_qp_backend("osqp")
    ('osqp', None)
    >>> parse_qp_backend("cvxopt")
    Traceback (most recent call last):
    ...
    tracer.base.errors.InvalidInputError: TraceOptions.qp_backend = 'cvxopt'; give 'osqp' or 'qpsolvers:<solver>'
    """
    if backend == "osqp":
        return "osqp", None
    prefix = "qpsolvers:"
    if isinstance(backend, str) and backend.startswith(prefix) and len(backend) > len(prefix):
        import qpsolvers

        solver = backend[len(prefix):]
        if solver not in qpsolvers.available_solvers:
            raise InvalidInputError(
                f"TraceOptions.qp_backend = {backend!r}: qpsolvers has no installed solver {solver!r}; "
                f"give one of {[prefix + s for s in qpsolvers.available_solvers]} or 'osqp'"
            )
        return "qpsolvers", solver
    raise InvalidInputError(f"TraceOptions.qp_backend = {backend!r}; give 'osqp' or 'qpsolvers:<solver>'")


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
    osqp_eps : float
        Tolerance of the corrector's QP solver (OSQP's ``eps_abs`` and ``eps_rel``).
    coarsening : float
        Steps are taken at this multiple of the chord tolerance, and the
        polyline densified back to it.
    hermite_steps : bool
        Whether a step's length is set by the cubic Hermite interpolant
        between its ends (it must stay within ``hermite_fraction`` of the
        chord tolerance of the curve, checked at its midpoint) instead of by
        the chord.  The polyline is then filled to the chord tolerance with
        points of that interpolant, at no further corrector solves: on smooth
        curves about a tenth of the steps of a chord-controlled trace.
    hermite_fraction : float
        The share of the chord tolerance the Hermite interpolant may use.
    qp_backend : str
        The corrector's QP solver when a linearized limit binds: ``"osqp"``
        (the default; a persistent warm-started workspace) or
        ``"qpsolvers:<solver>"`` for any solver in ``qpsolvers.available_solvers``
        (e.g. ``"qpsolvers:quadprog"``).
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
    hermite_steps: bool = True
    hermite_fraction: float = 0.1
    qp_backend: str = "osqp"

    def __post_init__(self) -> None:
        parse_qp_backend(self.qp_backend)
        if self.chord_tolerance is not None:
            _positive("chord_tolerance", self.chord_tolerance)
        for name in ("initial_step", "min_step", "max_step", "newton_tolerance", "event_tolerance"):
            _positive(name, getattr(self, name))
        if self.min_step > self.max_step:
            raise InvalidInputError(
                f"TraceOptions.min_step {self.min_step:g} > max_step {self.max_step:g}; give min <= max"
            )
        _count("TraceOptions.max_steps", self.max_steps, 2)
        _count("TraceOptions.max_newton", self.max_newton, 1)
        _positive("TraceOptions.osqp_eps", self.osqp_eps)
        _positive("TraceOptions.coarsening", self.coarsening)
        _positive("TraceOptions.hermite_fraction", self.hermite_fraction)
        if self.hermite_fraction >= 1.0:
            raise InvalidInputError(
                f"TraceOptions.hermite_fraction = {self.hermite_fraction!r}; give a share of the chord tolerance below 1"
            )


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
    seed_starts : int
        Random-angle starts of the seeding ray problem besides the radiating
        configuration: the ray problem is not convex (at free orientation a
        point of the ray may be reached on several sheets), and a local optimum
        is no point of the outer boundary.  The farthest optimum seeds the map
        (starts ``probe_seed``); 0 solves from the radiating configuration only.
        With ``probe_rays`` the probe on the seed's ray does this (from
        ``probe_starts`` starts) instead.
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
    mode_draws : int
        ``mode="all"``: random configurations drawn to find the assembly modes
        (each mode is mapped from one of its draws); 0 maps only the home mode
        and leaves the others to the self-check's reseeding.
    """

    trace: TraceOptions = field(default_factory=TraceOptions)
    seed_direction: tuple[float, ...] = (1.0, 0.0)
    interior: bool = True
    max_curves: int = 500
    relative_tolerance: float = 1e-5
    probe_rays: int = 0
    probe_starts: int = 8
    probe_seed: int = 0
    seed_starts: int = 8
    #: The finest chord tolerance accepted, relative to the workspace size (0: no bound). Finer ones only
    #: make huge polylines (1e-13 of the size takes minutes and writes 100 MB); the CLI sets 1e-9.
    finest_relative: float = 0.0
    mode: str = "home"
    check_samples: int = 1000
    check_seed: int = 0
    max_reseeds: int = 4
    mode_draws: int = 20000

    def __post_init__(self) -> None:
        if not isinstance(self.trace, TraceOptions):
            raise InvalidInputError(f"MapOptions.trace = {self.trace!r}; give a TraceOptions")
        _positive("MapOptions.relative_tolerance", self.relative_tolerance)
        if self.mode not in ("home", "all"):
            raise InvalidInputError(f"MapOptions.mode = {self.mode!r}; choose 'home' or 'all'")
        _count("MapOptions.max_curves", self.max_curves, 1)
        _count("MapOptions.probe_rays", self.probe_rays, 0)
        _count("MapOptions.probe_starts", self.probe_starts, 0)
        _count("MapOptions.probe_seed", self.probe_seed, 0)
        _count("MapOptions.seed_starts", self.seed_starts, 0)
        _count("MapOptions.check_samples", self.check_samples, 0)
        _count("MapOptions.check_seed", self.check_seed, 0)
        _count("MapOptions.max_reseeds", self.max_reseeds, 0)
        _count("MapOptions.mode_draws", self.mode_draws, 0)
        if isinstance(self.finest_relative, bool) or not isinstance(self.finest_relative, (int, float)) \
                or not 0.0 <= self.finest_relative < 1.0:
            raise InvalidInputError(f"MapOptions.finest_relative = {self.finest_relative!r}; give a number in [0, 1)")
        if not isinstance(self.interior, bool):
            raise InvalidInputError(f"MapOptions.interior = {self.interior!r}; give True or False")
        try:
            direction = tuple(float(x) for x in self.seed_direction)
        except (TypeError, ValueError):
            direction = ()
        if len(direction) < 2 or not all(math.isfinite(x) for x in direction) or not any(direction):
            raise InvalidInputError(f"MapOptions.seed_direction = {self.seed_direction!r}; give a finite non-zero vector")

    def resolved(self, size: float) -> "MapOptions":
        """These options with an absolute chord tolerance for a workspace of ``size``.

        Raises
        ------
        InvalidInputError
            If the chord tolerance is finer than :attr:`finest_relative` times ``size``.
        """
        if self.trace.chord_tolerance is not None:
            tol = self.trace.chord_tolerance
            if size > 0 and tol < self.finest_relative * size:
                raise InvalidInputError(
                    f"chord tolerance {tol:g} is {tol / size:.2g} of the workspace size {size:.4g}; the finest "
                    f"accepted is {self.finest_relative:g} of it ({self.finest_relative * size:.3g}); give a coarser one")
            return self
        tol = self.relative_tolerance * max(size, 1e-12)
        return replace(self, trace=replace(self.trace, chord_tolerance=tol))
