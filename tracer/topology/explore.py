"""Exploring the topology: the curves through every known point, traced to their events.

An :class:`Explorer` holds the points (corners, transition points, degenerate
points) and the traced curves of one map.  :meth:`Explorer.trace_seed`
follows the seed's curve to its first point; :meth:`Explorer.departures`
lists the curves that leave a point in a direction that keeps the limits
(with the boundary-sign test of their multipliers); :meth:`Explorer.trace_interior`
traces every untraced departure from every known point until each ends at a
corner or another event (the interior curves of thesis Fig. 2.11 included).

The boundary itself is walked afterwards over these curves by
:func:`tracer.topology.boundary.walk_boundary`; :meth:`Explorer.walk_unvisited`
walks the further components.
"""

from __future__ import annotations

import itertools
import logging
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from tracer.base.active import ActiveSet
from tracer.core.curves import CurveSystem, Multipliers, curve_system, fold_multipliers
from tracer.topology.boundary import walk_boundary
from tracer.core.newton import project
from tracer.topology.seed import active_set_of
from tracer.base.options import MapOptions
from tracer.core.standard_form import StandardForm, periods_of, wrap_difference
from tracer.base.status import CurveStatus, PointKind
from tracer.core.trace import CurveTracer, TraceResult

__all__ = ["Explorer", "ExplorerPoint", "ExplorerCurve", "Departure"]

logger = logging.getLogger(__name__)

_SAME_POINT = 1e-7


@dataclass
class ExplorerPoint:
    """A node. For a transition, ``active`` is the larger set and ``released`` the
    function whose multiplier vanishes there (the fold is ``active - released``)."""

    z: np.ndarray
    active: ActiveSet
    kind: PointKind
    reason: str = ""
    on_boundary: bool = False
    released: int | None = None
    mult: Multipliers | None = None


@dataclass
class ExplorerCurve:
    trace: TraceResult
    start: int
    end: int | None
    on_boundary: bool = False
    #: Active set for labels: the system's plus limits that stay at their bound along it.
    label_active: ActiveSet | None = None


@dataclass
class Departure:
    """A curve leaving a point: its system, start X, X tangent, output direction, sign test."""

    active: ActiveSet
    system: CurveSystem
    x0: np.ndarray
    tangent: np.ndarray
    direction: np.ndarray
    consistent: bool
    #: The system's active set plus limits that stay at their bound along the curve
    #: (e.g. legs 2 and 5 of the 6-3 platform in its symmetry plane).
    label_active: ActiveSet | None = None


