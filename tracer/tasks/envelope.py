"""Envelope curves of a fixed-orientation family: where a ranged intermediate is critical.

A point u belongs to the dextrous set ``A[a - b]`` when every input stays within
its limits for *every* intermediate ``w`` in ``[a, b]`` (thesis eq. 2.29).  Its
boundary is made of fixed-orientation curves at ``w = a`` or ``w = b`` and of
*envelope curves*, where an input reaches a bound at an interior extreme over w:

    v_i(u, w) = bound,   d v_i / d w (u, w) = 0,   a <= w <= b.

In the variables ``z = (u, w)`` that is one active limit and one equality: an
edge curve of the standard form :class:`EnvelopeTask`, traced by the ordinary
:class:`~tracer.core.trace.CurveTracer`.  Envelope curves touch the fixed-orientation
curves of ``A[a]`` and ``A[b]`` where ``d v_i / d w`` changes sign along them;
:func:`envelope_seeds` finds those points, :func:`trace_envelope` follows the
envelope from one into the range until w reaches the other end.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from tracer.base.active import ActiveSet
from tracer.base.errors import InvalidInputError
from tracer.base.mechanism import ParallelMechanism
from tracer.base.options import TraceOptions
from tracer.base.result import WorkspaceMap
from tracer.core.standard_form import Evaluation, StandardForm
from tracer.base.status import CurveStatus
from tracer.core.trace import CurveTracer, TraceResult

__all__ = ["EnvelopeTask", "EnvelopeSeed", "Envelope", "envelope_seeds", "trace_envelope", "full_intermediates"]

_FD_STEP = 1e-6


def full_intermediates(mechanism: ParallelMechanism, index: int, fixed: Mapping[int, float] | None) -> np.ndarray:
    """The intermediate vector with the other intermediates at their fixed values (``w[index]`` = 0)."""
    nw = mechanism.n_intermediates
    if not 0 <= index < nw:
        raise InvalidInputError(f"intermediate index {index} out of range for {mechanism.name} ({nw} intermediates)")
    fixed = dict(fixed or {})
    missing = [mechanism.intermediate_names[j] for j in range(nw) if j != index and j not in fixed]
    if missing:
        raise InvalidInputError(
            f"{mechanism.name}: give fixed values for the other intermediates {missing} "
            f"(only {mechanism.intermediate_names[index]} is ranged)"
        )
    w = np.zeros(nw)
    for j, val in fixed.items():
        if j != index:
            w[j] = float(val)
    return w


class EnvelopeTask(StandardForm):
    """Standard form of the envelope of input ``input_index`` at one bound.

    Variables ``z = (u, w_index)`` (other intermediates fixed), outputs
    ``R = u``, bounded ``g = [v_i(u, w), w]`` with ``v_i`` in its limits and
    ``w`` in ``[a, b]``, equality ``h = d v_i / d w``.  The z-Jacobian of ``h``
    is taken by central differences (step ~1e-6) of the analytic Jacobian;
    the residual is exact, so located points are exact too.

    Examples
    --------
    >>> import math
    >>> from tracer.mechanisms import PlanarStewart
    >>> t = EnvelopeTask(PlanarStewart(), 0, 1, -math.radians(10), math.radians(10))
    >>> (t.N, t.k, t.p, t.m), t.g_names
    ((3, 2, 2, 1), ('l1', 'phi'))
    """

    workspace = "envelope"

    def __init__(self, mechanism: ParallelMechanism, input_index: int, side: int, a: float, b: float,
                 index: int = 0, fixed: Mapping[int, float] | None = None) -> None:
        if not isinstance(mechanism, ParallelMechanism):
            raise InvalidInputError(f"{mechanism.name}: envelopes need explicit inputs v(u, w) (a parallel mechanism)")
        if not 0 <= input_index < mechanism.n_inputs:
            raise InvalidInputError(f"input index {input_index} out of range for {mechanism.name}")
        self.mechanism = mechanism
        self.input_index, self.side, self.index = int(input_index), int(side), int(index)
        self._w = full_intermediates(mechanism, index, fixed)
        nu = mechanism.n_outputs
        self.N, self.k, self.p, self.m = nu + 1, nu, 2, 1
        il = mechanism.input_limits
        self.lo = np.array([il.lo[input_index], float(a)])
        self.hi = np.array([il.hi[input_index], float(b)])
        wname = mechanism.intermediate_names[index]
        self.z_names = tuple(mechanism.output_names) + (wname,)
        self.g_names = (mechanism.input_names[input_index], wname)
        self.label_indices = (0,)
        self._dr = np.hstack([np.eye(nu), np.zeros((nu, 1))])

    def w_of(self, z: np.ndarray) -> np.ndarray:
        w = self._w.copy()
        w[self.index] = z[-1]
        return w

    def _parts(self, z: np.ndarray) -> tuple[float, np.ndarray, float]:
        i, j = self.input_index, self.index
        v, dv_du, dv_dw = self.mechanism.inputs_with_jacobian(z[:-1], self.w_of(z))
        return float(v[i]), np.concatenate([dv_du[i], [dv_dw[i, j]]]), float(dv_dw[i, j])

    def evaluate(self, z: np.ndarray) -> Evaluation:
        z = np.asarray(z, float)
        v_i, grad, h = self._parts(z)
        dh = np.empty(self.N)
        for c in range(self.N):
            step = _FD_STEP * (1.0 + abs(z[c]))
            zp, zm = z.copy(), z.copy()
            zp[c] += step
            zm[c] -= step
            dh[c] = (self._parts(zp)[2] - self._parts(zm)[2]) / (2.0 * step)
        g = np.array([v_i, z[-1]])
        dg = np.vstack([grad, np.eye(self.N)[-1]])
        return Evaluation(z, z[:-1].copy(), self._dr, g, dg, np.array([h]), dh[None, :])

    def coordinates(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        u, w = np.asarray(z[:-1], float), self.w_of(z)
        return u.copy(), self.mechanism.inputs(u, w), w

    def initial_guess(self) -> np.ndarray:
        u, w = self.mechanism.home()
        return np.concatenate([np.asarray(u, float), [float(np.asarray(w, float)[self.index])]])

    def mode(self, z: np.ndarray) -> str:
        u, v, w = self.coordinates(z)
        return self.mechanism.mode(u, v, w)

    def describe(self) -> dict[str, Any]:
        return {"workspace": self.workspace, "input": self.g_names[0], "side": "max" if self.side else "min",
                "range": [float(self.lo[1]), float(self.hi[1])]}

    def solve_on_level(self, u0: np.ndarray, w0: float, tol: float = 1e-13) -> np.ndarray | None:
        """Newton in u at fixed ``w0`` on ``v_i = bound, d v_i / d w = 0`` (a seed point)."""
        bound = self.hi[0] if self.side else self.lo[0]
        u = np.asarray(u0, float).copy()
        for _ in range(40):
            ev = self.evaluate(np.concatenate([u, [w0]]))
            res = np.array([ev.g[0] - bound, ev.h[0]])
            if float(np.max(np.abs(res))) <= tol:
                return u
            jac = np.vstack([ev.dg[0, :-1], ev.dh[0, :-1]])
            step = np.linalg.lstsq(jac, -res, rcond=None)[0]
            if not np.all(np.isfinite(step)):
                return None
            u = u + step
        return None


@dataclass
class EnvelopeSeed:
    """Where ``d v_i / d w`` changes sign on a fixed-orientation curve of ``A[w0]``."""

    input_index: int
    side: int
    w0: float
    u: np.ndarray
    #: Which fixed map ("min"/"max"), which of its curves, and the polyline segment.
    which: str
    curve: int
    segment: int


@dataclass
class Envelope:
    """A traced envelope curve: outputs ``u`` (n, k) and the critical intermediate ``w`` (n,)."""

    input_index: int
    side: int
    u: np.ndarray
    w: np.ndarray
    status: CurveStatus
    reason: str
    seed: EnvelopeSeed


def envelope_seeds(task: EnvelopeTask, wmap: WorkspaceMap, which: str, w0: float) -> list[EnvelopeSeed]:
    """Seeds of ``task``'s envelope on the curves of the fixed map ``wmap`` (at ``w = w0``).

    Every curve of ``wmap`` with the task's input active at the task's side is
    scanned for sign changes of ``d v_i / d w``; each is refined by Newton.
    """
    mech, i, j = task.mechanism, task.input_index, task.index
    g_of_input = wmap.label_indices[i]
    seeds: list[EnvelopeSeed] = []
    for c in wmap.curves:
        if c.active.side_of(g_of_input) != task.side or c.n_points < 2:
            continue
        d = np.array([mech.inputs_jacobian(u, w)[1][i, j] for u, w in zip(c.u, c.w)])
        for s in np.nonzero((d[:-1] * d[1:] <= 0.0) & ((d[:-1] != 0.0) | (d[1:] != 0.0)))[0]:
            if s > 0 and d[s] == 0.0:
                continue  # a zero at a vertex is counted once, on the segment ending there
            t = d[s] / (d[s] - d[s + 1]) if d[s] != d[s + 1] else 0.5
            u = task.solve_on_level(c.u[s] + t * (c.u[s + 1] - c.u[s]), w0)
            if u is not None and float(np.linalg.norm(u - c.u[s])) <= 2.0 * float(np.linalg.norm(c.u[s + 1] - c.u[s])) + 1e-9:
                seeds.append(EnvelopeSeed(i, task.side, float(w0), u, which, c.index, int(s)))
    return seeds


def trace_envelope(task: EnvelopeTask, seed: EnvelopeSeed, options: TraceOptions) -> Envelope | None:
    """Trace the envelope from ``seed`` into the range; ``None`` if it only touches ``w = w0``."""
    z0 = np.concatenate([seed.u, [seed.w0]])
    tracer = CurveTracer(task, ActiveSet.of({0: task.side}), options)
    ev = task.evaluate(z0)
    t0, cond = tracer.system.tangent(ev, z0)
    into = 1.0 if seed.w0 <= 0.5 * (task.lo[1] + task.hi[1]) else -1.0
    if cond < 1e-10 or abs(float(t0[-1])) < 1e-8:
        return None
    direction = np.zeros(task.N)
    direction[-1] = into
    res: TraceResult = tracer.trace(z0, direction)
    if res.z.shape[0] < 2:
        return None
    return Envelope(task.input_index, task.side, res.r.copy(), res.z[:, -1].copy(), res.status, res.event.reason, seed)
