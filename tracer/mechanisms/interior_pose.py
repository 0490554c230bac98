"""The most interior pose: maximize the smallest margin to the limits by a bounded max-min search.

A pose ``x`` has margins ``m_k(x)`` (one per limit side, each scaled so that
``m_k >= 0`` means within the limit and ``1`` means as far from it as the
limit allows, e.g. a leg at mid-stroke).  The search solves::

    maximize t   subject to   m_k(x) >= t  for every k,   lo <= x <= hi

with SLSQP on ``(x, t)``.  Any ``x`` with ``t = min_k m_k(x)`` is feasible for
that problem, so every start is a feasible start, whether or not it is within
the limits; a final ``t >= 0`` is a pose within every limit.  Starts are
screened first (the smallest margin of each candidate, evaluated at once) and
the search runs from the best few, so the result depends only on the inputs
(no randomness).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import minimize

__all__ = ["InteriorPose", "most_interior"]

logger = logging.getLogger(__name__)


@dataclass
class InteriorPose:
    """The outcome of :func:`most_interior`.

    ``x`` is the best pose found and ``margin`` its smallest margin (``>= 0``:
    within every limit); ``runs`` is how many searches ran and ``screened`` how
    many candidate starts were scored.
    """

    x: np.ndarray
    margin: float
    runs: int
    screened: int


def most_interior(
    margins: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    candidates: np.ndarray,
    scores: np.ndarray,
    bounds: np.ndarray,
    keep: int = 8,
    target: float = 1.0,
    maxiter: int = 200,
    weights: np.ndarray | None = None,
    hard: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None,
) -> InteriorPose:
    """The pose with the largest smallest margin, searched from the ``keep`` best-scored candidates.

    Parameters
    ----------
    margins : callable
        ``margins(x)`` returns ``(m, dm/dx)``: the margins of pose ``x`` and their Jacobian.
    candidates : (n, d) array
        Candidate starts, in a fixed order (ties in ``scores`` keep that order).
    scores : (n,) array
        The smallest margin of each candidate (``-inf`` for an invalid one).
    bounds : (d, 2) array
        Box of the pose's coordinates; starts are clipped into it.
    keep : int
        How many of the best candidates start a search.
    target : float
        The largest margin possible: a run reaching it ends the search.
    maxiter : int
        SLSQP iterations per run.
    weights : (d,) array, optional
        A small preference for poses near 0 in some coordinates: the search
        maximizes ``t - sum(weights * x**2) / 2`` (``None``: ``t`` alone).
    hard : callable, optional
        ``hard(x)`` returns ``(c, dc/dx)``: constraints ``c >= 0`` that are not
        margins (kept, not maximized), e.g. an assembly mode.  A start that
        breaks them is skipped, and a result that breaks them is not a pose found.

    Returns
    -------
    InteriorPose
        The best pose over the runs (the first of equal ones).

    Examples
    --------
    The point of the square ``[0, 2]^2`` farthest from its sides is its centre:

    >>> def m(x):
    ...     return np.array([x[0], 2 - x[0], x[1], 2 - x[1]]), np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]])
    >>> starts = np.array([[0.1, 1.9], [3.0, 3.0]])
    >>> best = most_interior(m, starts, np.array([0.1, -1.0]), np.array([[-5.0, 5.0], [-5.0, 5.0]]), target=1.0)
    >>> best.x.round(9).tolist(), round(best.margin, 9)
    ([1.0, 1.0], 1.0)
    """
    cand = np.asarray(candidates, float)
    sc = np.where(np.isfinite(scores), np.asarray(scores, float), -np.inf)
    order = np.argsort(-sc, kind="stable")[: max(1, int(keep))]
    box = np.asarray(bounds, float)
    best_x, best_t, best_f, runs = cand[order[0]].copy(), -np.inf, np.inf, 0
    d = cand.shape[1]

    wts = np.zeros(d) if weights is None else np.asarray(weights, float)

    def objective(y: np.ndarray) -> float:
        return -float(y[d]) + 0.5 * float(np.sum(wts * y[:d] ** 2))

    def grad_obj(y: np.ndarray) -> np.ndarray:
        return np.concatenate([wts * y[:d], [-1.0]])

    def cons(y: np.ndarray) -> np.ndarray:
        m, _ = margins(y[:d])
        return np.where(np.isfinite(m), m - y[d], -1e6)

    def cons_jac(y: np.ndarray) -> np.ndarray:
        m, dm = margins(y[:d])
        dm = np.where(np.isfinite(dm), dm, 0.0)
        return np.hstack([dm, -np.ones((m.size, 1))])

    constraints = [{"type": "ineq", "fun": cons, "jac": cons_jac}]
    if hard is not None:
        constraints.append({"type": "ineq", "fun": lambda y: hard(y[:d])[0],
                            "jac": lambda y: np.hstack([hard(y[:d])[1], np.zeros((hard(y[:d])[1].shape[0], 1))])})
    with np.errstate(all="ignore"):
        for k in order:
            if not np.isfinite(sc[k]):
                break
            x0 = np.clip(cand[k], box[:, 0], box[:, 1])
            m0, _ = margins(x0)
            if not np.all(np.isfinite(m0)) or (hard is not None and np.any(hard(x0)[0] < 0.0)):
                continue
            y0 = np.concatenate([x0, [float(np.min(m0))]])
            runs += 1
            try:
                res = minimize(objective, y0, jac=grad_obj, method="SLSQP",
                               bounds=[tuple(b) for b in box] + [(None, target)],
                               constraints=constraints,
                               options={"maxiter": maxiter, "ftol": 1e-12})
                x = np.clip(res.x[:d], box[:, 0], box[:, 1])
            except (ValueError, np.linalg.LinAlgError):  # a degenerate start: keep the others
                continue
            m, _ = margins(x)
            t = float(np.min(m)) if np.all(np.isfinite(m)) else -np.inf
            if hard is not None and np.any(hard(x)[0] < -1e-9):
                continue
            f = -t + 0.5 * float(np.sum(wts * x ** 2))
            logger.debug("interior pose run %d from %s: margin %.6g (%s)", runs, x0, t, res.message)
            # a pose within the limits beats one outside; then the objective decides
            if (t >= 0.0, -f) > (best_t >= 0.0, -best_f + 1e-12):
                best_x, best_t, best_f = x, t, f
            if best_t >= target - 1e-9 and float(np.sum(wts * best_x ** 2)) <= 1e-18:
                break
    return InteriorPose(best_x, best_t, runs, int(cand.shape[0]))
