"""The corners' continuations run side by side: one array step for every active set at once.

:func:`tracer.topology.corners.solve_corner_by_continuation` moves the
targets of one active set from their values at the radiating configuration
to the bounds, a Newton solve per continuation step.  A mechanism with ``p``
limits has up to ``C(p, N) 2^N`` active sets (160 for a fixed orientation of
the 6-3 platform), and each continuation is some twenty small Newton steps:
one at a time, the Python around each step costs far more than its
arithmetic.  :func:`continue_all` runs the same continuations in lock step,
with the same schedule, prediction, step cap, tolerances and halving, on
arrays: the values of every set's functions come from one batched call
(the task's ``values_many``), their Jacobians from forward differences of it
(``N + 1`` batched calls), and the small square systems are solved as one
stack.  Each corner found is then polished by the one-at-a-time Newton with
the analytic Jacobian, so the corners are those of the sequential
continuation to its tolerance.

It applies to tasks without equality constraints or bounded mode functions
that offer ``values_many`` (:func:`batchable`, e.g. a fixed orientation of a
Gough-Stewart platform); others keep the sequential continuation.
"""

from __future__ import annotations

import logging

import numpy as np

from tracer.base.active import ActiveSet
from tracer.core.newton import newton
from tracer.core.standard_form import Evaluation, StandardForm

__all__ = ["batchable", "continue_all"]

logger = logging.getLogger(__name__)


def batchable(form: StandardForm) -> bool:
    """Whether :func:`continue_all` applies: no equality constraints, no bounded mode functions, ``values_many``.

    Bounded mode functions put corners on singular configurations; near them
    Newton with finite-difference Jacobians can take the continuation over
    to another branch where the analytic one does not (seen on a random
    3-RPR), so such tasks keep the sequential continuation.
    """
    return form.m == 0 and not form.mode_indices and callable(getattr(form, "values_many", None))


