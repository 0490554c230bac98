"""All corners (bifurcation points) of the working mode, solved directly.

PLANSTEW's truth table: every choice of ``N - m`` limited functions, each at
its min or max, gives a square system.  Each is solved by continuation in the
targets from the radiating configuration, which keeps the solution on the
working assembly mode's branch; solutions in another mode or violating other
limits are dropped.
"""

from __future__ import annotations

import itertools
import logging

import numpy as np

from tracer.base.active import ActiveSet
from tracer.core.corrector import min_norm_step
from tracer.core.curves import index_selector
from tracer.core.newton import newton
from tracer.core.standard_form import Evaluation, StandardForm

__all__ = ["solve_corner_by_continuation", "all_corners"]

logger = logging.getLogger(__name__)

#: Longest Euler prediction of a continuation step (half Newton's step cap).
_MAX_PREDICTION = 0.25
#: Newton iterations of an intermediate continuation step (from a prediction it needs two or three;
#: one that needs more is halved instead, which also gives up sooner where no corner exists).
_MAX_ITER_ON_THE_WAY = 6


def solve_corner_by_continuation(
    form: StandardForm, active: ActiveSet, z_start: np.ndarray, steps: int = 8, tol: float = 1e-13
) -> np.ndarray | None:
    """Move the targets of ``active`` from their values at ``z_start`` to the bounds.

    Each continuation step starts Newton from the Euler prediction
    ``z + dt dz/dt`` (``dz/dt`` the minimum-norm solution of
    ``J dz/dt = final - start`` at the last solved point); a step whose
    Newton fails is halved.
    """
    idx = list(active.indices)
    sel = index_selector(np.array(idx, dtype=int))
    final = active.targets(form.lo, form.hi)
    ev = form.evaluate(z_start)
    start = ev.g[sel]
    delta = final - start
    has_h = bool(ev.h.size)
    rhs = np.concatenate((delta, np.zeros(ev.h.size))) if has_h else delta
    z = np.array(z_start, dtype=float)
    ts = list(np.linspace(0.0, 1.0, steps + 1)[1:])
    t_done = 0.0
    cuts = 0
    jac_done = np.concatenate((ev.dg[sel], ev.dh)) if has_h else ev.dg[sel]
    while ts:
        t = ts[0]
        target = start + t * delta

        def at_targets(ev: Evaluation, _z: np.ndarray, target: np.ndarray = target) -> tuple[np.ndarray, np.ndarray]:
            if not has_h:
                return ev.g[sel] - target, ev.dg[sel]
            return np.concatenate((ev.g[sel] - target, ev.h)), np.concatenate((ev.dg[sel], ev.dh))

        move = (t - t_done) * min_norm_step(jac_done, -rhs)
        size = float(np.sqrt(move @ move))
        # a long prediction (near a singular configuration) is not trusted: Newton starts from z there
        z_pred = z + move if size <= _MAX_PREDICTION else z
        out = newton(form, at_targets, z_pred, tol=tol if t == 1.0 else 1e-8, max_iter=12 if t == 1.0 else _MAX_ITER_ON_THE_WAY,
                     max_step=0.5)
        if out.converged:
            z = out.z
            t_done = t
            jac_done = at_targets(out.ev, z)[1]
            ts.pop(0)
            continue
        cuts += 1
        if cuts > 5:
            return None
        ts.insert(0, 0.5 * (t_done + t))
    return z


def all_corners(form: StandardForm, z_start: np.ndarray, mode: str) -> list[tuple[ActiveSet, np.ndarray]]:
    """Every corner of the working mode reachable by continuation from ``z_start``.

    Corners are kept in any mode when the task maps all modes, and without a
    mode test when the task bounds its mode functions (a corner may lie on a
    singularity, where the mode name is ambiguous).
    """
    n_act = form.N - form.m
    limited = [i for i in range(form.p) if np.isfinite(form.lo[i]) or np.isfinite(form.hi[i])]
    out: list[tuple[ActiveSet, np.ndarray]] = []
    for combo in itertools.combinations(limited, n_act):
        for sides in itertools.product((0, 1), repeat=n_act):
            if any(not np.isfinite(form.hi[i] if s else form.lo[i]) for i, s in zip(combo, sides)):
                continue
            active = ActiveSet(tuple(combo), tuple(sides))
            z = solve_corner_by_continuation(form, active, z_start)
            if z is None:
                logger.debug("corner %s: continuation failed", active.key())
                continue
            ev = form.evaluate(z)
            others = [i for i in range(form.p) if i not in combo]
            if others and (np.any(ev.g[others] < form.lo[others] - 1e-9) or np.any(ev.g[others] > form.hi[others] + 1e-9)):
                continue
            if not form.mode_indices and form.mode_selection == "home" and form.mode(z) != mode:
                logger.debug("corner %s lies in mode %s, not %s", active.key(), form.mode(z), mode)
                continue
            out.append((active, z))
    return out
