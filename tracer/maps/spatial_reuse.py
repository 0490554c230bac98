"""Slices of a 3-D volume mapped from the boundary of another slice of the same interval.

Between two breaks of :func:`tracer.maps.spatial.map_spatial`'s quadrature
(the z values of bifurcation points, line extremes and surface poles) a
horizontal slice keeps its topology: its corners are the crossings of the
same 3-D lines, and its boundary runs over the curves of the same limits
from corner to corner in the same order.  One slice of each interval (its
middle node) is mapped in full (explore every corner, walk the cycles, look
for closed curves no corner reaches); its boundary is kept as a
:class:`SliceTemplate`, and every other slice of the interval only traces the
template's curves from their corners (:func:`slice_from_template`): no
departures are tried, no cycle is walked, no missing loop is searched.

Every traced curve must end at the corner the template names (the same line
crossing, the expected limit reached); anything else (a curve that ends
elsewhere, a crossing that is missing or ambiguous) returns ``None`` and the
slice is mapped in full instead.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace

import numpy as np

from tracer.base.active import ActiveSet
from tracer.base.options import MapOptions
from tracer.maps.workspace import _to_map as workspace_to_map
from tracer.base.result import MapCurve, WorkspaceMap
from tracer.base.status import CurveStatus, PointKind
from tracer.core.curves import curve_system
from tracer.core.newton import newton
from tracer.core.standard_form import StandardForm
from tracer.core.trace import CurveTracer
from tracer.topology.explore import Explorer, ExplorerCurve
from tracer.topology.seed import active_set_of

__all__ = ["Label", "SliceTemplate", "labeled_crossings", "slice_template", "slice_from_template"]

logger = logging.getLogger(__name__)

#: A corner of a slice: ``(line index, order of the crossing along the line's polyline)``.
Label = tuple[int, int]


@dataclass(frozen=True)
class TemplateCurve:
    """One boundary curve of a template: its limits, its end corners and its first output direction."""

    active: ActiveSet
    label_active: ActiveSet | None
    start: Label
    end: Label
    direction: np.ndarray
    #: The reference curve's median step in z: the first step of the curve traced again.
    step: float


@dataclass(frozen=True)
class SliceTemplate:
    """The boundary of a mapped slice in terms of line crossings (see the module docstring).

    ``cycles`` hold ``(template curve, reversed)`` pieces in walking order.
    """

    curves: tuple[TemplateCurve, ...]
    cycles: tuple[tuple[tuple[int, bool], ...], ...]
    size: float


def labeled_crossings(section: StandardForm, lines: list[MapCurve], height: float) -> list[tuple[Label, np.ndarray]]:
    """Where the 3-D lines cross the plane, solved exactly, each labeled by its line and crossing order.

    The order counts every sign change of the line's polyline against the plane (solved or not), so a
    label names the same crossing in every slice between two breaks.
    """
    out = []
    for li, c in enumerate(lines):
        dz = c.r[:, 2] - height
        order = 0
        for k in np.nonzero(dz[:-1] * dz[1:] <= 0.0)[0]:
            if dz[k] == dz[k + 1]:
                continue
            label = (li, order)
            order += 1
            tau = dz[k] / (dz[k] - dz[k + 1])
            z0 = c.z[k] + tau * (c.z[k + 1] - c.z[k])
            idx = list(c.active.indices)
            targets = c.active.targets(section.lo, section.hi)

            def at_limits(ev, _z, idx=idx, targets=targets):
                return np.concatenate([ev.g[idx] - targets, ev.h]), np.vstack([ev.dg[idx], ev.dh])

            res = newton(section, at_limits, z0, tol=1e-12, max_iter=20)
            if res.converged and section.violation(res.ev.g) <= 1e-9:
                out.append((label, res.z))
    return out


def _label_of(z: np.ndarray, crossings: list[tuple[Label, np.ndarray]], tol: float) -> Label | None:
    """The one crossing at ``z`` (None if none or several: coincident crossings are ambiguous)."""
    near = [lab for lab, zc in crossings if float(np.linalg.norm(zc - z)) <= tol]
    return near[0] if len(near) == 1 else None


def slice_template(ex: Explorer, crossings: list[tuple[Label, np.ndarray]], size: float) -> SliceTemplate | None:
    """The template of a walked slice, or None when its boundary is not made of whole curves between crossings.

    Parameters
    ----------
    ex : Explorer
        The slice's exploration after its walk (``boundary`` and ``extra_cycles`` set).
    crossings : list
        :func:`labeled_crossings` of the slice (its corners).
    size : float
        The slice's length scale (the corner tolerance is ``1e-7`` of it).
    """
    tol = 1e-7 * max(size, 1.0)
    if len({lab for lab, _ in crossings}) != len(crossings):
        return None
    curve_of: dict[int, int] = {}
    curves: list[TemplateCurve] = []
    cycles = []
    for cycle in [ex.boundary, *ex.extra_cycles]:
        pieces = []
        for ci, first, last in cycle:
            c = ex.curves[ci]
            n = c.trace.z.shape[0]
            if c.end is None or n < 2 or {first, last} != {0, n - 1} or c.trace.tangents.shape[0] != n:
                return None  # a closed curve, or a piece of a curve: not a template
            if ci not in curve_of:
                ends = [ex.points[c.start], ex.points[c.end]]
                if any(p.kind is not PointKind.BIFURCATION for p in ends):
                    return None
                labels = [_label_of(p.z, crossings, tol) for p in ends]
                if None in labels or labels[0] == labels[1]:
                    return None
                curve_of[ci] = len(curves)
                steps = np.linalg.norm(np.diff(c.trace.z, axis=0), axis=1)
                curves.append(TemplateCurve(c.trace.active, c.label_active, labels[0], labels[1],
                                            np.array(c.trace.tangents[0], float), float(np.median(steps))))
            pieces.append((curve_of[ci], last < first))
        cycles.append(tuple(pieces))
    if not cycles or not cycles[0]:
        return None
    return SliceTemplate(tuple(curves), tuple(cycles), float(size))


def slice_from_template(section: StandardForm, lines: list[MapCurve], height: float, opts: MapOptions,
                        template: SliceTemplate) -> WorkspaceMap | None:
    """Map the slice at ``height`` by tracing the template's curves from their corners (None: map it in full).

    :func:`tracer.maps.spatial.map_spatial` maps every slice but one per interval this way; the map has the
    traced curves, the corners they join (on the boundary) and the template's cycles.
    """
    crossings = labeled_crossings(section, lines, height)
    corner = dict(crossings)
    if len(corner) != len(crossings):
        return None
    ex = Explorer(section, opts)
    point_of: dict[Label, int] = {}
    for lab, z in crossings:
        point_of[lab] = ex.add_point(z, active_set_of(section, section.evaluate(z).g, 1e-9), PointKind.BIFURCATION)
    if len(set(point_of.values())) != len(point_of):
        return None  # two crossings at one point: the template's corners are ambiguous here
    tol = 1e-6 * max(template.size, 1.0)
    trace_opts = opts.trace
    for tc in template.curves:
        if tc.start not in corner or tc.end not in corner:
            return None
        z0 = corner[tc.start]
        system = curve_system(section, tc.active)
        ev = section.evaluate(z0)
        x0 = system.lift(z0, None)
        t, cond = system.tangent(ev, x0)
        if cond < 1e-10:
            return None
        if float((ev.dr @ system.z_of(t)) @ tc.direction) < 0.0:
            t = -t
        first = min(max(tc.step, trace_opts.min_step), trace_opts.max_step)
        res = CurveTracer(section, tc.active, replace(trace_opts, initial_step=first), system=system).trace(x0, t)
        if res.status is not CurveStatus.BOUND_REACHED or res.z.shape[0] < 2:
            return None
        if float(np.linalg.norm(res.r[-1] - section.evaluate(corner[tc.end]).r)) > tol:
            logger.debug("slice z = %.6g: a template curve ended away from its corner", height)
            return None
        ex.curves.append(ExplorerCurve(res, point_of[tc.start], point_of[tc.end], True, tc.label_active))
    cycles = []
    for cyc in template.cycles:
        pieces = []
        for k, rev in cyc:
            n = ex.curves[k].trace.z.shape[0]
            pieces.append((k, n - 1, 0) if rev else (k, 0, n - 1))
        cycles.append(pieces)
    for c in ex.curves:
        ex.points[c.start].on_boundary = True
        ex.points[c.end].on_boundary = True
    ex.boundary, ex.extra_cycles = cycles[0], cycles[1:]
    return workspace_to_map(section, ex, np.zeros(2), section.mode(crossings[0][1]))
