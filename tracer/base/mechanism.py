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

from abc import ABC, abstractmethod
from enum import Enum

import numpy as np

from tracer.base.limits import Limits

__all__ = ["Case", "Mechanism", "ParallelMechanism", "SerialMechanism"]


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
        """Name of the assembly mode of a configuration (section 5 of the design note).

        Mechanisms with a single mode return ``"default"``.
        """
        return "default"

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

    def home(self) -> tuple[np.ndarray, np.ndarray]:
        """A configuration ``(v, w)``: mid-range inputs by default (eq. 2.12)."""
        return self.input_limits.mid.copy(), self.intermediate_limits.mid.copy()
