"""The self-check's batched solves: Levenberg-Marquardt over many small problems at once.

Feasibility at given outputs (:func:`feasible_many`) and corners from random
starts (:func:`random_corners`); every budget is a count, never a time.
"""

from __future__ import annotations

import itertools

import numpy as np

from tracer.maps.check_draws import DrawSpace

__all__ = ["batch_lm", "hinge", "feasible_many", "random_corners"]


def batch_lm(fun, x0: np.ndarray, tol: float, iterations: int) -> tuple[np.ndarray, np.ndarray]:
    """Levenberg-Marquardt on many problems at once: ``fun(x, rows) -> f`` for rows ``x`` of problems ``rows``.

    Jacobians by forward differences of the batch (the ``d`` moved copies of
    every problem in one call of ``fun``, then the trial point: two calls per
    iteration), one damping factor per problem.  A fixed
    count of iterations (no clock): the check's cost does not depend on the
    machine.  Returns ``(x, converged)`` with ``max|f| <= tol`` where converged.
    """
    x = np.array(x0, float)
    n, d = x.shape
    every = np.arange(n)
    f = fun(x, every)
    with np.errstate(invalid="ignore", over="ignore"):
        cost = np.where(np.all(np.isfinite(f), axis=1), np.sum(f * f, axis=1), np.inf)
        err = np.where(np.isfinite(cost), np.max(np.abs(f), axis=1, initial=0.0), np.inf)
    lam = np.full(n, 1e-3)
    for _ in range(iterations):
        act = np.flatnonzero((err > tol) & np.isfinite(cost) & (lam <= 1e10))
        if not act.size:
            break
        xa, fa = x[act], f[act]
        h = 1e-7 * (1.0 + np.abs(xa))
        moved = np.repeat(xa[None], d, axis=0)  # (d, n, d): copy j moved along axis j
        cols = np.arange(d)
        moved[cols, :, cols] += h.T
        f_moved = fun(moved.reshape(-1, d), np.tile(act, d)).reshape(d, act.size, -1)
        jac = ((f_moved - fa[None]) / h.T[:, :, None]).transpose(1, 2, 0)
        with np.errstate(invalid="ignore", over="ignore"):
            jtj = np.einsum("nmi,nmj->nij", jac, jac)
            grad = np.einsum("nmi,nm->ni", jac, fa)
            diag = np.einsum("nii->ni", jtj)
            mat = jtj + (lam[act, None] * (diag + 1e-12))[:, :, None] * np.eye(d)[None]
            ok = np.all(np.isfinite(mat.reshape(act.size, -1)), axis=1) & np.all(np.isfinite(grad), axis=1)
        step = np.zeros_like(xa)
        if np.any(ok):
            try:
                step[ok] = -np.linalg.solve(mat[ok], grad[ok][:, :, None])[:, :, 0]
            except np.linalg.LinAlgError:
                step[ok] = -np.array([np.linalg.lstsq(m, g_, rcond=None)[0] for m, g_ in zip(mat[ok], grad[ok])])
        xn = xa + step
        fn = fun(xn, act)
        with np.errstate(invalid="ignore", over="ignore"):
            cn = np.where(np.all(np.isfinite(fn), axis=1), np.sum(fn * fn, axis=1), np.inf)
        better = ok & (cn < cost[act])
        rows = act[better]
        x[rows], f[rows], cost[rows] = xn[better], fn[better], cn[better]
        err[rows] = np.max(np.abs(fn[better]), axis=1, initial=0.0)
        lam[act] = np.where(better, np.maximum(lam[act] / 10.0, 1e-12), lam[act] * 10.0)
    return x, err <= tol


def hinge(space: DrawSpace, g: np.ndarray) -> np.ndarray:
    """Violations ``[lo - g]+`` and ``[g - hi]+`` of every bounded function, rows of ``g``."""
    form = space.form
    with np.errstate(invalid="ignore"):
        return np.hstack([np.maximum(form.lo - g, 0.0), np.maximum(g - form.hi, 0.0)])


