"""Closed boundary curves that no corner leads to: found by a feasibility solve per untraced limit, then traced.

The exploration traces curves from corners (two limits at their bounds) and
the seed.  A limit whose level set meets the feasible set of the other limits
in a closed curve that no other limit crosses has no corner: the disc of a
leg's minimum inside the other legs' annuli (a slice of a Gough-Stewart
platform at fixed orientation, where the leg's inner sphere lies inside the
workspace) is a hole that nothing traced reaches, and the map would count its
area.

For every limit side that no traced curve carries, :func:`trace_missing_loops`
looks for a configuration with that limit at its bound and every other limit
held (Gauss-Newton on the limit's residual and the others' violations, from
the traced configurations where the limit is nearest its bound).  Any
configuration found (every other limit strictly within its bounds) lies on
the boundary of the set (one side of the bound is
feasible, the other not), so the curve through it is traced, with
:meth:`~tracer.topology.explore.Explorer.trace_seed`, as a new closed cycle
(a hole when it lies inside another cycle, by the even-odd rule of
:meth:`~tracer.base.result.WorkspaceMap.cycle_roles`).  A curve that does meet
another limit gives corners no one knew: their curves are explored and their
cycles walked.

Each limit side is searched once: a second closed curve of the same limit is
not looked for.
"""

from __future__ import annotations

import logging

import numpy as np

from tracer.base.active import ActiveSet
from tracer.core.corrector import QPCorrector, make_corrector
from tracer.core.standard_form import StandardForm

__all__ = ["on_limit", "trace_missing_loops"]

logger = logging.getLogger(__name__)


def on_limit(form: StandardForm, index: int, side: int, z0: np.ndarray, iters: int = 30,
             tol: float = 1e-10, qp: QPCorrector | None = None) -> np.ndarray | None:
    """A configuration near ``z0`` with limit ``index`` at its bound ``side`` (0: min, 1: max), every other held.

    Damped Gauss-Newton on ``g_index - bound`` together with the other limits'
    violations and the equalities ``h``; where that stalls (a start with other
    limits at their bounds), Newton steps that keep the other limits as
    linearized bounds (the corrector's QP).  ``None`` when neither converges.
    ``qp`` (``make_corrector("osqp", N, 1 + m, p - 1)``) lets many searches share one OSQP workspace.

    Examples
    --------
    >>> from tracer.mechanisms import PlanarStewart
    >>> from tracer.tasks.task import FixedIntermediate
    >>> form = FixedIntermediate(PlanarStewart(), [0.0])
    >>> z = on_limit(form, 0, 1, form.initial_guess())
    >>> bool(abs(form.evaluate(z).g[0] - form.hi[0]) < 1e-9 and form.violation(form.evaluate(z).g) < 1e-9)
    True
    """
    lo, hi = form.lo, form.hi
    bound = hi[index] if side else lo[index]
    others = np.ones(form.p, bool)
    others[index] = False

    def fun_jac(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ev = form.evaluate(z)
        below = (lo - ev.g > 0.0) & others
        above = (ev.g - hi > 0.0) & others
        f = np.concatenate([[ev.g[index] - bound], np.where(below, lo - ev.g, 0.0), np.where(above, ev.g - hi, 0.0),
                            ev.h])
        jac = np.vstack([ev.dg[index][None], -(below[:, None] * ev.dg), above[:, None] * ev.dg, ev.dh])
        return f, jac

    scale = 1.0 + abs(float(bound))
    found = _gauss_newton(fun_jac, np.asarray(z0, float).copy(), iters, tol * scale)
    if found is None:
        # from a start where other limits are at their bounds (a hole about to touch the boundary), the
        # least-squares steps violate them and stall; the corrector's QP keeps them as linear bounds
        found = _qp_newton(form, index, bound, others, np.asarray(z0, float).copy(), iters, tol * scale, qp)
    return found


#: Gauss-Newton gives up after this many accepted steps in a row that each reduce ``|f|^2`` by less than
#: ``_STALL`` (relative): it has converged to a least-squares minimum that is not a solution.  A zero residual
#: is approached quadratically (or, where the Jacobian is singular there, by a fixed factor near 3/4).
_STALLED_STEPS = 2
_STALL = 1e-3


def _gauss_newton(fun_jac, z: np.ndarray, iters: int, tol: float) -> np.ndarray | None:
    """Damped Gauss-Newton on ``fun_jac(z) -> (f, J)`` (see :func:`on_limit`); None unless ``max |f| <= tol``."""
    with np.errstate(all="ignore"):
        f, jac = fun_jac(z)
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(jac))):
            return None
        nf = float(f @ f)
        stalled = 0
        for _ in range(iters):
            if float(np.max(np.abs(f))) <= tol:
                return z
            try:
                dz = np.linalg.lstsq(jac, -f, rcond=None)[0]
            except np.linalg.LinAlgError:
                return None
            for _ in range(8):
                f_new, jac_new = fun_jac(z + dz)
                if np.all(np.isfinite(f_new)) and np.all(np.isfinite(jac_new)) and float(f_new @ f_new) < nf:
                    break
                dz = 0.5 * dz
            else:
                return None
            nf_new = float(f_new @ f_new)
            stalled = stalled + 1 if nf_new > (1.0 - _STALL) * nf else 0
            z, f, jac, nf = z + dz, f_new, jac_new, nf_new
            if stalled >= _STALLED_STEPS and float(np.max(np.abs(f))) > tol:
                return None
    return z if float(np.max(np.abs(f))) <= tol else None


