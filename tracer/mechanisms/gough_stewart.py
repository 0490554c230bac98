"""The Gough-Stewart (6-6) family: any six base joints, six platform joints and six strokes.

Leg ``i`` runs from the base joint ``b_i`` (world frame) to the platform joint
``p_i`` (platform frame, whose origin is the working point ``P = (x, y, z)``)::

    l_i = |P + R(alpha, beta, gamma) p_i - b_i|,   R = Ry(beta) @ Rx(alpha) @ Rz(gamma)

Orientation convention (the thesis's, eq. 3.4, as in the built-in 6-3): all
angles in **radians** in Python (degrees in files and on the command line);
read left to right, ``alpha`` turns about the fixed X axis, then ``beta`` about
the fixed Y axis, then ``gamma`` about the platform normal (the turned z axis).
The level platform is ``alpha = beta = gamma = 0``; its normal is
``R e_z = (sin beta cos alpha, -sin alpha, cos alpha cos beta)``.

The thesis's 6-3 (chapter 3) is the case with paired platform joints: legs
1, 2 end at T1, legs 3, 4 at T2 and legs 5, 6 at T3.

Passive-joint limits (optional).  Each base joint has an axis ``a_i`` (world
frame, the direction its cone of motion opens, ``+z`` by default) and each
platform joint an axis ``c_i`` (platform frame, ``-z`` by default: towards the
base).  With ``e_i`` the unit leg vector from base to platform, the joint angles are::

    theta_base_i = angle(e_i, a_i),      theta_platform_i = angle(-e_i, R c_i)

A limit ``theta <= theta_max`` is traced as the bounded function
``cos theta >= cos theta_max`` (smooth everywhere, unlike the angle at 0),
named ``cb1..cb6`` (base) and ``cp1..cp6`` (platform) in ``constraint_names``.

Assembly modes: the family reports one mode (``"default"``); a subclass or a
later mode declaration overrides :meth:`GoughStewart.mode`.
"""

from __future__ import annotations

import logging
import math
from typing import Sequence

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.base.limits import Limits
from tracer.base.mechanism import ParallelMechanism
from tracer.mechanisms.interior_pose import InteriorPose, most_interior
from tracer.mechanisms.stewart63 import rotation_second_derivatives  # the same R = Ry Rx Rz
from tracer.mechanisms.pose import as_points, check_distinct_legs, leg_lengths_many, rotations_many, solve_pose

__all__ = ["GoughStewart", "rotation_and_derivatives", "circular_layout"]

logger = logging.getLogger(__name__)


def rotation_and_derivatives(w: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """``R = Ry(beta) Rx(alpha) Rz(gamma)`` and ``dR/d(alpha, beta, gamma)`` (shape (3, 3, 3)); radians.

    >>> r, dr = rotation_and_derivatives([0.0, math.pi / 2, 0.0])
    >>> (r @ [0.0, 0.0, 1.0]).round(12).tolist()
    [1.0, 0.0, 0.0]
    """
    ca, sa = math.cos(w[0]), math.sin(w[0])
    cb, sb = math.cos(w[1]), math.sin(w[1])
    cg, sg = math.cos(w[2]), math.sin(w[2])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])
    drx = np.array([[0.0, 0.0, 0.0], [0.0, -sa, -ca], [0.0, ca, -sa]])
    ry = np.array([[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]])
    dry = np.array([[-sb, 0.0, cb], [0.0, 0.0, 0.0], [-cb, 0.0, -sb]])
    rz = np.array([[cg, -sg, 0.0], [sg, cg, 0.0], [0.0, 0.0, 1.0]])
    drz = np.array([[-sg, -cg, 0.0], [cg, -sg, 0.0], [0.0, 0.0, 0.0]])
    ryx = ry @ rx
    return ryx @ rz, np.stack([ry @ drx @ rz, dry @ rx @ rz, ryx @ drz])


def circular_layout(radius: float, angles_deg: Sequence[float], z: float = 0.0) -> np.ndarray:
    """Joints on a circle: ``(radius cos t, radius sin t, z)`` for each angle ``t`` in **degrees**.

    >>> circular_layout(2.0, [0, 90]).round(12).tolist()
    [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]
    """
    t = np.radians(np.asarray(angles_deg, dtype=float))
    return np.column_stack([radius * np.cos(t), radius * np.sin(t), np.full(t.size, float(z))])