def feasible_many(space: DrawSpace, rs: np.ndarray, starts: np.ndarray, tol: float,
                   iterations: int = 25) -> np.ndarray:
    """For each problem ``k`` (outputs ``rs[k]``, start configuration ``starts[k]``): a feasible configuration with
    those outputs, or a row of NaN (Levenberg-Marquardt on the violations, all problems at once).

    A parallel task holds the outputs and solves over the free intermediates;
    a serial one solves over every variable with ``R(z) = r`` as residuals.
    """
    rs = np.atleast_2d(np.asarray(rs, float))
    starts = np.atleast_2d(np.asarray(starts, float))
    out = np.full(starts.shape, np.nan)
    if not starts.shape[0]:
        return out
    nz = space.nz
    if space.parallel:
        zfix = space.embed(rs, np.zeros((1, space.nw)))[:, :nz]
        if space.nw == 0:
            ok = space.violation_many(zfix) <= tol
            out[ok] = zfix[ok]
            return out

        def fun(x: np.ndarray, rows: np.ndarray) -> np.ndarray:
            return hinge(space, space.values(np.hstack([zfix[rows], x]), modes=True)[1])

        x, conv = batch_lm(fun, starts[:, nz:], tol, iterations)
        out[conv] = np.hstack([zfix[conv], x[conv]])
        return out

    def fun_s(x: np.ndarray, rows: np.ndarray) -> np.ndarray:
        r, g = space.values(x, modes=True)
        return np.hstack([r - rs[rows], hinge(space, g)])

    x, conv = batch_lm(fun_s, starts, tol, iterations)
    out[conv] = x[conv]
    return out


def random_corners(space: DrawSpace, starts_of, rng: np.random.Generator, starts: int,
                    max_systems: int = 64, iterations: int = 25) -> list[np.ndarray]:
    """Feasible corners (N limited functions at a bound) solved from random starts in the box, all at once."""
    form = space.form
    n_act = form.N - form.m
    limited = [i for i in range(form.p) if np.isfinite(form.lo[i]) or np.isfinite(form.hi[i])]
    systems = []
    for combo in itertools.combinations(limited, n_act):
        for sides in itertools.product((0, 1), repeat=n_act):
            tg = np.array([form.hi[i] if sd else form.lo[i] for i, sd in zip(combo, sides)])
            if np.all(np.isfinite(tg)):
                systems.append((list(combo), tg))
    if len(systems) > max_systems:
        systems = [systems[i] for i in rng.choice(len(systems), max_systems, replace=False)]
    if not systems or not starts:
        return []
    idx = np.array([sy[0] for sy in systems for _ in range(starts)], dtype=int).reshape(-1, n_act)
    tg = np.array([sy[1] for sy in systems for _ in range(starts)], float).reshape(-1, n_act)
    z0 = starts_of(idx.shape[0])
    nz = space.nz
    if space.parallel and space.section is not None:
        # the section's variables are its in-plane outputs and the intermediates (the plane holds by construction)
        basis, off = space.section.basis, space.section.offset * space.section.normal
        x0 = np.hstack([(z0[:, :nz] - off) @ basis, z0[:, nz:]])

        def to_z(x: np.ndarray) -> np.ndarray:
            return space.embed(x[:, :2], x[:, 2:])
    else:
        x0 = z0

        def to_z(x: np.ndarray) -> np.ndarray:
            return x

    def fun(x: np.ndarray, rows: np.ndarray) -> np.ndarray:
        g = space.values(to_z(x), modes=True)[1]
        return np.take_along_axis(g, idx[rows], axis=1) - tg[rows]

    x, conv = batch_lm(fun, x0, 1e-10, iterations)
    zs = to_z(x[conv])
    if not zs.shape[0]:
        return []
    keep = space.violation_many(zs) <= 1e-9
    return list(zs[keep])
