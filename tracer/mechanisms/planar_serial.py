"""The planar serial nR family: any number of revolute joints, link lengths and joint limits.

Joint 1 sits at the origin; ``t1`` is the angle of link 1 from the X axis and
``t2 .. tn`` are the relative angles of the following links, all in **radians**
in Python (degrees in files and on the command line).  The working point is
the end of the last link::

    x = sum_k L_k cos(t1 + ... + tk),   y = sum_k L_k sin(t1 + ... + tk)

The thesis's 3R arm (section 2.5) is ``links = (4, 2, 1)`` with every joint in
``[-60, 60]`` degrees.  The family is Case (ii) (forward kinematics explicit),
with no intermediate coordinates.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.base.limits import Limits
from tracer.base.mechanism import SerialMechanism

__all__ = ["PlanarSerial"]

_NO_W = np.zeros((2, 0))
_NO_W.setflags(write=False)


class PlanarSerial(SerialMechanism):
    """Planar nR serial arm; inputs ``t1..tn`` (radians), outputs (x, y), no intermediates.

    Parameters
    ----------
    links : sequence of float
        The link lengths, at least two, all positive.
    lo, hi : sequence of float
        Joint limits in **radians**, one per joint (:meth:`from_degrees` takes degrees).
    home : sequence of float, optional
        Joint angles (radians) of the first guess; mid-range by default.
    name : str
        Name shown in maps and errors (``"planar-serial"``).

    Raises
    ------
    InvalidInputError
        Fewer than two links, a non-positive or non-finite length, limits of the
        wrong count, or a home outside the limits.
    InvalidLimitsError
        A joint with min > max (the message names the joint).

    Examples
    --------
    >>> arm = PlanarSerial.from_degrees([3, 2, 1, 0.5], [[-90, 90]] * 4)
    >>> arm.input_names
    ('t1', 't2', 't3', 't4')
    >>> arm.outputs(np.zeros(4), np.zeros(0)).tolist()
    [6.5, 0.0]
    """

    name = "planar-serial"
    output_names = ("x", "y")
    intermediate_names = ()
    angle_names = ()

    def __init__(
        self,
        links: Sequence[float],
        lo: Sequence[float],
        hi: Sequence[float],
        home: Sequence[float] | None = None,
        name: str = "planar-serial",
    ) -> None:
        self.name = str(name)
        try:
            lengths = np.asarray(links, dtype=float)
        except (TypeError, ValueError):
            raise InvalidInputError(f"{self.name}: links = {links!r} must be positive numbers") from None
        if lengths.ndim != 1 or lengths.size < 2 or not np.all(np.isfinite(lengths)) or np.any(lengths <= 0.0):
            raise InvalidInputError(
                f"{self.name}: links = {np.atleast_1d(lengths).tolist()} must be at least two positive lengths"
            )
        n = lengths.size
        self.links = lengths
        self.links.setflags(write=False)
        self._n = int(n)
        self._lengths = [float(x) for x in lengths]
        #: Joint angles t1..tn (relative angles after the first).
        self.input_names = tuple(f"t{i + 1}" for i in range(n))
        self.input_angle_names = self.input_names
        lo_a, hi_a = np.atleast_1d(np.asarray(lo, float)), np.atleast_1d(np.asarray(hi, float))
        if lo_a.size != n or hi_a.size != n:
            raise InvalidInputError(
                f"{self.name}: {n} links need {n} joint limits; got {lo_a.size} minima and {hi_a.size} maxima"
            )
        super().__init__(Limits(lo_a, hi_a, self.input_names, positive=False))
        self._home = None
        if home is not None:
            h = np.asarray(home, dtype=float)
            lim = self.input_limits
            if h.shape != (n,) or not np.all((h >= lim.lo) & (h <= lim.hi)):
                raise InvalidInputError(
                    f"{self.name}: home = {np.atleast_1d(h).tolist()} must be {n} joint angles (radians) within the limits"
                )
            self._home = h

    @classmethod
    def from_degrees(cls, links: Sequence[float], limits_deg: Sequence[Sequence[float]], **kwargs: object) -> "PlanarSerial":
        """An arm from link lengths and ``[min, max]`` joint limits in **degrees**."""
        arr = np.asarray(limits_deg, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise InvalidInputError(f"joint_limits_deg = {limits_deg!r} must be one [min, max] pair per joint")
        rad = np.radians(arr)
        return cls(links, rad[:, 0], rad[:, 1], **kwargs)  # type: ignore[arg-type]

    def home(self) -> tuple[np.ndarray, np.ndarray]:
        """The given home, else mid-range joints (eq. 2.12)."""
        if self._home is not None:
            return self._home.copy(), np.zeros(0)
        return super().home()

    def outputs(self, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Working point ``(x, y)``."""
        phi = np.cumsum(np.asarray(v, dtype=float))
        return np.array([self.links @ np.cos(phi), self.links @ np.sin(phi)])

    def outputs_many(self, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Working points of many joint vectors (rows of ``v``), shape ``(n, 2)``."""
        phi = np.cumsum(np.asarray(v, dtype=float), axis=1)
        return np.column_stack([np.cos(phi) @ self.links, np.sin(phi) @ self.links])

    def outputs_jacobian(self, v: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(du/dv, du/dw)``, shapes ``(2, n)`` and ``(2, 0)``.

        Joint ``j`` turns links ``j..n``: ``dx/dt_j = -sum_{k>=j} L_k sin phi_k``,
        ``dy/dt_j = sum_{k>=j} L_k cos phi_k`` with ``phi_k = t1 + ... + tk``.
        """
        _, du_dv, du_dw = self.outputs_with_jacobian(v, w)
        return du_dv, du_dw

    def _tails(self, v: np.ndarray) -> tuple[list[float], list[float]]:
        """``sum_{k>=j} L_k cos phi_k`` and the same with sin, for every joint ``j`` (plain floats: the hot path)."""
        n = self._n
        xs, ys = [0.0] * n, [0.0] * n
        a = 0.0
        cs, sn = [0.0] * n, [0.0] * n
        for j, (t, length) in enumerate(zip(v.tolist() if isinstance(v, np.ndarray) else list(v), self._lengths)):
            a += float(t)
            cs[j], sn[j] = length * math.cos(a), length * math.sin(a)
        x = y = 0.0
        for j in range(n - 1, -1, -1):
            x += cs[j]
            y += sn[j]
            xs[j], ys[j] = x, y
        return xs, ys

    def outputs_with_jacobian(self, v: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(u, du/dv, du/dw)`` in one pass."""
        xs, ys = self._tails(v)
        return np.array([xs[0], ys[0]]), np.array([[-y for y in ys], xs]), _NO_W

    def outputs_hessian(self, v: np.ndarray, w: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """``weights_x d^2 x + weights_y d^2 y`` with respect to the joint angles, ``(n, n)``.

        ``d^2 x / dt_i dt_j = -sum_{k >= max(i, j)} L_k cos phi_k`` and the same with sin for y.

        >>> arm = PlanarSerial([3, 2, 1, 0.5], [-2] * 4, [2] * 4)
        >>> v = np.array([0.1, -0.4, 0.7, 0.3])
        >>> h = arm.outputs_hessian(v, np.zeros(0), np.array([0.3, 1.0]))
        >>> eps = 1e-6
        >>> jac = lambda t: np.array([0.3, 1.0]) @ arm.outputs_jacobian(t, None)[0]
        >>> fd = (jac(v + [0, 0, eps, 0]) - jac(v - [0, 0, eps, 0])) / (2 * eps)
        >>> bool(np.allclose(h[:, 2], fd, atol=1e-8))
        True
        """
        xs, ys = self._tails(v)
        wx, wy = float(weights[0]), float(weights[1])
        tail = np.array([-(wx * x + wy * y) for x, y in zip(xs, ys)])
        idx = np.arange(self._n)
        return tail[np.maximum.outer(idx, idx)]

    def joints(self, v: np.ndarray) -> dict[str, np.ndarray]:
        """Positions of the joints J1 (origin) .. Jn and the working point P (for drawing)."""
        phi = np.cumsum(np.asarray(v, dtype=float))
        steps = self.links[:, None] * np.column_stack([np.cos(phi), np.sin(phi)])
        pts = np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])
        names = [f"J{i + 1}" for i in range(self.links.size)] + ["P"]
        return dict(zip(names, pts))

    def describe(self) -> dict[str, object]:
        """Plain-data description, with the link lengths."""
        out = super().describe()
        out["family"] = "planar-serial"
        out["links"] = self.links.tolist()
        return out