def _axes(value: object, default: Sequence[float], what: str, owner: str) -> np.ndarray:
    if value is None:
        arr = np.tile(np.asarray(default, float), (6, 1))
    else:
        arr = np.asarray(value, dtype=float) if not isinstance(value, np.ndarray) else value.astype(float)
        if arr.shape == (3,):
            arr = np.tile(arr, (6, 1))
        arr = as_points(arr, 6, 3, what, owner)
    norms = np.linalg.norm(arr, axis=1)
    if np.any(norms <= 1e-12):
        raise InvalidInputError(f"{owner}: {what} = {arr.tolist()} has a zero axis; give non-zero directions")
    return arr / norms[:, None]


def _max_angles(value: object, what: str, owner: str) -> np.ndarray:
    """Six limits in degrees (a number for all); ``None`` = no limit (180)."""
    if value is None:
        return np.full(6, 180.0)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{owner}: {what} = {value!r} must be a number or six numbers (degrees)") from None
    if arr.ndim == 0:
        arr = np.full(6, float(arr))
    if arr.shape != (6,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0.0) or np.any(arr > 180.0):
        raise InvalidInputError(
            f"{owner}: {what} = {value!r} must be a number or six numbers of degrees in (0, 180]"
        )
    return arr


class GoughStewart(ParallelMechanism):
    """Gough-Stewart 6-6 platform; outputs (x, y, z), inputs l1..l6, intermediates (alpha, beta, gamma) in radians.

    Parameters
    ----------
    base : (6, 3) array_like
        Base joints in the world frame.
    platform : (6, 3) array_like
        Platform joints in the platform frame (origin = working point).
    lo, hi : sequence of float
        Leg strokes, one ``(min, max)`` per leg, in length units; ``0 < lo <= hi``.
    home : sequence of float, optional
        ``(x, y, z, alpha, beta, gamma)``, angles in **radians**: a pose in the
        working mode; by default every leg at mid-stroke, else the most interior
        pose (see :meth:`home`).
    base_max_deg, platform_max_deg : float or sequence of 6 floats, optional
        Passive-joint limits in **degrees**: the largest angle between a leg and
        its joint's axis.  A joint with 180 (or ``None``) has no limit.
    base_axes : (3,) or (6, 3) array_like, optional
        Base joint axes in the world frame (``(0, 0, 1)`` by default).
    platform_axes : (3,) or (6, 3) array_like, optional
        Platform joint axes in the platform frame (``(0, 0, -1)`` by default).
    name : str
        Name shown in maps and errors (``"gough-stewart"``).

    Raises
    ------
    InvalidInputError
        A joint table of the wrong shape or with NaN, two legs with the same base and
        platform joints, collinear platform joints (one rotation undetermined), a bad
        passive-joint limit or axis, or a home pose outside the limits.
    InvalidLimitsError
        A stroke with min > max or min <= 0 (the message names the leg).

    Examples
    --------
    >>> import numpy as np
    >>> base = circular_layout(10.0, [-10, 10, 110, 130, 230, 250])
    >>> platform = circular_layout(5.0, [-50, 50, 70, 170, 190, 290])
    >>> m = GoughStewart(base, platform, lo=[10] * 6, hi=[16] * 6)
    >>> u, w = m.home()
    >>> bool(np.allclose(m.inputs(u, w), 13.0))
    True
    >>> limited = GoughStewart(base, platform, [10] * 6, [16] * 6, base_max_deg=40, platform_max_deg=40)
    >>> limited.constraint_names[:2], len(limited.constraint_names)
    (('cb1', 'cb2'), 12)
    """

    name = "gough-stewart"
    output_names = ("x", "y", "z")
    input_names = ("l1", "l2", "l3", "l4", "l5", "l6")
    intermediate_names = ("alpha", "beta", "gamma")
    angle_names = ("alpha", "beta", "gamma")

    def __init__(
        self,
        base: Sequence[Sequence[float]],
        platform: Sequence[Sequence[float]],
        lo: Sequence[float],
        hi: Sequence[float],
        home: Sequence[float] | None = None,
        base_max_deg: float | Sequence[float] | None = None,
        platform_max_deg: float | Sequence[float] | None = None,
        base_axes: Sequence[float] | Sequence[Sequence[float]] | None = None,
        platform_axes: Sequence[float] | Sequence[Sequence[float]] | None = None,
        name: str = "gough-stewart",
    ) -> None:
        self.name = str(name)
        self.base = as_points(base, 6, 3, "base", self.name)
        self.platform = as_points(platform, 6, 3, "platform", self.name)
        check_distinct_legs(self.base, self.platform, self.name)
        spread = self.platform - self.platform.mean(axis=0)
        if np.linalg.matrix_rank(spread, tol=1e-9 * max(1.0, float(np.max(np.abs(self.platform))))) < 2:
            raise InvalidInputError(
                f"{self.name}: platform = {self.platform.tolist()} has its joints on one line, so a rotation about "
                "that line changes no leg: give platform joints that span a plane"
            )
        self.base_axes = _axes(base_axes, (0.0, 0.0, 1.0), "base_axes", self.name)
        self.platform_axes = _axes(platform_axes, (0.0, 0.0, -1.0), "platform_axes", self.name)
        #: Passive-joint limits in degrees (180 = none), per leg.
        self.base_max_deg = _max_angles(base_max_deg, "base_max_deg", self.name)
        self.platform_max_deg = _max_angles(platform_max_deg, "platform_max_deg", self.name)
        self._base_rows = np.flatnonzero(self.base_max_deg < 180.0)
        self._platform_rows = np.flatnonzero(self.platform_max_deg < 180.0)
        self.constraint_names = tuple(f"cb{i + 1}" for i in self._base_rows) + tuple(
            f"cp{i + 1}" for i in self._platform_rows)
        for arr in (self.base, self.platform, self.base_axes, self.platform_axes):
            arr.setflags(write=False)
        super().__init__(Limits(np.asarray(lo, float), np.asarray(hi, float), self.input_names, positive=True))
        self._cache: dict[tuple[float, float, float], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
        self._home = None if home is None else self._check_home(home)
        #: the pose :meth:`home` found (searched once)
        self._found: tuple[np.ndarray, np.ndarray] | None = None

    # --- kinematics ---------------------------------------------------------------------------

    def _frame(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``R p_i - b_i`` (6, 3), ``dR/dw_j p_i`` (3, 6, 3), ``R`` and ``dR/dw`` (cached per orientation)."""
        key = (float(w[0]), float(w[1]), float(w[2]))
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        rot, drot = rotation_and_derivatives(key)
        offs = self.platform @ rot.T - self.base
        dps = np.einsum("kab,ib->kia", drot, self.platform)
        if len(self._cache) > 64:
            self._cache.clear()
        self._cache[key] = (offs, dps, rot, drot)
        return offs, dps, rot, drot

    def legs(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Leg vectors ``P + R p_i - b_i``, shape (6, 3)."""
        return np.asarray(u, float)[None, :] + self._frame(w)[0]

    def inputs(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Leg lengths ``l1..l6``."""
        return np.linalg.norm(self.legs(u, w), axis=1)

    def output_box(self) -> np.ndarray:
        """Every leg reaches at most its stroke plus its platform joint's radius: ``|P - b_i| <= hi_i + |p_i|``."""
        reach = self.input_limits.hi + np.linalg.norm(self.platform, axis=1)
        return np.array([np.max(self.base - reach[:, None], axis=0), np.min(self.base + reach[:, None], axis=0)])

    def inputs_many(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Leg lengths of many poses (rows of ``u`` and ``w``), shape ``(n, 6)``."""
        return leg_lengths_many(u, w, self.base, self.platform)

    def inputs_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(dv/du, dv/dw)``, both (6, 3): ``dl_i/du = e_i`` and ``dl_i/dw_j = e_i . (dR/dw_j p_i)``."""
        _, dv_du, dv_dw = self.inputs_with_jacobian(u, w)
        return dv_du, dv_dw

    def inputs_with_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(v, dv/du, dv/dw)`` in one pass."""
        offs, dps, _, _ = self._frame(w)
        legs = np.asarray(u, float)[None, :] + offs
        length = np.sqrt(np.einsum("ij,ij->i", legs, legs))
        unit = legs / length[:, None]
        return length, unit, np.einsum("ij,kij->ik", unit, dps)

    def inputs_hessians(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Each leg's second derivatives ``d^2 l_i / d(x, y, z, alpha, beta, gamma)^2``, shape (6, 6, 6).

        With the leg vector ``L_i = u + R p_i - b_i``, its Jacobian
        ``J_i = [I | dR/dw p_i]`` and ``n_i = L_i / l_i``:
        ``(J_i^T J_i - grad l_i grad l_i^T) / l_i`` plus
        ``n_i . (d^2 R / dw_j dw_k) p_i`` in the orientation block.

        >>> m = GoughStewart(circular_layout(10, [-10, 10, 110, 130, 230, 250]),
        ...                  circular_layout(5, [-50, 50, 70, 170, 190, 290]), [8] * 6, [15] * 6)
        >>> u, w, eps = np.array([0.5, -0.2, 11.0]), np.array([0.1, -0.2, 0.3]), 1e-6
        >>> fd = (m.inputs_jacobian(u, w + [0, eps, 0])[1] - m.inputs_jacobian(u, w - [0, eps, 0])[1]) / (2 * eps)
        >>> bool(np.allclose(m.inputs_hessians(u, w)[:, 4, 3:], fd, atol=1e-8))
        True
        """
        offs, dps, _, _ = self._frame(w)
        legs = np.asarray(u, float)[None, :] + offs
        length = np.sqrt(np.einsum("ij,ij->i", legs, legs))
        unit = legs / length[:, None]
        jac = np.concatenate([np.broadcast_to(np.eye(3), (6, 3, 3)), np.transpose(dps, (1, 2, 0))], axis=2)  # (6, 3, 6)
        grad = np.einsum("ic,icq->iq", unit, jac)
        out = (np.einsum("icp,icq->ipq", jac, jac) - np.einsum("ip,iq->ipq", grad, grad)) / length[:, None, None]
        second = rotation_second_derivatives(w)  # (j, k, 3, 3)
        out[:, 3:, 3:] += np.einsum("ic,jkcd,id->ijk", unit, second, self.platform)
        return out

    def inputs_hessian(self, u: np.ndarray, w: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """``sum_i weights_i d^2 l_i / d(u, w)^2`` (6, 6), from :meth:`inputs_hessians`."""
        return np.tensordot(np.asarray(weights, float), self.inputs_hessians(u, w), axes=1)

    # --- passive-joint limits -----------------------------------------------------------------

    def joint_angles_deg(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Angles (degrees) between each leg and its base joint axis, and its platform joint axis."""
        legs = self.legs(u, w)
        e = legs / np.linalg.norm(legs, axis=1)[:, None]
        rot = self._frame(w)[2]
        cb = np.clip(np.einsum("ij,ij->i", e, self.base_axes), -1.0, 1.0)
        cp = np.clip(-np.einsum("ij,ij->i", e, self.platform_axes @ rot.T), -1.0, 1.0)
        return np.degrees(np.arccos(cb)), np.degrees(np.arccos(cp))

    def constraint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """``cos(theta_max) <= cos(theta)`` for each limited joint (upper side unbounded)."""
        lo = np.cos(np.radians(np.concatenate([self.base_max_deg[self._base_rows],
                                               self.platform_max_deg[self._platform_rows]])))
        return lo, np.full(lo.size, np.inf)

    def constraints(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cosines of the limited joint angles and their Jacobians ``(c, dc/du, dc/dw)``.

        With ``e = L / l`` and ``de/dL = (I - e e^T) / l``: ``d(e . a)/du = (a - (e . a) e) / l``
        and ``d(e . a)/dw_j = (a - (e . a) e) / l . dR/dw_j p``; the platform joint's
        axis turns with the platform, which adds ``e . dR/dw_j c``.
        """
        if not self.constraint_names:
            return super().constraints(u, w)
        offs, dps, rot, drot = self._frame(w)
        legs = np.asarray(u, float)[None, :] + offs
        length = np.sqrt(np.einsum("ij,ij->i", legs, legs))
        e = legs / length[:, None]
        vals, du, dw = [], [], []
        rows = self._base_rows
        if rows.size:
            a = self.base_axes[rows]
            ea = np.einsum("ij,ij->i", e[rows], a)
            grad = (a - ea[:, None] * e[rows]) / length[rows, None]
            vals.append(ea)
            du.append(grad)
            dw.append(np.einsum("ij,kij->ik", grad, dps[:, rows, :]))
        rows = self._platform_rows
        if rows.size:
            c = self.platform_axes[rows] @ rot.T  # world-frame axes
            dc = np.einsum("kab,ib->kia", drot, self.platform_axes[rows])
            ec = np.einsum("ij,ij->i", e[rows], c)
            grad = (c - ec[:, None] * e[rows]) / length[rows, None]
            vals.append(-ec)
            du.append(-grad)
            dw.append(-(np.einsum("ij,kij->ik", grad, dps[:, rows, :]) + np.einsum("ij,kij->ik", e[rows], dc)))
        return np.concatenate(vals), np.vstack(du), np.vstack(dw)

    # --- home ---------------------------------------------------------------------------------

    def _within(self, u: np.ndarray, w: np.ndarray) -> bool:
        v = self.inputs(u, w)
        lim = self.input_limits
        tol = 1e-9 * max(1.0, float(np.max(lim.hi)))
        ok = bool(np.all(v >= lim.lo - tol) and np.all(v <= lim.hi + tol))
        if ok and self.constraint_names:
            c = self.constraints(u, w)[0]
            ok = bool(np.all(c >= self.constraint_limits()[0] - 1e-12))
        return ok

    def _check_home(self, home: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        h = np.asarray(home, dtype=float)
        if h.shape != (6,) or not np.all(np.isfinite(h)):
            raise InvalidInputError(
                f"{self.name}: home = {list(np.atleast_1d(h))} must be (x, y, z, alpha, beta, gamma), angles in radians"
            )
        u, w = h[:3].copy(), h[3:].copy()
        if not self._within(u, w):
            raise InvalidInputError(
                f"{self.name}: home = {h.tolist()} gives legs {self.inputs(u, w).round(6).tolist()} outside the strokes "
                f"{self.input_limits.lo.tolist()} - {self.input_limits.hi.tolist()} (or a passive joint past its limit); "
                "give a pose within the limits"
            )
        return u, w

    def home(self) -> tuple[np.ndarray, np.ndarray]:
        """A pose within the limits: the given ``home``, else every leg at mid-stroke, else the most interior pose.

        Tried in this order (the first that lies within the limits, in the up
        mode ``z > max(base z)``, is used; the result is kept):

        1. every leg at mid-stroke, solved by Gauss-Newton from a level platform
           above the base's centroid, then from slightly tilted ones;
        2. the level platform on the vertical through the centroid whose legs are
           closest to mid-stroke;
        3. the most interior pose (:meth:`interior_pose`): the largest smallest
           margin to the strokes (and passive-joint limits), by a bounded max-min
           search from a grid of positions, heights, tilts and yaws.

        Raises
        ------
        InvalidInputError
            If none of them finds a pose within the limits; the message says what
            was searched and how far the best pose is from the limits.
        """
        if self._home is not None:
            return self._home[0].copy(), self._home[1].copy()
        if self._found is None:
            self._found = self._search_home()
        return self._found[0].copy(), self._found[1].copy()

    def _up(self, x: np.ndarray) -> bool:
        return bool(x[2] > float(np.max(self.base[:, 2])))

    def _level_estimate(self) -> tuple[np.ndarray, float]:
        """The offset of the centroids (x, y) and a height with legs near mid-stroke."""
        mid = self.input_limits.mid
        xy = self.base[:, :2].mean(axis=0) - self.platform[:, :2].mean(axis=0)
        h2 = np.sum((self.platform - self.base)[:, :2] ** 2 + 0.0, axis=1)
        dz = self.base[:, 2] - self.platform[:, 2]
        z0 = float(np.mean(dz + np.sqrt(np.maximum(mid**2 - h2, 0.25 * mid**2))))
        return xy, z0

    def _search_home(self) -> tuple[np.ndarray, np.ndarray]:
        mid = self.input_limits.mid
        xy, z0 = self._level_estimate()

        def residual(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            v, dv_du, dv_dw = self.inputs_with_jacobian(x[:3], x[3:])
            return v - mid, np.hstack([dv_du, dv_dw])

        starts = [np.array([xy[0], xy[1], z0, a, b, 0.0]) for a, b in ((0, 0), (0.1, 0), (0, 0.1), (-0.1, -0.1))]
        x = solve_pose(residual, starts,
                       accept=lambda x: self._up(x) and bool(np.all(np.abs(x[3:]) < 1.5))
                       and self._within(x[:3], x[3:]))
        if x is not None:
            return x[:3].copy(), x[3:].copy()
        w = np.zeros(3)
        top = z0 + float(np.max(self.input_limits.hi))
        zs = np.linspace(float(np.max(self.base[:, 2])), top, 2001)[1:]
        best = min(zs, key=lambda z: float(np.sum((self.inputs(np.array([xy[0], xy[1], z]), w) - mid) ** 2)))
        u = np.array([xy[0], xy[1], best])
        if self._within(u, w):
            return u, w
        found = self.interior_pose()
        x = found.x
        if found.margin >= 0.0 and self._up(x) and self._within(x[:3], x[3:]):
            logger.info("%s: home by the max-min search, margin %.4g of the half-strokes", self.name, found.margin)
            return x[:3].copy(), x[3:].copy()
        raise InvalidInputError(
            f"{self.name}: found no pose with every leg within the strokes {self.input_limits.lo.tolist()} - "
            f"{self.input_limits.hi.tolist()}"
            + (" and every passive joint within its limit" if self.constraint_names else "")
            + f". Tried: Gauss-Newton to mid-stroke from {len(starts)} level and tilted starts; the level platform "
            f"on the vertical through the centroid for z in ({float(zs[0]):.4g}, {top:.4g}]; and a bounded max-min "
            f"search of the margin to the limits ({found.runs} runs from the best of {found.screened} poses: "
            f"{self._grid_text()}) in the up mode, every platform joint above z = {float(np.max(self.base[:, 2])):.4g}. "
            f"The best pose {self._pose_text(x)} {self._worst_text(x)}. "
            "Check the limits or give home = (x, y, z, alpha, beta, gamma)"
        )

    # --- the most interior pose ---------------------------------------------------------------

    #: The grid of the max-min search's starts: heights (fractions of the level mid-stroke height above the
    #: base), tilts (alpha and beta, radians), yaws (gamma, radians) and shifts (fractions of the base's radius).
    _GRID_HEIGHTS = (0.5, 0.75, 1.0, 1.25, 1.5)
    _GRID_TILTS = (0.0, -0.25, 0.25)
    _GRID_YAWS = (0.0, -0.3, 0.3, -0.6, 0.6)
    _GRID_SHIFTS = ((0.0, 0.0), (0.25, 0.0), (-0.25, 0.0), (0.0, 0.25), (0.0, -0.25))
    #: Bound of every angle in the search (radians): as the mid-stroke solve's acceptance, |angle| < 1.5.
    _ANGLE_BOUND = 1.4
    #: The search's preference for a level platform: ``_LEVEL_WEIGHT / 2`` of margin per rad^2 of rotation.
    _LEVEL_WEIGHT = 1.0

    def _scales(self) -> tuple[np.ndarray, np.ndarray]:
        lim = self.input_limits
        floor = 1e-6 * max(1.0, float(np.max(lim.hi)))
        half = np.maximum(0.5 * (lim.hi - lim.lo), floor)
        c_lo = self.constraint_limits()[0]
        return half, np.maximum(1.0 - c_lo, 1e-6)

    def margins(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Scaled margins to the limits and their Jacobian ``d/d(u, w)`` (analytic).

        The margins are ``(l_i - lo_i) / s_i`` and ``(hi_i - l_i) / s_i`` with
        the half-stroke ``s_i`` (both 1 at mid-stroke), then, for each limited
        passive joint, ``(cos theta - cos theta_max) / (1 - cos theta_max)``
        (1 with the leg along the joint's axis).  All are ``>= 0`` exactly
        within the limits.

        >>> m = GoughStewart(circular_layout(10.0, [-10, 10, 110, 130, 230, 250]),
        ...                  circular_layout(5.0, [-50, 50, 70, 170, 190, 290]), [10] * 6, [16] * 6)
        >>> u, w = m.home()
        >>> val, jac = m.margins(u, w)
        >>> val.round(9).tolist() == [1.0] * 12, jac.shape
        (True, (12, 6))
        """
        lim = self.input_limits
        half, c_scale = self._scales()
        v, dv_du, dv_dw = self.inputs_with_jacobian(u, w)
        jac = np.hstack([dv_du, dv_dw]) / half[:, None]
        vals = [(v - lim.lo) / half, (lim.hi - v) / half]
        jacs = [jac, -jac]
        if self.constraint_names:
            c, dc_du, dc_dw = self.constraints(u, w)
            c_lo = self.constraint_limits()[0]
            vals.append((c - c_lo) / c_scale)
            jacs.append(np.hstack([dc_du, dc_dw]) / c_scale[:, None])
        return np.concatenate(vals), np.vstack(jacs)

    def _grid(self) -> np.ndarray:
        xy, z0 = self._level_estimate()
        zb = float(np.max(self.base[:, 2]))
        rise = max(z0 - zb, 0.25 * float(np.min(self.input_limits.hi)))
        radius = float(np.mean(np.linalg.norm(self.base[:, :2] - self.base[:, :2].mean(axis=0), axis=1)))
        rows = []
        for fz in self._GRID_HEIGHTS:
            for sx, sy in self._GRID_SHIFTS:
                for a in self._GRID_TILTS:
                    for b in self._GRID_TILTS:
                        for g in self._GRID_YAWS:
                            rows.append((xy[0] + sx * radius, xy[1] + sy * radius, zb + fz * rise, a, b, g))
        return np.array(rows)

    def _grid_text(self) -> str:
        _, z0 = self._level_estimate()
        zb = float(np.max(self.base[:, 2]))
        rise = max(z0 - zb, 0.25 * float(np.min(self.input_limits.hi)))
        zs = [zb + f * rise for f in self._GRID_HEIGHTS]
        return (f"heights z {min(zs):.4g} to {max(zs):.4g}, tilts up to {math.degrees(max(self._GRID_TILTS)):.3g} deg, "
                f"yaws up to {math.degrees(max(self._GRID_YAWS)):.3g} deg, shifts up to "
                f"{max(max(abs(a), abs(b)) for a, b in self._GRID_SHIFTS):.3g} of the base radius; "
                f"angles bounded by {math.degrees(self._ANGLE_BOUND):.3g} deg")

    def _grid_scores(self, grid: np.ndarray) -> np.ndarray:
        lim = self.input_limits
        half, c_scale = self._scales()
        with np.errstate(all="ignore"):
            v = self.inputs_many(grid[:, :3], grid[:, 3:])
            score = np.min(np.minimum(v - lim.lo, lim.hi - v) / half, axis=1)
            if self.constraint_names:
                c = self.constraints_many(grid[:, :3], grid[:, 3:])
                score = np.minimum(score, np.min((c - self.constraint_limits()[0]) / c_scale, axis=1))
        return np.where(np.isfinite(score), score, -np.inf)

    def interior_pose(self, keep: int = 8) -> InteriorPose:
        """The most interior pose in the up mode: the largest smallest margin (:meth:`margins`).

        A grid of starts (positions about the centroid, heights, tilts and yaws)
        is scored by its smallest margin; a bounded max-min search (SLSQP, with
        the analytic Jacobians) runs from the ``keep`` best, with ``z`` above
        the base and every angle within 1.4 rad.  A margin ``>= 0`` is a pose
        within every limit; 1 is every leg at mid-stroke.  Deterministic.

        >>> m = GoughStewart(circular_layout(10.0, [-10, 10, 110, 130, 230, 250]),
        ...                  circular_layout(5.0, [-50, 50, 70, 170, 190, 290]), [10] * 6, [16] * 6)
        >>> best = m.interior_pose()
        >>> round(best.margin, 6), bool(np.allclose(m.inputs(best.x[:3], best.x[3:]), 13.0, atol=1e-5))
        (1.0, True)
        """
        grid = self._grid()
        zb = float(np.max(self.base[:, 2]))
        reach = float(np.max(self.input_limits.hi) + np.max(np.linalg.norm(self.platform, axis=1)))
        lo_box = np.min(self.base, axis=0) - reach
        hi_box = np.max(self.base, axis=0) + reach
        gap = 1e-6 * max(1.0, reach)
        bounds = np.array([[lo_box[0], hi_box[0]], [lo_box[1], hi_box[1]], [zb + gap, hi_box[2]]]
                          + [[-self._ANGLE_BOUND, self._ANGLE_BOUND]] * 3)

        def margins(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return self.margins(x[:3], x[3:])

        def up(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            # the up mode: every platform joint above the highest base joint (z of P + R p_i)
            offs, dps, _, _ = self._frame(x[3:])
            c = x[2] + offs[:, 2] + self.base[:, 2] - zb
            jac = np.zeros((6, 6))
            jac[:, 2] = 1.0
            jac[:, 3:] = dps[:, :, 2].T
            return c, jac

        scores = np.where(self._grid_up(grid, zb), self._grid_scores(grid), -np.inf)
        weights = np.array([0.0, 0.0, 0.0] + [self._LEVEL_WEIGHT] * 3)
        found = most_interior(margins, grid, scores, bounds, keep=keep, target=1.0, weights=weights, hard=up)
        if found.margin < 0.0:  # the preference for a level platform must not hide a pose within the limits
            plain = most_interior(margins, grid, scores, bounds, keep=keep, target=1.0, hard=up)
            if plain.margin > found.margin:
                found = InteriorPose(plain.x, plain.margin, found.runs + plain.runs, found.screened)
        return found

    def _grid_up(self, grid: np.ndarray, zb: float) -> np.ndarray:
        tops = grid[:, None, 2] + np.einsum("nab,ib->nia", rotations_many(grid[:, 3:]), self.platform)[:, :, 2]
        return np.all(tops > zb, axis=1)

    def _pose_text(self, x: np.ndarray) -> str:
        return (f"(x, y, z) = {np.round(x[:3], 4).tolist()}, (alpha, beta, gamma) = "
                f"{np.round(np.degrees(x[3:]), 3).tolist()} deg")

    def _worst_text(self, x: np.ndarray) -> str:
        lim = self.input_limits
        v = self.inputs(x[:3], x[3:])
        below, above = lim.lo - v, v - lim.hi
        i = int(np.argmax(np.maximum(below, above)))
        parts = []
        if below[i] > 0:
            parts.append(f"leaves leg l{i + 1} = {v[i]:.6g} short of its min {lim.lo[i]:.6g} by {below[i]:.4g}")
        elif above[i] > 0:
            parts.append(f"leaves leg l{i + 1} = {v[i]:.6g} past its max {lim.hi[i]:.6g} by {above[i]:.4g}")
        if self.constraint_names:
            c = self.constraints(x[:3], x[3:])[0]
            gap = self.constraint_limits()[0] - c
            j = int(np.argmax(gap))
            if gap[j] > 0:
                tb, tp = self.joint_angles_deg(x[:3], x[3:])
                angle = np.concatenate([tb[self._base_rows], tp[self._platform_rows]])[j]
                limit = np.concatenate([self.base_max_deg[self._base_rows], self.platform_max_deg[self._platform_rows]])[j]
                parts.append(f"turns joint {self.constraint_names[j]} to {angle:.4g} deg past its limit {limit:.4g}")
        return " and ".join(parts) if parts else "is on the limits"

    def normal(self, w: np.ndarray) -> np.ndarray:
        """Unit normal ``R e_z`` of the platform."""
        return self._frame(w)[2][:, 2].copy()

    def joints(self, u: np.ndarray, w: np.ndarray) -> dict[str, np.ndarray]:
        """Base joints B1..B6 and platform joints P1..P6 in the world frame (for drawing)."""
        tops = np.asarray(u, float)[None, :] + self.platform @ self._frame(w)[2].T
        out = {f"B{i + 1}": self.base[i].copy() for i in range(6)}
        out.update({f"P{i + 1}": tops[i] for i in range(6)})
        return out

    def describe(self) -> dict[str, object]:
        """Plain-data description, with the joint tables and passive-joint limits (degrees)."""
        out = super().describe()
        out["family"] = "gough-stewart"
        out["base"] = self.base.tolist()
        out["platform"] = self.platform.tolist()
        if self.constraint_names:
            out["base_max_deg"] = self.base_max_deg.tolist()
            out["platform_max_deg"] = self.platform_max_deg.tolist()
        return out
