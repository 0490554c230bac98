"""Merge limited functions that coincide on a task (symmetric planes, symmetric families).

In the 6-3 platform's symmetry plane with alpha = gamma = 0, legs 1 and 6
(and 2, 5 and 3, 4) have equal lengths for every configuration: their limits
are one constraint, not two.  Keeping both makes every curve system
rank-deficient; this task keeps one representative per group and lets the
labels print every member of a group with the same entry.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tracer.core.curves import index_selector
from tracer.core.standard_form import Evaluation, StandardForm

__all__ = ["Deduplicated", "coinciding_groups"]


def coinciding_groups(form: StandardForm, samples: int = 6, seed: int = 0, tol: float = 1e-10) -> list[list[int]]:
    """Groups of bounded functions with equal values, gradients and limits at random points near the guess."""
    rng = np.random.default_rng(seed)
    z0 = form.initial_guess()
    evs = []
    for _ in range(samples):
        z = z0 + 0.3 * rng.standard_normal(z0.size) * (1.0 + np.abs(z0))
        for _ in range(20):  # onto the task's equalities (a section's plane)
            ev = form.evaluate(z)
            if not ev.h.size or float(np.max(np.abs(ev.h))) < 1e-13:
                break
            z = z - np.linalg.lstsq(ev.dh, ev.h, rcond=None)[0]
        evs.append(form.evaluate(z))
    # gradients count only along the task's equalities (a plane's normal does not matter)
    tangential = []
    for ev in evs:
        if ev.h.size:
            q, _ = np.linalg.qr(ev.dh.T)
            tangential.append(ev.dg - (ev.dg @ q) @ q.T)
        else:
            tangential.append(ev.dg)
    groups: list[list[int]] = []
    for i in range(form.p):
        for grp in groups:
            j = grp[0]
            same = form.lo[i] == form.lo[j] and form.hi[i] == form.hi[j] and all(
                abs(ev.g[i] - ev.g[j]) <= tol * (1 + abs(ev.g[j])) and np.allclose(dg[i], dg[j], atol=1e-8, rtol=1e-8)
                for ev, dg in zip(evs, tangential)
            )
            if same:
                grp.append(i)
                break
        else:
            groups.append([i])
    return groups


class Deduplicated(StandardForm):
    """The task with one limited function per group of coinciding ones.

    Examples
    --------
    >>> from tracer.mechanisms import Stewart63
    >>> from tracer.tasks.task import FixedIntermediate
    >>> from tracer.tasks.slices import vertical_plane
    >>> plane = vertical_plane(FixedIntermediate(Stewart63(), [0.0, 0.0], indices=[0, 2]), 0.0)
    >>> d = Deduplicated(plane)
    >>> d.p, d.label_indices
    (3, (0, 1, 2, 2, 1, 0))
    """

    def __init__(self, base: StandardForm, groups: list[list[int]] | None = None, *,
                 workspace: str | None = None, reading: str | None = None) -> None:
        self.base = base
        self.mechanism = getattr(base, "mechanism", None)
        self.groups = groups if groups is not None else coinciding_groups(base)
        keep = [g[0] for g in self.groups]
        self.keep = np.array(keep, dtype=int)
        #: ``keep`` as a slice where it is contiguous (evaluate's selection: a view, no fancy-index copy)
        self._keep_ix = index_selector(keep)
        where = {i: k for k, grp in enumerate(self.groups) for i in grp}
        self.N, self.k, self.m, self.p = base.N, base.k, base.m, len(keep)
        self.lo, self.hi = base.lo[self.keep], base.hi[self.keep]
        self.z_names = base.z_names
        self.periods = getattr(base, "periods", None)
        self.g_names = tuple("=".join(base.g_names[i] for i in grp) for grp in self.groups)
        self.label_indices = tuple(where[i] for i in base.label_indices)
        #: ``workspace`` names the set (``"reachable"`` for a plane of a free orientation);
        #: ``reading`` says which intermediates are free (:class:`tracer.base.reading.PlaneReading`).
        self.workspace = base.workspace if workspace is None else workspace
        self.reading = reading
        self.label_suffix = base.label_suffix
        self.output_names = getattr(base, "output_names", None)

    def evaluate(self, z: np.ndarray) -> Evaluation:
        ev = self.base.evaluate(z)
        return Evaluation(z, ev.r, ev.dr, ev.g[self._keep_ix], ev.dg[self._keep_ix], ev.h, ev.dh)

    def weighted_hessian(self, z: np.ndarray, r_weights: np.ndarray, g_weights: np.ndarray,
                         h_weights: np.ndarray) -> np.ndarray | None:
        """The base task's, with the kept functions' weights put back in place (dropped ones weigh 0)."""
        base_g = np.zeros(self.base.p)
        base_g[self.keep] = g_weights
        return self.base.weighted_hessian(z, r_weights, base_g, h_weights)

    def coordinates(self, z: np.ndarray):
        return self.base.coordinates(z)

    def coordinates_many(self, zs: np.ndarray):
        return self.base.coordinates_many(zs)

    def initial_guess(self) -> np.ndarray:
        return self.base.initial_guess()

    def mode(self, z: np.ndarray) -> str:
        return self.base.mode(z)

    def describe(self) -> dict[str, Any]:
        out = dict(self.base.describe())
        out["coinciding_limits"] = [list(map(int, g)) for g in self.groups if len(g) > 1]
        out["workspace"] = self.workspace
        if self.reading:
            out["reading"] = self.reading
        return out