def _qp_newton(form: StandardForm, index: int, bound: float, others: np.ndarray, z: np.ndarray, iters: int,
               tol: float, qp: QPCorrector | None = None) -> np.ndarray | None:
    """Newton on ``g_index = bound`` (and ``h = 0``) whose steps keep the other limits' linearizations (OSQP)."""
    if qp is None:
        qp = make_corrector("osqp", form.N, 1 + form.m, int(others.sum()))
    lo, hi = form.lo[others], form.hi[others]
    with np.errstate(all="ignore"):
        for _ in range(iters):
            ev = form.evaluate(z)
            res = np.concatenate([[ev.g[index] - bound], ev.h])
            if not np.all(np.isfinite(res)) or not np.all(np.isfinite(ev.dg)):
                return None
            g = ev.g[others]
            if float(np.max(np.abs(res))) <= tol and form.violation(ev.g) <= 1e-9:
                return z
            step = qp.solve(np.vstack([ev.dg[index][None], ev.dh]), res, ev.dg[others], lo - g, hi - g)
            if not step.ok or not np.all(np.isfinite(step.dz)):
                return None
            z = z + step.dz
    return None


def _traced_sides(explorer) -> set[tuple[int, int]]:
    sides: set[tuple[int, int]] = set()
    for c in explorer.curves:
        for act in (c.trace.active, c.label_active):
            if act is not None:
                sides.update(zip(act.indices, act.sides))
    for p in explorer.points:
        sides.update(zip(p.active.indices, p.active.sides))
    return sides


