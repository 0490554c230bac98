"""The spatial 6-3 Stewart platform of thesis chapter 3 (geometry of Liu et al.).

The base is a semi-regular hexagon in the plane z = 0, centred at the origin,
with sides alternately ``b`` (between the two legs that meet at one platform
vertex) and ``d``; the platform is an equilateral triangle of side ``a`` and
circumradius ``r = a / sqrt 3`` whose centroid P = (x, y, z) is the working
point.  Legs 1, 2 end at platform vertex T1, legs 3, 4 at T2, legs 5, 6 at
T3, and ``l_i = |T_k - B_i|`` (eq. 3.3-3.4).  Eq. (3.7) misprints leg 6 as
``Y_T3 + d/2 + b/2``; it is ``Y_T3 + d/2`` as in (3.3).

Rotation convention (eq. 3.4 read as a matrix)::

    T_k = P + R(alpha, beta, gamma) p_k,   R = Ry(beta) @ Rx(alpha) @ Rz(gamma)

with ``p_k = r (cos psi_k, sin psi_k, 0)``, ``psi = 60, 180, -60`` degrees for
T1, T2, T3 (``frame = 0``).  Read left to right this is: alpha about the fixed X axis, then
beta about the fixed Y axis, then gamma about the platform normal (the
rotated z axis, a post-multiplication).  The platform normal is
``R e_z = (sin beta cos alpha, -sin alpha, cos alpha cos beta)``.

World frame (``frame``): ``Stewart63(frame=t)`` is the same platform described in
axes turned by ``t`` about z: every base joint ``B_i`` and platform joint ``p_k``
is rotated by ``-t``.  A pose ``(P, R)`` of the original is the pose
``(Rz(-t) P, Rz(-t) R Rz(t))`` of the turned one, with the same leg lengths, so
the plane ``y = 0`` of ``Stewart63(frame=t)`` is the original's vertical plane
at angle ``t`` in the same ``(rho, z)`` coordinates, and ``beta`` (about the
turned Y axis) tilts the platform about that plane's normal.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.base.limits import Limits
from tracer.base.mechanism import ParallelMechanism
from tracer.base.reading import PlaneReading
from tracer.mechanisms.pose import leg_lengths_many, rotations_many

__all__ = ["Stewart63", "STEWART63_GEOMETRY", "STEWART63_LIMITS", "LEG_ENDS", "THREE_FOLD", "rotation", "rotation_second_derivatives"]

#: Section 3.2 (Liu et al.): a = 10, b = 15, d = 1.
STEWART63_GEOMETRY = {"a": 10.0, "b": 15.0, "d": 1.0}
#: Section 3.2: every leg in [8, 15].
STEWART63_LIMITS = ((8.0,) * 6, (15.0,) * 6)
#: (base joint, platform joint) of legs 1..6.
LEG_ENDS = (("B1", "T1"), ("B2", "T1"), ("B3", "T2"), ("B4", "T2"), ("B5", "T3"), ("B6", "T3"))
_PLATFORM_OF_LEG = np.array([0, 0, 1, 1, 2, 2])
#: The platform's symmetry period about z: 120°.
THREE_FOLD = 2.0 * math.pi / 3.0
_PSI = np.radians([60.0, 180.0, -60.0])
#: d(branch selector)/du (read only).
_BRANCH_DU = np.array([[0.0, 0.0, 1.0]])
_BRANCH_DU.setflags(write=False)


def _rx(t: float) -> tuple[np.ndarray, np.ndarray]:
    c, s = math.cos(t), math.sin(t)
    return (np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]),
            np.array([[0.0, 0.0, 0.0], [0.0, -s, -c], [0.0, c, -s]]))


def _ry(t: float) -> tuple[np.ndarray, np.ndarray]:
    c, s = math.cos(t), math.sin(t)
    return (np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]),
            np.array([[-s, 0.0, c], [0.0, 0.0, 0.0], [-c, 0.0, -s]]))


def _rz(t: float) -> tuple[np.ndarray, np.ndarray]:
    c, s = math.cos(t), math.sin(t)
    return (np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]),
            np.array([[-s, -c, 0.0], [c, -s, 0.0], [0.0, 0.0, 0.0]]))


def _second(t: float, axis: str) -> np.ndarray:
    """Second derivative of the elementary rotation about ``axis`` by ``t``."""
    c, s = math.cos(t), math.sin(t)
    if axis == "x":
        return np.array([[0.0, 0.0, 0.0], [0.0, -c, s], [0.0, -s, -c]])
    if axis == "y":
        return np.array([[-c, 0.0, -s], [0.0, 0.0, 0.0], [s, 0.0, -c]])
    return np.array([[-c, s, 0.0], [-s, -c, 0.0], [0.0, 0.0, 0.0]])


def rotation_second_derivatives(w: Sequence[float]) -> np.ndarray:
    """``d^2 R / dw_j dw_k`` for ``R = Ry(beta) Rx(alpha) Rz(gamma)``, shape (3, 3, 3, 3)."""
    (rx, drx), (ry, dry), (rz, drz) = _rx(w[0]), _ry(w[1]), _rz(w[2])
    ddx, ddy, ddz = _second(w[0], "x"), _second(w[1], "y"), _second(w[2], "z")
    out = np.empty((3, 3, 3, 3))
    out[0, 0] = ry @ ddx @ rz
    out[1, 1] = ddy @ rx @ rz
    out[2, 2] = ry @ rx @ ddz
    out[0, 1] = out[1, 0] = dry @ drx @ rz
    out[0, 2] = out[2, 0] = ry @ drx @ drz
    out[1, 2] = out[2, 1] = dry @ rx @ drz
    return out


def rotation(w: Sequence[float]) -> np.ndarray:
    """Platform orientation ``R = Ry(beta) Rx(alpha) Rz(gamma)`` for ``w = (alpha, beta, gamma)``.

    >>> (rotation([0.0, math.pi / 2, 0.0]) @ [0.0, 0.0, 1.0]).round(12).tolist()
    [1.0, 0.0, 0.0]
    """
    return _ry(w[1])[0] @ _rx(w[0])[0] @ _rz(w[2])[0]


class Stewart63(ParallelMechanism):
    """6-3 Stewart platform; outputs (x, y, z), inputs l1..l6, intermediates (alpha, beta, gamma).

    Parameters
    ----------
    a : float
        Side of the triangular platform (10).
    b, d : float
        Alternate sides of the hexagonal base (15 and 1).
    lo, hi : sequence of float, optional
        Leg length limits, ``[8, 15]`` for every leg by default.
    mechanical : bool
        Add the platform joints' heights ``>= 0`` as limited functions.
    frame : float
        Angle (radians) of the world frame about z: base and platform joints
        are rotated by ``-frame`` (module docstring); 0 by default.

    Raises
    ------
    InvalidInputError
        If a dimension is not a positive finite number, or ``frame`` is not finite.
    InvalidLimitsError
        If a leg's minimum exceeds its maximum or is not positive (the message names the leg).

    Examples
    --------
    >>> import numpy as np
    >>> m = Stewart63()
    >>> m.inputs(np.array([0.0, 0.0, 7.0 ** 0.5]), np.zeros(3)).round(6).tolist()
    [8.0, 8.0, 8.0, 8.0, 8.0, 8.0]
    >>> u, w = m.home()
    >>> m.mode(u, m.inputs(u, w), w)
    'up'

    The same pose seen from a frame turned by 30 degrees has the same legs:

    >>> t = math.radians(30.0)
    >>> turned = Stewart63(frame=t)
    >>> pose = np.array([1.0, 2.0, 9.0])
    >>> q = np.array([[math.cos(t), math.sin(t), 0.0], [-math.sin(t), math.cos(t), 0.0], [0.0, 0.0, 1.0]])
    >>> bool(np.allclose(turned.inputs(q @ pose, np.zeros(3)), m.inputs(pose, np.zeros(3))))
    True
    """

    name = "stewart-6-3"
    output_names = ("x", "y", "z")
    input_names = ("l1", "l2", "l3", "l4", "l5", "l6")
    intermediate_names = ("alpha", "beta", "gamma")
    angle_names = ("alpha", "beta", "gamma")

    def __init__(
        self,
        a: float = STEWART63_GEOMETRY["a"],
        b: float = STEWART63_GEOMETRY["b"],
        d: float = STEWART63_GEOMETRY["d"],
        lo: Sequence[float] | None = None,
        hi: Sequence[float] | None = None,
        mechanical: bool = False,
        frame: float = 0.0,
        branch: float | None = None,
    ) -> None:
        #: ``mechanical=True`` adds the platform joints' heights >= 0 as limited functions.
        self.mechanical = bool(mechanical)
        if branch is not None and not (isinstance(branch, (int, float)) and not isinstance(branch, bool)
                                       and math.isfinite(branch)):
            raise InvalidInputError(f"stewart-6-3: branch = {branch!r} must be a finite number or None")
        #: ``branch = k`` adds ``z - k sin(beta) >= 0``: a selector of the assembly branch of the
        #: in-plane tilt family (alpha = gamma = 0) that never binds on either branch (:meth:`Stewart63.plane_reading`).
        self.branch = None if branch is None else float(branch)
        self.constraint_names = (("zT1", "zT2", "zT3") if mechanical else ()) + (("branch",) if branch is not None else ())
        for key, val in (("a", a), ("b", b), ("d", d)):
            if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0.0):
                raise InvalidInputError(f"stewart-6-3: dimension {key} = {val!r} must be a positive length")
        self.a, self.b, self.d = float(a), float(b), float(d)
        try:
            frame_f = float(frame)
        except (TypeError, ValueError):
            frame_f = math.nan
        if isinstance(frame, bool) or not math.isfinite(frame_f):
            raise InvalidInputError(f"stewart-6-3: frame = {frame!r} must be a finite angle in radians")
        self.frame = frame_f
        lo = STEWART63_LIMITS[0] if lo is None else lo
        hi = STEWART63_LIMITS[1] if hi is None else hi
        super().__init__(Limits(np.asarray(lo, float), np.asarray(hi, float), self.input_names, positive=True))
        s3 = math.sqrt(3.0)
        b_, d_ = self.b, self.d
        x12, x34, x56 = d_ / (2 * s3) + b_ / s3, d_ / (2 * s3) - b_ / (2 * s3), -d_ / s3 - b_ / (2 * s3)
        # eq. (3.3): the base joints the leg vectors are measured from
        self.base = np.array([
            [x12, d_ / 2, 0.0],
            [x34, d_ / 2 + b_ / 2, 0.0],
            [x56, b_ / 2, 0.0],
            [x56, -b_ / 2, 0.0],
            [x34, -d_ / 2 - b_ / 2, 0.0],
            [x12, -d_ / 2, 0.0],
        ])
        r = self.a / s3
        #: platform joints T1, T2, T3 in platform coordinates
        self.platform = r * np.column_stack([np.cos(_PSI), np.sin(_PSI), np.zeros(3)])
        if self.frame != 0.0:  # the joints seen from axes turned by ``frame``: rotated by -frame
            turn = _rz(-self.frame)[0]
            self.base = self.base @ turn.T
            self.platform = self.platform @ turn.T
        self.base.setflags(write=False)
        self.platform.setflags(write=False)
        self._cache: dict[tuple[float, float, float], tuple[np.ndarray, np.ndarray, None]] = {}
        self._legs_cache: dict[tuple[float, float, float], list[tuple]] = {}
        self._base_rows = [tuple(row) for row in self.base.tolist()]
        self._platform_xy = [(row[0], row[1]) for row in self.platform.tolist()]

    def _leg_frame(self, w: np.ndarray) -> list[tuple]:
        """Per leg ``(ox, oy, oz, dq/dalpha, dq/dbeta, dq/dgamma)``: ``R p_k - B_i`` and ``dR/dw_j p_k``; cached.

        Plain floats from the closed form of ``R = Ry(beta) Rx(alpha) Rz(gamma)`` applied to the
        platform joints (which lie in the platform plane): no matrix products, no arrays.
        """
        key = (float(w[0]), float(w[1]), float(w[2]))
        hit = self._legs_cache.get(key)
        if hit is not None:
            return hit
        a, b, g = key
        ca, sa, cb, sb, cg, sg = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(g), math.sin(g)
        hit = []
        for k, (px, py) in enumerate(self._platform_xy):
            e1 = px * cg - py * sg  # Rz(gamma) p_k = (e1, e2, 0)
            e2 = px * sg + py * cg
            sae1, sae2 = sa * e1, sa * e2
            q = (cb * e1 + sb * sae2, ca * e2, cb * sae2 - sb * e1)  # Ry Rx (e1, e2, 0)
            q_a = (sb * ca * e2, -sae2, cb * ca * e2)
            q_b = (q[2], 0.0, -cb * e1 - sb * sae2)
            q_g = (sb * sae1 - cb * e2, ca * e1, sb * e2 + cb * sae1)
            for bx, by, bz in self._base_rows[2 * k:2 * k + 2]:
                hit.append((q[0] - bx, q[1] - by, q[2] - bz, q_a, q_b, q_g))
        if len(self._legs_cache) > 64:
            self._legs_cache.clear()
        self._legs_cache[key] = hit
        return hit

    def _frame(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, None]:
        """Per-leg platform offsets ``R p_k - B_i`` (6, 3) and ``dR/dw_j p_k`` (3, 6, 3), as arrays; cached."""
        key = (float(w[0]), float(w[1]), float(w[2]))
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        rows = self._leg_frame(w)
        offs = np.array([r[:3] for r in rows])
        dps = np.array([[r[3 + j] for r in rows] for j in range(3)])
        if len(self._cache) > 64:
            self._cache.clear()
        self._cache[key] = (offs, dps, None)
        return offs, dps, None

    def _legs(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Leg vectors ``T_k - B_i``, shape ``(6, 3)``."""
        offs, _, _ = self._frame(w)
        return np.asarray(u, float) + offs

    def inputs_with_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(v, dv/du, dv/dw)`` in one pass (plain floats: six legs are too few for array operations to pay).

        >>> m = Stewart63()
        >>> u, w = np.array([1.0, -0.5, 9.0]), np.array([0.1, -0.2, 0.3])
        >>> v, du, dw = m.inputs_with_jacobian(u, w)
        >>> eps = 1e-6
        >>> fd = (m.inputs(u, w + [0, 0, eps]) - m.inputs(u, w - [0, 0, eps])) / (2 * eps)
        >>> bool(np.allclose(v, m.inputs(u, w)) and np.allclose(dw[:, 2], fd, atol=1e-8))
        True
        """
        lengths, rows = self._leg_rows(u, w)
        jac = np.array(rows)  # one array, viewed as its two blocks
        return np.array(lengths), jac[:, :3], jac[:, 3:]

    def _leg_rows(self, u: np.ndarray, w: np.ndarray) -> tuple[list[float], list[tuple]]:
        """Leg lengths, and per leg ``(dl/dx, dl/dy, dl/dz, dl/dalpha, dl/dbeta, dl/dgamma)``, as plain floats."""
        ux, uy, uz = float(u[0]), float(u[1]), float(u[2])
        lengths, rows = [], []
        sqrt = math.sqrt
        for ox, oy, oz, q_a, q_b, q_g in self._leg_frame(w):
            lx, ly, lz = ux + ox, uy + oy, uz + oz
            length = sqrt(lx * lx + ly * ly + lz * lz)
            ex, ey, ez = lx / length, ly / length, lz / length
            lengths.append(length)
            rows.append((ex, ey, ez, ex * q_a[0] + ey * q_a[1] + ez * q_a[2], ex * q_b[0] + ez * q_b[2],
                         ex * q_g[0] + ey * q_g[1] + ez * q_g[2]))
        return lengths, rows

    def rows_with_jacobian(self, u: np.ndarray, w: np.ndarray, modes: bool) -> tuple[np.ndarray, np.ndarray]:
        """The leg lengths and their ``(6, 6)`` Jacobian in one array (the free orientation's evaluation).

        With extra bounded functions (``mechanical``, a branch selector) or a
        subclass that changed the kinematics, the base class's assembly.

        >>> m = Stewart63()
        >>> u, w = np.array([1.0, -0.5, 9.0]), np.array([0.1, -0.2, 0.3])
        >>> g, dg = m.rows_with_jacobian(u, w, modes=False)
        >>> v, du, dw = m.inputs_with_jacobian(u, w)
        >>> bool(np.array_equal(g, v) and np.array_equal(dg, np.hstack([du, dw])))
        True
        """
        if self.constraint_names or not self._own_rows_apply(Stewart63):
            return super().rows_with_jacobian(u, w, modes)
        lengths, rows = self._leg_rows(u, w)
        return np.array(lengths), np.array(rows)

    def inputs(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Leg lengths ``l1..l6`` (eq. 3.3 with 3.4)."""
        return np.linalg.norm(self._legs(u, w), axis=1)

    def inputs_many(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Leg lengths of many poses (rows of ``u`` and ``w``), shape ``(n, 6)``."""
        return leg_lengths_many(u, w, self.base, self.platform[_PLATFORM_OF_LEG])

    def inputs_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(dv/du, dv/dw)``, both ``(6, 3)``.

        ``dl_i/du = L_i / l_i`` and ``dl_i/dw_j = L_i . (dR/dw_j p_k) / l_i``
        with ``L_i`` the leg vector.
        """
        _, unit, dv_dw = self.inputs_with_jacobian(u, w)
        return unit, dv_dw

    def mode_function_names(self) -> tuple[str, ...]:
        """None: the 6-3's maps keep the home branch by continuation (the thesis's readings)."""
        return ()

    def inputs_hessian(self, u: np.ndarray, w: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """``sum_i weights_i d^2 l_i / d(x, y, z, alpha, beta, gamma)^2`` (6, 6).

        With the leg vector ``L_i = u + R p_k - B_i``, its Jacobian ``J_i = [I | dR/dw p_k]``
        and ``l_i = |L_i|``: ``d^2 l_i = (J_i^T J_i - grad l_i grad l_i^T) / l_i``
        plus ``(L_i / l_i) . (d^2 R / dw_j dw_k) p_k`` in the orientation block.

        >>> m = Stewart63()
        >>> u, w = np.array([1.0, -0.5, 9.0]), np.array([0.1, -0.2, 0.3])
        >>> wts = np.arange(1.0, 7.0)
        >>> eps, h = 1e-6, m.inputs_hessian(u, w, wts)
        >>> grad = lambda w_: wts @ np.hstack(m.inputs_jacobian(u, w_))
        >>> fd = (grad(w + [0, eps, 0]) - grad(w - [0, eps, 0])) / (2 * eps)
        >>> bool(np.allclose(h[:, 4], fd, atol=1e-6))
        True
        """
        offs, dps, _ = self._frame(w)
        legs = np.asarray(u, float) + offs  # (6, 3)
        length = np.sqrt(np.einsum("ij,ij->i", legs, legs))
        unit = legs / length[:, None]
        jac = np.concatenate([np.broadcast_to(np.eye(3), (6, 3, 3)), np.transpose(dps, (1, 2, 0))], axis=2)  # (6, 3, 6)
        grad = np.einsum("ic,icq->iq", unit, jac)
        wts = np.asarray(weights, float) / length
        out = np.einsum("i,icp,icq->pq", wts, jac, jac) - np.einsum("i,ip,iq->pq", wts, grad, grad)
        out[3:, 3:] += self._second_term(w, weights, unit)
        return out

    def _second_term(self, w: np.ndarray, weights: np.ndarray, unit: np.ndarray) -> np.ndarray:
        """``sum_i weights_i unit_i . d^2 (R p_k) / dw_j dw_k`` (3, 3), plain floats.

        The second derivatives of ``R p_k = Ry Rx Rz p_k`` in closed form (``p_k`` in the platform plane,
        ``Rz p_k = (e1, e2, 0)``), the two legs of each platform joint summed first.
        """
        ca, sa = math.cos(float(w[0])), math.sin(float(w[0]))
        cb, sb = math.cos(float(w[1])), math.sin(float(w[1]))
        cg, sg = math.cos(float(w[2])), math.sin(float(w[2]))
        aa = ab = ag = bb = bg = gg = 0.0
        ul = unit.tolist()
        wl = [float(x) for x in weights]
        for k, (px, py) in enumerate(self._platform_xy):
            e1 = px * cg - py * sg
            e2 = px * sg + py * cg
            i0, i1 = 2 * k, 2 * k + 1
            vx = wl[i0] * ul[i0][0] + wl[i1] * ul[i1][0]
            vy = wl[i0] * ul[i0][1] + wl[i1] * ul[i1][1]
            vz = wl[i0] * ul[i0][2] + wl[i1] * ul[i1][2]
            sae1, sae2 = sa * e1, sa * e2
            aa += -vx * sb * sae2 - vy * ca * e2 - vz * cb * sae2
            ab += vx * cb * ca * e2 - vz * sb * ca * e2
            ag += vx * sb * ca * e1 - vy * sae1 + vz * cb * ca * e1
            bb += vx * (-cb * e1 - sb * sae2) + vz * (sb * e1 - cb * sae2)
            bg += vx * (sb * e2 + cb * sae1) + vz * (cb * e2 - sb * sae1)
            gg += vx * (-cb * e1 - sb * sae2) - vy * ca * e2 + vz * (sb * e1 - cb * sae2)
        return np.array([[aa, ab, ag], [ab, bb, bg], [ag, bg, gg]])

    def constraints_hessian(self, u: np.ndarray, w: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """Second derivatives of the joint heights and the branch selector, weighted (6, 6)."""
        out = np.zeros((6, 6))
        weights = np.asarray(weights, float)
        k = 0
        if self.mechanical:
            second = rotation_second_derivatives(w)
            tops = self.platform  # T1, T2, T3 in platform coordinates
            out[3:, 3:] += np.einsum("i,jkd,id->jk", weights[:3], second[:, :, 2, :], tops)
            k = 3
        if self.branch is not None:
            out[4, 4] += weights[k] * self.branch * math.sin(float(w[1]))
        return out

    def home(self) -> tuple[np.ndarray, np.ndarray]:
        """Level platform on the axis: z = 10 if all legs fit, else legs at mid-range."""
        w = np.zeros(3)
        u = np.array([0.0, 0.0, 10.0])
        lim = self.input_limits
        if np.all((self.inputs(u, w) >= lim.lo) & (self.inputs(u, w) <= lim.hi)):
            return u, w
        # on the axis with a level platform all legs share the horizontal reach h
        h2 = float(np.sum(self._legs(np.zeros(3), w)[0] ** 2))
        target = float(np.max(lim.mid))
        return np.array([0.0, 0.0, math.sqrt(max(target**2 - h2, 0.0))]), w

    def constraint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Platform joints at or above the base plane (``mechanical=True``)."""
        n = len(self.constraint_names)
        return np.zeros(n), np.full(n, np.inf)

    def constraints_many(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """:meth:`constraints`' values of many poses (rows of ``u`` and ``w``), shape ``(n, nc)``."""
        u, w = np.asarray(u, float).reshape(-1, 3), np.asarray(w, float).reshape(-1, 3)
        cols = []
        if self.mechanical:  # T_k's height: u_z + (R p_k)_z
            cols.append(u[:, 2:3] + np.einsum("na,ka->nk", rotations_many(w)[:, 2, :], self.platform))
        if self.branch is not None:
            cols.append((u[:, 2] - self.branch * np.sin(w[:, 1]))[:, None])
        return np.hstack(cols) if cols else np.zeros((u.shape[0], 0))

    def constraints(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Heights of the platform joints T1..T3 when ``mechanical``, then the branch selector; none otherwise."""
        if not self.constraint_names:
            return super().constraints(u, w)
        if not self.mechanical:  # the branch selector alone (the thesis reading): plain floats
            b, beta = self.branch, float(w[1])
            return (np.array([float(u[2]) - b * math.sin(beta)]), _BRANCH_DU,
                    np.array([[0.0, -b * math.cos(beta), 0.0]]))
        vals, du, dw = [], [], []
        if self.mechanical:
            offs, dps, _ = self._frame(w)
            rows = [0, 2, 4]  # legs 1, 3, 5 end at T1, T2, T3
            vals.append(float(u[2]) + offs[rows, 2] + self.base[rows, 2])
            du.append(np.tile([0.0, 0.0, 1.0], (3, 1)))
            dw.append(dps[:, rows, 2].T)
        if self.branch is not None:
            vals.append(np.array([float(u[2]) - self.branch * math.sin(float(w[1]))]))
            du.append(np.array([[0.0, 0.0, 1.0]]))
            dw.append(np.array([[0.0, -self.branch * math.cos(float(w[1])), 0.0]]))
        return np.concatenate(vals), np.vstack(du), np.vstack(dw)

    def normal(self, w: np.ndarray) -> np.ndarray:
        """Unit normal ``R e_z`` of the platform."""
        return rotation(w)[:, 2]

    def mode(self, u: np.ndarray, v: np.ndarray, w: np.ndarray) -> str:
        """``"up"``: centre above the base plane (z > 0) and normal pointing up.

        Otherwise ``"flipped"`` (above, normal down), ``"below"`` (below or on the
        base plane, normal up) or ``"below-flipped"``.
        """
        above = float(u[2]) > 0.0
        facing_up = float(self.normal(w)[2]) > 0.0
        if above:
            return "up" if facing_up else "flipped"
        return "below" if facing_up else "below-flipped"

    def joints(self, u: np.ndarray, w: np.ndarray) -> dict[str, np.ndarray]:
        """Base joints B1..B6 and platform joints T1..T3 in global coordinates (see ``LEG_ENDS``)."""
        tops = np.asarray(u, float) + self.platform @ rotation(w).T
        out = {f"B{i + 1}": self.base[i].copy() for i in range(6)}
        out.update({f"T{k + 1}": tops[k] for k in range(3)})
        return out

    switches = {"mechanical": "keep the platform joints above the base plane"}

    def plane_readings(self) -> tuple[str, ...]:
        """``("thesis", "free")``: the thesis's in-plane tilt, and every angle free."""
        return ("thesis", "free")

    def plane_reading(self, name: str, theta: float) -> PlaneReading:
        """The reachable plane at ``theta`` (radians) for reading ``name``.

        ``"thesis"``: the platform tilts only within the plane (no twist, no
        sideways tilt), the reading of the thesis's Fig. 3.2: this platform seen
        from a frame turned to the plane (``frame = theta``) with alpha = gamma =
        0, sectioned at its own ``y = 0``, which is the original's plane
        ``theta`` in the same ``(rho, z)`` coordinates.  The in-plane tilt
        family has two assembly branches, a pose and its mirror image in the
        base plane; the selector ``z - k sin(beta) >= 0`` keeps the radiating
        pose's one.  On a grid of every feasible ``(rho, z, beta)``,
        ``|z - k sin beta| >= 2.5`` (2.546 at 0°) with ``k = 3`` for ``theta`` mod 120° within
        30° of 0° or 120° and ``k = -3`` within 30° of 60° (tests/test_fan.py):
        the selector never binds, it only keeps random probe starts on the
        radiating pose's branch.  ``"free"``: alpha, beta and gamma free.

        >>> spec = Stewart63().plane_reading("thesis", math.radians(30.0))
        >>> spec.fixed_indices, spec.mechanism.branch, round(math.degrees(spec.mechanism.frame), 9)
        ((0, 2), 3.0, 30.0)
        """
        theta = self._plane_angle(theta)
        if name == "free":
            return super().plane_reading(name, theta)
        if name != "thesis":
            self._unknown_reading(name)
        reduced = math.fmod(math.fmod(theta, THREE_FOLD) + THREE_FOLD, THREE_FOLD)
        k = 3.0 if abs(reduced - math.pi / 3.0) >= math.pi / 6.0 - 1e-12 else -3.0
        turned = Stewart63(self.a, self.b, self.d, self.input_limits.lo, self.input_limits.hi,
                           mechanical=self.mechanical, frame=self.frame + theta, branch=k)
        return PlaneReading("thesis", turned, (0, 2), (0.0, 0.0), 0.0, theta,
                            "thesis: alpha = gamma = 0 in the plane's frame (the platform tilts within the plane)",
                            extra={"frame": theta, "tilt": "beta, about the plane's normal"})

    def fan_symmetry(self, reading: str, orientation: Sequence[float] | None = None) -> tuple[float, bool]:
        """Three-fold with a mirror when every leg has the same limits (and a level or gamma-only orientation).

        >>> Stewart63().fan_symmetry("fixed", [0.2, 0.0, 0.0])
        (3.141592653589793, False)
        """
        equal = bool(np.all(self.input_limits.lo == self.input_limits.lo[0])
                     and np.all(self.input_limits.hi == self.input_limits.hi[0]))
        if not equal:
            return math.pi, False
        if reading != "fixed":
            return THREE_FOLD, True
        w = [0.0, 0.0, 0.0] if orientation is None else [float(x) for x in orientation]
        return (THREE_FOLD if w[0] == 0.0 and w[1] == 0.0 else math.pi), (w[0] == 0.0 and w[2] == 0.0)

    def reading_comparison(self) -> tuple[tuple[str, str, tuple[str, ...]], ...]:
        """The thesis reading, the thesis reading with the platform joints above the base, and the free reading."""
        return (("thesis", "thesis", ()), ("mechanical", "thesis", ("mechanical",)), ("free", "free", ()))

    def describe(self) -> dict[str, object]:
        """Plain-data description, with the dimensions a, b, d and the world frame angle (radians)."""
        out = super().describe()
        out["geometry"] = {"a": self.a, "b": self.b, "d": self.d}
        out["frame"] = self.frame
        out["mechanical"] = self.mechanical
        if self.branch is not None:
            out["branch"] = self.branch
        return out