def _values(form: StandardForm, z: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """The functions ``g[idx[j]]`` at the rows ``z[j]``: ``(n, N)``."""
    g = form.values_many(z)[1]  # type: ignore[attr-defined]
    return np.take_along_axis(g, idx, axis=1)


def _with_jacobians(form: StandardForm, z: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_values` at the rows ``z`` and their forward-difference Jacobians ``(n, N, N)``: one batched call."""
    n, big_n = z.shape
    h = 1e-7 * (1.0 + np.abs(z))
    pts = np.repeat(z[None], big_n + 1, axis=0)  # (N + 1, n, N): the rows, then each moved along one axis
    cols = np.arange(big_n)
    pts[1 + cols, :, cols] += h.T
    vals = _values(form, pts.reshape(-1, big_n), np.tile(idx, (big_n + 1, 1))).reshape(big_n + 1, n, -1)
    g0 = vals[0]
    jac = ((vals[1:] - g0[None]) / h.T[:, :, None]).transpose(1, 2, 0)
    return g0, jac


def _solve(jac: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """``jac x = rhs`` for a stack of square systems; minimum-norm least squares where one is singular."""
    out = np.full(rhs.shape, np.nan)
    with np.errstate(all="ignore"):
        det = np.linalg.det(jac)
        scale = np.prod(np.sqrt(np.einsum("nij,nij->ni", jac, jac)), axis=1)
        regular = np.isfinite(det) & (np.abs(det) > 1e-12 * scale)
        if regular.any():
            out[regular] = np.linalg.solve(jac[regular], rhs[regular][:, :, None])[:, :, 0]
    for k in np.flatnonzero(~regular):
        if np.all(np.isfinite(jac[k])) and np.all(np.isfinite(rhs[k])):
            out[k] = np.linalg.lstsq(jac[k], rhs[k], rcond=None)[0]
    return out


def _newton(form: StandardForm, z: np.ndarray, idx: np.ndarray, target: np.ndarray, tol: np.ndarray,
            max_iter: np.ndarray, max_step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Newton on ``g[idx] = target`` for every row at once: ``(z, converged, Jacobian at z)``.

    Row ``j`` stops when ``max |F_j| <= tol[j]`` or after ``max_iter[j]`` steps
    (the steps of :func:`tracer.core.newton.newton`, capped at ``max_step``).
    """
    z = z.copy()
    n = z.shape[0]
    g, jac = _with_jacobians(form, z, idx)
    done = np.zeros(n, bool)
    ok = np.zeros(n, bool)
    for it in range(int(max_iter.max(initial=0)) + 1):
        with np.errstate(invalid="ignore"):
            err = np.max(np.abs(g - target), axis=1)
        conv = ~done & (err <= tol)
        ok |= conv
        done |= conv | (it >= max_iter) | ~np.isfinite(err)
        live = np.flatnonzero(~done)
        if not live.size:
            break
        dz = _solve(jac[live], target[live] - g[live])
        size = np.sqrt(np.einsum("ij,ij->i", dz, dz))
        bad = ~np.isfinite(size)
        if bad.any():
            done[live[bad]] = True
            live, dz, size = live[~bad], dz[~bad], size[~bad]
        long = size > max_step
        dz[long] *= (max_step / size[long])[:, None]
        z[live] += dz
        g[live], jac[live] = _with_jacobians(form, z[live], idx[live])
    return z, ok, jac


def continue_all(form: StandardForm, actives: list[ActiveSet], z_start: np.ndarray, steps: int = 8,
                 tol: float = 1e-13, max_prediction: float = 0.25, iters_on_the_way: int = 6,
                 max_cuts: int = 5) -> list[np.ndarray | None]:
    """Every active set's continuation (:func:`~tracer.topology.corners.solve_corner_by_continuation`) at once.

    Returns, per active set, its corner (polished by the analytic Newton to
    ``tol``) or None where the continuation failed.

    Examples
    --------
    >>> from tracer.mechanisms import PlanarStewart
    >>> from tracer.tasks.task import FixedIntermediate
    >>> form = FixedIntermediate(PlanarStewart(), [0.0])
    >>> sets = [ActiveSet((0, 1), (0, 0)), ActiveSet((0, 1), (1, 1))]
    >>> corners = continue_all(form, sets, form.initial_guess())
    >>> [bool(np.allclose(form.evaluate(z).g[:2], s.targets(form.lo, form.hi))) for s, z in zip(sets, corners)]
    [True, True]
    """
    n_sets = len(actives)
    if not n_sets:
        return []
    z0 = np.asarray(z_start, float)
    idx = np.array([a.indices for a in actives], dtype=int)
    final = np.array([a.targets(form.lo, form.hi) for a in actives])
    zs = np.tile(z0, (n_sets, 1))
    start, jac_done = _with_jacobians(form, zs, idx)
    delta = final - start
    schedule = [list(np.linspace(0.0, 1.0, steps + 1)[1:]) for _ in range(n_sets)]
    t_done = np.zeros(n_sets)
    cuts = np.zeros(n_sets, int)
    failed = np.zeros(n_sets, bool)
    while True:
        live = np.array([k for k in range(n_sets) if schedule[k] and not failed[k]], dtype=int)
        if not live.size:
            break
        t = np.array([schedule[k][0] for k in live])
        move = (t - t_done[live])[:, None] * _solve(jac_done[live], delta[live])
        size = np.sqrt(np.einsum("ij,ij->i", move, move))
        # a long prediction (near a singular configuration) is not trusted: Newton starts from z there
        trusted = size <= max_prediction
        pred = zs[live] + np.where(trusted[:, None], move, 0.0)
        last = t == 1.0
        target = start[live] + t[:, None] * delta[live]
        z_new, ok, jac_new = _newton(form, pred, idx[live], target, np.where(last, tol, 1e-8),
                                     np.where(last, 12, iters_on_the_way), 0.5)
        for j, k in enumerate(live.tolist()):
            if ok[j]:
                zs[k], t_done[k], jac_done[k] = z_new[j], t[j], jac_new[j]
                schedule[k].pop(0)
                continue
            cuts[k] += 1
            if cuts[k] > max_cuts:
                failed[k] = True
                continue
            schedule[k].insert(0, 0.5 * (t_done[k] + t[j]))
    out: list[np.ndarray | None] = []
    for k, active in enumerate(actives):
        out.append(None if failed[k] else _polish(form, active, zs[k], final[k], tol))
    return out


def _polish(form: StandardForm, active: ActiveSet, z: np.ndarray, final: np.ndarray, tol: float) -> np.ndarray | None:
    """The corner near ``z`` by Newton with the analytic Jacobian (``tol``), or None if that fails."""
    idx = list(active.indices)

    def at_bounds(ev: Evaluation, _z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return ev.g[idx] - final, ev.dg[idx]

    res = newton(form, at_bounds, z, tol=tol, max_iter=12, max_step=0.5)
    return res.z if res.converged else None