def trace_missing_loops(explorer, tol: float, extra_starts: list[np.ndarray] | None = None,
                        n_starts: int = 3, explore: bool = True) -> tuple[list[list[tuple[int, int, int]]], list[str]]:
    """Trace the boundary curves of limits no traced curve carries; ``(new cycles, limit sides searched)``.

    Parameters
    ----------
    explorer : Explorer
        The exploration of a map, after its walk (its curves and points are used as starts and extended).
    tol : float
        The walk's tolerance (for the cycles of corners a curve found may reach).
    extra_starts : list of arrays, optional
        Further starting configurations (e.g. the task's initial guess when nothing is traced).
    n_starts : int
        Starts per limit side: the traced configurations where the limit is nearest its bound; then
        each traced curve's configuration nearest it (up to twice as many, nearest first).
    explore : bool
        When the curve found meets other limits, explore from the corners it reaches and walk their cycles
        (else that curve is reported as a problem).

    Returns
    -------
    cycles, problems
        Each new closed cycle as ``(curve, first, last)`` pieces (the walk's form), and a sentence for each
        boundary curve found but not closed into a cycle.
    """
    form = explorer.form
    traced = _traced_sides(explorer)
    zs = [c.trace.z for c in explorer.curves if c.trace.z.shape[0]]
    gs = [c.trace.g for c in explorer.curves if c.trace.z.shape[0]]
    pool_z = np.vstack(zs) if zs else np.zeros((0, form.N))
    pool_g = np.vstack(gs) if gs else np.zeros((0, form.p))
    # where each curve's points start in the pool (a start is also taken from every curve, not only the nearest)
    offsets = np.cumsum([0] + [z.shape[0] for z in zs])
    extra = [np.asarray(z, float) for z in (extra_starts or [])]
    cycles: list[list[tuple[int, int, int]]] = []
    problems: list[str] = []
    qp = make_corrector("osqp", form.N, 1 + form.m, form.p - 1) if form.p > 1 else None
    for i in range(form.p):
        for side in (0, 1):
            bound = form.hi[i] if side else form.lo[i]
            if not np.isfinite(bound) or (i, side) in traced:
                continue
            starts = list(extra)
            if pool_z.shape[0]:
                gap = np.abs(pool_g[:, i] - bound)
                order = list(np.argsort(gap, kind="stable")[:n_starts])
                # and each curve's point nearest the bound, nearest first: the globally nearest points may all
                # lie where the limit's level set leaves the set (Gauss-Newton then stalls on the other limits)
                per_curve = [int(a + np.argmin(gap[a:b])) for a, b in zip(offsets[:-1], offsets[1:]) if b > a]
                order += [k for k in sorted(per_curve, key=lambda k: (gap[k], k)) if k not in order][:2 * n_starts]
                starts = [pool_z[k] for k in order] + starts
            found = None
            for z0 in starts:
                z = on_limit(form, i, side, z0, qp=qp)
                if z is not None and _new_point(form, z, i):
                    found = z
                    break
            if found is None:
                continue
            cycle = _trace_loop(explorer, form, found, i, side, tol, explore)
            traced = _traced_sides(explorer)
            if cycle:
                cycles.extend(cycle)
            else:
                name = form.g_names[i] if i < len(form.g_names) else f"limit {i}"
                problems.append(f"{name} at its {'max' if side else 'min'} bounds the set at "
                                f"{np.round(form.evaluate(found).r, 6).tolist()}, but its curve there was not closed")
    return cycles, problems


def _new_point(form: StandardForm, z: np.ndarray, index: int) -> bool:
    """``z`` holds every other limit strictly (not at a corner with another limit).

    No traced curve or point carries the limit, so any such configuration lies on an untraced curve, however
    near a traced one it lies (a hole about to close touches the outer boundary).
    """
    ev = form.evaluate(z)
    if not np.all(np.isfinite(ev.g)) or form.violation(ev.g) > 1e-9:
        return False
    span = np.where(np.isfinite(form.hi - form.lo), form.hi - form.lo, 1.0)
    slack = np.minimum(ev.g - form.lo, form.hi - ev.g) / np.maximum(span, 1e-300)
    slack[index] = np.inf
    return bool(np.min(slack) > 1e-9)


def _trace_loop(explorer, form: StandardForm, z: np.ndarray, i: int, side: int,
                tol: float, explore: bool = True) -> list[list[tuple[int, int, int]]]:
    """Trace the curve of limit ``(i, side)`` through ``z``: its closed cycle, or the cycles of the corners it meets."""
    ev = form.evaluate(z)
    ray = ev.dr @ ev.dg[i] * (1.0 if side else -1.0)  # outward: towards the infeasible side of the bound
    norm = float(np.linalg.norm(ray))
    if norm < 1e-12:
        return []
    status = explorer.boundary_status
    n_curves = len(explorer.curves)
    start, arrival = explorer.trace_seed(z, ActiveSet.of({i: side}), ray / norm)
    explorer.boundary_status = status
    if start is None:
        logger.info("limit %d at side %d: the curve through %s did not trace", i, side, ev.r)
        return []
    if arrival is None and len(explorer.curves) > n_curves:
        curve = explorer.curves[-1]
        if curve.start == start and curve.end == start:
            logger.info("a closed curve of limit %d (side %d) that no corner reaches, through %s", i, side, ev.r)
            return [[(len(explorer.curves) - 1, 0, curve.trace.z.shape[0] - 1)]]
    # the curve meets other limits at corners no one knew: explore them and walk their cycles
    if not explore:
        return []
    logger.info("limit %d (side %d): the curve through %s meets other limits; exploring from there", i, side, ev.r)
    explorer.trace_interior()
    found, _ = explorer.walk_unvisited(tol)
    return found

