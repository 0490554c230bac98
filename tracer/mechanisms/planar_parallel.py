"""The planar parallel 3-RPR family: any three base joints, platform joints and leg strokes.

Leg ``i`` runs from the base joint ``b_i`` (world frame) to the platform joint
``p_i`` (platform frame).  The platform frame's origin is the working point
``P = (x, y)`` and it is turned by ``phi`` (radians) from the world frame, so
the platform joint sits at ``P + R(phi) p_i`` and the leg length is::

    l_i = |P + R(phi) p_i - b_i|,   R(phi) = [[cos phi, -sin phi], [sin phi, cos phi]]

The thesis's planar Stewart platform (section 2.6) is the case
``base = C, D, E = (-1, 0), (1, 0), (2, 0)`` and ``platform = (-1, 0), (-1, 0), (1, 0)``:
legs 1 and 2 share the platform joint A.

Assembly modes (:meth:`PlanarParallel.mode_functions`): with three distinct
platform joints, the sign of ``det dv/d(u, w)`` (the mechanism base's default).
When two legs share a platform joint (a dyad, as legs 1 and 2 of the planar
Stewart platform), ``det J`` has the same sign on a pose and its mirror image in
the dyad's base line, so the finer indicators are used, as the thesis does:
for the dyad, the side of its base line the shared joint lies on,
``cross(b_j - b_i, T - b_i)``; for the third leg, the side of the platform line
its base joint lies on, ``cross(T_k - T, b_k - T_k)``.  For the thesis's
geometry these are the built-in's ``A_y`` and ``cross(B-A,E-B)`` up to positive
factors, so the same file maps the same mode.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.base.limits import Limits
from tracer.base.mechanism import ParallelMechanism
from tracer.mechanisms.pose import as_points, check_distinct_legs, solve_pose

__all__ = ["PlanarParallel"]


class PlanarParallel(ParallelMechanism):
    """Planar 3-RPR; outputs (x, y), inputs (l1, l2, l3), intermediate phi (radians).

    Parameters
    ----------
    base : (3, 2) array_like
        Base joints in the world frame.
    platform : (3, 2) array_like
        Platform joints in the platform frame (its origin is the working point).
    lo, hi : sequence of float
        Leg length limits (strokes), one per leg, in length units; ``0 < lo <= hi``.
    home : sequence of float, optional
        ``(x, y, phi)`` with ``phi`` in **radians**: a pose in the working mode.
        By default a pose with every leg at mid-stroke is solved for (see :meth:`home`).
    name : str
        Name shown in maps and errors (``"planar-parallel"``).

    Raises
    ------
    InvalidInputError
        A joint table of the wrong shape or with NaN, two legs with the same base
        and platform joints, all platform joints at one point (phi undetermined),
        or a home pose outside the limits.
    InvalidLimitsError
        A stroke with min > max or min <= 0 (the message names the leg).

    Examples
    --------
    A triangular platform on a triangular base:

    >>> import numpy as np
    >>> m = PlanarParallel([[0, 0], [10, 0], [3, 8]], [[0, 0], [4, 0], [1, 3]], lo=[4, 4, 4], hi=[9, 9, 9])
    >>> u, w = m.home()
    >>> bool(np.allclose(m.inputs(u, w), 6.5))
    True

    The thesis's planar Stewart platform (two platform joints coincide):

    >>> ps = PlanarParallel([[-1, 0], [1, 0], [2, 0]], [[-1, 0], [-1, 0], [1, 0]],
    ...                     lo=[2 ** 0.5, 2 ** 0.5, 1], hi=[2, 2, 3 ** 0.5])
    >>> ps.inputs(np.array([1.0, 1.0]), np.array([0.0])).round(6).tolist()
    [1.414214, 1.414214, 1.0]
    """

    name = "planar-parallel"
    output_names = ("x", "y")
    input_names = ("l1", "l2", "l3")
    intermediate_names = ("phi",)
    angle_names = ("phi",)

    def __init__(
        self,
        base: Sequence[Sequence[float]],
        platform: Sequence[Sequence[float]],
        lo: Sequence[float],
        hi: Sequence[float],
        home: Sequence[float] | None = None,
        name: str = "planar-parallel",
        fixed_orientation_modes: str = "all",
    ) -> None:
        self.name = str(name)
        if fixed_orientation_modes not in ("all", "home"):
            raise InvalidInputError(f"{name}: fixed_orientation_modes = {fixed_orientation_modes!r}; give 'all' or 'home'")
        #: ``"all"`` (default) or ``"home"``: the assembly modes a fixed-orientation map keeps.
        self.fixed_orientation_modes = fixed_orientation_modes
        self.base = as_points(base, 3, 2, "base", self.name)
        self.platform = as_points(platform, 3, 2, "platform", self.name)
        check_distinct_legs(self.base, self.platform, self.name)
        spread = self.platform - self.platform.mean(axis=0)
        if float(np.max(np.linalg.norm(spread, axis=1))) <= 1e-12 * max(1.0, float(np.max(np.abs(self.platform)))):
            raise InvalidInputError(
                f"{self.name}: platform = {self.platform.tolist()} puts every platform joint at one point, so the "
                "orientation phi does not change any leg: give at least two distinct platform joints"
            )
        self.base.setflags(write=False)
        self.platform.setflags(write=False)
        super().__init__(Limits(np.asarray(lo, float), np.asarray(hi, float), self.input_names, positive=True))
        self._home = None if home is None else self._check_home(home)

    # --- kinematics ---------------------------------------------------------------------------

    def _turned(self, phi: float) -> tuple[np.ndarray, np.ndarray]:
        """``R(phi) p_i`` and ``dR/dphi p_i``, both (3, 2) (the last orientation's are kept)."""
        last = self.__dict__.get("_turned_last")
        if last is not None and last[0] == phi:
            return last[1], last[2]
        c, s = math.cos(phi), math.sin(phi)
        px, py = self.platform[:, 0], self.platform[:, 1]
        rp = np.column_stack([c * px - s * py, s * px + c * py])
        drp = np.column_stack([-s * px - c * py, c * px - s * py])
        rp.setflags(write=False)
        drp.setflags(write=False)
        self._turned_last = (phi, rp, drp)
        return rp, drp

    def legs(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Leg vectors ``P + R(phi) p_i - b_i``, shape (3, 2)."""
        rp, _ = self._turned(float(w[0]))
        return np.asarray(u, float)[None, :] + rp - self.base

    def inputs(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Leg lengths ``l1, l2, l3``."""
        return np.linalg.norm(self.legs(u, w), axis=1)

    def _legs_many(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Leg vectors ``(dx, dy)`` and ``dR/dphi p_i`` ``(ex, ey)`` of many configurations, each ``(n, 3)``."""
        u, w = np.asarray(u, float), np.asarray(w, float)
        c, s = np.cos(w[:, :1]), np.sin(w[:, :1])
        px, py = self.platform[:, 0], self.platform[:, 1]
        dx = u[:, :1] + c * px - s * py - self.base[:, 0]
        dy = u[:, 1:2] + s * px + c * py - self.base[:, 1]
        return dx, dy, -s * px - c * py, c * px - s * py

    def inputs_many(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Leg lengths of many configurations (rows of ``u`` and ``w``), shape ``(n, 3)``."""
        dx, dy, _, _ = self._legs_many(u, w)
        return np.sqrt(dx * dx + dy * dy)

    def inputs_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(dv/du, dv/dphi)``, shapes (3, 2) and (3, 1): ``dl_i/du = d_i / l_i``, ``dl_i/dphi = d_i . R'p_i / l_i``."""
        _, dv_du, dv_dw = self.inputs_with_jacobian(u, w)
        return dv_du, dv_dw

    def inputs_with_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(v, dv/du, dv/dphi)`` in one pass."""
        rp, drp = self._turned(float(w[0]))
        d = np.asarray(u, float)[None, :] + rp - self.base
        length = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
        inv = 1.0 / np.maximum(length, 1e-300)  # a leg of zero length (over its base joint) has no direction: 0
        dv_du = d * inv[:, None]
        dv_dw = (np.einsum("ij,ij->i", d, drp) * inv)[:, None]
        return length, dv_du, dv_dw

    def rows_with_jacobian(self, u: np.ndarray, w: np.ndarray, modes: bool) -> tuple[np.ndarray, np.ndarray]:
        """The legs and (with ``modes``) the mode functions with their Jacobian over ``(x, y, phi)``, in plain floats.

        The same values as the separate calls (:meth:`inputs_with_jacobian`,
        :meth:`mode_functions`): ``det J / prod |J_i|`` with its gradient from
        the legs' second derivatives, or the dyad's two side indicators.

        >>> m = PlanarParallel([[0, 0], [4, 0], [1, 3]], [[-1, 0], [1, 0], [0, 1]], [2] * 3, [5] * 3)
        >>> u, w = np.array([1.5, 1.0]), np.array([0.2])
        >>> g, dg = m.rows_with_jacobian(u, w, modes=True)
        >>> g0, dg0 = ParallelMechanism.rows_with_jacobian(m, u, w, modes=True)
        >>> bool(np.allclose(g, g0, atol=1e-13) and np.allclose(dg, dg0, atol=1e-12))
        True
        """
        if not self._own_rows_apply(PlanarParallel):  # a subclass changed what this pass evaluates
            return ParallelMechanism.rows_with_jacobian(self, u, w, modes)
        x, y, phi = float(u[0]), float(u[1]), float(w[0])
        c, s = math.cos(phi), math.sin(phi)
        vals: list[float] = []
        rows: list[float] = []
        legs = []
        for (bx, by), (px, py) in self._plain_legs():
            fx, fy = c * px - s * py, s * px + c * py  # R p; R' p = (-fy, fx)
            dx, dy = x + fx - bx, y + fy - by
            length = math.sqrt(dx * dx + dy * dy)
            vals.append(length)
            inv = 1.0 / max(length, 1e-300)  # a leg of zero length has no direction: a zero row
            nx, ny = dx * inv, dy * inv
            rows += (nx, ny, (fx * dy - fy * dx) * inv)
            legs.append((nx, ny, length, -fy, fx, fx, fy))
        if modes and self.mode_function_names():
            dyad = self._dyad()
            if dyad is None:
                self._det_rows(rows, legs, vals)
            else:
                self._dyad_rows(dyad, x, y, legs, vals, rows)
        flat = np.array(vals + rows)
        n = len(vals)
        return flat[:n], flat[n:].reshape(n, 3)

    def _plain_legs(self) -> tuple[tuple[tuple[float, float], tuple[float, float]], ...]:
        if "_plain" not in self.__dict__:
            self._plain = tuple(((float(b[0]), float(b[1])), (float(p[0]), float(p[1])))
                                for b, p in zip(self.base, self.platform))
        return self._plain

    @staticmethod
    def _det_rows(rows: list[float], legs: list, vals: list[float]) -> None:
        """Append ``det J / prod |J_i|`` and its gradient (as ``ParallelMechanism._hadamard_with_gradient``)."""
        (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = rows[0:3], rows[3:6], rows[6:9]
        norms2 = (a0 * a0 + a1 * a1 + a2 * a2, b0 * b0 + b1 * b1 + b2 * b2, c0 * c0 + c1 * c1 + c2 * c2)
        if min(norms2) == 0.0:
            vals.append(0.0)
            rows += (0.0, 0.0, 0.0)
            return
        prod = math.sqrt(norms2[0] * norms2[1] * norms2[2])
        cof = ((b1 * c2 - b2 * c1, b2 * c0 - b0 * c2, b0 * c1 - b1 * c0),  # adj(J)[:, 0]
               (a2 * c1 - a1 * c2, a0 * c2 - a2 * c0, a1 * c0 - a0 * c1),  # adj(J)[:, 1]
               (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))  # adj(J)[:, 2]
        det = a0 * cof[0][0] + a1 * cof[0][1] + a2 * cof[0][2]
        grad = [0.0, 0.0, 0.0]
        for i, (nx, ny, length, ex, ey, fx, fy) in enumerate(legs):
            g = rows[3 * i : 3 * i + 3]
            k = det / norms2[i]
            vec = (cof[i][0] - k * g[0], cof[i][1] - k * g[1], cof[i][2] - k * g[2])
            inv = 1.0 / max(length, 1e-300)
            # the leg's Hessian: (D^T D - grad grad^T) / l, D = [I | R'p], and -n . R p in (phi, phi)
            dd = ((1.0, 0.0, ex), (0.0, 1.0, ey), (ex, ey, ex * ex + ey * ey))
            for p_ in range(3):
                acc = 0.0
                for q in range(3):
                    acc += (dd[p_][q] - g[p_] * g[q]) * inv * vec[q]
                grad[p_] += acc
            grad[2] += -(nx * fx + ny * fy) * vec[2]
        vals.append(det / prod)
        rows += (grad[0] / prod, grad[1] / prod, grad[2] / prod)

    def _dyad_rows(self, dyad: tuple[tuple[int, int], int], x: float, y: float, legs: list, vals: list[float],
                   rows: list[float]) -> None:
        """Append the dyad's side indicators and their gradients (as :meth:`mode_functions`)."""
        (i, j), k = dyad
        plain = self._plain_legs()
        (bix, biy), _ = plain[i]
        (bjx, bjy), _ = plain[j]
        (bkx, bky), _ = plain[k]
        _, _, _, exi, eyi, fxi, fyi = legs[i]
        _, _, _, exk, eyk, fxk, fyk = legs[k]
        tix, tiy = x + fxi, y + fyi  # platform joints in the world frame
        tkx, tky = x + fxk, y + fyk
        e0, e1 = bjx - bix, bjy - biy
        vals.append(e0 * (tiy - biy) - e1 * (tix - bix))
        rows += (-e1, e0, e0 * eyi - e1 * exi)
        a0, a1 = tkx - tix, tky - tiy
        b0, b1 = bkx - tkx, bky - tky
        vals.append(a0 * b1 - a1 * b0)
        rows += (a1, -a0, (exk - exi) * b1 - a0 * eyk - (eyk - eyi) * b0 + a1 * exk)

    def inputs_hessians(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Each leg's second derivatives ``d^2 l_i / d(x, y, phi)^2``, shape (3, 3, 3).

        With the leg vector ``d_i``, its Jacobian ``D_i = [I | R'p_i]`` and
        ``n_i = d_i / l_i``: ``(D_i^T D_i - grad l_i grad l_i^T) / l_i`` plus
        ``n_i . R''p_i = -n_i . R p_i`` in the ``(phi, phi)`` entry.

        >>> m = PlanarParallel([[0, 0], [4, 0], [1, 3]], [[-1, 0], [1, 0], [0, 1]], [2] * 3, [5] * 3)
        >>> u, w, eps = np.array([1.5, 1.0]), np.array([0.2]), 1e-6
        >>> fd = (m.inputs_jacobian(u, w + eps)[0] - m.inputs_jacobian(u, w - eps)[0]) / (2 * eps)
        >>> bool(np.allclose(m.inputs_hessians(u, w)[:, 2, :2], fd, atol=1e-8))
        True
        """
        rp, drp = self._turned(float(w[0]))
        d = np.asarray(u, float)[None, :] + rp - self.base
        length = np.maximum(np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2), 1e-300)
        unit = d / length[:, None]
        jac = np.concatenate([np.broadcast_to(np.eye(2), (3, 2, 2)), drp[:, :, None]], axis=2)  # (3, 2, 3)
        grad = np.einsum("ic,icq->iq", unit, jac)
        out = (np.einsum("icp,icq->ipq", jac, jac) - np.einsum("ip,iq->ipq", grad, grad)) / length[:, None, None]
        out[:, 2, 2] -= np.einsum("ic,ic->i", unit, rp)
        return out

    def inputs_hessian(self, u: np.ndarray, w: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """``sum_i weights_i d^2 l_i / d(x, y, phi)^2`` (3, 3), in plain floats (as :meth:`inputs_hessians`).

        >>> m = PlanarParallel([[0, 0], [4, 0], [1, 3]], [[-1, 0], [1, 0], [0, 1]], [2] * 3, [5] * 3)
        >>> u, w, wt = np.array([1.5, 1.0]), np.array([0.2]), np.array([0.3, -1.0, 2.0])
        >>> bool(np.allclose(m.inputs_hessian(u, w, wt), np.tensordot(wt, m.inputs_hessians(u, w), axes=1)))
        True
        """
        x, y, phi = float(u[0]), float(u[1]), float(w[0])
        c, s = math.cos(phi), math.sin(phi)
        out = [[0.0] * 3 for _ in range(3)]
        for wt, ((bx, by), (px, py)) in zip(np.asarray(weights, float).tolist(), self._plain_legs()):
            if wt == 0.0:
                continue
            fx, fy = c * px - s * py, s * px + c * py  # R p; R' p = (-fy, fx)
            ex, ey = -fy, fx
            dx, dy = x + fx - bx, y + fy - by
            length = max(math.sqrt(dx * dx + dy * dy), 1e-300)
            nx, ny = dx / length, dy / length
            g = (nx, ny, nx * ex + ny * ey)
            dd = ((1.0, 0.0, ex), (0.0, 1.0, ey), (ex, ey, ex * ex + ey * ey))
            scale = wt / length
            for p_ in range(3):
                row = out[p_]
                for q in range(3):
                    row[q] += scale * (dd[p_][q] - g[p_] * g[q])
            out[2][2] -= wt * (nx * fx + ny * fy)
        return np.array(out)

    # --- assembly modes ------------------------------------------------------------------------

    @property
    def modes_at_fixed_pose(self) -> bool:
        """Whether a fixed orientation keeps the home mode (``fixed_orientation_modes="home"``, the thesis's A[0]).

        By default a fixed orientation maps every mode: a pose is then fixed by its position and the workspace
        is the intersection of the legs' annuli; the dyad's sides restrict the free-orientation map.
        """
        return self.fixed_orientation_modes == "home"

    def _dyad(self) -> tuple[tuple[int, int], int] | None:
        """``((i, j), k)``: legs ``i``, ``j`` share a platform joint, ``k`` is the third leg; None without a dyad."""
        if "_dyad_found" not in self.__dict__:
            self._dyad_found = self._find_dyad()
        return self._dyad_found

    def _find_dyad(self) -> tuple[tuple[int, int], int] | None:
        for i, j, k in ((0, 1, 2), (0, 2, 1), (1, 2, 0)):
            if float(np.linalg.norm(self.platform[i] - self.platform[j])) <= 1e-12 * max(
                    1.0, float(np.max(np.abs(self.platform)))):
                return (i, j), k
        return None

    def mode_function_names(self) -> tuple[str, ...]:
        """``("side{i}{j}", "side{k}")`` for a dyad (legs ``i``, ``j`` share a platform joint), else ``("det J",)``."""
        dyad = self._dyad()
        if dyad is None:
            return super().mode_function_names()
        (i, j), k = dyad
        return (f"side{i + 1}{j + 1}", f"side{k + 1}")

    def mode_functions(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The dyad's two side indicators with their analytic Jacobians (module docstring), else ``det J``.

        >>> m = PlanarParallel([[-1, 0], [1, 0], [2, 0]], [[-1, 0], [-1, 0], [1, 0]], [1.5] * 3, [2.0] * 3)
        >>> vals, du, dw = m.mode_functions(np.array([1.0, 1.2]), np.array([0.0]))
        >>> vals.round(6).tolist(), du.round(6).tolist(), dw.round(6).tolist()
        ([2.4, -2.4], [[0.0, 2.0], [0.0, -2.0]], [[-2.0], [-2.0]])
        """
        dyad = self._dyad()
        if dyad is None:
            return super().mode_functions(u, w)
        (i, j), k = dyad
        rp, drp = self._turned(float(w[0]))
        tops = np.asarray(u, float)[None, :] + rp  # platform joints in the world frame
        # d T / d(x, y, phi) for each joint: columns (1, 0), (0, 1), R' p
        def jac(n: int) -> np.ndarray:
            return np.array([[1.0, 0.0, drp[n, 0]], [0.0, 1.0, drp[n, 1]]])

        e = self.base[j] - self.base[i]
        t = tops[i] - self.base[i]
        side_dyad = float(e[0] * t[1] - e[1] * t[0])
        grad_dyad = e[0] * jac(i)[1] - e[1] * jac(i)[0]
        a = tops[k] - tops[i]
        b = self.base[k] - tops[k]
        da = jac(k) - jac(i)
        db = -jac(k)
        side_leg = float(a[0] * b[1] - a[1] * b[0])
        grad_leg = da[0] * b[1] + a[0] * db[1] - da[1] * b[0] - a[1] * db[0]
        grads = np.vstack([grad_dyad, grad_leg])
        return np.array([side_dyad, side_leg]), grads[:, :2], grads[:, 2:]

    def mode_values(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        if self._dyad() is None:  # det J alone, without its finite-difference gradient
            return np.array([self._hadamard(np.asarray(u, float), np.asarray(w, float))])
        return self.mode_functions(u, w)[0]

    def mode_values_many(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """The mode functions of many configurations, shape ``(n, nm)`` (as :meth:`mode_values`)."""
        u = np.asarray(u, float)
        dyad = self._dyad()
        if dyad is None:
            dx, dy, ex, ey = self._legs_many(u, w)
            length = np.sqrt(dx * dx + dy * dy)
            with np.errstate(divide="ignore", invalid="ignore"):
                jac = np.stack([dx / length, dy / length, (dx * ex + dy * ey) / length], axis=2)
                norms = np.prod(np.linalg.norm(jac, axis=2), axis=1)
                val = np.where(norms > 0.0, np.linalg.det(jac) / norms, 0.0)
            return np.where(np.isfinite(val), val, 0.0)[:, None]
        (i, j), k = dyad
        c, s = np.cos(np.asarray(w, float)[:, 0]), np.sin(np.asarray(w, float)[:, 0])
        px, py = self.platform[:, 0], self.platform[:, 1]
        tx = u[:, :1] + c[:, None] * px - s[:, None] * py  # platform joints in the world frame, (n, 3)
        ty = u[:, 1:2] + s[:, None] * px + c[:, None] * py
        e = self.base[j] - self.base[i]
        side_dyad = e[0] * (ty[:, i] - self.base[i, 1]) - e[1] * (tx[:, i] - self.base[i, 0])
        ax, ay = tx[:, k] - tx[:, i], ty[:, k] - ty[:, i]
        bx, by = self.base[k, 0] - tx[:, k], self.base[k, 1] - ty[:, k]
        return np.column_stack([side_dyad, ax * by - ay * bx])

    # --- home ---------------------------------------------------------------------------------

    def _within(self, u: np.ndarray, w: np.ndarray) -> bool:
        v = self.inputs(u, w)
        lim = self.input_limits
        tol = 1e-9 * max(1.0, float(np.max(lim.hi)))
        return bool(np.all(v >= lim.lo - tol) and np.all(v <= lim.hi + tol))

    def _check_home(self, home: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        h = np.asarray(home, dtype=float)
        if h.shape != (3,) or not np.all(np.isfinite(h)):
            raise InvalidInputError(f"{self.name}: home = {list(np.atleast_1d(h))} must be (x, y, phi) with phi in radians")
        u, w = h[:2].copy(), h[2:].copy()
        if not self._within(u, w):
            raise InvalidInputError(
                f"{self.name}: home = {h.tolist()} gives legs {self.inputs(u, w).round(6).tolist()} outside the limits "
                f"{self.input_limits.lo.tolist()} - {self.input_limits.hi.tolist()}; give a pose within the strokes"
            )
        return u, w

    def home(self) -> tuple[np.ndarray, np.ndarray]:
        """A pose ``(u, w)`` within the limits: the given ``home``, else every leg at mid-stroke.

        The mid-stroke pose is solved by Gauss-Newton from starts around the
        base's centroid at ``phi = 0`` (then at 90, -90 and 180 degrees); of
        the roots found, the one nearest a level platform (then the highest)
        is kept.  If none converges, a start whose legs lie within the limits
        is returned.
        """
        if self._home is not None:
            return self._home[0].copy(), self._home[1].copy()
        mid = self.input_limits.mid
        centre = self.base.mean(axis=0) - self.platform.mean(axis=0)
        reach = float(np.mean(mid))

        def residual(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            v, dv_du, dv_dw = self.inputs_with_jacobian(x[:2], x[2:])
            return v - mid, np.hstack([dv_du, dv_dw])

        starts = [np.array([centre[0] + r * reach * math.cos(t), centre[1] + r * reach * math.sin(t), phi])
                  for phi in (0.0, math.pi / 2, -math.pi / 2, math.pi)
                  for r in (0.5, 0.0, 1.0)
                  for t in np.radians([90.0, 60.0, 120.0, 0.0, 180.0, 270.0])]
        for group in range(4):  # the starts at one phi: keep the root nearest a level platform
            roots = [x for x in (solve_pose(residual, [s]) for s in starts[18 * group: 18 * group + 18])
                     if x is not None]
            if roots:
                x = min(roots, key=lambda x: (round(abs(math.remainder(x[2], 2 * math.pi)), 9), -x[1]))
                x[2] = math.remainder(x[2], 2 * math.pi)
                return x[:2].copy(), x[2:].copy()
        for s in starts:
            if self._within(s[:2], s[2:]):
                return s[:2].copy(), s[2:].copy()
        raise InvalidInputError(
            f"{self.name}: found no pose with every leg within the strokes {self.input_limits.lo.tolist()} - "
            f"{self.input_limits.hi.tolist()}; check the limits or give home = (x, y, phi)"
        )

    def joints(self, u: np.ndarray, w: np.ndarray) -> dict[str, np.ndarray]:
        """Base joints B1..B3 and platform joints P1..P3 in the world frame (for drawing)."""
        rp, _ = self._turned(float(w[0]))
        tops = np.asarray(u, float)[None, :] + rp
        out = {f"B{i + 1}": self.base[i].copy() for i in range(3)}
        out.update({f"P{i + 1}": tops[i] for i in range(3)})
        return out

    def describe(self) -> dict[str, object]:
        """Plain-data description, with the joint tables."""
        out = super().describe()
        out["family"] = "planar-parallel"
        out["base"] = self.base.tolist()
        out["platform"] = self.platform.tolist()
        return out
