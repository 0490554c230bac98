"""Planar sections of a task: horizontal slices and vertical planes (docs/method.md, §1).

A section keeps the task's variables and limits, adds the plane as an
equality on the outputs and keeps two in-plane coordinates as the new
outputs, so a 3-D workspace question becomes the planar standard form the
tracer maps.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.core.standard_form import Evaluation, StandardForm

__all__ = ["PlaneSection", "horizontal_slice", "vertical_plane"]


class PlaneSection(StandardForm):
    """The section ``n . R(z) = c`` of a task with 3 outputs, in in-plane coordinates ``E^T R``.

    Parameters
    ----------
    base : StandardForm
        A task with ``k = 3`` outputs.
    normal : array_like
        Unit normal of the plane in output space.
    offset : float
        The plane is ``normal . r = offset``.
    basis : array_like, shape (3, 2)
        Orthonormal in-plane axes; the section's outputs are ``basis.T @ r``.
    output_names : tuple of str
    suffix : str
        Label suffix of the section, e.g. ``" [theta_i = 30°]"``.
    """

    def __init__(self, base: StandardForm, normal, offset: float, basis, output_names: tuple[str, str], suffix: str,
                 describe: dict[str, Any]) -> None:
        if base.k != 3:
            raise InvalidInputError(f"a plane section needs a task with 3 outputs, not {base.k}")
        self.base = base
        self.mechanism = getattr(base, "mechanism", None)
        self.normal = np.asarray(normal, float)
        self.offset = float(offset)
        self.basis = np.asarray(basis, float)
        self.N, self.k, self.p, self.m = base.N, 2, base.p, base.m + 1
        self.lo, self.hi = base.lo, base.hi
        self.z_names, self.g_names, self.label_indices = base.z_names, base.g_names, base.label_indices
        self.periods = getattr(base, "periods", None)
        self.workspace = base.workspace
        self.label_suffix = base.label_suffix + suffix
        self.output_names = output_names
        self._describe = describe
        self._basis_t = np.ascontiguousarray(self.basis.T)
        # a plane normal to an output axis, with in-plane axes along the others (a horizontal slice):
        # the outputs and the plane equation are rows of R (the products below are exact there)
        axes = np.eye(3)
        self._axis: tuple[list[int], int] | None = None
        kept = [int(np.argmax(np.abs(col))) for col in self.basis.T]
        normal_axis = int(np.argmax(np.abs(self.normal)))
        if (all(np.array_equal(col, axes[i]) for col, i in zip(self.basis.T, kept))
                and np.array_equal(self.normal, axes[normal_axis]) and kept == sorted(kept)
                and normal_axis not in kept):
            self._axis = (kept, normal_axis)

    def evaluate(self, z: np.ndarray) -> Evaluation:
        ev = self.base.evaluate(z)
        if self._axis is not None:
            (i, j), n = self._axis
            r = ev.r[i : j + 1 : j - i] if j > i else ev.r[[i, j]]
            dr = ev.dr[i : j + 1 : j - i] if j > i else ev.dr[[i, j]]
            plane, d_plane = float(ev.r[n]) - self.offset, ev.dr[n : n + 1]
        else:
            r = self._basis_t @ ev.r
            dr = self._basis_t @ ev.dr
            plane, d_plane = float(self.normal @ ev.r) - self.offset, (self.normal @ ev.dr)[None, :]
        if not ev.h.size:
            return Evaluation(z, r, dr, ev.g, ev.dg, np.array((plane,)), d_plane)
        h = np.concatenate((ev.h, (plane,)))
        dh = np.concatenate((ev.dh, d_plane))
        return Evaluation(z, r, dr, ev.g, ev.dg, h, dh)

    def values_many(self, zs: np.ndarray, modes: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """In-plane outputs and ``g`` of many configurations (the base task's ``values_many``; the plane not tested)."""
        r, g = self.base.values_many(zs, modes)
        return r @ self.basis, g

    def weighted_hessian(self, z: np.ndarray, r_weights: np.ndarray, g_weights: np.ndarray,
                         h_weights: np.ndarray) -> np.ndarray | None:
        """The base task's, with the in-plane outputs and the plane equation folded into its output weights."""
        base_r = self.basis @ np.asarray(r_weights, float) + float(h_weights[-1]) * self.normal
        return self.base.weighted_hessian(z, base_r, g_weights, np.asarray(h_weights, float)[:-1])

    def coordinates(self, z: np.ndarray):
        return self.base.coordinates(z)

    def coordinates_many(self, zs: np.ndarray):
        return self.base.coordinates_many(zs)

    def initial_guess(self) -> np.ndarray:
        z = self.base.initial_guess()
        # move the guess onto the plane along the normal (exact when R is the identity)
        ev = self.base.evaluate(z)
        gap = float(self.normal @ ev.r) - self.offset
        dz, *_ = np.linalg.lstsq(np.atleast_2d(self.normal @ ev.dr), np.array([-gap]), rcond=None)
        return z + dz

    def mode(self, z: np.ndarray) -> str:
        return self.base.mode(z)

    def describe(self) -> dict[str, Any]:
        out = dict(self.base.describe())
        out.update(self._describe)
        out["output_names"] = list(self.output_names)
        return out


def horizontal_slice(base: StandardForm, height: float) -> PlaneSection:
    """The slice ``z = height`` of a task with outputs (x, y, z); outputs (x, y).

    >>> import math
    >>> from tracer.mechanisms import Stewart63
    >>> from tracer.tasks.task import FixedIntermediate
    >>> s = horizontal_slice(FixedIntermediate(Stewart63(), [0.0, 0.0, 0.0]), 8.0)
    >>> (s.N, s.k, s.m), s.label_suffix
    ((3, 2, 1), ' [0°, 0°, 0°] [z = 8]')
    """
    if not math.isfinite(height):
        raise InvalidInputError(f"slice height {height!r} must be finite")
    basis = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    return PlaneSection(base, [0.0, 0.0, 1.0], height, basis, ("x", "y"), f" [z = {height:g}]",
                        {"section": "horizontal", "z": float(height)})


def vertical_plane(base: StandardForm, theta: float, *, label_theta: float | None = None,
                   extra: dict[str, Any] | None = None) -> PlaneSection:
    """The vertical half-plane through the z axis at angle ``theta`` (radians, eq. 3.11).

    Outputs are the in-plane coordinates ``(rho, z)`` with
    ``rho = x cos theta + y sin theta``.  ``label_theta`` (radians) is the
    angle the labels and the description name, when ``base`` is described in a
    frame turned to the plane (:func:`tracer.tasks.readings.reading_plane`);
    ``extra`` adds to the description.
    """
    try:
        theta = float(theta)
    except (TypeError, ValueError):
        raise InvalidInputError(f"plane angle {theta!r} must be a finite number of radians") from None
    if not math.isfinite(theta):
        raise InvalidInputError(f"plane angle {theta!r} must be finite")
    c, s = math.cos(theta), math.sin(theta)
    basis = np.array([[c, 0.0], [s, 0.0], [0.0, 1.0]])
    named = theta if label_theta is None else float(label_theta)
    deg = math.degrees(named)
    return PlaneSection(base, [-s, c, 0.0], 0.0, basis, ("rho", "z"), f" [theta_i = {deg:g}°]",
                        {"section": "vertical", "theta": named, "theta_deg": deg, **(extra or {})})
