"""Tasks: reduce a mechanism to the standard form (docs/method.md, §1).

* :class:`Accessible` -- every coordinate free but the limits: the accessible
  (reachable) workspace of section 2.2.
* :class:`FixedIntermediate` -- some intermediate coordinates fixed (a fixed
  orientation, "modified Problem (i)" of section 2.6.4.2).
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.base.mechanism import Case, Mechanism, ParallelMechanism, SerialMechanism
from tracer.core.curves import index_selector
from tracer.core.standard_form import Evaluation, StandardForm
from tracer.base.units import format_intermediate

__all__ = ["Accessible", "FixedIntermediate", "MODE_CHOICES"]

#: Which assembly modes a task maps: the home configuration's, or the union of all.
MODE_CHOICES = ("home", "all")

_NO_H = np.zeros(0)
_NO_H.setflags(write=False)


class _MechanismTask(StandardForm):
    """Shared plumbing: which intermediates are free, which are bounded."""

    def __init__(self, mechanism: Mechanism, fixed: dict[int, float], mode: str = "home",
                 mode_signs: Sequence[float] | None = None) -> None:
        if mode not in MODE_CHOICES:
            raise InvalidInputError(f"mode = {mode!r}; choose one of {', '.join(MODE_CHOICES)}")
        self.mechanism = mechanism
        self.mode_selection = mode
        nw = mechanism.n_intermediates
        for j, val in fixed.items():
            if not 0 <= j < nw:
                raise InvalidInputError(f"intermediate index {j} out of range for {mechanism.name}")
            if not math.isfinite(val):
                raise InvalidInputError(
                    f"fixed value of {mechanism.intermediate_names[j]} is {val!r}; give a finite number"
                )
        self.fixed = dict(fixed)
        self.free_w = tuple(j for j in range(nw) if j not in fixed)
        wl = mechanism.intermediate_limits
        self.bounded_w = tuple(
            j for j in self.free_w if math.isfinite(wl.lo[j]) or math.isfinite(wl.hi[j])
        )
        nv = mechanism.n_inputs
        self.nz_main = mechanism.n_outputs if mechanism.case is Case.PARALLEL else nv
        self.N = self.nz_main + len(self.free_w)
        self.k = mechanism.n_outputs
        extra_names = tuple(getattr(mechanism, "constraint_names", ()))
        self.n_extra = len(extra_names) if isinstance(mechanism, ParallelMechanism) else 0
        self.p = nv + len(self.bounded_w) + self.n_extra
        self.m = 0
        il = mechanism.input_limits
        c_lo, c_hi = mechanism.constraint_limits() if self.n_extra else (np.zeros(0), np.zeros(0))
        self.lo = np.concatenate([il.lo, wl.lo[list(self.bounded_w)], c_lo])
        self.hi = np.concatenate([il.hi, wl.hi[list(self.bounded_w)], c_hi])
        # a joint that turns fully has no limit: its bounds at lo and lo + 2 pi are one configuration
        input_periods = np.asarray(mechanism.input_periods(), float).reshape(nv)
        #: Inputs whose limit is dropped (they turn fully), by name.
        self.periodic_inputs = tuple(n for n, per in zip(mechanism.input_names, input_periods) if per > 0.0)
        if self.periodic_inputs:
            self.lo[:nv] = np.where(input_periods > 0.0, -np.inf, self.lo[:nv])
            self.hi[:nv] = np.where(input_periods > 0.0, np.inf, self.hi[:nv])
            if mechanism.case is Case.SERIAL:  # the inputs are the first variables
                self.periods = np.concatenate([input_periods, np.zeros(len(self.free_w))])
        # assembly-mode functions, bounded by 0 on the home side (home mode only)
        mode_names = tuple(mechanism.mode_function_names()) if mode == "home" else ()
        self.mode_names = mode_names
        self.mode_indices = tuple(range(self.p, self.p + len(mode_names)))
        if mode_signs is not None:
            signs = np.asarray(mode_signs, float).ravel()
            if mode != "home" or signs.size != len(mode_names) or not np.all(np.abs(signs) == 1.0):
                raise InvalidInputError(
                    f"mode_signs = {list(np.atleast_1d(mode_signs))}: give one sign (+1 or -1) per mode function "
                    f"{list(mode_names) or list(mechanism.mode_function_names())} with mode='home'")
        if mode_names and mode_signs is not None:
            # a given mode (a sign per mode function) instead of the home configuration's
            m_h = np.asarray(mode_signs, float).ravel()
            self.mode_signs = m_h.copy()
            self.lo = np.concatenate([self.lo, np.where(m_h > 0, 0.0, -np.inf)])
            self.hi = np.concatenate([self.hi, np.where(m_h > 0, np.inf, 0.0)])
            self.p += len(mode_names)
        elif mode_names:
            u_h, w_h = mechanism.home()
            m_h = mechanism.mode_functions(np.asarray(u_h, float), np.asarray(w_h, float))[0]
            if not np.all(np.isfinite(m_h)) or np.any(m_h == 0.0):
                raise InvalidInputError(
                    f"{mechanism.name}: the home configuration is singular (mode functions "
                    f"{dict(zip(mode_names, np.round(m_h, 12).tolist()))}); give a home off the singularities "
                    "or map with mode='all'")
            self.mode_signs = np.sign(m_h)
            self.lo = np.concatenate([self.lo, np.where(m_h > 0, 0.0, -np.inf)])
            self.hi = np.concatenate([self.hi, np.where(m_h > 0, np.inf, 0.0)])
            self.p += len(mode_names)
        else:
            self.mode_signs = np.zeros(0)
        names_main = mechanism.output_names if mechanism.case is Case.PARALLEL else mechanism.input_names
        self.z_names = tuple(names_main) + tuple(mechanism.intermediate_names[j] for j in self.free_w)
        self.g_names = tuple(mechanism.input_names) + tuple(
            mechanism.intermediate_names[j] for j in self.bounded_w
        ) + (extra_names if self.n_extra else ()) + mode_names
        self.label_indices = tuple(range(nv))
        self._dr_parallel = np.zeros((self.k, self.N))
        if mechanism.case is Case.PARALLEL:
            self._dr_parallel[:, : self.nz_main] = np.eye(self.k)
        self._dr_parallel.setflags(write=False)
        self._free_list = list(self.free_w)
        #: the free intermediates as a slice where they are contiguous (no fancy-index copies)
        self._free_ix = index_selector(self._free_list)
        self._parallel = isinstance(mechanism, ParallelMechanism)
        #: every intermediate free: dv/dw needs no column selection
        self._all_free = self._free_list == list(range(nw))
        #: (row in g, column in z) of each bounded intermediate
        self._bounded_cells = [(nv + row, self.nz_main + self._free_list.index(j)) for row, j in enumerate(self.bounded_w)]
        self._eye_v = np.eye(nv)
        self._eye_v.setflags(write=False)
        #: the task's variables among the mechanism's (main coordinates, then every intermediate)
        self._hessian_cols = list(range(self.nz_main)) + [self.nz_main + j for j in self.free_w]
        self._no_dh = np.zeros((0, self.N))
        self._no_dh.setflags(write=False)
        self._w_fixed = np.zeros(nw)
        for j, val in fixed.items():
            self._w_fixed[j] = val
        #: the parallel evaluation's fast path: one :meth:`rows_with_jacobian` call gives g and dg
        self._packed = self._parallel and self._all_free and not self.bounded_w
        self._with_modes = bool(self.mode_indices)

    def _w(self, z: np.ndarray) -> np.ndarray:
        if not self.fixed:
            return z[self.nz_main :].copy()
        w = self._w_fixed.copy()
        if self.free_w:
            w[self._free_ix] = z[self.nz_main :]
        return w

    def _w_many(self, zs: np.ndarray) -> np.ndarray:
        """Every intermediate of the rows of ``zs`` (the fixed ones filled in): ``(n, nw)``, a view when none is fixed."""
        if not self.fixed:
            return zs[:, self.nz_main :]
        w = np.tile(self._w_fixed, (zs.shape[0], 1))
        w[:, self._free_list] = zs[:, self.nz_main :]
        return w

    def evaluate(self, z: np.ndarray) -> Evaluation:
        mech = self.mechanism
        w = self._w(z)
        nzm = self.nz_main
        zm = z[:nzm]
        nv = mech.n_inputs
        plain = not self.bounded_w and not self.n_extra and not self.mode_indices
        if self._parallel and self._packed:
            # every intermediate free, none bounded: g = (inputs, constraints, modes) in one call
            g, dg = mech.rows_with_jacobian(zm, w, self._with_modes)
            return Evaluation(z, zm.copy(), self._dr_parallel, g, dg, _NO_H, self._no_dh)
        if self._parallel:
            r = zm.copy()
            dr = self._dr_parallel
            v, dv_du, dv_dw = mech.inputs_with_jacobian(zm, w)
            if plain and self._all_free:  # the common case: g = v, dg = [dv/du dv/dw]
                dg = np.concatenate([dv_du, dv_dw], axis=1) if dv_dw.size else np.array(dv_du, float)
                return Evaluation(z, r, dr, np.asarray(v, float), dg, _NO_H, self._no_dh)
            if plain and not self.free_w:  # every intermediate fixed (a fixed orientation): g = v, dg = dv/du
                return Evaluation(z, r, dr, np.array(v, float), np.array(dv_du, float), _NO_H, self._no_dh)
            g = np.empty(self.p)
            dg = np.empty((self.p, self.N)) if not self.bounded_w else np.zeros((self.p, self.N))
            g[:nv] = v
            dg[:nv, :nzm] = dv_du
            if self.free_w:
                dg[:nv, nzm:] = dv_dw if self._all_free else dv_dw[:, self._free_ix]
        else:
            assert isinstance(mech, SerialMechanism)
            r, du_dv, du_dw = mech.outputs_with_jacobian(zm, w)
            if self._all_free:
                dr = np.concatenate([du_dv, du_dw], axis=1) if du_dw.size else np.array(du_dv, float)
            else:
                dr = np.empty((self.k, self.N))
                dr[:, :nzm] = du_dv
                dr[:, nzm:] = du_dw[:, self._free_ix]
            if plain and self._all_free:
                return Evaluation(z, np.asarray(r, float), dr, zm.copy(), self._eye_v, _NO_H, self._no_dh)
            g = np.empty(self.p)
            dg = np.zeros((self.p, self.N))
            g[:nv] = zm
            dg[:nv, :nv] = self._eye_v
        for (row, col), j in zip(self._bounded_cells, self.bounded_w):
            g[row] = w[j]
            dg[row, col] = 1.0
        if self.n_extra:
            c, dc_du, dc_dw = mech.constraints(zm, w)
            start = nv + len(self.bounded_w)
            g[start : start + self.n_extra] = c
            dg[start : start + self.n_extra, : self.nz_main] = dc_du
            dg[start : start + self.n_extra, self.nz_main :] = dc_dw if self._all_free else dc_dw[:, self._free_ix]
        if self.mode_indices:
            mv, dm_du, dm_dw = mech.mode_functions(zm, w)
            i0 = self.mode_indices[0]
            g[i0:] = mv
            dg[i0:, : self.nz_main] = dm_du
            dg[i0:, self.nz_main :] = dm_dw if self._all_free else dm_dw[:, self._free_ix]
        return Evaluation(z, r, dr, g, dg, _NO_H, self._no_dh)

    def weighted_hessian(self, z: np.ndarray, r_weights: np.ndarray, g_weights: np.ndarray,
                         h_weights: np.ndarray) -> np.ndarray | None:
        """The mechanism's second derivatives (when it offers them) in the task's variables."""
        mech = self.mechanism
        if not mech.has_second_derivatives():
            return None
        w = self._w(z)
        zm = z[: self.nz_main]
        nv = mech.n_inputs
        cols = self._hessian_cols
        if isinstance(mech, ParallelMechanism):
            full = mech.inputs_hessian(zm, w, g_weights[:nv])
            if full is not None and self.n_extra:
                start = nv + len(self.bounded_w)
                extra = mech.constraints_hessian(zm, w, g_weights[start:start + self.n_extra])
                full = None if extra is None else full + extra
        else:
            full = mech.outputs_hessian(zm, w, r_weights)
        if full is None:
            return None
        full = np.asarray(full, float)
        if self.mode_indices and isinstance(mech, ParallelMechanism):
            full = full + self._mode_hessian(zm, w, np.asarray(g_weights, float)[self.mode_indices[0]:])
        return full if self._all_free else full[np.ix_(cols, cols)]

    def _mode_hessian(self, u: np.ndarray, w: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """``sum_i weights_i d^2 m_i / d(u, w)^2`` of the mode functions, by central differences of their Jacobians."""
        mech = self.mechanism
        x = np.concatenate([np.asarray(u, float), np.asarray(w, float)])
        nu = len(u)
        out = np.zeros((x.size, x.size))
        if not np.any(weights):
            return out
        for j in range(x.size):
            h = 1e-6 * (1.0 + abs(x[j]))
            rows = []
            for sign in (1.0, -1.0):
                xs = x.copy()
                xs[j] += sign * h
                _, dm_du, dm_dw = mech.mode_functions(xs[:nu], xs[nu:])
                rows.append(weights @ np.hstack([dm_du, dm_dw]))
            out[:, j] = (rows[0] - rows[1]) / (2.0 * h)
        return 0.5 * (out + out.T)

    def values(self, z: np.ndarray, modes: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """``(r, g)`` without Jacobians (cheap; used to test sampled configurations).

        With ``modes=False`` the mode functions' entries of ``g`` are left 0.
        """
        mech = self.mechanism
        w = self._w(z)
        zm = z[: self.nz_main]
        nv = mech.n_inputs
        g = np.zeros(self.p)
        if isinstance(mech, ParallelMechanism):
            r = zm
            g[:nv] = mech.inputs(zm, w)
        else:
            r = mech.outputs(zm, w)
            g[:nv] = zm
        for row, j in enumerate(self.bounded_w):
            g[nv + row] = w[j]
        if self.n_extra:
            start = nv + len(self.bounded_w)
            g[start : start + self.n_extra] = mech.constraints(zm, w)[0]
        if self.mode_indices and modes:
            g[self.mode_indices[0] :] = mech.mode_values(zm, w)
        return r, g

    def values_many(self, zs: np.ndarray, modes: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`values` of many configurations (rows of ``zs``): ``(R, G)``, shapes ``(n, k)`` and ``(n, p)``.

        Uses the mechanism's array methods (``inputs_many``, ``outputs_many``,
        ``constraints_many``, ``mode_values_many``), loops where it has none.

        >>> from tracer.mechanisms import PlanarStewart
        >>> t = Accessible(PlanarStewart())
        >>> zs = np.array([[1.0, 1.2, 0.0], [0.5, 1.0, 0.2]])
        >>> r, g = t.values_many(zs)
        >>> bool(np.allclose(g[1], t.values(zs[1])[1]))
        True
        """
        mech = self.mechanism
        zs = np.atleast_2d(np.asarray(zs, float))
        n = zs.shape[0]
        w = self._w_many(zs)
        zm = zs[:, : self.nz_main]
        nv = mech.n_inputs
        g = np.zeros((n, self.p))
        if isinstance(mech, ParallelMechanism):
            r = zm.copy()
            g[:, :nv] = mech.inputs_many(zm, w)
        else:
            r = mech.outputs_many(zm, w)
            g[:, :nv] = zm
        for row, j in enumerate(self.bounded_w):
            g[:, nv + row] = w[:, j]
        if self.n_extra:
            start = nv + len(self.bounded_w)
            g[:, start : start + self.n_extra] = mech.constraints_many(zm, w)
        if self.mode_indices and modes:
            g[:, self.mode_indices[0] :] = mech.mode_values_many(zm, w)
        return r, g

    def coordinates(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        mech = self.mechanism
        w = self._w(z)
        zm = z[: self.nz_main]
        if isinstance(mech, ParallelMechanism):
            return zm.copy(), mech.inputs(zm, w), w
        assert isinstance(mech, SerialMechanism)
        return mech.outputs(zm, w), zm.copy(), w

    def coordinates_many(self, zs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`coordinates` of many configurations (rows of ``zs``) with the mechanism's array methods.

        >>> from tracer.mechanisms import PlanarStewart
        >>> t = Accessible(PlanarStewart())
        >>> zs = np.array([[1.0, 1.2, 0.0], [0.5, 1.0, 0.2]])
        >>> u, v, w = t.coordinates_many(zs)
        >>> bool(np.allclose(v[1], t.coordinates(zs[1])[1])), u.shape, w.shape
        (True, (2, 2), (2, 1))
        """
        mech = self.mechanism
        zs = np.atleast_2d(np.asarray(zs, float))
        n = zs.shape[0]
        w = self._w_many(zs)
        w = w.copy() if not self.fixed else w  # the map keeps its own arrays, not views of the traced z
        zm = zs[:, : self.nz_main].copy()
        if isinstance(mech, ParallelMechanism):
            return zm, np.asarray(mech.inputs_many(zm, w), float).reshape(n, mech.n_inputs), w
        return np.asarray(mech.outputs_many(zm, w), float).reshape(n, mech.n_outputs), zm, w

    def initial_guess(self) -> np.ndarray:
        main, w = self.mechanism.home()
        return np.concatenate([np.asarray(main, float), np.asarray(w, float)[list(self.free_w)]])

    def mode(self, z: np.ndarray) -> str:
        u, v, w = self.coordinates(z)
        return self.mechanism.mode(u, v, w)

    @property
    def n_limited(self) -> int:
        """Number of bounded functions before the mode functions."""
        return self.p - len(self.mode_indices)


class Accessible(_MechanismTask):
    """The accessible output set A of section 2.2: only the limits constrain.

    ``mode="home"`` (default) keeps the home configuration's assembly mode: the
    mechanism's mode functions are bounded by 0 on the home side, so the map
    ends at singularity curves; ``mode="all"`` maps the union over all modes.

    Examples
    --------
    >>> from tracer.mechanisms import PlanarStewart
    >>> t = Accessible(PlanarStewart())
    >>> (t.N, t.k, t.p, t.m), t.z_names
    ((3, 2, 5, 0), ('x', 'y', 'phi'))
    """

    workspace = "accessible"

    def __init__(self, mechanism: Mechanism, mode: str = "home", mode_signs: Sequence[float] | None = None) -> None:
        super().__init__(mechanism, {}, mode, mode_signs)

    def in_mode(self, signs: Sequence[float]) -> "Accessible":
        """The same task in one assembly mode: each mode function bounded by 0 on the side of ``signs``."""
        return Accessible(self.mechanism, "home", signs)

    def describe(self) -> dict[str, Any]:
        out: dict[str, Any] = {"workspace": self.workspace, "mode": self.mode_selection}
        if self.periodic_inputs:
            out["periodic_inputs"] = list(self.periodic_inputs)
        return out


class FixedIntermediate(_MechanismTask):
    """Intermediate coordinates held fixed: the fixed-orientation workspace A[phi_fix].

    Parameters
    ----------
    mechanism : Mechanism
    values : sequence of float
        One value per fixed intermediate, in radians for angles.
    indices : sequence of int, optional
        Which intermediates are fixed; all of them by default.
    mode : {"home", "all"}, optional
        Assembly modes (see :class:`Accessible`); by default ``"all"`` when every
        intermediate is fixed (the pose is then fixed by the outputs) and the
        mechanism has only the default mode function, else ``"home"``.
    """

    workspace = "fixed-orientation"

    def __init__(self, mechanism: Mechanism, values: Sequence[float], indices: Sequence[int] | None = None,
                 mode: str | None = None, mode_signs: Sequence[float] | None = None) -> None:
        values = [float(x) for x in np.atleast_1d(np.asarray(values, float))]
        if indices is None:
            indices = list(range(mechanism.n_intermediates))
        if len(indices) != len(values):
            raise InvalidInputError(
                f"{mechanism.name}: {len(values)} fixed values given for intermediates "
                f"{[mechanism.intermediate_names[j] for j in indices]}"
            )
        if mode is None:
            # with every intermediate fixed a pose is fixed by its outputs: the default mode function (the
            # Jacobian's determinant) only tells the forward kinematics' branches apart, so all modes are
            # mapped; a mechanism that declares its own modes (the planar Stewart's joint A above the base)
            # keeps its home mode
            own = type(mechanism).mode_functions is not ParallelMechanism.mode_functions
            own = own and getattr(mechanism, "modes_at_fixed_pose", True)
            mode = "all" if len(set(indices)) == mechanism.n_intermediates and not own else "home"
        super().__init__(mechanism, dict(zip(indices, values)), mode, mode_signs)
        self.label_suffix = " " + self._suffix()

    def in_mode(self, signs: Sequence[float]) -> "FixedIntermediate":
        """The same task in one assembly mode: each mode function bounded by 0 on the side of ``signs``."""
        items = sorted(self.fixed.items())
        return FixedIntermediate(self.mechanism, [v for _, v in items], [j for j, _ in items], "home", signs)

    def _suffix(self) -> str:
        mech = self.mechanism
        parts = []
        for j, val in sorted(self.fixed.items()):
            parts.append(format_intermediate(val, mech.intermediate_names[j] in mech.angle_names))
        if len(parts) == 1 and mech.n_intermediates == 1:
            return f"{mech.intermediate_names[next(iter(self.fixed))]} = {parts[0]}"
        return "[" + ", ".join(parts) + "]"

    def describe(self) -> dict[str, Any]:
        mech = self.mechanism
        return {
            "workspace": self.workspace,
            "fixed": {mech.intermediate_names[j]: val for j, val in sorted(self.fixed.items())},
            "mode": self.mode_selection,
        } | ({"periodic_inputs": list(self.periodic_inputs)} if self.periodic_inputs else {})
