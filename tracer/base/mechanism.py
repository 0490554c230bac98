"""The mechanism model of the thesis (section 2.2): outputs, inputs, intermediates.

A mechanism partitions its generalized coordinates into outputs ``u``, inputs
``v`` (actuators, bounded) and intermediate coordinates ``w`` (optionally
bounded), tied by ``Phi(u, v, w) = 0`` in one of two explicit forms:

* Case (i), parallel: ``v = v(u, w)`` (inverse kinematics), see
  :class:`ParallelMechanism`;
* Case (ii), serial: ``u = u(v, w)`` (forward kinematics), see
  :class:`SerialMechanism`.

Each form comes with its analytic Jacobian.  Tasks (:mod:`tracer.tasks.task`) turn a
mechanism into the standard form the tracer works on; the tracer itself never
sees a mechanism.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from enum import Enum
from typing import Sequence

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.base.limits import Limits
from tracer.base.reading import PlaneReading

__all__ = ["Case", "Mechanism", "ParallelMechanism", "SerialMechanism", "FULL_TURN"]

#: One full turn of an angle (radians): an angle input whose limits span this much or more is periodic.
FULL_TURN = 2.0 * math.pi


class Case(str, Enum):
    """Which coordinates are explicit (section 2.3)."""

    PARALLEL = "i"  #: v = v(u, w)
    SERIAL = "ii"  #: u = u(v, w)


class Mechanism(ABC):
    """Common description of a mechanism.

    Subclasses set the class attributes and implement the kinematics of their
    case.  ``input_limits`` bounds ``v``; ``intermediate_limits`` bounds ``w``
    (``-inf``/``inf`` where unbounded).
    """

    #: Registry name, e.g. ``"planar-stewart"``.
    name: str = "mechanism"
    case: Case
    output_names: tuple[str, ...] = ()
    input_names: tuple[str, ...] = ()
    intermediate_names: tuple[str, ...] = ()
    #: Intermediate coordinates that are angles (printed in degrees in labels).
    angle_names: tuple[str, ...] = ()
    #: On/off variants the mechanism's constructor takes as keyword flags, name -> what it does,
    #: e.g. ``{"mechanical": "keep the platform joints above the base plane"}``; the CLI offers ``--NAME``.
    switches: dict[str, str] = {}
    #: Inputs that are angles (radians in Python; degrees in geometry files and on the command line).
    input_angle_names: tuple[str, ...] = ()

    def __init__(self, input_limits: Limits, intermediate_limits: Limits | None = None) -> None:
        self.input_limits = input_limits
        if intermediate_limits is None:
            n = len(self.intermediate_names)
            intermediate_limits = Limits(
                np.full(n, -np.inf), np.full(n, np.inf), self.intermediate_names
            )
        self.intermediate_limits = intermediate_limits

    def input_periods(self) -> np.ndarray:
        """The period of each input: ``2 pi`` for an angle input whose limits span a full turn or more, else 0.

        Such a joint turns freely: its limits at ``lo`` and ``lo + 2 pi`` are
        one configuration, not a boundary.  Tasks drop its limit and treat the
        variable modulo its period (docs/method.md, "Joints that turn fully");
        a range beyond one turn behaves exactly like one full turn.  Override to
        declare periodic inputs otherwise (return 0 for an input that is not).

        >>> from tracer.mechanisms.planar_serial import PlanarSerial
        >>> PlanarSerial([2, 1], [-math.pi, 0.6], [math.pi, 2.4]).input_periods().tolist() == [2 * math.pi, 0.0]
        True
        """
        lim = self.input_limits
        angles = set(self.input_angle_names)
        span = lim.hi - lim.lo
        full = np.array([name in angles and bool(np.isfinite(s)) and s >= FULL_TURN * (1.0 - 1e-12)
                         for name, s in zip(self.input_names, span)], dtype=bool)
        return np.where(full, FULL_TURN, 0.0)

    @property
    def n_outputs(self) -> int:
        return len(self.output_names)

    @property
    def n_inputs(self) -> int:
        return len(self.input_names)

    @property
    def n_intermediates(self) -> int:
        return len(self.intermediate_names)

    def mode(self, u: np.ndarray, v: np.ndarray, w: np.ndarray) -> str:
        """Name of the assembly mode of a configuration (docs/method.md, §5).

        Mechanisms with a single mode return ``"default"``.
        """
        return "default"

    # -- readings of a vertical plane (3-D position workspaces with free intermediates) ---------

    def plane_readings(self) -> tuple[str, ...]:
        """Names of the readings :meth:`plane_reading` offers; ``("free",)`` for 3 outputs with intermediates.

        >>> from tracer.mechanisms import Stewart63
        >>> Stewart63().plane_readings()
        ('thesis', 'free')
        """
        return ("free",) if self.n_outputs == 3 and self.n_intermediates else ()

    def plane_reading(self, name: str, theta: float) -> PlaneReading:
        """The reading ``name`` of the vertical plane at ``theta`` (radians); ``"free"`` leaves every intermediate free.

        Raises
        ------
        InvalidInputError
            If the mechanism does not offer ``name`` or ``theta`` is not finite.
        """
        theta = self._plane_angle(theta)
        if name != "free" or "free" not in self.plane_readings():
            self._unknown_reading(name)
        return PlaneReading("free", self, (), (), theta, theta,
                            f"free: {', '.join(self.intermediate_names)} free", boundary_only=True)

    def fan_symmetry(self, reading: str, orientation: Sequence[float] | None = None) -> tuple[float, bool]:
        """``(period, mirror)`` of the plane moments ``M(theta)`` for :func:`tracer.maps.fan.map_fan`.

        Every mechanism has period ``pi`` (one full plane covers ``theta`` and
        ``theta + pi``) and no mirror symmetry unless it says so.
        """
        return math.pi, False

    def reading_comparison(self) -> tuple[tuple[str, str, tuple[str, ...]], ...]:
        """The maps ``--compare-readings`` overlays: ``(name, reading, switches)`` per map."""
        return tuple((name, name, ()) for name in self.plane_readings())

    def _plane_angle(self, theta: float) -> float:
        try:
            value = float(theta)
        except (TypeError, ValueError):
            value = math.nan
        if isinstance(theta, bool) or not math.isfinite(value):
            raise InvalidInputError(f"plane angle {theta!r} must be a finite number of radians")
        return value

    def _unknown_reading(self, name: str) -> None:
        offered = ", ".join(repr(r) for r in self.plane_readings()) or "none (it has no free intermediates in 3-D)"
        raise InvalidInputError(f"reading {name!r}: {self.name} offers {offered}")

    def mode_function_names(self) -> tuple[str, ...]:
        """Names of the mode functions (see :meth:`mode_functions`); none by default."""
        return ()

    def mode_functions(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Assembly-mode functions and their Jacobians ``(m, dm/du, dm/dw)``.

        Each mode function changes sign only across a singularity of the
        mechanism.  A map in the home mode bounds each of them by 0 on the side
        of its value at :meth:`home`; curves where one is active are
        singularity curves (kind ``singular``).  ``u`` is the output for a
        parallel mechanism; serial mechanisms have none (their elbow
        configurations are labels, not restrictions).
        """
        return np.zeros(0), np.zeros((0, self.n_outputs)), np.zeros((0, self.n_intermediates))

    def mode_values(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """The mode functions' values alone (override when cheaper than :meth:`mode_functions`)."""
        return self.mode_functions(u, w)[0]

    def mode_values_many(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """:meth:`mode_values` of many configurations: rows of ``u`` ``(n, nu)`` and ``w`` ``(n, nw)``; ``(n, nm)``.

        A loop by default; override with array arithmetic where it is cheap (the
        self-check evaluates thousands of sampled configurations at once).
        """
        nm = len(self.mode_function_names())
        return np.array([self.mode_values(a, b) for a, b in zip(u, w)], float).reshape(len(u), nm)

    def describe(self) -> dict[str, object]:
        """Plain-data description stored with a map."""
        return {
            "name": self.name,
            "case": self.case.value,
            "outputs": list(self.output_names),
            "inputs": list(self.input_names),
            "intermediates": list(self.intermediate_names),
            "limits": {"min": self.input_limits.lo.tolist(), "max": self.input_limits.hi.tolist()},
        }


#: ``(class, owner)`` -> whether ``owner``'s own ``rows_with_jacobian`` holds for the class (see ``_own_rows_apply``).
_OWN_ROWS: dict[tuple[type, type], bool] = {}


class ParallelMechanism(Mechanism):
    """Case (i): inverse kinematics ``v = v(u, w)`` is explicit."""

    case = Case.PARALLEL

    @abstractmethod
    def inputs(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Input coordinates ``v(u, w)``."""

    @abstractmethod
    def inputs_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(dv/du, dv/dw)``, shapes ``(nv, nu)`` and ``(nv, nw)``."""

    def inputs_with_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(v, dv/du, dv/dw)`` in one call; override when sharing work is cheaper."""
        dv_du, dv_dw = self.inputs_jacobian(u, w)
        return self.inputs(u, w), dv_du, dv_dw

    def _own_rows_apply(self, owner: type) -> bool:
        """Whether ``owner``'s own :meth:`rows_with_jacobian` holds for this object.

        It does unless a subclass below ``owner`` changed one of the functions
        it evaluates in one pass (then the default assembly, from the
        subclass's own methods, is used: one code path for every mechanism).
        """
        cls = type(self)
        if cls is owner:
            return True
        key = (cls, owner)
        known = _OWN_ROWS.get(key)
        if known is None:
            names = ("inputs", "inputs_jacobian", "inputs_with_jacobian", "constraints", "constraint_names",
                     "mode_functions", "mode_function_names")
            known = _OWN_ROWS[key] = all(getattr(cls, n) is getattr(owner, n) for n in names)
        return known

    def rows_with_jacobian(self, u: np.ndarray, w: np.ndarray, modes: bool) -> tuple[np.ndarray, np.ndarray]:
        """Every bounded function of a task that frees all intermediates, and its Jacobian, in one call.

        The values are the inputs, then the :meth:`constraints`, then (with
        ``modes``) the :meth:`mode_functions`; the Jacobian is with respect to
        ``(u, w)``, shape ``(rows, nu + nw)``.  By default assembled from those
        three methods; a mechanism may override it to share work between them
        (the tracer evaluates it twice per traced point).

        >>> from tracer.mechanisms import PlanarStewart
        >>> m = PlanarStewart()
        >>> g, dg = ParallelMechanism.rows_with_jacobian(m, *m.home(), modes=True)
        >>> g2, dg2 = m.rows_with_jacobian(*m.home(), modes=True)
        >>> g.shape, dg.shape, bool(np.allclose(g, g2) and np.allclose(dg, dg2))
        ((5,), (5, 3), True)
        """
        v, dv_du, dv_dw = self.inputs_with_jacobian(u, w)
        vals = [np.asarray(v, float).reshape(-1)]
        du, dw = np.asarray(dv_du, float), np.asarray(dv_dw, float).reshape(len(vals[0]), -1)
        # side by side (np.hstack's own checks cost more than the copy on these small blocks)
        jacs = [np.concatenate((du, dw), axis=1) if du.ndim == 2 else np.hstack([du, dw])]
        blocks = [self.constraints(u, w)] if self.constraint_names else []
        if modes:
            blocks.append(self.mode_functions(u, w))
        for val, d_u, d_w in blocks:
            val = np.asarray(val, float).reshape(-1)
            if not val.size:  # no mode functions (or constraints): nothing to add
                continue
            vals.append(val)
            jacs.append(np.hstack([np.asarray(d_u, float).reshape(val.size, -1), np.asarray(d_w, float).reshape(val.size, -1)]))
        if len(vals) == 1:
            return vals[0], jacs[0]
        return np.concatenate(vals), np.concatenate(jacs)

    def inputs_many(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """:meth:`inputs` of many configurations: rows of ``u`` ``(n, nu)`` and ``w`` ``(n, nw)``; ``(n, nv)``.

        A loop by default; override with array arithmetic (the self-check's draws).
        """
        return np.array([self.inputs(a, b) for a, b in zip(u, w)], float).reshape(len(u), self.n_inputs)

    def constraints_many(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """The extra bounded functions' values (:meth:`constraints`) of many configurations; ``(n, nc)``."""
        nc = len(self.constraint_names)
        if not nc:
            return np.zeros((len(u), 0))
        return np.array([self.constraints(a, b)[0] for a, b in zip(u, w)], float).reshape(len(u), nc)

    #: Names of extra bounded functions (mechanical limits: joint heights, joint angles, ...).
    constraint_names: tuple[str, ...] = ()

    def constraint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lo, hi)`` of the extra bounded functions (``-inf``/``inf`` for one-sided limits)."""
        return np.zeros(0), np.zeros(0)

    def constraints(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Extra bounded functions and their Jacobians ``(c, dc/du, dc/dw)``; none by default.

        Tasks add them to the limited functions after the inputs, so a
        mechanical limit is traced, labeled and reported like an actuator
        limit (but it is not an entry of the ``(X1 ... Xn)`` labels).
        """
        return np.zeros(0), np.zeros((0, self.n_outputs)), np.zeros((0, self.n_intermediates))

    @abstractmethod
    def home(self) -> tuple[np.ndarray, np.ndarray]:
        """A configuration ``(u, w)`` in the working mode, used as a first guess."""

    def output_box(self) -> np.ndarray | None:
        """``[[min...], [max...]]`` of the outputs over every feasible configuration, if known (self-check box)."""
        return None

    def mode_function_names(self) -> tuple[str, ...]:
        """``("det J",)`` where ``dv/d(u, w)`` is square (the default mode function), else none."""
        if self.n_inputs == self.n_outputs + self.n_intermediates:
            return ("det J",)
        return ()

    def _hadamard(self, u: np.ndarray, w: np.ndarray) -> float:
        dv_du, dv_dw = self.inputs_jacobian(u, w)
        jac = np.hstack([dv_du, dv_dw])
        norms = np.linalg.norm(jac, axis=1)
        if np.any(norms == 0.0):
            return 0.0
        return float(np.linalg.det(jac) / np.prod(norms))

    def mode_values(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        if type(self).mode_functions is not ParallelMechanism.mode_functions:  # a subclass's own mode functions
            return self.mode_functions(u, w)[0]
        if not self.mode_function_names():
            return np.zeros(0)
        return np.array([self._hadamard(np.asarray(u, float), np.asarray(w, float))])

    def mode_functions(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The default mode function: ``det(dv/d(u, w))`` over the product of its row norms.

        The ratio lies in ``[-1, 1]`` (Hadamard's inequality), vanishes exactly
        where the Jacobian is singular and does not depend on the units of the
        inputs.  Its gradient is analytic when the mechanism gives its inputs'
        second derivatives (:meth:`inputs_hessians`), by central differences
        otherwise.
        """
        if not self.mode_function_names():
            return super().mode_functions(u, w)
        u = np.asarray(u, float)
        w = np.asarray(w, float)
        cls = type(self)
        given = (cls.inputs_hessian is not ParallelMechanism.inputs_hessian
                 or cls.inputs_hessians is not ParallelMechanism.inputs_hessians)
        hessians = self.inputs_hessians(u, w) if given else None
        if hessians is not None:
            return self._hadamard_with_gradient(u, w, hessians)
        val = self._hadamard(u, w)
        x = np.concatenate([u, w])
        grad = np.empty(x.size)
        for j in range(x.size):
            h = 1e-6 * (1.0 + abs(x[j]))
            xp, xm = x.copy(), x.copy()
            xp[j] += h
            xm[j] -= h
            nu = u.size
            grad[j] = (self._hadamard(xp[:nu], xp[nu:]) - self._hadamard(xm[:nu], xm[nu:])) / (2.0 * h)
        return np.array([val]), grad[None, : u.size], grad[None, u.size :]

    def _hadamard_with_gradient(self, u: np.ndarray, w: np.ndarray,
                                hessians: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``det J / prod |J_i|`` and its analytic gradient, from the inputs' Hessians ``H_i`` (nv, n, n).

        With ``adj J`` the adjugate (``d det J = tr(adj J dJ)``, also where
        ``J`` is singular) and ``dJ_ik / dx_j = H_i[k, j]``: the gradient is
        ``sum_i H_i (adj(J)[:, i] - det(J) J_i / |J_i|^2) / prod |J_i|``.
        """
        dv_du, dv_dw = self.inputs_jacobian(u, w)
        jac = np.hstack([dv_du, dv_dw])
        norms2 = np.einsum("ij,ij->i", jac, jac)
        if np.any(norms2 == 0.0):
            return np.zeros(1), np.zeros((1, u.size)), np.zeros((1, w.size))
        prod = float(np.sqrt(np.prod(norms2)))
        det = float(np.linalg.det(jac))
        adj = _adjugate(jac)
        vecs = adj - det * (jac / norms2[:, None]).T  # column i: adj(J)[:, i] - det J_i / |J_i|^2
        grad = np.einsum("ijk,ki->j", hessians, vecs) / prod
        return np.array([det / prod]), grad[None, : u.size], grad[None, u.size :]

    def inputs_hessians(self, u: np.ndarray, w: np.ndarray) -> np.ndarray | None:
        """Each input's second derivatives ``d^2 v_i / d(u, w)^2``, shape ``(nv, n, n)``; None without them.

        By default one :meth:`inputs_hessian` call per input (unit weights);
        override when the inputs' Hessians are cheaper together.
        """
        eye = np.eye(self.n_inputs)
        out = [self.inputs_hessian(u, w, eye[i]) for i in range(self.n_inputs)]
        if any(h is None for h in out):
            return None
        return np.array(out, float)

    def inputs_hessian(self, u: np.ndarray, w: np.ndarray, weights: np.ndarray) -> np.ndarray | None:
        """Optional: ``sum_i weights_i d^2 v_i / d(u, w)^2``, shape ``(nu + nw, nu + nw)``.

        The fold curves' Jacobians need the second derivatives of the inputs;
        a mechanism that does not override this (it returns None) gets them
        by finite differences of its Jacobians, which is slower but exact
        enough (the located points satisfy the exact equations either way).
        """
        return None

    def constraints_hessian(self, u: np.ndarray, w: np.ndarray, weights: np.ndarray) -> np.ndarray | None:
        """Optional: ``sum_i weights_i d^2 c_i / d(u, w)^2`` of the extra bounded functions (as :meth:`inputs_hessian`).

        Zero when there are none; None (finite differences) otherwise unless overridden.
        """
        if not self.constraint_names:
            n = self.n_outputs + self.n_intermediates
            return np.zeros((n, n))
        return None

    def has_second_derivatives(self) -> bool:
        """Whether :meth:`inputs_hessian` (and :meth:`constraints_hessian` when there are constraints) are given."""
        cls = type(self)
        given = cls.inputs_hessian is not ParallelMechanism.inputs_hessian
        if self.constraint_names:
            given = given and cls.constraints_hessian is not ParallelMechanism.constraints_hessian
        return given


def _adjugate(a: np.ndarray) -> np.ndarray:
    """The adjugate of a square matrix (``det(a) inv(a)``), exact also where ``a`` is singular.

    From the singular values: ``a = U S V^T`` gives
    ``adj(a) = det(U) det(V) V diag(prod_{j != i} s_j) U^T``.
    """
    n = a.shape[0]
    if n == 1:
        return np.ones((1, 1))
    if n == 3:  # the cofactors are cross products of the rows
        (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = a.tolist()
        return np.array([[b1 * c2 - b2 * c1, a2 * c1 - a1 * c2, a1 * b2 - a2 * b1],
                         [b2 * c0 - b0 * c2, a0 * c2 - a2 * c0, a2 * b0 - a0 * b2],
                         [b0 * c1 - b1 * c0, a1 * c0 - a0 * c1, a0 * b1 - a1 * b0]])
    u, sv, vt = np.linalg.svd(a)
    left = np.concatenate(([1.0], np.cumprod(sv[:-1])))
    right = np.concatenate((np.cumprod(sv[::-1][:-1])[::-1], [1.0]))
    others = left * right  # prod_{j != i} s_j, also where some s_j = 0
    sign = float(np.linalg.det(u) * np.linalg.det(vt))
    return sign * (vt.T * others) @ u.T


class SerialMechanism(Mechanism):
    """Case (ii): forward kinematics ``u = u(v, w)`` is explicit."""

    case = Case.SERIAL

    @abstractmethod
    def outputs(self, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Output coordinates ``u(v, w)``."""

    @abstractmethod
    def outputs_jacobian(self, v: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(du/dv, du/dw)``, shapes ``(nu, nv)`` and ``(nu, nw)``."""

    def outputs_with_jacobian(self, v: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(u, du/dv, du/dw)`` in one call; override when sharing work is cheaper."""
        du_dv, du_dw = self.outputs_jacobian(v, w)
        return self.outputs(v, w), du_dv, du_dw

    def outputs_many(self, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """:meth:`outputs` of many configurations: rows of ``v`` ``(n, nv)`` and ``w`` ``(n, nw)``; ``(n, nu)``.

        A loop by default; override with array arithmetic (the self-check's draws).
        """
        return np.array([self.outputs(a, b) for a, b in zip(v, w)], float).reshape(len(v), self.n_outputs)

    def home(self) -> tuple[np.ndarray, np.ndarray]:
        """A configuration ``(v, w)``: mid-range inputs by default (eq. 2.12)."""
        return self.input_limits.mid.copy(), self.intermediate_limits.mid.copy()

    def outputs_hessian(self, v: np.ndarray, w: np.ndarray, weights: np.ndarray) -> np.ndarray | None:
        """Optional: ``sum_k weights_k d^2 u_k / d(v, w)^2``, shape ``(nv + nw, nv + nw)``.

        As :meth:`ParallelMechanism.inputs_hessian`: None (the default) means
        finite differences of the Jacobians.
        """
        return None

    def has_second_derivatives(self) -> bool:
        """Whether :meth:`outputs_hessian` is given."""
        return type(self).outputs_hessian is not SerialMechanism.outputs_hessian
