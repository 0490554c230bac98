"""The planar Stewart platform of thesis section 2.6 (Haug et al.'s example).

Base joints C(-1, 0), D(1, 0), E(2, 0); the platform has half-length 1, its
centre P = (x, y) is the working point and phi its angle.  Legs 1 and 2 join
the platform's left end A = P - e, leg 3 its right end B = P + e, with
e = (cos phi, sin phi).  Eq. (2.20) misprints leg 3: it is
``(x + cos phi - 2)^2 + (y + sin phi)^2``.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from tracer.base.limits import Limits
from tracer.base.mechanism import ParallelMechanism

__all__ = ["PlanarStewart", "STANDARD_LIMITS", "MODIFIED_LIMITS"]

#: Table 2.1: l1, l2 in [sqrt 2, 2], l3 in [1, sqrt 3].
STANDARD_LIMITS = ((math.sqrt(2.0), math.sqrt(2.0), 1.0), (2.0, 2.0, math.sqrt(3.0)))
#: The modified platform of Fig. 2.10: l3 in [1, 3].
MODIFIED_LIMITS = ((math.sqrt(2.0), math.sqrt(2.0), 1.0), (2.0, 2.0, 3.0))

_BASE = np.array([[-1.0, 0.0], [1.0, 0.0], [2.0, 0.0]])  # C, D, E
_ATTACH = np.array([-1.0, -1.0, 1.0])  # legs 1, 2 at A = P - e; leg 3 at B = P + e
_LEGS = tuple(((float(b[0]), float(b[1])), float(a)) for b, a in zip(_BASE, _ATTACH))


class PlanarStewart(ParallelMechanism):
    """Planar 3-leg Stewart platform; outputs (x, y), inputs (l1, l2, l3), intermediate phi.

    Parameters
    ----------
    lo, hi : sequence of float, optional
        Leg length limits; the standard limits of Table 2.1 by default.

    Examples
    --------
    >>> import numpy as np
    >>> m = PlanarStewart()
    >>> m.inputs(np.array([1.0, 1.0]), np.array([0.0])).round(6).tolist()
    [1.414214, 1.414214, 1.0]
    """

    name = "planar-stewart"
    output_names = ("x", "y")
    input_names = ("l1", "l2", "l3")
    intermediate_names = ("phi",)
    angle_names = ("phi",)

    def __init__(self, lo: Sequence[float] | None = None, hi: Sequence[float] | None = None) -> None:
        lo = STANDARD_LIMITS[0] if lo is None else lo
        hi = STANDARD_LIMITS[1] if hi is None else hi
        super().__init__(Limits(np.asarray(lo, float), np.asarray(hi, float), self.input_names, positive=True))

    def _legs(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        c, s = math.cos(w[0]), math.sin(w[0])
        out = np.empty((3, 2))
        out[:, 0] = u[0] + _ATTACH * c - _BASE[:, 0]
        out[:, 1] = u[1] + _ATTACH * s - _BASE[:, 1]
        return out

    def inputs(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        d = self._legs(u, w)
        return np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)

    def inputs_many(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Leg lengths of many configurations (rows of ``u`` and ``w``), shape ``(n, 3)``."""
        u, w = np.asarray(u, float), np.asarray(w, float)
        c, s = np.cos(w[:, :1]), np.sin(w[:, :1])
        dx = u[:, :1] + _ATTACH * c - _BASE[:, 0]
        dy = u[:, 1:2] + _ATTACH * s - _BASE[:, 1]
        return np.sqrt(dx * dx + dy * dy)

    def inputs_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        _, dv_du, dv_dw = self.inputs_with_jacobian(u, w)
        return dv_du, dv_dw

    def inputs_with_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # plain floats: three legs are cheaper in Python arithmetic than in small numpy arrays
        x, y, phi = float(u[0]), float(u[1]), float(w[0])
        c, s = math.cos(phi), math.sin(phi)
        # one flat array [lengths (3), unit vectors (3 x 2), d/dphi (3)], returned as views
        lengths, unit, dphi = [], [], []
        for (bx, by), a in _LEGS:
            dx, dy = x + a * c - bx, y + a * s - by
            length = math.sqrt(dx * dx + dy * dy)
            lengths.append(length)
            if length == 0.0:  # a zero-length leg (continuation through it): no direction
                unit += (math.nan, math.nan)
                dphi.append(math.nan)
                continue
            unit += (dx / length, dy / length)
            # d/dphi of the leg vector is attach * (-sin, cos)
            dphi.append((a * (dy * c - dx * s)) / length)
        flat = np.array(lengths + unit + dphi)
        return flat[:3], flat[3:9].reshape(3, 2), flat[9:].reshape(3, 1)

    def rows_with_jacobian(self, u: np.ndarray, w: np.ndarray, modes: bool) -> tuple[np.ndarray, np.ndarray]:
        """The three legs and (with ``modes``) the two mode functions with their Jacobian, in plain floats.

        >>> m = PlanarStewart()
        >>> g, dg = m.rows_with_jacobian(np.array([1.0, 1.2]), np.array([0.0]), modes=True)
        >>> g.round(4).tolist(), dg.shape
        ([1.562, 1.562, 1.2, 1.2, -2.4], (5, 3))
        """
        if not self._own_rows_apply(PlanarStewart):  # a subclass changed what this pass evaluates
            return ParallelMechanism.rows_with_jacobian(self, u, w, modes)
        x, y, phi = float(u[0]), float(u[1]), float(w[0])
        c, s = math.cos(phi), math.sin(phi)
        vals, rows = [], []
        for (bx, by), a in _LEGS:
            dx, dy = x + a * c - bx, y + a * s - by
            length = math.sqrt(dx * dx + dy * dy)
            vals.append(length)
            if length == 0.0:  # a zero-length leg (continuation through it): no direction
                rows += (math.nan, math.nan, math.nan)
                continue
            rows += (dx / length, dy / length, (a * (dy * c - dx * s)) / length)
        if modes:
            vals += (y - s, 2.0 * (s * (x - 2.0) - y * c))
            rows += (0.0, 1.0, -c, 2.0 * s, -2.0 * c, 2.0 * (c * (x - 2.0) + y * s))
        flat = np.array(vals + rows)
        n = len(vals)
        return flat[:n], flat[n:].reshape(n, 3)

    def inputs_hessian(self, u: np.ndarray, w: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """``sum_i weights_i d^2 l_i / d(x, y, phi)^2`` (3, 3).

        With the leg vector ``d_i``, its Jacobian ``J_i`` and ``l_i = |d_i|``:
        ``d^2 l_i = (J_i^T J_i - grad l_i grad l_i^T) / l_i + (d_i / l_i) . d_phiphi d_i e_phi e_phi^T``.

        >>> m = PlanarStewart()
        >>> u, w = np.array([1.0, 1.2]), np.array([0.3])
        >>> h = m.inputs_hessian(u, w, np.array([1.0, 0.0, 0.0]))
        >>> eps = 1e-6
        >>> fd = (m.inputs_jacobian(u, w + [eps, ])[1] - m.inputs_jacobian(u, w - [eps, ])[1])[0, 0] / (2 * eps)
        >>> bool(abs(h[2, 2] - fd) < 1e-7)
        True
        """
        c, s = math.cos(w[0]), math.sin(w[0])
        out = [[0.0] * 3 for _ in range(3)]
        for i in range(3):
            wt = float(weights[i])
            if wt == 0.0:
                continue
            a = float(_ATTACH[i])
            dx, dy = float(u[0]) + a * c - float(_BASE[i, 0]), float(u[1]) + a * s - float(_BASE[i, 1])
            length = math.sqrt(dx * dx + dy * dy)
            ux, uy = dx / length, dy / length
            cols = ((1.0, 0.0), (0.0, 1.0), (-a * s, a * c))  # J_i's columns
            grad = [ux * jx + uy * jy for jx, jy in cols]
            for p_ in range(3):
                for q in range(3):
                    jj = cols[p_][0] * cols[q][0] + cols[p_][1] * cols[q][1]
                    out[p_][q] += wt * (jj - grad[p_] * grad[q]) / length
            out[2][2] += wt * (ux * (-a * c) + uy * (-a * s))
        return np.array(out)

    def home(self) -> tuple[np.ndarray, np.ndarray]:
        # PLANSTEW's initial guess (x, y) = (1.0, 1.2) with a level platform.
        return np.array([1.0, 1.2]), np.array([0.0])

    def mode(self, u: np.ndarray, v: np.ndarray, w: np.ndarray) -> str:
        """``"A+B-"``: joint A above the base and cross(B - A, E - B) < 0 (the thesis's mode)."""
        c, s = math.cos(w[0]), math.sin(w[0])
        ay = u[1] - s
        bx, by = u[0] + c, u[1] + s
        cross = (2.0 * c) * (0.0 - by) - (2.0 * s) * (2.0 - bx)
        return ("A+" if ay >= 0.0 else "A-") + ("B-" if cross < 0.0 else "B+")

    def output_box(self) -> np.ndarray:
        """Each leg reaches at most its max length plus the half platform: ``|P - base_i| <= hi_i + 1``."""
        r = self.input_limits.hi + 1.0
        return np.array([[np.max(_BASE[:, 0] - r), -np.min(r)], [np.min(_BASE[:, 0] + r), np.min(r)]])

    def mode_function_names(self) -> tuple[str, ...]:
        """The two indicators of :meth:`mode`: the height of A and the side of B."""
        return ("A_y", "cross(B-A,E-B)")

    def mode_functions(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``A_y = y - sin phi`` (legs 1, 2 aligned at 0) and ``2 (sin phi (x - 2) - y cos phi)``.

        The second is ``cross(B - A, E - B)``: zero where leg 3 is aligned with
        the platform.  Home: ``A_y > 0`` and the cross product ``< 0`` (``"A+B-"``).

        Examples
        --------
        >>> m = PlanarStewart()
        >>> m.mode_functions(*m.home())[0].round(6).tolist()
        [1.2, -2.4]
        """
        c, s = math.cos(w[0]), math.sin(w[0])
        x, y = float(u[0]), float(u[1])
        flat = np.array((y - s, 2.0 * (s * (x - 2.0) - y * c), 0.0, 1.0, 2.0 * s, -2.0 * c,
                         -c, 2.0 * (c * (x - 2.0) + y * s)))
        return flat[:2], flat[2:6].reshape(2, 2), flat[6:].reshape(2, 1)

    def mode_values_many(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """The two mode functions of many configurations, shape ``(n, 2)``."""
        u, w = np.asarray(u, float), np.asarray(w, float)
        c, s = np.cos(w[:, 0]), np.sin(w[:, 0])
        return np.column_stack([u[:, 1] - s, 2.0 * (s * (u[:, 0] - 2.0) - u[:, 1] * c)])

    def joints(self, u: np.ndarray, w: np.ndarray) -> dict[str, np.ndarray]:
        """Positions of the base joints C, D, E and platform joints A, B (for drawing)."""
        e = np.array([math.cos(w[0]), math.sin(w[0])])
        p = np.asarray(u, float)
        return {"C": _BASE[0], "D": _BASE[1], "E": _BASE[2], "A": p - e, "B": p + e}
