"""Shared helpers of the mechanism families: validation of joint tables and a pose solver for ``home()``.

Everything here works on plain numpy arrays and raises
:class:`~tracer.base.errors.InvalidInputError` with a message that names the
mechanism, the parameter and the value.
"""

from __future__ import annotations

import math
from typing import Callable, Iterable, Sequence

import numpy as np

from tracer.base.errors import InvalidInputError

__all__ = ["as_points", "check_distinct_legs", "solve_pose"]


def as_points(value: object, count: int, dim: int, what: str, owner: str) -> np.ndarray:
    """``value`` as a finite ``(count, dim)`` float array, or an error naming ``what``.

    >>> as_points([[0, 0], [1, 0], [0, 1]], 3, 2, "base", "planar-parallel").shape
    (3, 2)
    >>> as_points([[0, 0]], 3, 2, "base", "planar-parallel")
    Traceback (most recent call last):
    ...
    tracer.base.errors.InvalidInputError: planar-parallel: base = [[0, 0]] must hold 3 points of 2 coordinates; got 1
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{owner}: {what} = {value!r} must be {count} points of {dim} numbers") from None
    if arr.ndim != 2 or arr.shape[0] != count or arr.shape[1] != dim:
        got = arr.shape[0] if arr.ndim >= 1 else 0
        detail = f"got {got}" if arr.ndim == 2 or arr.ndim == 1 and arr.size == 0 else f"got shape {arr.shape}"
        raise InvalidInputError(f"{owner}: {what} = {value!r} must hold {count} points of {dim} coordinates; {detail}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{owner}: {what} = {value!r} contains NaN or infinity; give finite coordinates")
    return arr


def check_distinct_legs(base: np.ndarray, platform: np.ndarray, owner: str) -> None:
    """Refuse two legs with the same base joint and the same platform joint.

    Two such legs have identical lengths everywhere: their limits merge and every
    corner where both are active is degenerate (rank-deficient), so the map is
    not defined.  Coincident base joints with distinct platform joints (the
    thesis's 6-3 pairs platform joints; its planar Stewart pairs them too) are fine.
    """
    scale = max(1.0, float(np.max(np.abs(base))), float(np.max(np.abs(platform))))
    n = base.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            if (np.linalg.norm(base[i] - base[j]) <= 1e-12 * scale
                    and np.linalg.norm(platform[i] - platform[j]) <= 1e-12 * scale):
                raise InvalidInputError(
                    f"{owner}: legs {i + 1} and {j + 1} have coincident base joints {base[i].tolist()} and "
                    f"coincident platform joints {platform[i].tolist()}; the two legs are one leg and the map is "
                    "degenerate: move one joint or remove the leg"
                )


def solve_pose(
    residual: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    starts: Iterable[Sequence[float]],
    accept: Callable[[np.ndarray], bool] = lambda x: True,
    tol: float = 1e-10,
    iterations: int = 100,
) -> np.ndarray | None:
    """Damped Gauss-Newton (Levenberg-Marquardt) from each start; the first accepted root.

    ``residual(x)`` returns ``(f, df/dx)``.  A root is ``|f| <= tol`` (relative to
    the first residual's scale) for which ``accept(x)`` holds; ``None`` if no start converges.

    >>> f = lambda x: (np.array([x[0] ** 2 - 4.0]), np.array([[2.0 * x[0]]]))
    >>> solve_pose(f, [[1.0]]).round(12).tolist()
    [2.0]
    """
    with np.errstate(all="ignore"):  # a start on a joint gives a zero-length leg: skipped below
        for start in starts:
            x = _descend(residual, np.asarray(start, dtype=float).copy(), tol, iterations)
            if x is not None and accept(x):
                return x
    return None


def _descend(residual: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]], x: np.ndarray, tol: float,
             iterations: int) -> np.ndarray | None:
    """Levenberg-Marquardt from ``x``; the root, or ``None``."""
    lam = 1e-3
    f, jac = residual(x)
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(jac))):
        return None
    cost = float(f @ f)
    scale = max(1.0, math.sqrt(cost))
    for _ in range(iterations):
        if math.sqrt(cost) <= tol * scale:
            break
        jtj = jac.T @ jac
        g = jac.T @ f
        try:
            step = -np.linalg.solve(jtj + lam * (np.diag(np.diag(jtj)) + 1e-12 * np.eye(x.size)), g)
        except np.linalg.LinAlgError:
            return None
        f_new, jac_new = residual(x + step)
        cost_new = float(f_new @ f_new)
        if np.isfinite(cost_new) and np.all(np.isfinite(jac_new)) and cost_new < cost:
            x, f, jac, cost = x + step, f_new, jac_new, cost_new
            lam = max(lam / 10.0, 1e-12)
        else:
            lam *= 10.0
            if lam > 1e12:
                break
    return x if math.sqrt(cost) <= tol * scale else None


def rotations_many(w: np.ndarray) -> np.ndarray:
    """``R = Ry(beta) Rx(alpha) Rz(gamma)`` for every row ``(alpha, beta, gamma)`` of ``w``; shape ``(n, 3, 3)``.

    >>> (rotations_many(np.array([[0.0, math.pi / 2, 0.0]]))[0] @ [0.0, 0.0, 1.0]).round(12).tolist()
    [1.0, 0.0, 0.0]
    """
    w = np.asarray(w, float).reshape(-1, 3)
    ca, sa = np.cos(w[:, 0]), np.sin(w[:, 0])
    cb, sb = np.cos(w[:, 1]), np.sin(w[:, 1])
    cg, sg = np.cos(w[:, 2]), np.sin(w[:, 2])
    # Ry Rx, then times Rz
    ryx = np.empty((w.shape[0], 3, 3))
    ryx[:, 0] = np.column_stack([cb, sb * sa, sb * ca])
    ryx[:, 1] = np.column_stack([np.zeros_like(ca), ca, -sa])
    ryx[:, 2] = np.column_stack([-sb, cb * sa, cb * ca])
    rz = np.zeros((w.shape[0], 3, 3))
    rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1], rz[:, 2, 2] = cg, -sg, sg, cg, 1.0
    return ryx @ rz


def leg_lengths_many(u: np.ndarray, w: np.ndarray, base: np.ndarray, platform: np.ndarray) -> np.ndarray:
    """``|P + R(w) p_i - b_i|`` for every row of ``u`` (n, 3) and ``w`` (n, 3); shape ``(n, legs)``.

    One rotation when every row of ``w`` is the same (a fixed orientation).
    """
    u = np.asarray(u, float).reshape(-1, 3)
    w = np.asarray(w, float).reshape(-1, 3)
    if w.shape[0] and np.all(w == w[:1]):
        offs = np.asarray(platform, float) @ rotations_many(w[:1])[0].T - base
        legs = u[:, None, :] + offs[None]
    else:
        legs = u[:, None, :] + np.einsum("nab,ib->nia", rotations_many(w), platform) - base[None]
    return np.sqrt(np.einsum("nia,nia->ni", legs, legs))

