"""Exploring the topology: the boundary cycle, then every curve through the corners.

From the seed, the boundary is walked counter-clockwise: at each corner the
curve that continues the boundary is the boundary-consistent one (multiplier
signs, design note section 2) that turns least to the left.  Then every other
curve through a known corner is traced until it ends at a corner or another
event (the interior curves of Fig. 2.11).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from .active import ActiveSet
from .curves import EdgeSystem, multipliers
from .options import MapOptions
from .standard_form import StandardForm
from .status import CurveStatus, PointKind
from .trace import CurveTracer, TraceResult

__all__ = ["Explorer", "ExplorerPoint", "ExplorerCurve"]

logger = logging.getLogger(__name__)

_SAME_POINT = 1e-7


@dataclass
class ExplorerPoint:
    z: np.ndarray
    active: ActiveSet
    kind: PointKind
    reason: str = ""
    on_boundary: bool = False


@dataclass
class ExplorerCurve:
    trace: TraceResult
    start: int
    end: int | None
    on_boundary: bool = False


@dataclass
class Departure:
    """A curve leaving a point: its active set, z tangent, output direction, sign test."""

    active: ActiveSet
    tangent: np.ndarray
    direction: np.ndarray
    consistent: bool
    normal: np.ndarray


@dataclass
class Explorer:
    """Mutable state of one exploration (points, curves, consumed half-edges)."""

    form: StandardForm
    options: MapOptions
    points: list[ExplorerPoint] = field(default_factory=list)
    curves: list[ExplorerCurve] = field(default_factory=list)
    consumed: set[tuple[int, str]] = field(default_factory=set)
    boundary: list[tuple[int, bool]] = field(default_factory=list)
    boundary_status: str = ""

    # -- points ----------------------------------------------------------------------
    def add_point(self, z: np.ndarray, active: ActiveSet, kind: PointKind, reason: str = "") -> int:
        for i, p in enumerate(self.points):
            if p.kind == kind and float(np.linalg.norm(p.z - z)) < _SAME_POINT * (1 + float(np.linalg.norm(z))):
                return i
        self.points.append(ExplorerPoint(np.array(z, float), active, kind, reason))
        return len(self.points) - 1

    # -- departures ------------------------------------------------------------------
    def departures(self, index: int) -> list[Departure]:
        """Curves leaving a corner: drop one active function, move it off its bound."""
        p = self.points[index]
        form = self.form
        ev = form.evaluate(p.z)
        out = []
        if p.kind is not PointKind.BIFURCATION:
            return out
        for pos, i in enumerate(p.active.indices):
            sub = p.active.minus(i)
            system = EdgeSystem(form, sub)
            if system.dimension != 1:
                continue
            t, cond = system.tangent(ev)
            rate = float(ev.dg[i] @ t)
            if cond < 1e-10 or abs(rate) < 1e-12:
                continue
            inward = -1.0 if p.active.sides[pos] == 1 else 1.0
            if rate * inward < 0:
                t = -t
            d = ev.dr @ t
            norm = float(np.linalg.norm(d))
            mult = multipliers(ev, sub)
            sl = sub.signs() * mult.lam
            consistent = bool(mult.ok and (np.all(sl >= -1e-12) or np.all(sl <= 1e-12)))
            normal = mult.normal if np.sum(sl) >= 0 else -mult.normal
            out.append(Departure(sub, t, d / norm if norm > 0 else d, consistent, normal))
        return out

    # -- tracing ---------------------------------------------------------------------
    def trace_from(self, start: int, dep: Departure) -> int:
        """Trace a departure; record the curve and its end point."""
        tracer = CurveTracer(self.form, dep.active, self.options.trace)
        res = tracer.trace(self.points[start].z, dep.tangent)
        self.consumed.add((start, dep.active.key()))
        end = self._end_point(res)
        if end is not None:
            self.consumed.add((end, dep.active.key()))
        self.curves.append(ExplorerCurve(res, start, end))
        logger.info(
            "curve %d [%s]: %s after %d points", len(self.curves) - 1, dep.active.key(), res.status.value, res.z.shape[0]
        )
        return len(self.curves) - 1

    def _end_point(self, res: TraceResult) -> int | None:
        ev = res.event
        if ev.status is CurveStatus.BOUND_REACHED and ev.index is not None and ev.side is not None:
            return self.add_point(ev.z, res.active.plus(ev.index, ev.side), PointKind.BIFURCATION)
        if ev.status is CurveStatus.TRANSITION and ev.index is not None:
            return self.add_point(ev.z, res.active, PointKind.TRANSITION, "a multiplier vanishes: the curve meets a fold")
        if ev.status is CurveStatus.CLOSED:
            return None
        return self.add_point(ev.z, res.active, PointKind.DEGENERATE, f"{ev.status.value}: {ev.reason}")

    # -- the boundary walk -----------------------------------------------------------
    def walk_boundary(self, seed_z: np.ndarray, seed_active: ActiveSet) -> None:
        """Trace the outer boundary counter-clockwise from a seed on an edge curve."""
        form = self.form
        if len(seed_active) + form.m == form.N:
            first = self.add_point(seed_z, seed_active, PointKind.BIFURCATION)
            d_in = None
            s_in = None
        else:
            tracer = CurveTracer(form, seed_active, self.options.trace)
            ev = form.evaluate(seed_z)
            mult = multipliers(ev, seed_active)
            sl = seed_active.signs() * mult.lam
            n = mult.normal if np.sum(sl) >= 0 else -mult.normal
            t, _ = tracer.system.tangent(ev)
            ccw = np.array([-n[1], n[0]])
            if float((ev.dr @ t) @ ccw) < 0:
                t = -t
            res = tracer.trace(seed_z, t)
            if res.status is CurveStatus.CLOSED:
                self.curves.append(ExplorerCurve(res, self.add_point(seed_z, seed_active, PointKind.DEGENERATE, "smooth closed boundary: no corner"), None, True))
                self.boundary.append((len(self.curves) - 1, False))
                return
            if res.status is not CurveStatus.BOUND_REACHED:
                self.boundary_status = f"the boundary from the seed ended with {res.status.value}: {res.event.reason or 'a multiplier vanished (fold)'}"
                return
            first = self._end_point(res)
            assert first is not None
            d_in = res.r[-1] - res.r[-2]
            s_in = seed_active
        current = first
        self.points[current].on_boundary = True
        for _ in range(self.options.max_curves):
            deps = [d for d in self.departures(current) if s_in is None or d.active != s_in]
            choice = self._choose(deps, d_in)
            if choice is None:
                self.boundary_status = (
                    f"no boundary-consistent curve leaves corner {self.points[current].active.key()}: "
                    "the boundary continues on a fold curve (not followed yet)"
                )
                return
            ci = self.trace_from(current, choice)
            curve = self.curves[ci]
            curve.on_boundary = True
            self.boundary.append((ci, False))
            if curve.trace.status is not CurveStatus.BOUND_REACHED or curve.end is None:
                self.boundary_status = f"boundary curve [{choice.active.key()}] ended with {curve.trace.status.value}"
                if curve.end is not None:
                    self.points[curve.end].on_boundary = True
                return
            current = curve.end
            self.points[current].on_boundary = True
            r = curve.trace.r
            d_in = r[-1] - r[-2]
            s_in = choice.active
            if current == first:
                return
        self.boundary_status = "the boundary did not close within the curve budget"

    @staticmethod
    def _choose(deps: list[Departure], d_in: np.ndarray | None) -> Departure | None:
        cands = [d for d in deps if d.consistent]
        if not cands:
            return None
        if d_in is None:
            # start at a corner: keep the candidate whose interior lies to its left
            cands = [d for d in cands if float(d.normal @ np.array([d.direction[1], -d.direction[0]])) > 0] or cands
            return cands[0]

        def turn(d: Departure) -> float:
            return math.atan2(d_in[0] * d.direction[1] - d_in[1] * d.direction[0], float(d_in @ d.direction))

        return min(cands, key=turn)

    # -- everything else ------------------------------------------------------------
    def trace_interior(self) -> None:
        """Trace every untraced curve through every known corner."""
        queue = [i for i, p in enumerate(self.points) if p.kind is PointKind.BIFURCATION]
        seen = set(queue)
        while queue:
            if len(self.curves) >= self.options.max_curves:
                logger.warning("curve budget %d reached; interior exploration stopped", self.options.max_curves)
                return
            idx = queue.pop(0)
            for dep in self.departures(idx):
                if (idx, dep.active.key()) in self.consumed:
                    continue
                ci = self.trace_from(idx, dep)
                end = self.curves[ci].end
                if end is not None and end not in seen and self.points[end].kind is PointKind.BIFURCATION:
                    seen.add(end)
                    queue.append(end)