@dataclass
class Explorer:
    """Mutable state of one exploration (points, curves, consumed half-edges)."""

    form: StandardForm
    options: MapOptions
    points: list[ExplorerPoint] = field(default_factory=list)
    curves: list[ExplorerCurve] = field(default_factory=list)
    consumed: list[tuple[int, str, np.ndarray]] = field(default_factory=list)
    boundary: list[tuple[int, int, int]] = field(default_factory=list)
    boundary_status: str = ""
    extra_cycles: list[list[tuple[int, int, int]]] = field(default_factory=list)
    #: Closed curves of limits no corner reaches, traced after a walk (kept for the walks after it).
    missing_loops: list[list[tuple[int, int, int]]] = field(default_factory=list)
    #: Departures of each point, by (index, kind, active set, released): every exploration round asks again.
    _departures: dict[tuple, tuple[Departure, ...]] = field(default_factory=dict, repr=False)

    # -- points ----------------------------------------------------------------------
    def add_point(self, z: np.ndarray, active: ActiveSet, kind: PointKind, reason: str = "",
                  released: int | None = None, mult: Multipliers | None = None) -> int:
        if kind is PointKind.BIFURCATION:
            # every function at a bound belongs to a corner (degenerate corners have more than N)
            active = ActiveSet.of({**active.as_dict(), **active_set_of(self.form, self.form.evaluate(z).g, 1e-9).as_dict()})
        periods = periods_of(self.form)
        for i, p in enumerate(self.points):
            # a periodic variable (a joint that turns fully): z and z + period are the same point
            gap = p.z - z if periods is None else wrap_difference(periods, p.z - z)
            if p.kind == kind and float(np.linalg.norm(gap)) < _SAME_POINT * (1 + float(np.linalg.norm(z))):
                if kind is PointKind.BIFURCATION and len(active) > len(p.active):
                    p.active = active
                return i
        self.points.append(ExplorerPoint(np.array(z, float), active, kind, reason, False, released, mult))
        return len(self.points) - 1

    def _is_consumed(self, index: int, active: ActiveSet, direction: np.ndarray) -> bool:
        key = active.key()
        return any(p == index and k == key and float(d @ direction) > 0.5 for p, k, d in self.consumed)

    # -- departures ------------------------------------------------------------------
    def _departure(self, system: CurveSystem, x0: np.ndarray, t: np.ndarray) -> Departure | None:
        form = self.form
        ev = form.evaluate(system.z_of(x0))
        d = ev.dr @ system.z_of(t)
        norm = float(np.linalg.norm(d))
        # sign test a little way along the departure
        probe = project(form, system, x0 + 1e-5 * t)
        if norm < 1e-9:
            # the curve leaves with zero output velocity (a cusp of its image): the output
            # direction is the second-order displacement a short step along it
            ahead = project(form, system, x0 + 1e-3 * t)
            d = form.evaluate(system.z_of(ahead)).r - ev.r
            norm = float(np.linalg.norm(d))
            if norm < 1e-12:
                return None
        mult = system.multipliers_at(form.evaluate(system.z_of(probe)), probe)
        signed = system.active.signs() * mult.lam
        consistent = bool(mult.ok and (np.all(signed >= -1e-12) or np.all(signed <= 1e-12)))
        return Departure(system.active, system, x0, t, d / norm, consistent)

    def departures(self, index: int) -> list[Departure]:
        """Curves leaving a point, each in a direction that keeps the limits.

        Computed once per point (and again if the point's active set grows): :meth:`trace_interior`
        asks for every known point's departures at each round.
        """
        p = self.points[index]
        key = (index, p.kind, p.active.key(), p.released)
        hit = self._departures.get(key)
        if hit is None:
            hit = tuple(self._compute_departures(p))
            self._departures[key] = hit
        return list(hit)

    def _compute_departures(self, p: ExplorerPoint) -> list[Departure]:
        form = self.form
        ev = form.evaluate(p.z)
        out: list[Departure] = []
        if p.kind is PointKind.BIFURCATION:
            out.extend(self._corner_departures(p, ev))
        elif p.kind is PointKind.TRANSITION and p.released is not None and p.mult is not None:
            big = curve_system(form, p.active)
            x_big = big.lift(p.z, p.mult)
            t, cond = big.tangent(ev, x_big)
            if cond >= 1e-10:
                for sign in (1.0, -1.0):
                    dep = self._departure(big, x_big, sign * t)
                    if dep is not None:
                        out.append(dep)
                if big.kind == "edge" and float(np.linalg.norm(ev.dr @ big.z_of(t))) < 1e-9:
                    # the edge is singular here (its image turns back): the point is a fold point of
                    # every system with one limit fewer, and any of those folds may continue the boundary
                    out.extend(self._singular_edge_folds(p, ev))
            pos = p.active.indices.index(p.released)
            small_set = p.active.minus(p.released)
            small = curve_system(form, small_set)
            keep = [k for k in range(len(p.active)) if k != pos]
            mult = Multipliers(p.mult.normal, p.mult.lam[keep], p.mult.nu, True, p.mult.conditioning)
            x_small = project(form, small, small.lift(p.z, mult))
            t, cond = small.tangent(form.evaluate(small.z_of(x_small)), x_small)
            rate = float(ev.dg[p.released] @ small.z_of(t))
            if cond >= 1e-10 and abs(rate) > 1e-12:
                inward = -1.0 if p.active.sides[pos] == 1 else 1.0
                dep = self._departure(small, x_small, t if rate * inward > 0 else -t)
                if dep is not None:
                    out.append(dep)
        return out

    def _singular_edge_folds(self, p: ExplorerPoint, ev) -> list[Departure]:
        """Folds through a transition point whose edge has zero output velocity, each releasing one limit inward."""
        form = self.form
        out: list[Departure] = []
        for i, side in zip(p.active.indices, p.active.sides):
            if i == p.released:
                continue
            small = curve_system(form, p.active.minus(i))
            if small.kind != "fold":
                continue
            x0 = project(form, small, small.lift(p.z, None))
            t, cond = small.tangent(form.evaluate(small.z_of(x0)), x0)
            rate = float(ev.dg[i] @ small.z_of(t))
            if cond < 1e-10 or abs(rate) <= 1e-12:
                continue
            inward = -1.0 if side == 1 else 1.0
            dep = self._departure(small, x0, t if rate * inward > 0 else -t)
            if dep is not None:
                out.append(dep)
        return out

    def _corner_departures(self, p: ExplorerPoint, ev) -> list[Departure]:
        """Edge curves out of a corner: keep N - m - 1 of its limits, leave the others inward.

        A degenerate corner (more active limits than N - m, e.g. A'' of the
        fixed-orientation platform) offers every subset whose curve has a
        direction that moves all the released limits off their bounds.
        """
        form = self.form
        keep = form.N - form.m - 1
        out: list[Departure] = []
        items = list(zip(p.active.indices, p.active.sides))
        for kept in itertools.combinations(range(len(items)), keep):
            sub = ActiveSet.of([items[k] for k in kept])
            released = [items[k] for k in range(len(items)) if k not in kept]
            system = curve_system(form, sub)
            x0 = system.lift(p.z, None)
            t, cond = system.tangent(ev, x0)
            if cond < 1e-10:
                continue
            for sign in (1.0, -1.0):
                rates = [sign * float(ev.dg[i] @ system.z_of(t)) * (-1.0 if side else 1.0) for i, side in released]
                coactive = self._coactive(system, x0, sign * t, released, rates)
                if coactive is None:
                    continue
                dep = self._departure(system, x0, sign * t)
                if dep is not None:
                    if coactive:
                        dep.label_active = ActiveSet.of({**sub.as_dict(), **dict(coactive)})
                    key = (dep.label_active or dep.active).key()
                    if not any((o.label_active or o.active).key() == key and float(o.direction @ dep.direction) > 0.99
                               for o in out):
                        out.append(dep)
        return out

    def _coactive(self, system: CurveSystem, x0: np.ndarray, t: np.ndarray,
                  released: list[tuple[int, int]], rates: list[float]) -> list[tuple[int, int]] | None:
        """Released limits that stay at their bound along ``t``; None if one is violated."""
        if all(rate > 1e-12 for rate in rates):
            return []
        probe = project(self.form, system, x0 + 1e-3 * t)
        g = self.form.evaluate(system.z_of(probe)).g
        stay = []
        for (i, side), rate in zip(released, rates):
            if rate > 1e-12:
                continue
            bound = self.form.hi[i] if side else self.form.lo[i]
            gap = (bound - g[i]) if side else (g[i] - bound)
            if abs(gap) <= 1e-9 * (1.0 + abs(bound)):
                stay.append((i, side))
            elif gap < 0 or rate < -1e-9:
                return None
        return stay

    # -- tracing ---------------------------------------------------------------------
    def trace_from(self, start: int, dep: Departure) -> int:
        """Trace a departure; record the curve, its end point and both half-edges."""
        tracer = CurveTracer(self.form, dep.active, self.options.trace, system=dep.system)
        res = tracer.trace(dep.x0, dep.tangent)
        key_set = dep.label_active or dep.active
        self.consumed.append((start, key_set.key(), dep.direction))
        end = self._end_point(res)
        if end is not None and res.r.shape[0] >= 2:
            back = res.r[-2] - res.r[-1]
            nb = float(np.linalg.norm(back))
            if nb > 0:
                self.consumed.append((end, key_set.key(), back / nb))
        self.curves.append(ExplorerCurve(res, start, end, label_active=dep.label_active))
        logger.info("curve %d %s [%s]: %s after %d points", len(self.curves) - 1, res.kind, dep.active.key(),
                    res.status.value, res.z.shape[0])
        return len(self.curves) - 1

    def _end_point(self, res: TraceResult) -> int | None:
        ev = res.event
        if ev.status is CurveStatus.BOUND_REACHED and ev.index is not None and ev.side is not None:
            bigger = res.active.plus(ev.index, ev.side)
            if len(bigger) + self.form.m == self.form.N:
                return self.add_point(res.z[-1], bigger, PointKind.BIFURCATION)
            mult = ev.mult
            lam = np.zeros(len(bigger))
            if mult is not None:
                pos_old = [bigger.indices.index(i) for i in res.active.indices]
                lam[pos_old] = mult.lam
                mult = Multipliers(mult.normal, lam, mult.nu, True, mult.conditioning)
            return self.add_point(res.z[-1], bigger, PointKind.TRANSITION,
                                  "a fold curve meets a limit", released=ev.index, mult=mult)
        if ev.status is CurveStatus.TRANSITION and ev.index is not None:
            return self.add_point(res.z[-1], res.active, PointKind.TRANSITION,
                                  "a multiplier vanishes: the curve meets a fold", released=ev.index, mult=ev.mult)
        if ev.status is CurveStatus.CLOSED:
            return None
        return self.add_point(res.z[-1], res.active, PointKind.DEGENERATE, f"{ev.status.value}: {ev.reason}")

    # -- the seed --------------------------------------------------------------------
    def trace_seed(self, seed_z: np.ndarray, seed_active: ActiveSet, ray: np.ndarray,
                   reverse: bool = False) -> tuple[int | None, np.ndarray | None]:
        """Follow the seed's curve counter-clockwise to its first point.

        Returns that point and the arrival direction, or ``(None, None)`` with
        ``boundary_status`` set.  The partial seed curve is not kept: the whole
        curve is traced again from its end points.  A smooth closed boundary
        (no point at all) is kept as a closed curve.  ``reverse`` follows the
        curve clockwise instead.
        """
        form = self.form
        seed_active, coactive = self._independent(seed_z, seed_active)
        if len(seed_active) + form.m >= form.N:
            return self.add_point(seed_z, seed_active, PointKind.BIFURCATION), None
        system = curve_system(form, seed_active)
        ev = form.evaluate(seed_z)
        mult = fold_multipliers(ev, seed_active) if system.kind == "fold" else system.multipliers_at(ev, seed_z)
        if float(mult.normal @ ray) < 0:
            mult = Multipliers(-mult.normal, -mult.lam, -mult.nu, mult.ok, mult.conditioning)
        x0 = project(form, system, system.lift(seed_z, mult))
        ev = form.evaluate(system.z_of(x0))
        n = system.multipliers_at(ev, x0).normal
        t, _ = system.tangent(ev, x0)
        if float((ev.dr @ system.z_of(t)) @ np.array([-n[1], n[0]])) < 0:
            t = -t
        if reverse:
            t = -t
        res = CurveTracer(form, seed_active, self.options.trace, system=system).trace(x0, t)
        if res.status is CurveStatus.CLOSED:
            start = self.add_point(seed_z, seed_active, PointKind.DEGENERATE, "smooth closed boundary: no corner")
            self.curves.append(ExplorerCurve(res, start, start, True))
            return start, None
        if res.status not in (CurveStatus.BOUND_REACHED, CurveStatus.TRANSITION):
            self.boundary_status = f"the boundary from the seed ended with {res.status.value}: {res.event.reason}"
            return None, None
        first = self._end_point(res)
        if coactive:
            logger.info("seed curve [%s] carries co-active limits %s", seed_active.key(), coactive)
        return first, self._arrival(system, res)

    def add_probe(self, z: np.ndarray, active: ActiveSet, ray: np.ndarray) -> int | None:
        """A point of a sheet found by a global probe: the first point of its curve either way.

        The exploration then traces the whole curve, and what meets it, from that point.
        """
        status = self.boundary_status
        for reverse in (False, True):
            point, _ = self.trace_seed(z, active, ray, reverse=reverse)
            self.boundary_status = status
            if point is not None:
                return point
        return None

    def _independent(self, z: np.ndarray, active: ActiveSet) -> tuple[ActiveSet, list[tuple[int, int]]]:
        """Split an active set into limits with independent gradients and dependent (co-active) ones."""
        ev = self.form.evaluate(z)
        rows = [r for r in ev.dh]
        keep: list[tuple[int, int]] = []
        rest: list[tuple[int, int]] = []
        for i, side in zip(active.indices, active.sides):
            trial = np.array(rows + [ev.dg[i]])
            sv = np.linalg.svd(trial, compute_uv=False)
            if sv[-1] > 1e-9 * max(sv[0], 1.0):
                rows.append(ev.dg[i])
                keep.append((i, side))
            else:
                rest.append((i, side))
        return ActiveSet.of(keep), rest

    def _arrival(self, system: CurveSystem, res: TraceResult) -> np.ndarray:
        """Unit output tangent at the end of a traced curve, in the direction of travel."""
        chord = res.r[-1] - res.r[-2]
        x = res.event.x
        ev = self.form.evaluate(system.z_of(x))
        t, cond = system.tangent(ev, x)
        d = ev.dr @ system.z_of(t)
        norm = float(np.linalg.norm(d))
        if cond < 1e-10 or norm < 1e-12:
            return chord / max(float(np.linalg.norm(chord)), 1e-300)
        d = d / norm
        return d if float(d @ chord) >= 0 else -d

    def walk_unvisited(self, tol: float, keep: Callable[[list[list[tuple[int, int, int]]]], list[bool]] | None = None
                       ) -> tuple[list[list[tuple[int, int, int]]], str]:
        """Walk a boundary cycle from every corner no cycle has visited yet (further components).

        Returns the closed cycles and the first failure (``""`` if none); the
        points and curves of each cycle are marked as on the boundary.
        ``keep``, given every cycle walked, says which of them to return (and
        mark); a corner of a cycle left out starts no walk again.
        """
        cycles: list[list[tuple[int, int, int]]] = []
        vertices: list[list[int]] = []
        visited: set[int] = set()
        failed = ""
        for index, p in enumerate(self.points):
            if p.on_boundary or index in visited or p.kind is not PointKind.BIFURCATION:
                continue
            walk = walk_boundary(self.curves, self.points, index, np.zeros(2), tol)
            if walk.status or not walk.pieces:
                failed = failed or walk.status or "empty walk"
                continue
            cycles.append(walk.pieces)
            vertices.append(list(walk.vertices))
            visited.update(walk.vertices)
        kept = keep(cycles) if keep is not None and cycles else [True] * len(cycles)
        out = []
        for pieces, verts, ok in zip(cycles, vertices, kept):
            if not ok:
                continue
            out.append(pieces)
            for v in verts:
                self.points[v].on_boundary = True
            for ci, _, _ in pieces:
                self.curves[ci].on_boundary = True
        return out, failed

    # -- everything else ------------------------------------------------------------
    def trace_interior(self, boundary_only: bool = False) -> None:
        """Trace every untraced curve through every known corner and transition point.

        With ``boundary_only`` only curves that leave with boundary multiplier
        signs are traced (interior curves cannot be on the outer boundary).
        """
        queue = [i for i, p in enumerate(self.points) if p.kind in (PointKind.BIFURCATION, PointKind.TRANSITION)]
        logger.debug("exploring from %d points", len(queue))
        seen = set(queue)
        while queue:
            idx = queue.pop(0)
            for dep in self.departures(idx):
                if self._is_consumed(idx, dep.label_active or dep.active, dep.direction):
                    continue
                if boundary_only and not dep.consistent:
                    continue
                if len(self.curves) >= self.options.max_curves:
                    logger.warning("curve budget %d reached; interior exploration stopped", self.options.max_curves)
                    return
                ci = self.trace_from(idx, dep)
                end = self.curves[ci].end
                if end is not None and end not in seen and self.points[end].kind in (PointKind.BIFURCATION, PointKind.TRANSITION):
                    seen.add(end)
                    queue.append(end)
