"""How the self-check draws configurations of a task and evaluates them in batches.

:class:`DrawSpace` says which variables a task's configurations have (outputs or
a plane's points, then the free intermediates; a serial task's inputs) and
evaluates many at once; :func:`checkable` says whether a task can be drawn at
all; :func:`draw_box` and :func:`draw` give the box and the draws.
"""

from __future__ import annotations

import math

import numpy as np

from tracer.base.mechanism import Case
from tracer.base.result import WorkspaceMap
from tracer.core.standard_form import StandardForm
from tracer.tasks.dedup import Deduplicated
from tracer.tasks.slices import PlaneSection

__all__ = ["DrawSpace", "checkable", "draw_box", "draw_box_of", "draw"]


class DrawSpace:
    """How the check draws configurations of a task and evaluates them in batches.

    A parallel task's variables are its outputs (or, for a plane section of a
    3-output task, the plane's points ``basis @ r + offset * normal``) followed
    by the free intermediates ``w``; a serial task's are its inputs and free
    intermediates.  A deduplicated task is drawn as its base (the same set)
    with the kept functions' columns.
    """

    def __init__(self, form: StandardForm) -> None:
        self.form = form
        inner = form.base if isinstance(form, Deduplicated) else form
        #: a deduplicated task's kept functions among its base's (the same set, fewer bounded functions)
        self.keep = form.keep if isinstance(form, Deduplicated) else None
        self.inner = inner
        self.section = inner if isinstance(inner, PlaneSection) else None
        self.task = inner.base if self.section is not None else inner
        mech = form.mechanism
        self.parallel = mech.case is Case.PARALLEL
        self.nz = int(self.task.nz_main)
        self.nw = form.N - self.nz
        modes = set(getattr(self.task, "mode_indices", ()))
        self.mode_indices = tuple(k for k, i in enumerate(self.keep) if i in modes) if self.keep is not None else tuple(sorted(modes))
        self.n_lim = form.p - len(self.mode_indices)
        #: ``(height, sign)`` of the base plane of a spatial mechanism whose map lies on one side of it, or None
        self.half: tuple[float, float] | None = None

    def set_home_side(self, zs: np.ndarray) -> None:
        """A section of a 3-output parallel task: keep to the base plane's side the traced configurations are on.

        A fixed-orientation hexapod's shells meet below the base as well as above
        it; that mirror image is not part of the map (the thesis maps the platform
        above the base), so the check counts it apart instead of failing on it.
        """
        joints = getattr(self.form.mechanism, "base", None)
        if not isinstance(joints, np.ndarray):  # no base joints (a wrapped mechanism's ``base`` is the mechanism)
            return
        joints = np.asarray(joints, float)
        if self.section is None or not self.parallel or joints.ndim != 2 or joints.shape[1:] != (3,) or not zs.size:
            return
        height = float(np.mean(zs[:, 2]))
        top, bottom = float(joints[:, 2].max()), float(joints[:, 2].min())
        if height > top:
            self.half = (top, 1.0)
        elif height < bottom:
            self.half = (bottom, -1.0)

    def home_side(self, zs: np.ndarray) -> np.ndarray:
        """Which configurations lie on the map's side of the base plane (all when there is no such plane)."""
        zs = np.atleast_2d(zs)
        if self.half is None:
            return np.ones(zs.shape[0], bool)
        return (zs[:, 2] - self.half[0]) * self.half[1] >= 0.0

    def embed(self, r: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Variables of parallel configurations with in-plane outputs ``r`` (n, 2) and free intermediates ``w``."""
        r = np.atleast_2d(np.asarray(r, float))
        if self.section is not None:
            u = r @ self.section.basis.T + self.section.offset * self.section.normal
        else:
            u = r
        w = np.broadcast_to(np.asarray(w, float).reshape(-1, self.nw) if self.nw else np.zeros((1, 0)),
                            (u.shape[0], self.nw))
        return np.hstack([u, w])

    def values(self, zs: np.ndarray, modes: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """In-plane outputs ``(n, 2)`` and bounded functions ``(n, p)`` of many configurations."""
        if hasattr(self.inner, "values_many"):
            r, g = self.inner.values_many(zs, modes)
            return r, (g if self.keep is None else g[:, self.keep])
        evs = [self.form.evaluate(z) for z in np.atleast_2d(zs)]
        return np.array([e.r for e in evs]), np.array([e.g for e in evs])

    def feasible(self, zs: np.ndarray, slack: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """``(mask, r)``: which configurations keep every limit and mode function (within ``slack``), and their outputs."""
        form, n_lim = self.form, self.n_lim
        r, g = self.values(zs, modes=False)
        lo, hi = form.lo[:n_lim] - slack, form.hi[:n_lim] + slack
        with np.errstate(invalid="ignore"):
            ok = np.all(np.isfinite(g[:, :n_lim]), axis=1) & np.all(g[:, :n_lim] >= lo, axis=1) & np.all(g[:, :n_lim] <= hi, axis=1)
            if self.mode_indices and np.any(ok):  # the mode functions only where the limits hold
                _, gm = self.values(zs[ok], modes=True)
                okm = np.all(gm[:, n_lim:] >= form.lo[n_lim:] - slack, axis=1) & np.all(gm[:, n_lim:] <= form.hi[n_lim:] + slack, axis=1)
                ok[np.flatnonzero(ok)[~okm]] = False
        return ok, r

    def violation_many(self, zs: np.ndarray) -> np.ndarray:
        """The largest limit or mode violation of each configuration (0 where feasible)."""
        _, g = self.values(zs, modes=True)
        with np.errstate(invalid="ignore"):
            v = np.max(np.maximum(self.form.lo - g, g - self.form.hi), axis=1, initial=0.0)
        return np.where(np.isfinite(v), np.maximum(v, 0.0), np.inf)


def checkable(form: StandardForm) -> str:
    """``""`` when the self-check can test the task, else why not."""
    mech = getattr(form, "mechanism", None)
    if mech is None:
        return "the task has no mechanism to draw configurations of"
    if form.k != 2:
        return f"{form.k}-dimensional outputs"
    if isinstance(form, Deduplicated):  # the same set with coinciding limits merged
        form = form.base
    base = form.base if isinstance(form, PlaneSection) else form
    if not hasattr(base, "nz_main"):
        return f"the task {type(base).__name__} does not say which variables are the outputs"
    if isinstance(form, PlaneSection):
        if mech.case is not Case.PARALLEL or base.nz_main != 3:
            return "a plane section of a serial task (its configurations cannot be drawn in the plane)"
    elif form.m:
        return f"{form.m} equalities besides the limits"
    return ""


def draw_box(space: DrawSpace, wmap: WorkspaceMap, rng_box: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A box in z: outputs over ``rng_box`` (parallel, without a section), inputs over their limits (serial),
    bounded intermediates over their limits, angles over a full turn, others over their traced range widened."""
    zs = np.vstack([c.z for c in wmap.curves if c.n_points] + [p.z[None] for p in wmap.points])
    return draw_box_of(space, zs, rng_box)


def draw_box_of(space: DrawSpace, zs: np.ndarray, rng_box: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`draw_box` around the traced configurations ``zs`` (rows); a periodic variable over one turn."""
    form = space.form
    zlo, zhi = zs.min(axis=0), zs.max(axis=0)
    width = np.maximum(zhi - zlo, 1e-3 * (1.0 + np.abs(zs).max(axis=0)))
    lo, hi = zlo - width, zhi + width  # unknown coordinates: the traced range widened on both sides
    mech = form.mechanism
    nz = space.nz
    if space.parallel:
        if space.section is None:
            lo[:nz], hi[:nz] = rng_box[0], rng_box[1]
    else:  # serial: z = (v, free w)
        il = mech.input_limits
        fin = np.isfinite(il.lo) & np.isfinite(il.hi)
        lo[:nz] = np.where(fin, il.lo, lo[:nz])
        hi[:nz] = np.where(fin, il.hi, hi[:nz])
    wl = mech.intermediate_limits
    for k, j in enumerate(getattr(space.task, "free_w", ())):
        i = nz + k
        if math.isfinite(wl.lo[j]) and math.isfinite(wl.hi[j]):
            lo[i], hi[i] = wl.lo[j], wl.hi[j]
        elif mech.intermediate_names[j] in mech.angle_names:
            mid = 0.5 * (zlo[i] + zhi[i])
            lo[i], hi[i] = mid - math.pi, mid + math.pi
    per = getattr(form, "periods", None)
    if per is not None and not space.parallel:
        # a joint that turns fully (no limit in the task): one turn about the mechanism's range
        per = np.asarray(per, float)
        il = mech.input_limits
        mid = np.concatenate([0.5 * (il.lo + il.hi), np.zeros(lo.size - nz)])[: lo.size]
        lo = np.where(per > 0.0, mid - 0.5 * per, lo)
        hi = np.where(per > 0.0, mid + 0.5 * per, hi)
    return lo, hi


def draw(space: DrawSpace, rng: np.random.Generator, n: int, box_r: np.ndarray, zlo: np.ndarray,
          zhi: np.ndarray) -> np.ndarray:
    """``n`` configurations uniform in the box (parallel: outputs over ``box_r``, intermediates over theirs)."""
    if not space.parallel:
        return zlo + (zhi - zlo) * rng.random((n, zlo.size))
    r = box_r[0] + (box_r[1] - box_r[0]) * rng.random((n, 2))
    w = zlo[space.nz:] + (zhi[space.nz:] - zlo[space.nz:]) * rng.random((n, space.nw))
    return space.embed(r, w)
