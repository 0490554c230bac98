"""The redundantly controlled planar serial 3R arm of thesis section 2.5 (Haug et al.'s example).

Joint 1 sits at the origin; ``t1`` is the angle of link 1 from the X axis,
``t2`` and ``t3`` the relative angles of links 2 and 3.  The working point is
the end of link 3 (eq. 2.14/2.16)::

    x = L1 cos t1 + L2 cos(t1 + t2) + L3 cos(t1 + t2 + t3)
    y = L1 sin t1 + L2 sin(t1 + t2) + L3 sin(t1 + t2 + t3)

with links ``(L1, L2, L3) = (4, 2, 1)`` and every angle in ``[-pi/3, pi/3]``
(eq. 2.13).  It is Case (ii) (forward kinematics explicit) and has no
intermediate coordinates.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.base.limits import Limits
from tracer.base.mechanism import SerialMechanism

__all__ = ["Serial3R", "SERIAL_LINKS", "SERIAL_LIMITS"]

#: Link lengths of section 2.5.
SERIAL_LINKS = (4.0, 2.0, 1.0)
#: Eq. (2.13): every joint angle in [-pi/3, pi/3].
SERIAL_LIMITS = ((-math.pi / 3.0,) * 3, (math.pi / 3.0,) * 3)


_NO_W = np.zeros((2, 0))
_NO_W.setflags(write=False)


class Serial3R(SerialMechanism):
    """Planar 3R serial arm; inputs (t1, t2, t3), outputs (x, y), no intermediates.

    Parameters
    ----------
    links : sequence of float, optional
        The three link lengths, ``(4, 2, 1)`` by default.
    lo, hi : sequence of float, optional
        Joint angle limits in radians; ``-pi/3`` and ``pi/3`` for every joint by default.

    Raises
    ------
    InvalidInputError
        If ``links`` is not three positive finite numbers.
    InvalidLimitsError
        If a minimum exceeds its maximum (the message names the joint).

    Examples
    --------
    >>> import math
    >>> import numpy as np
    >>> arm = Serial3R()
    >>> t = np.full(3, math.pi / 3)
    >>> arm.outputs(t, np.zeros(0)).round(4).tolist()
    [0.0, 5.1962]
    >>> [a.shape for a in arm.outputs_jacobian(t, np.zeros(0))]
    [(2, 3), (2, 0)]
    """

    name = "serial-3r"
    output_names = ("x", "y")
    input_names = ("t1", "t2", "t3")
    input_angle_names = ("t1", "t2", "t3")
    intermediate_names = ()
    angle_names = ()

    def __init__(
        self,
        links: Sequence[float] = SERIAL_LINKS,
        lo: Sequence[float] | None = None,
        hi: Sequence[float] | None = None,
    ) -> None:
        lengths = np.asarray(links, dtype=float)
        if lengths.shape != (3,) or not np.all(np.isfinite(lengths)) or np.any(lengths <= 0.0):
            raise InvalidInputError(
                f"serial-3r: links must be three positive lengths; got {list(np.atleast_1d(lengths))}"
            )
        self.links = lengths
        self.links.setflags(write=False)
        self._links = tuple(float(x) for x in lengths)
        lo = SERIAL_LIMITS[0] if lo is None else lo
        hi = SERIAL_LIMITS[1] if hi is None else hi
        super().__init__(Limits(np.asarray(lo, float), np.asarray(hi, float), self.input_names, positive=False))

    def _absolute(self, v: np.ndarray) -> np.ndarray:
        """Absolute link angles t1, t1 + t2, t1 + t2 + t3."""
        return np.cumsum(np.asarray(v, dtype=float))

    def outputs(self, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Working point ``(x, y)`` of eq. (2.16)."""
        phi = self._absolute(v)
        return np.array([self.links @ np.cos(phi), self.links @ np.sin(phi)])

    def outputs_many(self, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Working points of many joint vectors (rows of ``v``), shape ``(n, 2)``."""
        phi = np.cumsum(np.asarray(v, dtype=float), axis=1)
        return np.column_stack([np.cos(phi) @ self.links, np.sin(phi) @ self.links])

    def outputs_jacobian(self, v: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(du/dv, du/dw)``, shapes ``(2, 3)`` and ``(2, 0)``.

        Joint ``j`` turns links ``j..3``, so ``dx/dt_j = -sum_{k>=j} L_k sin phi_k``
        and ``dy/dt_j = sum_{k>=j} L_k cos phi_k``.
        """
        phi = self._absolute(v)
        # reverse cumulative sums: the contribution of links j..3
        sx = np.cumsum((self.links * np.cos(phi))[::-1])[::-1]
        sy = np.cumsum((self.links * np.sin(phi))[::-1])[::-1]
        return np.vstack([-sy, sx]), np.zeros((2, 0))

    def outputs_with_jacobian(self, v: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(u, du/dv, du/dw)`` in one pass (the tracer's hot path)."""
        l1, l2, l3 = self._links
        a1 = float(v[0])
        a2 = a1 + float(v[1])
        a3 = a2 + float(v[2])
        x3, y3 = l3 * math.cos(a3), l3 * math.sin(a3)
        x2, y2 = x3 + l2 * math.cos(a2), y3 + l2 * math.sin(a2)
        x1, y1 = x2 + l1 * math.cos(a1), y2 + l1 * math.sin(a1)
        jac = np.array([[-y1, -y2, -y3], [x1, x2, x3]])
        return np.array([x1, y1]), jac, _NO_W

    def outputs_hessian(self, v: np.ndarray, w: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """``weights_x d^2 x + weights_y d^2 y`` with respect to the joint angles (3, 3).

        ``d^2 x / dt_i dt_j = -sum_{k >= max(i, j)} L_k cos phi_k`` and the same with sin for y.

        >>> arm = Serial3R()
        >>> v = np.array([0.1, -0.4, 0.7])
        >>> h = arm.outputs_hessian(v, np.zeros(0), np.array([0.0, 1.0]))
        >>> eps = 1e-6
        >>> fd = (arm.outputs_jacobian(v + [0, eps, 0], None)[0] - arm.outputs_jacobian(v - [0, eps, 0], None)[0]) / (2 * eps)
        >>> bool(np.allclose(h[:, 1], fd[1], atol=1e-8))
        True
        """
        l1, l2, l3 = self._links
        a1 = float(v[0])
        a2 = a1 + float(v[1])
        a3 = a2 + float(v[2])
        x3, y3 = l3 * math.cos(a3), l3 * math.sin(a3)
        x2, y2 = x3 + l2 * math.cos(a2), y3 + l2 * math.sin(a2)
        x1, y1 = x2 + l1 * math.cos(a1), y2 + l1 * math.sin(a1)
        wx, wy = float(weights[0]), float(weights[1])
        t0, t1, t2 = -(wx * x1 + wy * y1), -(wx * x2 + wy * y2), -(wx * x3 + wy * y3)
        return np.array(((t0, t1, t2), (t1, t1, t2), (t2, t2, t2)))  # entry (i, j): the tail from max(i, j)

    def joints(self, v: np.ndarray) -> dict[str, np.ndarray]:
        """Positions of joints J1 (origin), J2, J3 and the working point P (for drawing).

        >>> Serial3R().joints([0.0, 0.0, 0.0])["P"].tolist()
        [7.0, 0.0]
        """
        phi = self._absolute(v)
        steps = self.links[:, None] * np.column_stack([np.cos(phi), np.sin(phi)])
        pts = np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])
        return dict(zip(("J1", "J2", "J3", "P"), pts))

    def describe(self) -> dict[str, object]:
        """Plain-data description, with the link lengths."""
        out = super().describe()
        out["links"] = self.links.tolist()
        return out
